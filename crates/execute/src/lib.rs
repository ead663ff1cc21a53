//! # limp-execute: carrying out a verified plan
//!
//! - [`executor`]: the interface a robot offers (follow a path tick by tick, pick,
//!   release, observe).
#![warn(missing_docs)]

pub mod executor;

pub use executor::{Executor, Fault, Observation, Pose2, Progress, Sighting, SkillResult};
