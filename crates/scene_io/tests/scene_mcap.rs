//! Scene MCAP round trips, and the reader against corrupt, truncated, hostile and foreign
//! (ROS 2 bag) files.
#![allow(clippy::unwrap_used)]

use std::collections::BTreeMap;
use std::io::Cursor;
use std::path::{Path, PathBuf};

use foxglove::Encode;
use foxglove::messages as fx;
use limp_scene_io::scene_mcap::{
    METADATA_NAME, TOPIC_OBJECTS, TOPIC_POINTS, TOPIC_ROBOT_START, record_limit,
};
use limp_scene_io::{
    Error, Scene, SceneSpec, read_scene_mcap, scene_from_mcap_bytes, scene_to_mcap_bytes,
    write_scene_mcap,
};
use proptest::prelude::*;

const SPEC: &str = r#"{ "name": "office", "frame": "map", "description": "office example",
  "bounds": {"min": [0, 0, 0], "max": [6, 5, 2.5]}, "resolution": 0.05,
  "robot": {"start": [1.0, 1.0, 0.0], "yaw": 0.7, "radius": 0.35, "height": 0.9},
  "obstacles": [{"id": "wall_south", "label": "wall", "min": [0, 0, 0], "max": [6, 0.1, 2.5]},
                {"min": [5.9, 0, 0], "max": [6, 5, 2.5]}],
  "objects": [
    {"id": "sofa_1", "label": "red sofa", "center": [3, 4, 0.4], "size": [2.0, 0.9, 0.8], "score": 0.87},
    {"id": "mug_1", "label": "mug", "center": [3, 4, 0.85], "size": [0.1, 0.1, 0.12],
     "obstacle": false, "score": 0.1234567890123},
    {"id": "lamp_1", "label": "lamp", "center": [5.2, 4.5, 1.7], "obstacle": false}
  ] }"#;

fn scene() -> Scene {
    Scene::from_spec(&SceneSpec::from_json(SPEC).unwrap(), None).unwrap()
}

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

#[test]
fn round_trip_spec_to_mcap_to_scene_is_exact() {
    let s = scene();
    let bytes = scene_to_mcap_bytes(&s).unwrap();
    let back = scene_from_mcap_bytes(&bytes).unwrap();
    assert_eq!(back, s);
    assert_eq!(back.to_spec(), s.to_spec());
    assert_eq!(back.semantic_map(), s.semantic_map());
    // And through a file, atomically written.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("scene.mcap");
    write_scene_mcap(&s, &path).unwrap();
    assert_eq!(read_scene_mcap(&path).unwrap(), s);
    // No temporary file is left beside it.
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
}

#[test]
fn round_trip_with_a_urdf_footprint() {
    let text = SPEC.replace(
        r#""radius": 0.35, "height": 0.9"#,
        r#""urdf": "robots/spot.urdf""#,
    );
    let spec = SceneSpec::from_json(&text).unwrap();
    let s = Scene::from_spec(&spec, Some(&repo().join("fixtures"))).unwrap();
    let f = s.robot().footprint.unwrap();
    assert!((f.length - 1.1).abs() < 1e-9 && (f.width - 0.5).abs() < 1e-9);
    assert!((s.robot_radius() - 0.25).abs() < 1e-9);
    assert!((s.robot().height - 0.71).abs() < 1e-9);
    let back = scene_from_mcap_bytes(&scene_to_mcap_bytes(&s).unwrap()).unwrap();
    assert_eq!(back, s);
}

#[test]
fn every_truncation_is_a_clean_error() {
    let bytes = scene_to_mcap_bytes(&scene()).unwrap();
    // All short prefixes, then a spread of offsets through the whole file.
    let step = (bytes.len() / 500).max(1);
    let offsets = (0..bytes.len().min(600)).chain((600..bytes.len()).step_by(step));
    for end in offsets {
        let err = scene_from_mcap_bytes(&bytes[..end]).unwrap_err();
        assert!(
            matches!(err, Error::Mcap { .. }),
            "truncated at {end}: unexpected {err}"
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// Random byte corruption never panics (it is an error or, rarely, a scene).
    #[test]
    fn corrupted_bytes_never_panic(flips in prop::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 1..8)) {
        let mut bytes = scene_to_mcap_bytes(&scene()).unwrap();
        for (i, b) in flips {
            let i = i.index(bytes.len());
            bytes[i] ^= b | 1;
        }
        let _ = scene_from_mcap_bytes(&bytes);
    }
}

#[test]
fn real_ros2_bags_are_not_scenes() {
    let dir = repo().join("../shared/data/mcap/rosbag2-test-fixtures");
    let mut bags = Vec::new();
    let mut stack = vec![dir];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "mcap") {
                bags.push(p);
            }
        }
    }
    assert!(bags.len() >= 4, "found {bags:?}");
    for bag in bags {
        let err = read_scene_mcap(&bag).unwrap_err();
        let msg = err.to_string();
        assert!(
            msg.starts_with("not a limp scene: missing topics /map/points (foxglove.PointCloud)"),
            "{}: {msg}",
            bag.display()
        );
        // Every truncation of a real bag is an error too, never a panic.
        let bytes = std::fs::read(&bag).unwrap();
        for end in (0..bytes.len()).step_by((bytes.len() / 200).max(1)) {
            assert!(scene_from_mcap_bytes(&bytes[..end]).is_err());
        }
    }
}

#[test]
fn not_mcap_at_all() {
    let err = scene_from_mcap_bytes(b"{\"name\": \"a json file\"}").unwrap_err();
    assert!(
        err.to_string().contains("corrupt or truncated MCAP"),
        "{err}"
    );
    let err = scene_from_mcap_bytes(&[]).unwrap_err();
    assert!(matches!(err, Error::Mcap { .. }), "{err}");
}

// --- hand-built MCAPs ---------------------------------------------------------------

/// A scene MCAP from the given messages: (topic, schema name, encoded bytes).
fn mcap_with(
    messages: &[(&str, foxglove::Schema, Vec<u8>)],
    metadata: Option<BTreeMap<String, String>>,
) -> Vec<u8> {
    let mut w = mcap::WriteOptions::new()
        .compression(None)
        .create(Cursor::new(Vec::new()))
        .unwrap();
    for (topic, schema, data) in messages {
        let sid = w
            .add_schema(&schema.name, &schema.encoding, &schema.data)
            .unwrap();
        let ch = w
            .add_channel(sid, topic, "protobuf", &BTreeMap::new())
            .unwrap();
        w.write_to_known_channel(
            &mcap::records::MessageHeader {
                channel_id: ch,
                sequence: 0,
                log_time: 0,
                publish_time: 0,
            },
            data,
        )
        .unwrap();
    }
    if let Some(m) = metadata {
        w.write_metadata(&mcap::records::Metadata {
            name: METADATA_NAME.to_owned(),
            metadata: m,
        })
        .unwrap();
    }
    w.finish().unwrap();
    w.into_inner().into_inner()
}

fn enc<T: Encode>(m: &T) -> Vec<u8> {
    let mut b = Vec::new();
    m.encode(&mut b).unwrap();
    b
}

fn schema<T: Encode>() -> foxglove::Schema {
    T::get_schema().unwrap()
}

/// Decode the topics of a real scene file so tests can alter one message.
fn messages_of(bytes: &[u8]) -> Vec<(String, foxglove::Schema, Vec<u8>)> {
    let mut out = Vec::new();
    for m in mcap::MessageStream::new(bytes).unwrap() {
        let m = m.unwrap();
        let s = m.channel.schema.as_ref().unwrap();
        out.push((
            m.channel.topic.clone(),
            foxglove::Schema {
                name: s.name.clone(),
                encoding: s.encoding.clone(),
                data: std::borrow::Cow::Owned(s.data.to_vec()),
            },
            m.data.to_vec(),
        ));
    }
    out
}

fn metadata_of(bytes: &[u8]) -> BTreeMap<String, String> {
    let summary = mcap::Summary::read(bytes).unwrap().unwrap();
    let idx = &summary.metadata_indexes[0];
    mcap::read::metadata(bytes, idx).unwrap().metadata
}

fn rebuild(
    edit: impl Fn(&str, &mut Vec<u8>),
    edit_meta: impl Fn(&mut BTreeMap<String, String>),
) -> Vec<u8> {
    let bytes = scene_to_mcap_bytes(&scene()).unwrap();
    let mut msgs = messages_of(&bytes);
    for (topic, _, data) in &mut msgs {
        edit(topic, data);
    }
    let mut meta = metadata_of(&bytes);
    edit_meta(&mut meta);
    let refs: Vec<(&str, foxglove::Schema, Vec<u8>)> = msgs
        .iter()
        .map(|(t, s, d)| (t.as_str(), s.clone(), d.clone()))
        .collect();
    mcap_with(&refs, Some(meta))
}

#[test]
fn rebuilt_file_is_still_the_scene() {
    let bytes = rebuild(|_, _| {}, |_| {});
    assert_eq!(scene_from_mcap_bytes(&bytes).unwrap(), scene());
}

#[test]
fn nan_point_names_the_topic() {
    let bytes = rebuild(
        |topic, data| {
            if topic == TOPIC_POINTS {
                let mut cloud: fx::PointCloud = foxglove::Decode::decode(&data[..]).unwrap();
                let mut raw = cloud.data.to_vec();
                raw[12..16].copy_from_slice(&f32::NAN.to_le_bytes());
                cloud.data = raw.into();
                *data = enc(&cloud);
            }
        },
        |_| {},
    );
    let msg = scene_from_mcap_bytes(&bytes).unwrap_err().to_string();
    assert_eq!(
        msg,
        "topic /map/points: message 0: point 1 has a non-finite coordinate [NaN, 0.02500000037252903, 0.02500000037252903]"
    );
}

#[test]
fn object_outside_bounds_and_nan_centre_are_named() {
    let edit = |centre: [f64; 3]| {
        move |topic: &str, data: &mut Vec<u8>| {
            if topic == TOPIC_OBJECTS {
                let mut u: fx::SceneUpdate = foxglove::Decode::decode(&data[..]).unwrap();
                let p = u.entities[0].cubes[0].pose.as_mut().unwrap();
                p.position = Some(fx::Vector3 {
                    x: centre[0],
                    y: centre[1],
                    z: centre[2],
                });
                *data = enc(&u);
            }
        }
    };
    let msg = scene_from_mcap_bytes(&rebuild(edit([30.0, 4.0, 0.4]), |_| {}))
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("/map/objects: message 0 entities[0] (id `sofa_1`): box (centre [30, 4, 0.4]"),
        "{msg}"
    );
    let msg = scene_from_mcap_bytes(&rebuild(edit([f64::NAN, 4.0, 0.4]), |_| {}))
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains(
            "topic /map/objects: entities[0] (id `sofa_1`): cubes[0].pose.position is not finite"
        ),
        "{msg}"
    );
}

#[test]
fn absurd_size_and_missing_label_are_named() {
    let msg = scene_from_mcap_bytes(&rebuild(
        |topic, data| {
            if topic == TOPIC_OBJECTS {
                let mut u: fx::SceneUpdate = foxglove::Decode::decode(&data[..]).unwrap();
                u.entities[1].cubes[0].size = Some(fx::Vector3 {
                    x: 1e9,
                    y: 1.0,
                    z: 1.0,
                });
                u.entities[0].metadata.retain(|kv| kv.key != "label");
                *data = enc(&u);
            }
        },
        |_| {},
    ))
    .unwrap_err()
    .to_string();
    assert!(
        msg.contains("(id `sofa_1`): metadata `label` is missing"),
        "{msg}"
    );
}

#[test]
fn absurd_object_size_is_invalid() {
    let msg = scene_from_mcap_bytes(&rebuild(
        |topic, data| {
            if topic == TOPIC_OBJECTS {
                let mut u: fx::SceneUpdate = foxglove::Decode::decode(&data[..]).unwrap();
                u.entities[1].cubes[0].size = Some(fx::Vector3 {
                    x: 1e9,
                    y: 1.0,
                    z: 1.0,
                });
                *data = enc(&u);
            }
        },
        |_| {},
    ))
    .unwrap_err()
    .to_string();
    assert!(
        msg.contains(
            "/map/objects: message 0 entities[1].size (id `mug_1`): [1e9, 1, 1] is absurdly large"
        ),
        "{msg}"
    );
}

#[test]
fn bad_metadata_values_are_named() {
    let msg = scene_from_mcap_bytes(&rebuild(
        |_, _| {},
        |m| {
            m.insert("resolution".into(), "-1".into());
        },
    ))
    .unwrap_err()
    .to_string();
    assert!(
        msg.contains("metadata limp.scene: resolution: must be between"),
        "{msg}"
    );
    let msg = scene_from_mcap_bytes(&rebuild(
        |_, _| {},
        |m| {
            m.insert("bounds.max".into(), "6 5".into());
        },
    ))
    .unwrap_err()
    .to_string();
    assert!(
        msg.contains("bounds.max: `6 5` is not 3 space-separated numbers"),
        "{msg}"
    );
    let msg = scene_from_mcap_bytes(&rebuild(
        |_, _| {},
        |m| {
            m.remove("robot.radius");
        },
    ))
    .unwrap_err()
    .to_string();
    assert!(msg.contains("robot.radius: missing"), "{msg}");
}

#[test]
fn start_pose_must_agree_with_metadata() {
    let msg = scene_from_mcap_bytes(&rebuild(
        |_, _| {},
        |m| {
            m.insert("robot.yaw".into(), "0.5".into());
        },
    ))
    .unwrap_err()
    .to_string();
    assert!(msg.starts_with("topic /robot/start: pose differs"), "{msg}");
}

#[test]
fn missing_metadata_and_wrong_schema() {
    let bytes = scene_to_mcap_bytes(&scene()).unwrap();
    let msgs = messages_of(&bytes);
    let refs: Vec<(&str, foxglove::Schema, Vec<u8>)> = msgs
        .iter()
        .map(|(t, s, d)| (t.as_str(), s.clone(), d.clone()))
        .collect();
    let msg = scene_from_mcap_bytes(&mcap_with(&refs, None))
        .unwrap_err()
        .to_string();
    assert_eq!(
        msg,
        "not a limp scene: missing metadata record `limp.scene`"
    );

    let refs: Vec<(&str, foxglove::Schema, Vec<u8>)> = msgs
        .iter()
        .map(|(t, s, d)| {
            let s = if t == TOPIC_ROBOT_START {
                schema::<fx::Pose>()
            } else {
                s.clone()
            };
            (t.as_str(), s, d.clone())
        })
        .collect();
    let msg = scene_from_mcap_bytes(&mcap_with(&refs, Some(metadata_of(&bytes))))
        .unwrap_err()
        .to_string();
    assert!(
        msg.starts_with("not a limp scene: topic /robot/start has schema `foxglove.Pose`"),
        "{msg}"
    );
}

#[test]
fn undecodable_message_is_named() {
    let bytes = rebuild(
        |topic, data| {
            if topic == TOPIC_OBJECTS {
                *data = vec![0x0a, 0xff, 0xff, 0xff, 0x0f, 1, 2];
            }
        },
        |_| {},
    );
    let msg = scene_from_mcap_bytes(&bytes).unwrap_err().to_string();
    assert!(
        msg.starts_with("topic /map/objects: cannot decode the protobuf message"),
        "{msg}"
    );
}

/// A record whose string length claims 4 GiB inside a 20-byte body must be an error, not
/// a 4 GiB allocation.
#[test]
fn hostile_lengths_are_rejected_without_allocation() {
    let mut f = Vec::new();
    f.extend_from_slice(b"\x89MCAP0\r\n");
    // Header record: profile "", library "".
    f.push(0x01);
    f.extend_from_slice(&8u64.to_le_bytes());
    f.extend_from_slice(&0u32.to_le_bytes());
    f.extend_from_slice(&0u32.to_le_bytes());
    // Channel record with a topic length of 0xFFFF_FFF0.
    let mut body = Vec::new();
    body.extend_from_slice(&1u16.to_le_bytes());
    body.extend_from_slice(&0u16.to_le_bytes());
    body.extend_from_slice(&0xFFFF_FFF0u32.to_le_bytes());
    body.extend_from_slice(b"/map/points!");
    f.push(0x04);
    f.extend_from_slice(&(body.len() as u64).to_le_bytes());
    f.extend_from_slice(&body);
    let err = scene_from_mcap_bytes(&f).unwrap_err();
    assert!(err.to_string().contains("malformed"), "{err}");

    // A record claiming an enormous length in a small file.
    let mut g = f[..8 + 1 + 8 + 8].to_vec();
    g.push(0x04);
    g.extend_from_slice(&(u64::MAX / 2).to_le_bytes());
    g.extend_from_slice(&[0; 32]);
    let err = scene_from_mcap_bytes(&g).unwrap_err();
    assert!(matches!(err, Error::Mcap { .. }), "{err}");
    assert_eq!(record_limit(100), (100 * 1024) + (1 << 20));
}

/// A zstd chunk whose header claims a huge uncompressed size.
#[test]
fn hostile_chunk_size_is_rejected() {
    let bytes = scene_to_mcap_bytes(&scene()).unwrap();
    // Find the first chunk record (opcode 0x06) after the header and patch its
    // uncompressed_size (8 bytes after start and end time).
    let mut pos = 8;
    let mut patched = bytes.clone();
    loop {
        let op = bytes[pos];
        let len = u64::from_le_bytes(bytes[pos + 1..pos + 9].try_into().unwrap()) as usize;
        if op == 0x06 {
            let at = pos + 9 + 16;
            patched[at..at + 8].copy_from_slice(&(1u64 << 40).to_le_bytes());
            break;
        }
        pos += 9 + len;
    }
    let err = scene_from_mcap_bytes(&patched).unwrap_err();
    assert!(matches!(err, Error::Mcap { .. }), "{err}");
}

#[cfg(unix)]
#[test]
fn atomic_writes_are_readable_by_all_and_keep_replaced_permissions() {
    use std::os::unix::fs::PermissionsExt;
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("scene.mcap");
    write_scene_mcap(&scene(), &path).unwrap();
    let mode = |p: &Path| std::fs::metadata(p).unwrap().permissions().mode() & 0o777;
    assert_eq!(mode(&path), 0o644);
    std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o600)).unwrap();
    write_scene_mcap(&scene(), &path).unwrap();
    assert_eq!(mode(&path), 0o600);
}

/// Decodes every message of `topic` with its log time.
fn messages<T: foxglove::Decode + Default>(bytes: &[u8], topic: &str) -> Vec<(u64, T)> {
    let mut out = Vec::new();
    for m in mcap::MessageStream::new(bytes).unwrap() {
        let m = m.unwrap();
        if m.channel.topic == topic {
            out.push((m.log_time, T::decode(&m.data[..]).unwrap()));
        }
    }
    out
}

#[test]
fn plan_mcap_holds_the_scene_each_tpsm_and_path_and_the_motion() {
    use limp_scene_io::plan_mcap::{
        TOPIC_PATH, TOPIC_PLAN_EVENTS, TOPIC_SUBGOAL, TOPIC_TPSM, plan_to_mcap_bytes,
    };
    use limp_scene_io::{PathLayer, PlanLayers, RunPose, TpsmLayer};
    let s = scene();
    let [nx, ny] = s.nav_grid().dims();
    let n = nx * ny;
    // Step 0: progress on the left half, forbidden in the first row; goal = cell 5.
    let values: Vec<i8> = (0..n)
        .map(|i| match (i % nx < nx / 2, i < nx) {
            (_, true) => -1,
            (true, false) => 1,
            (false, false) => 0,
        })
        .collect();
    let mut goal = vec![false; n];
    goal[nx + 5] = true;
    let layers = PlanLayers {
        tpsms: vec![TpsmLayer {
            step: 2,
            time: 3.0,
            subgoal: "I should be near the [sofa]".into(),
            values: values.clone(),
            goal: goal.clone(),
        }],
        paths: vec![PathLayer {
            step: 2,
            label: "go near sofa_1 (2.00 m)".into(),
            points: vec![[1.0, 1.0, 0.0], [3.0, 1.0, 0.0]],
        }],
        poses: vec![
            RunPose {
                time: 3.0,
                x: 1.0,
                y: 1.0,
                yaw: 0.0,
            },
            RunPose {
                time: 5.5,
                x: 3.0,
                y: 1.0,
                yaw: std::f64::consts::FRAC_PI_2,
            },
        ],
        events: vec![(5.5, "step 4: pick mug_1".into())],
        plan_json: Some("{\"verified\": true}".into()),
    };
    let bytes = plan_to_mcap_bytes(&s, &layers).unwrap();
    // Still a scene MCAP.
    assert_eq!(scene_from_mcap_bytes(&bytes).unwrap(), s);
    let grids = messages::<fx::Grid>(&bytes, TOPIC_TPSM);
    assert_eq!(grids.len(), 1);
    let (time, grid) = &grids[0];
    assert_eq!(*time, 3_000_000_000);
    assert_eq!(grid.column_count as usize, nx);
    assert_eq!(grid.cell_stride, 6);
    assert_eq!(grid.data.len(), n * 6);
    for i in 0..n {
        let cell = &grid.data[i * 6..i * 6 + 6];
        assert_eq!(cell[0] as i8, values[i], "cell {i}");
        assert_eq!(cell[1] == 1, goal[i], "cell {i}");
        let red = cell[2] > 150 && cell[3] < 100;
        assert_eq!(red, values[i] == -1, "cell {i} is red iff forbidden");
    }
    let logs = messages::<fx::Log>(&bytes, TOPIC_SUBGOAL);
    assert_eq!(logs.len(), 1);
    assert_eq!(logs[0].1.message, "step 3: I should be near the [sofa]");
    let paths = messages::<fx::SceneUpdate>(&bytes, TOPIC_PATH);
    assert_eq!(paths.len(), 1);
    let entity = &paths[0].1.entities[0];
    assert_eq!(entity.id, "step_3");
    let xs: Vec<f64> = entity.lines[0].points.iter().map(|p| p.x).collect();
    assert_eq!(xs, vec![1.0, 3.0]);
    assert!(entity.texts[0].text.starts_with("3. go near sofa_1"));
    // The robot: the start transform at 0, then each pose at its time.
    let tf = messages::<fx::FrameTransform>(&bytes, "/tf");
    let times: Vec<u64> = tf.iter().map(|(t, _)| *t).collect();
    assert_eq!(times, vec![0, 3_000_000_000, 5_500_000_000]);
    let last = &tf[2].1;
    assert_eq!(last.child_frame_id, "base_link");
    assert_eq!(last.translation.as_ref().unwrap().x, 3.0);
    let q = last.rotation.as_ref().unwrap();
    assert!((2.0 * q.z.atan2(q.w) - std::f64::consts::FRAC_PI_2).abs() < 1e-9);
    let events = messages::<fx::Log>(&bytes, TOPIC_PLAN_EVENTS);
    assert_eq!(events.len(), 1);
    assert_eq!(events[0].0, 5_500_000_000);
    assert_eq!(events[0].1.message, "step 4: pick mug_1");
    let reader = mcap::Summary::read(&bytes).unwrap().unwrap();
    let index = reader
        .metadata_indexes
        .iter()
        .find(|m| m.name == "limp.plan")
        .unwrap();
    let meta = mcap::read::metadata(&bytes, index).unwrap();
    assert_eq!(meta.metadata["json"], "{\"verified\": true}");
}

#[test]
fn plan_mcap_rejects_a_tpsm_of_the_wrong_size() {
    use limp_scene_io::plan_mcap::plan_to_mcap_bytes;
    use limp_scene_io::{PlanLayers, TpsmLayer};
    let layers = PlanLayers {
        tpsms: vec![TpsmLayer {
            step: 0,
            time: 0.0,
            subgoal: String::new(),
            values: vec![0; 7],
            goal: vec![false; 7],
        }],
        ..PlanLayers::default()
    };
    let err = plan_to_mcap_bytes(&scene(), &layers).unwrap_err();
    assert!(
        matches!(&err, Error::Message { topic, message } if topic == "/plan/tpsm" && message.contains("7 values")),
        "{err}"
    );
}

/// A perception-style scene: a point cloud of a 4 m x 3 m room's walls, a table seen as
/// points, and detected objects that are not obstacles.
fn room_cloud() -> (SceneSpec, Vec<[f64; 3]>) {
    let spec = SceneSpec::from_json(
        r#"{ "name": "cloud", "bounds": {"min": [0, 0, 0], "max": [4, 3, 2]}, "resolution": 0.1,
          "robot": {"start": [1.0, 1.5, 0.0], "radius": 0.3, "height": 0.8},
          "objects": [{"id": "mug_1", "label": "mug", "center": [3.0, 1.5, 0.8], "obstacle": false}] }"#,
    )
    .unwrap();
    let mut points = Vec::new();
    // The wall x = 3.95 (one voxel column), every 5 cm up to 1 m.
    for j in 0..60 {
        for k in 0..20 {
            points.push([
                3.95,
                0.025 + 0.05 * f64::from(j),
                0.025 + 0.05 * f64::from(k),
            ]);
        }
    }
    // A table top at z 0.7 over [2.5, 3.5] x [1, 2].
    for i in 0..10 {
        for j in 0..10 {
            points.push([2.55 + 0.1 * f64::from(i), 1.05 + 0.1 * f64::from(j), 0.75]);
        }
    }
    // Outside the bounds: left out.
    points.push([9.0, 9.0, 9.0]);
    (spec, points)
}

#[test]
fn a_scene_from_points_has_exactly_the_points_cells_and_round_trips() {
    let (spec, points) = room_cloud();
    let s = Scene::from_points(&spec, &points).unwrap();
    let v = s.voxels();
    // Wall: 1 x 30 x 10 cells; table: 10 x 10 x 1.
    assert_eq!(v.occupied_count(), 30 * 10 + 10 * 10);
    assert!(v.is_occupied([39, 0, 0]) && v.is_occupied([39, 29, 9]));
    assert!(!v.is_occupied([39, 0, 10]));
    assert!(v.is_occupied([25, 10, 7]) && !v.is_occupied([25, 10, 6]));
    let nav = s.nav_grid();
    assert!(nav.is_occupied([39, 15]) && nav.is_occupied([30, 15]));
    assert!(!nav.is_occupied([10, 15]));
    assert_eq!(s.objects().len(), 1);
    let back = scene_from_mcap_bytes(&scene_to_mcap_bytes(&s).unwrap()).unwrap();
    assert_eq!(back, s);
}

#[test]
fn a_non_finite_point_is_named_by_its_row() {
    let (spec, mut points) = room_cloud();
    points[7] = [1.0, f64::NAN, 0.0];
    let err = Scene::from_points(&spec, &points).unwrap_err();
    assert_eq!(err.field_errors()[0].field, "points[7]", "{err}");
}

#[test]
fn fit_bounds_holds_points_objects_and_start_with_a_voxel_margin() {
    let (mut spec, _) = room_cloud();
    spec.fit_bounds(&[[0.5, 0.5, 0.0], [3.2, 2.0, 1.2], [f64::INFINITY, 0.0, 0.0]]);
    // Points span x 0.5..3.2, y 0.5..2.0, z 0..1.2; the mug (no size) is at (3, 1.5, 0.8);
    // the robot's disc x 0.7..1.3, y 1.2..1.8. Grown by 0.1.
    let close = |a: [f64; 3], b: [f64; 3]| a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-12);
    assert!(
        close(spec.bounds.min, [0.4, 0.4, -0.1]),
        "{:?}",
        spec.bounds.min
    );
    assert!(
        close(spec.bounds.max, [3.3, 2.1, 1.3]),
        "{:?}",
        spec.bounds.max
    );
    // With the points alone near the start, the robot's disc sets the bounds.
    spec.objects.clear();
    spec.fit_bounds(&[[1.0, 1.5, 0.5]]);
    assert!(
        close(spec.bounds.min, [0.6, 1.1, -0.1]),
        "{:?}",
        spec.bounds.min
    );
    assert!(
        close(spec.bounds.max, [1.4, 1.9, 0.6]),
        "{:?}",
        spec.bounds.max
    );
}

#[test]
fn perception_evidence_round_trips_and_bad_evidence_is_named() {
    let (mut spec, points) = room_cloud();
    spec.objects[0].evidence = vec![
        limp_scene_io::Evidence {
            frame: "00001".into(),
            label: "mug".into(),
            score: 0.75,
            points: 412,
        },
        limp_scene_io::Evidence {
            frame: "00003".into(),
            label: "cup".into(),
            score: 0.5,
            points: 97,
        },
    ];
    let s = Scene::from_points(&spec, &points).unwrap();
    let bytes = scene_to_mcap_bytes(&s).unwrap();
    let back = scene_from_mcap_bytes(&bytes).unwrap();
    assert_eq!(back.objects()[0].evidence, spec.objects[0].evidence);
    assert_eq!(back, s);
    // The spec form keeps it too.
    let again = SceneSpec::from_json(&s.to_spec().to_json().unwrap()).unwrap();
    assert_eq!(again.objects[0].evidence.len(), 2);

    spec.objects[0].evidence[1].score = 1.5;
    let err = Scene::from_points(&spec, &points).unwrap_err();
    assert_eq!(
        err.field_errors()[0].field,
        "objects[0].evidence[1].score",
        "{err}"
    );

    let msg = scene_from_mcap_bytes(&rebuild(
        |topic: &str, data: &mut Vec<u8>| {
            if topic == TOPIC_OBJECTS {
                let mut u: fx::SceneUpdate = foxglove::Decode::decode(&data[..]).unwrap();
                u.entities[0].metadata.push(fx::KeyValuePair {
                    key: "evidence".into(),
                    value: "[{\"frame\": 3}]".into(),
                });
                *data = enc(&u);
            }
        },
        |_| {},
    ))
    .unwrap_err()
    .to_string();
    assert!(msg.contains("metadata `evidence` is not a list"), "{msg}");
}
