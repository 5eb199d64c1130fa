//! Shared test helpers. [`expect`] checks a measured value against the independent
//! reference and tolerance of `tests/expected.json`, the one file of physics tolerances
//! (`docs/validation.md` is generated from it).

// Each test crate uses a part of these helpers.
#![allow(dead_code)]

pub mod body;
pub mod fuzz;
pub mod membrane;

pub use rng::SplitMix64;

mod rng;

use std::path::Path;

/// One entry of `tests/expected.json`.
#[derive(Debug, serde::Deserialize)]
pub struct Expected {
    pub id: String,
    pub test: String,
    pub quantity: String,
    pub reference: f64,
    pub measured: f64,
    pub tolerance: f64,
    pub source: String,
}

/// The entry called `id`.
pub fn expected(id: &str) -> Expected {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/expected.json");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let all: Vec<Expected> = serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    all.into_iter().find(|e| e.id == id).unwrap_or_else(|| panic!("no entry {id:?} in tests/expected.json"))
}

/// Asserts `|value − reference| ≤ tolerance` for entry `id`.
pub fn expect(id: &str, value: f64) {
    let e = expected(id);
    println!("{id}: {value} (reference {}, recorded {}, tolerance {})", e.reference, e.measured, e.tolerance);
    assert!(
        (value - e.reference).abs() <= e.tolerance,
        "{id}: {} = {value}, reference {} ± {} ({}); recorded {}",
        e.quantity,
        e.reference,
        e.tolerance,
        e.source,
        e.measured
    );
}

/// Simpson's weight of node `i` of `0..=l` (`l` even), ends included: 1, 4, 2, 4, …, 4, 1.
pub fn simpson_weight(i: usize, l: usize) -> f64 {
    if i == 0 || i == l {
        1.0
    } else if i % 2 == 1 {
        4.0
    } else {
        2.0
    }
}
