//! Times each pass of the fluid step on the paper's 120 × 60 × 120 shear domain.
use capsule_lbm::fluid::lks::{self, PlaneMax, Uniform};
use capsule_lbm::grid::{Boundary::*, Field, Grid};
use std::time::Instant;
fn main() {
    let g = Grid::new([120, 60, 120], [Periodic, Periodic, Wall]);
    let mut flow = Field::<f64>::zeros(&g, 4);
    for (k, v) in flow.data.iter_mut().enumerate() { *v = (k % 7) as f64 * 1e-3; }
    let mut strain = Field::zeros(&g, 6);
    let mut mom = Field::zeros(&g, 10);
    let mut next = Field::zeros(&g, 4);
    let mut pm = vec![PlaneMax::default(); g.np[2]];
    let n = 10;
    let (mut t1, mut t2, mut t3) = (0.0, 0.0, 0.0);
    for _ in 0..n {
        let t = Instant::now();
        lks::strain(&g, &flow, &mut strain);
        let a = Instant::now();
        lks::moments(&g, &flow, &strain, &Uniform(0.1), [0.0; 3], &mut mom);
        let b = Instant::now();
        lks::gather(&g, &mom, &mut next, &mut pm);
        let c = Instant::now();
        t1 += (a - t).as_secs_f64(); t2 += (b - a).as_secs_f64(); t3 += (c - b).as_secs_f64();
    }
    let nodes = g.fluid_nodes() as f64 * n as f64 / 1e6;
    println!("threads {}: strain {:.1} MLUPS, moments {:.1}, gather {:.1}, all {:.1}", rayon::current_num_threads(), nodes / t1, nodes / t2, nodes / t3, nodes / (t1 + t2 + t3));
}
