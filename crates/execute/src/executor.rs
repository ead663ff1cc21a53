//! What limp needs of a robot to carry out a plan: follow a path one control tick at a
//! time, say where it will be after the next tick, pick, release, and report what it
//! observes. The simulator (`limp-sim`), the Python executors (`limp_py.SimExecutor`,
//! `limp_py.spot.SpotExecutor`) and test doubles implement [`Executor`]; the runtime
//! monitor ([`crate::execute`]) drives any of them the same way.
//!
//! All positions are in the scene's map frame, metres; times are seconds since the
//! executor started.

use limp_scene_io::Aabb;
use nalgebra::{Point2, Point3};

/// The robot base's planar pose.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Pose2 {
    /// Position, x.
    pub x: f64,
    /// Position, y.
    pub y: f64,
    /// Heading about z, radians.
    pub yaw: f64,
}

impl Pose2 {
    /// The position.
    #[must_use]
    pub fn position(&self) -> Point2<f64> {
        Point2::new(self.x, self.y)
    }
}

/// An object where the robot sees it.
#[derive(Debug, Clone, PartialEq)]
pub struct Sighting {
    /// The scene object's id.
    pub id: String,
    /// Its box centre.
    pub center: Point3<f64>,
}

/// What the robot observes at one instant.
#[derive(Debug, Clone, PartialEq)]
pub struct Observation {
    /// Seconds since the executor started.
    pub time: f64,
    /// The localised base pose (noisy where localisation is).
    pub pose: Pose2,
    /// The object in the gripper, if any.
    pub held: Option<String>,
    /// Objects seen now (those in sensing range; the others are not reported).
    pub objects: Vec<Sighting>,
    /// Obstacles seen now that the scene does not have (a closed door, a box in a
    /// corridor).
    pub obstacles: Vec<Aabb>,
}

/// How following the current path goes after a tick.
#[derive(Debug, Clone, PartialEq)]
pub enum Progress {
    /// Still on the way.
    Moving,
    /// At the path's end (within the executor's tolerance), stopped.
    Arrived,
    /// The way ahead is blocked; the robot stopped.
    Blocked(String),
}

/// How a skill went.
#[derive(Debug, Clone, PartialEq)]
pub enum SkillResult {
    /// Done: the object is held (pick) or rests at the place (release).
    Done,
    /// Not done; the robot may try again or replan.
    Failed(String),
}

/// A fault the robot cannot go on after (an e-stop, a lost lease, a refused command, a
/// dropped connection).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct Fault(pub String);

/// A robot that carries out plans, driven tick by tick by the runtime monitor.
pub trait Executor {
    /// What the robot observes now.
    fn observe(&mut self) -> Result<Observation, Fault>;

    /// Starts following `path` (map-frame points, the current position first) from the
    /// current pose; replaces any path being followed.
    fn start_path(&mut self, path: &[Point2<f64>]) -> Result<(), Fault>;

    /// Where the base will be after the next tick if nothing intervenes (`None` when not
    /// following a path). The monitor checks it before letting the tick happen.
    fn next_pose(&mut self) -> Result<Option<Pose2>, Fault>;

    /// Advances one control tick along the current path.
    fn tick(&mut self) -> Result<Progress, Fault>;

    /// Stops the base where it is and drops the current path.
    fn stop(&mut self) -> Result<(), Fault>;

    /// Grasps the object `object` (a scene id), which must be within reach.
    fn pick(&mut self, object: &str) -> Result<SkillResult, Fault>;

    /// Puts the held object `object` on or in `place` (scene ids), within reach.
    fn release(&mut self, object: &str, place: &str) -> Result<SkillResult, Fault>;
}
