//! The scene MCAP: a [`Scene`](crate::Scene) as an MCAP file with Foxglove's well-known
//! protobuf schemas, so that it opens in Foxglove as is. The layout is documented in
//! `docs/scene-mcap.md`.
//!
//! | topic | schema | content |
//! | --- | --- | --- |
//! | `/map/points` | `foxglove.PointCloud` | occupied voxel centres, `x y z` float32 |
//! | `/map/objects` | `foxglove.SceneUpdate` | one entity per object: cube, label text, metadata |
//! | `/map/obstacles` | `foxglove.SceneUpdate` | one entity per obstacle box (optional) |
//! | `/map/nav` | `foxglove.Grid` | navigation view: `occupied` u8, `clearance` f32 (optional) |
//! | `/robot/start` | `foxglove.PoseInFrame` | robot start pose |
//! | `/tf` | `foxglove.FrameTransform` | `map` → `base_link` at the start (optional) |
//!
//! plus an MCAP metadata record `limp.scene` with the header values (exact decimal text).
//!
//! The module has three parts:
//! - `write`: [`scene_to_mcap_bytes`] and [`write_scene_mcap`], and the in-memory writer
//!   that [`crate::plan_mcap`] extends with the plan's layers;
//! - `records`: one defensive pass over an MCAP file's records (schemas, channels,
//!   messages, metadata), knowing nothing of scenes;
//! - `read`: [`read_scene_mcap`] and [`scene_from_mcap_bytes`], which check the topics and
//!   decode and validate the messages into a scene.
//!
//! The reader never trusts the file: it reads at most [`MAX_FILE_BYTES`], feeds the
//! sans-IO MCAP reader no more than the file holds, caps any decompressed record at
//! [`record_limit`], parses the few records it needs itself with bounds-checked lengths,
//! and validates every value before building the scene.

mod read;
mod records;
mod write;

pub use read::{read_scene_mcap, scene_from_mcap_bytes};
pub(crate) use write::{SceneWriter, color, kv, objects_update_at, pose, quat};
pub use write::{scene_to_mcap_bytes, write_scene_mcap};

/// Topic of the voxel point cloud.
pub const TOPIC_POINTS: &str = "/map/points";
/// Topic of the labelled objects.
pub const TOPIC_OBJECTS: &str = "/map/objects";
/// Topic of the obstacle boxes.
pub const TOPIC_OBSTACLES: &str = "/map/obstacles";
/// Topic of the navigation grid.
pub const TOPIC_NAV: &str = "/map/nav";
/// Topic of the robot start pose.
pub const TOPIC_ROBOT_START: &str = "/robot/start";
/// Topic of the start transform.
pub const TOPIC_TF: &str = "/tf";
/// Name of the metadata record with the scene header.
pub const METADATA_NAME: &str = "limp.scene";
/// Value of the metadata key `format`.
pub const FORMAT: &str = "limp-scene/1";
/// Child frame of the start transform.
pub const ROBOT_FRAME: &str = "base_link";
/// Largest scene MCAP read, bytes.
pub const MAX_FILE_BYTES: u64 = 2 << 30;

/// Topics a scene must have, with their schemas.
const REQUIRED: [(&str, &str); 3] = [
    (TOPIC_POINTS, "foxglove.PointCloud"),
    (TOPIC_OBJECTS, "foxglove.SceneUpdate"),
    (TOPIC_ROBOT_START, "foxglove.PoseInFrame"),
];
/// Topics a scene may have, with their schemas.
const OPTIONAL: [(&str, &str); 3] = [
    (TOPIC_OBSTACLES, "foxglove.SceneUpdate"),
    (TOPIC_NAV, "foxglove.Grid"),
    (TOPIC_TF, "foxglove.FrameTransform"),
];

/// Largest decompressed record accepted for a file of `file_len` bytes: 1024 times the
/// file (a generous compression ratio) plus 1 MiB, and never more than 512 MiB.
pub fn record_limit(file_len: usize) -> usize {
    file_len
        .saturating_mul(1024)
        .saturating_add(1 << 20)
        .min(512 << 20)
}
