//! Fuzzing trace files (a bounded, seeded case count, run in the fast tier): random edits,
//! cuts and splices of a recorded MCAP file's bytes, and rewritten files (valid MCAP, valid
//! CRCs) in which one message's JSON is changed. Every case goes through the strict and the
//! recovering reader, `trace::recover` and, when it reads, `replay`, on its own thread with a
//! time limit: no panic, no hang, every refusal names the file; a changed `/outputs` value
//! that reads back different is reported by replay as a divergence.

mod common;

use capsule_lbm::Simulation;
use capsule_lbm::trace::{self, Event, Trace, TraceOptions};
use common::fuzz::{Rng, bounded, mutate};
use std::path::{Path, PathBuf};
use std::time::Duration;

const SCENE: &str =
    r#"{"scene":"shear","radius":3,"domain":[16,12,16],"G":0.1,"Re":0.1,"nu":0.1,"mesh_level":1,"threads":1}"#;
const LIMIT: Duration = Duration::from_secs(30);

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("capsule-lbm-fuzz-trace-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// Keeps the scenes that a changed `/scene` asks replay to build small.
fn small_memory_limit() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    // SAFETY: set once, before any thread of this test binary reads the environment.
    ONCE.call_once(|| unsafe { std::env::set_var("CAPSULE_LBM_MEMORY_LIMIT_MIB", "64") });
}

/// A trace of four communication steps, a chunk flushed at each, and an input change.
fn record(path: &Path) -> Vec<u8> {
    let mut sim = Simulation::from_json(Some(SCENE)).unwrap();
    let opts = TraceOptions { flush_interval_s: Some(1e-9), ..TraceOptions::default() };
    trace::open(&mut sim, path, &opts).unwrap();
    for k in 0..4 {
        if k == 2 {
            sim.set_wall_velocity(0.5).unwrap();
        }
        sim.advance(0.01).unwrap();
    }
    trace::close(&mut sim).unwrap();
    std::fs::read(path).unwrap()
}

/// The values replay compares: each `/outputs` field as bits, in order.
fn compared(t: &Trace) -> Vec<Vec<u64>> {
    let outputs = t.events.iter().filter_map(|e| if let Event::Outputs(o) = e { Some(o) } else { None });
    outputs.map(|o| o.fields().map(|(_, v)| if v.is_finite() { v.to_bits() } else { 0 }).collect()).collect()
}

/// What one case did.
#[derive(Default)]
struct Outcome {
    read: bool,
    replayed_identical: Option<bool>,
    compared: Vec<Vec<u64>>,
}

/// Reads, recovers and replays the file `bytes` on a bounded thread.
fn try_trace(case: &str, name: &str, bytes: Vec<u8>) -> Outcome {
    let (path, out) = (tmp(&format!("{name}.mcap")), tmp(&format!("{name}-recovered.mcap")));
    std::fs::write(&path, &bytes).unwrap();
    let (case, name) = (case.to_string(), name.to_string());
    bounded(&case.clone(), LIMIT, move || {
        let named = |e: &capsule_lbm::Error| {
            assert!(e.message().contains(&name), "{case}: the message does not name the file: {e}");
        };
        if let Err(e) = Trace::read(&path, true) {
            named(&e);
        }
        let _ = trace::recover(&path, &out); // Ok, or an error: never a panic
        let mut outcome = Outcome::default();
        let t = match Trace::read(&path, false) {
            Ok(t) => t,
            Err(e) => {
                named(&e);
                return outcome;
            }
        };
        outcome.read = true;
        outcome.compared = compared(&t);
        if let Ok(r) = trace::replay(&t, Some(1)) {
            outcome.replayed_identical = Some(r.divergence.is_none() && r.compared == t.output_count());
        }
        outcome
    })
}

#[test]
fn edited_cut_and_spliced_files_never_panic_or_hang() {
    small_memory_limit();
    let good = record(&tmp("good.mcap"));
    let mut rng = Rng::new(0x7ace_0001);
    let mut read = 0;
    for k in 0..400 {
        let bad = if rng.one_in(4) { good[..rng.below(good.len())].to_vec() } else { mutate(&mut rng, &good, &good) };
        read += usize::from(try_trace(&format!("edit {k} ({} bytes)", bad.len()), "edited", bad).read);
    }
    eprintln!("400 edited files: {read} read strictly");
}

/// Every message of a complete file.
fn messages(bytes: &[u8]) -> Vec<mcap::Message<'_>> {
    mcap::MessageStream::new(bytes).unwrap().map(Result::unwrap).collect()
}

/// `messages` written as a complete MCAP file.
fn write(messages: &[mcap::Message<'_>]) -> Vec<u8> {
    let mut w = mcap::Writer::new(std::io::Cursor::new(Vec::new())).unwrap();
    for m in messages {
        w.write(m).unwrap();
    }
    w.finish().unwrap();
    w.into_inner().into_inner()
}

/// The payload with one digit replaced, or edited at random.
fn changed_json(rng: &mut Rng, data: &[u8]) -> Vec<u8> {
    let digits: Vec<usize> = (0..data.len()).filter(|&i| data[i].is_ascii_digit()).collect();
    if digits.is_empty() || rng.one_in(3) {
        return mutate(rng, data, b"{}[],:\"null\"1e999-");
    }
    let mut b = data.to_vec();
    b[*rng.pick(&digits)] = b'0' + rng.below(10) as u8;
    b
}

#[test]
fn a_changed_message_never_panics_and_a_changed_output_diverges() {
    small_memory_limit();
    let good = record(&tmp("source.mcap"));
    let original = messages(&good);
    let reference = compared(&Trace::read(&tmp("source.mcap"), false).unwrap());
    let mut rng = Rng::new(0x7ace_0002);
    let (mut diverged, mut cases) = (0, 0);
    for k in 0..300 {
        let mut msgs = original.clone();
        let i = rng.below(msgs.len());
        let topic = msgs[i].channel.topic.clone();
        msgs[i].data = changed_json(&mut rng, &msgs[i].data).into();
        let case = format!("message {i} on {topic}, change {k}: {}", String::from_utf8_lossy(&msgs[i].data));
        let o = try_trace(&case, "changed", write(&msgs));
        if topic == "/outputs" && o.read && o.compared != reference {
            assert_eq!(o.replayed_identical, Some(false), "{case}: a changed output replayed as identical");
            diverged += 1;
        }
        cases += 1;
    }
    eprintln!("{cases} changed messages: {diverged} changed outputs, each reported as a divergence");
    assert!(diverged > 10, "{diverged}");
}
