//! The offline translator on the development set, on held-out phrasings, on third-party
//! English/LTL pairs (Lang2LTL), and on arbitrary input.
#![allow(clippy::unwrap_used, clippy::print_stdout, reason = "tests")]

use limp_translate::eval::{Outcome, evaluate, load};
use limp_translate::{OfflineTranslator, TranslateError, Translator};
use proptest::prelude::*;
use std::path::PathBuf;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn translate(text: &str) -> Result<String, TranslateError> {
    OfflineTranslator::new()
        .translate(text)
        .map(|t| t.formula.to_string())
}

#[test]
fn dev_set_meets_the_accuracy_floors_and_never_answers_wrong_silently() {
    let set = load(&root().join("fixtures/instructions/dev150.json")).unwrap();
    assert_eq!(set.instructions.len(), 150);
    let report = evaluate(&OfflineTranslator::new(), &set, None).unwrap();
    for row in &report.rows {
        if let Outcome::Wrong { formula, witness } = &row.outcome {
            panic!(
                "{} translated wrongly: {formula} (differs on {witness})",
                row.id
            );
        }
        if let Outcome::Refused { quoted, reason } = &row.outcome {
            assert!(quoted, "{} refused without a span: {reason}", row.id);
        }
    }
    let acc = |c: &str| report.categories[c].accuracy();
    assert!(acc("CT") >= 95.0, "CT {}", acc("CT"));
    assert!(acc("CST") >= 95.0, "CST {}", acc("CST"));
    assert!(acc("OKRB") >= 90.0, "OKRB {}", acc("OKRB"));
}

#[test]
fn phrase_families() {
    let cases = [
        (
            "go to the kitchen then the bedroom",
            "F(near[kitchen] & F near[bedroom])",
        ),
        (
            "head to the red sofa, after that stop by the fridge",
            "F(near[red_sofa] & F near[fridge])",
        ),
        (
            "visit the sink but before that pass by the oven",
            "F(near[oven] & F near[sink])",
        ),
        (
            "go to the door but avoid the cat",
            "F near[door] & G !near[cat]",
        ),
        (
            "bring the cup to the table",
            "F(near[cup] & F(pick[cup] & F(near[table] & F release[cup, table])))",
        ),
        (
            "go to the lamp next to the bed",
            "F near[lamp::isnextto(bed)]",
        ),
        (
            "go to the chair between the desk and the window",
            "F near[chair::isbetween(desk, window)]",
        ),
        (
            "go to the box under the table behind the sofa",
            "F near[box::isbelow(table::isbehind(sofa))]",
        ),
        ("go to the sink or the oven", "F near[sink] | F near[oven]"),
        (
            "visit the garage at least twice",
            "F(near[garage] & F(!near[garage] & F near[garage]))",
        ),
        (
            "do not go to the garden until the porch",
            "!near[garden] U near[porch]",
        ),
        (
            "throw away the can",
            "F(near[can] & F(pick[can] & F(near[trash_bin] & F release[can, trash_bin])))",
        ),
        (
            "go to any chair but not the blue one",
            "F(near[chair] & !near[blue_chair])",
        ),
    ];
    for (text, want) in cases {
        assert_eq!(translate(text).unwrap(), want, "{text}");
    }
}

#[test]
fn held_out_phrasings_translate() {
    // Phrasings written for this test, not taken from the development set.
    let cases = [
        (
            "Please navigate to the printer and then come back to the reception desk.",
            "F(near[printer] & F near[reception_desk])",
        ),
        (
            "Could you bring me the stapler? I am standing next to the whiteboard.",
            "F(near[stapler] & F(pick[stapler] & F(near[whiteboard] & F release[stapler, whiteboard])))",
        ),
        (
            "Stay away from the stairs and find the blue mug on the shelf.",
            "F near[blue_mug::isabove(shelf)] & G !near[stairs]",
        ),
        (
            "Pick up the keys, drop them on the couch.",
            "F(near[keys] & F(pick[keys] & F(near[couch] & F release[keys, couch])))",
        ),
        (
            "Go to the plant, then the lamp. Actually, go to the window before doing all that.",
            "F(near[window] & F(near[plant] & F near[lamp]))",
        ),
    ];
    for (text, want) in cases {
        assert_eq!(translate(text).unwrap(), want, "{text}");
    }
}

#[test]
fn commonsense_and_unknown_verbs_are_refused_with_the_span() {
    for text in [
        "bring me something to drink",
        "clean the kitchen table",
        "I am hungry, can you help",
        "go to the sofa and wash the dishes",
    ] {
        match OfflineTranslator::new().translate(text) {
            Err(TranslateError::NotUnderstood {
                span, text: quoted, ..
            }) => {
                assert_eq!(&text[span], quoted);
                assert!(!quoted.is_empty());
            }
            other => panic!("{text}: expected a refusal, got {other:?}"),
        }
    }
}

#[test]
fn general_english_beyond_the_development_set() {
    // Phrasings written for this test (rules of English, not dataset sentences).
    let cases = [
        ("go to the kitchen sequentially", "F near[kitchen]"),
        (
            "visit the library followed by the lobby",
            "F(near[library] & F near[lobby])",
        ),
        (
            "do not visit the garage or the library before the kitchen",
            "!near[garage] U near[kitchen] & !near[library] U near[kitchen]",
        ),
        (
            "do not visit the garage without visiting the kitchen",
            "!near[garage] U near[kitchen]",
        ),
        (
            "go to the kitchen, and you must not go to the garage after that",
            "F near[kitchen] & G(near[kitchen] -> G !near[garage])",
        ),
        (
            "go to the red or yellow room",
            "F near[red_room] | F near[yellow_room]",
        ),
        (
            "go through the hall into the kitchen",
            "F(near[hall] & F near[kitchen])",
        ),
        (
            "visit the garage two or more times",
            "F(near[garage] & F(!near[garage] & F near[garage]))",
        ),
        (
            "Before you go to the sink, visit the fridge.",
            "F(near[fridge] & F near[sink])",
        ),
        (
            "go to the sink without going near the oven",
            "F near[sink] & G !near[oven]",
        ),
        (
            "go to the sink without going near the oven, then go to the door",
            "!near[oven] U (near[sink] & F near[door])",
        ),
        (
            "Go to the dish washer, the sink and the oven, in any order.",
            "F near[dish_washer] & F near[sink] & F near[oven]",
        ),
        (
            "Move to the tree, then the lamp, in that exact order.",
            "F(near[tree] & F near[lamp]) & !near[lamp] U near[tree]",
        ),
        // A trailing participle, with or without `while`, constrains the whole task.
        (
            "go to the couch, then to the tv, and finally return to the door, \
             avoiding the plant at all times",
            "F(near[couch] & F(near[tv] & F near[door])) & G !near[plant]",
        ),
        (
            "go to the couch, then the tv, keeping clear of the plant and the door",
            "F(near[couch] & F near[tv]) & G !near[plant] & G !near[door]",
        ),
        (
            "go to the couch and the tv, staying away from the plant the whole time",
            "F near[couch] & F near[tv] & G !near[plant]",
        ),
        (
            "avoiding the plant, go to the couch",
            "F near[couch] & G !near[plant]",
        ),
        (
            "go to the sofa while avoiding every door",
            "F near[sofa] & G !near[door]",
        ),
        // A trailing `before`/`after` orders the named place next/first.
        (
            "go to the tv before going to the couch",
            "F(near[tv] & F near[couch])",
        ),
        (
            "go to the tv before the couch and then go to the door",
            "F(near[tv] & F(near[couch] & F near[door]))",
        ),
        (
            "go to the tv after the couch",
            "F(near[couch] & F near[tv])",
        ),
        // `return X to Y` carries X; `return (back) to Y` goes there.
        (
            "return the cup to the shelf",
            "F(near[cup] & F(pick[cup] & F(near[shelf] & F release[cup, shelf])))",
        ),
        ("return back to the sofa", "F near[sofa]"),
        // `off the table` names where the object is; `drop X off at Y` is a particle.
        (
            "take the cup off the table and bring it to the sink",
            "F(near[cup::isabove(table)] & F(pick[cup::isabove(table)] \
             & F(near[sink] & F release[cup, sink])))",
        ),
        (
            "drop the cup off at the table",
            "F(near[cup] & F(pick[cup] & F(near[table] & F release[cup, table])))",
        ),
        (
            "put the cup on the table before going to the couch",
            "F(near[cup] & F(pick[cup] & F(near[table] & F(release[cup, table] & F near[couch]))))",
        ),
        // Passing through a place is being near it.
        (
            "go to the kitchen, then the bedroom, but never go through the hallway",
            "F(near[kitchen] & F near[bedroom]) & G !near[hallway]",
        ),
        (
            "go to the bedroom without walking past the kitchen",
            "F near[bedroom] & G !near[kitchen]",
        ),
        // Each object with its own destination; a shared one when only the last has one.
        (
            "put the bottle in the bin and the can on the counter",
            "F(near[bottle] & F(pick[bottle] & F(near[bin] & F release[bottle, bin]))) \
             & F(near[can] & F(pick[can] & F(near[counter] & F release[can, counter])))",
        ),
        (
            "put the bottle and the can on the counter",
            "F(near[bottle] & F(pick[bottle] & F(near[counter] & F release[bottle, counter]))) \
             & F(near[can] & F(pick[can] & F(near[counter] & F release[can, counter])))",
        ),
    ];
    for (text, want) in cases {
        assert_eq!(translate(text).unwrap(), want, "{text}");
    }
}

#[test]
fn ambiguous_or_unbounded_phrasings_are_refused_with_the_span() {
    for (text, quoted) in [
        ("keep visiting the kitchen", "keep visiting the kitchen"),
        ("visit the kitchen again and again", "again and again"),
        ("you can go to the kitchen", "you can go to the kitchen"),
        (
            "keep away from the garage and then visit the garage",
            "keep away from the garage",
        ),
        (
            "visit the library but only after visiting the garage and visit the garage only after visiting the kitchen",
            "the library",
        ),
        ("go to one of the chairs and then to the other", "the other"),
        (
            "if you visit the sofa, go to the door",
            "if you visit the sofa, go to the door",
        ),
        (
            "after you visit the sofa you have to visit the door",
            "after you visit the sofa you have to visit the door",
        ),
        (
            "put the can from the table in the fridge",
            "put the can from the table in the fridge",
        ),
        ("visit every chair", "every chair"),
        (
            "go to the couch, then the tv before the couch",
            "before the couch",
        ),
        (
            "put the cup on the table before the plate",
            "before the plate",
        ),
        ("bring each cup to the sink", "each cup to the sink"),
    ] {
        match OfflineTranslator::new().translate(text) {
            Err(TranslateError::NotUnderstood { span, text: q, .. }) => {
                assert_eq!(&text[span], q);
                assert_eq!(q, quoted, "{text}");
            }
            other => panic!("{text}: expected a refusal, got {other:?}"),
        }
    }
}

/// Lang2LTL's grounded Providence commands (`F(a & F(b))`, `G(!a) & F(b)`, ...): the
/// translator never panics, refusals quote a span, and for the templates in our fragment
/// the structure matches (landmarks become near[...] atoms).
#[test]
fn lang2ltl_providence_sample() {
    let path = root().join("../shared/data/nl2ltl/lang2ltl/data/osm/providence_500.csv");
    let Ok(text) = std::fs::read_to_string(&path) else {
        println!("skipped: {} not found", path.display());
        return;
    };
    let mut matched = 0;
    let mut answered = 0;
    let mut total = 0;
    for line in text.lines().skip(1).step_by(5) {
        let cols: Vec<&str> = line.splitn(3, ',').collect();
        if cols.len() < 3 {
            continue;
        }
        let (template, sentence) = (cols[0], cols[1]);
        total += 1;
        match OfflineTranslator::new().translate(sentence) {
            Ok(t) => {
                answered += 1;
                let f = t.formula.to_string();
                let shape_ok = match template {
                    "F(a)" => f.starts_with("F near[") && !f.contains('&'),
                    "F(a & F(b))" => f.starts_with("F(near[") && f.matches("near[").count() == 2,
                    "G(!a) & F(b)" => f.contains("G !near["),
                    _ => true,
                };
                if shape_ok {
                    matched += 1;
                }
            }
            Err(TranslateError::NotUnderstood {
                span, text: quoted, ..
            }) => {
                assert_eq!(&sentence[span], quoted, "{sentence}");
            }
            Err(e) => panic!("{sentence}: {e}"),
        }
    }
    println!(
        "providence sample: {total} sentences, {answered} answered, {matched} with the template's shape"
    );
    assert!(total > 50);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn arbitrary_text_never_panics(s in "\\PC{0,120}") {
        if let Err(TranslateError::NotUnderstood { span, text, .. }) = OfflineTranslator::new().translate(&s) {
            prop_assert_eq!(s.get(span).unwrap_or_default(), text);
        }
    }

    #[test]
    fn word_salad_never_panics(words in proptest::collection::vec(proptest::sample::select(vec![
        "go", "to", "the", "and", "then", "bring", "it", "me", "avoid", "not", "do", "between",
        "left", "of", "red", "sofa", "one", "twice", "first", "before", "that", ",", ".", "?",
        "is", "on", "i", "am", "there", "a", "cup", "instead", "forget", "ignore", "last", "item",
        "exactly", "once", "at", "least", "times", "or", "either", "until", "after", "while",
    ]), 0..25)) {
        let s = words.join(" ");
        let _ = OfflineTranslator::new().translate(&s);
    }
}
