//! Every count and time a scene or a call implies is bounded: `equilibration_steps`, the
//! lattice steps per t* of the drive, and the steps one `advance`, `advance_to` or
//! `run_steps` call may run. A call beyond them returns an error at once and changes nothing.

use capsule_lbm::limits::{MAX_EQUILIBRATION_STEPS, MAX_STEPS_PER_CALL, MAX_STEPS_PER_TIME};
use capsule_lbm::{ErrorKind, Scene, SceneConfig, Simulation};
use std::time::Instant;

fn resolve(json: &str) -> capsule_lbm::Result<Scene> {
    Scene::resolve(SceneConfig::from_json(Some(json))?)
}

fn refused(json: &str) -> String {
    let e = resolve(json).err().unwrap_or_else(|| panic!("{json}: accepted"));
    assert_eq!(e.kind(), ErrorKind::InvalidInput, "{json}: {e}");
    e.message().to_string()
}

#[test]
fn equilibration_steps_are_bounded() {
    let m = refused(r#"{"equilibration_steps":10000001}"#);
    assert_eq!(m, "parameter `equilibration_steps` = 10000001 is out of range: allowed [0, 1e7]");
    let m = refused(r#"{"equilibration_steps":1000000000000000000}"#);
    assert_eq!(m, "parameter `equilibration_steps` = 1000000000000000000 is out of range: allowed [0, 1e7]");
    let s = resolve(&format!(r#"{{"equilibration_steps":{MAX_EQUILIBRATION_STEPS}}}"#)).unwrap();
    assert_eq!(s.equilibration_steps, 10_000_000);
}

#[test]
fn the_steps_per_time_of_the_drive_are_capped() {
    for (json, keys) in [
        (r#"{"Re":1e-300}"#, "raise `Re` or `wall_velocity`"),
        (r#"{"wall_velocity":1e-300}"#, "raise `Re` or `wall_velocity`"),
        (r#"{"scene":"pipe","Re":1e-300}"#, "raise `Re` or `pressure_drop`"),
        (r#"{"scene":"pipe","pressure_drop":1e-300}"#, "raise `Re` or `pressure_drop`"),
        (r#"{"scene":"shear","shape":"none","domain":[8,4,16],"wall_velocity":1e-9}"#, "`wall_velocity`"),
    ] {
        let m = refused(json);
        assert!(
            m.starts_with("the drive implies ") && m.contains(" lattice steps per unit of t* (allowed at most 1e7)"),
            "{json}: {m}"
        );
        assert!(m.contains(keys), "{json}: {m}");
    }
    // Shear: steps per t* = 1/Γ = R²/(Re·ν) = 144/(Re·0.1) at R = 12; the cap is at Re = 1.44e-4.
    let s = resolve(r#"{"Re":2e-4,"nu":0.1,"radius":12,"G":0.075}"#).unwrap();
    assert!(
        s.steps_per_time > 0.5 * MAX_STEPS_PER_TIME && s.steps_per_time <= MAX_STEPS_PER_TIME,
        "{}",
        s.steps_per_time
    );
    let m = refused(r#"{"Re":1e-4,"nu":0.1,"radius":12,"G":0.075}"#);
    assert!(m.starts_with("the drive implies 1.44e7 lattice steps"), "{m}");
}

#[test]
fn a_call_whose_steps_cannot_finish_is_refused_at_once() {
    let json = r#"{"scene":"shear","shape":"none","domain":[8,4,16],"wall_velocity":0.01,"nu":0.1,"threads":1}"#;
    let mut sim = Simulation::from_json(Some(json)).unwrap();
    sim.advance(0.01).unwrap();
    let before = format!("{:?}", sim.observables());
    let t0 = Instant::now();
    let e = sim.advance(1e300).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::InvalidInput);
    assert_eq!(
        e.message(),
        "parameter `dt` = 1e300 is out of range: it implies 8e302 lattice steps (800 per t*), at most 1e9 per call"
    );
    let e = sim.advance(f64::MAX).unwrap_err();
    assert!(
        e.message().starts_with("parameter `dt` = 1.79769e308 is out of range: it implies inf lattice steps"),
        "{e}"
    );
    let e = sim.advance(1.3e6).unwrap_err();
    assert!(e.message().contains("it implies 1.04e9 lattice steps"), "{e}");
    let e = sim.advance_to(1e300).unwrap_err();
    assert!(e.message().starts_with("parameter `t` = 1e300 is out of range: it implies"), "{e}");
    for dt in [f64::NAN, f64::INFINITY, -1.0] {
        assert!(sim.advance(dt).unwrap_err().message().starts_with("parameter `dt` = "), "{dt}");
    }
    let e = sim.run_steps(MAX_STEPS_PER_CALL + 1).unwrap_err();
    assert_eq!(e.message(), "parameter `n` = 1000000001 is out of range: at most 1e9 lattice steps per call");
    assert!(sim.run_steps(u64::MAX).is_err());
    assert!(t0.elapsed().as_secs_f64() < 1.0, "refused in {:?}", t0.elapsed());
    assert_eq!(format!("{:?}", sim.observables()), before, "a refused call changed the state");
    assert!(sim.fault().is_none(), "a refused call is not a fault");
    sim.advance(0.01).unwrap();
    assert_eq!(sim.observables().steps, 16, "the instance still steps: 800 steps per t*, t* = 0.02");
}
