//! Membrane helpers: a random deformation and forces by finite differences.
#![expect(clippy::needless_range_loop, reason = "the indices are the subscripts of the equations checked")]

use capsule_lbm::membrane::{Membrane, Term};
use nalgebra::Vector3;

use super::SplitMix64;

/// Scales the current mesh of `m` by 1.04 about its centre and perturbs every vertex
/// randomly by up to 0.1 mean edge per component.
pub fn deform(m: &mut Membrane, seed: u64) {
    let (c, amp) = (m.mesh.vertex_mean(), 0.1 * m.mesh.mean_edge_length());
    let mut rng = SplitMix64(seed);
    for p in &mut m.mesh.positions {
        let noise = Vector3::new(rng.symmetric(), rng.symmetric(), rng.symmetric());
        *p = c + (*p - c) * 1.04 + noise * amp;
    }
}

/// −∂E/∂r of `term` by central differences, step `h`.
pub fn finite_difference_forces(m: &mut Membrane, term: Term, h: f64) -> Vec<Vector3<f64>> {
    let mut out = vec![Vector3::zeros(); m.mesh.positions.len()];
    for j in 0..out.len() {
        for d in 0..3 {
            let x = m.mesh.positions[j][d];
            m.mesh.positions[j][d] = x + h;
            let plus = m.energy_of(term);
            m.mesh.positions[j][d] = x - h;
            let minus = m.energy_of(term);
            m.mesh.positions[j][d] = x;
            out[j][d] = -(plus - minus) / (2.0 * h);
        }
    }
    out
}

/// The largest vector norm.
pub fn max_norm(v: &[Vector3<f64>]) -> f64 {
    v.iter().map(|f| f.norm()).fold(0.0, f64::max)
}
