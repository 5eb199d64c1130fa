//! The scene keys: name, type, unit, default, allowed range and meaning of every key of a
//! scene file ([`crate::SceneConfig`]). `docs/scenes.md`, the README key table and the CLI's
//! `--set KEY=VALUE` parsing come from [`SCENE_KEYS`]; a test checks that it names exactly the
//! keys the parser accepts.

/// The JSON type of a key's value.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum KeyType {
    /// A number.
    Number,
    /// A whole number ≥ 0.
    Integer,
    /// `true` or `false`.
    Bool,
    /// One of the listed strings.
    Choice(&'static [&'static str]),
    /// `[x, y, z]` numbers.
    Vector,
    /// `[x, y, z]` whole numbers.
    IntVector,
    /// A list of objects, each with the listed keys.
    ObjectList(&'static [&'static str]),
}

impl KeyType {
    /// The type as the docs write it.
    pub fn describe(self) -> String {
        match self {
            KeyType::Number => "number".into(),
            KeyType::Integer => "integer".into(),
            KeyType::Bool => "bool".into(),
            KeyType::Choice(c) => c.iter().map(|s| format!("\"{s}\"")).collect::<Vec<_>>().join(" \\| "),
            KeyType::Vector => "[number; 3]".into(),
            KeyType::IntVector => "[integer; 3]".into(),
            KeyType::ObjectList(keys) => format!("[{{{}}}, ...]", keys.join(", ")),
        }
    }
}

/// One key of a scene file.
#[derive(Clone, Copy, Debug)]
pub struct SceneKey {
    /// The key as written in JSON.
    pub name: &'static str,
    /// Its value's type.
    pub ty: KeyType,
    /// Unit (`None`: dimensionless or not a quantity).
    pub unit: Option<&'static str>,
    /// The value used when the key is left out.
    pub default: &'static str,
    /// The values the pre-flight accepts.
    pub range: &'static str,
    /// Meaning.
    pub doc: &'static str,
}

const fn key(
    name: &'static str,
    ty: KeyType,
    unit: Option<&'static str>,
    default: &'static str,
    range: &'static str,
    doc: &'static str,
) -> SceneKey {
    SceneKey { name, ty, unit, default, range, doc }
}

use KeyType::*;

/// Every scene key, in the order of the docs.
pub const SCENE_KEYS: &[SceneKey] = &[
    key(
        "scene",
        Choice(&["shear", "pipe", "periodic"]),
        None,
        "\"shear\"",
        "",
        "Flow problem: walls at z = 0 and Lz moving at -u_w and +u_w; a square duct driven by a pressure drop; or periodic in every direction",
    ),
    key(
        "domain",
        IntVector,
        Some("dx"),
        "shear 10R x 5R x 10R; pipe 8R x 4R x 4R; periodic 32^3",
        "each 4..4096; pipe Ly = Lz",
        "Domain lengths [Lx, Ly, Lz]",
    ),
    key(
        "Re",
        Number,
        None,
        "shear 0.025; pipe 0.71",
        "(0, 1e4]; at most 1e7 lattice steps per t*",
        "Reynolds number: shear Gamma R^2/nu, pipe H u_mean/nu (instead of `wall_velocity` / `pressure_drop`)",
    ),
    key(
        "nu",
        Number,
        Some("dx2/dt"),
        "shear 0.1; pipe 0.2; periodic 0.5",
        "(0, 0.4] shear, (0, 0.3] pipe, (0, 0.75] periodic; with a body, small enough an error of the scheme's k^4 dissipation at the body's scale (<= +50 %)",
        "Viscosity mu_A of the outer fluid",
    ),
    key(
        "viscosity_ratio",
        Number,
        None,
        "1",
        "(0, nu_max/nu]",
        "eta = mu_B/mu_A of the inner (fluid B) to the outer fluid",
    ),
    key(
        "interior_marker",
        Choice(&["membrane", "phase_field"]),
        None,
        "\"membrane\"",
        "any",
        "What marks fluid B when eta != 1: the membranes, read at each step, or the paper's order parameter phi (its drop dissolves in long runs, docs/results.md 12e)",
    ),
    key(
        "phase_field",
        Choice(&["auto", "on", "off"]),
        None,
        "\"auto\"",
        "\"off\" not with eta != 1 and interior_marker \"phase_field\"",
        "Whether phi is computed: auto = exactly when phi marks fluid B; on = also as an output",
    ),
    key(
        "wall_velocity",
        Number,
        Some("dx/dt"),
        "from `Re`",
        "[0, 0.1 + 0.5 nu]; at most 1e7 lattice steps per t*",
        "Shear: wall speed u_w (instead of `Re`)",
    ),
    key(
        "pressure_drop",
        Number,
        None,
        "from `Re`; periodic 0",
        "[0, 1e3]; pipe: at most 1e7 lattice steps per t*",
        "Pipe and periodic: pressure drop over Lx (instead of `Re`)",
    ),
    key(
        "shape",
        Choice(&["sphere", "biconcave", "none"]),
        None,
        "\"sphere\" (periodic: \"none\")",
        "",
        "The body's initial, stress-free shape (biconcave: the Evans-Fung disk)",
    ),
    key(
        "radius",
        Number,
        Some("dx"),
        "shear 12; pipe 16",
        "[1, 1e4]; clears walls by 2 dx",
        "Body radius R (also the length scale of `Re` in shear)",
    ),
    key(
        "mesh_level",
        Integer,
        None,
        "mean edge <= 1.5 dx",
        "1..7",
        "Subdivision n of the membrane mesh: octahedral 8 * 4^n triangles (n = 3 is the paper's 258 vertices); icosahedral 20 k^2 with k = round(2^n sqrt(0.4)) (n = 3: 252 vertices)",
    ),
    key(
        "mesh",
        Choice(&["octahedral", "icosahedral"]),
        None,
        "\"octahedral\"",
        "",
        "Unit-sphere triangulation of the membrane: the paper's subdivided octahedron, or a geodesic icosahedron (more even edges)",
    ),
    key(
        "G",
        Number,
        None,
        "shear 0.075; pipe from `K1`",
        "(0, 1e6]; K1 below the explicit-coupling limit; paper law only",
        "Dimensionless modulus: shear mu Gamma R/K1, pipe mu u_mean/K1 (instead of `K1`)",
    ),
    key(
        "K1",
        Number,
        None,
        "pipe 1.5e-5; periodic 1e-3",
        "(0, 1e3]; below the explicit-coupling limit; paper law only",
        "Spring modulus K1 = K_m/l_m0^2 (instead of `G`)",
    ),
    key(
        "C_a",
        Number,
        None,
        "paper law: shear 1, pipe 0.01; neo_hookean, skalak 0",
        "[0, 1e4]",
        "Local-area coefficient K^a over the mean spring constant (finite-element laws: of a paper network with the same G_s)",
    ),
    key(
        "C_A",
        Number,
        None,
        "paper law 1; neo_hookean, skalak 0",
        "[0, 1e4]",
        "Total-area coefficient K^A over the mean spring constant",
    ),
    key("C_V", Number, None, "1", "[0, 1e4]", "Volume coefficient K^V over the mean spring constant"),
    key(
        "membrane_law",
        Choice(&["paper", "neo_hookean", "skalak"]),
        None,
        "\"paper\"",
        "neo_hookean, skalak: shear and pipe scenes",
        "In-plane law: the paper's springs (set by `G` or `K1`), or neo-Hookean or Skalak strain energy on linear triangles (set by `Ca`)",
    ),
    key(
        "Ca",
        Number,
        None,
        "shear 0.1; pipe 1",
        "(0, 1e6]; neo_hookean and skalak only; G_s below the explicit-coupling limit",
        "Capillary number: shear mu Gamma R/G_s, pipe mu u_mean/G_s, with G_s the surface shear modulus (instead of `G`)",
    ),
    key(
        "skalak_C",
        Number,
        None,
        "1",
        "[0, 1e6]; skalak only",
        "Skalak area coefficient C: area-dilation modulus (1 + 2C) G_s",
    ),
    key(
        "bending",
        Number,
        None,
        "0 (off)",
        "[0, 1e3]; kappa_B below the explicit-coupling limit",
        "Helfrich bending modulus kappa_B/(G_s R^2), G_s the law's surface shear modulus (the paper law's derived one); 0 = no bending term",
    ),
    key(
        "offset_z",
        Number,
        None,
        "0",
        "[-1, 1]; pipe only",
        "Pipe: initial offset Z0 = (z_c0 - H/2)/(H/2) of the body's centre",
    ),
    key(
        "disk_axis",
        Choice(&["x", "y", "z"]),
        None,
        "shear \"z\"; pipe \"x\"",
        "",
        "Symmetry axis of the biconcave disk",
    ),
    key("initial_velocity", Vector, Some("dx/dt"), "[0, 0, 0]", "each [-1, 1]; periodic only", "Uniform initial flow"),
    key(
        "equilibration_steps",
        Integer,
        None,
        "0 (200 with the phase field)",
        "0..1e7",
        "Lattice steps at rest before the drive starts",
    ),
    key("threads", Integer, None, "all cores", "1..256", "Worker threads (results do not depend on it)"),
    key(
        "memory_limit_mib",
        Integer,
        Some("MiB"),
        "$CAPSULE_LBM_MEMORY_LIMIT_MIB, else half of MemAvailable",
        "1..1e9",
        "Largest memory estimate a scene may have (`capsule-lbm scene --derived` prints it); larger scenes are refused before anything is allocated",
    ),
    key(
        "coupling_velocity",
        Choice(&["streamed", "paper", "half"]),
        None,
        "\"streamed\"",
        "",
        "Velocity the membrane particles move with: u + F (what the scheme streams), u of the paper's Eq. (2.14), or u + F/2 (pre-flight limit: the paper's)",
    ),
    key(
        "ib_kernel",
        Choice(&["trilinear", "peskin3", "peskin4"]),
        None,
        "\"trilinear\"",
        "",
        "Kernel that interpolates the velocity to the membrane and spreads its force (2, 3 or 4 nodes per axis: the paper's, Roma et al. 1999, Peskin 2002)",
    ),
    key(
        "volume_correction",
        Bool,
        None,
        "true",
        "",
        "Restore V0 after each particle move (cancels the coupling's volume leak; the amount is the output `volume_added`)",
    ),
    key(
        "bodies",
        ObjectList(&[
            "shape",
            "radius",
            "mesh_level",
            "mesh",
            "membrane_law",
            "G",
            "K1",
            "Ca",
            "skalak_C",
            "C_a",
            "C_A",
            "C_V",
            "bending",
            "disk_axis",
            "center",
        ]),
        None,
        "one body from the top-level keys",
        "1..1024 bodies; each clears the walls by 2 dx; bounding spheres (radius R) may not overlap; center each [0, L]",
        "Several bodies: each entry's keys override the top-level ones for that body (center in dx, default the domain centre); the first body sets the default domain and the scales of Re, G and t*",
    ),
    key(
        "contact_strength",
        Number,
        None,
        "half the largest stable value with 2+ bodies; off with one",
        "[0, the explicit coupling's limit n_c eps/r_c <= K1 limit]; 0 = off",
        "Force eps of the soft repulsion eps (1 - r/r_c) between vertices of different bodies and from the walls",
    ),
    key(
        "contact_range",
        Number,
        Some("dx"),
        "1.5",
        "[0.5, 4]; only with contact on",
        "Range r_c of the contact repulsion (distance from another body's vertex, or from the plane 1 dx inside a wall)",
    ),
    key(
        "precision",
        Choice(&["f64", "f32"]),
        None,
        "\"f64\"",
        "",
        "Floating-point type of the fluid fields (membrane and outputs stay f64)",
    ),
];

/// The key called `name`.
pub fn scene_key(name: &str) -> Option<&'static SceneKey> {
    SCENE_KEYS.iter().find(|k| k.name == name)
}

/// The scene key closest to `name` (edit distance, ignoring case), if it is within a third
/// of the name's length (at least 1): the hint of an unknown-key message.
pub fn nearest_scene_key(name: &str) -> Option<&'static str> {
    nearest(name, SCENE_KEYS.iter().map(|k| k.name))
}

/// As [`nearest_scene_key`], among the keys of a `bodies` entry.
pub fn nearest_body_key(name: &str) -> Option<&'static str> {
    match scene_key("bodies").map(|k| k.ty) {
        Some(KeyType::ObjectList(keys)) => nearest(name, keys.iter().copied()),
        _ => None,
    }
}

fn nearest(name: &str, keys: impl Iterator<Item = &'static str>) -> Option<&'static str> {
    let name: Vec<char> = name.to_lowercase().chars().collect();
    if name.len() > 64 {
        return None;
    }
    let distance = |key: &str| {
        let key: Vec<char> = key.to_lowercase().chars().collect();
        let mut row: Vec<usize> = (0..=key.len()).collect();
        for (i, a) in name.iter().enumerate() {
            let mut diagonal = row[0];
            row[0] = i + 1;
            for (j, b) in key.iter().enumerate() {
                let next = (diagonal + usize::from(a != b)).min(row[j] + 1).min(row[j + 1] + 1);
                diagonal = row[j + 1];
                row[j + 1] = next;
            }
        }
        row[key.len()]
    };
    let (best, d) = keys.map(|k| (k, distance(k))).min_by_key(|&(_, d)| d)?;
    (d <= (name.len() / 3).max(1)).then_some(best)
}

/// `text` (a scene file) with `KEY=VALUE` overrides applied: each value is read as JSON, and
/// a bare word that is not JSON as a string (`--set shape=biconcave`). Empty `text` stands for
/// the embedded default scene. A key that is not a scene key is refused by name; the result is
/// validated like any scene file.
pub fn with_overrides(text: &str, overrides: &[String]) -> crate::error::Result<String> {
    let text = if text.trim().is_empty() { crate::config::EMBEDDED_DEFAULT } else { text };
    let mut scene: serde_json::Map<String, serde_json::Value> = serde_json::from_str(text)
        .map_err(|e| crate::error::Error::invalid(format!("scene JSON: {e} (a scene is a JSON object)")))?;
    for o in overrides {
        let (key, value) = o
            .split_once('=')
            .ok_or_else(|| crate::error::Error::invalid(format!("override {o:?} is not KEY=VALUE (e.g. G=0.3)")))?;
        let key = key.trim();
        if scene_key(key).is_none() {
            let hint = nearest_scene_key(key).map_or(String::new(), |k| format!("did you mean `{k}`? "));
            return Err(crate::error::Error::invalid(crate::config::fit_message(&format!(
                "override `{key}` is not a scene key ({hint}every key: docs/scenes.md)"
            ))));
        }
        let v = serde_json::from_str(value.trim()).unwrap_or_else(|_| serde_json::Value::String(value.trim().into()));
        scene.insert(key.to_string(), v);
    }
    Ok(serde_json::Value::Object(scene).to_string())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::SceneConfig;

    /// A config with every key set serialises to exactly the table's keys.
    #[test]
    fn table_names_every_key_the_parser_takes() {
        let all = SceneConfig {
            domain: Some([8, 8, 8]),
            re: Some(1.0),
            nu: Some(0.1),
            viscosity_ratio: Some(1.0),
            interior_marker: Some(Default::default()),
            wall_velocity: Some(0.0),
            pressure_drop: Some(0.0),
            shape: Some(crate::config::ShapeKind::Sphere),
            radius: Some(1.0),
            mesh_level: Some(1),
            mesh: Some(Default::default()),
            membrane_law: Some(Default::default()),
            ca: Some(1.0),
            skalak_c: Some(1.0),
            bending: Some(1.0),
            g: Some(1.0),
            k1: Some(1.0),
            c_a: Some(1.0),
            c_area: Some(1.0),
            c_v: Some(1.0),
            offset_z: Some(0.0),
            disk_axis: Some(crate::config::AxisName::X),
            initial_velocity: Some([0.0; 3]),
            equilibration_steps: Some(0),
            threads: Some(1),
            memory_limit_mib: Some(1024),
            coupling_velocity: Some(Default::default()),
            ib_kernel: Some(Default::default()),
            volume_correction: Some(true),
            precision: crate::config::Precision::F32,
            bodies: Some(vec![Default::default()]),
            contact_strength: Some(0.0),
            contact_range: Some(1.5),
            ..Default::default()
        };
        let json = serde_json::to_value(&all).unwrap();
        let mut theirs: Vec<&str> = json.as_object().unwrap().keys().map(String::as_str).collect();
        let mut ours: Vec<&str> = SCENE_KEYS.iter().map(|k| k.name).collect();
        theirs.sort_unstable();
        ours.sort_unstable();
        assert_eq!(ours, theirs);
        for k in SCENE_KEYS {
            assert!(scene_key(k.name).is_some() && k.doc.is_ascii(), "{}", k.name);
        }
    }

    /// A body entry with every key set serialises to exactly the keys `bodies` lists.
    #[test]
    fn body_keys_are_the_entries_keys() {
        use crate::config::{AxisName, BodyConfig, ShapeKind};
        let all = BodyConfig {
            shape: Some(ShapeKind::Sphere),
            radius: Some(1.0),
            mesh_level: Some(1),
            mesh: Some(Default::default()),
            membrane_law: Some(Default::default()),
            ca: Some(1.0),
            skalak_c: Some(1.0),
            g: Some(1.0),
            k1: Some(1.0),
            c_a: Some(1.0),
            c_area: Some(1.0),
            c_v: Some(1.0),
            bending: Some(0.0),
            disk_axis: Some(AxisName::X),
            center: Some([0.0; 3]),
        };
        let json = serde_json::to_value(&all).unwrap();
        let mut theirs: Vec<&str> = json.as_object().unwrap().keys().map(String::as_str).collect();
        let Some(KeyType::ObjectList(keys)) = scene_key("bodies").map(|k| k.ty) else { panic!("bodies is a list") };
        let mut ours = keys.to_vec();
        theirs.sort_unstable();
        ours.sort_unstable();
        assert_eq!(ours, theirs);
        for k in keys.iter().filter(|&&k| k != "center") {
            assert!(scene_key(k).is_some(), "{k} is also a top-level key");
        }
    }
}
