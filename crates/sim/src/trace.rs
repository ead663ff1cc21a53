//! The executed trace (`limp-trace/1`): the true base pose at every tick, the skills
//! with their outcomes, and the events that fired. `limp execute --trace` writes it as
//! `trace.json`.

use std::path::Path;

use limp_execute::Pose2;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// The `format` value of a trace.
pub const TRACE_FORMAT: &str = "limp-trace/1";

/// Everything the simulated robot did.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Trace {
    /// Always [`TRACE_FORMAT`].
    pub format: String,
    /// The scene's name.
    pub scene: String,
    /// The control period, seconds.
    pub dt: f64,
    /// The sim's seed.
    pub seed: u64,
    /// The true pose at the start (time 0) and after every tick.
    pub poses: Vec<TracePose>,
    /// Every pick and release, in order.
    pub skills: Vec<SkillRecord>,
    /// Every event that fired, in order.
    pub events: Vec<EventRecord>,
}

/// The true base pose at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TracePose {
    /// Seconds since the start.
    pub time: f64,
    /// The true pose (never noisy).
    pub pose: Pose2,
}

/// Which skill.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SkillKind {
    /// A grasp.
    Pick,
    /// A put-down.
    Release,
}

/// One skill attempt.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SkillRecord {
    /// When it finished, seconds.
    pub time: f64,
    /// Pick or release.
    pub skill: SkillKind,
    /// The object picked or released.
    pub object: String,
    /// Where it was released (releases only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub place: Option<String>,
    /// Whether it succeeded.
    pub done: bool,
    /// Why it failed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
}

/// One fired event.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EventRecord {
    /// When it fired, seconds.
    pub time: f64,
    /// Its index in the events file.
    pub index: usize,
    /// Its action (`move_object`, …).
    pub action: String,
}

impl Trace {
    /// The trace as pretty JSON.
    ///
    /// # Errors
    /// [`Error::Trace`] if serialisation fails (it does not for finite values).
    pub fn to_json(&self) -> Result<String> {
        serde_json::to_string_pretty(self).map_err(|e| Error::Trace(e.to_string()))
    }

    /// Writes the trace as JSON to `path`, atomically.
    ///
    /// # Errors
    /// [`Error::Trace`] when serialising or writing fails.
    pub fn write(&self, path: &Path) -> Result<()> {
        let json = self.to_json()?;
        limp_scene_io::write_atomic(path, json.as_bytes())
            .map_err(|e| Error::Trace(format!("{}: {e}", path.display())))
    }
}
