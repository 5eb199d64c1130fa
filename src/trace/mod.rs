//! MCAP traces of a run (issue 5). This module is being written: until it lands,
//! [`open`] refuses with an error that says so.

use crate::error::{Error, ErrorKind, Result};
use crate::sim::Simulation;
use serde::Deserialize;
use std::path::Path;

/// Options of a trace, given as JSON by every front end.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TraceOptions {
    /// Interval in scene time t* between `/membrane` messages (default: every output).
    pub mesh_interval: Option<f64>,
    /// Interval in scene time t* between `/slice` messages.
    pub slice_interval: Option<f64>,
    /// Largest wall-clock time in seconds between chunk flushes.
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

/// Starts recording `sim` to the MCAP file at `path`.
pub fn open(_sim: &mut Simulation, path: &Path, _options: &TraceOptions) -> Result<()> {
    Err(Error::new(ErrorKind::Io, format!("{}: MCAP tracing is not built into this version yet", path.display())))
}

/// Stops recording `sim` and closes its trace file (no-op if none is open).
pub fn close(sim: &mut Simulation) -> Result<()> {
    sim.set_recorder(None)
}
