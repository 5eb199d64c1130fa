//! No-slip walls as wall nodes that hold `u = u_w`.
//!
//! A walled axis of length `L` has wall nodes at coordinates `0` and `L` (see
//! [`crate::grid`]), so the distance between the walls is exactly `L` and `Γ = 2u_w/L_z` is
//! exact. The fluid nodes next to a wall use the bulk stencils unchanged; what they need
//! from the wall node — its strain rate, its moments — is computed here with second-order
//! one-sided differences along the wall normal (`(−3f₀ + 4f₁ − f₂)/2`) and central
//! differences along the wall. Pressure at a wall node is extrapolated with zero normal
//! gradient to second order, `p_w = (4p₁ − p₂)/3`, along the inward normal.
//!
//! A linear (Couette) profile is reproduced exactly, and a parabolic one to round-off in the
//! one-sided differences, so the scheme stays second order up to the wall.

use super::moments::{Viscosity, flow, local_moments, moment, strain};
use crate::grid::{Field, Grid};
use crate::real::Real;

/// Padded coordinates of every real node that lies on a wall, or an out-of-memory error.
pub fn wall_nodes(grid: &Grid) -> crate::error::Result<Vec<[usize; 3]>> {
    let mut out = crate::error::try_with_capacity(grid.nodes() - grid.fluid_nodes(), "the wall node list")?;
    for z in grid.real_range(2) {
        for y in grid.real_range(1) {
            for x in grid.real_range(0) {
                let node = [x, y, z];
                if (0..3).any(|a| grid.is_wall(a, node[a] - 1)) {
                    out.push(node);
                }
            }
        }
    }
    Ok(out)
}

/// Shifts a padded node by `k` along `axis`.
#[inline]
fn shifted(node: [usize; 3], axis: usize, k: isize) -> [usize; 3] {
    let mut n = node;
    n[axis] = (n[axis] as isize + k) as usize;
    n
}

/// `∂/∂x_axis` of `val` at a wall node: one-sided (second order) across a wall, central along it.
fn d_axis<R: Real>(grid: &Grid, node: [usize; 3], axis: usize, val: impl Fn([usize; 3]) -> R) -> R {
    let i = node[axis] - 1;
    if grid.is_wall(axis, i) {
        let s: isize = if i == 0 { 1 } else { -1 };
        let d = R::lit(-1.5) * val(node) + R::lit(2.0) * val(shifted(node, axis, s))
            - R::lit(0.5) * val(shifted(node, axis, 2 * s));
        R::lit(s as f64) * d
    } else {
        R::lit(0.5) * (val(shifted(node, axis, 1)) - val(shifted(node, axis, -1)))
    }
}

/// Sum of the inward unit normals of the walls a node lies on.
fn inward(grid: &Grid, node: [usize; 3]) -> [isize; 3] {
    std::array::from_fn(|a| {
        let i = node[a] - 1;
        if !grid.is_wall(a, i) {
            0
        } else if i == 0 {
            1
        } else {
            -1
        }
    })
}

/// Node reached from `node` by `k` steps along the inward normal.
fn along(node: [usize; 3], n: [isize; 3], k: isize) -> [usize; 3] {
    std::array::from_fn(|a| (node[a] as isize + k * n[a]) as usize)
}

/// Second-order zero-normal-gradient value at a wall node: `(4 f₁ − f₂)/3`.
pub fn extrapolate<R: Real>(grid: &Grid, node: [usize; 3], val: impl Fn([usize; 3]) -> R) -> R {
    let n = inward(grid, node);
    (R::lit(4.0) * val(along(node, n, 1)) - val(along(node, n, 2))) * R::lit(1.0 / 3.0)
}

/// Strain rate `S_αβ` at one wall node (padded coordinates), in the order of
/// [`strain::SYM`].
pub fn wall_node_strain<R: Real>(grid: &Grid, node: [usize; 3], flow_f: &Field<R>) -> [R; strain::N] {
    // du[a][b] = ∂_b u_a, each once.
    let du: [[R; 3]; 3] = std::array::from_fn(|a| {
        std::array::from_fn(|b| d_axis(grid, node, b, |n| flow_f.get(n[0], n[1], n[2], flow::U + a)))
    });
    let mut s = [R::zero(); strain::N];
    for a in 0..3 {
        for b in a..3 {
            s[strain::at(a, b)] = du[a][b] + du[b][a];
        }
    }
    s
}

/// Moments `(A, B, C)` at one wall node (padded coordinates), with `∂_β[μ S_αβ]` by
/// `d_axis` (one-sided across the wall), before any node force; `strain_at(node, k)` is
/// component `k` of the strain rate at a padded node.
pub fn wall_node_moments<R: Real, V: Viscosity<R>>(
    grid: &Grid,
    node: [usize; 3],
    flow_f: &Field<R>,
    strain_at: impl Fn([usize; 3], usize) -> R,
    mu: &V,
    body_force: [R; 3],
) -> [R; moment::N] {
    let mu_at = |n: [usize; 3]| mu.at(n[2] * grid.plane() + grid.in_plane(n[0], n[1]));
    let [x, y, z] = node;
    let p = flow_f.get(x, y, z, flow::P);
    let u = std::array::from_fn(|a| flow_f.get(x, y, z, flow::U + a));
    let s = std::array::from_fn(|k| strain_at(node, k));
    let m1 = local_moments::<R, 1>([p], u.map(|v: R| [v]), s.map(|v: R| [v]));
    let mut m: [R; moment::N] = m1.map(|v| v[0]);
    for a in 0..3 {
        let mut div = R::zero();
        for b in 0..3 {
            div += d_axis(grid, node, b, |n| mu_at(n) * strain_at(n, strain::at(a, b)));
        }
        m[moment::B + a] += div + body_force[a];
    }
    m
}

/// Velocity of the wall a node lies on: `velocity[axis][side]`, the first walled axis of
/// z, y, x that the node touches.
fn wall_velocity_of(grid: &Grid, node: [usize; 3], velocity: &[[[f64; 3]; 2]; 3]) -> [f64; 3] {
    for a in [2, 1, 0] {
        let i = node[a] - 1;
        if grid.is_wall(a, i) {
            return velocity[a][if i == 0 { 0 } else { 1 }];
        }
    }
    [0.0; 3]
}

/// Sets `u = u_w` and the extrapolated pressure at the wall nodes of the new flow field.
pub fn wall_flow<R: Real>(grid: &Grid, walls: &[[usize; 3]], velocity: &[[[f64; 3]; 2]; 3], out: &mut Field<R>) {
    for &node in walls {
        let [x, y, z] = node;
        let uw = wall_velocity_of(grid, node, velocity);
        let p = extrapolate(grid, node, |n| out.get(n[0], n[1], n[2], flow::P));
        out.set(x, y, z, flow::P, p);
        for (a, &v) in uw.iter().enumerate() {
            out.set(x, y, z, flow::U + a, R::lit(v));
        }
    }
}
