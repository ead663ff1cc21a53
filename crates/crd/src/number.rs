//! Numbers as messages print them: readable at ordinary magnitudes, and never hundreds
//! of digits for an absurd value (`1e300` prints as `1e300`, not 301 digits).

use std::fmt;

/// Magnitude from which a number prints in scientific notation.
const SCIENTIFIC_FROM: f64 = 1e6;

/// A number formatted for a message; see [`compact`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Compact {
    value: f64,
    places: Option<usize>,
}

/// `value` for a message: as Rust prints it (the shortest text that reads back the same)
/// below a magnitude of one million, in scientific notation from there (`1e300`). NaN
/// and infinities print as themselves.
#[must_use]
pub fn compact(value: f64) -> Compact {
    Compact {
        value,
        places: None,
    }
}

impl Compact {
    /// With `places` decimals (`0.10`, `1.00e300`).
    #[must_use]
    pub fn places(self, places: usize) -> Self {
        Self {
            places: Some(places),
            ..self
        }
    }
}

impl fmt::Display for Compact {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let scientific = self.value.is_finite() && self.value.abs() >= SCIENTIFIC_FROM;
        match (scientific, self.places) {
            (false, None) => write!(f, "{}", self.value),
            (false, Some(p)) => write!(f, "{:.p$}", self.value),
            (true, None) => write!(f, "{:e}", self.value),
            (true, Some(p)) => write!(f, "{:.p$e}", self.value),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ordinary_numbers_print_as_rust_prints_them() {
        assert_eq!(compact(0.05).to_string(), "0.05");
        assert_eq!(compact(-12.5).to_string(), "-12.5");
        assert_eq!(compact(999_999.0).to_string(), "999999");
        assert_eq!(compact(0.1).places(2).to_string(), "0.10");
        assert_eq!(compact(f64::NAN).to_string(), "NaN");
        assert_eq!(compact(f64::INFINITY).places(2).to_string(), "inf");
    }

    #[test]
    fn huge_numbers_print_in_scientific_notation() {
        assert_eq!(compact(1e300).to_string(), "1e300");
        assert_eq!(compact(-2.5e6).to_string(), "-2.5e6");
        assert_eq!(compact(1e300).places(2).to_string(), "1.00e300");
    }
}
