//! Writing the scene MCAP: the scene's topics and its header metadata, in memory, then
//! atomically to a file.

use std::collections::BTreeMap;
use std::io::Cursor;
use std::path::Path;

use foxglove::Encode;
use foxglove::messages::{
    self as fx, CubePrimitive, FrameTransform, Grid, KeyValuePair, PackedElementField, PointCloud,
    PoseInFrame, SceneEntity, SceneUpdate, TextPrimitive, packed_element_field::NumericType,
};
use nalgebra::{Point3, UnitQuaternion, Vector3};

use super::{
    FORMAT, METADATA_NAME, ROBOT_FRAME, TOPIC_NAV, TOPIC_OBJECTS, TOPIC_OBSTACLES, TOPIC_POINTS,
    TOPIC_ROBOT_START, TOPIC_TF,
};
use crate::atomic::write_atomic;
use crate::error::{Error, Result};
use crate::scene::Scene;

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
    /// The `/tf` channel, on which a run MCAP animates the robot.
    pub(crate) tf: u16,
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
        let mut out = Self { w, scene, tf: 0 };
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
        out.tf = ch;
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
    objects_update_at(scene, 0, |o| o.center)
}

/// The objects of `scene` as a scene update at log time `nanos`, each at `center(o)`.
pub(crate) fn objects_update_at(
    scene: &Scene,
    nanos: u64,
    center: impl Fn(&crate::SceneObject) -> Point3<f64>,
) -> SceneUpdate {
    let frame = scene.frame();
    #[allow(
        clippy::cast_possible_truncation,
        reason = "run times are far below 2^32 s"
    )]
    let stamp = fx::Timestamp::new(
        (nanos / 1_000_000_000) as u32,
        (nanos % 1_000_000_000) as u32,
    );
    let entities = scene
        .objects()
        .iter()
        .map(|o| {
            let c = center(o);
            let size = o.size.unwrap_or_else(Vector3::zeros);
            let mut metadata = vec![kv("kind", "object"), kv("label", o.label.clone())];
            if let Some(s) = o.score {
                metadata.push(kv("score", s.to_string()));
            }
            metadata.push(kv("obstacle", o.obstacle.to_string()));
            if !o.evidence.is_empty() {
                // Evidence is plain serde data; serialising it cannot fail.
                if let Ok(json) = serde_json::to_string(&o.evidence) {
                    metadata.push(kv("evidence", json));
                }
            }
            let above = c + Vector3::new(0.0, 0.0, size.z / 2.0 + 0.1);
            SceneEntity {
                timestamp: Some(stamp),
                frame_id: frame.to_owned(),
                id: o.id.clone(),
                metadata,
                cubes: vec![CubePrimitive {
                    pose: Some(pose(&c, &UnitQuaternion::identity())),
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
