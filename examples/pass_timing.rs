use capsule_lbm::fluid::phase::Eos;
use capsule_lbm::fluid::{Fluid, FluidParams};
use capsule_lbm::grid::{Boundary::*, Grid};
fn main() {
    let p = FluidParams { nu: 0.1, viscosity_ratio: 1.0, phase_field: false, eos: Eos::default(), body_force: [0.0; 3], wall_velocity: [[[0.0; 3]; 2], [[0.0; 3]; 2], [[-0.01, 0.0, 0.0], [0.01, 0.0, 0.0]]] };
    let g = Grid::new([120, 60, 120], [Periodic, Periodic, Wall]);
    let mut f = Fluid::<f64>::new(g.clone(), p, |_| 0.0);
    for _ in 0..3 { f.step(&[]); }
    let t = std::time::Instant::now();
    let n = 20;
    for _ in 0..n { f.step(&[]); }
    let s = t.elapsed().as_secs_f64();
    println!("{:.1} MLUPS ({} threads)", g.fluid_nodes() as f64 * n as f64 / s / 1e6, rayon::current_num_threads());
}
