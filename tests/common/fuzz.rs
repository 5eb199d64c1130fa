//! A small deterministic fuzzer for the fuzz tests (`tests/fuzz_*.rs`): a seeded generator,
//! byte mutations, and a boundary that runs one case on its own thread with a time limit and
//! turns a panic or a hang into a test failure naming the case.

use std::sync::mpsc;
use std::time::Duration;

/// xorshift64*: the same cases on every run for a given seed.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Rng(seed | 1)
    }

    pub fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }

    /// Uniform in `0..n` (`n` > 0).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }

    /// One of `items`.
    pub fn pick<'a, T>(&mut self, items: &'a [T]) -> &'a T {
        &items[self.below(items.len())]
    }

    /// True with probability `1 / n`.
    pub fn one_in(&mut self, n: usize) -> bool {
        self.below(n) == 0
    }
}

/// `input` changed by one to three random edits: a flipped bit, a random byte, a deleted or
/// duplicated range, inserted random bytes, a cut, or a splice with a range of `other`.
pub fn mutate(rng: &mut Rng, input: &[u8], other: &[u8]) -> Vec<u8> {
    let mut b = input.to_vec();
    for _ in 0..1 + rng.below(3) {
        let n = b.len().max(1);
        let at = rng.below(n).min(b.len());
        let longest = if rng.one_in(4) { n } else { 16 };
        let span = 1 + rng.below(longest);
        let end = (at + span).min(b.len());
        match rng.below(7) {
            0 if at < b.len() => b[at] ^= 1 << rng.below(8),
            1 if at < b.len() => b[at] = rng.next() as u8,
            2 => drop(b.drain(at..end)),
            3 => {
                let piece = b[at..end].to_vec();
                b.splice(at..at, piece);
            }
            4 => {
                let piece: Vec<u8> = (0..span.min(16)).map(|_| rng.next() as u8).collect();
                b.splice(at..at, piece);
            }
            5 => b.truncate(at),
            _ if !other.is_empty() => {
                let from = rng.below(other.len());
                let piece = other[from..(from + span).min(other.len())].to_vec();
                b.splice(at..end, piece);
            }
            _ => b.truncate(at),
        }
    }
    b
}

/// The text of a panic payload.
fn panic_text(p: &(dyn std::any::Any + Send)) -> String {
    p.downcast_ref::<&str>().map(|s| s.to_string()).or_else(|| p.downcast_ref::<String>().cloned()).unwrap_or_default()
}

/// Runs `f` on its own thread and returns its result; fails the test naming `case` when `f`
/// panics or runs longer than `limit`.
pub fn bounded<T: Send + 'static>(case: &str, limit: Duration, f: impl FnOnce() -> T + Send + 'static) -> T {
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(f));
        let _ = tx.send(r.map_err(|p| panic_text(p.as_ref())));
    });
    match rx.recv_timeout(limit) {
        Ok(Ok(v)) => v,
        Ok(Err(msg)) => panic!("{case}: panicked: {msg}"),
        Err(_) => panic!("{case}: no answer within {limit:?} (a hang)"),
    }
}
