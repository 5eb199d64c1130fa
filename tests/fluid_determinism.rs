//! Thread-count determinism of the fluid step: the same sheared two-fluid case (φ on,
//! η = 2, node forces) in a rayon pool of 1 and of 2 threads gives bit-identical fields, in
//! f64 and in f32 (whose kernels run 8 lanes wide).

use capsule_lbm::fluid::phase::Eos;
use capsule_lbm::fluid::{Fluid, FluidParams, NodeForce};
use capsule_lbm::grid::{Boundary::*, Grid};
use capsule_lbm::real::Real;

type Fields = (Vec<u64>, Vec<u64>, Vec<u64>);

/// Fields and step reports as bits (f32 values widened to f64, which is exact).
fn sheared_drop<R: Real>(threads: usize) -> Fields {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    pool.install(|| {
        let eos = Eos::default();
        let (lo, hi) = eos.coexistence().unwrap();
        let uw = 0.02;
        let mut wall_velocity = [[[0.0; 3]; 2]; 3];
        wall_velocity[2] = [[-uw, 0.0, 0.0], [uw, 0.0, 0.0]];
        let params = FluidParams {
            nu: 0.1,
            viscosity_ratio: 2.0,
            phase_field: true,
            viscosity_from_phi: true,
            eos,
            body_force: [1e-6, 0.0, 0.0],
            wall_velocity,
        };
        // 13 nodes along x: f32 rows run 8 + 4 + 1 lanes, f64 rows 4 + 4 + 4 + 1.
        let grid = Grid::new([13, 8, 12], [Periodic, Periodic, Wall]);
        let drop = move |x: [f64; 3]| {
            let d = ((x[0] - 4.7).powi(2) + (x[1] - 3.9).powi(2) + (x[2] - 6.2).powi(2)).sqrt();
            lo + (hi - lo) * 0.5 * (1.0 - ((d - 3.0) / 1.5).tanh())
        };
        let mut f = Fluid::<R>::new(grid.clone(), params, drop);
        let forces = [
            NodeForce { node: [4, 4, 3], force: [2e-4, 1e-4, -1e-4] },
            NodeForce { node: [6, 2, 8], force: [-1e-4, 3e-4, 2e-4] },
        ];
        let mut speeds = Vec::new();
        for _ in 0..150 {
            let r = f.step(&forces);
            speeds.push(r.max_speed.to_bits());
            speeds.push(r.phi_total.unwrap().to_bits());
        }
        let (mut u, mut phi) = (Vec::new(), Vec::new());
        for z in 0..grid.n[2] {
            for y in 0..grid.n[1] {
                for x in 0..grid.n[0] {
                    u.extend(f.velocity([x, y, z]).map(f64::to_bits));
                    u.push(f.pressure([x, y, z]).to_bits());
                    phi.push(f.phi([x, y, z]).unwrap().to_bits());
                }
            }
        }
        (u, phi, speeds)
    })
}

fn one_and_two_threads_agree<R: Real>() {
    let (u1, phi1, r1) = sheared_drop::<R>(1);
    let (u2, phi2, r2) = sheared_drop::<R>(2);
    let differ = |a: &[u64], b: &[u64]| a.iter().zip(b).filter(|(x, y)| x != y).count();
    let (du, dphi, dr) = (differ(&u1, &u2), differ(&phi1, &phi2), differ(&r1, &r2));
    let umax = u1.chunks(4).map(|c| f64::from_bits(c[2]).abs()).fold(0.0, f64::max);
    eprintln!(
        "{}: 1 vs 2 threads: {du} of {} flow values, {dphi} of {} φ values, {dr} of {} step reports differ; max |u_y| {umax:.2e}",
        R::NAME,
        u1.len(),
        phi1.len(),
        r1.len()
    );
    assert!(umax > 1e-6, "no cross flow: the case does not exercise the forces");
    assert_eq!((du, dphi, dr), (0, 0, 0));
}

#[test]
fn one_and_two_threads_give_bit_identical_fields() {
    one_and_two_threads_agree::<f64>();
}

#[test]
fn one_and_two_threads_give_bit_identical_fields_in_f32() {
    one_and_two_threads_agree::<f32>();
}
