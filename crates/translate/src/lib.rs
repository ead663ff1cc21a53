//! # limp-translate: instructions to CRD-LTL
//!
//! An English instruction becomes a CRD-LTL formula (`docs/formulas.md`) through a
//! [`Translator`]. Two backends implement it:
//!
//! 1. [`offline::OfflineTranslator`]: deterministic, no network, the default. It parses
//!    the instruction with a small grammar of robot-instruction English and refuses, with
//!    the span it could not map, whatever it does not understand ([`TranslateError`]).
//! 2. `llm` (later): the seed's two-stage prompting against an OpenAI-compatible endpoint.
//!
//! [`eval`] scores a translator on a labelled instruction set (`fixtures/instructions/`).
#![warn(missing_docs)]

pub mod dialog;
pub mod eval;
pub mod llm;
pub mod offline;

use limp_ltl::{Atom, Formula, Referent};
use serde::Serialize;

pub use offline::OfflineTranslator;

/// What a translator produced for one instruction.
#[derive(Debug, Clone, PartialEq)]
pub struct Translation {
    /// The CRD-LTL formula.
    pub formula: Formula<Atom>,
    /// Every referent the formula talks about, in first-mention order, without duplicates.
    pub referents: Vec<Referent>,
    /// The task as English subgoals, in the order the instruction asks for them.
    pub subgoals: Vec<String>,
    /// What each phrase of the instruction was mapped to.
    pub phrase_map: Vec<PhraseMapping>,
}

/// One phrase of the instruction and what it became.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct PhraseMapping {
    /// Byte range of the phrase in the instruction.
    pub span: std::ops::Range<usize>,
    /// The phrase as written.
    pub text: String,
    /// What it was mapped to (a formula fragment, a referent, or a note such as
    /// "context only").
    pub mapped_to: String,
}

/// Why an instruction could not be translated.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum TranslateError {
    /// A part of the instruction is outside what the translator understands; nothing was
    /// guessed. `span` is a byte range of the instruction.
    #[error(
        "could not understand \"{text}\" at {}..{}: {reason} (try `--translator llm`)",
        span.start,
        span.end
    )]
    NotUnderstood {
        /// Byte range of the phrase in the instruction.
        span: std::ops::Range<usize>,
        /// The phrase as written.
        text: String,
        /// What was expected or why the phrase cannot be mapped.
        reason: String,
    },
    /// The instruction contains no task at all.
    #[error("the instruction is empty or contains no task")]
    Empty,
}

impl TranslateError {
    /// The byte range of the instruction the error is about, if any.
    pub fn span(&self) -> Option<std::ops::Range<usize>> {
        match self {
            Self::NotUnderstood { span, .. } => Some(span.clone()),
            Self::Empty => None,
        }
    }
}

/// A backend that turns an English instruction into a CRD-LTL formula.
pub trait Translator {
    /// A short name for messages and reports (`offline`, `llm`).
    fn name(&self) -> &'static str;

    /// Translates one instruction, or says which part it could not map.
    fn translate(&self, instruction: &str) -> Result<Translation, TranslateError>;
}
