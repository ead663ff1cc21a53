//! # limp-fmt-star: the Fast Marching Tree planner
//!
//! FMT* (Janson, Schmerling, Clark & Pavone, IJRR 2015) over a [`StateSpace`] and a
//! [`ValidityChecker`], generic in the dimension `D`, with goal *regions* (balls, unions
//! of balls, sets of grid cells as TPSMs produce). limp plans every navigation subgoal
//! with it.
//!
//! 1. Describe the space ([`EuclideanSpace`]), the validity rules (your
//!    [`ValidityChecker`], e.g. [`DiscreteMotionChecker`]) and the goal ([`GoalRegion`]).
//! 2. Configure [`FmtStarConfig`] (samples, seed, k-nearest or radius, caching, heuristic)
//!    and build [`FmtStar::new`].
//! 3. [`FmtStar::solve`] returns a [`Plan`]: a [`PlanOutcome`] (exact path + cost, no
//!    solution, timeout, invalid start/goal) plus [`PlanStats`].
//! 4. Optionally [`shortcut`] the path, and [`smooth`] it (a convex program solved with
//!    clarabel that keeps the path in free space, checked, with fallback), or let
//!    [`FmtStar::post_process`] do both as [`FmtStarConfig::smoothing`] says.
//!
//! ```
//! use limp_fmt_star::{DiscreteMotionChecker, EuclideanSpace, FmtStar, FmtStarConfig, GoalBall, Termination};
//! // A unit square with a wall x ∈ [0.45, 0.55], y < 0.8.
//! let checker = DiscreteMotionChecker {
//!     is_valid: |p: &[f64]| !((0.45..=0.55).contains(&p[0]) && p[1] < 0.8),
//!     resolution: 0.005,
//! };
//! let space = EuclideanSpace::new([0.0, 0.0], [1.0, 1.0]);
//! let config = FmtStarConfig { num_samples: 2000, seed: 7, ..FmtStarConfig::default() };
//! let planner = FmtStar::new(config, space, checker).unwrap();
//! let goal = GoalBall { center: [0.9, 0.1], radius: 0.02 };
//! let plan = planner.solve(&[0.1, 0.1], &goal, &Termination::never());
//! let cost = plan.outcome.cost().unwrap();
//! // Around the wall's end: at least 2 * |(0.1,0.1)-(0.5,0.8)| - 0.02.
//! assert!(cost > 1.59 && cost < 1.75, "{cost}");
//! ```
#![warn(missing_docs)]
#![warn(clippy::disallowed_methods, reason = "core crates are pure")]

pub mod error;
pub mod fmt_star;
pub mod goal;
pub(crate) mod neighbors;
pub mod outcome;
pub mod postprocess;
pub mod smooth;
pub mod space;
pub mod termination;
pub mod validity;

pub use error::{Error, Result};
pub use fmt_star::{FmtStar, FmtStarConfig, connection_radius, nearest_k, unit_ball_volume};
pub use goal::{GoalBall, GoalBalls, GoalCells, GoalRegion};
pub use outcome::{Plan, PlanOutcome, PlanStats};
pub use postprocess::{path_length, shortcut};
pub use smooth::{Smoothed, SmoothingConfig, smooth};
pub use space::{EuclideanSpace, StateSpace, euclidean, squared_euclidean};
pub use termination::Termination;
pub use validity::{DiscreteMotionChecker, SamplingCells, ValidityChecker, check_motion_discrete};
