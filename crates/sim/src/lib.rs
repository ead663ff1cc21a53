//! # limp-sim: a physics simulator of the robot carrying out a plan
//!
//! [`Sim`] builds a rapier3d world from a [`limp_scene_io::Scene`] (static boxes for the
//! obstacles, a rigid body per object, the base as a kinematic cylinder) and implements
//! [`limp_execute::Executor`], so the runtime monitor drives it like a real robot: a
//! pure-pursuit controller follows each path under speed and acceleration limits, the
//! base stops and reports [`Progress::Blocked`] instead of entering an obstacle, `pick`
//! attaches an object within reach, `release` sets it above the place and lets physics
//! settle it. Perturbation [`Events`] (`docs/sim-events.md`) move objects, add obstacles,
//! make grasps fail and make localisation noisy. [`Sim::trace`] is the executed trace.
//!
//! - [`config`]: [`SimConfig`], the limits and tolerances.
//! - [`events`]: the events file (`limp-sim-events/1`) and its validation.
//! - [`trace`]: the executed trace (`limp-trace/1`).
//! - [`error`]: the crate's [`Error`].
//!
//! ```
//! use limp_sim::{Events, Executor, Progress, Sim, SimConfig};
//! use limp_scene_io::Scene;
//! use nalgebra::Point2;
//!
//! let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures/scenes/home.json");
//! let scene = Scene::from_spec_file(std::path::Path::new(path))?;
//! let mut sim = Sim::new(&scene, SimConfig::default(), Events::none())?;
//! let start = sim.pose().position();
//! sim.start_path(&[start, Point2::new(start.x + 1.0, start.y)])?;
//! let mut progress = Progress::Moving;
//! while progress == Progress::Moving && sim.time() < 30.0 {
//!     progress = sim.tick()?;
//! }
//! assert_eq!(progress, Progress::Arrived);
//! assert!((sim.pose().x - (start.x + 1.0)).abs() <= sim.config().arrive_tolerance);
//! assert!(sim.trace().poses.len() > 20);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![warn(missing_docs)]

pub mod config;
mod controller;
pub mod error;
pub mod events;
mod sim;
pub mod trace;
mod world;

pub use config::SimConfig;
pub use error::{Error, Result};
pub use events::{Action, EVENTS_FORMAT, Event, Events, Trigger};
pub use limp_execute::{Executor, Fault, Observation, Pose2, Progress, Sighting, SkillResult};
pub use sim::Sim;
pub use trace::{EventRecord, SkillKind, SkillRecord, TRACE_FORMAT, Trace, TracePose};
