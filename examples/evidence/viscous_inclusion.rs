//! The scheme's variable-viscosity term at a capsule's scale, without a membrane: a sphere of
//! fluid B (μ_B = λ μ_A), painted by the membrane marker from a fixed mesh and never moved, in
//! plane Couette flow, run to the steady Stokes flow through that fixed viscosity field.
//!
//! Independent answer: Eshelby's inclusion (1957) for incompressible media. Simple shear is a
//! rotation, which is rigid motion for any μ(x), plus a pure strain E_∞; around a sphere whose
//! viscosity differs, with velocity and traction continuous, the strain rate inside is uniform,
//! `E_in = 5/(3 + 2λ) E_∞` (1 at λ = 1; 5/13 at λ = 5), and the rotation inside is the far
//! field's. The walls at ±4R and the periodic images 8R apart change it by O((R/L)³).
//!
//! `cargo run --release --example viscous_inclusion -- [radius=6 nu=0.08 lambdas=1,2,5 steps=30000]`
//! prints, per λ, the mean strain rate `E_xz` and the rotation rate over the nodes within R/2
//! of the centre against λ = 1's, and Eshelby's ratio, and appends them to
//! docs/data/viscous_inclusion.csv.

#[path = "common.rs"]
mod common;
use capsule_lbm::fluid::{Fluid, FluidParams};
use capsule_lbm::grid::{Boundary::*, Grid};
use capsule_lbm::interior::Interior;
use capsule_lbm::membrane::Mesh;
use common::*;
use nalgebra::Vector3;

const HEADER: &str = "radius,nu,lambda,steps,strain_xz,rotation_xz,strain_over_lambda1,eshelby,rotation_over_lambda1";

/// Mean `E_xz = (∂_z u_x + ∂_x u_z)/2` and `W_xz = (∂_z u_x − ∂_x u_z)/2` (central differences)
/// over the nodes within `r` of `c`.
fn core_rates(f: &Fluid<f64>, c: [usize; 3], r: f64) -> (f64, f64) {
    let (mut e, mut w, mut n) = (0.0, 0.0, 0.0);
    let ri = r.ceil() as i64;
    for dz in -ri..=ri {
        for dy in -ri..=ri {
            for dx in -ri..=ri {
                if ((dx * dx + dy * dy + dz * dz) as f64).sqrt() > r {
                    continue;
                }
                let at = |ox: i64, oz: i64| {
                    f.velocity([
                        (c[0] as i64 + dx + ox) as usize,
                        (c[1] as i64 + dy) as usize,
                        (c[2] as i64 + dz + oz) as usize,
                    ])
                };
                let duxdz = (at(0, 1)[0] - at(0, -1)[0]) / 2.0;
                let duzdx = (at(1, 0)[2] - at(-1, 0)[2]) / 2.0;
                e += 0.5 * (duxdz + duzdx);
                w += 0.5 * (duxdz - duzdx);
                n += 1.0;
            }
        }
    }
    (e / n, w / n)
}

fn main() {
    let num = |k: &str, d: f64| arg(k).map_or(d, |s| s.parse::<f64>().unwrap_or_else(|_| panic!("{k}={s}")));
    let radius = num("radius", 6.0);
    let nu = num("nu", 0.08);
    let steps = num("steps", 30000.0) as usize;
    let lambdas: Vec<f64> =
        arg("lambdas").unwrap_or_else(|| "1,2,5".into()).split(',').map(|s| s.parse().expect("lambda")).collect();
    let n = (8.0 * radius).round() as usize;
    let uw = 0.01;
    let mut base = None;
    for &lambda in &lambdas {
        let mut p = FluidParams::with_viscosity(nu);
        p.viscosity_ratio = lambda;
        p.wall_velocity[2] = [[-uw, 0.0, 0.0], [uw, 0.0, 0.0]];
        let grid = Grid::new([n, n, n], [Periodic, Periodic, Wall]);
        let mut f = Fluid::<f64>::new(grid.clone(), p, |_| 0.0);
        let c = [n / 2, n / 2, n / 2];
        let centre = Vector3::new(c[0] as f64, c[1] as f64, c[2] as f64);
        let mesh = Mesh::sphere(4, radius, centre);
        let mut marker = Interior::default();
        marker.mark(&grid, &mesh);
        f.paint_interior([&marker.block]);
        for _ in 0..steps {
            f.step(&[]);
        }
        let (e, w) = core_rates(&f, c, radius / 2.0);
        let (e1, w1) = *base.get_or_insert((e, w));
        let eshelby = 5.0 / (3.0 + 2.0 * lambda);
        let line = format!("{radius},{nu},{lambda},{steps},{e:.6e},{w:.6e},{:.5},{eshelby:.5},{:.5}", e / e1, w / w1);
        println!(
            "lambda {lambda}: E_xz {e:.4e} ({:.4} of lambda 1, Eshelby {eshelby:.4}), W_xz {w:.4e} ({:.4} of lambda 1)",
            e / e1,
            w / w1
        );
        append("docs/data/viscous_inclusion.csv", HEADER, &line);
    }
}
