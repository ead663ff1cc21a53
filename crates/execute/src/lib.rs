//! # limp-execute: carrying out a verified plan
//!
//! A verified plan is half of following an instruction; the robot must carry it out while
//! the world differs from the map.
//!
//! - [`executor`]: the interface a robot offers (follow a path tick by tick, pick,
//!   release, observe), implemented by the simulator (`limp-sim`), the Python executors
//!   and the Spot driver.
//! - [`monitor`]: the runtime monitor that drives an executor, reads the task automaton
//!   on what the robot observes, stops before a tick that would violate the task, and
//!   replans from the automaton state the robot is really in.
#![warn(missing_docs)]

pub mod executor;
pub mod monitor;

pub use executor::{Executor, Fault, Observation, Pose2, Progress, Sighting, SkillResult};
pub use monitor::{
    Error, Event, ExecuteOptions, ExecutedTrace, Execution, Outcome, SkillEvent, TimedPose, execute,
};
