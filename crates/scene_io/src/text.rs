//! How errors quote what they were given, shared by every crate that reports on input
//! text: long values are cut ([`quote`]), and a JSON input that starts with a UTF-8
//! byte-order mark is refused by name ([`refuse_bom`]) instead of as "expected value at
//! line 1 column 1".

use std::borrow::Cow;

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

/// A JSON input that starts with a UTF-8 byte-order mark (U+FEFF), which JSON does not
/// allow.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("starts with a UTF-8 byte-order mark (bytes EF BB BF); save it as UTF-8 without one")]
pub struct ByteOrderMark;

/// `text` when it does not start with a byte-order mark.
///
/// # Errors
/// [`ByteOrderMark`] when it does.
pub fn refuse_bom(text: &str) -> Result<&str, ByteOrderMark> {
    if text.starts_with('\u{feff}') {
        Err(ByteOrderMark)
    } else {
        Ok(text)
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
    fn a_byte_order_mark_is_refused() {
        assert_eq!(refuse_bom("{}"), Ok("{}"));
        let err = refuse_bom("\u{feff}{}").unwrap_err();
        assert!(err.to_string().contains("UTF-8 byte-order mark"), "{err}");
    }
}
