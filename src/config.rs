//! Scene files: the JSON a user writes ([`SceneConfig`]), its validation, and the resolved
//! [`Scene`] with every derived number (grid, drive, elastic modulus, time scale).
//!
//! Every key, its default and its range is declared once in [`crate::interface::SCENE_KEYS`]
//! (`docs/scenes.md` is generated from it).

pub use crate::coupling::{CouplingVelocity, IbKernel};
use crate::error::{Error, Result, short, try_with_capacity};
use crate::grid::{Boundary, Grid};
use crate::limits::{MAX_EQUILIBRATION_STEPS, MAX_STEPS_PER_TIME};
pub use crate::limits::{
    MAX_VISCOSITY_ERROR, NU_MAX, k1_limit, k1_limit_formula, nu_max, speed_limit, stiffness_equivalent_k1,
};
use crate::limits::{check_bending_stiffness, check_inner_viscosity, check_viscosity_accuracy, check_viscosity_ratio};
use crate::membrane::effective::edge_area_ratio;
use crate::membrane::{Law, Mesh, MeshKind};
pub use crate::real::Precision;
use serde::{Deserialize, Serialize};

/// Default μ of a scene kind: below the walled limits with a margin.
fn default_nu(kind: SceneKind) -> f64 {
    match kind {
        SceneKind::Periodic => 0.5,
        SceneKind::Shear => 0.1,
        SceneKind::Pipe => 0.2,
    }
}

/// u_max/ū of fully developed flow in a square duct (series solution: 0.073671/0.035144).
pub const DUCT_PEAK_TO_MEAN: f64 = 0.073671 / 0.035144;
/// ū = DUCT_MEAN · H² G/μ for a square duct of side H under pressure gradient G.
pub const DUCT_MEAN: f64 = 0.035144;

/// The flow problem.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum SceneKind {
    /// Walls at z = 0 and L_z moving at −u_w and +u_w; x and y periodic (§3.1).
    #[default]
    Shear,
    /// A square pipe: walls on y and z, periodic in x, driven by a pressure drop (§3.2).
    Pipe,
    /// Periodic in every direction (tests).
    Periodic,
}

impl SceneKind {
    /// The number of axes with walls: 1 in shear, 2 in the pipe, 0 periodic.
    pub fn walled_axes(self) -> usize {
        match self {
            SceneKind::Shear => 1,
            SceneKind::Pipe => 2,
            SceneKind::Periodic => 0,
        }
    }
}

/// Whether the order parameter φ is computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum PhaseMode {
    /// On exactly when the viscosity ratio is not 1 (when φ can change the flow).
    #[default]
    Auto,
    /// Always on (φ as an output).
    On,
    /// Always off; refused when η ≠ 1.
    Off,
}

/// What marks fluid B, the bodies' contents, when η ≠ 1.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum InteriorMarker {
    /// The membranes, read at every step ([`crate::interior`]).
    #[default]
    Membrane,
    /// The order parameter φ of the paper's two-phase model, §2.3.
    PhaseField,
}

/// The body's initial (and stress-free) shape.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ShapeKind {
    /// A sphere of radius R.
    Sphere,
    /// The Evans–Fung biconcave disk of radius R.
    Biconcave,
    /// No body (fluid only).
    None,
}

/// The membrane's in-plane law, as a scene names it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum MembraneLaw {
    /// The paper's springs and area terms, Eqs. (2.1)–(2.2), set by `G` or `K1`.
    #[default]
    Paper,
    /// Neo-Hookean strain energy on linear triangles, set by `Ca`.
    NeoHookean,
    /// Skalak strain energy on linear triangles, set by `Ca` and `skalak_C`.
    Skalak,
}

impl MembraneLaw {
    /// The name in scene files.
    pub fn name(self) -> &'static str {
        match self {
            MembraneLaw::Paper => "paper",
            MembraneLaw::NeoHookean => "neo_hookean",
            MembraneLaw::Skalak => "skalak",
        }
    }
}

/// A coordinate axis in scene files.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum AxisName {
    /// x
    X,
    /// y
    Y,
    /// z
    Z,
}

/// A scene file as written by a user. Unknown keys are rejected.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
#[allow(missing_docs)]
pub struct SceneConfig {
    pub scene: SceneKind,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub domain: Option<[usize; 3]>,
    #[serde(rename = "Re", skip_serializing_if = "Option::is_none")]
    pub re: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub nu: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub viscosity_ratio: Option<f64>,
    pub phase_field: PhaseMode,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub interior_marker: Option<InteriorMarker>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wall_velocity: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pressure_drop: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub shape: Option<ShapeKind>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mesh_level: Option<u32>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mesh: Option<MeshKind>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub membrane_law: Option<MembraneLaw>,
    #[serde(rename = "Ca", skip_serializing_if = "Option::is_none")]
    pub ca: Option<f64>,
    #[serde(rename = "skalak_C", skip_serializing_if = "Option::is_none")]
    pub skalak_c: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bending: Option<f64>,
    #[serde(rename = "G", skip_serializing_if = "Option::is_none")]
    pub g: Option<f64>,
    #[serde(rename = "K1", skip_serializing_if = "Option::is_none")]
    pub k1: Option<f64>,
    #[serde(rename = "C_a", skip_serializing_if = "Option::is_none")]
    pub c_a: Option<f64>,
    #[serde(rename = "C_A", skip_serializing_if = "Option::is_none")]
    pub c_area: Option<f64>,
    #[serde(rename = "C_V", skip_serializing_if = "Option::is_none")]
    pub c_v: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub offset_z: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub disk_axis: Option<AxisName>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub initial_velocity: Option<[f64; 3]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub equilibration_steps: Option<u64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub threads: Option<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub memory_limit_mib: Option<u64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub coupling_velocity: Option<CouplingVelocity>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ib_kernel: Option<IbKernel>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub volume_correction: Option<bool>,
    #[serde(skip_serializing_if = "Precision::is_f64")]
    pub precision: Precision,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bodies: Option<Vec<BodyConfig>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub contact_strength: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub contact_range: Option<f64>,
}

/// One entry of the scene key `bodies`: one body's own keys. A key left out takes the scene's
/// top-level value of the same name, so the single-body keys give what the bodies share.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
#[allow(missing_docs)]
pub struct BodyConfig {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub shape: Option<ShapeKind>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mesh_level: Option<u32>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mesh: Option<MeshKind>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub membrane_law: Option<MembraneLaw>,
    #[serde(rename = "Ca", skip_serializing_if = "Option::is_none")]
    pub ca: Option<f64>,
    #[serde(rename = "skalak_C", skip_serializing_if = "Option::is_none")]
    pub skalak_c: Option<f64>,
    #[serde(rename = "G", skip_serializing_if = "Option::is_none")]
    pub g: Option<f64>,
    #[serde(rename = "K1", skip_serializing_if = "Option::is_none")]
    pub k1: Option<f64>,
    #[serde(rename = "C_a", skip_serializing_if = "Option::is_none")]
    pub c_a: Option<f64>,
    #[serde(rename = "C_A", skip_serializing_if = "Option::is_none")]
    pub c_area: Option<f64>,
    #[serde(rename = "C_V", skip_serializing_if = "Option::is_none")]
    pub c_v: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bending: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub disk_axis: Option<AxisName>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub center: Option<[f64; 3]>,
}

impl SceneConfig {
    /// This scene's keys with the body keys of `b` put over the top-level ones.
    fn overlaid(&self, b: &BodyConfig) -> SceneConfig {
        let mut c = self.clone();
        macro_rules! over {
            ($($f:ident),*) => { $( if b.$f.is_some() { c.$f = b.$f.clone(); } )* };
        }
        over!(shape, radius, mesh_level, mesh, membrane_law, ca, skalak_c, g, k1, c_a, c_area, c_v, bending, disk_axis);
        // `G`, `K1` and `Ca` fix the same modulus: the body's own choice replaces the scene's.
        if b.g.is_some() || b.k1.is_some() || b.ca.is_some() {
            (c.g, c.k1, c.ca) = (b.g, b.k1, b.ca);
        }
        if b.membrane_law.is_some_and(|l| l != MembraneLaw::Skalak) && b.skalak_c.is_none() {
            c.skalak_c = None;
        }
        c
    }
}

/// The embedded default scene: the paper's shear case G = 0.075 at R = 6, Re = 0.1 and
/// ν = 0.1, next to the scheme's fourth-order point (`src/fluid/dispersion.rs`); 3600 lattice
/// steps per t*. Its D_xz(t* = 2) = 0.2316 is 1.45 % above the R = 12 run and 1.25 % above the
/// R = 16 run at the same ν (`docs/results.md` §4).
pub const EMBEDDED_DEFAULT: &str = r#"{
  "scene": "shear",
  "radius": 6,
  "G": 0.075,
  "Re": 0.1,
  "nu": 0.1
}"#;

/// Most entries of the scene key `bodies`.
pub const MAX_BODIES: usize = 1024;

/// Longest message of a scene error, in bytes (the C ABI's smallest documented buffer is
/// twice this).
pub const MAX_MESSAGE_BYTES: usize = 256;

impl SceneConfig {
    /// Parses a scene from JSON text; `None` gives the embedded default. The text must be one
    /// JSON object (`{}` takes every key's default): empty text, arrays and other values are
    /// refused. An error names the key with its JSON path (`domain[1]`) and fits in
    /// [`MAX_MESSAGE_BYTES`].
    pub fn from_json(json: Option<&str>) -> Result<Self> {
        let text = json.unwrap_or(EMBEDDED_DEFAULT);
        let what = match text.trim_start().chars().next() {
            Some('{') => None,
            None => Some("empty text"),
            Some('[') => Some("an array"),
            Some('"') => Some("a string"),
            Some('t' | 'f') => Some("a boolean"),
            Some('n') => Some("null"),
            Some(c) if c == '-' || c.is_ascii_digit() => Some("a number"),
            Some(_) => Some("text that is not JSON"),
        };
        if let Some(what) = what {
            return Err(Error::invalid(format!(
                "scene JSON: a scene is a JSON object such as {{\"radius\": 6}} (`{{}}` takes every default), not {what}"
            )));
        }
        let mut de = serde_json::Deserializer::from_str(text);
        let config = serde_path_to_error::deserialize(&mut de).map_err(|e| {
            let path = e.path().to_string();
            scene_json_error((path != "." && path != "?").then_some(&path), &e.into_inner())
        })?;
        de.end().map_err(|e| scene_json_error(None, &e))?;
        Ok(config)
    }
}

/// The message of a JSON error at key `path` of a scene: serde's type names in the words of
/// `docs/scenes.md`, a nearby key instead of the list of every key, quoted user text clipped,
/// at most [`MAX_MESSAGE_BYTES`].
fn scene_json_error(mut path: Option<&str>, e: &serde_json::Error) -> Error {
    let mut m = e.to_string();
    for (serde, ours) in [
        ("expected f64", "expected a number"),
        ("expected u64", "expected a whole number >= 0"),
        ("expected u32", "expected a whole number >= 0"),
        ("expected usize", "expected a whole number >= 0"),
    ] {
        m = m.replace(serde, ours);
    }
    if path.is_some() && m.starts_with("trailing characters") {
        // The fixed-size arrays of a scene have three elements; serde_json stops after the third.
        m = m.replacen("trailing characters", "too many elements, expected an array of length 3", 1);
    }
    if let Some(rest) = m.strip_prefix("unknown field `")
        && let Some((name, tail)) = rest.split_once('`')
    {
        let at = tail.find(" at line ").map_or("", |i| &tail[i..]);
        // The path ends in the unknown key itself; its parent is a `bodies` entry, if any.
        path = path.and_then(|p| p.rsplit_once('.')).map(|(parent, _)| parent);
        let hint = match path {
            Some(_) => crate::interface::nearest_body_key(name),
            None => crate::interface::nearest_scene_key(name),
        };
        let hint = hint.map_or(String::new(), |k| format!("did you mean `{k}`? "));
        m = format!("unknown field `{name}` ({hint}every key: docs/scenes.md){at}");
    }
    let m = match path {
        Some(p) => format!("scene JSON, key `{}`: {m}", clip(p, 48)),
        None => format!("scene JSON: {m}"),
    };
    Error::invalid(fit_message(&clip_quoted(&m, 48)))
}

/// `s` cut to `n` characters, with "…" when cut.
fn clip(s: &str, n: usize) -> String {
    match s.char_indices().nth(n) {
        Some((i, _)) => format!("{}…", &s[..i]),
        None => s.to_string(),
    }
}

/// `m` with every run of text between quotes (`` ` `` or `"`) cut to `n` characters.
fn clip_quoted(m: &str, n: usize) -> String {
    let mut out = String::with_capacity(m.len().min(4 * MAX_MESSAGE_BYTES));
    let (mut inside, mut run) = (false, 0);
    for c in m.chars() {
        if c == '`' || c == '"' {
            inside = !inside;
            run = 0;
            out.push(c);
        } else if !inside || run < n {
            run += 1;
            out.push(c);
        } else if run == n {
            run += 1;
            out.push('…');
        }
    }
    out
}

/// `m` cut at a character boundary to [`MAX_MESSAGE_BYTES`], ending in "…" when cut.
pub(crate) fn fit_message(m: &str) -> String {
    if m.len() <= MAX_MESSAGE_BYTES {
        return m.to_string();
    }
    let mut end = MAX_MESSAGE_BYTES - '…'.len_utf8();
    while !m.is_char_boundary(end) {
        end -= 1;
    }
    format!("{}…", &m[..end])
}

/// The body of a resolved scene.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BodySpec {
    /// Initial shape.
    pub shape: ShapeKind,
    /// Radius R.
    pub radius: f64,
    /// Mesh level n.
    pub mesh_level: u32,
    /// The unit-sphere triangulation of the mesh.
    pub mesh: MeshKind,
    /// The in-plane law (with `G_s` for the finite-element laws).
    pub law: Law,
    /// Initial centre (lattice coordinates).
    pub center: [f64; 3],
    /// Axis of a biconcave disk (0, 1, 2).
    pub disk_axis: usize,
    /// K¹ = K_m/l_m0², uniform. With a finite-element law, the K¹ of a paper network with
    /// the same `G_s` on the scene's sphere mesh, `16 G_s ⟨A_e0⟩/(3 ⟨l_m0²⟩)`
    /// ([`crate::membrane::effective`]); it scales `C_a`, `C_A`, `C_V` only.
    pub k1: f64,
    /// C_a = K^a/K̄_m.
    pub c_a: f64,
    /// C_A = K^A/K̄_m.
    pub c_area: f64,
    /// C_V = K^V/K̄_m.
    pub c_v: f64,
    /// Helfrich bending modulus κ_B = `bending` · G_s R² (energy); 0 = no bending term.
    pub bending_modulus: f64,
    /// Velocity the particles move with.
    pub coupling: CouplingVelocity,
    /// Interpolation and spreading kernel.
    pub kernel: IbKernel,
    /// Whether the enclosed volume is restored to V0 after each particle move
    /// ([`crate::membrane::Membrane::restore_volume`]).
    pub volume_correction: bool,
}

/// A validated scene with every derived quantity.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Scene {
    /// The file as given.
    pub config: SceneConfig,
    /// The flow problem.
    pub kind: SceneKind,
    /// Domain lengths and boundaries.
    pub grid: Grid,
    /// μ_A.
    pub nu: f64,
    /// η.
    pub viscosity_ratio: f64,
    /// Whether φ is computed.
    pub phase_field: bool,
    /// What marks fluid B when η ≠ 1.
    pub interior_marker: InteriorMarker,
    /// Nominal wall speed u_w (shear).
    pub wall_velocity: f64,
    /// Nominal pressure drop Δp over L_x (pipe, periodic); the body force is Δp/L_x.
    pub pressure_drop: f64,
    /// Reynolds number of the scene's definition.
    pub re: f64,
    /// Shear rate Γ = 2u_w/L_z (shear) or mean speed ū (pipe), the drive's scale.
    pub drive_scale: f64,
    /// Lattice steps per unit of scene time t*.
    pub steps_per_time: f64,
    /// The bodies, in the order of `bodies` (one for the single-body keys, none without a body).
    pub bodies: Vec<BodySpec>,
    /// The short-range repulsion between membranes and walls, when it is computed.
    pub contact: Option<crate::contact::Contact>,
    /// Dimensionless modulus G of the scene's definition (NaN without a body or with a
    /// finite-element law).
    pub g: f64,
    /// Capillary number `Ca` = μΓR/G_s (shear), μū/G_s (pipe) of a finite-element law (`None`
    /// otherwise).
    pub ca: Option<f64>,
    /// Initial uniform velocity.
    pub initial_velocity: [f64; 3],
    /// Steps at rest before the drive starts.
    pub equilibration_steps: u64,
    /// Worker threads.
    pub threads: usize,
    /// Floating-point type of the fluid.
    pub precision: Precision,
}

/// Environment variable with the memory limit in MiB, used when a scene has no
/// `memory_limit_mib`.
pub const MEMORY_LIMIT_ENV: &str = "CAPSULE_LBM_MEMORY_LIMIT_MIB";

/// Memory limit when `/proc/meminfo` cannot be read: 8 GiB.
pub const FALLBACK_MEMORY_LIMIT: u64 = 8 << 30;

const MIB: u64 = 1 << 20;
/// An allowance for a trace writer's own buffers, zstd's compression context (allocated
/// in C, so not measured by `tests/scene_memory.rs`) and the chunk (see
/// [`Scene::trace_memory_estimate`]).
pub const TRACE_WRITER_BYTES: u64 = 4 * MIB;
/// Bytes per node of the traced plane y = L_y/2 while a `/slice` message is built (64
/// measured at the peak for a 96×4×96 periodic scene, tests/scene_memory.rs).
pub const TRACE_SLICE_BYTES_PER_NODE: u64 = 80;
/// Bytes per membrane vertex while a `/membrane` message is built (2923 measured at the
/// peak for mesh level 5, tests/scene_memory.rs).
pub const TRACE_MESH_BYTES_PER_VERTEX: u64 = 3072;

/// The most memory a scene may need ([`Scene::memory_estimate`]) and where that number comes
/// from, for messages.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MemoryLimit {
    /// Bytes.
    pub bytes: u64,
    /// `memory_limit_mib`, the environment variable, or half of `MemAvailable`.
    pub source: String,
}

/// The memory limit of a scene: its key `memory_limit_mib` if given, else the environment
/// variable [`MEMORY_LIMIT_ENV`] (MiB), else half of `MemAvailable` in `/proc/meminfo`, else
/// [`FALLBACK_MEMORY_LIMIT`].
pub fn memory_limit(memory_limit_mib: Option<u64>) -> Result<MemoryLimit> {
    const MAX_MIB: f64 = 1e9;
    if let Some(m) = memory_limit_mib {
        let m = check_count("memory_limit_mib", m, 1, MAX_MIB as u64)?;
        return Ok(MemoryLimit { bytes: m * MIB, source: "`memory_limit_mib`".into() });
    }
    if let Some(v) = std::env::var_os(MEMORY_LIMIT_ENV) {
        let text = v.to_string_lossy();
        return match text.trim().parse::<u64>() {
            Ok(m) if (1..=MAX_MIB as u64).contains(&m) => {
                Ok(MemoryLimit { bytes: m * MIB, source: format!("{MEMORY_LIMIT_ENV} = {m}") })
            }
            _ => Err(Error::invalid(fit_message(&format!(
                "environment variable {MEMORY_LIMIT_ENV} = {:?} is not a whole number of MiB in [1, 1e9]",
                text.chars().take(32).collect::<String>()
            )))),
        };
    }
    let available = std::fs::read_to_string("/proc/meminfo").ok().and_then(|m| {
        let line = m.lines().find(|l| l.starts_with("MemAvailable:"))?;
        let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
        Some(kib * 1024)
    });
    Ok(match available {
        Some(b) => MemoryLimit { bytes: b / 2, source: format!("half of MemAvailable, {}", human_bytes(b)) },
        None => MemoryLimit { bytes: FALLBACK_MEMORY_LIMIT, source: "/proc/meminfo unreadable: 8 GiB".into() },
    })
}

/// `bytes` in MiB or GiB to four significant digits.
fn human_bytes(bytes: u64) -> String {
    let b = bytes as f64;
    if bytes >= 1 << 30 {
        format!("{} GiB", short(format!("{:.3e}", b / (1u64 << 30) as f64).parse().unwrap_or(0.0)))
    } else {
        format!("{} MiB", short(format!("{:.3e}", b / MIB as f64).parse().unwrap_or(0.0)))
    }
}

/// Checks that `v` is finite and inside `(lo, hi)` (open) or `[lo, hi]` (closed).
fn check(name: &str, v: f64, lo: f64, hi: f64, open_lo: bool) -> Result<f64> {
    let ok = v.is_finite() && (if open_lo { v > lo } else { v >= lo }) && v <= hi;
    if ok {
        Ok(v)
    } else {
        let l = if open_lo { "(" } else { "[" };
        Err(Error::out_of_range(name, short(v), &format!("allowed {l}{}, {}]", short(lo), short(hi))))
    }
}

/// Checks that the whole number `v` is inside `[lo, hi]`; the message prints it exactly.
fn check_count(name: &str, v: u64, lo: u64, hi: u64) -> Result<u64> {
    if (lo..=hi).contains(&v) {
        Ok(v)
    } else {
        Err(Error::out_of_range(name, v, &format!("allowed [{}, {}]", short(lo as f64), short(hi as f64))))
    }
}

/// The domain of a scene without `domain`: 10R × 5R × 10R in shear, 8R × 4R × 4R in the pipe
/// (R = `radius` rounded), 32³ periodic; an error naming `radius` when an axis would pass 4096.
fn default_domain(kind: SceneKind, radius: f64) -> Result<[usize; 3]> {
    let rr = radius.round() as usize;
    let (length, longest) = match kind {
        SceneKind::Shear => ([10 * rr, 5 * rr, 10 * rr], 10),
        SceneKind::Pipe => ([8 * rr, 4 * rr, 4 * rr], 8),
        SceneKind::Periodic => return Ok([32, 32, 32]),
    };
    if length.iter().all(|&l| (4..=4096).contains(&l)) {
        return Ok(length);
    }
    let [x, y, z] = length;
    Err(Error::out_of_range(
        "radius",
        short(radius),
        &format!(
            "the default domain {x} × {y} × {z} ({longest}R long) passes 4096 per axis: give `domain`, or `radius` ≤ {}",
            4096 / longest
        ),
    ))
}

/// K¹ of the paper's law from `K1` or `G` (or the scene's default); refuses the keys of
/// the finite-element laws.
fn paper_k1(c: &SceneConfig, kind: SceneKind, scale: f64) -> Result<f64> {
    for (key, given) in [("Ca", c.ca.is_some()), ("skalak_C", c.skalak_c.is_some())] {
        if given {
            return Err(Error::invalid(format!(
                "`{key}` applies to `membrane_law` \"neo_hookean\" or \"skalak\"; the paper law takes `G` or `K1`"
            )));
        }
    }
    Ok(match (c.k1, c.g) {
        (Some(k), _) => check("K1", k, 0.0, 1e3, true)?,
        (None, Some(g)) if kind != SceneKind::Periodic => scale / check("G", g, 0.0, 1e6, true)?,
        (None, Some(_)) => return Err(Error::invalid("`G` needs a drive; the periodic scene takes `K1`")),
        (None, None) => match kind {
            SceneKind::Shear => scale / 0.075,
            SceneKind::Pipe => 1.5e-5,
            SceneKind::Periodic => 1e-3,
        },
    })
}

/// Default `Ca` of the finite-element laws: shear 0.1, pipe 1.
fn default_ca(kind: SceneKind) -> f64 {
    if kind == SceneKind::Pipe { 1.0 } else { 0.1 }
}

/// The finite-element law `name` with `G_s = scale/Ca`, and the K¹ of a paper network of the
/// same `G_s` on `sphere` (see [`BodySpec::k1`]); refuses the paper law's keys.
fn element_law(c: &SceneConfig, name: MembraneLaw, kind: SceneKind, scale: f64, sphere: &Mesh) -> Result<(f64, Law)> {
    let law = name.name();
    for (key, given) in [("G", c.g.is_some()), ("K1", c.k1.is_some())] {
        if given {
            return Err(Error::invalid(format!(
                "`{key}` sets the paper law's springs; `membrane_law` = \"{law}\" takes `Ca` = mu Gamma R/G_s (shear) or mu u_mean/G_s (pipe)"
            )));
        }
    }
    if kind == SceneKind::Periodic {
        return Err(Error::invalid(format!(
            "`membrane_law` = \"{law}\" is set by `Ca`, which needs a drive; the periodic scene takes the paper law"
        )));
    }
    let ca = check("Ca", c.ca.unwrap_or(default_ca(kind)), 0.0, 1e6, true)?;
    let shear = scale / ca;
    let law = match (name, c.skalak_c) {
        (MembraneLaw::Skalak, given) => {
            Law::Skalak { shear, c: check("skalak_C", given.unwrap_or(1.0), 0.0, 1e6, false)? }
        }
        (_, Some(_)) => return Err(Error::invalid("`skalak_C` applies to `membrane_law` = \"skalak\" only")),
        _ => Law::NeoHookean { shear },
    };
    Ok((16.0 / 3.0 * shear / edge_area_ratio(sphere), law))
}

/// `G_s` of `law`: its own, or for the paper's springs of modulus `k1` the derived
/// `(3/16) K¹ ρ` on `sphere` ([`crate::membrane::effective`]).
fn surface_shear_modulus(law: Law, k1: f64, sphere: &Mesh) -> f64 {
    law.shear_modulus().unwrap_or(3.0 / 16.0 * k1 * edge_area_ratio(sphere))
}

/// Refuses a pair of keys given together.
fn exclusive(a: (&str, bool), b: (&str, bool)) -> Result<()> {
    if a.1 && b.1 {
        return Err(Error::invalid(format!("keys `{}` and `{}` both fix the same quantity; give one", a.0, b.0)));
    }
    Ok(())
}

/// The body keys of `b` made explicit, given the way `c` (the keys that applied to it) gave
/// them: `G` or `K1` for the paper's law, `Ca` for the others.
fn explicit_body(c: &SceneConfig, b: &BodySpec, kind: SceneKind) -> BodyConfig {
    let mut e = BodyConfig {
        shape: Some(b.shape),
        mesh_level: Some(b.mesh_level),
        mesh: Some(b.mesh),
        membrane_law: Some(c.membrane_law.unwrap_or_default()),
        c_a: Some(b.c_a),
        c_area: Some(b.c_area),
        c_v: Some(b.c_v),
        bending: Some(c.bending.unwrap_or(0.0)),
        ..BodyConfig::default()
    };
    match (b.law, c.k1, c.g) {
        (Law::Springs, None, Some(g)) => e.g = Some(g),
        (Law::Springs, None, None) if kind == SceneKind::Shear => e.g = Some(0.075),
        (Law::Springs, ..) => e.k1 = Some(b.k1),
        (law, ..) => {
            e.ca = Some(c.ca.unwrap_or(default_ca(kind)));
            if let Law::Skalak { c, .. } = law {
                e.skalak_c = Some(c);
            }
        }
    }
    if b.shape == ShapeKind::Biconcave {
        e.disk_axis = Some([AxisName::X, AxisName::Y, AxisName::Z][b.disk_axis]);
    }
    e
}

impl Scene {
    /// The scene file with every key made explicit: the values this scene resolved to, given
    /// the way the user gave them (`Re` or `wall_velocity`, `G` or `K1`), so that it loads
    /// again as a scene and resolves to the same numbers, bit for bit.
    pub fn explicit_config(&self) -> SceneConfig {
        let c = &self.config;
        let kind = self.kind;
        let mut e = SceneConfig {
            scene: kind,
            domain: Some(self.grid.length),
            nu: Some(self.nu),
            viscosity_ratio: Some(self.viscosity_ratio),
            phase_field: if self.phase_field { PhaseMode::On } else { PhaseMode::Off },
            interior_marker: Some(self.interior_marker),
            equilibration_steps: Some(self.equilibration_steps),
            threads: Some(self.threads),
            memory_limit_mib: c.memory_limit_mib,
            precision: self.precision,
            ..SceneConfig::default()
        };
        match kind {
            SceneKind::Shear if c.wall_velocity.is_some() => e.wall_velocity = c.wall_velocity,
            SceneKind::Shear => e.re = Some(c.re.unwrap_or(0.025)),
            SceneKind::Pipe if c.pressure_drop.is_some() => e.pressure_drop = c.pressure_drop,
            SceneKind::Pipe => e.re = Some(c.re.unwrap_or(0.71)),
            SceneKind::Periodic => {
                e.pressure_drop = Some(self.pressure_drop);
                e.initial_velocity = Some(self.initial_velocity);
            }
        }
        e.radius = Some(c.radius.unwrap_or(if kind == SceneKind::Pipe { 16.0 } else { 12.0 }));
        let Some(b) = self.body() else {
            e.shape = Some(ShapeKind::None);
            return e;
        };
        let given = |i: usize| c.bodies.as_ref().map_or(c.clone(), |list| c.overlaid(&list[i]));
        let first = explicit_body(&given(0), b, kind);
        e.shape = first.shape;
        e.mesh_level = first.mesh_level;
        e.mesh = first.mesh;
        e.membrane_law = first.membrane_law;
        (e.g, e.k1, e.ca, e.skalak_c) = (first.g, first.k1, first.ca, first.skalak_c);
        (e.c_a, e.c_area, e.c_v, e.disk_axis) = (first.c_a, first.c_area, first.c_v, first.disk_axis);
        e.bending = first.bending;
        if kind == SceneKind::Pipe {
            e.offset_z = Some(c.offset_z.unwrap_or(0.0));
        }
        e.coupling_velocity = Some(b.coupling);
        e.ib_kernel = Some(b.kernel);
        e.volume_correction = Some(b.volume_correction);
        if c.bodies.is_some() {
            e.radius = c.radius.or(Some(b.radius));
            let entries = self.bodies.iter().enumerate().map(|(i, b)| BodyConfig {
                center: Some(b.center),
                radius: Some(b.radius),
                ..explicit_body(&given(i), b, kind)
            });
            e.bodies = Some(entries.collect());
        }
        if let Some(k) = &self.contact {
            (e.contact_strength, e.contact_range) = (Some(k.strength), Some(k.range));
        }
        e
    }

    /// The scheme's relative viscosity error at the body's scale (`k = π/R`), the quantity
    /// the pre-flight bounds by [`MAX_VISCOSITY_ERROR`], at the smallest body; `None`
    /// without a body.
    pub fn viscosity_error(&self) -> Option<f64> {
        let radius = self.bodies.iter().map(|b| b.radius).reduce(f64::min)?;
        let k = crate::fluid::dispersion::body_wavenumber(radius);
        Some(crate::fluid::dispersion::viscosity_error(self.nu, k))
    }

    /// Validates `config` and derives the scene. Errors name the key, the value and the range.
    pub fn resolve(config: SceneConfig) -> Result<Scene> {
        let c = &config;
        let kind = c.scene;
        let nu_limit = nu_max(kind.walled_axes());
        let nu = check("nu", c.nu.unwrap_or(default_nu(kind)), 0.0, nu_limit, true)?;
        let eta = check_viscosity_ratio(c.viscosity_ratio.unwrap_or(1.0), nu, nu_limit)?;
        let interior_marker = c.interior_marker.unwrap_or_default();
        let phi_marks = eta != 1.0 && interior_marker == InteriorMarker::PhaseField;
        let phase_field = match (c.phase_field, phi_marks) {
            (PhaseMode::Off, true) => {
                return Err(Error::invalid(format!(
                    "`phase_field` = \"off\" with `viscosity_ratio` = {} and `interior_marker` = \"phase_field\": \
                     φ sets μ; use `phase_field` \"auto\" or \"on\", or `interior_marker` \"membrane\"",
                    short(eta)
                )));
            }
            (PhaseMode::Off, false) => false,
            (PhaseMode::On, _) => true,
            (PhaseMode::Auto, marks) => marks,
        };
        let shape = c.shape.unwrap_or(if kind == SceneKind::Periodic { ShapeKind::None } else { ShapeKind::Sphere });
        let default_radius = if kind == SceneKind::Pipe { 16.0 } else { 12.0 };
        let radius = check("radius", c.radius.unwrap_or(default_radius), 1.0, 1e4, false)?;
        // With `bodies`, the first body's size sets the default domain and the scales of `Re`,
        // `G` and t*, as the single-body keys do.
        let (shape, radius) = match c.bodies.as_ref().and_then(|l| l.first()) {
            Some(b) => (
                b.shape.or(c.shape).unwrap_or(ShapeKind::Sphere),
                check("bodies[0].radius", b.radius.unwrap_or(radius), 1.0, 1e4, false)?,
            ),
            None => (shape, radius),
        };
        let length = match c.domain {
            Some(d) => {
                for (a, &l) in d.iter().enumerate() {
                    check_count(&format!("domain[{a}]"), l as u64, 4, 4096)?;
                }
                d
            }
            None => default_domain(kind, radius)?,
        };
        let boundary = match kind {
            SceneKind::Shear => [Boundary::Periodic, Boundary::Periodic, Boundary::Wall],
            SceneKind::Pipe => [Boundary::Periodic, Boundary::Wall, Boundary::Wall],
            SceneKind::Periodic => [Boundary::Periodic; 3],
        };
        let grid = Grid::new(length, boundary);
        let [lx, ly, lz] = length.map(|l| l as f64);
        if kind == SceneKind::Pipe && length[1] != length[2] {
            return Err(Error::invalid(format!("pipe `domain` must have Ly = Lz (a square section), got {ly} × {lz}")));
        }

        // The drive.
        let (mut wall_velocity, mut pressure_drop, re, drive_scale, time_length);
        match kind {
            SceneKind::Shear => {
                exclusive(("Re", c.re.is_some()), ("wall_velocity", c.wall_velocity.is_some()))?;
                if c.pressure_drop.is_some() {
                    return Err(Error::invalid("`pressure_drop` applies to the pipe and periodic scenes, not shear"));
                }
                wall_velocity = match c.wall_velocity {
                    Some(u) => check("wall_velocity", u, 0.0, speed_limit(nu), false)?,
                    None => {
                        let re = check("Re", c.re.unwrap_or(0.025), 0.0, 1e4, true)?;
                        re * nu / (radius * radius) * lz / 2.0
                    }
                };
                pressure_drop = 0.0;
                let gamma = 2.0 * wall_velocity / lz;
                re = gamma * radius * radius / nu;
                drive_scale = gamma;
                time_length = 1.0;
            }
            SceneKind::Pipe => {
                exclusive(("Re", c.re.is_some()), ("pressure_drop", c.pressure_drop.is_some()))?;
                if c.wall_velocity.is_some() {
                    return Err(Error::invalid("`wall_velocity` applies to the shear scene, not pipe"));
                }
                let h = ly;
                let mean = match c.pressure_drop {
                    Some(dp) => DUCT_MEAN * h * h * check("pressure_drop", dp, 0.0, 1e3, false)? / lx / nu,
                    None => check("Re", c.re.unwrap_or(0.71), 0.0, 1e4, true)? * nu / h,
                };
                pressure_drop = mean * nu / (DUCT_MEAN * h * h) * lx;
                wall_velocity = 0.0;
                re = h * mean / nu;
                drive_scale = mean;
                time_length = if shape == ShapeKind::None { h / 2.0 } else { 2.0 * radius };
            }
            SceneKind::Periodic => {
                if c.wall_velocity.is_some() || c.re.is_some() {
                    return Err(Error::invalid(
                        "the periodic scene takes `pressure_drop` or `initial_velocity`, not `wall_velocity` or `Re`",
                    ));
                }
                pressure_drop = check("pressure_drop", c.pressure_drop.unwrap_or(0.0), 0.0, 1e3, false)?;
                wall_velocity = 0.0;
                re = f64::NAN;
                drive_scale = 1.0;
                time_length = 1.0;
            }
        }
        let initial_velocity = match (kind, c.initial_velocity) {
            (SceneKind::Periodic, Some(u)) => {
                for (a, &v) in u.iter().enumerate() {
                    check(&format!("initial_velocity[{a}]"), v, -1.0, 1.0, false)?;
                }
                u
            }
            (_, Some(_)) => return Err(Error::invalid("`initial_velocity` applies to the periodic scene only")),
            (_, None) => [0.0; 3],
        };
        let peak = match kind {
            SceneKind::Shear => wall_velocity,
            SceneKind::Pipe => DUCT_PEAK_TO_MEAN * drive_scale,
            SceneKind::Periodic => initial_velocity.iter().map(|v| v * v).sum::<f64>().sqrt(),
        };
        if peak > speed_limit(nu) {
            return Err(Error::invalid(format!(
                "predicted peak speed |u| = {} exceeds the stable limit {} = 0.1 + 0.5·nu at nu = {}; \
                 lower `Re` (or the drive) or raise `nu`{}",
                short(peak),
                short(speed_limit(nu)),
                short(nu),
                match kind {
                    // u_w = Γ·Lz/2 at the shear rate that `Re` sets on the radius.
                    SceneKind::Shear => ", or use a lower `domain` (Lz) or a larger `radius`",
                    SceneKind::Pipe => ", or use a larger `domain` (Ly = Lz)",
                    SceneKind::Periodic => "",
                }
            )));
        }
        if kind != SceneKind::Periodic && drive_scale <= 0.0 {
            return Err(Error::invalid(
                "the scene has no drive: `Re`, `wall_velocity` or `pressure_drop` must be positive",
            ));
        }
        let steps_per_time = time_length / drive_scale;
        wall_velocity = if kind == SceneKind::Shear { wall_velocity } else { 0.0 };
        pressure_drop = if kind == SceneKind::Shear { 0.0 } else { pressure_drop };

        let bodies = match &c.bodies {
            None => Self::resolve_body(c, kind, shape, radius, &grid, nu, drive_scale, None)?.into_iter().collect(),
            Some(list) => Self::resolve_bodies(c, list, kind, &grid, nu, drive_scale)?,
        };
        for b in &bodies {
            check_inner_viscosity(eta, nu, b.radius)?;
        }
        let contact = crate::contact::Contact::resolve(c, &bodies, nu)?;
        let modulus_scale = match kind {
            SceneKind::Shear => nu * drive_scale * bodies.first().map_or(radius, |b| b.radius),
            _ => nu * drive_scale,
        };
        let (g, ca) = match bodies.first() {
            Some(b) if kind != SceneKind::Periodic => match b.law.shear_modulus() {
                None => (modulus_scale / b.k1, None),
                Some(shear) => (f64::NAN, Some(modulus_scale / shear)),
            },
            _ => (f64::NAN, None),
        };
        let threads = match c.threads {
            Some(t) => check_count("threads", t as u64, 1, 256)? as usize,
            None => std::thread::available_parallelism().map_or(1, |n| n.get()),
        };
        let equilibration_steps = match c.equilibration_steps {
            Some(n) => check_count("equilibration_steps", n, 0, MAX_EQUILIBRATION_STEPS)?,
            None if phase_field => 200,
            None => 0,
        };
        if steps_per_time.is_nan() || steps_per_time > MAX_STEPS_PER_TIME {
            let keys = match kind {
                SceneKind::Shear => "raise `Re` or `wall_velocity`",
                _ => "raise `Re` or `pressure_drop`",
            };
            return Err(Error::invalid(format!(
                "the drive implies {} lattice steps per unit of t* (allowed at most {}); {keys}, raise `nu` at a fixed `Re`, or use a smaller `radius`",
                short(steps_per_time),
                short(MAX_STEPS_PER_TIME)
            )));
        }
        let precision = c.precision;
        let limit = memory_limit(c.memory_limit_mib)?;
        let scene = Scene {
            config,
            kind,
            grid,
            nu,
            viscosity_ratio: eta,
            phase_field,
            interior_marker,
            wall_velocity,
            pressure_drop,
            re,
            drive_scale,
            steps_per_time,
            bodies,
            contact,
            g,
            ca,
            initial_velocity,
            equilibration_steps,
            threads,
            precision,
        };
        let need = scene.memory_estimate() + scene.trace_memory_estimate();
        if need > limit.bytes {
            return Err(Error::invalid(format!(
                "the scene needs an estimated {} ({} MiB) of memory, above the limit of {} ({}); \
                 shrink `domain` or `radius`, or raise `memory_limit_mib` (or {MEMORY_LIMIT_ENV})",
                human_bytes(need),
                need.div_ceil(MIB),
                human_bytes(limit.bytes),
                limit.source
            )));
        }
        Ok(scene)
    }

    /// Bytes a simulation of this scene holds once it has stepped, as allocated by
    /// [`crate::Simulation`]: the flow and its next field (2 × 4 components of the padded
    /// `(nx+2)(ny+2)(nz+2)` nodes in the scene's `precision`); φ, its next field and its 15
    /// post-collision values with the phase field; μ when η ≠ 1 and there is a fluid B (a body,
    /// or φ marking it), with the membrane marker's box around each body; the sweep's scratch
    /// (one slab per thread, each [`crate::fluid::lks::SlabRings::values`]: 5 planes of 6 strain components,
    /// 3 planes of 15 `g_i` and the rows of the shared differences); the wall node
    /// list; and with a body the spread force density (3 f64 per real node), the mesh and
    /// its reference, the particles' scratch and the node forces (one per stencil node of
    /// the `ib_kernel` per particle, twice), and with bending its hinges and per-vertex sums.
    /// Computed from the scene alone, before anything is allocated. The limit check adds
    /// [`Scene::trace_memory_estimate`], as a trace may be opened later.
    pub fn memory_estimate(&self) -> u64 {
        let g = &self.grid;
        let real = match self.precision {
            Precision::F32 => 4u64,
            Precision::F64 => 8,
        };
        let [px, py, pz] = g.np.map(|v| v as u64);
        let padded = px * py * pz;
        let (nodes, fluid_nodes) = (g.nodes() as u64, g.fluid_nodes() as u64);
        let mut bytes = 2 * 4 * padded * real;
        if self.phase_field {
            bytes += (1 + 1 + crate::lattice::Q as u64) * padded * real;
        }
        if let Some(marker) = self.fluid_b() {
            bytes += padded * real;
            if marker == InteriorMarker::Membrane {
                for b in &self.bodies {
                    // The marker's box (fractions and the filter's scratch) around a body up
                    // to 3R long on each axis, and two crossings per row.
                    let side = |a: usize| (3.0 * b.radius).ceil().min(g.n[a] as f64) as u64 + 6;
                    let (sx, sy, sz) = (side(0), side(1), side(2));
                    bytes += 16 * sx * sy * sz + 2 * 16 * sy * sz;
                }
            }
        }
        let slabs = crate::fluid::lks::slab_count(g.np[2], self.threads) as u64;
        let per_slab = crate::fluid::lks::SlabRings::<f64>::values(px as usize, py as usize) as u64;
        bytes += slabs * per_slab * real;
        bytes += 2 * 8 * pz + 24 * (nodes - fluid_nodes);
        if !self.bodies.is_empty() {
            bytes += 24 * nodes;
        }
        for b in &self.bodies {
            let (v, t, e) = b.mesh.counts(b.mesh_level);
            // Per vertex: position, reference position, velocity, force (3 f64 each), vertex
            // area, a node force (48 bytes) per stencil node in the simulation and again in the
            // fluid's per-plane copy, a touched index of the force density per stencil node,
            // and the contact's cell list entry (an index and a link).
            let stencil = b.kernel.points() as u64;
            let per_vertex = 4 * 24 + 8 + stencil * (2 * 48 + 8) + 16;
            // Per triangle: vertices, neighbours (3 u32 each), rest area, inverse rest metric
            // (3 f64); per edge: its two vertices (u32) and rest length.
            bytes += per_vertex * v + (12 + 12 + 8 + 24) * t + (8 + 8) * e;
            if b.bending_modulus != 0.0 {
                // Bending: a hinge (4 u32) per edge, M_i and A_i (2 f64) per vertex.
                bytes += 16 * e + 16 * v;
            }
        }
        if let Some(contact) = &self.contact {
            bytes += contact.cell_bytes(&self.grid);
        }
        bytes
    }

    /// Most bytes an open trace of this scene holds at once beyond the simulation: the
    /// writer's chunk and compression buffers ([`TRACE_WRITER_BYTES`]), a `/slice` message
    /// (about [`TRACE_SLICE_BYTES_PER_NODE`] per node of the plane y = L_y/2, in its copies)
    /// and a `/membrane` message (about [`TRACE_MESH_BYTES_PER_VERTEX`] per vertex of every body).
    pub fn trace_memory_estimate(&self) -> u64 {
        let g = &self.grid;
        let vertices: u64 = self.bodies.iter().map(|b| 4 * 4u64.pow(b.mesh_level.min(15)) + 2).sum();
        TRACE_WRITER_BYTES
            + TRACE_SLICE_BYTES_PER_NODE * (g.n[0] * g.n[2]) as u64
            + TRACE_MESH_BYTES_PER_VERTEX * vertices
    }

    /// What marks fluid B, when the scene has one to mark: η ≠ 1, and a body for the
    /// membrane marker (without one, fluid B is absent and the fluid has one viscosity).
    pub fn fluid_b(&self) -> Option<InteriorMarker> {
        let present = self.interior_marker == InteriorMarker::PhaseField || !self.bodies.is_empty();
        (self.viscosity_ratio != 1.0 && present).then_some(self.interior_marker)
    }

    /// The first body, if any (the one the single-body outputs describe).
    pub fn body(&self) -> Option<&BodySpec> {
        self.bodies.first()
    }

    /// The bodies of the key `bodies`: each entry over the top-level keys, resolved as a
    /// single body is; an error names the entry. Bodies may not start overlapping: their
    /// bounding spheres (radius R about the centre) must be apart.
    fn resolve_bodies(
        c: &SceneConfig,
        list: &[BodyConfig],
        kind: SceneKind,
        grid: &Grid,
        nu: f64,
        drive: f64,
    ) -> Result<Vec<BodySpec>> {
        if list.is_empty() || list.len() > MAX_BODIES {
            return Err(Error::out_of_range(
                "bodies",
                format!("a list of {}", list.len()),
                &format!("1 to {MAX_BODIES} bodies; leave the key out for none"),
            ));
        }
        let mut bodies: Vec<BodySpec> = try_with_capacity(list.len(), "the body list")?;
        for (i, entry) in list.iter().enumerate() {
            let named = |e: Error| Error::new(e.kind(), fit_message(&format!("bodies[{i}]: {}", e.message())));
            let b = c.overlaid(entry);
            let shape = b.shape.unwrap_or(ShapeKind::Sphere);
            if shape == ShapeKind::None {
                return Err(named(Error::invalid("`shape` = \"none\" is not a body; remove the entry")));
            }
            let default_radius = if kind == SceneKind::Pipe { 16.0 } else { 12.0 };
            let radius = check("radius", b.radius.unwrap_or(default_radius), 1.0, 1e4, false).map_err(named)?;
            let spec = Self::resolve_body(&b, kind, shape, radius, grid, nu, drive, entry.center).map_err(named)?;
            bodies.extend(spec);
        }
        for (j, bj) in bodies.iter().enumerate() {
            for (i, bi) in bodies[..j].iter().enumerate() {
                let d = (0..3).map(|a| (bi.center[a] - bj.center[a]).powi(2)).sum::<f64>().sqrt();
                if d < bi.radius + bj.radius {
                    return Err(Error::invalid(fit_message(&format!(
                        "bodies[{i}] (centre {:?}, radius {}) and bodies[{j}] (centre {:?}, radius {}) overlap: \
                         their centres are {d:.2} apart, less than the sum of the radii; move a `center`",
                        bi.center.map(short),
                        short(bi.radius),
                        bj.center.map(short),
                        short(bj.radius)
                    ))));
                }
            }
        }
        Ok(bodies)
    }

    /// The body's moduli, size and place (`center`, or the domain's centre moved by
    /// `offset_z`).
    #[allow(clippy::too_many_arguments)]
    fn resolve_body(
        c: &SceneConfig,
        kind: SceneKind,
        shape: ShapeKind,
        radius: f64,
        grid: &Grid,
        nu: f64,
        drive: f64,
        center: Option<[f64; 3]>,
    ) -> Result<Option<BodySpec>> {
        if shape == ShapeKind::None {
            return Ok(None);
        }
        exclusive(("G", c.g.is_some()), ("K1", c.k1.is_some()))?;
        exclusive(("G", c.g.is_some()), ("Ca", c.ca.is_some()))?;
        let scale = match kind {
            SceneKind::Shear => nu * drive * radius,
            SceneKind::Pipe => nu * drive,
            SceneKind::Periodic => 0.0,
        };
        let mesh_level = match c.mesh_level {
            Some(n) => check_count("mesh_level", n.into(), 1, 7)? as u32,
            None => crate::membrane::mesh::default_level(radius),
        };
        let mesh = c.mesh.unwrap_or_default();
        let sphere = Mesh::sphere_of(mesh, mesh_level, radius, nalgebra::Vector3::zeros());
        let law_name = c.membrane_law.unwrap_or_default();
        let (k1, law) = match law_name {
            MembraneLaw::Paper => (paper_k1(c, kind, scale)?, Law::Springs),
            _ => element_law(c, law_name, kind, scale, &sphere)?,
        };
        let pipe = kind == SceneKind::Pipe;
        let springs = law == Law::Springs;
        let c_a_default = match (springs, pipe) {
            (false, _) => 0.0,
            (true, true) => 0.01,
            (true, false) => 1.0,
        };
        let c_a = check("C_a", c.c_a.unwrap_or(c_a_default), 0.0, 1e4, false)?;
        let c_area = check("C_A", c.c_area.unwrap_or(if springs { 1.0 } else { 0.0 }), 0.0, 1e4, false)?;
        let c_v = check("C_V", c.c_v.unwrap_or(1.0), 0.0, 1e4, false)?;
        let offset = check("offset_z", c.offset_z.unwrap_or(0.0), -1.0, 1.0, false)?;
        if offset != 0.0 && !pipe {
            return Err(Error::invalid("`offset_z` applies to the pipe scene only"));
        }
        let l = grid.length.map(|v| v as f64);
        let center = match center {
            Some(p) => {
                for a in 0..3 {
                    check(&format!("center[{a}]"), p[a], 0.0, l[a], false)?;
                }
                p
            }
            None => [l[0] / 2.0, l[1] / 2.0, l[2] / 2.0 * (1.0 + offset)],
        };
        // The body must clear every wall by two lattice units.
        for a in 0..3 {
            if grid.boundary[a] == Boundary::Wall && (center[a] - radius < 2.0 || center[a] + radius > l[a] - 2.0) {
                return Err(Error::invalid(format!(
                    "the body (radius {radius}, centre {:.2} on axis {a}) does not clear the walls at 0 and {} by 2Δx; \
                     shrink `radius` or `offset_z`, or enlarge `domain`",
                    center[a], l[a]
                )));
            }
            if 2.0 * radius + 2.0 > l[a] {
                return Err(Error::invalid(format!(
                    "`domain`[{a}] = {} is too small for a body of radius {radius}",
                    l[a]
                )));
            }
        }
        let mean_edge = sphere.mean_edge_length();
        let coupling = c.coupling_velocity.unwrap_or_default();
        let k1_max = k1_limit(coupling, nu, mean_edge);
        let stiffness = stiffness_equivalent_k1(law, k1, c_a);
        let bending = check("bending", c.bending.unwrap_or(0.0), 0.0, 1e3, false)?;
        let bending_modulus = bending * surface_shear_modulus(law, k1, &sphere) * radius * radius;
        check_bending_stiffness(bending, bending_modulus, stiffness, k1_max)?;
        if stiffness > k1_max && std::env::var_os("CAPSULE_NO_PREFLIGHT").is_none() {
            let (what, remedy) = match law.shear_modulus() {
                None => (format!("K1 = {k1:.4e} exceeds"), "raise `G`"),
                Some(g_s) => (format!("G_s = {g_s:.4e} is as stiff as K1 = {stiffness:.4e}, above"), "raise `Ca`"),
            };
            return Err(Error::invalid(format!(
                "membrane too stiff for the explicit coupling: {what} the stable limit {k1_max:.4e} \
                 ({}, mean edge l0 = {mean_edge:.3}, nu = {}, coupling {coupling:?}); \
                 {remedy}, lower `Re` or `nu`, or use a coarser `mesh_level`",
                k1_limit_formula(coupling),
                short(nu)
            )));
        }
        check_viscosity_accuracy(nu, radius)?;
        let disk_axis = match c.disk_axis {
            Some(AxisName::X) => 0,
            Some(AxisName::Y) => 1,
            Some(AxisName::Z) => 2,
            None => {
                if pipe {
                    0
                } else {
                    2
                }
            }
        };
        let volume_correction = c.volume_correction.unwrap_or(true);
        Ok(Some(BodySpec {
            shape,
            radius,
            mesh_level,
            mesh,
            law,
            center,
            disk_axis,
            k1,
            c_a,
            c_area,
            c_v,
            bending_modulus,
            coupling,
            kernel: c.ib_kernel.unwrap_or_default(),
            volume_correction,
        }))
    }
}
