//! `limp plan` and `limp verify` end to end on every fixture scene: the plan JSON, the
//! SVG and the plan MCAP are written, the plan verifies against the plan MCAP, tampered
//! plans are rejected (exit 1 with the reason), infeasible requests exit 1 naming the
//! subgoal without writing anything, and bad input exits 2 naming what is wrong. The
//! plan MCAP moves the robot along the path, each skill at the time the robot is there.
#![allow(clippy::unwrap_used)]

mod common;
use common::{fixture, limp, plan_fixture, text};

use std::path::{Path, PathBuf};
use std::process::Output;

use serde_json::Value;

/// One task per fixture scene, covering the task types.
const TASKS: [(&str, &str); 5] = [
    (
        "lab_lounge",
        "F(near[green_plush_toy] & F(pick[green_plush_toy] & F(near[whiteboard::isinfrontof(green_plush_toy)] & F release[green_plush_toy, whiteboard::isinfrontof(green_plush_toy)]))) & G !near[red_sofa]",
    ),
    (
        "office_floor",
        "F(near[front_desk] & F(near[staircase] & F near[classroom])) & G !near[purple_elevator]",
    ),
    (
        "kitchen_lounge",
        "F(pick[coke_can] & (!near[grey_sofa] U release[coke_can, sink]))",
    ),
    ("home", "F near[toilet] & F near[fridge] & F near[bed]"),
    (
        "apartment",
        "F(near[bed] & F(near[kettle] | near[stove])) & F near[front_door]",
    ),
];

#[test]
fn every_fixture_scene_plans_verifies_and_writes_all_outputs() {
    let dir = tempfile::tempdir().unwrap();
    for (scene, formula) in TASKS {
        let json = dir.path().join(format!("{scene}.json"));
        let svg = dir.path().join(format!("{scene}.svg"));
        let mcap = dir.path().join(format!("{scene}.mcap"));
        let out = plan_fixture(
            scene,
            formula,
            &[
                "--output",
                json.to_str().unwrap(),
                "--svg",
                svg.to_str().unwrap(),
                "--mcap-out",
                mcap.to_str().unwrap(),
            ],
        );
        let stdout = text(&out.stdout);
        assert!(out.status.success(), "{scene}: {}", text(&out.stderr));
        assert!(stdout.contains("verified: yes"), "{scene}: {stdout}");
        let plan: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
        assert_eq!(plan["verified"], true);
        assert_eq!(plan["scene"], scene);
        // Every step of the summary is listed, numbered.
        let steps = plan["steps"].as_array().unwrap();
        for k in 1..=steps.len() {
            assert!(stdout.contains(&format!("  {k}. ")), "{scene}: {stdout}");
        }
        assert!(std::fs::read_to_string(&svg).unwrap().starts_with("<svg"));
        // The plan MCAP is a scene: the plan verifies against it.
        let v = limp(&[
            "verify",
            "--plan",
            json.to_str().unwrap(),
            "--map",
            mcap.to_str().unwrap(),
        ]);
        assert!(v.status.success(), "{scene}: {}", text(&v.stderr));
    }
}

/// Plans the lab-lounge task (also writing `plan.mcap` in the dir) and returns (dir,
/// plan JSON path, plan).
fn lab_plan() -> (tempfile::TempDir, PathBuf, Value) {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("plan.json");
    let mcap = dir.path().join("plan.mcap");
    let out = plan_fixture(
        "lab_lounge",
        TASKS[0].1,
        &[
            "--output",
            json.to_str().unwrap(),
            "--mcap-out",
            mcap.to_str().unwrap(),
        ],
    );
    assert!(out.status.success(), "{}", text(&out.stderr));
    let plan = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    (dir, json, plan)
}

fn verify(plan: &Value, dir: &Path) -> Output {
    let path = dir.join("tampered.json");
    std::fs::write(&path, serde_json::to_string(plan).unwrap()).unwrap();
    let map = fixture("lab_lounge");
    limp(&[
        "verify",
        "--plan",
        path.to_str().unwrap(),
        "--map",
        map.to_str().unwrap(),
    ])
}

#[test]
fn verify_rejects_tampered_plans_with_the_reason() {
    let (dir, _, plan) = lab_plan();
    assert!(verify(&plan, dir.path()).status.success());

    // The pick removed: releasing needs a held object.
    let mut no_pick = plan.clone();
    no_pick["steps"].as_array_mut().unwrap().remove(1);
    let out = verify(&no_pick, dir.path());
    assert_eq!(out.status.code(), Some(1));
    assert!(!text(&out.stderr).is_empty());

    // The last step removed: the task is unfinished.
    let mut unfinished = plan.clone();
    unfinished["steps"].as_array_mut().unwrap().pop();
    let out = verify(&unfinished, dir.path());
    assert_eq!(out.status.code(), Some(1));

    // A waypoint moved into the red sofa (10, 2.2), which the formula forbids and which
    // is an obstacle.
    let mut through = plan.clone();
    let path = through["steps"][0]["path"].as_array_mut().unwrap();
    let last = path.len() - 1;
    path.insert(last, serde_json::json!([10.0, 2.2, 0.0]));
    let out = verify(&through, dir.path());
    assert_eq!(out.status.code(), Some(1), "{}", text(&out.stdout));
}

#[test]
fn infeasible_requests_exit_1_naming_the_subgoal_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("plan.json");
    let map = fixture("lab_lounge");
    // Reach the red sofa without ever being near it.
    let out = limp(&[
        "plan",
        "--map",
        map.to_str().unwrap(),
        "--ltl",
        "F near[red_sofa] & G !near[red_sofa]",
        "--output",
        json.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out.stderr));
    let err = text(&out.stderr);
    assert!(
        err.contains("no plan") || err.contains("no accepting"),
        "{err}"
    );
    assert!(!json.exists());
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}

#[test]
fn bad_input_exits_2_naming_the_problem() {
    let dir = tempfile::tempdir().unwrap();
    let map = fixture("lab_lounge");
    let map = map.to_str().unwrap();

    let out = limp(&["plan", "--map", map, "--ltl", "F near[sofa] &"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains('^'), "{}", text(&out.stderr));

    let out = limp(&[
        "plan",
        "--map",
        "/nonexistent/scene.json",
        "--ltl",
        "F near[sofa]",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("/nonexistent/scene.json"));

    let out = limp(&["plan", "--map", map, "--instruction", "  "]);
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("--instruction is empty"));

    let out = limp(&["plan", "--map", map, "--ltl", "F near[unicorn]"]);
    assert_ne!(out.status.code(), Some(0));
    assert!(
        text(&out.stderr).contains("unicorn"),
        "{}",
        text(&out.stderr)
    );

    let bad = dir.path().join("bad.json");
    std::fs::write(&bad, r#"{"formula": 3}"#).unwrap();
    let out = limp(&["verify", "--plan", bad.to_str().unwrap(), "--map", map]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out.stderr).contains("bad.json"),
        "{}",
        text(&out.stderr)
    );

    let nowhere = dir.path().join("missing/plan.json");
    let out = limp(&[
        "plan",
        "--map",
        map,
        "--ltl",
        "F near[red_sofa]",
        "--output",
        nowhere.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out.stderr).contains("missing"),
        "{}",
        text(&out.stderr)
    );
}

/// Each message of `topic` in the MCAP `bytes`, with its log time, decoded as `T`.
fn messages<T: foxglove::Decode + Default>(bytes: &[u8], topic: &str) -> Vec<(u64, T)> {
    mcap::MessageStream::new(bytes)
        .unwrap()
        .map(Result::unwrap)
        .filter(|m| m.channel.topic == topic)
        .map(|m| (m.log_time, T::decode(&m.data[..]).unwrap()))
        .collect()
}

#[test]
fn the_plan_mcap_moves_the_robot_along_the_path_with_each_skill_in_time() {
    use foxglove::messages::{FrameTransform, Log};
    let (dir, _, plan) = lab_plan();
    let spec: Value =
        serde_json::from_str(&std::fs::read_to_string(fixture("lab_lounge")).unwrap()).unwrap();
    let bytes = std::fs::read(dir.path().join("plan.mcap")).unwrap();
    let tf = messages::<FrameTransform>(&bytes, "/tf");
    let seconds = |n: u64| n as f64 / 1e9;
    let xy = |t: &FrameTransform| {
        let v = t.translation.as_ref().unwrap();
        [v.x, v.y]
    };
    let yaw = |t: &FrameTransform| {
        let q = t.rotation.as_ref().unwrap();
        2.0 * q.z.atan2(q.w)
    };
    let close = |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).hypot(a[1] - b[1]) < 1e-6;
    let point = |p: &Value| [p[0].as_f64().unwrap(), p[1].as_f64().unwrap()];

    // Time-ordered, at a plausible pace, from the start pose to the last path pose.
    assert!(tf.len() > 20, "{} transforms", tf.len());
    for w in tf.windows(2) {
        assert!(w[0].0 < w[1].0, "transforms out of order");
        assert_eq!(w[1].1.child_frame_id, "base_link");
        let speed = (xy(&w[1].1)[0] - xy(&w[0].1)[0]).hypot(xy(&w[1].1)[1] - xy(&w[0].1)[1])
            / seconds(w[1].0 - w[0].0);
        assert!(speed <= 1.0 + 1e-9, "{speed} m/s");
    }
    let (t0, first) = &tf[0];
    assert_eq!(*t0, 0);
    assert!(close(xy(first), point(&spec["robot"]["start"])));
    assert!((yaw(first) - spec["robot"]["yaw"].as_f64().unwrap()).abs() < 1e-9);
    let steps = plan["steps"].as_array().unwrap();
    let last_path = steps
        .iter()
        .rev()
        .find_map(|s| s["path"].as_array())
        .unwrap();
    assert!(close(
        xy(&tf[tf.len() - 1].1),
        point(last_path.last().unwrap())
    ));

    // One event per step at the time it begins, in order; a pick or release when the
    // robot has arrived at the end of the path before it, and not before.
    let events = messages::<Log>(&bytes, "/plan/events");
    assert_eq!(events.len(), steps.len());
    let mut arrived: Option<[f64; 2]> = None;
    let mut skills = Vec::new();
    for (k, (step, (time, log))) in steps.iter().zip(&events).enumerate() {
        assert!(
            log.message.starts_with(&format!("step {}: ", k + 1)),
            "{}",
            log.message
        );
        match step["path"].as_array() {
            Some(path) => arrived = Some(point(path.last().unwrap())),
            None => {
                let here = arrived.unwrap();
                let reached = tf.iter().find(|(_, t)| close(xy(t), here)).unwrap().0;
                assert!(*time >= reached && *time > 0, "{}", log.message);
                let (_, pose) = tf.iter().rev().find(|(t, _)| t <= time).unwrap();
                assert!(close(xy(pose), here), "{}", log.message);
                skills.push((step["skill"].as_str().unwrap().to_owned(), *time));
            }
        }
    }
    assert_eq!(
        skills.iter().map(|s| s.0.as_str()).collect::<Vec<_>>(),
        ["pick", "release"]
    );
    assert!(skills[0].1 < skills[1].1);
    assert!(events.windows(2).all(|w| w[0].0 <= w[1].0));
    // Each step's TPSM and subgoal appear when the step begins.
    let subgoals = messages::<Log>(&bytes, "/plan/subgoal");
    assert!(!subgoals.is_empty());
    for (time, log) in &subgoals {
        let k: usize = log.message["step ".len()..]
            .split(':')
            .next()
            .unwrap()
            .parse()
            .unwrap();
        assert_eq!(*time, events[k - 1].0, "{}", log.message);
    }
}
