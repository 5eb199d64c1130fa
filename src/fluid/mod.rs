//! The two fluids (§2.3): pressure and velocity by the lattice kinetic scheme ([`lks`]),
//! the order parameter φ ([`phase`]) and no-slip walls ([`boundary`]).
//!
//! [`Fluid::step`] advances one lattice step: φ (only when the scene needs it), then the
//! fused pass of the flow ([`lks::step_flow`]). Every pass is a rayon task per `z` plane or
//! per slab of planes, every node value is computed by the same operations whichever task
//! computes it, and every reduction is summed plane by plane in a fixed order, so the result
//! is bit-identical for any number of threads.
//!
//! [`Fluid`] is generic over its [`Real`] type; [`FluidState`] holds the f32 or the f64
//! instantiation, as the scene's `precision` key chose.

pub mod boundary;
pub mod dispersion;
pub mod gradient;
pub mod lks;
pub mod moments;
pub mod phase;
pub(crate) mod simd;
pub mod state;

use crate::error::{Result, try_filled};
use crate::grid::{Boundary, ByPlane, Field, Grid};
use crate::lattice::Q;
use crate::real::Real;
use lks::{SlabRings, StepInputs};
use moments::{PerNode, Uniform, flow};
use phase::Eos;
use serde::{Deserialize, Serialize};
pub use simd::force_portable;
pub(crate) use state::with_fluid;
pub use state::{FluidState, Values};

/// Physical parameters of the fluid, in lattice units.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FluidParams {
    /// Viscosity μ_A of Fluid A (kinematic, ρ = 1).
    pub nu: f64,
    /// Viscosity ratio η = μ_B/μ_A.
    pub viscosity_ratio: f64,
    /// Whether φ is computed (as the inner fluid's marker, or as an output).
    pub phase_field: bool,
    /// Whether μ follows φ when η ≠ 1 (φ marks fluid B). Otherwise, when η ≠ 1, the host
    /// marks fluid B with [`Fluid::paint_interior`] (from a membrane, for instance).
    #[serde(default)]
    pub viscosity_from_phi: bool,
    /// Equation of state and κ_f of the order parameter.
    pub eos: Eos,
    /// Uniform body force density (e.g. the pressure drop Δp/L_x along x).
    pub body_force: [f64; 3],
    /// Velocity of each wall: `wall_velocity[axis][0]` at coordinate 0, `[1]` at `L`.
    pub wall_velocity: [[[f64; 3]; 2]; 3],
}

impl FluidParams {
    /// One fluid of viscosity `nu` (η = 1, φ off), at rest: no body force, walls at rest.
    pub fn with_viscosity(nu: f64) -> Self {
        FluidParams {
            nu,
            viscosity_ratio: 1.0,
            phase_field: false,
            viscosity_from_phi: false,
            eos: Eos::default(),
            body_force: [0.0; 3],
            wall_velocity: [[[0.0; 3]; 2]; 3],
        }
    }
}

/// A force density on one node, spread from the membrane (Eqs. 2.7–2.8).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NodeForce {
    /// Real (unpadded) node coordinates.
    pub node: [usize; 3],
    /// Force density.
    pub force: [f64; 3],
}

/// What one step found, for the watchdog and the outputs.
#[derive(Clone, Copy, Debug, Default)]
pub struct StepReport {
    /// Largest `|u|` over the fluid nodes (NaN if any value was not finite).
    pub max_speed: f64,
    /// Real node coordinates of that largest speed.
    pub max_speed_at: [usize; 3],
    /// Total φ over the fluid nodes, when φ is computed.
    pub phi_total: Option<f64>,
}

/// The φ fields, present only when [`FluidParams::phase_field`] is set.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct PhaseFields<R> {
    /// Order parameter φ (1 component).
    pub phi: Field<R>,
    /// Coexistence values (φ_min, φ_max) used for μ(φ).
    pub range: (f64, f64),
    #[serde(skip)]
    next: Option<Field<R>>,
    #[serde(skip)]
    moments: Option<Field<R>>,
}

/// A box of nodes and the fraction `s ∈ [0, 1]` of each that holds fluid B, for
/// [`Fluid::paint_interior`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct InteriorBlock {
    /// Unwrapped real node coordinates of the box's first node (a periodic axis wraps them).
    pub origin: [i64; 3],
    /// Nodes per axis.
    pub size: [usize; 3],
    /// `s` at each node of the box, `x` fastest.
    pub fraction: Vec<f64>,
}

/// The viscosity of a node holding the fraction `s` of fluid B between fluids A and B:
/// `1/μ = 1/μ_A + s (1/μ_B − 1/μ_A)`. Blending 1/μ (resistances in series) rather than μ
/// keeps a layered shear flow's effective interface at `s = ½`; with μ linear in `s` the
/// two-layer Couette profile was off by 4.6 % of u_w at η = 4 (`tests/fluid_phase.rs`).
#[inline]
pub fn series_viscosity(s: f64, mu_a: f64, mu_b: f64) -> f64 {
    1.0 / (1.0 / mu_a + s * (1.0 / mu_b - 1.0 / mu_a))
}

/// The fluid state and the scratch its step needs.
#[derive(Clone, Debug)]
pub struct Fluid<R: Real> {
    /// The lattice.
    pub grid: Grid,
    /// Parameters (wall velocity and body force may change between steps).
    pub params: FluidParams,
    /// Pressure and velocity (4 components, see [`moments::flow`]).
    pub flow: Field<R>,
    /// φ, when computed.
    pub phase: Option<PhaseFields<R>>,
    /// μ at every node, when η ≠ 1 (from φ, or painted by the host).
    viscosity: Option<Field<R>>,
    /// The boxes the last [`Fluid::paint_interior`] wrote.
    painted: Vec<([i64; 3], [usize; 3])>,
    /// Per padded plane, whether μ = μ_A on it and its neighbours ([`StepInputs::uniform_planes`]);
    /// empty when μ follows φ.
    uniform_planes: Vec<bool>,
    next: Field<R>,
    rings: Vec<SlabRings<R>>,
    walls: ByPlane<[usize; 3]>,
    forces: ByPlane<NodeForce>,
    plane_max: Vec<f64>,
    plane_sum: Vec<f64>,
}

impl<R: Real> Fluid<R> {
    /// A fluid at rest (`u = 0`, `p = 0`) on `grid`. `phi0` gives the initial φ at real node
    /// coordinates when the phase field is on. Panics when the fields cannot be allocated
    /// (see [`Fluid::try_new`]).
    pub fn new(grid: Grid, params: FluidParams, phi0: impl Fn([f64; 3]) -> f64) -> Self {
        Self::try_new(grid, params, phi0, 1).unwrap_or_else(|e| panic!("{e}"))
    }

    /// [`Fluid::new`] with every field, and the sweep's rings for a pool of `threads`
    /// workers, allocated now; an allocation that fails is an out-of-memory error.
    pub fn try_new(grid: Grid, params: FluidParams, phi0: impl Fn([f64; 3]) -> f64, threads: usize) -> Result<Self> {
        let phase = match params.phase_field {
            true => Some(Self::phase_fields(&grid, &params, phi0)?),
            false => None,
        };
        let wall_nodes = boundary::wall_nodes(&grid)?;
        let mut walls = ByPlane::default();
        walls.try_reserve(grid.np[2], wall_nodes.len(), "the wall node list")?;
        walls.regroup(grid.np[2], &wall_nodes, |n| n[2]);
        let mut rings = Vec::new();
        lks::reserve_rings(&grid, &mut rings, lks::slab_count(grid.np[2], threads))?;
        let viscosity = match params.viscosity_ratio != 1.0 {
            true => {
                let mut mu = Field::try_zeros(&grid, 1, "the viscosity field μ")?;
                mu.data.fill(R::lit(params.nu));
                Some(mu)
            }
            false => None,
        };
        let painted_mu = viscosity.is_some() && !(params.phase_field && params.viscosity_from_phi);
        let uniform_planes = match painted_mu {
            true => try_filled(grid.np[2], true, "the uniform-viscosity plane flags")?,
            false => Vec::new(),
        };
        Ok(Fluid {
            flow: Field::try_zeros(&grid, flow::N, "the flow field")?,
            next: Field::try_zeros(&grid, flow::N, "the next flow field")?,
            rings,
            forces: ByPlane::default(),
            plane_max: try_filled(grid.np[2], 0.0, "the plane maxima")?,
            plane_sum: try_filled(grid.np[2], 0.0, "the plane sums")?,
            walls,
            phase,
            viscosity,
            painted: Vec::new(),
            uniform_planes,
            grid,
            params,
        })
    }

    /// φ from `phi0` with its next field and its moments.
    fn phase_fields(grid: &Grid, params: &FluidParams, phi0: impl Fn([f64; 3]) -> f64) -> Result<PhaseFields<R>> {
        let mut phi = Field::try_zeros(grid, 1, "the order parameter φ")?;
        for z in 0..grid.n[2] {
            for y in 0..grid.n[1] {
                for x in 0..grid.n[0] {
                    phi.set(x + 1, y + 1, z + 1, 0, R::lit(phi0([x as f64, y as f64, z as f64])));
                }
            }
        }
        let range = params.eos.coexistence().unwrap_or((0.0, 1.0));
        Ok(PhaseFields {
            phi,
            range,
            next: Some(Field::try_zeros(grid, 1, "the next φ")?),
            moments: Some(Field::try_zeros(grid, Q, "the φ post-collision values")?),
        })
    }

    /// Whether μ follows φ (η ≠ 1, φ on and chosen as the marker).
    fn viscosity_from_phi(&self) -> bool {
        self.phase.is_some() && self.params.viscosity_from_phi && self.viscosity.is_some()
    }

    /// Marks fluid B: μ = [`series_viscosity`] of each node's fraction in `blocks` (the
    /// largest where blocks overlap), μ_A elsewhere; the boxes of the previous call return to
    /// μ_A first. A box's nodes wrap on periodic axes and stop at the walls. Does nothing
    /// when η = 1 or when μ follows φ.
    pub fn paint_interior<'a>(&mut self, blocks: impl IntoIterator<Item = &'a InteriorBlock>) {
        if self.viscosity_from_phi() {
            return;
        }
        let Fluid { grid, params, viscosity, painted, uniform_planes, .. } = self;
        let Some(mu) = viscosity.as_mut() else { return };
        let (mu_a, mu_b) = (params.nu, params.nu * params.viscosity_ratio);
        let (inv_a, inv_b) = (1.0 / mu_a, 1.0 / mu_b);
        for &(origin, size) in painted.iter() {
            for_box_nodes(grid, origin, size, |_, at| mu.data[at] = R::lit(mu_a));
        }
        painted.clear();
        for b in blocks {
            for_box_nodes(grid, b.origin, b.size, |i, at| {
                let s = b.fraction[i];
                if s > 0.0 {
                    let old = (1.0 / mu.data[at].wide() - inv_a) / (inv_b - inv_a);
                    mu.data[at] = R::lit(series_viscosity(s.max(old).min(1.0), mu_a, mu_b));
                }
            });
            painted.push((b.origin, b.size));
        }
        mu.fill_halo(grid);
        mark_uniform_planes(grid, painted, uniform_planes);
    }

    /// Advances one lattice step with the given node forces (Eq. 2.19's last term).
    pub fn step(&mut self, forces: &[NodeForce]) -> StepReport {
        self.flow.fill_halo(&self.grid);
        let phi_total = self.step_phase();
        self.flow_pass(forces);
        std::mem::swap(&mut self.flow, &mut self.next);
        self.report(phi_total)
    }

    /// φ(t) → φ(t+1) with u(t); also refreshes μ(φ(t)) for the flow passes when μ follows φ.
    fn step_phase(&mut self) -> Option<f64> {
        let from_phi = self.viscosity_from_phi();
        let grid = &self.grid;
        let params = &self.params;
        let ph = self.phase.as_mut()?;
        let next = ph.next.get_or_insert_with(|| Field::zeros(grid, 1));
        let pm = ph.moments.get_or_insert_with(|| Field::zeros(grid, Q));
        ph.phi.fill_halo(grid);
        if let Some(visc) = self.viscosity.as_mut().filter(|_| from_phi) {
            let mu_b = params.nu * params.viscosity_ratio;
            phase::viscosity_from_phase(grid, &ph.phi, params.nu, mu_b, ph.range, visc);
            visc.fill_halo(grid);
        }
        phase::phase_moments(grid, &params.eos, &ph.phi, &self.flow, pm);
        pm.fill_halo(grid);
        phase::phase_gather(grid, pm, &ph.phi, next, &mut self.plane_sum);
        for &node in self.walls.all() {
            let v = boundary::extrapolate(grid, node, |n| next.get(n[0], n[1], n[2], 0));
            next.set(node[0], node[1], node[2], 0, v);
        }
        std::mem::swap(&mut ph.phi, next);
        Some(self.plane_sum[grid.fluid_range(2)].iter().sum())
    }

    /// The flow: strain rate, moments with the viscous term, the body force and the node
    /// forces, streamed into the next flow field; then the wall nodes of the new field.
    fn flow_pass(&mut self, node_forces: &[NodeForce]) {
        let Fluid { grid, params, flow, viscosity, next, rings, walls, forces, plane_max, uniform_planes, .. } = self;
        forces.regroup(grid.np[2], node_forces, |f| f.node[2] + 1);
        let body_force = params.body_force.map(R::lit);
        macro_rules! run {
            ($mu:expr) => {{
                let inputs = StepInputs {
                    grid,
                    flow,
                    mu: $mu,
                    body_force,
                    walls,
                    forces,
                    uniform_planes,
                    mu_a: R::lit(params.nu),
                };
                lks::step_flow(&inputs, rings, next, plane_max)
            }};
        }
        match viscosity.as_ref() {
            Some(v) => run!(&PerNode(v)),
            None => run!(&Uniform(R::lit(params.nu))),
        }
        boundary::wall_flow(grid, walls.all(), &params.wall_velocity, next);
    }

    /// Reduces the per-plane maxima in plane order.
    fn report(&self, phi_total: Option<f64>) -> StepReport {
        let (mut best, mut at_z) = (0.0f64, self.grid.fluid_range(2).start);
        for z in self.grid.fluid_range(2) {
            let u2 = self.plane_max[z];
            if best.is_nan() {
                break;
            }
            #[expect(clippy::neg_cmp_op_on_partial_ord, reason = "a NaN speed must win the maximum")]
            let larger = !(u2 <= best);
            if larger {
                (best, at_z) = (u2, z);
            }
        }
        let stride = self.flow.plane_stride();
        let chunk = &self.flow.data[at_z * stride..(at_z + 1) * stride];
        let [x, y] = lks::locate_speed(&self.grid, self.grid.plane(), chunk, best);
        StepReport { max_speed: best.sqrt(), max_speed_at: [x - 1, y - 1, at_z - 1], phi_total }
    }

    /// Velocity at real node `(x, y, z)`.
    pub fn velocity(&self, node: [usize; 3]) -> [f64; 3] {
        std::array::from_fn(|a| self.flow.get(node[0] + 1, node[1] + 1, node[2] + 1, flow::U + a).wide())
    }

    /// Pressure at real node `(x, y, z)`.
    pub fn pressure(&self, node: [usize; 3]) -> f64 {
        self.flow.get(node[0] + 1, node[1] + 1, node[2] + 1, flow::P).wide()
    }

    /// φ at real node `(x, y, z)`, when computed.
    pub fn phi(&self, node: [usize; 3]) -> Option<f64> {
        self.phase.as_ref().map(|p| p.phi.get(node[0] + 1, node[1] + 1, node[2] + 1, 0).wide())
    }

    /// Sets the velocity at every real node from `u0(x)`; pressure is left unchanged.
    pub fn set_velocity(&mut self, u0: impl Fn([f64; 3]) -> [f64; 3]) {
        for z in 0..self.grid.n[2] {
            for y in 0..self.grid.n[1] {
                for x in 0..self.grid.n[0] {
                    let u = u0([x as f64, y as f64, z as f64]);
                    for (a, v) in u.into_iter().enumerate() {
                        self.flow.set(x + 1, y + 1, z + 1, flow::U + a, R::lit(v));
                    }
                }
            }
        }
        let wv = self.params.wall_velocity;
        boundary::wall_flow(&self.grid, self.walls.all(), &wv, &mut self.flow);
    }

    /// Total φ over the fluid nodes, summed in a fixed order.
    pub fn phi_total(&self) -> Option<f64> {
        let ph = self.phase.as_ref()?;
        let g = &self.grid;
        let mut t = 0.0;
        for z in g.fluid_range(2) {
            for y in g.fluid_range(1) {
                for x in g.fluid_range(0) {
                    t += ph.phi.get(x, y, z, 0).wide();
                }
            }
        }
        Some(t)
    }

    /// Whether axis `a` is walled.
    pub fn walled(&self, a: usize) -> bool {
        self.grid.boundary[a] == Boundary::Wall
    }

    /// μ at real node `(x, y, z)`.
    pub fn viscosity(&self, node: [usize; 3]) -> f64 {
        match &self.viscosity {
            Some(mu) => mu.get(node[0] + 1, node[1] + 1, node[2] + 1, 0).wide(),
            None => self.params.nu,
        }
    }
}

/// `flags[z]` (padded plane `z`) false where plane `z − 1`, `z` or `z + 1` holds a node of one
/// of the `boxes` (whose `z` wraps on a periodic axis and stops at the walls), true elsewhere.
fn mark_uniform_planes(grid: &Grid, boxes: &[([i64; 3], [usize; 3])], flags: &mut [bool]) {
    flags.fill(true);
    let n = grid.n[2] as i64;
    for &(origin, size) in boxes {
        if size.contains(&0) {
            continue;
        }
        // Planes reaching past the box by one on each side; a periodic axis wraps them, and
        // a box as tall as the axis covers it all.
        for z in origin[2] - 1..=origin[2] + size[2] as i64 {
            let real = match grid.boundary[2] {
                Boundary::Periodic => z.rem_euclid(n),
                Boundary::Wall if (0..n).contains(&z) => z,
                Boundary::Wall => continue,
            };
            flags[real as usize + 1] = false;
            if z - origin[2] > n {
                break;
            }
        }
    }
}

/// Calls `f(i, at)` for the `i`-th node (`x` fastest) of the box at unwrapped real node
/// `origin` with `size` nodes per axis, with `at` its flat index in a one-component
/// [`Field`]; nodes beyond a wall are skipped, a periodic axis wraps.
fn for_box_nodes(grid: &Grid, origin: [i64; 3], size: [usize; 3], mut f: impl FnMut(usize, usize)) {
    // The padded index of each unwrapped coordinate along `a`, from the box's first one on.
    let padded = |a: usize| {
        let n = grid.n[a] as i64;
        let periodic = grid.boundary[a] == Boundary::Periodic;
        let mut v = if periodic { origin[a].rem_euclid(n) } else { origin[a] };
        (0..size[a]).map(move |_| {
            let at = (0..n).contains(&v).then_some(v as usize + 1);
            v += 1;
            if periodic && v == n {
                v = 0;
            }
            at
        })
    };
    let (nxp, plane) = (grid.np[0], grid.plane());
    let mut i = 0;
    for z in padded(2) {
        for y in padded(1) {
            for x in padded(0) {
                if let (Some(z), Some(y), Some(x)) = (z, y, x) {
                    f(i, z * plane + y * nxp + x);
                }
                i += 1;
            }
        }
    }
}
