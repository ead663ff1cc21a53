//! Error messages on hostile input: long values quoted cut, a byte-order mark named, the
//! field path never empty.
#![allow(clippy::unwrap_used, reason = "tests")]

mod common;
use common::limp_text;

fn fixture(name: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../../fixtures/scenes/{name}"))
}

/// `home.json` with `edit` applied, written into `dir`.
fn home_with(dir: &tempfile::TempDir, edit: impl Fn(&mut serde_json::Value)) -> String {
    let text = std::fs::read_to_string(fixture("home.json")).unwrap();
    let mut spec: serde_json::Value = serde_json::from_str(&text).unwrap();
    edit(&mut spec);
    let path = dir.path().join("scene.json");
    std::fs::write(&path, serde_json::to_string(&spec).unwrap()).unwrap();
    path.to_str().unwrap().to_owned()
}

#[test]
fn a_megabyte_id_is_quoted_cut() {
    let dir = tempfile::tempdir().unwrap();
    let scene = home_with(&dir, |s| {
        s["objects"][0]["id"] = "a".repeat(1_000_000).into()
    });
    let (code, _, err) = limp_text(&["scene", "inspect", &scene]);
    assert_eq!(code, 2, "{err}");
    assert!(err.len() < 1000, "{} bytes of error", err.len());
    assert!(err.contains("…aaaa"), "{err}");
    assert!(err.contains("(1000000 bytes)"), "{err}");
}

#[test]
fn a_byte_order_mark_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(fixture("home.json")).unwrap();
    let scene = dir.path().join("bom.json");
    std::fs::write(&scene, format!("\u{feff}{text}")).unwrap();
    let scene = scene.to_str().unwrap();
    let (code, _, err) = limp_text(&["scene", "inspect", scene]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("starts with a UTF-8 byte-order mark"), "{err}");

    let home = fixture("home.json");
    let plan = dir.path().join("plan.json");
    let (code, _, err) = limp_text(&[
        "plan",
        "--map",
        home.to_str().unwrap(),
        "--ltl",
        "F near[fridge]",
        "--output",
        plan.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let text = std::fs::read_to_string(&plan).unwrap();
    std::fs::write(&plan, format!("\u{feff}{text}")).unwrap();
    let (code, _, err) = limp_text(&[
        "verify",
        "--plan",
        plan.to_str().unwrap(),
        "--map",
        home.to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("is not a plan JSON"), "{err}");
    assert!(err.contains("starts with a UTF-8 byte-order mark"), "{err}");

    let problem = format!(
        "{}/../../../shared/bench/problems/2d_boxes10_seed1.json",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(problem).unwrap();
    let bom = dir.path().join("problem.json");
    std::fs::write(&bom, format!("\u{feff}{text}")).unwrap();
    let (code, _, err) = limp_text(&["fmt", "--problem", bom.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("starts with a UTF-8 byte-order mark"), "{err}");
}

#[test]
fn a_grid_too_large_names_the_bounds() {
    let dir = tempfile::tempdir().unwrap();
    let scene = home_with(&dir, |s| {
        s["bounds"]["max"] = serde_json::json!([1000, 1000, 2.6]);
        s["resolution"] = 0.005.into();
    });
    let (code, _, err) = limp_text(&["scene", "inspect", &scene]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("invalid scene: bounds: grid of"), "{err}");
}

#[test]
fn huge_numbers_are_printed_compactly() {
    let home = fixture("home.json");
    let (code, out, err) = limp_text(&[
        "ground",
        "--map",
        home.to_str().unwrap(),
        "chair::isleftof(fridge)",
        "--comparator-threshold",
        "isleftof=1e300",
    ]);
    assert_eq!(code, 1, "{out}{err}");
    let text = format!("{out}{err}");
    assert!(text.contains("needs > 1.00e300 m"), "{text}");
    assert!(!text.contains("00000000000"), "{text}");
}

#[test]
fn a_long_referent_is_quoted_cut() {
    let home = fixture("home.json");
    let name = "x".repeat(100_000);
    let formula = format!("F near[{name}]");
    let (code, _, err) = limp_text(&["plan", "--map", home.to_str().unwrap(), "--ltl", &formula]);
    assert_eq!(code, 1, "grounding to nothing is no answer: {err}");
    assert!(err.len() < 1000, "{} bytes of error", err.len());
    assert!(
        err.contains("cannot ground `xxxxxxxxxxxxxxxxxxxxxxxx…"),
        "{err}"
    );
    assert!(err.contains("(100000 bytes)"), "{err}");
    let (code, out, err) = limp_text(&["ground", "--map", home.to_str().unwrap(), &name]);
    assert_eq!(code, 1, "{err}");
    assert!(out.len() + err.len() < 1000, "{out}{err}");
}
