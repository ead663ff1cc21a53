//! The scene spec: the hand-written JSON form of a scene (docs/scene-mcap.md), as serde types.
//!
//! ```json
//! { "name": "office", "frame": "map",
//!   "bounds": {"min": [0, 0, 0], "max": [12, 10, 2.5]}, "resolution": 0.05,
//!   "robot": {"start": [1.0, 1.0, 0.0], "yaw": 0.0, "radius": 0.35, "height": 0.9},
//!   "obstacles": [{"min": [0, 0, 0], "max": [12, 0.1, 2.5]}],
//!   "objects": [
//!     {"id": "sofa_1", "label": "red sofa", "center": [3, 4, 0.4], "size": [2.0, 0.9, 0.8]},
//!     {"id": "mug_1", "label": "mug", "center": [3, 4, 0.85], "size": [0.1, 0.1, 0.12],
//!      "obstacle": false}
//!   ] }
//! ```
//!
//! Fields (metres and radians, map frame, z up):
//! - `name` (required), `frame` (default `"map"`), `description` (optional free text).
//! - `bounds.min`, `bounds.max`: the axis-aligned extent of the scene. Everything else
//!   must lie inside.
//! - `resolution`: voxel edge length, default 0.05, between 0.005 and 1.0.
//! - `robot.start`: base position `[x, y, z]`, `z` being the floor the robot stands on;
//!   `robot.yaw` (default 0): heading about z. `robot.radius` and `robot.height`: the disc
//!   footprint and the height band that blocks navigation. `robot.urdf`: a URDF file
//!   (path relative to the spec file) from whose collision geometry the radius and height
//!   are derived; a `radius` or `height` given beside it overrides the URDF's.
//! - `obstacles`: boxes `{"min", "max"}` (walls, pillars) with optional `id` and `label`.
//! - `objects`: labelled instances `{"id", "label", "center", "size"}`, full box extents,
//!   with optional `score` in `[0, 1]`, `obstacle` (default `true`: the box is
//!   voxelised) and `evidence` (the detections perception fused into the object:
//!   `[{"frame", "label", "score", "points"}]`). `size` may be omitted only for a non-obstacle (point-like) object.
//!
//! Unknown fields are errors (a misspelt `"obstacel"` must not be silently ignored).

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// Default voxel edge length, metres.
pub const DEFAULT_RESOLUTION: f64 = 0.05;

/// The whole scene spec.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneSpec {
    /// Scene name (`office`).
    pub name: String,
    /// Name of the map frame everything is given in.
    #[serde(default = "default_frame")]
    pub frame: String,
    /// Free-text description.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    /// Axis-aligned extent of the scene.
    pub bounds: BoundsSpec,
    /// Voxel edge length, metres.
    #[serde(default = "default_resolution")]
    pub resolution: f64,
    /// The robot and its start pose.
    pub robot: RobotSpec,
    /// Unlabelled obstacle boxes (walls, pillars).
    #[serde(default)]
    pub obstacles: Vec<ObstacleSpec>,
    /// Labelled object instances.
    #[serde(default)]
    pub objects: Vec<ObjectSpec>,
}

/// An axis-aligned box given by its corners.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoundsSpec {
    /// Lower corner.
    pub min: [f64; 3],
    /// Upper corner.
    pub max: [f64; 3],
}

/// The robot: start pose and footprint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotSpec {
    /// Base position; z is the floor the robot stands on.
    pub start: [f64; 3],
    /// Heading about z, radians.
    #[serde(default)]
    pub yaw: f64,
    /// Footprint disc radius, metres (required unless `urdf` is given).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
    /// Height of the band that blocks navigation, metres (required unless `urdf` is given).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub height: Option<f64>,
    /// URDF file, relative to the spec file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub urdf: Option<String>,
}

/// An unlabelled obstacle box.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleSpec {
    /// Optional id (`wall_north`), unique among ids.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub id: Option<String>,
    /// Optional label (`wall`); obstacles are never referents.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub label: Option<String>,
    /// Lower corner.
    pub min: [f64; 3],
    /// Upper corner.
    pub max: [f64; 3],
}

/// A labelled object instance.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectSpec {
    /// Unique id (`sofa_1`).
    pub id: String,
    /// Label (`red sofa`).
    pub label: String,
    /// Box centre.
    pub center: [f64; 3],
    /// Full box extents; optional for non-obstacle objects.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub size: Option<[f64; 3]>,
    /// Detection confidence in `[0, 1]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub score: Option<f64>,
    /// Whether the box is voxelised as an obstacle.
    #[serde(default = "default_true", skip_serializing_if = "is_true")]
    pub obstacle: bool,
    /// The detections perception fused into this object, one per view.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub evidence: Vec<Evidence>,
}

/// One detection behind a perceived object: which frame saw it, under which query
/// label, with which score, and how many of its 3-D points joined the object.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Evidence {
    /// The frame id (`00003`, or a bag's stamp).
    pub frame: String,
    /// The detector's query the detection answered (`whiteboard`).
    pub label: String,
    /// The detection score in `[0, 1]`.
    pub score: f64,
    /// How many back-projected points it contributed.
    pub points: usize,
}

fn default_frame() -> String {
    "map".to_owned()
}

fn default_resolution() -> f64 {
    DEFAULT_RESOLUTION
}

fn default_true() -> bool {
    true
}

#[expect(
    clippy::trivially_copy_pass_by_ref,
    reason = "serde's skip_serializing_if signature"
)]
fn is_true(b: &bool) -> bool {
    *b
}

impl SceneSpec {
    /// Parse a spec from JSON text. Errors name the field path where parsing stopped,
    /// with line and column. This checks the shape only; [`crate::Scene::from_spec`]
    /// validates the values.
    ///
    /// # Errors
    /// [`Error::SpecSyntax`].
    pub fn from_json(text: &str) -> Result<Self> {
        let text = crate::text::refuse_bom(text).map_err(|bom| Error::SpecSyntax {
            field: ".".to_owned(),
            line: 1,
            column: 1,
            message: bom.to_string(),
        })?;
        let de = &mut serde_json::Deserializer::from_str(text);
        serde_path_to_error::deserialize(de).map_err(|e| {
            let path = e.path().to_string();
            let inner = e.into_inner();
            Error::SpecSyntax {
                field: path,
                line: inner.line(),
                column: inner.column(),
                message: strip_position(&inner.to_string()),
            }
        })
    }

    /// Sets the bounds to the smallest box holding every finite point of `points`, the
    /// objects' boxes (their centres when they have no size), the obstacle boxes and the
    /// robot's disc at its start, grown by one voxel on every side: the bounds of a scene
    /// built by [`crate::Scene::from_points`] when the caller does not know them.
    pub fn fit_bounds(&mut self, points: &[[f64; 3]]) {
        let mut lo = self.robot.start;
        let mut hi = self.robot.start;
        let r = self.robot.radius.unwrap_or(0.0).max(0.0);
        if r.is_finite() {
            lo[0] -= r;
            lo[1] -= r;
            hi[0] += r;
            hi[1] += r;
        }
        let mut grow = |p: [f64; 3]| {
            if p.iter().all(|v| v.is_finite()) {
                for a in 0..3 {
                    lo[a] = lo[a].min(p[a]);
                    hi[a] = hi[a].max(p[a]);
                }
            }
        };
        points.iter().copied().for_each(&mut grow);
        for o in &self.objects {
            let half = o.size.unwrap_or([0.0; 3]).map(|v| v / 2.0);
            grow([0, 1, 2].map(|a| o.center[a] - half[a]));
            grow([0, 1, 2].map(|a| o.center[a] + half[a]));
        }
        for o in &self.obstacles {
            grow(o.min);
            grow(o.max);
        }
        let r = self.resolution;
        self.bounds = BoundsSpec {
            min: lo.map(|v| v - r),
            max: hi.map(|v| v + r),
        };
    }

    /// The spec as pretty-printed JSON.
    ///
    /// # Errors
    /// Never in practice (the types always serialize); kept as a `Result` for serde.
    pub fn to_json(&self) -> Result<String> {
        serde_json::to_string_pretty(self).map_err(|e| Error::SpecSyntax {
            field: ".".to_owned(),
            line: 0,
            column: 0,
            message: e.to_string(),
        })
    }
}

/// serde_json appends " at line L column C"; the error carries those as fields.
fn strip_position(message: &str) -> String {
    match message.rfind(" at line ") {
        Some(i) => message[..i].to_owned(),
        None => message.to_owned(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const OFFICE_EXAMPLE: &str = r#"{ "name": "office", "frame": "map",
      "bounds": {"min": [0, 0, 0], "max": [12, 10, 2.5]}, "resolution": 0.05,
      "robot": {"start": [1.0, 1.0, 0.0], "yaw": 0.0, "radius": 0.35, "height": 0.9},
      "obstacles": [{"min": [0, 0, 0], "max": [12, 0.1, 2.5]}],
      "objects": [
        {"id": "sofa_1", "label": "red sofa", "center": [3, 4, 0.4], "size": [2.0, 0.9, 0.8]},
        {"id": "mug_1", "label": "mug", "center": [3, 4, 0.85], "size": [0.1, 0.1, 0.12],
         "obstacle": false}
      ] }"#;

    #[test]
    fn parses_the_design_example() {
        let spec = SceneSpec::from_json(OFFICE_EXAMPLE).unwrap();
        assert_eq!(spec.name, "office");
        assert_eq!(spec.objects.len(), 2);
        assert!(spec.objects[0].obstacle);
        assert!(!spec.objects[1].obstacle);
        assert_eq!(spec.robot.radius, Some(0.35));
        let back = SceneSpec::from_json(&spec.to_json().unwrap()).unwrap();
        assert_eq!(back, spec);
    }

    #[test]
    fn defaults_apply() {
        let spec = SceneSpec::from_json(
            r#"{"name": "n", "bounds": {"min": [0,0,0], "max": [1,1,1]},
                "robot": {"start": [0.5, 0.5, 0], "radius": 0.1, "height": 0.5}}"#,
        )
        .unwrap();
        assert_eq!(spec.frame, "map");
        assert_eq!(spec.resolution, DEFAULT_RESOLUTION);
        assert_eq!(spec.robot.yaw, 0.0);
        assert!(spec.objects.is_empty() && spec.obstacles.is_empty());
    }

    #[test]
    fn unknown_field_names_its_path() {
        let text = OFFICE_EXAMPLE.replace("\"obstacle\": false", "\"obstacel\": false");
        let err = SceneSpec::from_json(&text).unwrap_err();
        let msg = err.to_string();
        assert!(msg.contains("objects[1]"), "{msg}");
        assert!(msg.contains("obstacel"), "{msg}");
        assert!(msg.contains("line 8"), "{msg}");
    }

    #[test]
    fn wrong_type_names_its_path() {
        let text = OFFICE_EXAMPLE.replace("[3, 4, 0.4]", "[3, \"four\", 0.4]");
        let msg = SceneSpec::from_json(&text).unwrap_err().to_string();
        assert!(msg.contains("objects[0].center"), "{msg}");
        let text = OFFICE_EXAMPLE.replace("[3, 4, 0.4]", "[3, 4]");
        let msg = SceneSpec::from_json(&text).unwrap_err().to_string();
        assert!(msg.contains("objects[0].center"), "{msg}");
    }

    #[test]
    fn missing_required_field_is_named() {
        let text = OFFICE_EXAMPLE.replace("\"label\": \"mug\",", "");
        let msg = SceneSpec::from_json(&text).unwrap_err().to_string();
        assert!(msg.contains("objects[1]") && msg.contains("label"), "{msg}");
    }

    #[test]
    fn a_byte_order_mark_is_named() {
        let text = format!("\u{feff}{OFFICE_EXAMPLE}");
        let msg = SceneSpec::from_json(&text).unwrap_err().to_string();
        assert!(msg.contains("starts with a UTF-8 byte-order mark"), "{msg}");
    }

    #[test]
    fn non_json_numbers_are_syntax_errors() {
        for bad in ["NaN", "Infinity", "1e999"] {
            let text = OFFICE_EXAMPLE.replace("\"yaw\": 0.0", &format!("\"yaw\": {bad}"));
            let err = SceneSpec::from_json(&text).unwrap_err();
            assert!(matches!(err, Error::SpecSyntax { .. }), "{bad}: {err}");
        }
    }

    #[test]
    fn never_panics_on_truncations() {
        for end in 0..OFFICE_EXAMPLE.len() {
            if OFFICE_EXAMPLE.is_char_boundary(end) {
                assert!(SceneSpec::from_json(&OFFICE_EXAMPLE[..end]).is_err());
            }
        }
    }
}
