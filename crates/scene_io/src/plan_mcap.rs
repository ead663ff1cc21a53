//! The plan MCAP (`limp plan --mcap-out`): a scene MCAP with the plan's layers added, so
//! that one file shows in Foxglove the scene, the Task Progression Semantic Map of every
//! navigation step, the path and the robot carrying the plan out at a nominal pace. It is
//! still a scene MCAP ([`crate::read_scene_mcap`] reads the scene back; `limp verify
//! --map` accepts it). Layout in `docs/scene-mcap.md`.
//!
//! | topic | schema | content |
//! | --- | --- | --- |
//! | `/tf` | `foxglove.FrameTransform` | `map` → `base_link` at the start, then at every pose of the plan's nominal motion, at its time |
//! | `/plan/events` | `foxglove.Log` | each step at the time it begins (`step k+1: pick mug_1`) |
//! | `/plan/tpsm` | `foxglove.Grid` | one message per navigation step `k` (0-based), at the time the step begins: `value` int8 (1 / 0 / −1), `goal` u8, and `red` `green` `blue` `alpha` u8 (goal cells green, other progress cells pale green, forbidden cells red, the rest clear) |
//! | `/plan/subgoal` | `foxglove.Log` | at the same log times: `step k+1: <subgoal in English>` |
//! | `/plan/path` | `foxglove.SceneUpdate` | at log time 0: one entity per navigation step, its path as a line strip and its step number (1-based) as text |
//!
//! plus an MCAP metadata record `limp.plan` whose key `json` holds the plan JSON.

use foxglove::messages::{
    self as fx, Grid, LinePrimitive, PackedElementField, SceneEntity, SceneUpdate, TextPrimitive,
    line_primitive, packed_element_field::NumericType,
};
use nalgebra::{Point3, UnitQuaternion};
use std::path::Path;

use crate::atomic::write_atomic;
use crate::error::{Error, Result};
use crate::run_mcap::{RunPose, log_poses, log_texts, nanos, stamp};
use crate::scene::Scene;
use crate::scene_mcap::{SceneWriter, color, kv, pose};

/// Topic of the per-step TPSMs.
pub const TOPIC_TPSM: &str = "/plan/tpsm";
/// Topic of the subgoal of each TPSM, in English.
pub const TOPIC_SUBGOAL: &str = "/plan/subgoal";
/// Topic of the plan's paths.
pub const TOPIC_PATH: &str = "/plan/path";
/// Topic of the plan's steps at the times they begin.
pub const TOPIC_PLAN_EVENTS: &str = "/plan/events";
/// Name of the metadata record holding the plan JSON.
pub const PLAN_METADATA_NAME: &str = "limp.plan";
/// Bytes per cell of a `/plan/tpsm` grid: value, goal, red, green, blue, alpha.
const CELL_STRIDE: usize = 6;

/// One navigation step's TPSM on the scene's navigation grid.
#[derive(Debug, Clone, PartialEq)]
pub struct TpsmLayer {
    /// 0-based index of the step in the plan.
    pub step: usize,
    /// When the step begins in the plan's nominal motion, seconds since the start.
    pub time: f64,
    /// The subgoal in English.
    pub subgoal: String,
    /// Per navigation cell (row-major, x fastest): 1 progress, 0 stay, −1 forbidden.
    pub values: Vec<i8>,
    /// Per navigation cell: whether it is in the goal region FMT* was asked to reach.
    pub goal: Vec<bool>,
}

/// One navigation step's path.
#[derive(Debug, Clone, PartialEq)]
pub struct PathLayer {
    /// 0-based index of the step in the plan.
    pub step: usize,
    /// A short description (`go near sofa_1`).
    pub label: String,
    /// The path, map frame, metres.
    pub points: Vec<[f64; 3]>,
}

/// What a plan adds to its scene in the plan MCAP.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PlanLayers {
    /// The TPSM of every navigation step.
    pub tpsms: Vec<TpsmLayer>,
    /// The path of every navigation step.
    pub paths: Vec<PathLayer>,
    /// The robot's poses over the plan's nominal motion, in time order (after the start).
    pub poses: Vec<RunPose>,
    /// The steps at the times they begin: (seconds since the start, text).
    pub events: Vec<(f64, String)>,
    /// The plan JSON, stored as the `limp.plan` metadata record.
    pub plan_json: Option<String>,
}

/// The scene and the plan's layers as MCAP bytes.
///
/// # Errors
/// [`Error::Message`] when a TPSM does not have one value per navigation cell;
/// [`Error::Mcap`] if the MCAP writer fails.
pub fn plan_to_mcap_bytes(scene: &Scene, layers: &PlanLayers) -> Result<Vec<u8>> {
    let nav = scene.nav_grid();
    let [nx, ny] = nav.dims();
    let cells = nx * ny;
    for t in &layers.tpsms {
        if t.values.len() != cells || t.goal.len() != cells {
            return Err(Error::Message {
                topic: TOPIC_TPSM.to_owned(),
                message: format!(
                    "step {}: {} values and {} goal flags for a {nx} x {ny} navigation grid",
                    t.step,
                    t.values.len(),
                    t.goal.len()
                ),
            });
        }
    }
    let mut w = SceneWriter::new(scene)?;
    log_poses(&mut w, scene, &layers.poses)?;
    log_texts(&mut w, TOPIC_PLAN_EVENTS, "limp.plan", &layers.events)?;
    let grids = w.channel::<Grid>(TOPIC_TPSM)?;
    for t in &layers.tpsms {
        let time = nanos(t.time);
        w.log(grids, time, &tpsm_grid(scene, t, time))?;
    }
    let subgoals: Vec<(f64, String)> = layers
        .tpsms
        .iter()
        .map(|t| (t.time, format!("step {}: {}", t.step + 1, t.subgoal)))
        .collect();
    log_texts(&mut w, TOPIC_SUBGOAL, "limp.plan", &subgoals)?;
    let ch = w.channel::<SceneUpdate>(TOPIC_PATH)?;
    w.log(ch, 0, &paths_update(scene, &layers.paths))?;
    if let Some(json) = &layers.plan_json {
        w.metadata(PLAN_METADATA_NAME, [("json".to_owned(), json.clone())])?;
    }
    w.finish()
}

/// Writes the plan MCAP to `path` atomically.
///
/// # Errors
/// As [`plan_to_mcap_bytes`], and [`Error::Io`].
pub fn write_plan_mcap(scene: &Scene, layers: &PlanLayers, path: &Path) -> Result<()> {
    write_atomic(path, &plan_to_mcap_bytes(scene, layers)?)
}

fn tpsm_grid(scene: &Scene, t: &TpsmLayer, time: u64) -> Grid {
    let nav = scene.nav_grid();
    let [nx, _] = nav.dims();
    let mut data = Vec::with_capacity(t.values.len() * CELL_STRIDE);
    for (&value, &goal) in t.values.iter().zip(&t.goal) {
        let rgba: [u8; 4] = match (value, goal) {
            (_, true) => [0, 200, 60, 200],
            (1, false) => [120, 220, 140, 90],
            (-1, _) => [220, 30, 30, 150],
            _ => [0, 0, 0, 0],
        };
        data.extend_from_slice(&value.to_le_bytes());
        data.push(u8::from(goal));
        data.extend_from_slice(&rgba);
    }
    let field = |name: &str, offset: u32, numeric: NumericType| PackedElementField {
        name: name.to_owned(),
        offset,
        r#type: numeric as i32,
    };
    let o = nav.origin();
    #[allow(clippy::cast_possible_truncation, reason = "grid sizes fit u32")]
    Grid {
        timestamp: stamp(time),
        frame_id: scene.frame().to_owned(),
        pose: Some(pose(
            &Point3::new(o.x, o.y, scene.robot().start.z + 0.01),
            &UnitQuaternion::identity(),
        )),
        column_count: nx as u32,
        cell_size: Some(fx::Vector2 {
            x: nav.resolution(),
            y: nav.resolution(),
        }),
        row_stride: (nx * CELL_STRIDE) as u32,
        cell_stride: CELL_STRIDE as u32,
        fields: vec![
            field("value", 0, NumericType::Int8),
            field("goal", 1, NumericType::Uint8),
            field("red", 2, NumericType::Uint8),
            field("green", 3, NumericType::Uint8),
            field("blue", 4, NumericType::Uint8),
            field("alpha", 5, NumericType::Uint8),
        ],
        data: data.into(),
    }
}

fn paths_update(scene: &Scene, paths: &[PathLayer]) -> SceneUpdate {
    let frame = scene.frame();
    let entities = paths
        .iter()
        .map(|p| {
            let points: Vec<fx::Point3> = p
                .points
                .iter()
                .map(|q| fx::Point3 {
                    x: q[0],
                    y: q[1],
                    z: q[2] + 0.05,
                })
                .collect();
            let end = p.points.last().copied().unwrap_or([0.0; 3]);
            let number = p.step + 1;
            SceneEntity {
                timestamp: stamp(0),
                frame_id: frame.to_owned(),
                id: format!("step_{number}"),
                metadata: vec![
                    kv("kind", "path"),
                    kv("step", number.to_string()),
                    kv("label", p.label.clone()),
                ],
                lines: vec![LinePrimitive {
                    r#type: line_primitive::Type::LineStrip as i32,
                    pose: Some(pose(&Point3::origin(), &UnitQuaternion::identity())),
                    thickness: 0.05,
                    scale_invariant: false,
                    points,
                    color: color(0.1, 0.3, 0.9, 1.0),
                    colors: vec![],
                    indices: vec![],
                }],
                texts: vec![TextPrimitive {
                    pose: Some(pose(
                        &Point3::new(end[0], end[1], end[2] + 0.3),
                        &UnitQuaternion::identity(),
                    )),
                    billboard: true,
                    font_size: 16.0,
                    scale_invariant: true,
                    color: color(0.1, 0.3, 0.9, 1.0),
                    text: format!("{number}. {}", p.label),
                }],
                ..Default::default()
            }
        })
        .collect();
    SceneUpdate {
        deletions: vec![],
        entities,
    }
}
