//! Fuzzing saved states (a bounded, seeded case count, run in the fast tier): bit flips,
//! cuts, random edits and splices of `Simulation::snapshot` bytes, as they come (the checksum
//! refuses them) and with the header's length and CRC-32 rewritten to match (so the decoder
//! and the checks against the scene see them). Each case runs on its own thread with a time
//! limit: `restore_into` and `restore` never panic or hang, a refused state leaves the
//! instance exactly as it was, and an accepted one steps on.

mod common;

use capsule_lbm::Simulation;
use common::fuzz::{Rng, bounded, mutate};
use std::time::Duration;

const SHEAR: &str =
    r#"{"scene":"shear","radius":3,"domain":[16,12,16],"G":0.1,"Re":0.1,"nu":0.1,"mesh_level":1,"threads":1}"#;
const PERIODIC: &str = r#"{"scene":"periodic","domain":[8,8,8],"nu":0.2,"precision":"f32","threads":1}"#;
const LIMIT: Duration = Duration::from_secs(20);
const HEADER: usize = 24;

/// Keeps the scenes that a mutated config asks `restore` to build small.
fn small_memory_limit() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    // SAFETY: set once, before any thread of this test binary reads the environment.
    ONCE.call_once(|| unsafe { std::env::set_var("CAPSULE_LBM_MEMORY_LIMIT_MIB", "64") });
}

/// Everything a refused restore must leave as it was, as bits.
fn fingerprint(s: &Simulation) -> Vec<u64> {
    let (o, i) = (s.observables(), s.inputs());
    let mut f = vec![o.time, o.d_xz, o.area, o.volume, o.max_velocity, i.wall_velocity, i.pressure_drop];
    f.extend(s.velocity_field().expect("the velocity field fits"));
    f.extend(s.phi_field().expect("the φ field fits").unwrap_or_default());
    f.extend(s.vertices().iter().flat_map(|p| [p.x, p.y, p.z]));
    let mut bits: Vec<u64> = f.into_iter().map(f64::to_bits).collect();
    bits.push(o.steps);
    bits
}

/// `bytes` with the header's length and CRC-32 rewritten to match its payload.
fn reseal(mut bytes: Vec<u8>) -> Vec<u8> {
    if bytes.len() >= HEADER {
        let len = (bytes.len() - HEADER) as u64;
        bytes[12..20].copy_from_slice(&len.to_le_bytes());
        let crc = crc32fast::hash(&bytes[HEADER..]);
        bytes[20..24].copy_from_slice(&crc.to_le_bytes());
    }
    bytes
}

/// A simulation of `scene` after `steps` lattice steps.
fn after(scene: &str, steps: u64) -> Simulation {
    let mut s = Simulation::from_json(Some(scene)).unwrap();
    s.run_steps(steps).unwrap();
    s
}

/// Restores `bad` into `sim` and as a new simulation; returns `sim` and whether each accepted.
fn try_state(case: String, mut sim: Simulation, bad: Vec<u8>) -> (Simulation, bool, bool) {
    bounded(&case.clone(), LIMIT, move || {
        let before = fingerprint(&sim);
        let into = match sim.restore_into(&bad) {
            Ok(()) => {
                let _ = sim.run_steps(1); // an accepted state steps on (or reports a blow-up)
                true
            }
            Err(e) => {
                assert!(!e.message().is_empty() && e.message().len() <= 256, "{case}: {e}");
                assert!(fingerprint(&sim) == before, "{case}: refused ({e}) but changed the simulation");
                false
            }
        };
        let fresh = Simulation::restore(&bad).map(|mut s| s.run_steps(1)).is_ok();
        (sim, into, fresh)
    })
}

/// Runs `cases` mutations of `scene`'s state made by `make` (those that change it); returns
/// how many `restore_into` and `restore` accepted.
fn fuzz(scene: &str, seed: u64, cases: usize, make: fn(&mut Rng, &[u8], &[u8]) -> Vec<u8>) -> (usize, usize) {
    small_memory_limit();
    let good = after(scene, 3).snapshot().expect("a snapshot");
    let other = after(if scene == SHEAR { PERIODIC } else { SHEAR }, 2).snapshot().expect("a snapshot");
    let mut sim = after(scene, 5);
    let mut rng = Rng::new(seed);
    let (mut into, mut fresh) = (0, 0);
    for k in 0..cases {
        let bad = make(&mut rng, &good, &other);
        if bad == good {
            continue; // edits that cancel out
        }
        let r = try_state(format!("case {k} of seed {seed:#x} ({} bytes)", bad.len()), sim, bad);
        sim = r.0;
        (into, fresh) = (into + usize::from(r.1), fresh + usize::from(r.2));
    }
    eprintln!("{scene}: {cases} states, {into} accepted by restore_into, {fresh} by restore");
    (into, fresh)
}

fn as_is(rng: &mut Rng, good: &[u8], other: &[u8]) -> Vec<u8> {
    mutate(rng, good, other)
}

fn resealed(rng: &mut Rng, good: &[u8], other: &[u8]) -> Vec<u8> {
    let mut payload = mutate(rng, &good[HEADER..], &other[HEADER.min(other.len())..]);
    let mut b = good[..HEADER].to_vec();
    b.append(&mut payload);
    reseal(b)
}

fn cut(rng: &mut Rng, good: &[u8], _: &[u8]) -> Vec<u8> {
    reseal(good[..HEADER + rng.below(good.len() - HEADER)].to_vec())
}

fn spliced(rng: &mut Rng, good: &[u8], other: &[u8]) -> Vec<u8> {
    let (a, b) = (rng.below(good.len()), rng.below(other.len()));
    let mut s = good[..a.max(HEADER)].to_vec();
    s.extend_from_slice(&other[b..]);
    reseal(s)
}

#[test]
fn mutated_states_with_their_checksum_are_refused_whole() {
    for scene in [SHEAR, PERIODIC] {
        let (into, fresh) = fuzz(scene, 0x0005_7a7e_0001, 300, as_is);
        assert_eq!((into, fresh), (0, 0), "accepted although the CRC-32 must refuse them");
    }
}

#[test]
fn mutated_payloads_under_a_rewritten_checksum_never_panic() {
    for scene in [SHEAR, PERIODIC] {
        let (into, fresh) = fuzz(scene, 0x0005_7a7e_0002, 1000, resealed);
        assert!(into > 0 && into < 1000, "{into} of 1000 accepted");
        assert!(fresh > 0 && fresh < 1000, "{fresh} of 1000 accepted");
    }
}

#[test]
fn cut_and_spliced_states_never_panic() {
    for scene in [SHEAR, PERIODIC] {
        let (into, _) = fuzz(scene, 0x0005_7a7e_0003, 200, cut);
        assert_eq!(into, 0, "a cut state was accepted");
        fuzz(scene, 0x0005_7a7e_0004, 300, spliced);
    }
}
