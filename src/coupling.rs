//! Coupling of the membrane particles and the lattice (§2.2): trilinear interpolation of
//! the fluid velocity to a particle, Eq. (2.6), and spreading of its force to the eight
//! nodes of the cube that contains it, Eqs. (2.7)–(2.9).
//!
//! Particle positions are kept unwrapped on periodic axes (a body may travel many domain
//! lengths down a pipe); the cube's node indices are wrapped here.

use crate::fluid::{Fluid, NodeForce};
use crate::grid::{Boundary, Grid};
use crate::real::Real;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Which fluid velocity the membrane particles move with (Eq. 2.5).
///
/// The force of Eq. (2.19) enters `g_i^c` as a shift of the velocity, so the scheme streams
/// the momentum `u + F`, and `u = Σ g_i c_i` (Eq. 2.14) lags it by `F`: under a steady
/// irrotational force the scheme settles to `u = −F` instead of `u = 0`
/// (`examples/probes/probe_force.rs` measures `u/F = −0.998`). Moving the particles with `u`
/// therefore pushes them against their own force: an inflated capsule keeps inflating
/// (`examples/probes/probe_inflate.rs`) and membranes stiffer than K¹ ≈ 3.8e-4 blow up at
/// l0 = 1.44. Moving them with `u + F` stops the inflation and raises that limit to 0.065
/// (see [`crate::limits::k1_limit`]); the enclosed volume then leaks slowly instead (`docs/results.md`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum CouplingVelocity {
    /// `u + F` interpolated trilinearly (default).
    #[default]
    Streamed,
    /// `u` of Eq. (2.14) interpolated trilinearly, as in the paper.
    Paper,
}

/// The cube of lattice nodes around a point and the trilinear weights ω(Ψ) of Fig. 4:
/// each weight is the volume of the cuboid diagonally opposite its node.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cube {
    /// Real node coordinates of the 8 corners.
    pub nodes: [[usize; 3]; 8],
    /// Weights, summing to 1.
    pub weights: [f64; 8],
}

/// Lower corner index on one axis and the fractional offset from it.
fn axis_cell(grid: &Grid, axis: usize, r: f64) -> (usize, usize, f64) {
    let n = grid.n[axis];
    let fl = r.floor();
    let frac = r - fl;
    match grid.boundary[axis] {
        Boundary::Periodic => {
            let i0 = (fl as i64).rem_euclid(n as i64) as usize;
            let i1 = if i0 + 1 == n { 0 } else { i0 + 1 };
            (i0, i1, frac)
        }
        Boundary::Wall => {
            let i0 = (fl.max(0.0) as usize).min(n - 2);
            (i0, i0 + 1, r - i0 as f64)
        }
    }
}

/// The cube containing point `r` (lattice coordinates).
pub fn cube(grid: &Grid, r: &Vector3<f64>) -> Cube {
    let cells: [(usize, usize, f64); 3] = std::array::from_fn(|a| axis_cell(grid, a, r[a]));
    let mut nodes = [[0; 3]; 8];
    let mut weights = [0.0; 8];
    for (k, (node, w)) in nodes.iter_mut().zip(weights.iter_mut()).enumerate() {
        let mut weight = 1.0;
        for a in 0..3 {
            let upper = (k >> a) & 1 == 1;
            let (i0, i1, f) = cells[a];
            node[a] = if upper { i1 } else { i0 };
            weight *= if upper { f } else { 1.0 - f };
        }
        *w = weight;
    }
    Cube { nodes, weights }
}

/// Fluid velocity at point `r` by trilinear interpolation, Eq. (2.6).
pub fn interpolate<R: Real>(fluid: &Fluid<R>, r: &Vector3<f64>) -> Vector3<f64> {
    let c = cube(&fluid.grid, r);
    let mut u = Vector3::zeros();
    for (node, w) in c.nodes.iter().zip(c.weights) {
        u += Vector3::from(fluid.velocity(*node)) * w;
    }
    u
}

/// Appends the eight node shares `ω(Ψ) F` of force `f` at point `r`, Eqs. (2.7)–(2.8).
pub fn spread(grid: &Grid, r: &Vector3<f64>, f: &Vector3<f64>, out: &mut Vec<NodeForce>) {
    let c = cube(grid, r);
    for (node, w) in c.nodes.iter().zip(c.weights) {
        out.push(NodeForce { node: *node, force: [f.x * w, f.y * w, f.z * w] });
    }
}

/// The spread force density F(x) on the real nodes, dense, reset cheaply each step by
/// clearing only the nodes it touched.
#[derive(Clone, Debug)]
pub struct ForceDensity {
    n: [usize; 3],
    values: Vec<[f64; 3]>,
    touched: Vec<usize>,
}

impl ForceDensity {
    /// All zero on `grid`'s real nodes, or an out-of-memory error.
    pub fn new(grid: &Grid) -> crate::error::Result<Self> {
        let values = crate::error::try_filled(grid.nodes(), [0.0; 3], "the spread force density")?;
        Ok(ForceDensity { n: grid.n, values, touched: Vec::new() })
    }

    fn flat(&self, node: &[usize; 3]) -> usize {
        node[0] + self.n[0] * (node[1] + self.n[1] * node[2])
    }

    /// Replaces the field by the sum of `forces` (in their order, so deterministic).
    pub fn assign(&mut self, forces: &[NodeForce]) {
        for &i in &self.touched {
            self.values[i] = [0.0; 3];
        }
        self.touched.clear();
        for f in forces {
            let i = self.flat(&f.node);
            for a in 0..3 {
                self.values[i][a] += f.force[a];
            }
            self.touched.push(i);
        }
    }

    /// F at real node `node`.
    pub fn at(&self, node: &[usize; 3]) -> [f64; 3] {
        self.values[self.flat(node)]
    }
}

/// Force density at point `r` by the same trilinear weights as Eq. (2.6).
pub fn interpolate_force(grid: &Grid, density: &ForceDensity, r: &Vector3<f64>) -> Vector3<f64> {
    let c = cube(grid, r);
    let mut f = Vector3::zeros();
    for (node, w) in c.nodes.iter().zip(c.weights) {
        f += Vector3::from(density.at(node)) * w;
    }
    f
}
