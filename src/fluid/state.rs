//! [`FluidState`]: a [`Fluid`] in the precision its scene chose, behind one type.
//!
//! The kernels exist once, generic over [`Real`]; this enum only picks which instantiation
//! runs. Each method dispatches once per call (a whole step, one node read), never inside a
//! kernel loop, and everything it returns is `f64`. The crate-internal `with_fluid!` gives
//! generic code the inner `Fluid<R>` directly (the coupling's interpolation, for instance).

use super::{Fluid, FluidParams, InteriorBlock, NodeForce, StepReport};
use crate::error::{Result, try_copy};
use crate::grid::Grid;
use crate::real::Precision;
use crate::real::Real;
use serde::{Deserialize, Serialize};

/// The fluid of a simulation, in the scene's [`Precision`].
#[derive(Clone, Debug)]
pub enum FluidState {
    /// Single precision.
    F32(Fluid<f32>),
    /// Double precision.
    F64(Fluid<f64>),
}

/// Evaluates `$body` with `$f` bound to the `Fluid<R>` inside a [`FluidState`] (by value,
/// reference or mutable reference, as `$state` is); `$body` is compiled once per precision.
macro_rules! with_fluid {
    ($state:expr, $f:ident => $body:expr) => {
        match $state {
            $crate::fluid::FluidState::F32($f) => $body,
            $crate::fluid::FluidState::F64($f) => $body,
        }
    };
}
pub(crate) use with_fluid;

/// The values of one field, tagged with their type, for snapshots: the tag carries the
/// precision and each value keeps its bits (postcard writes f32 as 4 little-endian bytes).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Values {
    /// Single precision.
    F32(Vec<f32>),
    /// Double precision.
    F64(Vec<f64>),
}

impl Values {
    /// The type of the values.
    pub fn precision(&self) -> Precision {
        match self {
            Values::F32(_) => Precision::F32,
            Values::F64(_) => Precision::F64,
        }
    }

    /// Number of values.
    pub fn len(&self) -> usize {
        match self {
            Values::F32(v) => v.len(),
            Values::F64(v) => v.len(),
        }
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// A [`Real`] that [`Values`] can hold.
pub trait Stored: Real {
    /// Its tag.
    const PRECISION: Precision;
    /// Tags `v`.
    fn wrap(v: Vec<Self>) -> Values;
    /// The values if they have this type.
    fn unwrap(v: Values) -> Option<Vec<Self>>;
}

impl Stored for f32 {
    const PRECISION: Precision = Precision::F32;
    fn wrap(v: Vec<Self>) -> Values {
        Values::F32(v)
    }
    fn unwrap(v: Values) -> Option<Vec<Self>> {
        match v {
            Values::F32(v) => Some(v),
            Values::F64(_) => None,
        }
    }
}

impl Stored for f64 {
    const PRECISION: Precision = Precision::F64;
    fn wrap(v: Vec<Self>) -> Values {
        Values::F64(v)
    }
    fn unwrap(v: Values) -> Option<Vec<Self>> {
        match v {
            Values::F64(v) => Some(v),
            Values::F32(_) => None,
        }
    }
}

impl FluidState {
    /// A fluid at rest in `precision` for a pool of `threads` workers (see
    /// [`Fluid::try_new`]), or an out-of-memory error.
    pub fn new(
        precision: Precision,
        grid: Grid,
        params: FluidParams,
        phi0: impl Fn([f64; 3]) -> f64,
        threads: usize,
    ) -> Result<Self> {
        Ok(match precision {
            Precision::F32 => FluidState::F32(Fluid::try_new(grid, params, phi0, threads)?),
            Precision::F64 => FluidState::F64(Fluid::try_new(grid, params, phi0, threads)?),
        })
    }

    /// The precision of the fields.
    pub fn precision(&self) -> Precision {
        match self {
            FluidState::F32(_) => Precision::F32,
            FluidState::F64(_) => Precision::F64,
        }
    }

    /// The lattice.
    pub fn grid(&self) -> &Grid {
        with_fluid!(self, f => &f.grid)
    }

    /// The parameters.
    pub fn params(&self) -> &FluidParams {
        with_fluid!(self, f => &f.params)
    }

    /// The parameters, to change the wall velocity or body force between steps.
    pub fn params_mut(&mut self) -> &mut FluidParams {
        with_fluid!(self, f => &mut f.params)
    }

    /// One lattice step ([`Fluid::step`]).
    pub fn step(&mut self, forces: &[NodeForce]) -> StepReport {
        with_fluid!(self, f => f.step(forces))
    }

    /// Velocity at real node `(x, y, z)`.
    pub fn velocity(&self, node: [usize; 3]) -> [f64; 3] {
        with_fluid!(self, f => f.velocity(node))
    }

    /// Pressure at real node `(x, y, z)`.
    pub fn pressure(&self, node: [usize; 3]) -> f64 {
        with_fluid!(self, f => f.pressure(node))
    }

    /// φ at real node `(x, y, z)`, when computed.
    pub fn phi(&self, node: [usize; 3]) -> Option<f64> {
        with_fluid!(self, f => f.phi(node))
    }

    /// μ at real node `(x, y, z)`.
    pub fn viscosity(&self, node: [usize; 3]) -> f64 {
        with_fluid!(self, f => f.viscosity(node))
    }

    /// Marks fluid B from `blocks` ([`Fluid::paint_interior`]).
    pub fn paint_interior<'a>(&mut self, blocks: impl IntoIterator<Item = &'a InteriorBlock>) {
        with_fluid!(self, f => f.paint_interior(blocks))
    }

    /// Whether φ is computed.
    pub fn has_phase(&self) -> bool {
        with_fluid!(self, f => f.phase.is_some())
    }

    /// Total φ over the fluid nodes (f64 sum in a fixed order), when computed.
    pub fn phi_total(&self) -> Option<f64> {
        with_fluid!(self, f => f.phi_total())
    }

    /// Sets the velocity at every real node ([`Fluid::set_velocity`]).
    pub fn set_velocity(&mut self, u0: impl Fn([f64; 3]) -> [f64; 3]) {
        with_fluid!(self, f => f.set_velocity(u0))
    }

    /// Whether axis `a` is walled.
    pub fn walled(&self, a: usize) -> bool {
        with_fluid!(self, f => f.walled(a))
    }

    /// Copies of the flow field and of φ (when computed), in their own precision, or an
    /// out-of-memory error.
    pub fn values(&self) -> Result<(Values, Option<Values>)> {
        fn of<R: Stored>(f: &Fluid<R>) -> Result<(Values, Option<Values>)> {
            let flow = R::wrap(try_copy(&f.flow.data, "the snapshot's flow field")?);
            let phi = match &f.phase {
                Some(p) => Some(R::wrap(try_copy(&p.phi.data, "the snapshot's φ")?)),
                None => None,
            };
            Ok((flow, phi))
        }
        with_fluid!(self, f => of(f))
    }

    /// Overwrites the flow field and φ with `values` from [`FluidState::values`]; false (and
    /// nothing changed) if their precision, presence or sizes differ from this fluid's.
    pub fn load_values(&mut self, flow: Values, phi: Option<Values>) -> bool {
        fn load<R: Stored>(f: &mut Fluid<R>, flow: Values, phi: Option<Values>) -> bool {
            let fits = |v: &Values, n: usize| v.precision() == R::PRECISION && v.len() == n;
            let phi_fits = match (&f.phase, &phi) {
                (Some(p), Some(v)) => fits(v, p.phi.data.len()),
                (None, None) => true,
                _ => false,
            };
            if !phi_fits || !fits(&flow, f.flow.data.len()) {
                return false;
            }
            f.flow.data = R::unwrap(flow).expect("checked above");
            if let (Some(p), Some(v)) = (f.phase.as_mut(), phi) {
                p.phi.data = R::unwrap(v).expect("checked above");
            }
            true
        }
        with_fluid!(self, f => load(f, flow, phi))
    }
}
