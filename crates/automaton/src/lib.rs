//! # limp-automaton: automata that make plans correct by construction
//!
//! From an LTL formula over any atom type (plain propositions or CRD skill atoms):
//!
//! 1. pre-simplification into hash-consed NNF formulas (Spot-style rewriting);
//! 2. a symbolic tableau (Couvreur's FM construction) whose states are canonical BDDs
//!    of pending obligations (module `expand`);
//! 3. the **task automaton** ([`TaskAutomaton`]): deterministic, complete and minimal,
//!    with the lasso reading of `docs/formulas.md` (a finite trace is accepted iff the word in
//!    which its last letter repeats forever satisfies the formula), and the sinks
//!    "done" and "violated";
//! 4. subgoals ([`subgoal`]), ranked accepting paths with alternatives for the planner's
//!    backtracking ([`paths`]);
//! 5. transition-based generalised Büchi automata ([`Tgba`]) for any formula, their
//!    emptiness check, and language equivalence/inclusion with a counterexample lasso
//!    word ([`equivalent`], [`inclusion`]);
//! 6. printers: HOA v1, DOT and JSON ([`print`]).
//!
//! ```
//! use limp_ltl::{BinaryOp, Formula, UnaryOp};
//! use limp_automaton::{Letter, TaskAutomaton};
//!
//! // F a & G !b: reach a, never touch b.
//! let a = Formula::Atom("a".to_string());
//! let b = Formula::Atom("b".to_string());
//! let phi = Formula::Binary(
//!     BinaryOp::And,
//!     Box::new(Formula::Unary(UnaryOp::Finally, Box::new(a))),
//!     Box::new(Formula::Unary(UnaryOp::Globally, Box::new(Formula::Unary(UnaryOp::Not, Box::new(b))))),
//! );
//! let task = TaskAutomaton::new(&phi).unwrap();
//! assert_eq!(task.state_count(), 3);
//! let done = task.step(task.initial(), &Letter::from_true_atoms([0]));
//! assert!(task.is_done(done));
//! assert_eq!(task.self_loop_guard(done).to_text(|i| task.atoms()[i].clone()), "!b");
//! ```
#![warn(missing_docs)]
#![warn(clippy::disallowed_methods, reason = "core crates are pure")]

mod bdd;
mod equiv;
mod error;
mod expand;
mod formula;
mod guard;
pub mod paths;
pub mod print;
mod reduce;
pub mod subgoal;
pub mod task;
pub mod tgba;

pub use equiv::{
    Equivalence, Inclusion, Word, equivalent, format_word, inclusion, satisfying_word, shared_atoms,
};
pub use error::{Error, Result};
pub use guard::{Cube, Guard, Letter};
pub use paths::{AcceptingPaths, TaskPath, subgoal_cost};
pub use subgoal::{Subgoal, alias, guard_formula, guard_formula_by};
pub use task::{StateId, TaskAutomaton, TaskState, Transition};
pub use tgba::{Edge, Tgba, TgbaState};
