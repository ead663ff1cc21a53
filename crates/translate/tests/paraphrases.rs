//! Robustness on `fixtures/instructions/paraphrases.json`: 40 phrasings of the
//! development set's task types written for this project (other verbs, clause orders,
//! leading subordinate clauses, comma-separated order and count phrases, `except`,
//! `followed by`, ...), each with a hand-written gold formula. No wrong formula may pass:
//! every answer is equivalent to the gold or a refusal quoting a span of the text.
#![allow(clippy::unwrap_used, reason = "tests")]

use limp_translate::OfflineTranslator;
use limp_translate::eval::{Outcome, evaluate, load};
use std::path::PathBuf;

/// Translates a labelled set: panics on any wrong formula or unquoted refusal, returns
/// the number of equivalent answers.
fn check(file: &str) -> (usize, usize) {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/instructions")
        .join(file);
    let set = load(&path).unwrap();
    let report = evaluate(&OfflineTranslator::new(), &set, None).unwrap();
    let mut correct = 0;
    for (row, item) in report.rows.iter().zip(&set.instructions) {
        match &row.outcome {
            Outcome::Correct { .. } => correct += 1,
            Outcome::Wrong { formula, witness } => {
                panic!(
                    "{}: {:?} translated wrongly: {formula} (differs on {witness})",
                    row.id, item.text
                )
            }
            Outcome::Refused { quoted, reason } => {
                assert!(quoted, "{} refused without a span: {reason}", row.id);
                let text = reason.split('"').nth(1).unwrap();
                assert!(item.text.contains(text), "{}: {reason}", row.id);
            }
        }
    }
    (correct, set.instructions.len())
}

#[test]
fn paraphrases_are_translated_or_refused_never_wrong() {
    let (correct, total) = check("paraphrases.json");
    assert!(total >= 30);
    // Measured: 39 of 40 (the refusal: an ambiguous `from the table in the fridge`).
    assert!(correct >= 39, "{correct} of {total}");
}

/// The second batch (`fresh.json`), written after the paraphrase work: 10 of 20 at first
/// (no wrong answer), 17 of 20 after the fixes it prompted.
#[test]
fn fresh_phrasings_are_translated_or_refused_never_wrong() {
    let (correct, total) = check("fresh.json");
    assert_eq!(total, 20);
    assert!(correct >= 17, "{correct} of {total}");
}
