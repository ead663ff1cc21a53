//! # limp-bench: FMT* benchmark problems and harness
//!
//! 1. [`Problem::from_json`] reads a `fmt-bench-problem/1` file's text (see
//!    `shared/bench/README.md`).
//! 2. [`checkers`] build the problem's exact validity rule ("disc_vs_boxes" or
//!    "voxel_edt").
//! 3. [`harness::run`] runs FMT* with [`RunOptions`] and returns a [`RunReport`]
//!    (outcome, cost, times, counters), which `limp fmt --json` prints.
//!
//! The OMPL side of the comparison is `bench/ompl/` at the repository root.

#![allow(
    clippy::needless_range_loop,
    reason = "coordinate loops index several arrays at once"
)]

pub mod checkers;
pub mod error;
pub mod harness;
pub mod problem;

pub use error::{Error, Result};
pub use harness::{RunOptions, RunReport, run};
pub use problem::{BoxSpec, Collision, GoalSpec, Problem, Reference};
