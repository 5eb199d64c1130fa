//! Conservation in a strongly deforming shear run (§3.1): V/V0 within the paper's 2.1 %
//! at G = 0.3, and with `phase_field: "on"` the φ total within the paper's 0.35 %.
//!
//! Independent expectations: the fluid is incompressible and the membrane moves with it, so
//! V changes only by the leakage of the 2-point interpolation/spreading (the volume term
//! K^V = K̄_m is far too soft to hold V by itself). φ obeys a conservative equation with
//! zero-flux walls, so its total is conserved up to round-off and the wall extrapolation.
//! η = 1, so φ does not change the flow (bit-identity is tested in fluid_phase.rs).
//!
//! Parameters: R = 6 at level 3, ν = 0.05, K¹ = 3e-4 (9 % of the pre-flight limit 3.3e-3;
//! the pre-flight limit itself is not stable over long runs, see body_stability.rs),
//! G = 0.3 (Re = K¹RG/ν² = 0.216), domain 36×24×36, 200 rest steps for φ.
//! CI: until t* = 1.2 (4000 steps).
//! `cargo test --release --test body_conservation -- --nocapture`
//! Longer (t* = 3): `cargo test --release --test body_conservation -- --ignored --nocapture`

use capsule_lbm::Simulation;

fn run(t_end: f64) {
    let (r, nu, k1, g) = (6.0, 0.05, 3e-4, 0.3);
    let re = k1 * r * g / (nu * nu);
    let json = format!(
        r#"{{"scene":"shear","radius":{r},"mesh_level":3,"G":{g},"Re":{re},"nu":{nu},"domain":[36,24,36],"phase_field":"on","threads":2}}"#
    );
    let mut s = Simulation::from_json(Some(&json)).unwrap();
    println!("G = {g}, Re = {re:.3}, nu = {nu}, K1 = {:.2e}, steps/t* = {:.0}, phase field on", s.scene().body.as_ref().unwrap().k1, s.scene().steps_per_time);
    let phi0 = s.observables().phi_total;
    assert!(phi0.is_finite() && phi0 > 0.0);
    let (mut vmin, mut vmax, mut dphi) = (1.0f64, 1.0f64, 0.0f64);
    let t0 = std::time::Instant::now();
    let dt = 0.1;
    let mut t = 0.0;
    while t < t_end - 1e-9 {
        s.advance(dt).unwrap();
        t += dt;
        let o = *s.observables();
        vmin = vmin.min(o.volume);
        vmax = vmax.max(o.volume);
        dphi = dphi.max((o.phi_total / phi0 - 1.0).abs());
        println!("  t* {:.2} ({} steps): D {:.4} incl {:.3} A/A0 {:.4} V/V0 {:.5} phi/phi0 − 1 {:+.2e}", o.time, o.steps, o.d_xz, o.inclination, o.area, o.volume, o.phi_total / phi0 - 1.0);
    }
    let o = *s.observables();
    println!(
        "t* = {:.2}: D {:.4}; V/V0 in [{vmin:.5}, {vmax:.5}] (paper: within 2.1 %); max |Φ/Φ0 − 1| = {dphi:.2e} (paper: 0.35 %); A/A0 {:.4}; {:.1} s",
        o.time, o.d_xz, o.area, t0.elapsed().as_secs_f64()
    );
    assert!(o.d_xz > 0.2, "not a large deformation: D = {}", o.d_xz);
    assert!(1.0 - vmin < 0.021 && vmax - 1.0 < 0.021, "V/V0 left 2.1 %: [{vmin}, {vmax}]");
    assert!(dphi < 0.0035, "φ total changed by {dphi}");
}

#[test]
fn volume_and_phi_are_conserved_at_g_0_3() {
    run(1.2);
}

#[test]
#[ignore]
fn volume_and_phi_are_conserved_at_g_0_3_long() {
    run(3.0);
}
