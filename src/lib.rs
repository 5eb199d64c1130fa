//! capsule-lbm: a deformable capsule with a viscoelastic spring membrane in shear and
//! square-pipe flow, after Inamuro's lattice kinetic scheme on D3Q15 (see `docs/ARCHITECTURE.md`).
#![warn(missing_docs)]

pub mod config;
pub mod contact;
pub mod coupling;
pub mod error;
pub mod fluid;
pub mod grid;
pub mod host;
pub mod interface;
pub mod interior;
pub mod lattice;
pub mod limits;
pub mod membrane;
pub mod pack;
pub mod real;
pub mod sim;

pub use config::{Scene, SceneConfig};
pub use error::{Error, ErrorKind, Result};
pub use limits::watchdog;
pub use sim::{BodyObservables, Observables, Simulation};
pub mod trace;
pub mod vtk;
