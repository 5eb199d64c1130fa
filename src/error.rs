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
}

impl ErrorKind {
    /// Every kind, for front ends that map each to a code of their own.
    pub const ALL: [ErrorKind; 5] =
        [ErrorKind::InvalidInput, ErrorKind::Unstable, ErrorKind::WrongState, ErrorKind::Io, ErrorKind::Internal];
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
    fn all_lists_every_kind_once() {
        assert_eq!(ErrorKind::ALL.map(position), [0, 1, 2, 3, 4]);
    }
}
