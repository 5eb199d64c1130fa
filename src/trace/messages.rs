/*! The JSON payloads of `/scene`, `/inputs` and `/outputs` (their schemas are in
[`super::schema`]). Floats are written by serde_json in their shortest round-trip form and read
back with its `float_roundtrip` parser, so every recorded value keeps its bits.
*/

use crate::sim::Observables;
use serde::{Deserialize, Serialize};

/// `/scene`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneMsg {
    /// Always [`super::FORMAT`].
    pub format: String,
    /// `CARGO_PKG_VERSION` of the writer.
    pub version: String,
    /// `git rev-parse HEAD` at build time, or "unknown".
    pub git_commit: String,
    /// Worker threads of the recorded run.
    pub threads: u64,
    /// Floating-point precision of the fluid kernels (`"f64"` or `"f32"`, the scene's `precision`).
    pub precision: String,
    /// log_time nanoseconds per unit of scene time t*.
    pub log_time_ns_per_t: f64,
    /// Scene time when the trace was opened.
    pub start_time: f64,
    /// Lattice steps when the trace was opened.
    pub start_steps: u64,
    /// The resolved scene (`Scene` as serialised by serde; `config` is the file as given).
    pub scene: serde_json::Value,
}

/// `/inputs`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InputsMsg {
    /// Scene time t*.
    pub time: f64,
    /// Lattice steps.
    pub steps: u64,
    /// `"open"` (first), `"change"` (a setter was called) or `"step"` (a communication step).
    pub reason: String,
    /// Wall speed ratio.
    pub wall_velocity: f64,
    /// Pressure drop ratio.
    pub pressure_drop: f64,
}

/// `/outputs`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputsMsg {
    /// Scene time t*.
    pub time: f64,
    /// Lattice steps.
    pub steps: u64,
    /// Taylor parameter D_xz.
    pub d_xz: f64,
    /// Inclination, radians.
    pub inclination: f64,
    /// Centroid as fractions of the domain.
    pub centroid: [f64; 3],
    /// A/A0.
    pub area: f64,
    /// V/V0.
    pub volume: f64,
    /// Largest |u|.
    pub max_velocity: f64,
    /// Marker position, lattice coordinates.
    pub marker: [f64; 3],
    /// Total φ (null when φ is not computed).
    pub phi_total: Option<f64>,
    /// Volume restored by the volume correction since the start, over V0.
    pub volume_added: f64,
    /// Mean wall-clock seconds per lattice step since the previous output (not compared by replay).
    pub step_wall_clock_s: f64,
}

impl OutputsMsg {
    /// The message of `o`.
    pub fn new(o: &Observables, step_wall_clock_s: f64) -> Self {
        OutputsMsg {
            time: o.time,
            steps: o.steps,
            d_xz: o.d_xz,
            inclination: o.inclination,
            centroid: o.centroid,
            area: o.area,
            volume: o.volume,
            max_velocity: o.max_velocity,
            marker: o.marker,
            phi_total: if o.phi_total.is_finite() { Some(o.phi_total) } else { None },
            volume_added: o.volume_added,
            step_wall_clock_s,
        }
    }

    /// Every compared field as `(name, value)`, in a fixed order (steps as f64 is exact
    /// below 2⁵³). Non-finite values are stored as null and compared as "not finite".
    pub fn fields(&self) -> Vec<(&'static str, f64)> {
        let c = self.centroid;
        let m = self.marker;
        vec![
            ("time", self.time),
            ("steps", self.steps as f64),
            ("d_xz", self.d_xz),
            ("inclination", self.inclination),
            ("centroid[0]", c[0]),
            ("centroid[1]", c[1]),
            ("centroid[2]", c[2]),
            ("area", self.area),
            ("volume", self.volume),
            ("max_velocity", self.max_velocity),
            ("marker[0]", m[0]),
            ("marker[1]", m[1]),
            ("marker[2]", m[2]),
            ("phi_total", self.phi_total.unwrap_or(f64::NAN)),
            ("volume_added", self.volume_added),
        ]
    }
}
