//! # limp-scene-io: scene files
//!
//! The edge where scenes come in and go out:
//! 1. [`spec`]: the hand-written JSON scene spec (`docs/scene-mcap.md`) as serde types.
//! 2. [`scene`]: the validated [`Scene`] with its derived maps: the referent semantic map
//!    (`limp_crd::SemanticMap`), the voxel map and the navigation grid (`limp_tpsm`).
//! 3. [`urdf`]: a robot's footprint from its URDF collision geometry.
//! 4. [`scene_mcap`]: the scene MCAP (Foxglove schemas; layout in `docs/scene-mcap.md`),
//!    written atomically and read defensively.
//! 5. [`plan_mcap`]: the plan MCAP (`limp plan --mcap-out`): the scene plus each
//!    navigation step's TPSM and path and the robot moving along it, for Foxglove.
//! 6. [`run_mcap`]: the run MCAP (`limp execute --mcap-out`): the scene plus the robot's
//!    poses over time, the objects as they move and the run's events, for Foxglove.
//! 7. [`atomic`]: [`write_atomic`], how every file limp writes replaces the old one.
//!
//! ```
//! use limp_scene_io::{Scene, SceneSpec};
//! let spec = SceneSpec::from_json(r#"{"name": "demo",
//!     "bounds": {"min": [0, 0, 0], "max": [4, 3, 2]},
//!     "robot": {"start": [1, 1, 0], "radius": 0.3, "height": 0.9},
//!     "objects": [{"id": "mug_1", "label": "mug", "center": [3, 2, 0.05], "size": [0.1, 0.1, 0.1]}]}"#)?;
//! let scene = Scene::from_spec(&spec, None)?;
//! assert_eq!(scene.semantic_map().get("mug_1").map(|i| i.label.as_str()), Some("mug"));
//! # Ok::<(), limp_scene_io::Error>(())
//! ```

pub mod atomic;
pub mod error;
pub mod plan_mcap;
pub mod run_mcap;
pub mod scene;
pub mod scene_mcap;
pub mod spec;
pub mod text;
pub mod urdf;

pub use atomic::write_atomic;
pub use error::{Error, FieldError, FieldErrors, Result};
pub use plan_mcap::{PathLayer, PlanLayers, TpsmLayer, write_plan_mcap};
pub use run_mcap::{ObjectSnapshot, RunLayers, RunPose, write_run_mcap};
pub use scene::{Aabb, Obstacle, Robot, Scene, SceneChanges, SceneObject};
pub use scene_mcap::{
    read_scene_mcap, scene_from_mcap_bytes, scene_to_mcap_bytes, write_scene_mcap,
};
pub use spec::{Evidence, SceneSpec};
pub use urdf::Footprint;
