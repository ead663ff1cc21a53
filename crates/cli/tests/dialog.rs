//! `limp plan --interactive` with answers piped into stdin: the dialog lists the objects
//! each referent matches in the scene, a number pins the referent (the plan targets that
//! object, records the pin, and `limp verify` grounds the same way), `a` keeps all.
#![allow(clippy::unwrap_used)]

mod common;
use common::{fixture, limp, text};

use std::io::Write;
use std::path::Path;
use std::process::{Command, Output, Stdio};

use serde_json::Value;

/// `limp plan --interactive` for "go to the table" in lab_lounge, writing `out`.
fn plan_interactively(answers: &str, out: &Path) -> Output {
    let map = fixture("lab_lounge");
    let mut child = Command::new(env!("CARGO_BIN_EXE_limp"))
        .args([
            "plan",
            "--map",
            map.to_str().unwrap(),
            "--instruction",
            "go to the table",
            "--interactive",
            "--output",
            out.to_str().unwrap(),
        ])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(answers.as_bytes())
        .unwrap();
    child.wait_with_output().unwrap()
}

fn read_json(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn a_number_pins_the_referent_in_the_plan_and_in_verify() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("plan.json");
    let out = plan_interactively("2\ny\ny\n", &path);
    let (stdout, stderr) = (text(&out.stdout), text(&out.stderr));
    assert_eq!(out.status.code(), Some(0), "{stdout}\n{stderr}");
    assert!(
        stderr.contains(
            "    * table
        # id      label    x     y distance
        1 table_1 table 3.65 11.00   5.66 m
        2 table_2 table 8.60  6.30   7.61 m
Which table do you mean? A number (1-2) picks one, a (or empty) keeps all, r rephrases:
> Pinned table to table_2.
"
        ),
        "{stderr}"
    );
    assert!(stdout.contains("  table -> table_2\n"), "{stdout}");
    let plan = read_json(&path);
    assert_eq!(plan["pins"], serde_json::json!({"table": "table_2"}));
    let targets: Vec<&str> = plan["steps"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|s| s["target_id"].as_str())
        .collect();
    assert_eq!(targets, ["table_2"]);
    let map = fixture("lab_lounge");
    let verify = limp(&[
        "verify",
        "--plan",
        path.to_str().unwrap(),
        "--map",
        map.to_str().unwrap(),
    ]);
    assert_eq!(verify.status.code(), Some(0), "{}", text(&verify.stderr));
    // A pin the referent does not match is refused by name.
    let mut bad = plan.clone();
    bad["pins"]["table"] = Value::from("chair_1");
    let bad_path = dir.path().join("bad.json");
    std::fs::write(&bad_path, bad.to_string()).unwrap();
    let verify = limp(&[
        "verify",
        "--plan",
        bad_path.to_str().unwrap(),
        "--map",
        map.to_str().unwrap(),
    ]);
    let stderr = text(&verify.stderr);
    assert_eq!(verify.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("chair_1"), "{stderr}");
}

#[test]
fn keeping_all_matches_plans_as_without_the_dialog() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("plan.json");
    let out = plan_interactively("a\ny\ny\n", &path);
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert!(stdout.contains("  table -> table_1, table_2\n"), "{stdout}");
    let plan = read_json(&path);
    assert!(plan.get("pins").is_none(), "{plan}");
    // "r" goes to the correction: the corrected instruction is translated and asked about.
    let out = plan_interactively("r\ngo to the red chair\ny\ny\n", &path);
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    assert!(
        stderr.contains("Please type the corrected instruction:"),
        "{stderr}"
    );
    assert!(
        text(&out.stdout).contains("red_chair -> red_chair_1"),
        "{}",
        text(&out.stdout)
    );
}
