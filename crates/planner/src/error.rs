//! The one error type of limp-planner: misuse and bad input. A request without a plan is
//! not an error but [`crate::PlanOutcome::Infeasible`].

/// Everything that makes a planning or verification request malformed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The formula is not a task the planner can follow (not co-safe, and its non-co-safe
    /// part is not a safety invariant).
    #[error("the formula is not a task: {0}")]
    Task(#[from] limp_automaton::Error),
    /// A referent of the formula matches no instance of the scene.
    #[error("cannot ground `{}`: {source}", limp_crd::shown::quote(.crd))]
    Grounding {
        /// The descriptor.
        crd: String,
        /// Why (with the closest labels the scene has).
        source: limp_crd::Error,
    },
    /// A skill atom with the wrong number of arguments.
    #[error("wrong number of arguments in `{atom}`")]
    Arity {
        /// The atom.
        atom: String,
    },
    /// θ must be a positive number of metres.
    #[error("the near threshold must be a positive number of metres, got {value}")]
    InvalidThreshold {
        /// The value given.
        value: f64,
    },
    /// A planner setting is out of range.
    #[error("invalid planner setting `{field}`: {reason}")]
    Config {
        /// The setting.
        field: &'static str,
        /// What is wrong.
        reason: String,
    },
    /// The plan's formula does not parse.
    #[error("the plan's formula does not parse: {0}")]
    Formula(#[from] limp_ltl::ParseError),
    /// FMT* rejected its configuration.
    #[error("navigation planner: {0}")]
    Navigation(#[from] limp_fmt_star::Error),
}

/// `Result` with this crate's [`Error`].
pub type Result<T> = std::result::Result<T, Error>;
