//! limp's Büchi automata agree with Spot's on a committed corpus, without Spot.
//!
//! `fixtures/ltl/spot_corpus.json` (written by `bench/spot/differential.py` when Spot is
//! at hand) holds random `randltl` formulas, general and co-safe, each with lasso words
//! and Spot 2.12.1's verdict on them (`autfilt --accept-word` on `ltl2tgba -B`). Both
//! the TGBA (`limp automaton --kind buchi`) and its degeneralisation (`--kind ba`) must
//! give Spot's verdict on every word. The recorded sizes are reported, not checked.

#![allow(clippy::unwrap_used, clippy::expect_used, reason = "tests")]

use limp_automaton::{Letter, Tgba};
use limp_ltl::{Atom, parse};
use serde_json::Value;

const CORPUS: &str = include_str!("../../../fixtures/ltl/spot_corpus.json");

/// A letter of the corpus (the names of the true atoms) over the automaton's atoms.
fn letter(t: &Tgba<Atom>, names: &Value) -> Letter {
    let names = names
        .as_array()
        .expect("a letter is an array of atom names");
    Letter::from_true_atoms(names.iter().filter_map(|name| {
        let atom = Atom::Prop(name.as_str().expect("atom names are strings").to_owned());
        t.atoms().binary_search(&atom).ok()
    }))
}

fn letters(t: &Tgba<Atom>, word: &Value, key: &str) -> Vec<Letter> {
    word[key]
        .as_array()
        .unwrap_or_else(|| panic!("a word has `{key}`"))
        .iter()
        .map(|l| letter(t, l))
        .collect()
}

#[test]
fn buchi_automata_agree_with_spot_on_every_corpus_word() {
    let corpus: Value = serde_json::from_str(CORPUS).expect("the corpus is JSON");
    let rows = corpus["formulas"]
        .as_array()
        .expect("`formulas` is an array");
    assert!(rows.len() >= 250, "{} formulas", rows.len());
    let (mut words, mut accepted, mut cosafe) = (0, 0, 0);
    let (mut bigger, mut limp_states, mut spot_states) = (0, 0, 0);
    for row in rows {
        let text = row["formula"].as_str().expect("`formula` is a string");
        let f = parse(text).unwrap_or_else(|e| panic!("{text}: {e}"));
        let tgba = Tgba::new(&f);
        let ba = tgba.degeneralize();
        for word in row["words"].as_array().expect("`words` is an array") {
            let want = word["spot_accepts"].as_bool().expect("a verdict");
            for (kind, t) in [("TGBA", &tgba), ("BA", &ba)] {
                let (prefix, cycle) = (letters(t, word, "prefix"), letters(t, word, "cycle"));
                assert_eq!(
                    t.accepts(&prefix, &cycle),
                    want,
                    "{kind} of {text} on {word}: Spot says {want}"
                );
            }
            words += 1;
            accepted += usize::from(want);
        }
        cosafe += usize::from(row["class"] == "cosafe");
        let (l, s) = (row["limp_states"].as_u64(), row["spot_states"].as_u64());
        let (l, s) = (l.expect("limp_states"), s.expect("spot_states"));
        bigger += usize::from(l > s);
        limp_states += l;
        spot_states += s;
    }
    assert!(cosafe >= 50, "{cosafe} co-safe formulas");
    assert!(
        accepted > words / 5 && accepted < words * 4 / 5,
        "{accepted} of {words} words accepted: the corpus should have both verdicts"
    );
    eprintln!(
        "{} formulas, {words} words ({accepted} accepted by Spot); when recorded, limp's TGBA \
         had more states than Spot's for {bigger} formulas, {limp_states} states against {spot_states}",
        rows.len()
    );
}
