//! A neo-Hookean capsule in simple shear at a viscosity ratio η = μ_B/μ_A (`viscosity_ratio`),
//! its steady D_xz and inclination, and the membrane's tank-treading rate.
//!
//! `cargo run --release --example viscosity_ratio -- eta=5 ca=0.0375 [marker=membrane nu=0.08
//! Re=0.1 t_end=10 window=5 radius=6 threads=1 extra='"domain":[48,24,48]']` (`marker`: the
//! scene's `interior_marker`, `membrane` or `phase_field`; `extra`: more scene keys, named in the
//! case) runs one case and appends its series (every 0.05 t*, with φ at the capsule's centre and
//! half a box away, and μ at the centre) to docs/data/interior_series.csv and one summary row to
//! docs/data/interior.csv: mean, min and max of D_xz and of the inclination over
//! t* ∈ [window, t_end], and the tank-treading rate ω/Γ over the same window.
//! (docs/data/viscosity_ratio.csv and viscosity_ratio_series.csv hold the earlier phase-field
//! runs of `docs/results.md` §12e, without the marker and μ columns.)
//!
//! `cargo run --release --example viscosity_ratio -- cost=1 [nu=0.08 steps=900 repeats=3
//! threads=1]` times the same scene with the phase field off and on (η = 1 both), then η = 5
//! marked by φ and by the membrane, alternating in one process, and appends the wall and CPU
//! times of the lattice steps to docs/data/interior_cost.csv (CPU time: the process's threads
//! on the CPU, which a shared machine disturbs less than the wall time).
//!
//! The tank-treading rate is the mean over membrane vertices of −dθ/dt, θ the vertex's angle
//! about the vertices' mean in the shear (x–z) plane, from the positions of successive samples;
//! vertices within R/2 of the vorticity axis are left out. In steady tank-treading the vertices
//! on one orbit are spread along it in proportion to the time they spend there, so this
//! instantaneous mean is the orbit's 2π/T without waiting for a full turn. Γ = 1 per t*, so the
//! mean is ω/Γ; a sphere turns at 1/2.

#[path = "common.rs"]
mod common;
use capsule_lbm::Simulation;
use common::*;
use nalgebra::Vector3;
use std::time::Instant;

const SERIES_HEADER: &str =
    "case,marker,eta,t,steps,d_xz,inclination,area,volume,omega_over_gamma,volume_added,phi_centre,phi_far,mu_centre";
const SUMMARY_HEADER: &str = "case,marker,eta,nu,Re,Ca_Gs,R,D_BBR,window_from,t_end,D_mean,D_min,D_max,incl_mean,incl_min,incl_max,omega_over_gamma_mean,omega_min,omega_max,volume_added_end,steps,wall_s,ms_per_step,fault";
const COST_HEADER: &str =
    "nu,eta,phase_field,marker,repeat,steps,wall_s,wall_ms_per_step,cpu_s,cpu_ms_per_step,nodes,threads";

/// Vertex positions relative to their mean, projected on the shear plane (x, z).
fn shear_plane(v: &[Vector3<f64>]) -> Vec<[f64; 2]> {
    let n = v.len().max(1) as f64;
    let c = v.iter().fold(Vector3::zeros(), |a, p| a + p) / n;
    v.iter().map(|p| [p.x - c.x, p.z - c.z]).collect()
}

/// Mean of −dθ/dt over the vertices farther than `r_min` from the axis, between the shear-plane
/// positions `a` and `b` taken `dt` apart.
fn rotation_rate(a: &[[f64; 2]], b: &[[f64; 2]], dt: f64, r_min: f64) -> f64 {
    let (mut sum, mut n) = (0.0, 0usize);
    for (p, q) in a.iter().zip(b) {
        if p[0].hypot(p[1]) < r_min || q[0].hypot(q[1]) < r_min {
            continue;
        }
        let cross = p[0] * q[1] - p[1] * q[0];
        let dot = p[0] * q[0] + p[1] * q[1];
        sum -= cross.atan2(dot);
        n += 1;
    }
    sum / (n.max(1) as f64 * dt)
}

/// Mean, min and max of `x`.
fn stats(x: &[f64]) -> (f64, f64, f64) {
    let mean = x.iter().sum::<f64>() / x.len().max(1) as f64;
    let (lo, hi) = x.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &d| (lo.min(d), hi.max(d)));
    (mean, lo, hi)
}

fn num(name: &str, default: f64) -> f64 {
    arg(name).map_or(default, |s| s.parse().unwrap_or_else(|_| panic!("{name}={s}: not a number")))
}

/// `phase_field` and `interior_marker` as scene keys.
fn marking(pf: &str, marker: &str) -> String {
    format!(r#""phase_field":"{pf}","interior_marker":"{marker}""#)
}

/// The shear scene of a case, with `marking`'s keys.
fn scene_json(eta: f64, marking: &str, nu: f64, re: f64, ca: f64, radius: f64, threads: usize) -> String {
    format!(
        r#"{{"scene":"shear","radius":{radius},"Re":{re},"nu":{nu},"membrane_law":"neo_hookean","Ca":{ca},"viscosity_ratio":{eta},{marking},"threads":{threads}}}"#
    )
}

/// μ at the node nearest the vertices' mean.
fn mu_centre(sim: &Simulation) -> f64 {
    let v = sim.vertices();
    let c = v.iter().fold(Vector3::zeros(), |a, p| a + p) / v.len().max(1) as f64;
    sim.fluid().viscosity([c.x.round() as usize, c.y.round() as usize, c.z.round() as usize])
}

/// φ at the node nearest the vertices' mean and at the node half a box away from it in x.
fn phi_inside_outside(sim: &Simulation) -> (f64, f64) {
    let v = sim.vertices();
    let c = v.iter().fold(Vector3::zeros(), |a, p| a + p) / v.len().max(1) as f64;
    let l = sim.scene().grid.length;
    let node = |x: f64| {
        [(x.round() as usize) % l[0], (c.y.round() as usize).min(l[1] - 1), (c.z.round() as usize).min(l[2] - 1)]
    };
    let at = |x: f64| sim.fluid().phi(node(x.rem_euclid(l[0] as f64))).unwrap_or(f64::NAN);
    (at(c.x), at(c.x + l[0] as f64 / 2.0))
}

/// One sample of a case.
struct Row {
    t: f64,
    steps: u64,
    d: f64,
    incl: f64,
    area: f64,
    volume: f64,
    omega: f64,
    added: f64,
    phi: (f64, f64),
    mu: f64,
}

fn run_case() {
    let eta = num("eta", 1.0);
    let ca = num("ca", 0.0375);
    let nu = num("nu", 0.08);
    let re = num("Re", 0.1);
    let t_end = num("t_end", 10.0);
    let window = num("window", 5.0);
    let radius = num("radius", 6.0);
    let threads = num("threads", 1.0) as usize;
    let dt = 0.05;
    let marker = arg("marker").unwrap_or_else(|| "membrane".into());
    let mut json = scene_json(eta, &marking("auto", &marker), nu, re, ca, radius, threads);
    let mut case = format!("eta{eta}_Ca{ca}_nu{nu}_Re{re}_R{radius}_{marker}");
    if let Some(extra) = arg("extra") {
        json = format!("{},{extra}}}", &json[..json.len() - 1]);
        let tag: String =
            extra.chars().map(|c| if c == ',' { 'x' } else { c }).filter(|c| c.is_alphanumeric()).collect();
        case = format!("{case}_{tag}");
    }
    eprintln!("{json}");
    let mut sim = Simulation::from_json(Some(&json)).expect("scene");
    let t0 = Instant::now();
    let steps0 = sim.observables().steps;
    let mut prev = shear_plane(sim.vertices());
    let mut rows = Vec::new();
    let mut fault = String::new();
    for _ in 0..(t_end / dt).round() as usize {
        if let Err(e) = sim.advance(dt) {
            fault = e.to_string().replace(',', ";");
            break;
        }
        let now = shear_plane(sim.vertices());
        let o = sim.observables();
        rows.push(Row {
            t: o.time,
            steps: o.steps,
            d: o.d_xz,
            incl: o.inclination,
            area: o.area,
            volume: o.volume,
            omega: rotation_rate(&prev, &now, dt, 0.5 * radius),
            added: o.volume_added,
            phi: phi_inside_outside(&sim),
            mu: mu_centre(&sim),
        });
        prev = now;
    }
    let wall_s = t0.elapsed().as_secs_f64();
    let (phi_in, phi_out) = phi_inside_outside(&sim);
    eprintln!("phi at the capsule centre {phi_in:.4}, half a box away in x {phi_out:.4}");
    for r in &rows {
        let line = format!(
            "{case},{marker},{eta},{:.4},{},{:.6},{:.6},{:.6},{:.6},{:.5},{:.6},{:.4},{:.4},{:.5}",
            r.t, r.steps, r.d, r.incl, r.area, r.volume, r.omega, r.added, r.phi.0, r.phi.1, r.mu
        );
        append("docs/data/interior_series.csv", SERIES_HEADER, &line);
    }
    let tail: Vec<&Row> = rows.iter().filter(|r| r.t >= window - 1e-9).collect();
    let (d, dlo, dhi) = stats(&tail.iter().map(|r| r.d).collect::<Vec<_>>());
    let (th, thlo, thhi) = stats(&tail.iter().map(|r| r.incl).collect::<Vec<_>>());
    let (w, wlo, whi) = stats(&tail.iter().map(|r| r.omega).collect::<Vec<_>>());
    let steps = sim.observables().steps - steps0;
    let last = rows.last().map_or((0.0, 0.0), |r| (r.t, r.added));
    let line = format!(
        "{case},{marker},{eta},{nu},{re},{ca},{radius},{:.5},{window},{:.3},{d:.5},{dlo:.5},{dhi:.5},{th:.4},{thlo:.4},{thhi:.4},{w:.4},{wlo:.4},{whi:.4},{:.4},{steps},{wall_s:.1},{:.3},{fault}",
        25.0 / 12.0 * ca,
        last.0,
        last.1,
        1e3 * wall_s / steps.max(1) as f64,
    );
    eprintln!("{line}");
    append("docs/data/interior.csv", SUMMARY_HEADER, &line);
}

/// CPU time of this process's threads so far, seconds (Linux `/proc/self/task/*/schedstat`,
/// nanoseconds on the CPU); NaN where it cannot be read.
fn cpu_seconds() -> f64 {
    let Ok(tasks) = std::fs::read_dir("/proc/self/task") else { return f64::NAN };
    let ns: u64 = tasks
        .filter_map(|t| std::fs::read_to_string(t.ok()?.path().join("schedstat")).ok())
        .filter_map(|s| s.split_whitespace().next()?.parse::<u64>().ok())
        .sum();
    ns as f64 * 1e-9
}

/// Wall and CPU time of `json` over `steps` lattice steps (after building and equilibrating),
/// and its node count.
fn time_steps(json: &str, steps: u64) -> (f64, f64, usize) {
    let mut sim = Simulation::from_json(Some(json)).expect("scene");
    let nodes = sim.scene().grid.length.iter().product();
    sim.run_steps(20).expect("warm-up steps");
    let (t0, c0) = (Instant::now(), cpu_seconds());
    sim.run_steps(steps).expect("steps");
    (t0.elapsed().as_secs_f64(), cpu_seconds() - c0, nodes)
}

fn run_cost() {
    let nu = num("nu", 0.08);
    let steps = num("steps", 900.0) as u64;
    let repeats = num("repeats", 3.0) as usize;
    let threads = num("threads", 1.0) as usize;
    let cases =
        [(1.0, "off", "membrane"), (1.0, "on", "membrane"), (5.0, "auto", "phase_field"), (5.0, "auto", "membrane")];
    for rep in 0..repeats {
        for &(eta, pf, marker) in &cases {
            let json = scene_json(eta, &marking(pf, marker), nu, 0.1, 0.0375, 6.0, threads);
            let (wall, cpu, nodes) = time_steps(&json, steps);
            let line = format!(
                "{nu},{eta},{pf},{marker},{rep},{steps},{wall:.3},{:.4},{cpu:.3},{:.4},{nodes},{threads}",
                1e3 * wall / steps as f64,
                1e3 * cpu / steps as f64
            );
            eprintln!("{line}");
            append("docs/data/interior_cost.csv", COST_HEADER, &line);
        }
    }
}

fn main() {
    if arg("cost").is_some() { run_cost() } else { run_case() }
}
