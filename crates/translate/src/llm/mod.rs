//! The LLM translator of seed §A3: two-stage prompting of any OpenAI-compatible
//! chat-completions endpoint, with validation of every answer and corrective reprompts.
//!
//! 1. Stage 1 ([`prompts::stage1`]): instruction -> plain LTL, with the K examples of the
//!    example bank most similar to the instruction ([`retrieval`]).
//! 2. Stage 2 ([`prompts::stage2`], the seed's Listing 2 verbatim): instruction + stage-1
//!    formula -> CRD-LTL with `near`/`pick`/`release` skill predicates.
//!
//! Each stage draws `samples` answers (three, seed §A7); each answer is parsed and
//! validated ([`validate`]), an invalid one is re-asked with the seed's Listing 3
//! corrective prompt (the validation error as clarification) up to `max_reprompts`
//! times, and the most frequent valid answer wins ([`vote`]). The person can then correct
//! the result through the dialog (`crate::dialog`), which reprompts with Listing 3 via
//! [`LlmTranslator::revise`].
//!
//! [`baselines`] holds the NLMap-SayCan and Code-as-Policies planners (Listings 6, 7).

pub mod baselines;
pub mod client;
pub mod error;
pub mod prompts;
pub mod retrieval;
pub mod translator;
pub mod validate;
pub mod vote;

#[cfg(test)]
#[path = "../../../../fixtures/llm/server.rs"]
mod test_server;

#[cfg(test)]
mod http_tests;

pub use client::{
    ApiKey, ChatClient, ENV_API_KEY, ENV_BASE_URL, ENV_MODEL, LlmConfig, MAX_ANSWER_BYTES, Message,
    Role,
};
pub use error::LlmError;
pub use prompts::VerificationType;
pub use retrieval::{Embedder, Example, ExampleBank, ExampleIndex, TfIdf};
pub use translator::{LlmTranslation, LlmTranslator, Sample, StageRecord};
