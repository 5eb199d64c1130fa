/*! MCAP traces of a run: recording, reading, replay.

[`open`] installs an MCAP [`Recorder`](crate::sim::Recorder) on a [`Simulation`]; [`close`]
finishes the file (summary, indexes, footer). Channels, all JSON with `jsonschema` schemas
stored in the file ([`schema`]):

| topic | schema | when |
|---|---|---|
| `/scene` | `capsule_lbm.Scene` | once, at open: resolved scene, version, git commit, threads, precision |
| `/inputs` | `capsule_lbm.Inputs` | at open, at every input change, at every communication step |
| `/outputs` | `capsule_lbm.Outputs` | at open and at every communication step (each `advance`/`run_steps`) |
| `/membrane` | `foxglove.SceneUpdate` | at open and every `mesh_interval` t*: mesh coloured by area strain |
| `/slice` | `foxglove.Grid` | at open and every `slice_interval` t*: \|u\| (and φ) on y = ⌊L_y/2⌋ |

**Time.** `log_time = round(t* · NS_PER_T)` ns, i.e. one unit of scene time t* is one second
on Foxglove's time axis. Messages are written in time order.

**Files.** zstd chunks of at most [`writer::CHUNK_SIZE`] bytes, also flushed whenever
`flush_interval_s` of wall clock has passed at a communication step, so a killed writer leaves
a file that [`Trace::read`] with `recover` (or any MCAP stream reader) reads up to its last
complete chunk, and [`recover`] rewrites into a complete, indexed file.

**Replay.** [`replay`] rebuilds the scene from `/scene`, re-applies the inputs in their recorded
order and compares every recorded output bit for bit; the fixed-order reductions of the
kernels make that hold across thread counts.
*/

mod messages;
mod read;
mod recover;
pub mod schema;
pub mod writer;

pub use messages::{InputsMsg, OutputsMsg, STEP_WALL_CLOCK, SceneMsg};
pub use read::{ChannelInfo, Divergence, Event, RawMessage, ReplayReport, Trace, exact_step, replay};
pub use read::{csv_cell, shortest};
pub use recover::{Recovered, recover};

use crate::error::{Error, Result};
use crate::sim::Simulation;
use serde::Deserialize;
use std::path::Path;

/// log_time nanoseconds per unit of scene time t* (1 t* = 1 s).
pub const NS_PER_T: f64 = 1e9;
/// The `format` field of `/scene`, changed when the layout of the trace changes (2: the
/// `/outputs` fields are the names of [`crate::interface::OUTPUTS`], and the first
/// `/outputs` is written at open).
pub const FORMAT: &str = "capsule-lbm trace 2";
/// The previous format, still read (its `/outputs` spelled `D_xz` as `d_xz`).
pub const FORMAT_1: &str = "capsule-lbm trace 1";
/// Frame of every Foxglove message: lattice coordinates, 1 Δx = 1 m.
pub const FRAME_ID: &str = "lattice";

/// log_time of scene time `t` (t ≥ 0).
pub fn to_log_time(t: f64) -> u64 {
    (t.max(0.0) * NS_PER_T).round() as u64
}

/// Options of a trace, given as JSON by every front end, e.g.
/// `{"mesh_interval": 0.5, "slice_interval": 1, "flush_interval_s": 2}`.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TraceOptions {
    /// Interval in scene time t* between `/membrane` messages (default or 0: every output).
    pub mesh_interval: Option<f64>,
    /// Interval in scene time t* between `/slice` messages (default or 0: every output).
    pub slice_interval: Option<f64>,
    /// Largest wall-clock time in seconds between chunk flushes (default 1 s).
    pub flush_interval_s: Option<f64>,
}

impl TraceOptions {
    /// Parses options JSON; `None` or "" gives the defaults.
    pub fn from_json(json: Option<&str>) -> Result<Self> {
        match json.map(str::trim) {
            None | Some("") => Ok(Self::default()),
            Some(t) => serde_json::from_str(t).map_err(|e| Error::invalid(format!("trace options JSON: {e}"))),
        }
    }
}

/// Starts recording `sim` to the MCAP file at `path` (created or overwritten). A trace already
/// open on `sim` is finished first.
pub fn open(sim: &mut Simulation, path: &Path, options: &TraceOptions) -> Result<()> {
    let r = writer::McapRecorder::create(sim, path, options)?;
    sim.set_recorder(Some(Box::new(r)))
}

/// Stops recording `sim` and closes its trace file (no-op if none is open).
pub fn close(sim: &mut Simulation) -> Result<()> {
    sim.set_recorder(None)
}
