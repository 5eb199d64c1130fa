//! Errors of the whole crate: one [`Error`] with a public, non-exhaustive [`ErrorKind`] and a
//! message that names the parameter, its value and the allowed range, or the step, the place
//! and the likely cause.

use std::fmt;

/// `x` to six significant digits, without the binary noise of a computed bound
/// (0.10120000000000001 → 0.1012), in exponent form outside [1e-4, 1e7) (1e-300, not 300
/// digits), so that a number in a message takes at most 13 bytes.
pub fn short(x: f64) -> String {
    let r = format!("{x:.5e}").parse::<f64>().unwrap_or(x);
    if r == 0.0 || !r.is_finite() || (1e-4..1e7).contains(&r.abs()) { r.to_string() } else { format!("{r:e}") }
}

/// What went wrong, for programs that react to it (the C ABI maps each to a status code).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum ErrorKind {
    /// A scene or an input is malformed, out of range or predicted unstable.
    InvalidInput,
    /// The run blew up or left the method's range; the simulation refuses further steps.
    Unstable,
    /// A call came in the wrong order (e.g. a step after a blow-up).
    WrongState,
    /// A file could not be read or written.
    Io,
    /// A bug: a panic caught at a boundary.
    Internal,
    /// Memory for the scene's arrays could not be allocated (the allocation failed; the
    /// process goes on).
    OutOfMemory,
    /// A running call was stopped by [`crate::sim::CancelHandle::cancel`] or a front end's
    /// interrupt at a step boundary; the simulation is consistent and may go on.
    Cancelled,
}

impl ErrorKind {
    /// Every kind, for front ends that map each to a code of their own.
    pub const ALL: [ErrorKind; 7] = [
        ErrorKind::InvalidInput,
        ErrorKind::Unstable,
        ErrorKind::WrongState,
        ErrorKind::Io,
        ErrorKind::Internal,
        ErrorKind::OutOfMemory,
        ErrorKind::Cancelled,
    ];
}

/// An error with its kind and a message for a person.
#[derive(Clone, Debug, PartialEq)]
pub struct Error {
    kind: ErrorKind,
    message: String,
}

impl Error {
    /// An error of `kind` with `message`.
    pub fn new(kind: ErrorKind, message: impl Into<String>) -> Self {
        Error { kind, message: message.into() }
    }

    /// An [`ErrorKind::InvalidInput`] error for parameter `name` with `value` outside `range`.
    pub fn out_of_range(name: &str, value: impl fmt::Display, range: &str) -> Self {
        Error::new(ErrorKind::InvalidInput, format!("parameter `{name}` = {value} is out of range: {range}"))
    }

    /// An [`ErrorKind::InvalidInput`] error with a free message.
    pub fn invalid(message: impl Into<String>) -> Self {
        Error::new(ErrorKind::InvalidInput, message)
    }

    /// The kind.
    pub fn kind(&self) -> ErrorKind {
        self.kind
    }

    /// The message.
    pub fn message(&self) -> &str {
        &self.message
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for Error {}

impl From<std::io::Error> for Error {
    fn from(e: std::io::Error) -> Self {
        Error::new(ErrorKind::Io, e.to_string())
    }
}

/// Result with the crate's [`Error`].
pub type Result<T> = std::result::Result<T, Error>;

/// Reserves room for `additional` more elements in `v` with `try_reserve_exact`: a failed
/// allocation is an [`ErrorKind::OutOfMemory`] error naming `what` and the bytes, never an
/// abort. Every large array of the crate (fields, rings, the force density, wall lists,
/// membrane scratch, trace slices, snapshots) is allocated through this function.
pub fn try_reserve<T>(v: &mut Vec<T>, additional: usize, what: &str) -> Result<()> {
    v.try_reserve_exact(additional).map_err(|_| {
        let bytes = (additional as f64) * std::mem::size_of::<T>() as f64;
        Error::new(
            ErrorKind::OutOfMemory,
            format!(
                "out of memory: {} bytes for {what} could not be allocated; shrink `domain` or `radius`, \
                 or lower `memory_limit_mib` so that such scenes are refused up front",
                short(bytes)
            ),
        )
    })
}

/// An empty vector with room for exactly `n` elements (see [`try_reserve`]).
pub fn try_with_capacity<T>(n: usize, what: &str) -> Result<Vec<T>> {
    let mut v = Vec::new();
    try_reserve(&mut v, n, what)?;
    Ok(v)
}

/// `n` copies of `value` (see [`try_reserve`]).
pub fn try_filled<T: Clone>(n: usize, value: T, what: &str) -> Result<Vec<T>> {
    let mut v = try_with_capacity(n, what)?;
    v.resize(n, value);
    Ok(v)
}

/// A copy of `s` (see [`try_reserve`]).
pub fn try_copy<T: Clone>(s: &[T], what: &str) -> Result<Vec<T>> {
    let mut v = try_with_capacity(s.len(), what)?;
    v.extend_from_slice(s);
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::ErrorKind;

    /// Exhaustive inside the crate: a new kind does not compile until it is placed in `ALL`.
    fn position(k: ErrorKind) -> usize {
        match k {
            ErrorKind::InvalidInput => 0,
            ErrorKind::Unstable => 1,
            ErrorKind::WrongState => 2,
            ErrorKind::Io => 3,
            ErrorKind::Internal => 4,
            ErrorKind::OutOfMemory => 5,
            ErrorKind::Cancelled => 6,
        }
    }

    #[test]
    fn short_numbers_stay_short() {
        use super::short;
        let cases = [
            (0.10120000000000001, "0.1012"),
            (1e-300, "1e-300"),
            (-1e300, "-1e300"),
            (4.0, "4"),
            (1.2345678e-7, "1.23457e-7"),
            (123456.0, "123456"),
            (f64::NAN, "NaN"),
            (f64::NEG_INFINITY, "-inf"),
            (0.0, "0"),
        ];
        for (x, want) in cases {
            assert_eq!(short(x), want, "{x:e}");
        }
        for x in [f64::MIN_POSITIVE, f64::MAX, -5e-324, -1.0 / 3.0, -1e7, -9.999994e6, -1.234567e-4] {
            assert!(short(x).len() <= 13, "{x:e}: {}", short(x));
        }
    }

    #[test]
    fn a_failed_reservation_is_an_error_naming_what() {
        let mut v: Vec<u64> = Vec::new();
        let e = super::try_reserve(&mut v, usize::MAX / 16, "the test array").unwrap_err();
        assert_eq!(e.kind(), ErrorKind::OutOfMemory);
        assert!(e.message().starts_with("out of memory: 9.22337e18 bytes for the test array"), "{e}");
        assert!(e.message().len() <= 256, "{e}");
        assert_eq!(super::try_filled(3, 7u8, "x").unwrap(), [7, 7, 7]);
        assert_eq!(super::try_copy(&[1, 2], "x").unwrap(), [1, 2]);
    }

    #[test]
    fn all_lists_every_kind_once() {
        assert_eq!(ErrorKind::ALL.map(position), [0, 1, 2, 3, 4, 5, 6]);
    }
}
