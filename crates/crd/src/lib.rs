//! # limp-crd: composable referent descriptors and spatial grounding
//!
//! Resolves a composable referent descriptor (CRD, `kettle::isleftof(green_seat)`; the AST
//! and the one grammar live in `limp-ltl` and are re-exported here) to the object instances
//! of a referent semantic map:
//!
//! 1. [`map`]: the semantic map ([`SemanticMap`] of [`Instance`]s).
//! 2. [`comparators`]: the eight spatial comparators (`docs/grounding.md`), thresholds in
//!    [`ComparatorConfig`], directions read in a [`Frame`] (viewer by default).
//! 3. [`label`]: label matching (normalisation, head noun, synonyms, similarity hook).
//! 4. [`resolve`]: set-based resolution (seed eq. A.2–A.3) with [`explain`]ed verdicts.
//!
//! ```
//! use limp_crd::{Frame, Grounder, Instance, SemanticMap};
//! use nalgebra::Point3;
//!
//! let map = SemanticMap::new(vec![
//!     Instance::new("chair_1", "chair", Point3::new(2.0, 1.0, 0.0)),
//!     Instance::new("chair_2", "chair", Point3::new(2.0, -1.0, 0.0)),
//!     Instance::new("table_1", "dining table", Point3::new(2.0, 0.0, 0.0)),
//! ]);
//! let crd = limp_crd::parse_referent("chair::isleftof(dining_table)").unwrap();
//! let resolution = Grounder::new(&map, Frame::Map).resolve(&crd).unwrap();
//! assert_eq!(resolution.ids, ["chair_1"]);
//! ```
#![warn(missing_docs)]
#![warn(clippy::disallowed_methods, reason = "core crates are pure")]

pub mod comparators;
pub mod config;
pub mod error;
pub mod explain;
pub mod frame;
pub mod label;
pub mod map;
pub mod reference;
pub mod resolve;
pub mod shown;

pub use comparators::{Detail, FootprintTest, Measurement, NextToBasis, Placed};
pub use config::ComparatorConfig;
pub use error::Error;
pub use explain::{
    Candidate, ConstraintNode, Evaluation, Explanation, NearestEvaluation, Node, Rejection, Verdict,
};
pub use frame::Frame;
pub use label::{ClosestLabel, LabelMatch, LabelMatcher, LabelSimilarity, Phrase, SynonymTable};
pub use limp_ltl::{Comparator, Constraint, ParseError, Referent, parse_referent};
pub use map::{Instance, SemanticMap};
pub use resolve::{Grounder, Resolution};
