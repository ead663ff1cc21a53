//! The façade's error: which stage failed, with the stage's own error as its source, so
//! that a shell can render it (the CLI's cause chain, Python's exception classes).

use std::path::PathBuf;

use limp_translate::TranslateError;
use limp_translate::dialog::DialogError;
use limp_translate::llm::LlmError;

/// A pipeline stage failed on bad input (a well-formed request without an answer, such
/// as an infeasible task or a rejected plan, is a result, not an error).
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The scene file could not be read.
    #[error("cannot read the scene {}", path.display())]
    Scene {
        /// The scene file.
        path: PathBuf,
        /// Why.
        #[source]
        source: limp_scene_io::Error,
    },
    /// A fixture scene of a translator evaluation could not be read.
    #[error("cannot read the scene {} of {instruction}", path.display())]
    FixtureScene {
        /// The scene spec.
        path: PathBuf,
        /// The id of the instruction planned in it.
        instruction: String,
        /// Why.
        #[source]
        source: limp_scene_io::Error,
    },
    /// The fixture scenes folder of an evaluation or its coverage table is unusable.
    #[error("{}: {reason}", path.display())]
    Coverage {
        /// The folder or `coverage.json`.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// A referent descriptor is malformed (wrong arity, empty name).
    #[error("the referent descriptor is malformed")]
    Referent(#[source] limp_crd::Error),
    /// The offline translator refused the instruction.
    #[error(transparent)]
    Translate(#[from] TranslateError),
    /// The LLM could not be configured or reached before translating.
    #[error(transparent)]
    LlmSetup(LlmError),
    /// The LLM translation failed.
    #[error("LLM translation failed")]
    Llm(#[source] LlmError),
    /// A baseline planner (SayCan, Code-as-Policies) failed.
    #[error("baseline planner failed")]
    Baseline(#[source] LlmError),
    /// A baseline planner answered with no skill step.
    #[error("the baseline plan has no steps")]
    EmptyBaseline,
    /// The verification dialog could not go on.
    #[error(transparent)]
    Dialog(#[from] DialogError),
    /// The planner refused its input (not a task, nothing grounds, a bad setting).
    #[error("cannot plan")]
    Plan(#[source] limp_planner::Error),
    /// A plan could not be carried out at all.
    #[error("cannot execute the plan")]
    Execute(#[source] limp_execute::Error),
    /// The verifier refused its input (the plan's formula does not parse or is not a
    /// task, a referent grounds to nothing).
    #[error(transparent)]
    Verify(limp_planner::Error),
}

/// The façade's result.
pub type Result<T, E = Error> = std::result::Result<T, E>;
