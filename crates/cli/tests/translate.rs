//! `limp translate` and `limp plan --instruction` end to end through the real binary, with
//! the offline translator: the formula as the last stdout line for every task type of the
//! development set, the `--json` fields, exit 1 with the quoted span and the
//! `--translator llm` hint for a commonsense instruction, exit 2 for bad input, planning
//! an instruction in a fixture scene, and `--eval` with plan success in the fixture scenes
//! (counts computed, a deliberately wrong formula counted as a failure).
#![allow(clippy::unwrap_used)]

use serde_json::Value;
use std::path::PathBuf;
use std::process::{Command, Output};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn limp(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_limp"))
        .current_dir(root())
        .args(args)
        .output()
        .unwrap()
}

fn translate(instruction: &str, extra: &[&str]) -> Output {
    let mut args = vec!["translate", "--instruction", instruction];
    args.extend_from_slice(extra);
    limp(&args)
}

fn stdout(o: &Output) -> String {
    String::from_utf8(o.stdout.clone()).unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8(o.stderr.clone()).unwrap()
}

fn last_line(o: &Output) -> String {
    stdout(o).lines().last().unwrap_or_default().to_owned()
}

/// Same language, by `limp equiv` (exit 0).
fn equivalent(a: &str, b: &str) -> bool {
    let o = limp(&["equiv", a, b]);
    assert!(
        o.status.code() == Some(0) || o.status.code() == Some(1),
        "limp equiv {a} {b}: {}",
        stderr(&o)
    );
    o.status.code() == Some(0)
}

#[test]
fn the_formula_is_the_last_stdout_line_for_every_task_type() {
    let cases = [
        // navigation, sequencing
        (
            "Head to the kitchen, then stop by the bedroom.",
            "F(near[kitchen] & F near[bedroom])",
        ),
        (
            "visit the red sofa and the fridge in any order",
            "F near[red_sofa] & F near[fridge]",
        ),
        (
            "go to the lamp but first go to the desk",
            "F(near[desk] & F near[lamp])",
        ),
        // avoidance, global and scoped
        (
            "go to the door but stay away from the cat",
            "F near[door] & G !near[cat]",
        ),
        (
            "go to the sink without going near the oven, then go to the door",
            "!near[oven] U (near[sink] & F near[door])",
        ),
        (
            "go to the sink without going near the oven",
            "F near[sink] & G !near[oven]",
        ),
        // disjunction
        ("go to the sink or the oven", "F near[sink] | F near[oven]"),
        // counting, until
        (
            "visit the garage exactly twice",
            "F(near[garage] & F(!near[garage] & F near[garage])) & !F(near[garage] & F(!near[garage] & F(near[garage] & F(!near[garage] & F near[garage]))))",
        ),
        (
            "do not go to the garden until you have visited the porch",
            "!near[garden] U near[porch]",
        ),
        // pick and place, the speaker's location
        (
            "bring the cup to the table",
            "F(near[cup] & F(pick[cup] & F(near[table] & F release[cup, table])))",
        ),
        (
            "bring me the apple, I am sitting on the couch",
            "F(near[apple] & F(pick[apple] & F(near[couch] & F release[apple, couch])))",
        ),
        (
            "throw away the can",
            "F(near[can] & F(pick[can] & F(near[trash_bin] & F release[can, trash_bin])))",
        ),
        // spatial phrases, attributes, negated attributes
        (
            "go to the chair between the desk and the window",
            "F near[chair::isbetween(desk, window)]",
        ),
        (
            "go to the box under the table behind the sofa",
            "F near[box::isbelow(table::isbehind(sofa))]",
        ),
        (
            "go to any chair but not the blue one",
            "F(near[chair] & !near[blue_chair])",
        ),
        // discourse: corrections and back-references
        (
            "go to the lamp, actually ignore the last thing and go to the sofa",
            "F near[sofa]",
        ),
        (
            "There is a red sofa, a lamp and a desk. Go to the second item I mentioned.",
            "F near[lamp]",
        ),
    ];
    for (instruction, want) in cases {
        let o = translate(instruction, &[]);
        assert_eq!(o.status.code(), Some(0), "{instruction}: {}", stderr(&o));
        let got = last_line(&o);
        assert!(
            got == want || equivalent(&got, want),
            "{instruction}: got {got}, want {want}"
        );
        // The human part lists the referents and subgoals above the formula.
        let text = stdout(&o);
        assert!(text.starts_with("Referents:\n"), "{text}");
        assert!(text.contains("Subgoals:\n  1. "), "{text}");
    }
}

#[test]
fn json_has_the_formula_referents_subgoals_and_phrase_map() {
    let instruction = "bring the red cup on the table to the sofa, and avoid the cat";
    let o = translate(instruction, &["--json"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v: Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["translator"], "offline");
    assert_eq!(v["instruction"], instruction);
    let formula = v["formula"].as_str().unwrap();
    assert!(limp_ltl::parse(formula).is_ok(), "{formula}");
    assert!(formula.contains("G !near[cat]"), "{formula}");
    assert!(
        formula.contains("pick[red_cup::isabove(table)]")
            && formula.contains("release[red_cup, sofa]"),
        "{formula}"
    );
    let referents: Vec<&str> = v["referents"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r.as_str().unwrap())
        .collect();
    for want in ["red_cup::isabove(table)", "sofa", "cat"] {
        assert!(referents.contains(&want), "{referents:?} lacks {want}");
    }
    let subgoals = v["subgoals"].as_array().unwrap();
    assert!(subgoals.len() >= 4, "{subgoals:?}");
    assert!(
        subgoals.iter().all(|s| !s.as_str().unwrap().is_empty()),
        "{subgoals:?}"
    );
    // Every phrase-map entry quotes its span of the instruction exactly.
    let map = v["phrase_map"].as_array().unwrap();
    assert!(!map.is_empty());
    for entry in map {
        let span = &entry["span"];
        let (a, b) = (
            span["start"].as_u64().unwrap() as usize,
            span["end"].as_u64().unwrap() as usize,
        );
        assert_eq!(
            &instruction[a..b],
            entry["text"].as_str().unwrap(),
            "{entry}"
        );
        assert!(!entry["mapped_to"].as_str().unwrap().is_empty(), "{entry}");
    }
    let mapped: Vec<&str> = map
        .iter()
        .map(|e| e["mapped_to"].as_str().unwrap())
        .collect();
    assert!(
        mapped.iter().any(|m| m.contains("cat")),
        "the avoided cat is in the phrase map: {mapped:?}"
    );
}

#[test]
fn a_commonsense_instruction_exits_1_quoting_the_span_and_suggesting_the_llm() {
    let instruction = "I spilled my coke, bring me something to clean it up";
    for extra in [&[][..], &["--json"][..]] {
        let o = translate(instruction, extra);
        assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
        let err = stderr(&o);
        assert!(err.contains("could not understand \""), "{err}");
        assert!(err.contains("--translator llm"), "{err}");
        assert!(err.contains('^'), "a caret line under the span: {err}");
        // The quoted span is a piece of the instruction.
        let quoted = err.split('"').nth(1).unwrap();
        assert!(!quoted.is_empty() && instruction.contains(quoted), "{err}");
        assert!(stdout(&o).is_empty(), "no formula on a refusal");
    }
}

#[test]
fn bad_input_exits_2() {
    // No instruction at all, an empty one, an unknown translator.
    for args in [
        &["translate"][..],
        &["translate", "--instruction", "   "][..],
        &[
            "translate",
            "--instruction",
            "go to the sofa",
            "--translator",
            "gpt",
        ][..],
    ] {
        let o = limp(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(!stderr(&o).contains("panicked"), "{}", stderr(&o));
    }
    // An evaluation set that is missing or malformed names the file.
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.json");
    std::fs::write(&bad, "{\"description\": 3}").unwrap();
    for file in [bad.clone(), dir.path().join("missing.json")] {
        let o = limp(&["translate", "--eval", file.to_str().unwrap(), "--no-plan"]);
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        assert!(
            stderr(&o).contains(file.file_name().unwrap().to_str().unwrap()),
            "{}",
            stderr(&o)
        );
    }
    // A scenes folder that does not exist.
    let o = limp(&[
        "translate",
        "--eval",
        "fixtures/instructions/dev150.json",
        "--scenes",
        dir.path().join("nowhere").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("nowhere"), "{}", stderr(&o));
}

#[test]
fn plan_an_instruction_in_a_fixture_scene_with_the_offline_translator() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        ("put the red can in the trash bin", "kitchen_lounge"),
        (
            "go to the fridge, then the trash bin, and avoid the slippery floor sign",
            "kitchen_lounge",
        ),
    ];
    for (k, (instruction, scene)) in cases.into_iter().enumerate() {
        let out = dir.path().join(format!("plan{k}.json"));
        let map = format!("fixtures/scenes/{scene}.json");
        let o = limp(&[
            "plan",
            "--instruction",
            instruction,
            "--map",
            &map,
            "--output",
            out.to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(0), "{instruction}: {}", stderr(&o));
        assert!(stdout(&o).contains("verified: yes"), "{}", stdout(&o));
        let plan: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
        assert_eq!(plan["verified"], true);
        assert_eq!(plan["instruction"], instruction);
        // The planned formula is the one `limp translate` prints.
        let t = translate(instruction, &[]);
        let formula = last_line(&t);
        let planned = plan["formula"].as_str().unwrap();
        assert!(
            planned == formula || equivalent(planned, &formula),
            "{planned} vs {formula}"
        );
        assert!(!plan["steps"].as_array().unwrap().is_empty());
    }
    // A refusal reaches `limp plan` as exit 1 with the span, no plan written.
    let out = dir.path().join("refused.json");
    let o = limp(&[
        "plan",
        "--instruction",
        "use the dyson vacuum cleaner",
        "--map",
        "fixtures/scenes/kitchen_lounge.json",
        "--output",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("\"use the dyson vacuum cleaner\""),
        "{}",
        stderr(&o)
    );
    assert!(!out.exists());
}

/// A labelled subset of the development set (ids that `fixtures/scenes/coverage.json`
/// places in scenes) plus two deliberately mislabelled rows: their gold formula differs
/// from what the instruction says, so the (right) translation must be counted wrong and
/// its plan, which satisfies the translation but not the gold, a plan failure.
const SUBSET: &str = r#"{
  "description": "eval test subset",
  "instructions": [
    {"id": "NLMD-1", "category": "NLMD", "text": "put the red can in the trash bin",
     "gold": "F(near[red_can] & F(pick[red_can] & F(near[trash_bin] & F release[red_can, trash_bin])))",
     "commonsense": false},
    {"id": "NLMD-6", "category": "NLMD", "text": "use the dyson vacuum cleaner",
     "gold": "F(near[dyson_vacuum_cleaner] & F pick[dyson_vacuum_cleaner])", "commonsense": true},
    {"id": "CT-13", "category": "CT", "text": "Go to the counter, but never visit the counter",
     "gold": "F near[counter] & G !near[counter]", "commonsense": false},
    {"id": "CST-1", "category": "CST", "text": "WRONG-GOLD",
     "gold": "F near[fridge] & G !near[guitar]", "commonsense": false},
    {"id": "WRONG-1", "category": "CST", "scene": "kitchen_lounge",
     "text": "go to the washing machine and then the yellow sofa",
     "gold": "F near[washing_machine] & G !near[yellow_sofa]", "commonsense": false},
    {"id": "NOSCENE-1", "category": "CT", "text": "go to the sofa",
     "gold": "F near[sofa]", "commonsense": false}
  ]
}"#;

#[test]
fn eval_counts_equivalence_and_plan_success_in_the_fixture_scenes() {
    let dir = tempfile::tempdir().unwrap();
    let set = dir.path().join("subset.json");
    // CST-1 (in `lab_lounge`) gets an instruction that visits what the gold avoids.
    let text = SUBSET.replace("WRONG-GOLD", "go to the guitar");
    std::fs::write(&set, text).unwrap();
    let o = limp(&[
        "translate",
        "--eval",
        set.to_str().unwrap(),
        "--scenes",
        "fixtures/scenes",
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v: Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["plans_checked"], true);
    let rows = v["rows"].as_array().unwrap();
    let row = |id: &str| rows.iter().find(|r| r["id"] == id).unwrap();

    // A correct translation planned, verified and satisfying the gold formula.
    assert_eq!(row("NLMD-1")["outcome"], "correct");
    assert_eq!(row("NLMD-1")["plan"]["verdict"], "success");
    assert_eq!(row("NLMD-1")["gold_plan"]["verdict"], "success");
    // A refusal has nothing to plan; its gold formula is still planned (the ceiling).
    assert_eq!(row("NLMD-6")["outcome"], "refused");
    assert!(row("NLMD-6").get("plan").is_none());
    assert_eq!(row("NLMD-6")["gold_plan"]["verdict"], "success");
    // Contradictory on purpose: correct, but no plan exists.
    assert_eq!(row("CT-13")["outcome"], "correct");
    assert_eq!(row("CT-13")["plan"]["verdict"], "no_plan");
    // Wrong formulas: counted wrong, and their plans fail against the gold formula.
    for id in ["CST-1", "WRONG-1"] {
        assert_eq!(row(id)["outcome"], "wrong", "{id}");
        assert_eq!(row(id)["plan"]["verdict"], "violates_gold", "{id}");
        assert_eq!(row(id)["gold_plan"]["verdict"], "success", "{id}");
    }
    // No scene known: not planned, not counted in the plan column.
    assert!(row("NOSCENE-1").get("plan").is_none());
    assert!(row("NOSCENE-1").get("gold_plan").is_none());

    let cat = |c: &str, field: &str| v["categories"][c][field].as_u64().unwrap();
    assert_eq!(
        (
            cat("NLMD", "total"),
            cat("NLMD", "correct"),
            cat("NLMD", "refused")
        ),
        (2, 1, 1)
    );
    assert_eq!(
        (
            cat("NLMD", "plan_checked"),
            cat("NLMD", "plan_ok"),
            cat("NLMD", "gold_plan_ok")
        ),
        (2, 1, 2)
    );
    assert_eq!(
        (cat("CT", "total"), cat("CT", "correct"), cat("CT", "wrong")),
        (2, 2, 0)
    );
    assert_eq!(
        (
            cat("CT", "plan_checked"),
            cat("CT", "plan_ok"),
            cat("CT", "gold_plan_ok")
        ),
        (1, 0, 0)
    );
    assert_eq!(
        (
            cat("CST", "total"),
            cat("CST", "wrong"),
            cat("CST", "plan_checked"),
            cat("CST", "plan_ok"),
            cat("CST", "gold_plan_ok")
        ),
        (2, 2, 2, 0, 2)
    );

    // The markdown table carries the plan columns.
    let o = limp(&[
        "translate",
        "--eval",
        set.to_str().unwrap(),
        "--scenes",
        "fixtures/scenes",
        "--rows",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(text.contains("| plan success | gold plans |"), "{text}");
    assert!(
        text.contains("| NLMD | 2 | 1 | 1 | 0 | 50.0% | 1/2 (50.0%) | 2/2 |"),
        "{text}"
    );
    assert!(
        text.contains("| all | 6 | 3 | 1 | 2 | 50.0% | 1/5 (20.0%) | 4/5 |"),
        "{text}"
    );
    assert!(text.contains("WRONG-1  WRONG "), "{text}");
    // Without planning, no plan columns.
    let o = limp(&["translate", "--eval", set.to_str().unwrap(), "--no-plan"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(!stdout(&o).contains("plan success"), "{}", stdout(&o));
}
