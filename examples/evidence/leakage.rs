//! The volume leak of the coupling and its correction: a sphere in shear at G = 0.3
//! (R = 6, level 3, Re = 0.1) to t* = 3, without the volume correction at ν = 0.05, 0.1,
//! 0.2, 0.3 (and with a 10× volume penalty at ν = 0.3), and with the correction at ν = 0.3.
//!
//! `cargo run --release --example leakage` (about 6 min on 2 cores), or
//! `... -- cases=nu0.3,nu0.3_corrected`. Writes docs/data/volume_leak_series.csv and
//! docs/data/volume_leak.csv (one summary row per case).

#[path = "common.rs"]
mod common;
use common::*;

fn main() {
    let t_end: f64 = arg("t_end").map_or(3.0, |s| s.parse().unwrap());
    // (case, nu, extra scene keys)
    let all = [
        ("nu0.05", 0.05, r#","volume_correction":false"#),
        ("nu0.1", 0.1, r#","volume_correction":false"#),
        ("nu0.2", 0.2, r#","volume_correction":false"#),
        ("nu0.3", 0.3, r#","volume_correction":false"#),
        ("nu0.3_CV10", 0.3, r#","volume_correction":false,"C_V":10"#),
        ("nu0.3_corrected", 0.3, ""),
    ];
    let pick = arg("cases");
    let (series_p, summary_p) = ("docs/data/volume_leak_series.csv", "docs/data/volume_leak.csv");
    if pick.is_none() {
        for p in [series_p, summary_p] {
            let _ = std::fs::remove_file(p);
        }
    }
    for (case, nu, extra) in all {
        if pick.as_ref().is_some_and(|p| !p.split(',').any(|c| c == case)) {
            continue;
        }
        let json = format!(r#"{{"scene":"shear","radius":6,"G":0.3,"Re":0.1,"nu":{nu}{extra}}}"#);
        eprintln!("{case}: {json}");
        let run = run_shear(&json, t_end, 0.1).expect("scene");
        let mut buf = Vec::new();
        write_series(&mut buf, case, &run);
        for line in String::from_utf8(buf).unwrap().lines() {
            append(series_p, SERIES_HEADER, line);
        }
        let at = |t: f64| run.samples.iter().min_by(|a, b| (a.t - t).abs().total_cmp(&(b.t - t).abs())).unwrap();
        let (s2, s3) = (at(2.0), at(3.0));
        let line = format!(
            "{case},{nu},{:.5},{:.5},{:.5},{:.5},{:.5},{:.5},{:.5},{},{:.1}",
            s2.volume, s3.volume, s3.volume_added, s2.d_xz, s3.d_xz, s3.area, s3.inclination, run.steps, run.wall_s
        );
        eprintln!("{line}");
        append(summary_p, "case,nu,V_t2,V_t3,volume_added_t3,D_t2,D_t3,A_t3,inclination_t3,steps,wall_s", &line);
    }
}
