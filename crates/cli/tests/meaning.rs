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

/// `fixtures/grounding/meaning.json`: an exact label beside a synonym, a qualified label
/// sharing a word, a chair at the white desk and one 4.6 m away on the same side, two
/// same-label tables, and a bag 0.70 m from a seat.
fn meaning_scene() -> String {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/grounding/meaning.json")
        .to_str()
        .unwrap()
        .to_owned()
}

/// `limp ground --json` of `crd` (with `extra` flags): the exit code and the report.
fn ground_json(crd: &str, extra: &[&str]) -> (i32, serde_json::Value) {
    let scene = meaning_scene();
    let mut args = vec!["ground", "--json", "--map", scene.as_str()];
    args.extend_from_slice(extra);
    args.push(crd);
    let (code, out, err) = limp_text(&args);
    (
        code,
        serde_json::from_str(&out).unwrap_or_else(|e| panic!("{e}: {out}{err}")),
    )
}

/// The root node's candidates as (id, rule, verdict).
fn candidates(report: &serde_json::Value) -> Vec<(String, String, String)> {
    let explanation = &report["explanation"];
    let root = &explanation["nodes"][explanation["root"].as_u64().unwrap() as usize];
    root["candidates"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| {
            (
                c["id"].as_str().unwrap().to_owned(),
                c["label_match"]["kind"].as_str().unwrap().to_owned(),
                c["verdict"]["verdict"].as_str().unwrap().to_owned(),
            )
        })
        .collect()
}

fn ids(report: &serde_json::Value) -> Vec<&str> {
    report["matches"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["id"].as_str().unwrap())
        .collect()
}

#[test]
fn each_grounding_case_of_the_meaning_scene_follows_its_rule() {
    let c =
        |id: &str, rule: &str, verdict: &str| (id.to_owned(), rule.to_owned(), verdict.to_owned());

    let (code, r) = ground_json("dustbin", &[]);
    assert_eq!((code, ids(&r)), (0, vec!["dustbin_1"]));
    assert_eq!(
        candidates(&r),
        [
            c("trash_can_1", "synonym", "outranked"),
            c("dustbin_1", "exact", "accepted")
        ]
    );

    let explanation = &r["explanation"];
    let root = &explanation["nodes"][explanation["root"].as_u64().unwrap() as usize];
    let ranks: Vec<u64> = root["candidates"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["rank"].as_u64().unwrap())
        .collect();
    assert_eq!(ranks, [3, 1], "synonym, exact");

    let (_, r) = ground_json("purple_elevator", &[]);
    assert_eq!(ids(&r), ["elevator_1"]);
    assert_eq!(
        candidates(&r),
        [
            c("elevator_1", "exact", "accepted"),
            c("elevator_2", "head", "outranked")
        ]
    );

    let (_, r) = ground_json("chair::isrightof(white_desk)", &[]);
    assert_eq!(ids(&r), ["chair_near"]);
    let far = candidates(&r)
        .into_iter()
        .find(|(id, ..)| id == "chair_far")
        .unwrap();
    assert_eq!(far.2, "rejected");
    // With a 5 cm range even the near chair (0.2 m away) is out of the tolerance band
    // (0.1 m): no answer, and never the far chair.
    let (code, r) = ground_json(
        "chair::isrightof(white_desk)",
        &["--comparator-threshold", "direction_range=0.05"],
    );
    assert_eq!((code, ids(&r)), (1, Vec::<&str>::new()));

    // Several same-label anchors: the chair left of either table is the one beside table_1.
    let (_, r) = ground_json("chair::isleftof(table)", &[]);
    assert_eq!(ids(&r), ["chair_a"]);
    let (_, r) = ground_json("table", &[]);
    assert_eq!(ids(&r), ["table_1", "table_2"]);

    // Graded next to: the nearest match, and --strict refuses it.
    let (code, r) = ground_json("brown_bag::isnextto(green_seat)", &[]);
    assert_eq!((code, ids(&r)), (0, vec!["bag_1"]));
    assert_eq!(candidates(&r), [c("bag_1", "exact", "nearest")]);
    let (code, r) = ground_json("brown_bag::isnextto(green_seat)", &["--strict"]);
    assert_eq!((code, ids(&r)), (1, Vec::<&str>::new()));
    let message = r["failure"]["message"].as_str().unwrap();
    assert!(
        message.contains("--comparator-threshold isnextto=0.7"),
        "{message}"
    );
}

#[test]
fn the_meaning_scene_plan_reports_the_ambiguous_table() {
    let scene = meaning_scene();
    let (code, out, err) = limp_text(&["plan", "--map", &scene, "--ltl", "F near[table]"]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("ambiguous: one object meant, 2 match; the plan chose table_1"),
        "{out}"
    );
    let (code, _, err) = limp_text(&[
        "plan",
        "--map",
        &scene,
        "--ltl",
        "F near[table]",
        "--strict",
    ]);
    assert_eq!(code, 1, "{err}");
}

#[test]
fn a_nearest_match_is_said_in_the_plan() {
    let scene = meaning_scene();
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("plan.json");
    let (code, out, err) = limp_text(&[
        "plan",
        "--map",
        &scene,
        "--ltl",
        "F near[brown_bag::isnextto(green_seat)]",
        "--output",
        json.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let said = "nearest match: bag_1: isnextto(seat_1): gap 0.70 m, over the 0.50 m threshold";
    assert!(out.contains(said), "{out}");
    let plan: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(
        plan["referents"][0]["nearest_matches"][0],
        "bag_1: isnextto(seat_1): gap 0.70 m, over the 0.50 m threshold"
    );
    let (code, _, _) = limp_text(&[
        "plan",
        "--map",
        &scene,
        "--ltl",
        "F near[brown_bag::isnextto(green_seat)]",
        "--strict",
    ]);
    assert_eq!(code, 1);
}
