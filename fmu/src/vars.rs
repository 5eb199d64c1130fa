/*!
The one table of the FMU's variables. The dispatch code ([`crate::instance`]) and the
modelDescription.xml generator ([`crate::xml`]) both read [`VARS`], and the GUID is a hash of
what the generator writes from it, so value references, names, types and the GUID cannot drift.

A variable's value reference is its position in [`VARS`] (checked by a test), and its
ModelVariables index is that position plus one.

Parameter start values are those of the embedded default scene (`capsule_lbm::config::
EMBEDDED_DEFAULT`); a parameter left at its "default" value is left out of the scene JSON so
the scene's own default applies (see [`Var::default_rule`]).
*/

/// Every parameter and input by name, and `Output` for the outputs; for those before
/// `Output`, `Id as usize` is the value reference ([`slot`] finds any).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[allow(missing_docs)]
pub enum Id {
    Scene,
    Shape,
    Radius,
    G,
    Re,
    ViscosityRatio,
    CShear,
    CArea,
    CVolume,
    MeshLevel,
    Lx,
    Ly,
    Lz,
    OffsetZ,
    Nu,
    TracePath,
    WallVelocity,
    PressureDrop,
    /// An output of the core's table (`Var::output` says which); after the parameters and
    /// inputs of FMU 0.1.0.
    Output,
    /// Parameters added after the outputs that existed when they came (see [`VARS`]).
    Threads,
    MembraneLaw,
    Ca,
    SkalakC,
    Mesh,
    Bending,
    IbKernel,
    Bodies,
    /// The Integer output `body_count`, first of the per-body variables (see [`VARS`]).
    BodyCount,
    /// Parameters added after the per-body variables ([`LATE_PARAMETERS`]).
    InteriorMarker,
}

/// FMI 2.0 causality.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    /// Set before the end of initialization; fixed for the run.
    Parameter,
    /// Set by the master at communication points.
    Input,
    /// Read by the master.
    Output,
}

/// FMI 2.0 variability.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variability {
    /// Fixed after initialization (every parameter: `Simulation` has no setter for them).
    Fixed,
    /// Changes continuously in time (inputs and Real outputs).
    Continuous,
    /// Changes only at communication points (Integer outputs).
    Discrete,
}

/// The base type and the start value (none for outputs, whose `initial` is "calculated").
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Start {
    /// fmi2Real with its start.
    Real(f64),
    /// fmi2Integer with its start.
    Integer(i32),
    /// fmi2String with its start.
    String(&'static str),
    /// fmi2Real output, initial = "calculated".
    RealOutput,
    /// fmi2Integer output, initial = "calculated".
    IntegerOutput,
}

/// The base types the dispatch distinguishes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Type {
    /// fmi2Real
    Real,
    /// fmi2Integer
    Integer,
    /// fmi2String
    String,
}

impl Type {
    /// The FMI element name.
    pub fn name(self) -> &'static str {
        match self {
            Type::Real => "Real",
            Type::Integer => "Integer",
            Type::String => "String",
        }
    }
}

/// When a parameter's value means "leave the key out, use the scene's default".
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DefaultRule {
    /// Never left out (inputs, outputs, `scene` unless empty).
    Never,
    /// Left out when 0 (or "" for strings).
    Zero,
    /// Left out when negative (C_a, C_A, C_V, skalak_C: 0 is a meaningful value there).
    Negative,
}

/// One variable.
#[derive(Clone, Copy, Debug)]
pub struct Var {
    /// Dispatch key.
    pub id: Id,
    /// Value reference: the position in [`VARS`].
    pub vr: u32,
    /// For an output, its index in the core's [`capsule_lbm::interface::OUTPUTS`].
    pub output: Option<usize>,
    /// For an indexed per-body output (`D_xz_1`, …): the body and the index of its entry in
    /// [`capsule_lbm::interface::BODY_OUTPUTS`].
    pub body: Option<(usize, usize)>,
    /// The name hosts see.
    pub name: &'static str,
    /// FMI causality.
    pub causality: Causality,
    /// FMI variability.
    pub variability: Variability,
    /// Type and start value.
    pub start: Start,
    /// Unit (a name from [`UNITS`]); Real variables only.
    pub unit: Option<&'static str>,
    /// When the value means "the scene's default" (parameters).
    pub default_rule: DefaultRule,
    /// The scene JSON key the parameter feeds (None for inputs, outputs, `trace_path`, and
    /// the domain lengths, which feed `domain` together).
    pub scene_key: Option<&'static str>,
    /// For a person: the whole description of a variable that feeds no scene key; for one
    /// that does, what the FMU adds to the key's own doc (empty: nothing).
    pub description: &'static str,
}

impl Var {
    /// Value reference.
    pub fn vr(&self) -> u32 {
        self.vr
    }

    /// Index in ModelVariables (1-based).
    pub fn index(&self) -> usize {
        self.vr as usize + 1
    }

    /// The description modelDescription.xml gives: for a parameter that feeds a scene key,
    /// the key's doc, choices and allowed range from the core's `SCENE_KEYS`, and which value
    /// means "the scene's default" ([`DefaultRule`]); otherwise [`Var::description`].
    pub fn describe(&self) -> String {
        let Some(key) = self.scene_key.and_then(capsule_lbm::interface::scene_key) else {
            return self.description.to_string();
        };
        let mut text = key.doc.to_string();
        if let capsule_lbm::interface::KeyType::Choice(choices) = key.ty {
            let quoted: Vec<String> = choices.iter().map(|c| format!("\"{c}\"")).collect();
            text += &format!(": {}", quoted.join(", "));
        }
        if !key.range.is_empty() {
            text += &format!("; allowed {}", key.range);
        }
        let unset = match (self.default_rule, self.start) {
            (Never, _) => None,
            (Zero, Start::String(_)) => Some("\"\""),
            (Zero, _) => Some("0"),
            (Negative, _) => Some("< 0"),
        };
        if let Some(unset) = unset {
            text += &format!("; {unset} = the scene's default ({})", key.default);
        }
        if !self.description.is_empty() {
            text += &format!("; {}", self.description);
        }
        text
    }

    /// Base type.
    pub fn ty(&self) -> Type {
        match self.start {
            Start::Real(_) | Start::RealOutput => Type::Real,
            Start::Integer(_) | Start::IntegerOutput => Type::Integer,
            Start::String(_) => Type::String,
        }
    }
}

/// Units used by the variables: `(name, description)`. Lattice units are not SI, so they
/// carry no BaseUnit; `rad` has its SI base unit.
pub const UNITS: &[(&str, &str)] = &[
    ("dx", "lattice spacing (length unit of the lattice)"),
    ("dx2/dt", "lattice viscosity unit, lattice spacing squared per lattice step"),
    ("dx/dt", "lattice velocity unit, lattice spacing per lattice step"),
    ("rad", "radian"),
];

use Causality::*;
use DefaultRule::*;
use Variability::*;
use capsule_lbm::interface::{BODY_OUTPUTS, FMU_BODY_SLOTS, INPUTS, OUTPUTS};
use std::sync::LazyLock;

const fn param(
    id: Id,
    name: &'static str,
    start: Start,
    unit: Option<&'static str>,
    rule: DefaultRule,
    key: Option<&'static str>,
    description: &'static str,
) -> Var {
    Var {
        id,
        vr: id as u32,
        output: None,
        body: None,
        name,
        causality: Parameter,
        variability: Fixed,
        start,
        unit,
        default_rule: rule,
        scene_key: key,
        description,
    }
}

/// The parameters and inputs; [`VARS`] appends the outputs.
const PARAMETERS_AND_INPUTS: &[Var] = &[
    param(Id::Scene, "scene", Start::String("shear"), None, Zero, Some("scene"), ""),
    param(Id::Shape, "shape", Start::String(""), None, Zero, Some("shape"), ""),
    param(Id::Radius, "radius", Start::Real(6.0), Some("dx"), Zero, Some("radius"), ""),
    param(Id::G, "G", Start::Real(0.075), None, Zero, Some("G"), ""),
    param(Id::Re, "Re", Start::Real(0.1), None, Zero, Some("Re"), ""),
    param(Id::ViscosityRatio, "viscosity_ratio", Start::Real(1.0), None, Zero, Some("viscosity_ratio"), ""),
    param(Id::CShear, "C_a", Start::Real(-1.0), None, Negative, Some("C_a"), ""),
    param(Id::CArea, "C_A", Start::Real(-1.0), None, Negative, Some("C_A"), ""),
    param(Id::CVolume, "C_V", Start::Real(-1.0), None, Negative, Some("C_V"), ""),
    param(Id::MeshLevel, "mesh_level", Start::Integer(0), None, Zero, Some("mesh_level"), ""),
    param(
        Id::Lx,
        "Lx",
        Start::Integer(0),
        None,
        Zero,
        None,
        "Domain length along x (flow direction), in dx; Lx = Ly = Lz = 0 = the scene's default domain (shear 10R x 5R x 10R, pipe 8R x 4R x 4R)",
    ),
    param(
        Id::Ly,
        "Ly",
        Start::Integer(0),
        None,
        Zero,
        None,
        "Domain length along y, in dx; 0 together with Lx and Lz = the scene's default",
    ),
    param(
        Id::Lz,
        "Lz",
        Start::Integer(0),
        None,
        Zero,
        None,
        "Domain length along z (wall-normal in shear), in dx; 0 together with Lx and Ly = the scene's default",
    ),
    param(Id::OffsetZ, "offset_z", Start::Real(0.0), None, Zero, Some("offset_z"), ""),
    param(Id::Nu, "nu", Start::Real(0.1), Some("dx2/dt"), Zero, Some("nu"), ""),
    param(
        Id::TracePath,
        "trace_path",
        Start::String(""),
        None,
        Zero,
        None,
        "MCAP trace file written from the end of initialization to fmi2Terminate; \"\" = no trace",
    ),
    Var {
        id: Id::WallVelocity,
        vr: Id::WallVelocity as u32,
        output: None,
        body: None,
        name: INPUTS[0].name,
        causality: Input,
        variability: Continuous,
        start: Start::Real(1.0),
        unit: None,
        default_rule: Never,
        scene_key: None,
        description: INPUTS[0].doc,
    },
    Var {
        id: Id::PressureDrop,
        vr: Id::PressureDrop as u32,
        output: None,
        body: None,
        name: INPUTS[1].name,
        causality: Input,
        variability: Continuous,
        // The nominal drive: a pipe scene flows unless told otherwise (in shear the input
        // has no effect; a periodic scene's nominal pressure drop is its `pressure_drop` key).
        start: Start::Real(1.0),
        unit: None,
        default_rule: Never,
        scene_key: None,
        description: INPUTS[1].doc,
    },
];

/// Parameters added after the outputs that existed when they came, so that no value
/// reference a host keeps moves; their `vr` is set by [`VARS`].
const ADDED_PARAMETERS: &[Var] = &[
    param(
        Id::Threads,
        "threads",
        Start::Integer(0),
        None,
        Zero,
        Some("threads"),
        "each instance runs its own pool of this many worker threads (give 1 when a master runs many instances at once)",
    ),
    param(Id::MembraneLaw, "membrane_law", Start::String(""), None, Zero, Some("membrane_law"), ""),
    param(Id::Ca, "Ca", Start::Real(0.0), None, Zero, Some("Ca"), "set G = 0 with neo_hookean or skalak"),
    param(Id::SkalakC, "skalak_C", Start::Real(-1.0), None, Negative, Some("skalak_C"), ""),
    param(Id::Mesh, "mesh", Start::String(""), None, Zero, Some("mesh"), ""),
    param(Id::Bending, "bending", Start::Real(0.0), None, Zero, Some("bending"), ""),
    param(Id::IbKernel, "ib_kernel", Start::String(""), None, Zero, Some("ib_kernel"), ""),
    param(
        Id::Bodies,
        "bodies_json",
        Start::String(""),
        None,
        Zero,
        Some("bodies"),
        "the key's JSON list as text, e.g. [{\"center\":[8,8,12]},{\"center\":[22,8,12]}]",
    ),
];

/// Parameters added after the per-body variables, at the end so that every earlier value
/// reference stays.
const LATE_PARAMETERS: &[Var] =
    &[param(Id::InteriorMarker, "interior_marker", Start::String(""), None, Zero, Some("interior_marker"), "")];

/// The FMU outputs (in the core's table order) that come before [`ADDED_PARAMETERS`]; later
/// outputs follow them.
const OUTPUTS_BEFORE_ADDED: usize = 9;

/// Every variable: the parameters and inputs of FMU 0.1.0, the first
/// [`OUTPUTS_BEFORE_ADDED`] outputs of the core's table that the FMU has (`Output::fmu`),
/// the [`ADDED_PARAMETERS`], the other outputs in table order, the per-body variables
/// ([`push_bodies`]), then the [`LATE_PARAMETERS`]. (An entry appended to the per-body table
/// moves the late parameters' value references; hosts read them from the model description.)
pub static VARS: LazyLock<Vec<Var>> = LazyLock::new(|| {
    let mut vars = PARAMETERS_AND_INPUTS.to_vec();
    for (n, (i, o)) in OUTPUTS.iter().enumerate().filter(|(_, o)| o.fmu).enumerate() {
        if n == OUTPUTS_BEFORE_ADDED {
            push_added(&mut vars);
        }
        vars.push(Var {
            id: Id::Output,
            vr: vars.len() as u32,
            output: Some(i),
            body: None,
            name: o.name,
            causality: Output,
            variability: Continuous,
            start: Start::RealOutput,
            unit: o.unit,
            default_rule: Never,
            scene_key: None,
            description: o.doc,
        });
    }
    if !vars.iter().any(|v| v.id == Id::Mesh) {
        push_added(&mut vars);
    }
    push_bodies(&mut vars);
    for p in LATE_PARAMETERS {
        vars.push(Var { vr: vars.len() as u32, ..*p });
    }
    vars
});

/// Appends the Integer output `body_count`, then for each entry of [`BODY_OUTPUTS`] in table
/// order its indexed scalars for bodies 1 to [`FMU_BODY_SLOTS`] − 1 (`D_xz_1` … `D_xz_7`,
/// `inclination_1` …); body 0 is the plain output. Entry-major order keeps every value
/// reference when an entry is appended to the table.
fn push_bodies(vars: &mut Vec<Var>) {
    vars.push(Var {
        id: Id::BodyCount,
        vr: vars.len() as u32,
        output: None,
        body: None,
        name: "body_count",
        causality: Output,
        variability: Discrete,
        start: Start::IntegerOutput,
        unit: None,
        default_rule: Never,
        scene_key: None,
        description: "Number of bodies in the scene (the indexed outputs D_xz_k, ... of bodies k >= body_count read 0)",
    });
    for (k, bo) in BODY_OUTPUTS.iter().enumerate() {
        for body in 1..FMU_BODY_SLOTS {
            let leak = |s: String| -> &'static str { Box::leak(s.into_boxed_str()) };
            vars.push(Var {
                id: Id::Output,
                vr: vars.len() as u32,
                output: None,
                body: Some((body, k)),
                name: leak(format!("{}_{body}", bo.name)),
                causality: Output,
                variability: Continuous,
                start: Start::RealOutput,
                unit: bo.unit,
                default_rule: Never,
                scene_key: None,
                description: leak(format!("Body {body}: {} (0 when the scene has {body} bodies or fewer)", bo.doc)),
            });
        }
    }
}

/// Appends [`ADDED_PARAMETERS`] with their value references.
fn push_added(vars: &mut Vec<Var>) {
    for p in ADDED_PARAMETERS {
        vars.push(Var { vr: vars.len() as u32, ..*p });
    }
}

/// The position in [`VARS`] (the value reference) of the parameter or input `id`.
pub fn slot(id: Id) -> usize {
    VARS.iter().position(|v| v.id == id && id != Id::Output).expect("every Id but Output has one variable")
}

/// The variable with value reference `vr`.
pub fn by_vr(vr: u32) -> Option<&'static Var> {
    VARS.get(vr as usize)
}

/// The variable called `name`.
pub fn by_name(name: &str) -> Option<&'static Var> {
    VARS.iter().find(|v| v.name == name)
}

/// DefaultExperiment: `(startTime, stopTime, stepSize)` in scene time t* (t*Gamma in shear,
/// t*u_mean/D in the pipe).
pub const DEFAULT_EXPERIMENT: (f64, f64, f64) = (0.0, 2.0, 0.1);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn value_reference_is_the_position() {
        for (i, v) in VARS.iter().enumerate() {
            assert_eq!(v.vr as usize, i, "{} is at position {i}", v.name);
            if (v.id as usize) < Id::Output as usize {
                assert_eq!(v.id as usize, i, "{}: Id as usize is its value reference", v.name);
            }
            if v.id != Id::Output {
                assert_eq!(slot(v.id), i, "{}", v.name);
            }
        }
        assert_eq!(PARAMETERS_AND_INPUTS.len(), Id::Output as usize, "outputs come after 0.1.0's parameters");
    }

    #[test]
    fn parameter_descriptions_come_from_the_scene_keys() {
        for v in VARS.iter() {
            let text = v.describe();
            println!("{}: {text}", v.name);
            assert!(!text.is_empty(), "{} has no description", v.name);
            if let Some(key) = v.scene_key {
                let key = capsule_lbm::interface::scene_key(key).unwrap_or_else(|| panic!("{key} is not a scene key"));
                assert!(text.starts_with(key.doc) && text.contains(key.range), "{}: {text}", v.name);
                assert!(text.contains(&format!("the scene's default ({})", key.default)), "{}: {text}", v.name);
            }
        }
        let c_a = by_name("C_a").unwrap().describe();
        assert!(c_a.contains("; allowed [0, 1e4]; < 0 = the scene's default (paper law: shear 1, pipe 0.01;"), "{c_a}");
    }

    #[test]
    fn later_parameters_follow_the_outputs() {
        assert_eq!(by_name("threads").map(|v| (v.vr, v.causality)), Some((27, Parameter)));
        assert_eq!(VARS.iter().position(|v| v.causality == Output), Some(18));
        let before_bodies = VARS.iter().take(35).rposition(|v| v.causality != Output);
        assert_eq!(before_bodies, Some(34), "bodies_json, the last parameter before the per-body outputs");
        let late = VARS.len() - LATE_PARAMETERS.len();
        assert!(VARS[late..].iter().all(|v| v.causality == Parameter));
        assert_eq!(VARS[late].name, "interior_marker");
        assert!(VARS[18..27].iter().all(|v| v.causality == Output && v.body.is_none()));
    }

    #[test]
    fn output_value_references_are_stable() {
        // Hosts keep value references; the outputs of FMU 0.1.0 keep theirs.
        let old = [
            "D_xz",
            "inclination",
            "centroid_x",
            "centroid_y",
            "centroid_z",
            "area",
            "volume",
            "max_velocity",
            "volume_added",
        ];
        for (k, name) in old.iter().enumerate() {
            assert_eq!(by_name(name).map(|v| v.vr), Some(18 + k as u32), "{name}");
        }
        let added = ["threads", "membrane_law", "Ca", "skalak_C", "mesh", "bending", "ib_kernel", "bodies_json"];
        for (k, name) in added.iter().enumerate() {
            assert_eq!(by_name(name).map(|v| v.vr), Some(27 + k as u32), "{name}");
        }
    }

    #[test]
    fn body_slots_follow_the_parameters_in_entry_major_order() {
        let count = by_name("body_count").expect("body_count");
        let first = count.vr as usize + 1;
        assert_eq!((count.vr, count.ty(), count.causality), (35, Type::Integer, Output));
        let slots = FMU_BODY_SLOTS - 1;
        assert_eq!(VARS.len(), first + slots * BODY_OUTPUTS.len() + LATE_PARAMETERS.len());
        for (k, bo) in BODY_OUTPUTS.iter().enumerate() {
            for body in 1..FMU_BODY_SLOTS {
                let v = by_name(&format!("{}_{body}", bo.name)).expect("indexed output");
                assert_eq!(v.vr as usize, first + k * slots + body - 1, "{}", v.name);
                assert_eq!((v.body, v.unit, v.ty()), (Some((body, k)), bo.unit, Type::Real), "{}", v.name);
            }
        }
        assert_eq!(by_name("D_xz_1").map(|v| v.vr as usize), Some(first));
        assert!(by_name(&format!("D_xz_{FMU_BODY_SLOTS}")).is_none());
    }

    #[test]
    fn names_are_unique_and_found() {
        for v in VARS.iter() {
            assert_eq!(by_name(v.name).map(|w| w.id), Some(v.id));
            assert_eq!(by_vr(v.vr()).map(|w| w.name), Some(v.name));
        }
        assert!(by_vr(VARS.len() as u32).is_none());
    }

    #[test]
    fn units_are_defined_and_only_on_reals() {
        for v in VARS.iter() {
            if let Some(u) = v.unit {
                assert!(UNITS.iter().any(|(n, _)| *n == u), "{}: unit {u} undefined", v.name);
                assert_eq!(v.ty(), Type::Real, "{}: FMI 2.0 units are for Real variables", v.name);
            }
        }
    }

    #[test]
    fn every_scene_key_is_a_scene_config_key() {
        // A key the scene rejects would make every instance fail; SceneConfig denies unknown keys.
        for v in VARS.iter().filter_map(|v| v.scene_key) {
            let json = match v {
                "scene" => r#"{"scene":"shear"}"#.to_string(),
                "shape" => r#"{"shape":"sphere"}"#.to_string(),
                "mesh_level" => r#"{"mesh_level":2}"#.to_string(),
                "threads" => r#"{"threads":1}"#.to_string(),
                "membrane_law" => r#"{"membrane_law":"skalak"}"#.to_string(),
                "mesh" => r#"{"mesh":"icosahedral"}"#.to_string(),
                "ib_kernel" => r#"{"ib_kernel":"peskin4"}"#.to_string(),
                "interior_marker" => r#"{"interior_marker":"phase_field"}"#.to_string(),
                "bodies" => r#"{"bodies":[{"center":[8,8,8]}]}"#.to_string(),
                k => format!(r#"{{"{k}":0.5}}"#),
            };
            capsule_lbm::SceneConfig::from_json(Some(&json)).unwrap_or_else(|e| panic!("{v}: {e}"));
        }
    }
}
