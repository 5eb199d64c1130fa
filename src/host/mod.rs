/*! The host boundary shared by every front end that runs inside another program's process
(the C ABI, the FMU, the Python module): a panic never unwinds into the host; it becomes an
[`ErrorKind::Internal`] error with the panic's text, and the instance it happened in is
poisoned, because its state may be half-updated, so every later call on it is refused; and
anything that spawns the worker pool runs [`off_thread`], so that a host may `dlclose` the
library after freeing its instances.
*/

mod thread;

pub use thread::run as off_thread;

use crate::error::{Error, ErrorKind, Result};
use std::any::Any;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::Mutex;

/// The text of a panic payload.
pub fn panic_message(payload: &(dyn Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "a panic with a non-text payload".to_string()
    }
}

/// Runs `f`; a panic becomes `Err` with its text.
pub fn catch_panic<T>(f: impl FnOnce() -> T) -> std::result::Result<T, String> {
    catch_unwind(AssertUnwindSafe(f)).map_err(|p| panic_message(p.as_ref()))
}

/// Whether an instance is unusable after a panic, and why.
#[derive(Debug, Default)]
pub struct Poison(Mutex<Option<String>>);

impl Poison {
    /// The panic's text, if the instance is poisoned.
    pub fn reason(&self) -> Option<String> {
        self.0.lock().unwrap_or_else(|e| e.into_inner()).clone()
    }

    /// Marks the instance unusable; the first reason given is kept.
    pub fn set(&self, why: &str) {
        self.0.lock().unwrap_or_else(|e| e.into_inner()).get_or_insert_with(|| why.to_string());
    }

    /// `Err` naming the panic if the instance is poisoned.
    pub fn check(&self) -> Result<()> {
        match self.reason() {
            None => Ok(()),
            Some(why) => Err(Error::new(
                ErrorKind::Internal,
                format!(
                    "this instance is unusable: an earlier call panicked ({why}); create a new one or restore a saved state"
                ),
            )),
        }
    }

    /// Runs `f` unless poisoned; a panic in it poisons the instance and returns an internal error.
    pub fn guard<T>(&self, f: impl FnOnce() -> Result<T>) -> Result<T> {
        self.check()?;
        catch_panic(f).unwrap_or_else(|why| {
            self.set(&why);
            Err(Error::new(ErrorKind::Internal, format!("panic: {why}")))
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panic_poisons_and_later_calls_are_refused() {
        let p = Poison::default();
        assert_eq!(p.guard(|| Ok(1)).unwrap(), 1);
        let e = p.guard::<()>(|| panic!("boom {}", 7)).unwrap_err();
        assert_eq!((e.kind(), e.message()), (ErrorKind::Internal, "panic: boom 7"));
        let e = p.guard(|| Ok(2)).unwrap_err();
        assert!(e.message().contains("unusable") && e.message().contains("boom 7"), "{e}");
        assert_eq!(catch_panic(|| std::panic::panic_any(3_u8)).unwrap_err(), "a panic with a non-text payload");
    }
}
