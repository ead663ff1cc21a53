//! The run MCAP (`limp execute --mcap-out`): a scene MCAP with what happened while a plan
//! was carried out, so that Foxglove replays the run. It is still a scene MCAP
//! ([`crate::read_scene_mcap`] reads the scene back). Layout in `docs/scene-mcap.md`.
//!
//! | topic | schema | content |
//! | --- | --- | --- |
//! | `/tf` | `foxglove.FrameTransform` | `map` → `base_link` at every pose of the run, at its time |
//! | `/run/objects` | `foxglove.SceneUpdate` | every object, at the start and whenever one moves |
//! | `/run/log` | `foxglove.Log` | the run's events in words (steps, skills, observations, replans) |
//!
//! plus an MCAP metadata record `limp.run` whose key `trace` holds the executed trace.

use foxglove::messages::{self as fx, FrameTransform, Log, SceneUpdate};
use nalgebra::{Point3, UnitQuaternion, Vector3};
use std::path::Path;

use crate::atomic::write_atomic;
use crate::error::Result;
use crate::scene::Scene;
use crate::scene_mcap::{ROBOT_FRAME, SceneWriter, objects_update_at, quat};

/// Topic of the objects over the run.
pub const TOPIC_RUN_OBJECTS: &str = "/run/objects";
/// Topic of the run's events.
pub const TOPIC_RUN_LOG: &str = "/run/log";
/// Name of the metadata record holding the executed trace.
pub const RUN_METADATA_NAME: &str = "limp.run";

/// The base pose at one instant of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunPose {
    /// Seconds since the start.
    pub time: f64,
    /// Position, map frame.
    pub x: f64,
    /// Position, map frame.
    pub y: f64,
    /// Heading, radians.
    pub yaw: f64,
}

/// Where the objects are from one instant on.
#[derive(Debug, Clone, PartialEq)]
pub struct ObjectSnapshot {
    /// Seconds since the start.
    pub time: f64,
    /// Object id and box centre, for the objects that are not where the scene has them.
    pub centers: Vec<(String, Point3<f64>)>,
}

/// What a run adds to its scene in the run MCAP.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RunLayers {
    /// The base poses, in time order.
    pub poses: Vec<RunPose>,
    /// Object positions whenever they change, in time order.
    pub objects: Vec<ObjectSnapshot>,
    /// The run's events in words: (seconds since the start, text).
    pub log: Vec<(f64, String)>,
    /// The executed trace JSON, stored as the `limp.run` metadata record.
    pub trace_json: Option<String>,
}

/// Nanoseconds for `seconds` (negative and non-finite times are 0).
pub(crate) fn nanos(seconds: f64) -> u64 {
    if seconds.is_finite() && seconds > 0.0 {
        #[allow(
            clippy::cast_possible_truncation,
            clippy::cast_sign_loss,
            reason = "positive, bounded"
        )]
        let n = (seconds.min(4.0e9) * 1e9) as u64;
        n
    } else {
        0
    }
}

/// The message timestamp of `n` nanoseconds since the start.
pub(crate) fn stamp(n: u64) -> Option<fx::Timestamp> {
    #[allow(
        clippy::cast_possible_truncation,
        reason = "run times are far below 2^32 s"
    )]
    Some(fx::Timestamp::new(
        (n / 1_000_000_000) as u32,
        (n % 1_000_000_000) as u32,
    ))
}

/// Writes `poses` on the `/tf` channel as `frame` → `base_link` transforms at their
/// times (on the floor the robot starts on): how the run and plan MCAPs move the robot.
pub(crate) fn log_poses(w: &mut SceneWriter<'_>, scene: &Scene, poses: &[RunPose]) -> Result<()> {
    let tf = w.tf;
    let z = scene.robot().start.z;
    for p in poses {
        let n = nanos(p.time);
        let rotation = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), p.yaw);
        w.log(
            tf,
            n,
            &FrameTransform {
                timestamp: stamp(n),
                parent_frame_id: scene.frame().to_owned(),
                child_frame_id: ROBOT_FRAME.to_owned(),
                translation: Some(fx::Vector3 { x: p.x, y: p.y, z }),
                rotation: Some(quat(&rotation)),
            },
        )?;
    }
    Ok(())
}

/// Writes `entries` (seconds since the start, text) as `foxglove.Log` messages named
/// `name` on a new channel `topic`.
pub(crate) fn log_texts(
    w: &mut SceneWriter<'_>,
    topic: &str,
    name: &str,
    entries: &[(f64, String)],
) -> Result<()> {
    let ch = w.channel::<Log>(topic)?;
    for (time, text) in entries {
        let n = nanos(*time);
        w.log(
            ch,
            n,
            &Log {
                timestamp: stamp(n),
                level: fx::log::Level::Info as i32,
                message: text.clone(),
                name: name.to_owned(),
                file: String::new(),
                line: 0,
            },
        )?;
    }
    Ok(())
}

/// The scene and the run's layers as MCAP bytes.
///
/// # Errors
/// [`crate::Error::Mcap`] if the MCAP writer fails.
pub fn run_to_mcap_bytes(scene: &Scene, layers: &RunLayers) -> Result<Vec<u8>> {
    let mut w = SceneWriter::new(scene)?;
    log_poses(&mut w, scene, &layers.poses)?;
    let objects = w.channel::<SceneUpdate>(TOPIC_RUN_OBJECTS)?;
    w.log(objects, 0, &objects_update_at(scene, 0, |o| o.center))?;
    for snapshot in &layers.objects {
        let n = nanos(snapshot.time);
        let update = objects_update_at(scene, n, |o| {
            snapshot
                .centers
                .iter()
                .find(|(id, _)| *id == o.id)
                .map_or(o.center, |(_, c)| *c)
        });
        w.log(objects, n, &update)?;
    }
    log_texts(&mut w, TOPIC_RUN_LOG, "limp.run", &layers.log)?;
    if let Some(json) = &layers.trace_json {
        w.metadata(RUN_METADATA_NAME, [("trace".to_owned(), json.clone())])?;
    }
    w.finish()
}

/// Writes the run MCAP to `path` atomically.
///
/// # Errors
/// As [`run_to_mcap_bytes`], and [`crate::Error::Io`].
pub fn write_run_mcap(scene: &Scene, layers: &RunLayers, path: &Path) -> Result<()> {
    write_atomic(path, &run_to_mcap_bytes(scene, layers)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn times_become_nanoseconds_and_bad_times_zero() {
        assert_eq!(nanos(1.5), 1_500_000_000);
        assert_eq!(nanos(-1.0), 0);
        assert_eq!(nanos(f64::NAN), 0);
    }
}
