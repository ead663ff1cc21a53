//! Reading the scene MCAP: the record pass, then the topic and schema checks, the
//! decoding of every message and the validation of the scene built from them.

use std::collections::{BTreeMap, HashMap};
use std::path::Path;

use foxglove::Decode;
use foxglove::messages::{
    self as fx, PointCloud, PoseInFrame, SceneEntity, SceneUpdate,
    packed_element_field::NumericType,
};
use limp_tpsm::VoxelMap;
use nalgebra::{Point3, UnitQuaternion, Vector3};

use super::records::{Records, collect_records};
use super::{
    FORMAT, MAX_FILE_BYTES, METADATA_NAME, OPTIONAL, REQUIRED, TOPIC_OBJECTS, TOPIC_OBSTACLES,
    TOPIC_POINTS, TOPIC_ROBOT_START,
};
use crate::error::{Error, FieldError, Result};
use crate::scene::{Aabb, Draft, DraftFields, Geometry, Obstacle, Robot, Scene, SceneObject};
use crate::urdf::Footprint;

/// Read and validate a scene MCAP file.
///
/// # Errors
/// [`Error::Io`]; [`Error::Mcap`] for a corrupt or truncated file; [`Error::NotAScene`]
/// for a valid MCAP without the scene's topics or with wrong schemas; [`Error::Message`]
/// for undecodable or invalid messages; [`Error::Invalid`] for invalid scene values.
pub fn read_scene_mcap(path: &Path) -> Result<Scene> {
    let meta = std::fs::metadata(path).map_err(|e| Error::io(path, e))?;
    if meta.len() > MAX_FILE_BYTES {
        return Err(Error::Mcap {
            message: format!(
                "file of {} bytes exceeds the limit of {MAX_FILE_BYTES}",
                meta.len()
            ),
        });
    }
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    scene_from_mcap_bytes(&bytes)
}

/// Parse and validate scene-MCAP bytes (see [`read_scene_mcap`]).
///
/// # Errors
/// As [`read_scene_mcap`].
pub fn scene_from_mcap_bytes(bytes: &[u8]) -> Result<Scene> {
    let collected = collect_records(bytes, &is_scene_topic, METADATA_NAME)?;
    decode_scene(collected, bytes.len())
}

fn is_scene_topic(topic: &str) -> bool {
    REQUIRED.iter().chain(&OPTIONAL).any(|(t, _)| *t == topic)
}

fn decode_scene(c: Records, file_len: usize) -> Result<Scene> {
    // Topics and schemas first: a valid MCAP that is not a scene gets one clear message.
    let missing: Vec<String> = REQUIRED
        .iter()
        .filter(|(t, _)| !c.topics.contains_key(*t))
        .map(|(t, s)| format!("{t} ({s})"))
        .collect();
    if !missing.is_empty() {
        let has: Vec<&str> = c.topics.keys().map(String::as_str).take(8).collect();
        return Err(Error::NotAScene {
            reason: format!(
                "missing topic{} {}; the file has {}",
                if missing.len() > 1 { "s" } else { "" },
                missing.join(", "),
                if has.is_empty() {
                    "no topics".to_owned()
                } else {
                    format!("topics {}", has.join(", "))
                }
            ),
        });
    }
    for (topic, schema) in REQUIRED.iter().chain(&OPTIONAL) {
        let Some(t) = c.topics.get(*topic) else {
            continue;
        };
        if t.schema_name != *schema
            || t.schema_encoding != "protobuf"
            || t.message_encoding != "protobuf"
        {
            return Err(Error::NotAScene {
                reason: format!(
                    "topic {topic} has schema `{}` (schema encoding `{}`, message encoding `{}`), expected `{schema}` (protobuf)",
                    t.schema_name, t.schema_encoding, t.message_encoding
                ),
            });
        }
        if REQUIRED.iter().any(|(r, _)| r == topic) && t.messages.is_empty() {
            return Err(Error::NotAScene {
                reason: format!("topic {topic} has no messages"),
            });
        }
    }
    let Some(meta) = &c.metadata else {
        return Err(Error::NotAScene {
            reason: format!("missing metadata record `{METADATA_NAME}`"),
        });
    };
    let header = Header::parse(meta)?;

    let msgs = |topic: &str| {
        c.topics
            .get(topic)
            .map(|t| t.messages.as_slice())
            .unwrap_or(&[])
    };
    let objects = decode_objects(msgs(TOPIC_OBJECTS))?;
    let obstacles = decode_obstacles(msgs(TOPIC_OBSTACLES))?;
    check_start(msgs(TOPIC_ROBOT_START), &header)?;

    let clouds = msgs(TOPIC_POINTS)
        .iter()
        .map(|m| decode::<PointCloud>(TOPIC_POINTS, m))
        .collect::<Result<Vec<_>>>()?;
    let frame = header.frame.clone();
    let fill = |voxels: &mut VoxelMap| -> Result<()> {
        for (i, cloud) in clouds.iter().enumerate() {
            insert_cloud(voxels, cloud, i, &frame)?;
        }
        Ok(())
    };
    // The voxel bitmap may be at most 64 times the file's size (or 2 MiB): a tiny hostile
    // file cannot make the reader allocate a huge grid.
    let max_cells = file_len.saturating_mul(64 * 8).max(1 << 24);
    let draft = Draft {
        name: header.name,
        frame: header.frame,
        description: header.description,
        bounds: header.bounds,
        resolution: header.resolution,
        robot: header.robot,
        fields: DraftFields {
            header: format!("metadata {METADATA_NAME}: "),
            robot: format!("metadata {METADATA_NAME}: robot"),
            obstacles: obstacles.iter().map(|(f, _)| f.clone()).collect(),
            objects: objects.iter().map(|(f, _)| f.clone()).collect(),
        },
        obstacles: obstacles.into_iter().map(|(_, o)| o).collect(),
        objects: objects.into_iter().map(|(_, o)| o).collect(),
    };
    Scene::validate(
        draft,
        Geometry::Fill {
            max_cells,
            fill: &fill,
        },
        false,
    )
}

fn decode<T: Decode + Default>(topic: &str, data: &[u8]) -> Result<T> {
    T::decode(data).map_err(|e| Error::Message {
        topic: topic.to_owned(),
        message: format!("cannot decode the protobuf message: {e}"),
    })
}

fn msg_error(topic: &str, message: impl Into<String>) -> Error {
    Error::Message {
        topic: topic.to_owned(),
        message: message.into(),
    }
}

fn meta_error(key: &str, message: impl Into<String>) -> Error {
    Error::invalid(vec![FieldError::new(
        format!("metadata {METADATA_NAME}: {key}"),
        message,
    )])
}

/// The header values of the `limp.scene` metadata record.
struct Header {
    name: String,
    frame: String,
    description: Option<String>,
    bounds: Aabb,
    resolution: f64,
    robot: Robot,
}

impl Header {
    fn parse(m: &BTreeMap<String, String>) -> Result<Self> {
        let get = |k: &str| m.get(k).ok_or_else(|| meta_error(k, "missing"));
        let num = |k: &str| -> Result<f64> {
            let s = get(k)?;
            s.trim()
                .parse::<f64>()
                .map_err(|_| meta_error(k, format!("`{s}` is not a number")))
        };
        let nums = |k: &str, n: usize| -> Result<Vec<f64>> {
            let s = get(k)?;
            let v: std::result::Result<Vec<f64>, _> =
                s.split_whitespace().map(str::parse::<f64>).collect();
            match v {
                Ok(v) if v.len() == n => Ok(v),
                _ => Err(meta_error(
                    k,
                    format!("`{s}` is not {n} space-separated numbers"),
                )),
            }
        };
        let p3 = |k: &str| nums(k, 3).map(|v| Point3::new(v[0], v[1], v[2]));
        let format = get("format")?;
        if format != FORMAT {
            return Err(meta_error(
                "format",
                format!("`{format}` is not `{FORMAT}`"),
            ));
        }
        let footprint = match m.get("robot.footprint") {
            None => None,
            Some(_) => {
                let v = nums("robot.footprint", 5)?;
                Some(Footprint {
                    length: v[0],
                    width: v[1],
                    height: v[2],
                    radius: v[3],
                    circumscribed_radius: v[4],
                })
            }
        };
        Ok(Self {
            name: get("name")?.clone(),
            frame: get("frame")?.clone(),
            description: m.get("description").cloned(),
            bounds: Aabb {
                min: p3("bounds.min")?,
                max: p3("bounds.max")?,
            },
            resolution: num("resolution")?,
            robot: Robot {
                start: p3("robot.start")?,
                yaw: num("robot.yaw")?,
                radius: num("robot.radius")?,
                height: num("robot.height")?,
                urdf: m.get("robot.urdf").cloned(),
                footprint,
            },
        })
    }
}

fn metadata_map(e: &SceneEntity) -> Result<HashMap<&str, &str>> {
    let mut m = HashMap::new();
    for kv in &e.metadata {
        if m.insert(kv.key.as_str(), kv.value.as_str()).is_some() {
            return Err(Error::Message {
                topic: String::new(),
                message: format!("entity `{}`: duplicate metadata key `{}`", e.id, kv.key),
            });
        }
    }
    Ok(m)
}

fn finite3(v: &fx::Vector3) -> Option<Vector3<f64>> {
    let out = Vector3::new(v.x, v.y, v.z);
    out.iter().all(|x| x.is_finite()).then_some(out)
}

/// Objects with their field paths, merged over all messages (a later entity with the same
/// id replaces an earlier one, deletions are applied).
fn decode_objects(messages: &[Vec<u8>]) -> Result<Vec<(String, SceneObject)>> {
    let topic = TOPIC_OBJECTS;
    let mut out: Vec<(String, SceneObject)> = Vec::new();
    for (mi, data) in messages.iter().enumerate() {
        let update = decode::<SceneUpdate>(topic, data)?;
        apply_deletions(&mut out, &update, |o| &o.id);
        for (ei, e) in update.entities.iter().enumerate() {
            let field = format!("{topic}: message {mi} entities[{ei}]");
            let at =
                |what: &str| msg_error(topic, format!("entities[{ei}] (id `{}`): {what}", e.id));
            let m = metadata_map(e).map_err(|err| msg_error(topic, err.to_string()))?;
            let [cube] = e.cubes.as_slice() else {
                return Err(at(&format!(
                    "needs exactly one cube, has {}",
                    e.cubes.len()
                )));
            };
            let center = cube
                .pose
                .as_ref()
                .and_then(|p| p.position.as_ref())
                .ok_or_else(|| at("cubes[0].pose.position is missing"))?;
            let center = finite3(center)
                .ok_or_else(|| at(&format!("cubes[0].pose.position is not finite: {center:?}")))?;
            let size = cube
                .size
                .as_ref()
                .ok_or_else(|| at("cubes[0].size is missing"))?;
            let size = finite3(size)
                .ok_or_else(|| at(&format!("cubes[0].size is not finite: {size:?}")))?;
            let label = m
                .get("label")
                .ok_or_else(|| at("metadata `label` is missing"))?
                .to_string();
            let score = match m.get("score") {
                None => None,
                Some(s) => Some(
                    s.parse::<f64>()
                        .map_err(|_| at(&format!("metadata `score` = `{s}` is not a number")))?,
                ),
            };
            let obstacle = match m.get("obstacle").copied() {
                None | Some("true") => true,
                Some("false") => false,
                Some(other) => {
                    return Err(at(&format!(
                        "metadata `obstacle` = `{other}` is not true/false"
                    )));
                }
            };
            let evidence = match m.get("evidence") {
                None => Vec::new(),
                Some(text) => serde_json::from_str(text).map_err(|err| {
                    at(&format!(
                        "metadata `evidence` is not a list of {{frame, label, score, points}}: {err}"
                    ))
                })?,
            };
            let object = SceneObject {
                id: e.id.clone(),
                label,
                center: Point3::from(center),
                // An all-zero cube means the size is unknown (point-like object).
                size: (size != Vector3::zeros()).then_some(size),
                score,
                obstacle,
                evidence,
            };
            match out.iter_mut().find(|(_, o)| o.id == e.id) {
                Some(slot) => *slot = (field, object),
                None => out.push((field, object)),
            }
        }
    }
    Ok(out)
}

fn apply_deletions<T>(
    out: &mut Vec<(String, T)>,
    update: &SceneUpdate,
    id: impl Fn(&T) -> &String,
) {
    for d in &update.deletions {
        // type 0: MATCHING_ID, 1: ALL.
        if d.r#type == 1 {
            out.clear();
        } else {
            out.retain(|(_, o)| *id(o) != d.id);
        }
    }
}

fn decode_obstacles(messages: &[Vec<u8>]) -> Result<Vec<(String, Obstacle)>> {
    let topic = TOPIC_OBSTACLES;
    let mut out: Vec<(String, Obstacle)> = Vec::new();
    let mut entity_ids: Vec<String> = Vec::new();
    for (mi, data) in messages.iter().enumerate() {
        let update = decode::<SceneUpdate>(topic, data)?;
        for d in &update.deletions {
            if d.r#type == 1 {
                out.clear();
                entity_ids.clear();
            } else if let Some(i) = entity_ids.iter().position(|x| *x == d.id) {
                out.remove(i);
                entity_ids.remove(i);
            }
        }
        for (ei, e) in update.entities.iter().enumerate() {
            let field = format!("{topic}: message {mi} entities[{ei}]");
            let at =
                |what: &str| msg_error(topic, format!("entities[{ei}] (id `{}`): {what}", e.id));
            let m = metadata_map(e).map_err(|err| msg_error(topic, err.to_string()))?;
            let corner = |k: &str| -> Result<Point3<f64>> {
                let s = m
                    .get(k)
                    .ok_or_else(|| at(&format!("metadata `{k}` is missing")))?;
                let v: std::result::Result<Vec<f64>, _> =
                    s.split_whitespace().map(str::parse::<f64>).collect();
                match v {
                    Ok(v) if v.len() == 3 => Ok(Point3::new(v[0], v[1], v[2])),
                    _ => Err(at(&format!("metadata `{k}` = `{s}` is not 3 numbers"))),
                }
            };
            let obstacle = Obstacle {
                id: m.get("id").map(|s| s.to_string()),
                label: m.get("label").map(|s| s.to_string()),
                aabb: Aabb {
                    min: corner("min")?,
                    max: corner("max")?,
                },
            };
            match entity_ids.iter().position(|x| *x == e.id) {
                Some(i) => out[i] = (field, obstacle),
                None => {
                    entity_ids.push(e.id.clone());
                    out.push((field, obstacle));
                }
            }
        }
    }
    Ok(out)
}

/// Check the PoseInFrame start against the metadata's (which is exact).
fn check_start(messages: &[Vec<u8>], header: &Header) -> Result<()> {
    let topic = TOPIC_ROBOT_START;
    let Some(last) = messages.last() else {
        return Ok(());
    };
    let msg = decode::<PoseInFrame>(topic, last)?;
    if msg.frame_id != header.frame {
        return Err(msg_error(
            topic,
            format!(
                "frame_id `{}` differs from the scene frame `{}`",
                msg.frame_id, header.frame
            ),
        ));
    }
    let pose = msg
        .pose
        .ok_or_else(|| msg_error(topic, "pose is missing"))?;
    let p = pose
        .position
        .ok_or_else(|| msg_error(topic, "pose.position is missing"))?;
    let q = pose
        .orientation
        .ok_or_else(|| msg_error(topic, "pose.orientation is missing"))?;
    let p = finite3(&p)
        .ok_or_else(|| msg_error(topic, format!("pose.position is not finite: {p:?}")))?;
    let qv = nalgebra::Vector4::new(q.x, q.y, q.z, q.w);
    if !qv.iter().all(|v| v.is_finite()) || qv.norm() < 1e-6 {
        return Err(msg_error(
            topic,
            format!("pose.orientation is not a rotation: {q:?}"),
        ));
    }
    let q = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(q.w, q.x, q.y, q.z));
    let expected = header.robot.start_pose();
    let dp = (p - expected.translation.vector).norm();
    let dq = q.angle_to(&expected.rotation);
    if !(dp <= 1e-6 && dq <= 1e-6) {
        return Err(msg_error(
            topic,
            format!(
                "pose differs from the metadata's robot.start/robot.yaw by {dp:.3e} m and {dq:.3e} rad"
            ),
        ));
    }
    Ok(())
}

fn insert_cloud(
    voxels: &mut VoxelMap,
    cloud: &PointCloud,
    index: usize,
    frame: &str,
) -> Result<()> {
    let topic = TOPIC_POINTS;
    let at = |what: String| msg_error(topic, format!("message {index}: {what}"));
    if cloud.frame_id != frame {
        return Err(at(format!(
            "frame_id `{}` differs from the scene frame `{}`",
            cloud.frame_id, frame
        )));
    }
    let stride = cloud.point_stride as usize;
    let field = |name: &str| -> Result<(usize, NumericType)> {
        let f = cloud
            .fields
            .iter()
            .find(|f| f.name == name)
            .ok_or_else(|| at(format!("fields: no `{name}` field")))?;
        let t = NumericType::try_from(f.r#type).unwrap_or(NumericType::Unknown);
        let width = match t {
            NumericType::Float32 => 4,
            NumericType::Float64 => 8,
            _ => {
                return Err(at(format!(
                    "field `{name}` has type {}, expected FLOAT32 or FLOAT64",
                    f.r#type
                )));
            }
        };
        let off = f.offset as usize;
        if off.checked_add(width).is_none_or(|end| end > stride) {
            return Err(at(format!(
                "field `{name}` at offset {off} does not fit the point stride {stride}"
            )));
        }
        Ok((off, t))
    };
    let fields = [field("x")?, field("y")?, field("z")?];
    if stride == 0 || !cloud.data.len().is_multiple_of(stride) {
        return Err(at(format!(
            "data length {} is not a multiple of point_stride {stride}",
            cloud.data.len()
        )));
    }
    let transform = match &cloud.pose {
        None => nalgebra::Isometry3::identity(),
        Some(p) => {
            let pos = p
                .position
                .as_ref()
                .and_then(finite3)
                .unwrap_or_else(Vector3::zeros);
            let q = p
                .orientation
                .as_ref()
                .map_or(nalgebra::Quaternion::identity(), |q| {
                    nalgebra::Quaternion::new(q.w, q.x, q.y, q.z)
                });
            if !q.coords.iter().all(|v| v.is_finite()) || q.norm() < 1e-6 {
                return Err(at("pose.orientation is not a rotation".to_owned()));
            }
            nalgebra::Isometry3::from_parts(pos.into(), UnitQuaternion::from_quaternion(q))
        }
    };
    let read = |pt: &[u8], (off, t): (usize, NumericType)| -> f64 {
        match t {
            NumericType::Float64 => {
                let mut b = [0u8; 8];
                b.copy_from_slice(&pt[off..off + 8]);
                f64::from_le_bytes(b)
            }
            _ => {
                let mut b = [0u8; 4];
                b.copy_from_slice(&pt[off..off + 4]);
                f64::from(f32::from_le_bytes(b))
            }
        }
    };
    let lower = voxels.origin();
    let upper = voxels.upper();
    for (i, pt) in cloud.data.chunks_exact(stride).enumerate() {
        let local = Point3::new(
            read(pt, fields[0]),
            read(pt, fields[1]),
            read(pt, fields[2]),
        );
        if !local.iter().all(|v| v.is_finite()) {
            return Err(at(format!(
                "point {i} has a non-finite coordinate {:?}",
                [local.x, local.y, local.z]
            )));
        }
        let p = transform * local;
        let inside = (0..3).all(|a| p[a] >= lower[a] - 1e-6 && p[a] <= upper[a] + 1e-6);
        if !inside {
            return Err(at(format!(
                "point {i} at [{}, {}, {}] is outside the bounds",
                p.x, p.y, p.z
            )));
        }
        voxels.insert_points([p]);
    }
    Ok(())
}
