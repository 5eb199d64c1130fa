/*!
Status codes of the C ABI: one `repr(i32)` enum with stable numbers, the one map from the
crate's [`ErrorKind`] to it, and the static text of each code.

Numbers are part of the ABI: never renumber or reuse one. A retired code stays here as a
comment with its number; a new code takes the next free negative number.
*/

use lbm::error::{Error, ErrorKind};
use std::ffi::CStr;

/// Status returned by every `capsule_*` function that returns `int32_t`.
///
/// `CAPSULE_STATUS_OK` (0) is success; every failure is negative, and the message of the
/// failed call is then available from `capsule_last_error` (or, for `capsule_init`, in its
/// `err` buffer). The numbers are stable across versions of the library; new codes may be
/// added (below -8), so a host should treat any unknown negative value as a failure.
/// `capsule_status_str` gives a short static description of each code.
#[repr(i32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum CapsuleStatus {
    /// Success.
    Ok = 0,
    /// A required pointer argument was NULL (the message names it).
    NullArgument = -1,
    /// An argument is malformed or out of range: scene JSON that does not parse, an unknown
    /// key, a NaN or out-of-range number, a string that is not UTF-8, a buffer too small,
    /// state bytes of another scene. The message names the parameter, its value and range.
    InvalidArgument = -2,
    /// The run blew up (the watchdog's reason is in the message). The instance keeps its
    /// last good observables and refuses every further step with this status until freed.
    Unstable = -3,
    /// The call is not allowed in the instance's current state (e.g. loading a state into
    /// an instance that has blown up).
    WrongState = -4,
    /// A file could not be opened, read or written (traces).
    Io = -5,
    /// Internal error: a Rust panic was caught at the boundary (its message is kept), or
    /// another failure that is a bug or resource exhaustion. After a panic the instance is
    /// unusable: every later call on it returns this status; free it.
    Panic = -6,
    /// The call was stopped by `capsule_cancel` before its next lattice step; the steps done
    /// are kept, the time matches them, and the instance goes on normally.
    Cancelled = -7,
    /// Memory for the scene's arrays could not be allocated (the allocation failed; nothing
    /// was aborted). The scene passed its memory estimate: shrink it or free memory.
    OutOfMemory = -8,
}

impl CapsuleStatus {
    /// The status for an error of `kind`; the one exhaustive map from the core's errors.
    pub fn from_kind(kind: ErrorKind) -> Self {
        match kind {
            ErrorKind::InvalidInput => CapsuleStatus::InvalidArgument,
            ErrorKind::Unstable => CapsuleStatus::Unstable,
            ErrorKind::WrongState => CapsuleStatus::WrongState,
            ErrorKind::Io => CapsuleStatus::Io,
            ErrorKind::Internal => CapsuleStatus::Panic,
            ErrorKind::Cancelled => CapsuleStatus::Cancelled,
            ErrorKind::OutOfMemory => CapsuleStatus::OutOfMemory,
            // ErrorKind is non_exhaustive; `every_error_kind_has_its_own_status` fails for a
            // kind of `ErrorKind::ALL` that lands here.
            _ => CapsuleStatus::Panic,
        }
    }

    /// The status with number `code`, if there is one.
    pub fn from_code(code: i32) -> Option<Self> {
        use CapsuleStatus::*;
        [Ok, NullArgument, InvalidArgument, Unstable, WrongState, Io, Panic, Cancelled, OutOfMemory]
            .into_iter()
            .find(|s| *s as i32 == code)
    }

    /// A short static description.
    pub fn description(self) -> &'static CStr {
        match self {
            CapsuleStatus::Ok => c"ok",
            CapsuleStatus::NullArgument => c"NULL argument",
            CapsuleStatus::InvalidArgument => c"invalid argument",
            CapsuleStatus::Unstable => c"unstable: the run blew up",
            CapsuleStatus::WrongState => c"wrong state for this call",
            CapsuleStatus::Io => c"I/O error",
            CapsuleStatus::Panic => c"internal error (panic caught at the C boundary)",
            CapsuleStatus::Cancelled => c"cancelled by capsule_cancel",
            CapsuleStatus::OutOfMemory => c"out of memory: an allocation failed",
        }
    }
}

/// A failed call: the status to return and the message to keep.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Fail {
    pub status: CapsuleStatus,
    pub message: String,
    /// Whether a panic was caught (the instance is then unusable).
    pub panicked: bool,
}

impl Fail {
    pub fn new(status: CapsuleStatus, message: impl Into<String>) -> Self {
        Fail { status, message: message.into(), panicked: false }
    }

    /// A NULL pointer argument.
    pub fn null(arg: &str) -> Self {
        Fail::new(CapsuleStatus::NullArgument, format!("`{arg}` is NULL"))
    }

    /// An invalid argument.
    pub fn invalid(message: impl Into<String>) -> Self {
        Fail::new(CapsuleStatus::InvalidArgument, message)
    }
}

impl From<Error> for Fail {
    fn from(e: Error) -> Self {
        Fail::new(CapsuleStatus::from_kind(e.kind()), e.message())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_stable() {
        // These numbers are the ABI; this test fails if one is changed.
        let table = [
            (CapsuleStatus::Ok, 0),
            (CapsuleStatus::NullArgument, -1),
            (CapsuleStatus::InvalidArgument, -2),
            (CapsuleStatus::Unstable, -3),
            (CapsuleStatus::WrongState, -4),
            (CapsuleStatus::Io, -5),
            (CapsuleStatus::Panic, -6),
            (CapsuleStatus::Cancelled, -7),
            (CapsuleStatus::OutOfMemory, -8),
        ];
        for (s, n) in table {
            assert_eq!(s as i32, n, "{s:?}");
            assert_eq!(CapsuleStatus::from_code(n), Some(s));
        }
        assert_eq!(CapsuleStatus::from_code(1), None);
        assert_eq!(CapsuleStatus::from_code(-9), None);
    }

    #[test]
    fn every_kind_maps() {
        assert_eq!(CapsuleStatus::from_kind(ErrorKind::InvalidInput), CapsuleStatus::InvalidArgument);
        assert_eq!(CapsuleStatus::from_kind(ErrorKind::Unstable), CapsuleStatus::Unstable);
        assert_eq!(CapsuleStatus::from_kind(ErrorKind::WrongState), CapsuleStatus::WrongState);
        assert_eq!(CapsuleStatus::from_kind(ErrorKind::Io), CapsuleStatus::Io);
        assert_eq!(CapsuleStatus::from_kind(ErrorKind::Internal), CapsuleStatus::Panic);
        assert_eq!(CapsuleStatus::from_kind(ErrorKind::Cancelled), CapsuleStatus::Cancelled);
        assert_eq!(CapsuleStatus::from_kind(ErrorKind::OutOfMemory), CapsuleStatus::OutOfMemory);
    }
}

#[cfg(test)]
mod kind_tests {
    use super::*;

    #[test]
    fn every_error_kind_has_its_own_status() {
        let mut codes: Vec<i32> = ErrorKind::ALL.iter().map(|&k| CapsuleStatus::from_kind(k) as i32).collect();
        codes.sort_unstable();
        codes.dedup();
        assert_eq!(codes.len(), ErrorKind::ALL.len(), "two kinds share a status");
    }
}
