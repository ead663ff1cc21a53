//! The façade end to end on the fixture scenes: every scene form loads to the same
//! scene, translation (with and without the dialog), grounding, planning and
//! verification compose as the CLI and Python expect, and bad input names its cause.

#[path = "../../../fixtures/llm/server.rs"]
mod server;

use std::io::Cursor;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use limp_crd::LabelMatch;
use limp_pipeline::{
    Dialog, Embedder, Error, FrameChoice, LabelSimilarity, Options, PlanOutcome, SharedEmbedder,
    SimilarityHook, Translated, TranslationRecord, Translator, Violation,
};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/scenes")
        .join(name)
}

const LEFT_OF: &str = "chair::isleftof(coffee_table)";
const RIGHT_OF: &str = "chair::isrightof(coffee_table)";

const BRING: &str =
    "Bring the green plush toy to the whiteboard in front of it, but stay away from the red sofa";

#[test]
fn a_scene_spec_and_its_mcap_plan_alike() {
    let spec = limp_pipeline::load_scene(&fixture("lab_lounge.json")).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let mcap = dir.path().join("lab_lounge.mcap");
    limp_scene_io::write_scene_mcap(&spec, &mcap).unwrap();
    let read = limp_pipeline::load_scene(&mcap).unwrap();
    let formula = limp_pipeline::translate(BRING, &Translator::Offline, None)
        .unwrap()
        .formula;
    let options = Options::default();
    let plans: Vec<String> = [&spec, &read]
        .iter()
        .map(|scene| {
            let run = limp_pipeline::plan(scene, &formula, Some(BRING), &options).unwrap();
            let PlanOutcome::Planned(plan) = run.outcome else {
                panic!("no plan")
            };
            assert!(plan.verified, "{:?}", plan.verification_error);
            // One TPSM per navigation step, each on the scene's navigation grid.
            let navigation = plan.steps.iter().filter(|s| s.path.is_some()).count();
            assert_eq!(run.maps.len(), navigation);
            let [w, h] = scene.nav_grid().dims();
            for map in &run.maps {
                assert_eq!(map.tpsm.values().len(), w * h);
                assert!(!map.goal_cells.is_empty());
            }
            plan.to_json().unwrap()
        })
        .collect();
    assert_eq!(plans[0], plans[1]);
}

#[test]
fn a_plan_verifies_and_a_tampered_one_does_not() {
    let scene = limp_pipeline::load_scene(&fixture("home.json")).unwrap();
    let formula = limp_ltl::parse("F near[fridge] & G !near[toilet]").unwrap();
    let options = Options::default();
    let run = limp_pipeline::plan(&scene, &formula, None, &options).unwrap();
    let PlanOutcome::Planned(plan) = run.outcome else {
        panic!("no plan")
    };
    assert_eq!(
        limp_pipeline::verify(&plan, &scene, &options).unwrap(),
        Ok(())
    );
    let mut shortened = plan.clone();
    shortened.steps.truncate(0);
    assert!(matches!(
        limp_pipeline::verify(&shortened, &scene, &options).unwrap(),
        Err(Violation::Unfinished { .. })
    ));
    let mut unknown = plan;
    unknown.formula = "F near[unicorn]".to_owned();
    assert!(matches!(
        limp_pipeline::verify(&unknown, &scene, &options),
        Err(Error::Verify(_))
    ));
}

#[test]
fn options_change_the_plan_they_name() {
    let scene = limp_pipeline::load_scene(&fixture("home.json")).unwrap();
    let formula = limp_ltl::parse("F near[fridge]").unwrap();
    let plan = |options: &Options| {
        let PlanOutcome::Planned(plan) = limp_pipeline::plan(&scene, &formula, None, options)
            .unwrap()
            .outcome
        else {
            panic!("no plan")
        };
        plan
    };
    let default = plan(&Options::default());
    let loose = plan(&Options {
        near: 1.5,
        ..Options::default()
    });
    assert_eq!(default.near_threshold, 1.0);
    assert_eq!(loose.near_threshold, 1.5);
    assert!(loose.total_length_m < default.total_length_m);
    let bad = limp_pipeline::plan(
        &scene,
        &formula,
        None,
        &Options {
            fmt_samples: 0,
            ..Options::default()
        },
    );
    assert!(matches!(bad, Err(Error::Plan(_))));
}

#[test]
fn grounding_reads_the_frame_and_reports_why_nothing_matches() {
    let scene = limp_pipeline::load_scene(&fixture("apartment.json")).unwrap();
    let chair = limp_crd::parse_referent("chair").unwrap();
    let all = limp_pipeline::ground(&scene, &chair, &Options::default()).unwrap();
    assert!(all.failure.is_none());
    assert!(!all.resolution.ids.is_empty());
    let unicorn = limp_crd::parse_referent("unicorn").unwrap();
    let none = limp_pipeline::ground(&scene, &unicorn, &Options::default()).unwrap();
    assert!(matches!(
        none.failure,
        Some(limp_crd::Error::UnknownLabel { .. })
    ));
    // `apartment`'s robot faces west (yaw π): the viewer's left is the map's right.
    let ids = |crd: &str, frame| {
        let options = Options {
            frame,
            ..Options::default()
        };
        let referent = limp_crd::parse_referent(crd).unwrap();
        limp_pipeline::ground(&scene, &referent, &options)
            .unwrap()
            .resolution
            .ids
    };
    let viewer_left = ids(LEFT_OF, FrameChoice::Viewer);
    assert!(!viewer_left.is_empty());
    assert_eq!(viewer_left, ids(RIGHT_OF, FrameChoice::Map));
    assert_ne!(viewer_left, ids(LEFT_OF, FrameChoice::Map));
}

/// Translates "go to the fridge" offline with a dialog reading `answers`; what the dialog
/// showed and the result.
fn translate_with_answers(answers: &[u8]) -> (String, limp_pipeline::Result<Translated>) {
    let mut input = Cursor::new(answers.to_vec());
    let mut output = Vec::new();
    let translated = limp_pipeline::translate(
        "go to the fridge",
        &Translator::Offline,
        Some(Dialog {
            input: &mut input,
            output: &mut output,
            yes: false,
            scene: None,
        }),
    );
    (String::from_utf8_lossy(&output).into_owned(), translated)
}

#[test]
fn the_dialog_runs_on_the_streams_given() {
    let (shown, translated) = translate_with_answers(b"y\ny\n");
    let translated = translated.unwrap();
    assert!(shown.contains("fridge"), "{shown}");
    assert_eq!(translated.formula.to_string(), "F near[fridge]");
    assert!(matches!(translated.record, TranslationRecord::Offline(_)));

    // A rejection reads the corrected instruction and translates it.
    let (_, corrected) = translate_with_answers(b"n\ngo to the sink\ny\ny\n");
    assert_eq!(corrected.unwrap().formula.to_string(), "F near[sink]");

    // Input that ends before an answer is an error, not a guess.
    let (_, ended) = translate_with_answers(b"");
    assert!(matches!(ended, Err(Error::Dialog(_))));
}

#[test]
fn bad_input_names_its_cause() {
    let missing = limp_pipeline::load_scene(Path::new("/nonexistent/scene.json")).unwrap_err();
    assert!(matches!(missing, Error::Scene { .. }));
    assert!(missing.to_string().contains("/nonexistent/scene.json"));
    let refused = limp_pipeline::translate("", &Translator::Offline, None).unwrap_err();
    assert!(matches!(refused, Error::Translate(_)));
    let config = limp_pipeline::llm_config_from_env(Some("not a url".to_owned()), None);
    assert!(config.is_err());
}

#[test]
fn a_label_similarity_matches_only_what_the_rules_do_not() {
    let scene = limp_pipeline::load_scene(&fixture("lab_lounge.json")).unwrap();
    let similarity: Arc<dyn LabelSimilarity> =
        Arc::new(|name: &str, label: &str| match (name, label) {
            ("kitty", "cat") => 0.9,
            ("sofa", "chair") => 0.99,
            _ => 0.2,
        });
    let options = Options {
        label_similarity: Some(SimilarityHook {
            similarity,
            threshold: 0.7,
        }),
        ..Options::default()
    };
    let kitty = limp_crd::parse_referent("kitty").unwrap();
    let rules = limp_pipeline::ground(&scene, &kitty, &Options::default()).unwrap();
    assert!(matches!(
        rules.failure,
        Some(limp_crd::Error::UnknownLabel { .. })
    ));
    let similar = limp_pipeline::ground(&scene, &kitty, &options).unwrap();
    assert_eq!(similar.resolution.ids, ["cat_1"]);
    assert_eq!(
        similar.resolution.explanation.root().candidates[0].label_match,
        LabelMatch::Similar { score: 0.9 }
    );
    // The rules match sofas: the hook's chair is not asked for.
    let sofa = limp_crd::parse_referent("sofa").unwrap();
    assert_eq!(
        limp_pipeline::ground(&scene, &sofa, &options)
            .unwrap()
            .resolution
            .ids,
        limp_pipeline::ground(&scene, &sofa, &Options::default())
            .unwrap()
            .resolution
            .ids
    );
    // Planning and verification ground with the same hook.
    let formula = limp_ltl::parse("F near[kitty]").unwrap();
    let run = limp_pipeline::plan(&scene, &formula, None, &options).unwrap();
    let PlanOutcome::Planned(plan) = run.outcome else {
        panic!("no plan")
    };
    assert!(plan.verified);
    assert_eq!(
        limp_pipeline::verify(&plan, &scene, &options).unwrap(),
        Ok(())
    );
    assert!(matches!(
        limp_pipeline::verify(&plan, &scene, &Options::default()),
        Err(Error::Verify(_))
    ));
}

/// Puts texts about mugs on one axis and everything else on the other.
struct MugAxis;

impl Embedder for MugAxis {
    fn embed(&self, texts: &[&str]) -> Result<Vec<Vec<f32>>, String> {
        Ok(texts
            .iter()
            .map(|t| {
                if t.contains("mug") {
                    vec![1.0, 0.0]
                } else {
                    vec![0.0, 1.0]
                }
            })
            .collect())
    }
}

#[test]
fn the_llm_translator_takes_its_examples_from_the_embedder() {
    let server = server::Server::replay("two_stage");
    let mut config = limp_translate::llm::LlmConfig::new(server.base_url.clone(), "gpt-4-0613");
    config.examples = 2;
    let translator = Translator::LlmEmbedded {
        config,
        embedder: SharedEmbedder(Arc::new(MugAxis)),
    };
    limp_pipeline::translate("put the blue mug on the kitchen table", &translator, None).unwrap();
    let prompt = server.requests()[0].json()["messages"].to_string();
    let bank = limp_translate::llm::retrieval::ExampleBank::builtin().unwrap();
    let mugs: Vec<&str> = bank
        .examples()
        .iter()
        .map(|e| e.instruction.as_str())
        .filter(|t| t.contains("mug"))
        .collect();
    // The bank's two mug examples, and no other.
    assert_eq!(mugs.len(), 2);
    for mug in mugs {
        assert!(prompt.contains(mug), "{mug} is not in the prompt");
    }
    assert_eq!(prompt.matches("Input_instruction:").count(), 3);
}

/// "go to the table" in lab_lounge, through the dialog with the scene and `answers`.
fn table_dialog(answers: &[u8]) -> (String, Translated) {
    let scene = limp_pipeline::load_scene(&fixture("lab_lounge.json")).expect("lab_lounge loads");
    let options = Options::default();
    let mut input = Cursor::new(answers.to_vec());
    let mut output = Vec::new();
    let translated = limp_pipeline::translate(
        "go to the table",
        &Translator::Offline,
        Some(Dialog {
            input: &mut input,
            output: &mut output,
            yes: false,
            scene: Some((&scene, &options)),
        }),
    )
    .expect("the dialog runs");
    (String::from_utf8_lossy(&output).into_owned(), translated)
}

#[test]
fn the_dialog_lists_the_matched_tables_and_a_choice_pins_the_plan() {
    let scene = limp_pipeline::load_scene(&fixture("lab_lounge.json")).unwrap();
    let (shown, translated) = table_dialog(b"2\ny\ny\n");
    let table = "    * table
        # id      label    x     y distance
        1 table_1 table 3.65 11.00   5.66 m
        2 table_2 table 8.60  6.30   7.61 m
Which table do you mean?";
    assert!(shown.contains(table), "{shown}");
    assert!(shown.contains("Pinned table to table_2."), "{shown}");
    let pins = translated.pins.clone();
    assert_eq!(pins.get("table").map(String::as_str), Some("table_2"));
    let options = Options {
        pins,
        ..Options::default()
    };
    let run = limp_pipeline::plan(&scene, &translated.formula, None, &options).unwrap();
    let PlanOutcome::Planned(plan) = run.outcome else {
        panic!("no plan")
    };
    assert!(plan.verified, "{:?}", plan.verification_error);
    let targets: Vec<_> = plan
        .steps
        .iter()
        .filter_map(|s| s.target_id.as_deref())
        .collect();
    assert_eq!(targets, ["table_2"]);
    assert_eq!(plan.referents[0].resolved.len(), 1);
    // The pins travel in the plan JSON, and verify grounds with them.
    let json = plan.to_json().unwrap();
    assert!(
        json.contains("\"pins\": {\n    \"table\": \"table_2\"\n  }"),
        "{json}"
    );
    let read = limp_pipeline::Plan::from_json(&json).unwrap();
    assert_eq!(read, plan);
    assert_eq!(
        limp_pipeline::verify(&read, &scene, &Options::default()).unwrap(),
        Ok(())
    );
    // A pin to an instance the referent does not match is an error naming it.
    let mut bad = read.clone();
    bad.pins.insert("table".to_owned(), "chair_1".to_owned());
    let e = limp_pipeline::verify(&bad, &scene, &Options::default()).unwrap_err();
    assert!(
        e.to_string().contains("chair_1") || format!("{e:?}").contains("chair_1"),
        "{e:?}"
    );
}

#[test]
fn keeping_all_matches_leaves_the_grounding_unchanged() {
    let scene = limp_pipeline::load_scene(&fixture("lab_lounge.json")).unwrap();
    let (shown, translated) = table_dialog(b"a\ny\ny\n");
    assert!(shown.contains("Which table do you mean?"), "{shown}");
    assert!(translated.pins.is_empty());
    let plain = limp_pipeline::translate("go to the table", &Translator::Offline, None).unwrap();
    let options = Options::default();
    let with = limp_pipeline::plan(&scene, &translated.formula, None, &options).unwrap();
    let without = limp_pipeline::plan(&scene, &plain.formula, None, &options).unwrap();
    assert_eq!(with, without);
    let PlanOutcome::Planned(plan) = with.outcome else {
        panic!("no plan")
    };
    assert!(plan.pins.is_empty());
    assert!(!plan.to_json().unwrap().contains("pins"));
    assert_eq!(plan.referents[0].resolved.len(), 2);
}
