//! What `limp plan`, `limp ground` and `limp verify` say when grounding is not a clean
//! single answer: an ambiguous singular referent is reported (and refused under
//! `--strict`), a referent that grounds to nothing and a contradictory task are "no
//! answer" (exit 1) with the reason, each cause said once, and a relation that misses by
//! a little names the threshold to widen.
#![allow(clippy::unwrap_used)]

mod common;
use common::{fixture, limp_text, plan_fixture, text};

#[test]
fn an_ambiguous_singular_referent_is_reported_and_strict_refuses_it() {
    // lab_lounge has two tables labelled exactly "table".
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("plan.json");
    let out = plan_fixture(
        "lab_lounge",
        "F near[table]",
        &["--output", json.to_str().unwrap()],
    );
    let stdout = text(&out.stdout);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(stdout.contains("table -> table_1, table_2"), "{stdout}");
    assert!(
        stdout.contains("ambiguous: one object meant, 2 match"),
        "{stdout}"
    );
    let plan: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let table = &plan["referents"][0];
    assert_eq!(table["crd"], "table");
    let chosen = table["ambiguity"]["chosen"].as_array().unwrap();
    assert_eq!(chosen.len(), 1);
    assert_eq!(chosen[0], plan["steps"][0]["target_id"]);

    // A plural referent, and an avoided one, are not ambiguous.
    let out = plan_fixture("lab_lounge", "F near[tree] & G !near[table]", &[]);
    let stdout = text(&out.stdout);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(!stdout.contains("ambiguous"), "{stdout}");

    let out = plan_fixture("lab_lounge", "F near[table]", &["--strict"]);
    assert_eq!(out.status.code(), Some(1));
    let stderr = text(&out.stderr);
    assert!(stderr.contains("--strict refuses to choose"), "{stderr}");
    assert!(stderr.contains("table_1, table_2"), "{stderr}");
    // Naming it precisely satisfies --strict.
    let out = plan_fixture("lab_lounge", "F near[brown_table]", &["--strict"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
}

#[test]
fn grounding_to_nothing_is_no_answer_in_plan_ground_and_verify() {
    let map = fixture("lab_lounge");
    let map = map.to_str().unwrap();
    let (code, _, err) = limp_text(&["plan", "--map", map, "--ltl", "F near[xylophone]"]);
    assert_eq!(code, 1, "{err}");
    assert!(err.starts_with("no answer: "), "{err}");
    assert!(err.contains("xylophone"), "{err}");
    assert!(err.contains("no label in the scene is close"), "{err}");
    let lines: Vec<&str> = err.lines().collect();
    let mut unique = lines.clone();
    unique.dedup();
    assert_eq!(lines, unique, "a cause repeated: {err}");
    assert!(
        lines
            .iter()
            .all(|l| !l.starts_with("  Cause:") || !lines[0].contains(&l[9..])),
        "a cause repeats the message: {err}"
    );
    let (code, _, err) = limp_text(&["ground", "--map", map, "xylophone"]);
    assert_eq!(code, 1, "{err}");

    // A plan whose formula names what the scene lacks: verify says so, exit 1.
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("plan.json");
    let (code, _, err) = limp_text(&[
        "plan",
        "--map",
        map,
        "--ltl",
        "F near[tree]",
        "--output",
        json.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let plan = std::fs::read_to_string(&json).unwrap();
    assert!(plan.contains("\"formula\": \"F near[tree]\""), "{plan}");
    let plan = plan.replace(
        "\"formula\": \"F near[tree]\"",
        "\"formula\": \"F near[xylophone]\"",
    );
    std::fs::write(&json, plan).unwrap();
    let (code, _, err) = limp_text(&["verify", "--plan", json.to_str().unwrap(), "--map", map]);
    assert_eq!(code, 1, "{err}");
    assert!(err.starts_with("not verified: "), "{err}");
    assert!(err.contains("xylophone"), "{err}");
}

#[test]
fn a_contradictory_task_names_its_conflicting_parts() {
    let out = plan_fixture(
        "lab_lounge",
        "F near[fridge] & G !near[fridge] & F near[tree]",
        &[],
    );
    assert_eq!(out.status.code(), Some(1));
    let stderr = text(&out.stderr);
    assert!(stderr.contains("the task is contradictory"), "{stderr}");
    assert!(
        stderr.contains("`F near[fridge]` and `G !near[fridge]` cannot both hold"),
        "{stderr}"
    );
    assert!(!stderr.contains("start pose"), "{stderr}");
}

#[test]
fn a_near_miss_names_the_threshold_to_widen() {
    // No chair is within 0.5 m (nor, graded, 1 m) of the tree: the message says which
    // threshold would accept the nearest.
    let map = fixture("lab_lounge");
    let (code, _, err) = limp_text(&[
        "ground",
        "--map",
        map.to_str().unwrap(),
        "--strict",
        "chair::isnextto(tree)",
    ]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("--comparator-threshold isnextto="), "{err}");
}
