//! The scene MCAP: a [`Scene`] as an MCAP file with Foxglove's well-known protobuf schemas,
//! so that it opens in Foxglove as is. The layout is documented in `docs/scene-mcap.md`.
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
//! The reader never trusts the file: it reads at most [`MAX_FILE_BYTES`], feeds the
//! sans-IO MCAP reader no more than the file holds, caps any decompressed record at
//! [`record_limit`], parses the few records it needs itself with bounds-checked lengths,
//! and validates every value before building the [`Scene`].

use std::collections::{BTreeMap, HashMap};
use std::io::{Cursor, Write};
use std::path::Path;

use foxglove::messages::{
    self as fx, CubePrimitive, FrameTransform, Grid, KeyValuePair, PackedElementField, PointCloud,
    PoseInFrame, SceneEntity, SceneUpdate, TextPrimitive, packed_element_field::NumericType,
};
use foxglove::{Decode, Encode};
use limp_tpsm::VoxelMap;
use mcap::sans_io::linear_reader::{LinearReadEvent, LinearReader, LinearReaderOptions};
use nalgebra::{Point3, UnitQuaternion, Vector3};

use crate::error::{Error, FieldError, Result};
use crate::scene::{Aabb, Draft, DraftFields, Geometry, Obstacle, Robot, Scene, SceneObject};
use crate::urdf::Footprint;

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

// ---------------------------------------------------------------------------------------
// Writing
// ---------------------------------------------------------------------------------------

/// The scene as scene-MCAP bytes (zstd-compressed chunks).
///
/// # Errors
/// [`Error::Mcap`] if the MCAP writer fails (it writes to memory, so only on a bug).
pub fn scene_to_mcap_bytes(scene: &Scene) -> Result<Vec<u8>> {
    SceneWriter::new(scene)?.finish()
}

/// An in-memory MCAP writer that has written a scene's topics; more channels (the plan
/// layers of [`crate::plan_mcap`]) may follow before [`SceneWriter::finish`].
pub(crate) struct SceneWriter<'s> {
    w: mcap::Writer<Cursor<Vec<u8>>>,
    scene: &'s Scene,
}

fn mcap_err(e: mcap::McapError) -> Error {
    Error::Mcap {
        message: e.to_string(),
    }
}

impl<'s> SceneWriter<'s> {
    /// Starts the file and writes every scene topic (log time 0).
    pub(crate) fn new(scene: &'s Scene) -> Result<Self> {
        let options = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .profile("")
            .library(concat!("limp-scene-io ", env!("CARGO_PKG_VERSION")));
        let w = options.create(Cursor::new(Vec::new())).map_err(mcap_err)?;
        let mut out = Self { w, scene };
        let frame = scene.frame();
        let ch = out.channel::<PointCloud>(TOPIC_POINTS)?;
        out.log(ch, 0, &point_cloud(scene))?;
        let ch = out.channel::<SceneUpdate>(TOPIC_OBJECTS)?;
        out.log(ch, 0, &objects_update(scene))?;
        let ch = out.channel::<SceneUpdate>(TOPIC_OBSTACLES)?;
        out.log(ch, 0, &obstacles_update(scene))?;
        let ch = out.channel::<Grid>(TOPIC_NAV)?;
        out.log(ch, 0, &nav_grid(scene))?;
        let start = scene.robot_start();
        let ch = out.channel::<PoseInFrame>(TOPIC_ROBOT_START)?;
        out.log(
            ch,
            0,
            &PoseInFrame {
                timestamp: Some(fx::Timestamp::new(0, 0)),
                frame_id: frame.to_owned(),
                pose: Some(pose(&start.translation.vector.into(), &start.rotation)),
            },
        )?;
        let ch = out.channel::<FrameTransform>(TOPIC_TF)?;
        out.log(
            ch,
            0,
            &FrameTransform {
                timestamp: Some(fx::Timestamp::new(0, 0)),
                parent_frame_id: frame.to_owned(),
                child_frame_id: ROBOT_FRAME.to_owned(),
                translation: Some(vec3(&start.translation.vector)),
                rotation: Some(quat(&start.rotation)),
            },
        )?;
        Ok(out)
    }

    /// Adds a protobuf channel on `topic` with `T`'s Foxglove schema.
    pub(crate) fn channel<T: Encode>(&mut self, topic: &str) -> Result<u16> {
        let schema = T::get_schema().unwrap_or(foxglove::Schema {
            name: String::new(),
            encoding: String::new(),
            data: std::borrow::Cow::Borrowed(&[]),
        });
        let id = self
            .w
            .add_schema(&schema.name, &schema.encoding, &schema.data)
            .map_err(mcap_err)?;
        self.w
            .add_channel(id, topic, "protobuf", &BTreeMap::new())
            .map_err(mcap_err)
    }

    /// Writes `message` on channel `ch` at `log_time` nanoseconds.
    pub(crate) fn log<T: Encode>(&mut self, ch: u16, log_time: u64, message: &T) -> Result<()> {
        let mut buf = Vec::new();
        // Encoding into a Vec cannot run out of space.
        let _ = message.encode(&mut buf);
        self.w
            .write_to_known_channel(
                &mcap::records::MessageHeader {
                    channel_id: ch,
                    sequence: 0,
                    log_time,
                    publish_time: log_time,
                },
                &buf,
            )
            .map_err(mcap_err)
    }

    /// Writes a metadata record.
    pub(crate) fn metadata(
        &mut self,
        name: &str,
        entries: impl IntoIterator<Item = (String, String)>,
    ) -> Result<()> {
        self.w
            .write_metadata(&mcap::records::Metadata {
                name: name.to_owned(),
                metadata: entries.into_iter().collect(),
            })
            .map_err(mcap_err)
    }

    /// Writes the scene header metadata and the summary; returns the file's bytes.
    pub(crate) fn finish(mut self) -> Result<Vec<u8>> {
        let header = header_metadata(self.scene);
        self.metadata(METADATA_NAME, header)?;
        self.w.finish().map_err(mcap_err)?;
        Ok(self.w.into_inner().into_inner())
    }
}

/// Write the scene MCAP to `path` atomically (a temporary file in the same directory,
/// persisted over `path` once complete).
///
/// # Errors
/// [`Error::Io`] when the directory is not writable; [`Error::Mcap`] as
/// [`scene_to_mcap_bytes`].
pub fn write_scene_mcap(scene: &Scene, path: &Path) -> Result<()> {
    let bytes = scene_to_mcap_bytes(scene)?;
    write_atomic(path, &bytes)
}

/// Write `bytes` to `path` atomically. The file keeps the permissions of the file it
/// replaces; a new file is readable by all (`0644` on Unix), like one a shell writes.
///
/// # Errors
/// [`Error::Io`].
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let mut builder = tempfile::Builder::new();
    if let Ok(existing) = std::fs::metadata(path) {
        builder.permissions(existing.permissions());
    } else {
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            builder.permissions(std::fs::Permissions::from_mode(0o644));
        }
    }
    let mut tmp = builder.tempfile_in(dir).map_err(|e| Error::io(dir, e))?;
    tmp.write_all(bytes).map_err(|e| Error::io(tmp.path(), e))?;
    tmp.as_file()
        .sync_all()
        .map_err(|e| Error::io(tmp.path(), e))?;
    tmp.persist(path).map_err(|e| Error::io(path, e.error))?;
    Ok(())
}

pub(crate) fn vec3(v: &Vector3<f64>) -> fx::Vector3 {
    fx::Vector3 {
        x: v.x,
        y: v.y,
        z: v.z,
    }
}

pub(crate) fn quat(q: &UnitQuaternion<f64>) -> fx::Quaternion {
    fx::Quaternion {
        x: q.i,
        y: q.j,
        z: q.k,
        w: q.w,
    }
}

pub(crate) fn pose(p: &Point3<f64>, q: &UnitQuaternion<f64>) -> fx::Pose {
    fx::Pose {
        position: Some(vec3(&p.coords)),
        orientation: Some(quat(q)),
    }
}

fn identity_pose() -> fx::Pose {
    pose(&Point3::origin(), &UnitQuaternion::identity())
}

pub(crate) fn kv(key: &str, value: impl Into<String>) -> KeyValuePair {
    KeyValuePair {
        key: key.to_owned(),
        value: value.into(),
    }
}

/// Space-separated shortest round-trip decimals (`"1 0.5 2.25"`).
fn fmt_vec(v: &[f64]) -> String {
    v.iter().map(f64::to_string).collect::<Vec<_>>().join(" ")
}

fn point_cloud(scene: &Scene) -> PointCloud {
    let v = scene.voxels();
    let mut data = Vec::with_capacity(v.occupied_count() * 12);
    for cell in v.occupied_cells() {
        let c = v.cell_center(cell);
        for a in 0..3 {
            data.extend_from_slice(&(c[a] as f32).to_le_bytes());
        }
    }
    let field = |name: &str, offset| PackedElementField {
        name: name.to_owned(),
        offset,
        r#type: NumericType::Float32 as i32,
    };
    PointCloud {
        timestamp: Some(fx::Timestamp::new(0, 0)),
        frame_id: scene.frame().to_owned(),
        pose: Some(identity_pose()),
        point_stride: 12,
        fields: vec![field("x", 0), field("y", 4), field("z", 8)],
        data: data.into(),
    }
}

pub(crate) fn color(r: f64, g: f64, b: f64, a: f64) -> Option<fx::Color> {
    Some(fx::Color { r, g, b, a })
}

fn objects_update(scene: &Scene) -> SceneUpdate {
    let frame = scene.frame();
    let entities = scene
        .objects()
        .iter()
        .map(|o| {
            let size = o.size.unwrap_or_else(Vector3::zeros);
            let mut metadata = vec![kv("kind", "object"), kv("label", o.label.clone())];
            if let Some(s) = o.score {
                metadata.push(kv("score", s.to_string()));
            }
            metadata.push(kv("obstacle", o.obstacle.to_string()));
            let above = o.center + Vector3::new(0.0, 0.0, size.z / 2.0 + 0.1);
            SceneEntity {
                timestamp: Some(fx::Timestamp::new(0, 0)),
                frame_id: frame.to_owned(),
                id: o.id.clone(),
                metadata,
                cubes: vec![CubePrimitive {
                    pose: Some(pose(&o.center, &UnitQuaternion::identity())),
                    size: Some(vec3(&size)),
                    color: if o.obstacle {
                        color(0.2, 0.5, 0.9, 0.5)
                    } else {
                        color(0.9, 0.6, 0.1, 0.6)
                    },
                }],
                texts: vec![TextPrimitive {
                    pose: Some(pose(&above, &UnitQuaternion::identity())),
                    billboard: true,
                    font_size: 14.0,
                    scale_invariant: true,
                    color: color(1.0, 1.0, 1.0, 1.0),
                    text: format!("{} ({})", o.label, o.id),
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

fn obstacles_update(scene: &Scene) -> SceneUpdate {
    let frame = scene.frame();
    let entities = scene
        .obstacles()
        .iter()
        .enumerate()
        .map(|(i, o)| {
            let mut metadata = vec![
                kv("kind", "obstacle"),
                kv("min", fmt_vec(o.aabb.min.coords.as_slice())),
                kv("max", fmt_vec(o.aabb.max.coords.as_slice())),
            ];
            if let Some(id) = &o.id {
                metadata.push(kv("id", id.clone()));
            }
            if let Some(label) = &o.label {
                metadata.push(kv("label", label.clone()));
            }
            SceneEntity {
                timestamp: Some(fx::Timestamp::new(0, 0)),
                frame_id: frame.to_owned(),
                id: o.id.clone().unwrap_or_else(|| format!("obstacle_{i}")),
                metadata,
                cubes: vec![CubePrimitive {
                    pose: Some(pose(&o.aabb.center(), &UnitQuaternion::identity())),
                    size: Some(vec3(&o.aabb.size())),
                    color: color(0.5, 0.5, 0.5, 0.4),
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

fn nav_grid(scene: &Scene) -> Grid {
    let nav = scene.nav_grid();
    let [nx, ny] = nav.dims();
    let mut data = Vec::with_capacity(nx * ny * 5);
    for iy in 0..ny {
        for ix in 0..nx {
            data.push(if nav.is_occupied([ix, iy]) { 100u8 } else { 0 });
            let c = nav.clearance([ix, iy]).min(f64::from(f32::MAX)) as f32;
            data.extend_from_slice(&c.to_le_bytes());
        }
    }
    let o = nav.origin();
    Grid {
        timestamp: Some(fx::Timestamp::new(0, 0)),
        frame_id: scene.frame().to_owned(),
        pose: Some(pose(
            &Point3::new(o.x, o.y, scene.robot().start.z),
            &UnitQuaternion::identity(),
        )),
        column_count: nx as u32,
        cell_size: Some(fx::Vector2 {
            x: nav.resolution(),
            y: nav.resolution(),
        }),
        row_stride: (nx * 5) as u32,
        cell_stride: 5,
        fields: vec![
            PackedElementField {
                name: "occupied".to_owned(),
                offset: 0,
                r#type: NumericType::Uint8 as i32,
            },
            PackedElementField {
                name: "clearance".to_owned(),
                offset: 1,
                r#type: NumericType::Float32 as i32,
            },
        ],
        data: data.into(),
    }
}

fn header_metadata(scene: &Scene) -> BTreeMap<String, String> {
    let mut m = BTreeMap::new();
    let mut put = |k: &str, v: String| {
        m.insert(k.to_owned(), v);
    };
    put("format", FORMAT.to_owned());
    put("name", scene.name().to_owned());
    put("frame", scene.frame().to_owned());
    if let Some(d) = scene.description() {
        put("description", d.to_owned());
    }
    let b = scene.bounds();
    put("bounds.min", fmt_vec(b.min.coords.as_slice()));
    put("bounds.max", fmt_vec(b.max.coords.as_slice()));
    put("resolution", scene.resolution().to_string());
    let r = scene.robot();
    put("robot.start", fmt_vec(r.start.coords.as_slice()));
    put("robot.yaw", r.yaw.to_string());
    put("robot.radius", r.radius.to_string());
    put("robot.height", r.height.to_string());
    if let Some(u) = &r.urdf {
        put("robot.urdf", u.clone());
    }
    if let Some(f) = &r.footprint {
        put(
            "robot.footprint",
            fmt_vec(&[
                f.length,
                f.width,
                f.height,
                f.radius,
                f.circumscribed_radius,
            ]),
        );
    }
    m
}

// ---------------------------------------------------------------------------------------
// Reading
// ---------------------------------------------------------------------------------------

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

/// One schema, channel and the messages on it.
#[derive(Default)]
struct Topic {
    schema_name: String,
    schema_encoding: String,
    message_encoding: String,
    messages: Vec<Vec<u8>>,
}

/// What the record pass collects.
#[derive(Default)]
struct Collected {
    schemas: HashMap<u16, (String, String)>,
    /// channel id -> topic
    channels: HashMap<u16, String>,
    topics: BTreeMap<String, Topic>,
    metadata: Option<BTreeMap<String, String>>,
}

/// Parse and validate scene-MCAP bytes (see [`read_scene_mcap`]).
///
/// # Errors
/// As [`read_scene_mcap`].
pub fn scene_from_mcap_bytes(bytes: &[u8]) -> Result<Scene> {
    let collected = collect_records(bytes)?;
    decode_scene(collected, bytes.len())
}

fn collect_records(bytes: &[u8]) -> Result<Collected> {
    let options = LinearReaderOptions::default()
        .with_validate_chunk_crcs(true)
        .with_record_length_limit(record_limit(bytes.len()));
    let mut reader = LinearReader::new_with_options(options);
    let mut pos = 0usize;
    let mut c = Collected::default();
    loop {
        let need = match reader.next_event() {
            None => break,
            Some(Err(e)) => {
                return Err(Error::Mcap {
                    message: format!("{e} (after reading {pos} of {} bytes)", bytes.len()),
                });
            }
            Some(Ok(LinearReadEvent::ReadRequest(n))) => n,
            Some(Ok(LinearReadEvent::Record { data, opcode })) => {
                handle_record(&mut c, opcode, data)?;
                continue;
            }
        };
        let n = need.min(bytes.len() - pos);
        if n == 0 {
            return Err(Error::Mcap {
                message: format!(
                    "file ends after {} bytes in the middle of a record",
                    bytes.len()
                ),
            });
        }
        reader.insert(n).copy_from_slice(&bytes[pos..pos + n]);
        reader.notify_read(n);
        pos += n;
    }
    Ok(c)
}

/// Bounds-checked little-endian record parser (never allocates more than the record).
struct Rd<'a> {
    data: &'a [u8],
    opcode: u8,
}

impl<'a> Rd<'a> {
    fn bad(&self, what: &str) -> Error {
        Error::Mcap {
            message: format!(
                "record with opcode {:#04x} is malformed: {what}",
                self.opcode
            ),
        }
    }

    fn take(&mut self, n: usize) -> Result<&'a [u8]> {
        if n > self.data.len() {
            return Err(self.bad("a length runs past the end of the record"));
        }
        let (head, rest) = self.data.split_at(n);
        self.data = rest;
        Ok(head)
    }

    fn u16(&mut self) -> Result<u16> {
        let b = self.take(2)?;
        Ok(u16::from_le_bytes([b[0], b[1]]))
    }

    fn u32(&mut self) -> Result<u32> {
        let b = self.take(4)?;
        Ok(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    }

    fn string(&mut self) -> Result<String> {
        let n = self.u32()? as usize;
        let b = self.take(n)?;
        std::str::from_utf8(b)
            .map(str::to_owned)
            .map_err(|_| self.bad("a string is not UTF-8"))
    }

    fn string_map(&mut self) -> Result<BTreeMap<String, String>> {
        let n = self.u32()? as usize;
        let body = self.take(n)?;
        let mut inner = Rd {
            data: body,
            opcode: self.opcode,
        };
        let mut map = BTreeMap::new();
        while !inner.data.is_empty() {
            let k = inner.string()?;
            let v = inner.string()?;
            if map.insert(k, v).is_some() {
                return Err(self.bad("duplicate key in a string map"));
            }
        }
        Ok(map)
    }
}

const OP_SCHEMA: u8 = 0x03;
const OP_CHANNEL: u8 = 0x04;
const OP_MESSAGE: u8 = 0x05;
const OP_METADATA: u8 = 0x0C;

fn handle_record(c: &mut Collected, opcode: u8, data: &[u8]) -> Result<()> {
    let mut r = Rd { data, opcode };
    match opcode {
        OP_SCHEMA => {
            let id = r.u16()?;
            let name = r.string()?;
            let encoding = r.string()?;
            c.schemas.insert(id, (name, encoding));
        }
        OP_CHANNEL => {
            let id = r.u16()?;
            let schema_id = r.u16()?;
            let topic = r.string()?;
            let message_encoding = r.string()?;
            let _metadata = r.string_map()?;
            let (schema_name, schema_encoding) = if schema_id == 0 {
                (String::new(), String::new())
            } else {
                c.schemas
                    .get(&schema_id)
                    .cloned()
                    .ok_or_else(|| Error::Mcap {
                        message: format!(
                            "channel {id} (topic {topic}) refers to unknown schema {schema_id}"
                        ),
                    })?
            };
            c.channels.insert(id, topic.clone());
            let t = c.topics.entry(topic).or_default();
            t.schema_name = schema_name;
            t.schema_encoding = schema_encoding;
            t.message_encoding = message_encoding;
        }
        OP_MESSAGE => {
            let channel = r.u16()?;
            r.take(4 + 8 + 8)?; // sequence, log time, publish time
            let topic = c.channels.get(&channel).ok_or_else(|| Error::Mcap {
                message: format!("message on unknown channel {channel}"),
            })?;
            if is_scene_topic(topic)
                && let Some(t) = c.topics.get_mut(topic)
            {
                t.messages.push(r.data.to_vec());
            }
        }
        OP_METADATA => {
            let name = r.string()?;
            let map = r.string_map()?;
            if name == METADATA_NAME {
                c.metadata = Some(map);
            }
        }
        _ => {}
    }
    Ok(())
}

fn is_scene_topic(topic: &str) -> bool {
    REQUIRED.iter().chain(&OPTIONAL).any(|(t, _)| *t == topic)
}

fn decode_scene(c: Collected, file_len: usize) -> Result<Scene> {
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
            let object = SceneObject {
                id: e.id.clone(),
                label,
                center: Point3::from(center),
                // An all-zero cube means the size is unknown (point-like object).
                size: (size != Vector3::zeros()).then_some(size),
                score,
                obstacle,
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
