//! Errors of the formula language: syntax errors with byte spans.
//!
//! The core stores spans, not rendered text: the CLI (`crates/cli/src/diagnostics.rs`)
//! draws the caret line under [`ParseError::span`].

use std::fmt;
use std::ops::Range;

/// A half-open byte range `start..end` into the parsed source text.
pub type Span = Range<usize>;

/// The one error type of this crate.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The text is not a well-formed CRD-LTL formula or referent descriptor.
    #[error(transparent)]
    Parse(#[from] ParseError),
}

/// `Result` with this crate's [`Error`].
pub type Result<T> = std::result::Result<T, Error>;

/// A syntax error: what went wrong ([`ParseErrorKind`]) and where (a byte span).
///
/// # When this occurs
/// [`crate::parse()`], [`crate::parse_referent`] or [`crate::parse_atom`] reject their input.
/// Displays as "`<kind>` at `<start>..<end>`", e.g.
/// "expected `)` to close `(` at 3, found end of input at 12..12".
///
/// # How to handle
/// Show the message to whoever wrote the formula, with a caret under `span` (byte offsets
/// into the original text; an empty span `n..n` points between characters, e.g. the end).
/// Translators feed it back to the LLM as the corrective prompt's error clarification.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{kind} at {}..{}", span.start, span.end)]
pub struct ParseError {
    /// What went wrong.
    pub kind: ParseErrorKind,
    /// Where, as a byte range into the source.
    pub span: Span,
}

impl ParseError {
    /// Builds an error.
    pub fn new(kind: ParseErrorKind, span: Span) -> Self {
        Self { kind, span }
    }
}

/// What the parser found where it expected something else.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Found {
    /// The input ended.
    EndOfInput,
    /// This source text (one token, or one character).
    Text(String),
}

impl fmt::Display for Found {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Found::EndOfInput => f.write_str("end of input"),
            Found::Text(text) => write!(f, "`{text}`"),
        }
    }
}

/// The kinds of syntax error. Each carries its context as data.
#[derive(Debug, Clone, PartialEq, Eq)]
#[non_exhaustive]
pub enum ParseErrorKind {
    /// Something other than what the grammar allows here (`expected` says what would do).
    Expected {
        /// What would have been accepted, in words (`a formula`, "`,` or `]`").
        expected: &'static str,
        /// What was there instead.
        found: Found,
    },
    /// An opening `(`, `[` or the `(` of a comparator was not closed.
    Unclosed {
        /// The closing delimiter that was expected (`)` or `]`).
        close: char,
        /// The opening delimiter.
        open: char,
        /// Byte offset of the opening delimiter.
        open_at: usize,
        /// What was there instead of the closing delimiter.
        found: Found,
    },
    /// A closing `)` without an opening one.
    Unmatched {
        /// The stray delimiter.
        delimiter: char,
    },
    /// A character that starts no token.
    UnexpectedCharacter {
        /// The character.
        ch: char,
    },
    /// A word that starts with a digit (propositions cannot, except the constants `0`, `1`).
    LeadingDigit {
        /// The word as written.
        word: String,
    },
    /// A `"` quoted proposition without its closing `"`.
    UnterminatedQuote,
    /// `name[...]` where `name` is not one of `near`, `pick`, `release`.
    UnknownSkill {
        /// The name as written.
        name: String,
    },
    /// `::name(...)` where `name` is not one of the eight comparators.
    UnknownComparator {
        /// The name as written.
        name: String,
    },
    /// A skill or comparator applied to the wrong number of referents.
    WrongArity {
        /// The skill or comparator name.
        name: &'static str,
        /// How many arguments it takes.
        expected: usize,
        /// How many were given.
        found: usize,
    },
    /// A referent name with a space in it (`coffee shop`); names are snake_case.
    SpaceInName {
        /// The name as it should be written (`coffee_shop`).
        suggestion: String,
    },
    /// A referent descriptor (`x::isleftof(y)`) outside a skill predicate.
    ReferentOutsideSkill,
    /// The formula nests deeper than the parser allows (guards against stack overflow).
    TooDeep {
        /// The maximum nesting depth.
        limit: usize,
    },
}

impl fmt::Display for ParseErrorKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ParseErrorKind::Expected { expected, found } => {
                write!(f, "expected {expected}, found {found}")
            }
            ParseErrorKind::Unclosed {
                close,
                open,
                open_at,
                found,
            } => {
                write!(
                    f,
                    "expected `{close}` to close `{open}` at {open_at}, found {found}"
                )
            }
            ParseErrorKind::Unmatched { delimiter } => {
                write!(f, "unmatched `{delimiter}`")
            }
            ParseErrorKind::UnexpectedCharacter { ch } => {
                write!(f, "unexpected character `{}`", ch.escape_debug())
            }
            ParseErrorKind::LeadingDigit { word } => {
                write!(
                    f,
                    "`{word}` starts with a digit; propositions cannot (only `0` and `1` can)"
                )
            }
            ParseErrorKind::UnterminatedQuote => {
                f.write_str("expected `\"` to close the quoted proposition")
            }
            ParseErrorKind::UnknownSkill { name } => {
                write!(
                    f,
                    "unknown skill `{name}`: expected one of near, pick, release"
                )
            }
            ParseErrorKind::UnknownComparator { name } => write!(
                f,
                "unknown comparator `{name}`: expected one of isbetween, isabove, isbelow, \
                 isleftof, isrightof, isnextto, isinfrontof, isbehind"
            ),
            ParseErrorKind::WrongArity {
                name,
                expected,
                found,
            } => {
                let plural = if *expected == 1 { "" } else { "s" };
                write!(
                    f,
                    "`{name}` takes {expected} referent{plural}, found {found}"
                )
            }
            ParseErrorKind::SpaceInName { suggestion } => {
                write!(f, "referent names are snake_case: write `{suggestion}`")
            }
            ParseErrorKind::ReferentOutsideSkill => f.write_str(
                "a referent descriptor (`x::comparator(..)`) must be the argument of a skill \
                 such as near[..]",
            ),
            ParseErrorKind::TooDeep { limit } => {
                write!(f, "the formula nests deeper than {limit} levels")
            }
        }
    }
}
