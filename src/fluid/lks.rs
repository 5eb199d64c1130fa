//! The lattice kinetic scheme for pressure and velocity: Eqs. (2.11), (2.13), (2.14), (2.19).
//!
//! No distribution function is stored. The post-collision function of Eq. (2.19) is fixed at
//! each node by ten numbers — a scalar `A`, a vector `B` and a symmetric tensor `C` —
//!
//! ```text
//! g_i^c = E_i [ A + 3 c_i·B + c_iα c_iβ C_αβ ]
//! A     = 3p − (3/2)|u|²
//! B_α   = u_α + ∂_β[μ S_αβ] + F_α                  (S_αβ = ∂_β u_α + ∂_α u_β)
//! C_αβ  = (9/2) u_α u_β + (3/4) S_αβ
//! ```
//!
//! and streaming (2.11) followed by (2.13)–(2.14) is a gather of those moments:
//! `p(x, t+1) = (1/3) Σ_i g_i^c(x − c_i, t)`, `u(x, t+1) = Σ_i c_i g_i^c(x − c_i, t)`.
//!
//! With the 3/4 coefficient the scheme has no viscosity of its own: the kinematic viscosity
//! is the explicit term's μ (lattice units, ρ = 1). A step is three passes over the domain,
//! each a rayon task per `z` plane: [`strain`] (Eq. 2.20 on `u`), [`moments`] (Eq. 2.20 on
//! `μS`, plus the local terms) and [`gather`]. Wall nodes are handled by
//! [`super::boundary`] between the passes.

use crate::grid::{Field, Grid};
use crate::lattice::{CF, E, GRAD_SCALE, Q};
use crate::real::Real;
use rayon::prelude::*;

/// Components of the flow field: pressure and velocity.
pub mod flow {
    /// Pressure `p`.
    pub const P: usize = 0;
    /// First velocity component; `U + α` is `u_α`.
    pub const U: usize = 1;
    /// Number of components.
    pub const N: usize = 4;
}

/// Components of the strain-rate field `S_αβ = ∂_β u_α + ∂_α u_β` (symmetric, 6 stored).
pub mod strain {
    /// Number of components.
    pub const N: usize = 6;
    /// Component index of `S_αβ`.
    pub const fn at(a: usize, b: usize) -> usize {
        SYM[a][b]
    }
    /// Symmetric index table: xx yy zz xy xz yz.
    pub const SYM: [[usize; 3]; 3] = [[0, 3, 4], [3, 1, 5], [4, 5, 2]];
}

/// Components of the moment field `(A, B, C)` that fixes `g_i^c`.
pub mod moment {
    /// The scalar `A`.
    pub const A: usize = 0;
    /// First component of `B`; `B + α` is `B_α`.
    pub const B: usize = 1;
    /// First component of `C`, in the order of [`super::strain::SYM`].
    pub const C: usize = 4;
    /// Number of components.
    pub const N: usize = 10;
}

/// The largest `|u|²` of one `z` plane and where it was, for the watchdog.
#[derive(Clone, Copy, Debug, Default)]
pub struct PlaneMax {
    /// Largest `|u|²` in the plane, or NaN if any value was not finite.
    pub u2: f64,
    /// Padded `(x, y)` of that node.
    pub at: [usize; 2],
}

/// Where the viscosity μ comes from.
pub trait Viscosity<R>: Sync {
    /// μ at flat index `at` of a one-component field.
    fn at(&self, at: usize) -> R;
    /// Whether μ is the same everywhere (lets the kernel skip the per-neighbour read).
    const UNIFORM: bool;
}

/// One viscosity everywhere (η = 1).
pub struct Uniform<R>(pub R);

impl<R: Real> Viscosity<R> for Uniform<R> {
    #[inline(always)]
    fn at(&self, _: usize) -> R {
        self.0
    }
    const UNIFORM: bool = true;
}

/// A viscosity field μ(φ), one component per node.
pub struct PerNode<'a, R>(pub &'a Field<R>);

impl<R: Real> Viscosity<R> for PerNode<'_, R> {
    #[inline(always)]
    fn at(&self, at: usize) -> R {
        // SAFETY: callers pass indices of real nodes or their halo neighbours.
        unsafe { self.0.read(at, 0) }
    }
    const UNIFORM: bool = false;
}

/// Runs `f(z, plane_chunk)` in parallel for each padded `z` plane in `planes`.
pub(crate) fn par_planes<R: Real>(
    out: &mut Field<R>,
    planes: std::ops::Range<usize>,
    f: impl Fn(usize, &mut [R]) + Sync + Send,
) {
    let stride = out.plane_stride();
    out.data
        .par_chunks_mut(stride)
        .enumerate()
        .filter(|(z, _)| planes.contains(z))
        .for_each(|(z, chunk)| f(z, chunk));
}

/// Unchecked write into a plane chunk.
///
/// # Safety
/// `at < chunk.len()`.
#[inline(always)]
pub(crate) unsafe fn put<R>(chunk: &mut [R], at: usize, v: R) {
    debug_assert!(at < chunk.len());
    unsafe { *chunk.get_unchecked_mut(at) = v }
}

/// Pass 1: strain rate `S_αβ` at every real node from Eq. (2.20) applied to `u`.
/// Wall nodes get garbage here and are overwritten by the boundary.
pub fn strain<R: Real>(grid: &Grid, flow: &Field<R>, out: &mut Field<R>) {
    let off = flow.neighbour_offsets();
    let plane = out.plane();
    let g = R::lit(GRAD_SCALE);
    par_planes(out, grid.real_range(2), |z, chunk| {
        for y in grid.real_range(1) {
            for x in grid.real_range(0) {
                let at = flow.index(x, y, z);
                // du[α][β] = ∂_β u_α
                let mut du = [[R::zero(); 3]; 3];
                crate::each_direction!(moving, I => {
                    let nb = (at as isize + off[I]) as usize;
                    for a in 0..3 {
                        // SAFETY: neighbours of real nodes are real or halo nodes.
                        let v = unsafe { flow.read(nb, flow::U + a) };
                        for b in 0..3 {
                            if CF[I][b] != 0.0 {
                                du[a][b] += R::lit(CF[I][b]) * v;
                            }
                        }
                    }
                });
                let o = grid.in_plane(x, y);
                for a in 0..3 {
                    for b in a..3 {
                        // SAFETY: o is a real node of this plane, c < ncomp.
                        unsafe { put(chunk, strain::at(a, b) * plane + o, g * (du[a][b] + du[b][a])) };
                    }
                }
            }
        }
    });
}

/// The local part of the moments: `A`, `C` and `u` (the `B` before viscosity and force).
#[inline(always)]
pub(crate) fn local_moments<R: Real>(p: R, u: [R; 3], s: [R; 6]) -> [R; moment::N] {
    let mut m = [R::zero(); moment::N];
    let u2 = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
    m[moment::A] = R::lit(3.0) * p - R::lit(1.5) * u2;
    for a in 0..3 {
        m[moment::B + a] = u[a];
        for b in a..3 {
            let k = strain::at(a, b);
            m[moment::C + k] = R::lit(4.5) * u[a] * u[b] + R::lit(0.75) * s[k];
        }
    }
    m
}

/// Pass 2: the moments `(A, B, C)` at every real node, with `∂_β[μ S_αβ]` from Eq. (2.20)
/// and a uniform body force. Wall nodes are overwritten by the boundary afterwards.
pub fn moments<R: Real, V: Viscosity<R>>(
    grid: &Grid,
    flow: &Field<R>,
    strain_rate: &Field<R>,
    mu: &V,
    body_force: [R; 3],
    out: &mut Field<R>,
) {
    let soff = strain_rate.neighbour_offsets();
    let voff = grid_offsets_1(grid);
    let plane = out.plane();
    let g = R::lit(GRAD_SCALE);
    par_planes(out, grid.real_range(2), |z, chunk| {
        for y in grid.real_range(1) {
            for x in grid.real_range(0) {
                let sat = strain_rate.index(x, y, z);
                let vat = z * grid.plane() + grid.in_plane(x, y);
                let fat = flow.index(x, y, z);
                // div[α] = Σ_i μ(x+c_i) Σ_β S_αβ(x+c_i) c_iβ
                let mut div = [R::zero(); 3];
                crate::each_direction!(moving, I => {
                    let nb = (sat as isize + soff[I]) as usize;
                    let w = if V::UNIFORM { R::one() } else { mu.at((vat as isize + voff[I]) as usize) };
                    for a in 0..3 {
                        let mut sc = R::zero();
                        for b in 0..3 {
                            if CF[I][b] != 0.0 {
                                // SAFETY: neighbour of a real node.
                                sc += R::lit(CF[I][b]) * unsafe { strain_rate.read(nb, strain::at(a, b)) };
                            }
                        }
                        div[a] += w * sc;
                    }
                });
                let scale = if V::UNIFORM { g * mu.at(0) } else { g };
                // SAFETY: real node of the flow and strain fields.
                let (p, u, s) = unsafe { node_state(flow, fat, strain_rate, sat) };
                let mut m = local_moments(p, u, s);
                for a in 0..3 {
                    m[moment::B + a] += scale * div[a] + body_force[a];
                }
                let o = grid.in_plane(x, y);
                for (c, v) in m.into_iter().enumerate() {
                    // SAFETY: real node of this plane.
                    unsafe { put(chunk, c * plane + o, v) };
                }
            }
        }
    });
}

/// Reads `p`, `u` and `S` of one node.
///
/// # Safety
/// `fat` and `sat` are real-node indices of `flow` and `strain_rate`.
#[inline(always)]
pub(crate) unsafe fn node_state<R: Real>(
    flow: &Field<R>,
    fat: usize,
    strain_rate: &Field<R>,
    sat: usize,
) -> (R, [R; 3], [R; 6]) {
    unsafe {
        let p = flow.read(fat, flow::P);
        let u = [flow.read(fat, flow::U), flow.read(fat, flow::U + 1), flow.read(fat, flow::U + 2)];
        let s = std::array::from_fn(|k| strain_rate.read(sat, k));
        (p, u, s)
    }
}

/// Neighbour offsets in a one-component field of `grid`.
pub(crate) fn grid_offsets_1(grid: &Grid) -> [isize; Q] {
    let (sy, sz) = (grid.np[0] as isize, grid.plane() as isize);
    std::array::from_fn(|i| {
        let c = crate::lattice::C[i];
        c[0] as isize + c[1] as isize * sy + c[2] as isize * sz
    })
}

/// `g_i^c` of Eq. (2.19) in direction `i` from the moments at flat index `at`.
///
/// # Safety
/// `at` is a real or halo node of `m`.
#[inline(always)]
pub(crate) unsafe fn post_collision<R: Real>(m: &Field<R>, at: usize, i: usize) -> R {
    let c = CF[i];
    let mut g = unsafe { m.read(at, moment::A) };
    for a in 0..3 {
        if c[a] != 0.0 {
            g += R::lit(3.0 * c[a]) * unsafe { m.read(at, moment::B + a) };
            for b in a..3 {
                if c[b] != 0.0 {
                    let w = if a == b { c[a] * c[b] } else { 2.0 * c[a] * c[b] };
                    g += R::lit(w) * unsafe { m.read(at, moment::C + strain::at(a, b)) };
                }
            }
        }
    }
    R::lit(E[i]) * g
}

/// Pass 3: streaming as a gather, Eqs. (2.11), (2.13), (2.14), at every fluid node.
/// Returns nothing; `plane_max[z]` receives each plane's largest `|u|²`.
pub fn gather<R: Real>(grid: &Grid, m: &Field<R>, out: &mut Field<R>, plane_max: &mut [PlaneMax]) {
    let off = m.neighbour_offsets();
    let plane = out.plane();
    let stride = out.plane_stride();
    let zr = grid.fluid_range(2);
    out.data
        .par_chunks_mut(stride)
        .zip(plane_max.par_iter_mut())
        .enumerate()
        .filter(|(z, _)| zr.contains(z))
        .for_each(|(z, (chunk, pmax))| {
            let mut best = PlaneMax::default();
            for y in grid.fluid_range(1) {
                for x in grid.fluid_range(0) {
                    let at = m.index(x, y, z);
                    let mut acc = [R::zero(); 4];
                    crate::each_direction!(all, I => {
                        let src = (at as isize - off[I]) as usize;
                        // SAFETY: x − c_i of a fluid node is a real or halo node.
                        let g = unsafe { post_collision(m, src, I) };
                        acc[0] += g;
                        for a in 0..3 {
                            if CF[I][a] != 0.0 {
                                acc[1 + a] += R::lit(CF[I][a]) * g;
                            }
                        }
                    });
                    acc[0] = acc[0] * R::lit(1.0 / 3.0);
                    let u2 = (acc[1] * acc[1] + acc[2] * acc[2] + acc[3] * acc[3]).wide();
                    if !(u2 <= best.u2) && !best.u2.is_nan() {
                        best = PlaneMax { u2, at: [x, y] };
                    }
                    let o = grid.in_plane(x, y);
                    for (c, v) in acc.into_iter().enumerate() {
                        // SAFETY: fluid node of this plane.
                        unsafe { put(chunk, c * plane + o, v) };
                    }
                }
            }
            *pmax = best;
        });
}
