//! Every artifact written from the interface tables (`src/interface/docs.rs`) is committed
//! as generated: `docs/scenes.md`, the README key table, the Python stubs' outputs, the C
//! ABI's output index and the first paragraph of each named C getter's doc (and so the
//! header, which `ffi/tests/header.rs` compares). Regenerate with `cargo run --release -- docs`.

use capsule_lbm::interface::docs::ARTIFACTS;
use std::path::Path;

#[test]
fn committed_artifacts_match_the_interface_tables() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let stale: Vec<&str> =
        ARTIFACTS.iter().filter(|a| !a.is_current(root).unwrap_or_else(|e| panic!("{e}"))).map(|a| a.path).collect();
    assert!(stale.is_empty(), "stale: {stale:?}; regenerate with `cargo run --release -- docs`");
}

#[test]
fn the_header_lists_every_output_by_index() {
    let header = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("include/capsule_lbm.h")).unwrap();
    for (i, o) in capsule_lbm::interface::OUTPUTS.iter().enumerate() {
        assert!(header.contains(&format!(" - {i}: `{}`", o.name)), "header lacks output {i} {}", o.name);
    }
}
