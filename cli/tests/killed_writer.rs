//! The command line's trace writer stopped by a signal: SIGINT or SIGTERM finish the trace
//! (summary, indexes, footer) and exit with 128 + the signal; SIGKILL leaves a file that reads
//! up to its last complete chunk, which `trace recover` rewrites into a complete one. What each
//! file holds replays bit for bit.

use capsule_lbm::trace::{self, Trace};
use std::path::{Path, PathBuf};
use std::process::{Child, Command};

const SCENE: &str =
    r#"{"scene":"shear","radius":4,"domain":[24,16,24],"G":0.1,"Re":0.1,"nu":0.1,"mesh_level":2,"threads":2}"#;

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("capsule-lbm-cli-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// Starts a long traced run writing to `<name>.mcap` and returns once a few outputs must have
/// been flushed (or after 20 s).
fn start_writer(name: &str) -> (Child, PathBuf) {
    let path = tmp(&format!("{name}.mcap"));
    let scene = tmp(&format!("{name}.json"));
    std::fs::write(&scene, SCENE).unwrap();
    let child = Command::new(env!("CARGO_BIN_EXE_capsule-lbm"))
        .args(["run", scene.to_str().unwrap(), "--time", "1000", "--interval", "0.05", "--quiet", "--csv", "/dev/null"])
        .args(["--trace", path.to_str().unwrap(), "--flush-interval", "0.2"])
        .spawn()
        .unwrap();
    let start = std::time::Instant::now();
    while start.elapsed().as_secs_f64() < 20.0 {
        std::thread::sleep(std::time::Duration::from_millis(200));
        if std::fs::metadata(&path).map_or(0, |m| m.len()) > 30_000 {
            break;
        }
    }
    (child, path)
}

fn send(child: &Child, signal: &str) {
    let ok = Command::new("kill").args([signal, &child.id().to_string()]).status().unwrap().success();
    assert!(ok, "kill {signal} failed");
}

/// Replays `path` (read strictly: it must be complete) and returns its output count.
fn replays_complete(path: &Path) -> usize {
    let t = Trace::read(path, false).unwrap_or_else(|e| panic!("{e}"));
    assert!(t.complete);
    assert!(t.output_count() >= 2, "{}", t.info());
    let r = trace::replay(&t, Some(1)).unwrap();
    assert_eq!(r.divergence, None);
    assert_eq!(r.compared, t.output_count());
    t.output_count()
}

fn stopped_by(signal: &str, status: i32) {
    let (mut child, path) = start_writer(&signal[1..]);
    send(&child, signal);
    let done = child.wait().unwrap();
    assert_eq!(done.code(), Some(status), "{done:?}");
    replays_complete(&path);
}

#[test]
fn sigint_finishes_the_trace_and_exits_130() {
    stopped_by("-INT", 130);
}

#[test]
fn sigterm_finishes_the_trace_and_exits_143() {
    stopped_by("-TERM", 143);
}

/// With one output time far away, a signal still stops the run at the next lattice step:
/// the run ends within seconds with a last CSV row and a complete trace, not at t* = 1000.
#[test]
fn a_signal_stops_a_run_between_output_times() {
    let (path, scene, csv) = (tmp("between.mcap"), tmp("between.json"), tmp("between.csv"));
    std::fs::write(&scene, SCENE).unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_capsule-lbm"))
        .args(["run", scene.to_str().unwrap(), "--time", "1000", "--interval", "1000", "--quiet"])
        .args(["--csv", csv.to_str().unwrap(), "--trace", path.to_str().unwrap()])
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(1500));
    send(&child, "-INT");
    let sent = std::time::Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if sent.elapsed().as_secs() > 20 {
            child.kill().unwrap();
            panic!("the run did not stop within 20 s of SIGINT");
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    };
    assert_eq!(status.code(), Some(130), "{status:?}");
    let rows = std::fs::read_to_string(&csv).unwrap().lines().count();
    assert_eq!(rows, 3, "header, t* = 0 and the time reached");
    let t = Trace::read(&path, false).unwrap_or_else(|e| panic!("{e}"));
    assert!(t.complete);
    let r = trace::replay(&t, Some(1)).unwrap();
    assert_eq!(r.divergence, None);
}

#[test]
fn killed_writer_leaves_a_readable_file() {
    let (mut child, path) = start_writer("killed");
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    assert!(Trace::read(&path, false).unwrap_err().message().contains("truncated"));
    let t = Trace::read(&path, true).unwrap();
    assert!(!t.complete);
    assert!(t.output_count() >= 1, "{}", t.info());
    let r = trace::replay(&t, Some(1)).unwrap();
    assert_eq!(r.divergence, None);
    assert_eq!(r.compared, t.output_count());
}
