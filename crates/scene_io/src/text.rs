//! JSON input text, shared by every crate that reads some: one that starts with a UTF-8
//! byte-order mark is refused by name ([`refuse_bom`]) instead of as "expected value at
//! line 1 column 1". (Long values in messages are cut by `limp_crd::shown::quote`.)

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
    fn a_byte_order_mark_is_refused() {
        assert_eq!(refuse_bom("{}"), Ok("{}"));
        let err = refuse_bom("\u{feff}{}").unwrap_err();
        assert!(err.to_string().contains("UTF-8 byte-order mark"), "{err}");
    }
}
