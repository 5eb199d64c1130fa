//! Our side of the peer benchmark (`examples/peer/run.sh`; not a timed test).
//!
//! `cargo run --release --example peer_ours -- fluid SCENE PRECISION THREADS STEPS [NXxNYxNZ]`
//! builds a bodiless fluid, 120 × 60 × 120 unless given (`SCENE`: `periodic`, as the peer's
//! fully periodic box, or `shear`, the product's walled case; a `+phi` suffix computes φ as
//! well), runs 5 warm-up steps, times `STEPS` steps and prints
//! one JSON line: `{"code":"capsule-lbm", ..., "mlups": M}` (fluid node updates per second).
//!
//! `... -- triad THREADS` prints the machine's STREAM triad bandwidth `a = b + s c` over three
//! 128 MiB f64 arrays on `THREADS` rayon threads (best of 5, STREAM's 24 bytes per element).

use capsule_lbm::{Scene, SceneConfig, Simulation};
use rayon::prelude::*;
use std::time::Instant;

fn arg<T: std::str::FromStr>(args: &[String], i: usize, what: &str) -> T {
    args.get(i).and_then(|s| s.parse().ok()).unwrap_or_else(|| {
        eprintln!("usage: peer_ours fluid SCENE PRECISION THREADS STEPS [NXxNYxNZ] | triad THREADS ({what} missing or invalid)");
        std::process::exit(2)
    })
}

fn fluid(scene: &str, precision: &str, threads: usize, steps: u64, domain: &str) {
    let (scene, phase) = scene.strip_suffix("+phi").map_or((scene, "off"), |s| (s, "on"));
    let drive = if scene == "shear" { r#""wall_velocity":0.01"# } else { r#""initial_velocity":[0.01,0.005,0.0]"# };
    let json = format!(
        r#"{{"scene":"{scene}","shape":"none","domain":[{domain}],"nu":0.1,{drive},"equilibration_steps":0,"phase_field":"{phase}","precision":"{precision}","threads":{threads}}}"#
    );
    let config = SceneConfig::from_json(Some(&json)).unwrap_or_else(|e| panic!("{json}: {e}"));
    let mut sim = Simulation::new(Scene::resolve(config).expect("valid scene")).expect("simulation");
    sim.run_steps(5).expect("warm-up");
    let t = Instant::now();
    sim.run_steps(steps).expect("steps");
    let seconds = t.elapsed().as_secs_f64();
    let nodes = sim.scene().grid.fluid_nodes() as f64;
    println!(
        r#"{{"code":"capsule-lbm","case":"{scene}","precision":"{precision}","threads":{threads},"steps":{steps},"seconds":{seconds},"mlups":{}}}"#,
        nodes * steps as f64 / seconds / 1e6
    );
}

fn triad(threads: usize) {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("thread pool");
    let n = 1 << 24;
    let (mut a, b, c) = (vec![0.0f64; n], vec![1.0f64; n], vec![2.0f64; n]);
    let mut best = f64::INFINITY;
    for _ in 0..5 {
        let t = Instant::now();
        pool.install(|| {
            a.par_chunks_mut(1 << 16).zip(b.par_chunks(1 << 16)).zip(c.par_chunks(1 << 16)).for_each(|((a, b), c)| {
                for ((a, b), c) in a.iter_mut().zip(b).zip(c) {
                    *a = b + 3.0 * c;
                }
            })
        });
        best = best.min(t.elapsed().as_secs_f64());
    }
    assert!(a.iter().all(|&x| x == 7.0));
    println!(r#"{{"code":"triad","threads":{threads},"gb_per_s":{}}}"#, 24.0 * n as f64 / best / 1e9);
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    match args.get(1).map(String::as_str) {
        Some("fluid") => {
            let (scene, precision): (String, String) = (arg(&args, 2, "SCENE"), arg(&args, 3, "PRECISION"));
            let domain = args.get(6).map_or("120,60,120".to_string(), |d| d.replace('x', ","));
            fluid(&scene, &precision, arg(&args, 4, "THREADS"), arg(&args, 5, "STEPS"), &domain);
        }
        Some("triad") => triad(arg(&args, 2, "THREADS")),
        _ => {
            eprintln!("usage: peer_ours fluid SCENE PRECISION THREADS STEPS [NXxNYxNZ] | triad THREADS");
            std::process::exit(2)
        }
    }
}
