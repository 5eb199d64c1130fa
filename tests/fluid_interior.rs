//! Fluid B painted by the host ([`Fluid::paint_interior`], how the membranes mark it): two-layer
//! Couette flow through the painted viscosity, a box that wraps on the periodic axes and stops
//! at the walls, and a second paint that returns the first one's box to μ_A.

mod common;

use capsule_lbm::fluid::{Fluid, FluidParams, InteriorBlock, series_viscosity};
use capsule_lbm::grid::{Boundary::*, Grid};

const LZ: usize = 32;

/// A fluid of viscosity `nu_a` (μ_B = η ν_a) between walls at z = 0 and z = L moving at ∓u_w.
fn couette(eta: f64, nu_a: f64, uw: f64) -> Fluid<f64> {
    let mut p = FluidParams::with_viscosity(nu_a);
    p.viscosity_ratio = eta;
    p.wall_velocity[2] = [[-uw, 0.0, 0.0], [uw, 0.0, 0.0]];
    Fluid::new(Grid::new([2, 2, LZ], [Periodic, Periodic, Wall]), p, |_| 0.0)
}

/// The upper half `z > L/2` as fluid B, as the membrane marker paints a plane interface at
/// a node: the cell fractions 0, ½, 1 smoothed once by `[¼, ½, ¼]` (⅛, ½, ⅞ at L/2 − 1, L/2,
/// L/2 + 1), in a box that starts at x = −3, y = −1 and spans 5 × 4 nodes, so it wraps around
/// the 2 × 2 periodic plane twice, and runs past the upper wall.
fn upper_half() -> InteriorBlock {
    let h = LZ / 2 - 1;
    let size = [5, 4, LZ];
    let mut fraction = Vec::new();
    for k in 0..size[2] {
        let s = [0.125, 0.5, 0.875].get(k).copied().unwrap_or(1.0);
        fraction.extend(std::iter::repeat_n(s, size[0] * size[1]));
    }
    InteriorBlock { origin: [-3, -1, h as i64], size, fraction }
}

/// Steady two-layer Couette flow through the painted μ(z), after 20 viscous times, against
/// the piecewise-linear profile of a sharp interface at L/2 and the profile of uniform stress
/// through the painted μ, `u = −u_w + 2u_w I(z)/I(L)`, `I(z) = ∫₀^z dz'/μ` (trapezoid over the
/// nodes). The scheme's viscous term differences μ across the ramp at second order, so
/// neither is exact: measured 0.83 % and 0.83 % of u_w (the phase field's ramp: 1.0 % and
/// 0.74 %, `tests/fluid_phase.rs`).
#[test]
fn a_painted_layer_carries_the_two_layer_couette_profile() {
    let (eta, nu_a, uw) = (4.0, 0.05, 0.01);
    let mut f = couette(eta, nu_a, uw);
    f.paint_interior([&upper_half()]);
    let mu = |z: usize| f.viscosity([0, 0, z]);
    assert_eq!((mu(0), mu(LZ / 2 - 2), mu(LZ / 2 + 2), mu(LZ)), (nu_a, nu_a, eta * nu_a, eta * nu_a));
    assert_eq!(mu(LZ / 2), series_viscosity(0.5, nu_a, eta * nu_a));
    for x in 0..2 {
        for y in 0..2 {
            assert_eq!(f.viscosity([x, y, LZ / 2 + 3]), eta * nu_a, "the box wraps onto ({x}, {y})");
        }
    }
    let mut integral = [0.0; LZ + 1];
    for z in 1..=LZ {
        integral[z] = integral[z - 1] + 0.5 * (1.0 / mu(z - 1) + 1.0 / mu(z));
    }
    // Viscous time L²/(π² ν_a) ≈ 2100 steps.
    for _ in 0..40_000 {
        f.step(&[]);
    }
    // Sharp: μ_A γ_A = μ_B γ_B, γ_A h + γ_B h = 2 u_w.
    let h = LZ as f64 / 2.0;
    let gamma_a = 2.0 * uw * eta / (h * (1.0 + eta));
    let sharp = |z: f64| if z <= h { -uw + gamma_a * z } else { uw - gamma_a / eta * (LZ as f64 - z) };
    let (mut e_sharp, mut e_stress): (f64, f64) = (0.0, 0.0);
    for z in 0..=LZ {
        let u = f.velocity([1, 0, z])[0];
        e_stress = e_stress.max((u - (-uw + 2.0 * uw * integral[z] / integral[LZ])).abs() / uw);
        if (z as f64 - h).abs() > 3.0 {
            e_sharp = e_sharp.max((u - sharp(z as f64)).abs() / uw);
        }
    }
    eprintln!(
        "painted two-layer Couette, eta = {eta}: max |u - u|/u_w {e_sharp:.2e} against the sharp interface (|z - L/2| > 3), {e_stress:.2e} against uniform stress"
    );
    common::expect("painted_two_layer.eta4.sharp", e_sharp);
    common::expect("painted_two_layer.eta4.stress", e_stress);
}

/// A second paint returns the first one's box to μ_A; an empty paint leaves μ_A everywhere.
#[test]
fn painting_again_clears_the_previous_box() {
    let mut f = couette(3.0, 0.1, 0.0);
    f.paint_interior([&upper_half()]);
    let lower = InteriorBlock { origin: [0, 0, 2], size: [2, 2, 1], fraction: vec![0.25; 4] };
    f.paint_interior([&lower]);
    assert_eq!(f.viscosity([1, 1, 2]), series_viscosity(0.25, 0.1, 0.3));
    assert_eq!(f.viscosity([1, 1, LZ - 2]), 0.1);
    f.paint_interior([]);
    for z in 0..=LZ {
        assert_eq!(f.viscosity([0, 1, z]), 0.1, "z = {z}");
    }
}

/// Planes whose μ and neighbours' μ are all μ_A take the uniform viscous term: the same
/// stencil with μ factored out, so a run with a tight box (most planes uniform) and a run
/// with the same μ painted by a box as tall as the domain (no plane uniform) agree to
/// round-off (measured 5.6e-16 of the largest speed), and differ in the last bits (so the
/// uniform planes did take the other path).
#[test]
fn uniform_planes_give_the_per_node_result_to_round_off() {
    let n = 16;
    let velocities = |tall: bool| {
        let mut p = FluidParams::with_viscosity(0.1);
        p.viscosity_ratio = 5.0;
        let mut f = Fluid::<f64>::new(Grid::new([n, n, n], [Periodic; 3]), p, |_| 0.0);
        let k = 2.0 * std::f64::consts::PI / n as f64;
        f.set_velocity(|x| [0.01 * (k * x[2]).sin(), 0.005 * (k * x[0]).cos(), 0.002 * (k * x[1]).sin()]);
        let (z0, depth) = if tall { (-3, n) } else { (5, 4) };
        let fraction = (0..4 * 4 * depth)
            .map(|i| {
                let z = z0 + (i / 16) as i64;
                if (5..9).contains(&z.rem_euclid(n as i64)) { 0.25 + 0.05 * (i % 16) as f64 } else { 0.0 }
            })
            .collect();
        let block = InteriorBlock { origin: [6, 6, z0], size: [4, 4, depth], fraction };
        f.paint_interior([&block]);
        for _ in 0..50 {
            f.step(&[]);
        }
        let mut u = Vec::new();
        for z in 0..n {
            for y in 0..n {
                for x in 0..n {
                    u.extend(f.velocity([x, y, z]));
                }
            }
        }
        u
    };
    let (tight, tall) = (velocities(false), velocities(true));
    let top = tall.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let worst = tight.iter().zip(&tall).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    eprintln!("uniform planes against per-node everywhere: max |du| {worst:.2e} of max |u| {top:.2e}");
    assert!(top > 1e-3 && worst <= 1e-14 * top, "{worst:e} of {top:e}");
    assert!(worst > 0.0, "the tight box's uniform planes ran the per-node path");
}

/// The variable-viscosity term at a capsule's scale, with no membrane: a sphere of fluid B
/// (R = 6, λ = μ_B/μ_A = 5) painted by the membrane marker from a fixed mesh and never moved,
/// in plane Couette flow (walls at ±4R, the periodic images 8R apart), from the linear profile
/// to the steady Stokes flow through the fixed μ. Eshelby's incompressible inclusion: the
/// strain rate inside is uniform, `5/(3 + 2λ)` of the far field's (5/13), and the rotation is
/// the far field's. The mean over the nodes within R/2 of the centre after [`STEPS`]: 0.3872
/// of the strain (+0.7 %) and 0.996 of the rotation; after 30 000 steps from rest 0.3861
/// (+0.4 %; +0.8 % at λ = 2, +4.9 % at ν = 0.04, +8 % at R = 4, where the marker's ramp is a
/// larger part of the sphere; `cargo run --release --example viscous_inclusion`).
#[test]
fn a_viscous_sphere_strains_as_eshelbys_inclusion() {
    use capsule_lbm::interior::Interior;
    use capsule_lbm::membrane::Mesh;
    let (radius, lambda, nu, uw, n) = (6.0, 5.0, 0.08, 0.01, 48usize);
    let mut p = FluidParams::with_viscosity(nu);
    p.viscosity_ratio = lambda;
    p.wall_velocity[2] = [[-uw, 0.0, 0.0], [uw, 0.0, 0.0]];
    let grid = Grid::new([n, n, n], [Periodic, Periodic, Wall]);
    let mut f = Fluid::<f64>::new(grid.clone(), p, |_| 0.0);
    f.set_velocity(|x| [-uw + 2.0 * uw * x[2] / n as f64, 0.0, 0.0]);
    let c = n / 2;
    let mut marker = Interior::default();
    marker.mark(&grid, &Mesh::sphere(4, radius, nalgebra::Vector3::new(c as f64, c as f64, c as f64)));
    f.paint_interior([&marker.block]);
    assert_eq!(f.viscosity([c, c, c]), lambda * nu);
    for _ in 0..STEPS {
        f.step(&[]);
    }
    let (mut strain, mut rotation, mut nodes) = (0.0, 0.0, 0.0);
    let r = (radius / 2.0) as i64;
    for dz in -r..=r {
        for dy in -r..=r {
            for dx in -r..=r {
                if dx * dx + dy * dy + dz * dz > r * r {
                    continue;
                }
                let u = |ox: i64, oz: i64| {
                    let at = |o: i64, d: i64| (c as i64 + o + d) as usize;
                    f.velocity([at(dx, ox), at(dy, 0), at(dz, oz)])
                };
                let (duxdz, duzdx) = ((u(0, 1)[0] - u(0, -1)[0]) / 2.0, (u(1, 0)[2] - u(-1, 0)[2]) / 2.0);
                strain += 0.5 * (duxdz + duzdx);
                rotation += 0.5 * (duxdz - duzdx);
                nodes += 1.0;
            }
        }
    }
    let far = uw / n as f64;
    let (strain, rotation) = (strain / nodes / far, rotation / nodes / far);
    let eshelby = 5.0 / (3.0 + 2.0 * lambda);
    eprintln!(
        "viscous sphere, lambda {lambda}: strain inside {strain:.4} of the far field's (Eshelby {eshelby:.4}), rotation {rotation:.4}"
    );
    common::expect("viscous_inclusion.eta5.strain_over_eshelby", strain / eshelby - 1.0);
    common::expect("viscous_inclusion.eta5.rotation", rotation - 1.0);
}

/// Steps of [`a_viscous_sphere_strains_as_eshelbys_inclusion`]: from the linear profile, the
/// inclusion's disturbance settles in a few viscous times of the sphere (R²/μ_A = 450 steps).
const STEPS: usize = 1500;
