//! Issue 14: an allocation that fails is an error status, never an abort. A scene whose
//! memory estimate passes a raised `memory_limit_mib` but whose arrays cannot be reserved
//! is built in a child process whose address space is capped (RLIMIT_AS), so the failure is
//! deterministic whatever the machine's overcommit policy, and nothing is actually touched.

use capsule_lbm::{ErrorKind, Simulation};
use std::process::Command;

/// The address-space cap of the child: enough for the test binary and a few threads.
const CAP_BYTES: u64 = 2 << 30;

/// `domain` near the axis cap with a 1e9-MiB limit: the estimate (about 70 GiB per flow
/// field) passes, the reservation cannot.
const HUGE: &str = r#"{"scene":"shear","shape":"none","domain":[1024,1024,1024],"wall_velocity":0.01,
    "nu":0.1,"threads":1,"memory_limit_mib":1000000000}"#;

fn cap_address_space() {
    let limit = libc::rlimit { rlim_cur: CAP_BYTES, rlim_max: CAP_BYTES };
    // SAFETY: setrlimit with a valid struct; it only lowers this process's limit.
    assert_eq!(unsafe { libc::setrlimit(libc::RLIMIT_AS, &limit) }, 0);
}

/// Runs in the child (the parent sets the variable): prints the outcome on stdout.
#[test]
fn child_builds_the_huge_scene() {
    if std::env::var_os("CAPSULE_ALLOC_CHILD").is_none() {
        return;
    }
    cap_address_space();
    let estimate = capsule_lbm::Scene::resolve(capsule_lbm::SceneConfig::from_json(Some(HUGE)).unwrap())
        .unwrap()
        .memory_estimate();
    assert!(estimate > 64 << 30, "{estimate}");
    match Simulation::from_json(Some(HUGE)) {
        Ok(_) => println!("RESULT built"),
        Err(e) => println!("RESULT {:?} {}", e.kind(), e.message()),
    }
}

#[test]
fn a_failed_allocation_is_an_out_of_memory_error() {
    let out = Command::new(std::env::current_exe().unwrap())
        .args(["--exact", "child_builds_the_huge_scene", "--nocapture", "--test-threads", "1"])
        .env("CAPSULE_ALLOC_CHILD", "1")
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "the child died ({:?}):\n{stdout}\n{stderr}", out.status);
    let line = stdout.split("RESULT ").nth(1).unwrap_or_else(|| panic!("{stdout}\n{stderr}"));
    let kind = format!("{:?}", ErrorKind::OutOfMemory);
    assert!(line.starts_with(&format!("{kind} out of memory: ")), "{line}");
    assert!(line.contains("bytes for the flow field could not be allocated"), "{line}");
}
