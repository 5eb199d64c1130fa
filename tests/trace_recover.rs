//! `trace::recover` rewrites a trace cut at any byte into a complete, indexed MCAP file that
//! holds the cut file's messages: a prefix of the complete file's, every message of a complete
//! chunk and the whole records at the head of a chunk cut short.

use capsule_lbm::Simulation;
use capsule_lbm::trace::{self, Trace, TraceOptions};
use std::path::{Path, PathBuf};

const SCENE: &str =
    r#"{"scene":"shear","radius":3,"domain":[16,12,16],"G":0.1,"Re":0.1,"nu":0.1,"mesh_level":1,"threads":1}"#;

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("capsule-lbm-recover-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// Records `steps` communication steps; chunks are flushed at every step when `flush` is
/// 1e-9 s, or when they reach the writer's chunk size with 3600 s.
fn record(path: &Path, steps: usize, flush: f64) {
    let mut sim = Simulation::from_json(Some(SCENE)).unwrap();
    let opts = TraceOptions { flush_interval_s: Some(flush), ..TraceOptions::default() };
    trace::open(&mut sim, path, &opts).unwrap();
    for _ in 0..steps {
        sim.advance(0.02).unwrap();
    }
    trace::close(&mut sim).unwrap();
}

/// Every message of a complete file, read strictly (footer, summary, chunk CRCs): topic,
/// sequence, log_time and payload.
fn messages(path: &Path) -> Vec<(String, u32, u64, Vec<u8>)> {
    let buf = std::fs::read(path).unwrap();
    let opts = mcap::read::Options::ValidateChunkCrcs.into();
    mcap::MessageStream::new_with_options(&buf, opts)
        .unwrap()
        .map(|m| {
            let m = m.unwrap();
            (m.channel.topic.clone(), m.sequence, m.log_time, m.data.into_owned())
        })
        .collect()
}

/// The summary's message count (the index an indexed reader uses).
fn summary_count(path: &Path) -> u64 {
    let buf = std::fs::read(path).unwrap();
    let summary = mcap::Summary::read(&buf).unwrap().expect("a summary section");
    summary.stats.expect("statistics").message_count
}

/// Cuts the trace recorded with chunk flushes every `flush` seconds at about 150 places and the
/// last 64 bytes one by one; returns how many cuts kept messages from a cut chunk.
fn cut_everywhere(name: &str, steps: usize, flush: f64) -> usize {
    let full = tmp(&format!("{name}.mcap"));
    record(&full, steps, flush);
    let all = messages(&full);
    let bytes = std::fs::read(&full).unwrap();
    // The scene, then inputs, outputs, membrane and slice at open and at every step.
    assert_eq!(all.len(), 1 + (steps + 1) * 4);
    let (cut, out) = (tmp(&format!("{name}-cut.mcap")), tmp(&format!("{name}-recovered.mcap")));
    let (mut last, mut from_cut_chunks) = (0, 0);
    let stride = (bytes.len() / 150) | 1;
    let ends: Vec<usize> = (8..bytes.len()).step_by(stride).chain(bytes.len() - 64..=bytes.len()).collect();
    for end in ends {
        std::fs::write(&cut, &bytes[..end]).unwrap();
        let r = trace::recover(&cut, &out).unwrap_or_else(|e| panic!("cut at {end}: {e}"));
        let got = messages(&out);
        assert_eq!(got.len(), r.kept, "cut at {end}: {r}");
        assert_eq!(summary_count(&out), r.kept as u64, "cut at {end}");
        assert_eq!(got[..], all[..got.len()], "cut at {end}: not a prefix of the complete file");
        assert!(got.len() >= last, "cut at {end}: {} messages, {last} at an earlier cut", got.len());
        assert_eq!(r.dropped, 0, "cut at {end}: {r}");
        assert!(r.dropped_bytes <= end as u64);
        last = got.len();
        from_cut_chunks += usize::from(r.from_cut_chunk > 0);
    }
    assert_eq!(last, all.len(), "the whole file recovers every message");
    from_cut_chunks
}

#[test]
fn a_file_cut_at_any_byte_recovers_to_a_prefix_of_the_complete_one() {
    // One chunk per step: each is one zstd block, so a cut chunk holds no whole message.
    cut_everywhere("per-step", 12, 1e-9);
    // Chunks of up to the writer's chunk size, several zstd blocks of 128 KiB each: a cut one
    // still gives its first blocks' messages.
    let from_cut_chunks = cut_everywhere("by-size", 80, 3600.0);
    assert!(from_cut_chunks > 50, "{from_cut_chunks} cuts kept messages from a cut chunk");
}

#[test]
fn a_recovered_file_reads_strictly_and_replays_bit_for_bit() {
    let full = tmp("replayed.mcap");
    record(&full, 12, 1e-9);
    let bytes = std::fs::read(&full).unwrap();
    let (cut, out) = (tmp("replayed-cut.mcap"), tmp("replayed-out.mcap"));
    std::fs::write(&cut, &bytes[..bytes.len() * 2 / 3]).unwrap();
    let r = trace::recover(&cut, &out).unwrap();
    assert!(!r.complete && r.dropped_bytes > 0, "{r}");
    let t = Trace::read(&out, false).unwrap();
    assert!(t.complete && t.output_count() >= 4, "{}", t.info());
    let replay = trace::replay(&t, None).unwrap();
    assert_eq!((replay.divergence, replay.compared), (None, t.output_count()));
}

#[test]
fn what_is_not_mcap_is_refused_with_the_file_named() {
    let (bad, out) = (tmp("bad.mcap"), tmp("bad-out.mcap"));
    std::fs::write(&bad, b"{\"scene\":\"shear\"}").unwrap();
    let e = trace::recover(&bad, &out).unwrap_err();
    assert!(e.message().starts_with(&format!("{}: not an MCAP file", bad.display())), "{e}");
    let e = trace::recover(&tmp("missing.mcap"), &out).unwrap_err();
    assert!(e.message().contains("missing.mcap"), "{e}");
}
