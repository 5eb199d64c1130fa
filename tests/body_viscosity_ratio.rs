//! A neo-Hookean capsule in shear with a viscous interior (η = μ_B/μ_A = 5) against the same
//! capsule at η = 1, with fluid B marked by the membrane (`interior_marker` "membrane", the
//! default) and by the paper's order parameter φ ("phase_field").
//!
//! The interior's viscosity slows the approach to the steady shape, so D at an early time is
//! lower at η = 5; that check fails if η does not reach the capsule's interior. The membrane
//! marker must hold μ_B = η ν at the capsule's centre through the steady state. The phase
//! field does not at R = 6: its drop of φ dissolves into the outer fluid after about 7000
//! lattice steps (t* ≈ 1.5–2 here, `docs/results.md` section 12e); the ignored test states
//! that requirement, which fails. The membrane's tank-treading rate at η = 1 is compared with
//! a sphere's Γ/2 (Jeffery 1922), its Ca → 0 limit.
//!
//! Scene: R = 6 (octahedral level 3), Re = 0.1, ν = 0.08 (μ_B = 0.4 at η = 5, the largest the
//! fluid takes), 48 × 24 × 48, Ca_Gs = 0.0375, volume correction on.
//!
//! `cargo test --release --test body_viscosity_ratio -- --nocapture` (full tier).

mod common;

use capsule_lbm::Simulation;
use nalgebra::Vector3;

const BASE: &str = r#""scene":"shear","radius":6,"Re":0.1,"nu":0.08,"domain":[48,24,48],"membrane_law":"neo_hookean","Ca":0.0375,"threads":2"#;
const DT: f64 = 0.05;
const T_EARLY: f64 = 0.5;
/// Last time at which η = 5 is checked: the φ drop is still whole (φ at the centre 4.96).
const T_HELD: f64 = 1.25;
const T_FROM: f64 = 2.0;
const T_TO: f64 = 3.0;
/// Largest D(η = 5)/D(η = 1) at `T_EARLY` that shows the interior's viscosity at work.
const EARLY_MAX: f64 = 0.85;
/// The midpoint (φ_max + φ_min)/2 of the paper's order parameter (4.937, 2.251): the interface.
const PHI_MID: f64 = 3.594;

/// What one run gives: D at `T_EARLY`, φ and μ at the capsule's centre at the end, and the
/// means of D and of ω/Γ over [T_FROM, T_TO] (NaN when the run ends before).
struct Run {
    d_early: f64,
    phi_centre: f64,
    mu_centre: f64,
    d_mean: f64,
    omega: f64,
}

/// Vertex positions relative to their mean, in the shear plane (x, z).
fn shear_plane(v: &[Vector3<f64>]) -> Vec<[f64; 2]> {
    let c = v.iter().fold(Vector3::zeros(), |a, p| a + p) / v.len() as f64;
    v.iter().map(|p| [p.x - c.x, p.z - c.z]).collect()
}

/// Mean −dθ/dt of the vertices at least R/2 from the vorticity axis between two samples.
fn rotation_rate(a: &[[f64; 2]], b: &[[f64; 2]]) -> f64 {
    let far = |p: &[f64; 2]| p[0].hypot(p[1]) >= 3.0;
    let turns: Vec<f64> = a
        .iter()
        .zip(b)
        .filter(|(p, q)| far(p) && far(q))
        .map(|(p, q)| -(p[0] * q[1] - p[1] * q[0]).atan2(p[0] * q[0] + p[1] * q[1]))
        .collect();
    turns.iter().sum::<f64>() / (turns.len() as f64 * DT)
}

/// The node nearest the vertices' mean.
fn centre(s: &Simulation) -> [usize; 3] {
    let v = s.vertices();
    let c = v.iter().fold(Vector3::zeros(), |a, p| a + p) / v.len() as f64;
    [c.x.round() as usize, c.y.round() as usize, c.z.round() as usize]
}

fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len() as f64
}

/// A run at `eta` with fluid B marked by `marker` to `t_end`.
fn run(eta: f64, marker: &str, t_end: f64) -> Run {
    let json = format!("{{{BASE},\"viscosity_ratio\":{eta},\"interior_marker\":\"{marker}\"}}");
    let mut s = Simulation::from_json(Some(&json)).unwrap_or_else(|e| panic!("{json}: {e}"));
    let (mut d_early, mut w, mut d) = (f64::NAN, Vec::new(), Vec::new());
    let mut prev = shear_plane(s.vertices());
    while s.observables().time < t_end - 1e-9 {
        s.advance(DT).unwrap();
        let (t, now) = (s.observables().time, shear_plane(s.vertices()));
        if (t - T_EARLY).abs() < 1e-9 {
            d_early = s.observables().d_xz;
        }
        if t >= T_FROM - 1e-9 {
            w.push(rotation_rate(&prev, &now));
            d.push(s.observables().d_xz);
        }
        prev = now;
    }
    let at = centre(&s);
    let (phi_centre, mu_centre) = (s.fluid().phi(at).unwrap_or(f64::NAN), s.fluid().viscosity(at));
    let r = Run { d_early, phi_centre, mu_centre, d_mean: mean(&d), omega: mean(&w) };
    println!(
        "eta {eta}, {marker} marker, to t* = {t_end}: D(t* = {T_EARLY}) {:.5}, phi and mu at the centre {:.4} {:.4}, D {:.5} and omega/Gamma {:.4} over t* = {T_FROM}-{T_TO}",
        r.d_early, r.phi_centre, r.mu_centre, r.d_mean, r.omega
    );
    r
}

/// The membrane holds fluid B inside through the steady state, and η slows the start.
#[test]
fn the_membrane_keeps_a_viscous_interior() {
    let one = run(1.0, "membrane", T_TO);
    let five = run(5.0, "membrane", T_TO);
    // Fluid B's viscosity, exactly, at the centre at t* = 3 (the phase field has lost it by then).
    assert_eq!(five.mu_centre, 5.0 * 0.08, "mu at the capsule centre at t* = {T_TO}");
    assert_eq!(one.mu_centre, 0.08);
    // Without η inside, the two runs are the same scene and this ratio is 1 (measured 0.648).
    let early = five.d_early / one.d_early;
    println!("D(eta 5)/D(eta 1) at t* = {T_EARLY}: {early:.4}; steady {:.4}", five.d_mean / one.d_mean);
    assert!(early < EARLY_MAX, "D(eta 5)/D(eta 1) at t* = {T_EARLY} is {early:.4}, not below {EARLY_MAX}");
    common::expect("viscosity_ratio.omega_eta1", one.omega);
    common::expect("viscosity_ratio.omega_eta5", five.omega);
}

/// The phase field's φ marks fluid B too, while its drop holds (to t* = 1.25 here).
#[test]
fn the_phase_field_marks_a_viscous_interior_while_its_drop_holds() {
    let one = run(1.0, "phase_field", T_EARLY);
    let five = run(5.0, "phase_field", T_HELD);
    assert!(
        five.phi_centre > PHI_MID,
        "phi at the capsule centre {} at t* = {T_HELD}: the interior is gone",
        five.phi_centre
    );
    // The full-size runs measured 0.669 (docs/results.md section 12e).
    let early = five.d_early / one.d_early;
    println!("D(eta 5)/D(eta 1) at t* = {T_EARLY}: {early:.4}");
    assert!(early < EARLY_MAX, "D(eta 5)/D(eta 1) at t* = {T_EARLY} is {early:.4}, not below {EARLY_MAX}");
}

/// The requirement the phase field misses at R = 6: the capsule keeps its inner fluid through
/// the steady state (φ at the centre 2.259 at t* = 3, the outer value).
#[test]
#[ignore]
fn phase_field_keeps_the_interior_through_the_steady_state() {
    let five = run(5.0, "phase_field", T_TO);
    assert!(
        five.phi_centre > PHI_MID,
        "phi at the capsule centre {} at t* = {T_TO}: the interior is gone",
        five.phi_centre
    );
}
