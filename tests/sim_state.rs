//! Snapshots: a restored simulation continues bit for bit, also across thread counts, in
//! f64 and in f32.

use capsule_lbm::config::Precision;
use capsule_lbm::{Scene, SceneConfig, Simulation};

const SCENE: &str = r#"{"scene":"shear","radius":4,"domain":[24,16,24],"G":0.1,"Re":0.1,"nu":0.1,"mesh_level":2}"#;

fn sim(threads: usize) -> Simulation {
    sim_in(threads, Precision::F64)
}

fn sim_in(threads: usize, precision: Precision) -> Simulation {
    let mut c = SceneConfig::from_json(Some(SCENE)).unwrap();
    c.threads = Some(threads);
    c.precision = precision;
    Simulation::new(Scene::resolve(c).unwrap()).unwrap()
}

fn bits(o: &capsule_lbm::Observables) -> Vec<u64> {
    [
        o.time,
        o.d_xz,
        o.inclination,
        o.centroid[0],
        o.centroid[1],
        o.centroid[2],
        o.area,
        o.volume,
        o.max_velocity,
        o.marker[0],
        o.marker[2],
    ]
    .iter()
    .map(|v| v.to_bits())
    .collect()
}

#[test]
fn restored_snapshot_continues_bit_for_bit_with_any_thread_count() {
    let mut a = sim(2);
    a.advance(0.05).unwrap();
    let state = a.snapshot().unwrap();
    a.set_wall_velocity(0.5).unwrap();
    a.advance(0.05).unwrap();
    let mut b = Simulation::restore(&state).unwrap();
    b.set_wall_velocity(0.5).unwrap();
    b.advance(0.05).unwrap();
    assert_eq!(bits(a.observables()), bits(b.observables()));
    assert!(a.observables().d_xz > 0.0, "the body deforms under shear");
    let mut c = sim(1);
    c.restore_into(&state).unwrap();
    c.set_wall_velocity(0.5).unwrap();
    c.advance(0.05).unwrap();
    assert_eq!(bits(a.observables()), bits(c.observables()));
    assert_eq!(a.velocity_field().unwrap(), c.velocity_field().unwrap());
}

#[test]
fn garbage_state_is_refused_with_a_message() {
    let mut a = sim(1);
    let err = a.restore_into(&[1, 2, 3]).unwrap_err();
    assert!(err.message().contains("snapshot"), "{err}");
    let other = Simulation::from_json(Some(
        r#"{"scene":"shear","shape":"none","domain":[8,4,16],"wall_velocity":0.01,"nu":0.1}"#,
    ))
    .unwrap();
    let err = a.restore_into(&other.snapshot().unwrap()).unwrap_err();
    assert!(err.message().contains("different scene"), "{err}");
}

#[test]
fn f32_snapshot_keeps_its_precision_and_continues_bit_for_bit() {
    let mut a = sim_in(2, Precision::F32);
    a.advance(0.05).unwrap();
    let state = a.snapshot().unwrap();
    a.advance(0.05).unwrap();
    let mut b = Simulation::restore(&state).unwrap();
    assert_eq!(b.fluid().precision(), Precision::F32);
    assert_eq!(b.snapshot().unwrap(), state, "restore → snapshot reproduces the bytes");
    b.advance(0.05).unwrap();
    assert_eq!(bits(a.observables()), bits(b.observables()));
    assert_eq!(a.velocity_field().unwrap(), b.velocity_field().unwrap());
    let mut c = sim_in(1, Precision::F32);
    c.restore_into(&state).unwrap();
    c.advance(0.05).unwrap();
    assert_eq!(bits(a.observables()), bits(c.observables()));
    // The f32 fields take half the bytes, and an f64 scene refuses them.
    let mut d = sim(1);
    d.advance(0.05).unwrap();
    assert_ne!(d.snapshot().unwrap().len(), state.len());
    let err = d.restore_into(&state).unwrap_err();
    assert!(err.message().contains("different scene"), "{err}");
}

/// With fluid B marked by the membrane (η = 3), a restored snapshot repaints μ from the saved
/// vertices and continues bit for bit, with 1 thread as with 2.
#[test]
fn a_viscous_interior_restores_and_continues_bit_for_bit_with_any_thread_count() {
    let viscous = |threads: usize| {
        let mut c = SceneConfig::from_json(Some(SCENE)).unwrap();
        c.threads = Some(threads);
        c.viscosity_ratio = Some(3.0);
        Simulation::new(Scene::resolve(c).unwrap()).unwrap()
    };
    let mut a = viscous(2);
    a.advance(0.05).unwrap();
    let state = a.snapshot().unwrap();
    let mu = a.viscosity_field().unwrap();
    a.advance(0.05).unwrap();
    let mut b = viscous(1);
    b.restore_into(&state).unwrap();
    assert_eq!(b.viscosity_field().unwrap(), mu, "μ repainted from the restored vertices");
    assert!(mu.iter().any(|&m| m > 0.29) && mu.contains(&0.1), "μ_B inside, μ_A outside");
    b.advance(0.05).unwrap();
    assert_eq!(bits(a.observables()), bits(b.observables()));
    assert_eq!(a.velocity_field().unwrap(), b.velocity_field().unwrap());
}
