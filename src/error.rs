//! The one error type of the crate.
//!
//! Every fallible operation returns [`Error`], whose [`ErrorKind`] says what went wrong and whose
//! message names the offending parameter, file or quantity and, where it helps, what to change.

use std::fmt;

/// What kind of failure an [`Error`] reports.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ErrorKind {
    /// A parameter is outside its valid range, not finite, or inconsistent with another one.
    InvalidParameter,
    /// An offsets file is missing, unreadable, malformed, open or self-intersecting.
    Offsets,
    /// An input value (FMU input, native API input) is not finite or not allowed in this mode.
    InvalidInput,
    /// The computation left its range of validity: NaN, blow-up, a body out of the water,
    /// inverted panels, a singular influence matrix.
    Numerical,
    /// A serialized state blob is corrupt, truncated, of another version or of another model.
    State,
    /// A function was called in a state that does not allow it.
    CallOrder,
    /// The process cannot give the computation what it needs (address space for the
    /// linear-algebra buffers, [`crate::resources`]).
    Resources,
}

/// An error with a message a person can act on.
#[derive(Debug, Clone, PartialEq)]
pub struct Error {
    kind: ErrorKind,
    message: String,
}

impl Error {
    /// A new error of the given kind.
    pub fn new(kind: ErrorKind, message: impl Into<String>) -> Self {
        Self {
            kind,
            message: message.into(),
        }
    }

    /// An invalid-parameter error that names the parameter, its value and the valid range. A
    /// number too long to read in decimal (1e300) is written in exponent form.
    pub fn parameter(name: &str, value: impl fmt::Display, valid: &str) -> Self {
        let mut v = value.to_string();
        if v.len() > 24
            && let Ok(x) = v.parse::<f64>()
        {
            v = format!("{x:e}");
        }
        Self::new(
            ErrorKind::InvalidParameter,
            format!("parameter `{name}` = {v} is invalid: {valid}"),
        )
    }

    /// A numerical failure.
    pub fn numerical(message: impl Into<String>) -> Self {
        Self::new(ErrorKind::Numerical, message)
    }

    /// The kind of this error.
    pub fn kind(&self) -> ErrorKind {
        self.kind
    }

    /// The message of this error.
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

/// Result alias used throughout the crate.
pub type Result<T> = std::result::Result<T, Error>;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn huge_values_are_written_in_exponent_form() {
        let e = Error::parameter(
            "fluid.density",
            1e300,
            "must be a finite number in (0, 100000]",
        );
        assert_eq!(
            e.message(),
            "parameter `fluid.density` = 1e300 is invalid: must be a finite number in (0, 100000]"
        );
        let e = Error::parameter("mesh.body_panels", 4001, "must be an integer in [16, 4000]");
        assert!(e.message().contains("= 4001 is"), "{e}");
    }
}
