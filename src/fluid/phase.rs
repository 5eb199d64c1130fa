//! The order parameter φ that tells Fluid A (outside) from Fluid B (inside):
//! Eqs. (2.10), (2.12), (2.15)–(2.17), with the finite differences (2.20)–(2.21).
//!
//! As for the flow, no distribution is stored. The post-collision function (2.15) is fixed at
//! each node by a scalar, a vector and a tensor,
//!
//! ```text
//! f_i^c = H_i φ + F_i b + 3 E_i c_i·m + E_i c_iα c_iβ K_αβ
//! b     = p₀(φ) − κ_f φ ∇²φ − (κ_f/6)|∇φ|²
//! m     = φ u
//! K_αβ  = κ_f [ (9/2) ∂_αφ ∂_βφ − (3/2) |∇φ|² δ_αβ ]           (κ_f G_αβ, Eq. 2.17)
//! ```
//!
//! and `φ(x, t+1) = Σ_i f_i^c(x − c_i, t)`. One pass turns each node's moments into its
//! fifteen `f_i^c − H_i φ` ([`phase_moments`]), a second gathers them ([`phase_gather`]).
//! Because `Σ_i F_i = 0` the total of φ over a
//! periodic box is conserved to round-off. φ is only needed when the viscosity ratio η ≠ 1
//! (μ depends on φ) or when a user asks for the field; otherwise the solver skips all of it.

use super::moments::{doubled_off_diagonal, flow, pair_parts, strain};
use super::simd::{LANES, Planes, lanes_over, par_planes, simd, store};
use crate::grid::{Field, Grid};
use crate::lattice::{CF, E, F, GRAD_SCALE, LAPLACE_SCALE, OPPOSITE, Q};
use crate::real::Real;
use serde::{Deserialize, Serialize};

/// The phase moments of a node, as [`phase_moments`] holds them before turning them into
/// `f_i^c − H_i φ`.
pub mod pmoment {
    /// The scalar `b` weighted by `F_i`.
    pub const B: usize = 0;
    /// First component of `m = φu`.
    pub const M: usize = 1;
    /// First component of `K = κ_f G`, in the order of [`super::strain::SYM`].
    pub const K: usize = 4;
    /// Number of components.
    pub const N: usize = 10;
}

/// The van der Waals equation of state (2.16), `p₀ = φT/(1 − bφ) − aφ²`, and the
/// interface parameter κ_f.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Eos {
    /// Attraction `a` (paper: 9/49).
    pub a: f64,
    /// Excluded volume `b` (paper: 2/21).
    pub b: f64,
    /// Temperature `T` (paper: 0.55).
    pub t: f64,
    /// Interface-width parameter κ_f in (Δx)² (paper: 0.01).
    pub kappa: f64,
}

impl Default for Eos {
    fn default() -> Self {
        Eos { a: 9.0 / 49.0, b: 2.0 / 21.0, t: 0.55, kappa: 0.01 }
    }
}

impl Eos {
    /// Bulk pressure `p₀(φ)`, Eq. (2.16).
    pub fn p0(&self, phi: f64) -> f64 {
        phi * self.t / (1.0 - self.b * phi) - self.a * phi * phi
    }

    /// `dp₀/dφ`.
    pub fn dp0(&self, phi: f64) -> f64 {
        self.t / (1.0 - self.b * phi).powi(2) - 2.0 * self.a * phi
    }

    /// Chemical potential of the bulk free energy ψ with `p₀ = φψ' − ψ`:
    /// `μ_c = ψ' = T ln(φ/(1 − bφ)) + T/(1 − bφ) − 2aφ` (so `dμ_c/dφ = p₀'/φ`).
    pub fn chemical_potential(&self, phi: f64) -> f64 {
        let q = 1.0 - self.b * phi;
        self.t * (phi / q).ln() + self.t / q - 2.0 * self.a * phi
    }

    /// Coexistence values `(φ_min, φ_max)` of a flat interface (Maxwell's construction):
    /// the pressure `P` for which the outer roots `φ_l < φ_h` of `p₀(φ) = P` have equal
    /// chemical potential, i.e. `∫_{φ_l}^{φ_h} (p₀ − P)/φ² dφ = 0`. Found by bisection on `P`
    /// between the spinodal pressures. `None` above the critical point.
    pub fn coexistence(&self) -> Option<(f64, f64)> {
        let (lo, hi) = self.spinodal()?;
        let top = 1.0 / self.b - 1e-12;
        let roots = |p: f64| (bisect(|x| self.p0(x) - p, 1e-12, lo), bisect(|x| self.p0(x) - p, hi, top));
        let imbalance = |p: f64| {
            let (l, h) = roots(p);
            self.chemical_potential(h) - self.chemical_potential(l)
        };
        // Bracket P between the local minimum and maximum of p₀, clipped at p₀ > 0.
        let (pa, pb) = (self.p0(hi).max(1e-12), self.p0(lo));
        let p = bisect(imbalance, pa, pb);
        Some(roots(p))
    }

    /// The spinodal points where `p₀'(φ) = 0`, bracketing the minimum of `p₀'` found on a
    /// fine scan; `None` if `p₀` is monotone (no phase separation).
    pub fn spinodal(&self) -> Option<(f64, f64)> {
        let top = 1.0 / self.b;
        // p₀' < 0 between the spinodals; find the minimum of p₀' on a fine scan.
        let n = 4000;
        let (mut imin, mut vmin) = (0, f64::INFINITY);
        for k in 1..n {
            let v = self.dp0(top * k as f64 / n as f64);
            if v < vmin {
                (imin, vmin) = (k, v);
            }
        }
        if vmin >= 0.0 {
            return None;
        }
        let pmin = top * imin as f64 / n as f64;
        let dp0 = |x| self.dp0(x);
        Some((bisect(dp0, 1e-9, pmin), bisect(dp0, pmin, top - 1e-9)))
    }
}

/// Root of `f` in `[a, b]` by bisection; `f(a)` and `f(b)` must differ in sign.
fn bisect(f: impl Fn(f64) -> f64, mut a: f64, mut b: f64) -> f64 {
    let fa_positive = f(a) > 0.0;
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if (f(m) > 0.0) == fa_positive { a = m } else { b = m }
    }
    0.5 * (a + b)
}

/// Phase-moment pass: `b`, `m`, `K` at every real node from φ and u, turned into the
/// fifteen `f_i^c − H_i φ` of Eq. (2.15), component `i` of `out` ([`Q`] components).
pub fn phase_moments<R: Real>(grid: &Grid, eos: &Eos, phi: &Field<R>, flow_f: &Field<R>, out: &mut Field<R>) {
    par_planes(out, grid.real_range(2), |z, chunk| simd!(phase_moments_plane(grid, eos, phi, flow_f, z, chunk)));
}

/// [`phase_moments`] of padded plane `z` into its chunk of the output.
#[inline(always)]
fn phase_moments_plane<R: Real>(grid: &Grid, eos: &Eos, phi: &Field<R>, flow_f: &Field<R>, z: usize, chunk: &mut [R]) {
    let plane = grid.plane();
    let kappa = eos.kappa;
    let phis: Planes<R, 1> = Planes::around(grid, phi, z);
    let flows: Planes<R, { flow::N }> = Planes::around(grid, flow_f, z);
    for y in grid.real_range(1) {
        // A local: a store through the plane chunk cannot change it, so it is not reloaded.
        let row = grid.in_plane(0, y);
        lanes_over!(R, grid.real_range(0), |x, W| {
            let o = row + x;
            // SAFETY: real nodes and their halo neighbours.
            let p = unsafe { phis.at::<W>([0; 3], 0, o) };
            let mut grad = [[R::zero(); W]; 3];
            let mut sum = [R::zero(); W];
            crate::each_direction!(moving, I => {
                let v = unsafe { phis.at::<W>(crate::lattice::C[I], 0, o) };
                for l in 0..W {
                    sum[l] += v[l];
                }
                for a in 0..3 {
                    if CF[I][a] != 0.0 {
                        for l in 0..W {
                            grad[a][l] += R::lit(CF[I][a]) * v[l];
                        }
                    }
                }
            });
            for g in &mut grad {
                for v in g.iter_mut() {
                    *v = R::lit(GRAD_SCALE) * *v;
                }
            }
            let mut b = [R::zero(); W];
            let mut g2 = [R::zero(); W];
            for l in 0..W {
                let lap = (sum[l] - R::lit(14.0) * p[l]) * R::lit(LAPLACE_SCALE);
                g2[l] = grad[0][l] * grad[0][l] + grad[1][l] * grad[1][l] + grad[2][l] * grad[2][l];
                b[l] = R::lit(eos.p0(p[l].wide())) - R::lit(kappa) * p[l] * lap - R::lit(kappa / 6.0) * g2[l];
            }
            let mut m = [[R::zero(); W]; pmoment::N];
            m[pmoment::B] = b;
            for a in 0..3 {
                let u = unsafe { flows.at::<W>([0; 3], flow::U + a, o) };
                m[pmoment::M + a] = std::array::from_fn(|l| p[l] * u[l]);
                for c in a..3 {
                    m[pmoment::K + strain::at(a, c)] = std::array::from_fn(|l| {
                        let delta = if a == c { R::lit(1.5) * g2[l] } else { R::zero() };
                        R::lit(kappa) * (R::lit(4.5) * grad[a][l] * grad[c][l] - delta)
                    });
                }
            }
            for (i, v) in phase_post_collision(&m).into_iter().enumerate() {
                // SAFETY: a real node of this plane; the chunk holds Q components.
                unsafe { store(chunk, plane, i, o, v) };
            }
        });
    }
}

/// `f_i^c − H_i φ` of Eq. (2.15) in every direction at `W` nodes, from their phase moments
/// `m` (`b`, `m = φu`, `K`). A direction and its opposite share the even part
/// `F_i b + E_i c_iα c_iβ K_αβ`, and the odd part `3E_i c_i·m` changes sign, as in
/// [`super::moments::post_collision`]: `f_i = even + odd`, `f_ī = even − odd`.
#[inline(always)]
fn phase_post_collision<R: Real, const W: usize>(m: &[[R; W]; pmoment::N]) -> [[R; W]; Q] {
    let b = m[pmoment::B];
    let k = |p: usize, q: usize| m[pmoment::K + strain::at(p, q)];
    let mu = |a: usize| m[pmoment::M + a];
    let (kxx, kyy, kzz) = (k(0, 0), k(1, 1), k(2, 2));
    let trace: [R; W] = std::array::from_fn(|l| kxx[l] + (kyy[l] + kzz[l]));
    let k2 = doubled_off_diagonal(&k);
    let mut out = [[R::zero(); W]; Q];
    out[0] = std::array::from_fn(|l| R::lit(F[0]) * b[l]);
    crate::each_direction!(moving, I => {
        if I < OPPOSITE[I] {
            // c_i c_i : K and c_i·m with the sign of c_i's first non-zero component taken out, `s`.
            let (ckc, cm, s) = pair_parts(crate::lattice::C[I], |a| k(a, a), trace, &k2, mu);
            let even: [R; W] = std::array::from_fn(|l| R::lit(E[I]).mul_add(ckc[l], R::lit(F[I]) * b[l]));
            let e3 = R::lit(3.0 * E[I] * s as f64);
            out[I] = std::array::from_fn(|l| e3.mul_add(cm[l], even[l]));
            out[OPPOSITE[I]] = std::array::from_fn(|l| (-e3).mul_add(cm[l], even[l]));
        }
    });
    out
}

/// Phase gather, Eq. (2.10) with (2.12): `φ(x, t+1) = φ(x) + Σ_i (f_i^c − H_iφ)(x − c_i)`
/// at every fluid node, from the `f_i^c − H_iφ` of [`phase_moments`] in `m`; `plane_sum[z]` receives each plane's total of the new φ, summed in
/// `x` order.
pub fn phase_gather<R: Real>(grid: &Grid, m: &Field<R>, phi: &Field<R>, out: &mut Field<R>, plane_sum: &mut [f64]) {
    let stride = out.plane_stride();
    let zr = grid.fluid_range(2);
    use rayon::prelude::*;
    out.data
        .par_chunks_mut(stride)
        .zip(plane_sum.par_iter_mut())
        .enumerate()
        .filter(|(z, _)| zr.contains(z))
        .for_each(|(z, (chunk, total))| simd!(phase_gather_plane(grid, m, phi, z, chunk, total)));
}

/// [`phase_gather`] of padded plane `z` into its chunk of the output.
#[inline(always)]
fn phase_gather_plane<R: Real>(grid: &Grid, m: &Field<R>, phi: &Field<R>, z: usize, chunk: &mut [R], total: &mut f64) {
    let post: Planes<R, Q> = Planes::around(grid, m, z);
    let phis: Planes<R, 1> = Planes::around(grid, phi, z);
    let mut acc_plane = 0.0;
    for y in grid.fluid_range(1) {
        // A local: a store through the plane chunk cannot change it, so it is not reloaded.
        let row = grid.in_plane(0, y);
        lanes_over!(R, grid.fluid_range(0), |x, W| {
            let o = row + x;
            // SAFETY: fluid nodes; x − c_i is a real or halo node.
            let mut v = unsafe { phis.at::<W>([0; 3], 0, o) };
            crate::each_direction!(all, I => {
                let c = crate::lattice::C[I];
                // SAFETY: x − c_i is a real or halo node.
                let f = unsafe { post.at::<W>([-c[0], -c[1], -c[2]], I, o) };
                for l in 0..W {
                    v[l] += f[l];
                }
            });
            for x in v {
                acc_plane += x.wide();
            }
            // SAFETY: a fluid node of this plane.
            unsafe { store(chunk, grid.plane(), 0, o, v) };
        });
    }
    *total = acc_plane;
}

/// The viscosity field μ(φ) at every real node: [`super::series_viscosity`] of the
/// fraction `s = (φ − φ_min)/(φ_max − φ_min)` clamped to `[0, 1]`.
pub fn viscosity_from_phase<R: Real>(
    grid: &Grid,
    phi: &Field<R>,
    mu_a: f64,
    mu_b: f64,
    range: (f64, f64),
    out: &mut Field<R>,
) {
    let (lo, hi) = range;
    par_planes(out, grid.real_range(2), |z, chunk| {
        for y in grid.real_range(1) {
            for x in grid.real_range(0) {
                let s = ((phi.get(x, y, z, 0).wide() - lo) / (hi - lo)).clamp(0.0, 1.0);
                chunk[grid.in_plane(x, y)] = R::lit(super::series_viscosity(s, mu_a, mu_b));
            }
        }
    });
}
