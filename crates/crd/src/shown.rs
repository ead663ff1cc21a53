//! How messages show the values they were given, for every crate that reports on input:
//! long texts are cut ([`quote`]: first and last characters with the length), and
//! numbers are readable at ordinary magnitudes but never hundreds of digits for an absurd
//! value ([`compact`]: `1e300` prints as `1e300`, not 301 digits).

use std::borrow::Cow;
use std::fmt;

/// Longest value, in characters, an error quotes whole.
pub const MAX_QUOTED_CHARS: usize = 64;
/// Characters kept from each end of a longer value.
const KEPT_CHARS: usize = 24;

/// `text` as an error quotes it: whole up to [`MAX_QUOTED_CHARS`] characters, otherwise
/// its first and last 24 characters around "…", with its length in bytes:
/// `aaaaaaaaaaaaaaaaaaaaaaaa…aaaaaaaaaaaaaaaaaaaaaaaa (1000000 bytes)`.
#[must_use]
pub fn quote(text: &str) -> Cow<'_, str> {
    let mut ends = text.char_indices().map(|(i, _)| i);
    let Some(head_end) = ends.nth(KEPT_CHARS) else {
        return Cow::Borrowed(text);
    };
    if text.chars().count() <= MAX_QUOTED_CHARS {
        return Cow::Borrowed(text);
    }
    let tail_start = text
        .char_indices()
        .rev()
        .nth(KEPT_CHARS - 1)
        .map_or(head_end, |(i, _)| i);
    Cow::Owned(format!(
        "{}…{} ({} bytes)",
        &text[..head_end],
        &text[tail_start..],
        text.len()
    ))
}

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
    fn short_values_are_quoted_whole() {
        assert_eq!(quote("fridge_1"), "fridge_1");
        let limit = "é".repeat(MAX_QUOTED_CHARS);
        assert_eq!(quote(&limit), limit.as_str());
    }

    #[test]
    fn long_values_keep_both_ends_and_their_length() {
        let id = format!(
            "{}{}{}",
            "a".repeat(24),
            "b".repeat(999_952),
            "c".repeat(24)
        );
        let quoted = quote(&id);
        assert_eq!(
            quoted,
            format!("{}…{} (1000000 bytes)", "a".repeat(24), "c".repeat(24))
        );
        // Cut on character boundaries.
        let wide = "€".repeat(100);
        assert_eq!(
            quote(&wide),
            format!("{}…{} (300 bytes)", "€".repeat(24), "€".repeat(24))
        );
    }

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
