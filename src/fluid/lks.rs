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
//! each a rayon task per `z` plane: [`strain()`] (Eq. 2.20 on `u`), [`moments`] (Eq. 2.20 on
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

/// Calls a plane kernel, compiled a second time for AVX2 and chosen at run time. The two
/// builds do the same IEEE operations in the same order (no FMA contraction), so results are
/// bit-identical whichever runs.
macro_rules! simd {
    ($kernel:ident ( $($arg:expr),* )) => {{
        #[cfg(target_arch = "x86_64")]
        {
            #[target_feature(enable = "avx2")]
            unsafe fn wide(f: impl FnOnce()) {
                f()
            }
            if std::arch::is_x86_feature_detected!("avx2") {
                // SAFETY: the CPU has AVX2.
                unsafe { wide(#[inline(always)] || $kernel($($arg),*)) }
            } else {
                $kernel($($arg),*)
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            $kernel($($arg),*)
        }
    }};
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

/// Runs `$body` over the padded x indices of `$range`, with `$w` bound to a `const usize`
/// lane count: [`Real::LANES`] of type `$r` nodes at a time (8 for f32, 4 for f64), then 4,
/// then one at a time for the tail. A lane count is a constant per loop, so each loop is a
/// separate monomorphised body (the branch on `LANES` folds away); every lane does the same
/// IEEE operations in the same order, so the width never changes a result.
macro_rules! lanes_over {
    ($r:ty, $range:expr, |$x:ident, $w:ident| $body:block) => {{
        let range = $range;
        let mut $x = range.start;
        if <$r as Real>::LANES == 2 * LANES {
            while $x + 2 * LANES <= range.end {
                {
                    const $w: usize = 2 * LANES;
                    $body
                }
                $x += 2 * LANES;
            }
        }
        while $x + LANES <= range.end {
            {
                const $w: usize = LANES;
                $body
            }
            $x += LANES;
        }
        while $x < range.end {
            {
                const $w: usize = 1;
                $body
            }
            $x += 1;
        }
    }};
}

/// `W` consecutive values of component `c` of `f` from flat index `at`.
///
/// # Safety
/// `at..at + W` are real or halo nodes of `f`.
#[inline(always)]
unsafe fn load<R: Real, const W: usize>(f: &Field<R>, at: usize, c: usize) -> [R; W] {
    std::array::from_fn(|l| unsafe { f.read(at + l, c) })
}

/// Writes `W` lanes of component `c` at in-plane offset `o` of a plane chunk.
///
/// # Safety
/// `c * plane + o + W <= chunk.len()`.
#[inline(always)]
unsafe fn store<R: Real, const W: usize>(chunk: &mut [R], plane: usize, c: usize, o: usize, v: [R; W]) {
    for (l, x) in v.into_iter().enumerate() {
        unsafe { put(chunk, c * plane + o + l, x) };
    }
}

/// Pass 1: strain rate `S_αβ` at every real node from Eq. (2.20) applied to `u`.
/// Wall nodes get garbage here and are overwritten by the boundary.
pub fn strain<R: Real>(grid: &Grid, flow: &Field<R>, out: &mut Field<R>) {
    let off = flow.neighbour_offsets();
    let plane = out.plane();
    par_planes(out, grid.real_range(2), |z, chunk| {
        simd!(strain_plane(grid, flow, &off, plane, z, chunk));
    });
}

/// One `z` plane of [`strain`].
#[inline(always)]
fn strain_plane<R: Real>(grid: &Grid, flow: &Field<R>, off: &[isize; Q], plane: usize, z: usize, chunk: &mut [R]) {
    for y in grid.real_range(1) {
        // SAFETY: every lane is a real node of plane z.
        lanes_over!(R, grid.real_range(0), |x, W| {
            let s = unsafe { strain_lanes::<R, W>(flow, off, flow.index(x, y, z)) };
            for (k, v) in s.into_iter().enumerate() {
                unsafe { store(chunk, plane, k, grid.in_plane(x, y), v) };
            }
        });
    }
}

/// `S_αβ = ∂_β u_α + ∂_α u_β` (Eq. 2.20) at `W` nodes from flat index `at`, in the order of
/// [`strain::SYM`].
///
/// # Safety
/// `at..at + W` are real nodes of `flow`.
#[inline(always)]
pub(crate) unsafe fn strain_lanes<R: Real, const W: usize>(flow: &Field<R>, off: &[isize; Q], at: usize) -> [[R; W]; 6] {
    // du[α][β] = 10 ∂_β u_α
    let mut du = [[[R::zero(); W]; 3]; 3];
    crate::each_direction!(moving, I => {
        let nb = (at as isize + off[I]) as usize;
        for a in 0..3 {
            // SAFETY: neighbours of real nodes are real or halo nodes.
            let v = unsafe { load::<R, W>(flow, nb, flow::U + a) };
            for b in 0..3 {
                if CF[I][b] != 0.0 {
                    for l in 0..W {
                        du[a][b][l] += R::lit(CF[I][b]) * v[l];
                    }
                }
            }
        }
    });
    let g = R::lit(GRAD_SCALE);
    let mut s = [[R::zero(); W]; 6];
    for a in 0..3 {
        for b in a..3 {
            for l in 0..W {
                s[strain::at(a, b)][l] = g * (du[a][b][l] + du[b][a][l]);
            }
        }
    }
    s
}

/// The local part of the moments at `W` nodes: `A`, `C` and `u` (the `B` before viscosity
/// and force), from `p`, `u` and `S`.
#[inline(always)]
pub(crate) fn local_moments<R: Real, const W: usize>(p: [R; W], u: [[R; W]; 3], s: [[R; W]; 6]) -> [[R; W]; moment::N] {
    let mut m = [[R::zero(); W]; moment::N];
    for l in 0..W {
        let u2 = u[0][l] * u[0][l] + u[1][l] * u[1][l] + u[2][l] * u[2][l];
        m[moment::A][l] = R::lit(3.0) * p[l] - R::lit(1.5) * u2;
    }
    for a in 0..3 {
        m[moment::B + a] = u[a];
        for b in a..3 {
            let k = strain::at(a, b);
            for l in 0..W {
                m[moment::C + k][l] = R::lit(4.5) * u[a][l] * u[b][l] + R::lit(0.75) * s[k][l];
            }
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
    let ctx = MomentInputs { grid, flow, strain_rate, mu, body_force, soff, voff, plane };
    par_planes(out, grid.real_range(2), |z, chunk| {
        simd!(moment_plane(&ctx, z, chunk));
    });
}

/// What [`moment_plane`] reads.
struct MomentInputs<'a, R, V> {
    grid: &'a Grid,
    flow: &'a Field<R>,
    strain_rate: &'a Field<R>,
    mu: &'a V,
    body_force: [R; 3],
    soff: [isize; Q],
    voff: [isize; Q],
    plane: usize,
}

/// One `z` plane of [`moments`].
#[inline(always)]
fn moment_plane<R: Real, V: Viscosity<R>>(c: &MomentInputs<'_, R, V>, z: usize, chunk: &mut [R]) {
    let (grid, flow, strain_rate) = (c.grid, c.flow, c.strain_rate);
    for y in grid.real_range(1) {
        // SAFETY: every lane is a real node of plane z.
        lanes_over!(R, grid.real_range(0), |x, W| {
            let sat = strain_rate.index(x, y, z);
            let vat = z * grid.plane() + grid.in_plane(x, y);
            let div = unsafe { viscous_lanes::<R, V, W>(strain_rate, &c.soff, sat, c.mu, &c.voff, vat) };
            let fat = flow.index(x, y, z);
            let p = unsafe { load::<R, W>(flow, fat, flow::P) };
            let u = std::array::from_fn(|a| unsafe { load::<R, W>(flow, fat, flow::U + a) });
            let s = std::array::from_fn(|k| unsafe { load::<R, W>(strain_rate, sat, k) });
            let mut m = local_moments(p, u, s);
            for a in 0..3 {
                for l in 0..W {
                    m[moment::B + a][l] += div[a][l] + c.body_force[a];
                }
            }
            for (k, v) in m.into_iter().enumerate() {
                unsafe { store(chunk, c.plane, k, grid.in_plane(x, y), v) };
            }
        });
    }
}

/// The viscous term `∂_β[μ S_αβ]` of Eq. (2.19) by Eq. (2.20) at `W` nodes:
/// `(1/10) Σ_i μ(x+c_i) Σ_β S_αβ(x+c_i) c_iβ`.
///
/// # Safety
/// `sat..sat + W` (strain) and `vat..vat + W` (viscosity) are real nodes.
#[inline(always)]
unsafe fn viscous_lanes<R: Real, V: Viscosity<R>, const W: usize>(
    strain_rate: &Field<R>,
    soff: &[isize; Q],
    sat: usize,
    mu: &V,
    voff: &[isize; Q],
    vat: usize,
) -> [[R; W]; 3] {
    let mut div = [[R::zero(); W]; 3];
    crate::each_direction!(moving, I => {
        let nb = (sat as isize + soff[I]) as usize;
        let vnb = (vat as isize + voff[I]) as usize;
        let w: [R; W] = std::array::from_fn(|l| if V::UNIFORM { R::one() } else { mu.at(vnb + l) });
        for a in 0..3 {
            let mut sc = [R::zero(); W];
            for b in 0..3 {
                if CF[I][b] != 0.0 {
                    // SAFETY: neighbour of a real node.
                    let t = unsafe { load::<R, W>(strain_rate, nb, strain::at(a, b)) };
                    for l in 0..W {
                        sc[l] += R::lit(CF[I][b]) * t[l];
                    }
                }
            }
            for l in 0..W {
                div[a][l] += w[l] * sc[l];
            }
        }
    });
    let scale = if V::UNIFORM { R::lit(GRAD_SCALE) * mu.at(0) } else { R::lit(GRAD_SCALE) };
    div.map(|d| d.map(|v| scale * v))
}

/// Neighbour offsets in a one-component field of `grid`.
pub(crate) fn grid_offsets_1(grid: &Grid) -> [isize; Q] {
    let (sy, sz) = (grid.np[0] as isize, grid.plane() as isize);
    std::array::from_fn(|i| {
        let c = crate::lattice::C[i];
        c[0] as isize + c[1] as isize * sy + c[2] as isize * sz
    })
}

/// `g_i^c` of Eq. (2.19) in direction `i` from the moments at flat indices `at..at + W`
/// (W neighbouring nodes along x, computed together so the compiler packs them into SIMD).
///
/// # Safety
/// `at..at + W` are real or halo nodes of `m`.
#[inline(always)]
pub(crate) unsafe fn post_collision<R: Real, const W: usize>(m: &Field<R>, at: usize, i: usize) -> [R; W] {
    let c = CF[i];
    // SAFETY: the caller guarantees the W nodes exist.
    let load = |comp: usize| -> [R; W] { std::array::from_fn(|l| unsafe { m.read(at + l, comp) }) };
    let mut g = load(moment::A);
    for a in 0..3 {
        if c[a] != 0.0 {
            let b = load(moment::B + a);
            for l in 0..W {
                g[l] += R::lit(3.0 * c[a]) * b[l];
            }
            for bb in a..3 {
                if c[bb] != 0.0 {
                    let w = if a == bb { c[a] * c[bb] } else { 2.0 * c[a] * c[bb] };
                    let t = load(moment::C + strain::at(a, bb));
                    for l in 0..W {
                        g[l] += R::lit(w) * t[l];
                    }
                }
            }
        }
    }
    g.map(|v| R::lit(E[i]) * v)
}

/// Gathers `W` consecutive nodes of a row starting at padded `(x, y, z)` into `chunk`.
///
/// # Safety
/// The `W` nodes are fluid nodes of plane `z`, whose chunk is `chunk`.
#[inline(always)]
unsafe fn gather_lanes<R: Real, const W: usize>(
    grid: &Grid,
    m: &Field<R>,
    off: &[isize; Q],
    chunk: &mut [R],
    [x, y, z]: [usize; 3],
) {
    let at = m.index(x, y, z);
    let mut acc = [[R::zero(); W]; 4];
    crate::each_direction!(all, I => {
        let src = (at as isize - off[I]) as usize;
        // SAFETY: x − c_i of a fluid node is a real or halo node.
        let g = unsafe { post_collision::<R, W>(m, src, I) };
        for l in 0..W {
            acc[0][l] += g[l];
        }
        for a in 0..3 {
            if CF[I][a] != 0.0 {
                for l in 0..W {
                    acc[1 + a][l] += R::lit(CF[I][a]) * g[l];
                }
            }
        }
    });
    let plane = m.plane();
    let o = grid.in_plane(x, y);
    for (c, lanes) in acc.into_iter().enumerate() {
        let scale = if c == flow::P { R::lit(1.0 / 3.0) } else { R::one() };
        for (l, v) in lanes.into_iter().enumerate() {
            // SAFETY: fluid node of this plane.
            unsafe { put(chunk, c * plane + o + l, scale * v) };
        }
    }
}

/// One `z` plane of [`gather`].
#[inline(always)]
fn gather_plane<R: Real>(grid: &Grid, m: &Field<R>, off: &[isize; Q], z: usize, chunk: &mut [R]) {
    for y in grid.fluid_range(1) {
        // SAFETY: every lane is a fluid node of plane z.
        lanes_over!(R, grid.fluid_range(0), |x, W| {
            unsafe { gather_lanes::<R, W>(grid, m, off, chunk, [x, y, z]) };
        });
    }
}

/// The watchdog's reduction over a finished plane: largest `|u|²` and where. Kept apart
/// from the stencil loops so that they stay branch-free and vectorise.
fn plane_max_speed<R: Real>(grid: &Grid, plane: usize, chunk: &[R]) -> PlaneMax {
    let mut best = PlaneMax::default();
    for y in grid.fluid_range(1) {
        for x in grid.fluid_range(0) {
            let o = grid.in_plane(x, y);
            let u = |a: usize| chunk[(flow::U + a) * plane + o].wide();
            let u2 = u(0) * u(0) + u(1) * u(1) + u(2) * u(2);
            if !(u2 <= best.u2) && !best.u2.is_nan() {
                best = PlaneMax { u2, at: [x, y] };
            }
        }
    }
    best
}

/// Nodes along x that the kernels compute together at least (f64's [`Real::LANES`]; f32
/// runs twice as many, then this many for the row's tail).
pub const LANES: usize = 4;

/// Pass 3: streaming as a gather, Eqs. (2.11), (2.13), (2.14), at every fluid node.
/// Returns nothing; `plane_max[z]` receives each plane's largest `|u|²`.
pub fn gather<R: Real>(grid: &Grid, m: &Field<R>, out: &mut Field<R>, plane_max: &mut [PlaneMax]) {
    let off = m.neighbour_offsets();
    let plane = out.plane();
    debug_assert_eq!(plane, m.plane());
    let stride = out.plane_stride();
    let zr = grid.fluid_range(2);
    out.data
        .par_chunks_mut(stride)
        .zip(plane_max.par_iter_mut())
        .enumerate()
        .filter(|(z, _)| zr.contains(z))
        .for_each(|(z, (chunk, pmax))| {
            simd!(gather_plane(grid, m, &off, z, chunk));
            *pmax = plane_max_speed(grid, plane, chunk);
        });
}
