//! Steady Taylor deformation of a neo-Hookean capsule in simple shear against the
//! published values (`docs/data/published_capsule_D.csv`: Ramanujan & Pozrikidis 1998,
//! Doddi & Bagchi 2008, digitized; their Ca is μγ̇a/E_S with E_S = 3 G_s, so their
//! Ca = Ca_Gs/3). D_xz is (L − B)/(L + B) of the inertia ellipsoid in the shear plane.
//!
//! `cargo run --release --example neo_hookean [-- ca=0.0375,0.075 t_end=8 radius=6 mesh=octahedral]`
//! (default Ca_Gs = 0.0375, 0.075, 0.15, 0.3 at R = 6, the default scene's grid, Re = 0.1,
//! ν = 0.1; rows are appended). Writes docs/data/neo_hookean_series.csv and
//! docs/data/neo_hookean.csv (D at the end and its mean and range over the last t* = 1).

#[path = "common.rs"]
mod common;
use common::*;

/// Published steady D at Ca_Gs (digitized plateaus, `docs/data/published_capsule_D.md`):
/// `(Ca_Gs, Doddi & Bagchi 2008, Ramanujan & Pozrikidis 1998)`, NaN where the source has none.
const PUBLISHED: &[(f64, f64, f64)] =
    &[(0.0375, 0.083, f64::NAN), (0.075, 0.163, f64::NAN), (0.15, 0.279, 0.261), (0.3, 0.392, 0.384)];

fn main() {
    let t_end: f64 = arg("t_end").map_or(8.0, |s| s.parse().unwrap());
    let radius: f64 = arg("radius").map_or(6.0, |s| s.parse().unwrap());
    let mesh = arg("mesh").unwrap_or_else(|| "octahedral".into());
    let cas = arg("ca").unwrap_or_else(|| "0.0375,0.075,0.15,0.3".into());
    for ca in cas.split(',').map(|s| s.parse::<f64>().unwrap()) {
        let json = format!(
            r#"{{"scene":"shear","radius":{radius},"Re":0.1,"nu":0.1,"membrane_law":"neo_hookean","Ca":{ca},"mesh":"{mesh}"}}"#
        );
        eprintln!("{json}");
        let run = run_shear(&json, t_end, 0.05).expect("scene");
        let case = format!("NH_Ca{ca}_R{radius}_{mesh}");
        let mut buf = Vec::new();
        write_series(&mut buf, &case, &run);
        for l in String::from_utf8(buf).unwrap().lines() {
            append("docs/data/neo_hookean_series.csv", SERIES_HEADER, l);
        }
        let last = run.samples.last().unwrap();
        let tail: Vec<f64> = run.samples.iter().filter(|s| s.t >= last.t - 1.0 + 1e-9).map(|s| s.d_xz).collect();
        let mean = tail.iter().sum::<f64>() / tail.len() as f64;
        let (lo, hi) = tail.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &d| (lo.min(d), hi.max(d)));
        let (db, rp) = PUBLISHED.iter().find(|p| (p.0 - ca).abs() < 1e-12).map_or((f64::NAN, f64::NAN), |p| (p.1, p.2));
        let line = format!(
            "{case},{ca},{radius},{mesh},{:.5},{:.5},{:.5},{:.5},{db},{rp},{:.5},{:.3},{},{:.1},{}",
            last.d_xz,
            mean,
            lo,
            hi,
            run.d_small,
            last.t,
            run.steps,
            run.wall_s,
            run.fault.as_deref().unwrap_or("").replace(',', ";")
        );
        eprintln!("{line}");
        append(
            "docs/data/neo_hookean.csv",
            "case,Ca_Gs,R,mesh,D_end,D_mean_last1,D_min_last1,D_max_last1,D_Doddi_Bagchi_2008,D_Ramanujan_Pozrikidis_1998,D_small_deformation,t_end,steps,wall_s,fault",
            &line,
        );
    }
}
