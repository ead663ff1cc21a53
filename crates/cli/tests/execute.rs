//! `limp execute --sim`: a plan carried out in the simulator, its trace and run MCAP, and
//! the bad inputs that must be refused before the robot moves.
#![allow(clippy::unwrap_used, missing_docs)]

mod common;

use common::limp_text;

fn fixture(name: &str) -> String {
    format!(
        "{}/../../fixtures/scenes/{name}.json",
        env!("CARGO_MANIFEST_DIR")
    )
}

const DELIVER: &str =
    "F(near[sprite_can] & F(pick[sprite_can] & F(near[sink] & F release[sprite_can, sink])))";

/// Plans `formula` in the kitchen into `dir/plan.json`.
fn kitchen_plan(dir: &std::path::Path, formula: &str) -> String {
    let plan = dir.join("plan.json").display().to_string();
    let (code, _, err) = limp_text(&[
        "plan",
        "--map",
        &fixture("kitchen_lounge"),
        "--ltl",
        formula,
        "--output",
        &plan,
    ]);
    assert_eq!(code, 0, "{err}");
    plan
}

#[test]
fn a_plan_runs_with_perturbations_and_its_trace_is_verified() {
    let dir = tempfile::tempdir().unwrap();
    let plan = kitchen_plan(dir.path(), DELIVER);
    let events = dir.path().join("events.json");
    std::fs::write(
        &events,
        r#"{"format": "limp-sim-events/1", "events": [{"at": 0, "fail_grasp": {"id": "sprite_1", "times": 1}}]}"#,
    )
    .unwrap();
    let trace = dir.path().join("trace.json");
    let mcap = dir.path().join("run.mcap");
    let (code, out, err) = limp_text(&[
        "execute",
        "--plan",
        &plan,
        "--map",
        &fixture("kitchen_lounge"),
        "--sim",
        "--events",
        events.to_str().unwrap(),
        "--trace",
        trace.to_str().unwrap(),
        "--mcap-out",
        mcap.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{out}\n{err}");
    assert!(out.contains("pick sprite_1: failed"), "{out}");
    assert!(out.contains("release sprite_1 at sink_1: done"), "{out}");
    assert!(out.contains("executed trace verified: yes"), "{out}");
    let trace: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&trace).unwrap()).unwrap();
    assert_eq!(trace["format"], "limp-trace/1");
    assert!(trace["poses"].as_array().unwrap().len() > 50);
    // The run MCAP is still a scene MCAP.
    let (code, out, err) = limp_text(&["scene", "inspect", mcap.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("kitchen_lounge"), "{out}");
}

#[test]
fn bad_events_another_scenes_plan_and_a_broken_plan_are_refused_with_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let plan = kitchen_plan(dir.path(), "F near[sink]");
    let events = dir.path().join("events.json");
    std::fs::write(
        &events,
        r#"{"format": "limp-sim-events/1", "events": [{"at": 1, "move_object": {"id": "mug_9", "to": [1, 1, 0.5]}}]}"#,
    )
    .unwrap();
    let trace = dir.path().join("trace.json");
    let (code, _, err) = limp_text(&[
        "execute",
        "--plan",
        &plan,
        "--map",
        &fixture("kitchen_lounge"),
        "--sim",
        "--events",
        events.to_str().unwrap(),
        "--trace",
        trace.to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("mug_9"), "{err}");
    assert!(!trace.exists(), "nothing is written on bad input");

    let (code, _, err) = limp_text(&[
        "execute",
        "--plan",
        &plan,
        "--map",
        &fixture("home"),
        "--sim",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("kitchen_lounge"), "{err}");

    let broken = dir.path().join("broken.json");
    std::fs::write(&broken, "{\"formula\": ").unwrap();
    let (code, _, err) = limp_text(&[
        "execute",
        "--plan",
        broken.to_str().unwrap(),
        "--map",
        &fixture("home"),
        "--sim",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("broken.json"), "{err}");
}
