//! The finite-element strain laws (neo-Hookean, Skalak; `src/membrane/laws.rs`): analytic
//! forces against central finite differences of the energy, zero force at rest and under
//! rigid motion, and the tension of a uniform isotropic stretch against its closed form.

mod common;

use capsule_lbm::membrane::{Law, Membrane, Mesh, MeshKind, Moduli, Term};
use common::membrane::{deform, finite_difference_forces, max_norm};
use nalgebra::{Rotation3, Vector3};

/// The laws checked, with a shear modulus and a Skalak C that differ from 1.
fn laws() -> [Law; 3] {
    [Law::NeoHookean { shear: 0.8 }, Law::Skalak { shear: 0.8, c: 1.0 }, Law::Skalak { shear: 0.8, c: 7.5 }]
}

/// Reference meshes: both kinds of sphere and a biconcave disk, off the origin.
fn meshes() -> Vec<(&'static str, Mesh)> {
    let c = Vector3::new(10.0, -3.0, 7.0);
    vec![
        ("sphere", Mesh::sphere(2, 5.0, c)),
        ("icosahedral", Mesh::sphere_of(MeshKind::Icosahedral, 2, 5.0, c)),
        ("biconcave", Mesh::biconcave(2, 6.0, c, 1)),
    ]
}

/// The strain term only: the area and volume terms are off.
fn membrane(mesh: Mesh, law: Law) -> Membrane {
    Membrane::with_law(mesh, Moduli { k1: 1.0, c_a: 0.0, c_area: 0.0, c_v: 0.0 }, law)
}

/// In-plane forces of `m` and its strain energy.
fn strain_forces(m: &Membrane) -> (Vec<Vector3<f64>>, f64) {
    let mut f = vec![Vector3::zeros(); m.mesh.positions.len()];
    let e = m.forces_of(Term::Stretch, &mut f);
    (f, e)
}

#[test]
fn analytic_forces_match_finite_differences() {
    for law in laws() {
        for (name, mesh) in meshes() {
            let mut m = membrane(mesh, law);
            deform(&mut m, 42);
            let (analytic, energy) = strain_forces(&m);
            assert!(energy > 0.0, "{name} {law:?}: the deformation must load the law");
            let h = 1e-5 * m.mesh.mean_edge_length();
            let numeric = finite_difference_forces(&mut m, Term::Stretch, h);
            let diff: Vec<_> = analytic.iter().zip(&numeric).map(|(a, b)| a - b).collect();
            let rel = max_norm(&diff) / max_norm(&analytic);
            println!("{name:11} {law:?}: E = {energy:.4e}, max|F| = {:.3e}, rel err {rel:.2e}", max_norm(&analytic));
            assert!(rel < 1e-6, "{name} {law:?}: relative error {rel:.3e}");
        }
    }
}

#[test]
fn the_rest_shape_and_rigid_motions_carry_no_force() {
    let rotation = Rotation3::new(Vector3::new(1.0, 2.0, -0.5).normalize() * 1.1);
    let shift = Vector3::new(-4.0, 2.5, 9.0);
    for law in laws() {
        for (name, mesh) in meshes() {
            let mut loaded = membrane(mesh.clone(), law);
            deform(&mut loaded, 5);
            let scale = max_norm(&strain_forces(&loaded).0);
            let mut m = membrane(mesh, law);
            let (rest, rest_energy) = strain_forces(&m);
            for p in &mut m.mesh.positions {
                *p = rotation * *p + shift;
            }
            let (moved, moved_energy) = strain_forces(&m);
            println!(
                "{name:11} {law:?}: rest max|F| {:.1e}, rigid {:.1e} (deformed {scale:.1e}); E {rest_energy:.1e}, {moved_energy:.1e}",
                max_norm(&rest),
                max_norm(&moved)
            );
            assert!(max_norm(&rest) <= 1e-12 * scale, "{name} {law:?}: force at rest");
            assert!(max_norm(&moved) <= 1e-10 * scale, "{name} {law:?}: force under rigid motion");
            // Round-off of I1, I2 ~ 1e-16 per triangle; W = O(G_s I), summed over the area.
            let round_off = 1e-13 * law.shear_modulus().unwrap() * m.reference.area;
            assert!(rest_energy.abs().max(moved_energy.abs()) <= round_off, "{name} {law:?}: energy at rest");
        }
    }
}

/// Tension (force per deformed length) of a uniform isotropic stretch `lambda`, from the
/// principal tensions `τ1 = (1/λ2) ∂W/∂λ1` of each law's `W(λ1, λ2)` at `λ1 = λ2 = λ`:
/// neo-Hookean `G(1 − λ⁻⁶)`, Skalak `G(λ² − 1 + Cλ²(λ⁴ − 1))`.
fn isotropic_tension(law: Law, lambda: f64) -> f64 {
    let l2 = lambda * lambda;
    match law {
        Law::NeoHookean { shear } => shear * (1.0 - lambda.powi(-6)),
        Law::Skalak { shear, c } => shear * (l2 - 1.0 + c * l2 * (l2 * l2 - 1.0)),
        Law::Springs => unreachable!(),
    }
}

/// A sphere scaled by `λ` about its centre stretches every triangle isotropically, so by
/// virtual work `Σ_j F_j·(r_j − c) = −λ dE/dλ = −2τA` with A the current area.
#[test]
fn an_isotropic_stretch_gives_the_analytic_tension() {
    let c = Vector3::new(1.0, 2.0, 3.0);
    for law in laws() {
        for kind in [MeshKind::Octahedral, MeshKind::Icosahedral] {
            for lambda in [0.9, 1.02, 1.3] {
                let mut m = membrane(Mesh::sphere_of(kind, 3, 6.0, c), law);
                for p in &mut m.mesh.positions {
                    *p = c + (*p - c) * lambda;
                }
                let (f, _) = strain_forces(&m);
                let virial: f64 = f.iter().zip(&m.mesh.positions).map(|(f, r)| f.dot(&(r - c))).sum();
                let tension = -virial / (2.0 * m.mesh.area());
                let expected = isotropic_tension(law, lambda);
                println!("{kind:?} {law:?} lambda {lambda}: tension {tension:.6e}, analytic {expected:.6e}");
                assert!((tension - expected).abs() <= 1e-10 * expected.abs(), "{kind:?} {law:?} λ = {lambda}");
            }
        }
    }
}

/// `effective_moduli` gives the law's `G_s` and an area modulus that matches the energy of a
/// small uniform dilation, `E ≈ ½ K_s α² A0` for area strain α (the springs' check in
/// `tests/membrane_effective.rs`, here with a finite-element law and its own area term off).
#[test]
fn effective_moduli_match_the_energy_of_a_small_dilation() {
    use capsule_lbm::membrane::effective_moduli;
    for law in laws() {
        let c = Vector3::zeros();
        let mut m = membrane(Mesh::sphere(3, 6.0, c), law);
        let eff = effective_moduli(&m);
        let alpha: f64 = 1e-4;
        for p in &mut m.mesh.positions {
            *p *= (1.0 + alpha).sqrt();
        }
        let k_energy = 2.0 * m.energy_of(Term::Stretch) / (alpha * alpha * m.reference.area);
        println!(
            "{law:?}: K_s {:.6} from the energy, {:.6} declared, nu_s {:.4}",
            k_energy, eff.area_dilation, eff.poisson
        );
        assert_eq!(Some(eff.shear), law.shear_modulus());
        assert!((k_energy / eff.area_dilation - 1.0).abs() < 1e-3, "{law:?}");
    }
}
