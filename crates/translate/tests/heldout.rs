//! Held-out check on third-party English/LTL pairs the translator was not written for:
//! Lang2LTL's datasets (`../shared/data/nl2ltl/lang2ltl/`, MIT, Liu et al. CoRL 2023).
//!
//! Every sentence is translated and put in one of three bins: *equivalent* (the same
//! language as the dataset's LTL once landmarks are aligned), *refused* (with a quoted
//! span of the sentence), or *wrong* (a formula of a different language: the worst case,
//! a wrong formula passing silently). Atoms are aligned by name only: the dataset's
//! proposition `fedex_office` is our `near[fedex_office]` (names compared on their letters
//! and digits, so `tai_pan_bakery` is `taipan_bakery`); a formula with any other atom
//! (a spatial descriptor, a pick) cannot be equivalent.
//!
//! The lifted set (`symbolic_batch12_noperm.csv`: placeholders `a`, `b`, ... in place of
//! landmarks) is grounded first, as Lang2LTL itself does: each placeholder becomes a
//! place name (`the kitchen`, `the garage`, ...), and placeholders written one after the
//! other (`visit a b and c`) get the commas written English needs.
//!
//! `cargo test -p limp-translate --test heldout -- --nocapture` prints the table and
//! every wrong translation. The bounds asserted are the measured numbers (a regression
//! check), recorded in `docs/benchmarks/translate.md`.
#![allow(clippy::unwrap_used, clippy::print_stdout, reason = "tests")]

use limp_ltl::{Atom, Formula};
use limp_translate::{OfflineTranslator, TranslateError, Translator};
use std::collections::BTreeMap;
use std::path::PathBuf;

/// Measured (equivalent, wrong) per dataset: a regression floor and ceiling.
const LIFTED: (usize, usize) = (524, 41);
const OSM: (usize, usize) = (428, 81);
const CLEANUP: (usize, usize) = (304, 10);

fn data() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data/nl2ltl/lang2ltl/data")
}

/// A CSV file's records (RFC 4180 quoting, records may span lines).
fn csv(text: &str) -> Vec<Vec<String>> {
    let mut rows = Vec::new();
    let mut row = Vec::new();
    let mut field = String::new();
    let mut quoted = false;
    let mut chars = text.chars().peekable();
    while let Some(c) = chars.next() {
        match (quoted, c) {
            (true, '"') if chars.peek() == Some(&'"') => {
                field.push('"');
                chars.next();
            }
            (true, '"') => quoted = false,
            (true, c) => field.push(c),
            (false, '"') if field.is_empty() => quoted = true,
            (false, ',') => row.push(std::mem::take(&mut field)),
            (false, '\n') => {
                row.push(std::mem::take(&mut field));
                rows.push(std::mem::take(&mut row));
            }
            (false, '\r') => {}
            (false, c) => field.push(c),
        }
    }
    if !field.is_empty() || !row.is_empty() {
        row.push(field);
        rows.push(row);
    }
    rows
}

/// A proposition name reduced to its letters and digits.
fn canon(name: &str) -> String {
    name.chars()
        .filter(char::is_ascii_alphanumeric)
        .map(|c| c.to_ascii_lowercase())
        .collect()
}

/// Lang2LTL's prefix notation (`& F a F b`, `G i a X G ! b`); parentheses are ignored.
fn prefix(src: &str) -> Option<Formula<Atom>> {
    use limp_ltl::{BinaryOp as B, UnaryOp as U};
    fn go(tokens: &[&str], k: &mut usize) -> Option<Formula<Atom>> {
        let t = *tokens.get(*k)?;
        *k += 1;
        let unary = match t {
            "!" => Some(U::Not),
            "F" => Some(U::Finally),
            "G" => Some(U::Globally),
            "X" => Some(U::Next),
            _ => None,
        };
        if let Some(op) = unary {
            return Some(Formula::Unary(op, Box::new(go(tokens, k)?)));
        }
        let binary = match t {
            "&" => Some(B::And),
            "|" => Some(B::Or),
            "U" => Some(B::Until),
            "R" => Some(B::Release),
            "W" => Some(B::WeakUntil),
            "M" => Some(B::StrongRelease),
            "i" => Some(B::Implies),
            "e" => Some(B::Equiv),
            _ => None,
        };
        if let Some(op) = binary {
            let a = go(tokens, k)?;
            let b = go(tokens, k)?;
            return Some(Formula::Binary(op, Box::new(a), Box::new(b)));
        }
        Some(Formula::Atom(Atom::Prop(canon(t))))
    }
    let tokens: Vec<&str> = src
        .split_whitespace()
        .filter(|t| *t != "(" && *t != ")")
        .collect();
    let mut k = 0;
    let f = go(&tokens, &mut k)?;
    (k == tokens.len()).then_some(f)
}

/// Infix LTL whose propositions may contain spaces (`F ( Science Library )`).
fn infix(src: &str) -> Option<Formula<Atom>> {
    let mut out = String::new();
    let mut name: Vec<&str> = Vec::new();
    let spaced = src
        .replace('(', " ( ")
        .replace(')', " ) ")
        .replace('!', " ! ");
    let flush = |name: &mut Vec<&str>, out: &mut String| {
        if !name.is_empty() {
            out.push_str(&canon(&name.join("_")));
            out.push(' ');
            name.clear();
        }
    };
    for t in spaced.split_whitespace() {
        if matches!(
            t,
            "F" | "G" | "X" | "U" | "&" | "|" | "!" | "(" | ")" | "->" | "<->"
        ) {
            flush(&mut name, &mut out);
            out.push_str(t);
            out.push(' ');
        } else {
            name.push(t);
        }
    }
    flush(&mut name, &mut out);
    limp_ltl::parse(&out).ok()
}

/// The translation with `near[x]` (no descriptor) as the proposition `x`; any other atom
/// keeps its full text, which no dataset proposition equals.
fn as_props(f: &Formula<Atom>, align: &dyn Fn(&str) -> String) -> Formula<Atom> {
    f.map_atoms(&mut |a: &Atom| match a {
        Atom::Skill(s)
            if s.skill == limp_ltl::Skill::Near
                && s.args.len() == 1
                && s.args[0].constraints.is_empty() =>
        {
            Atom::Prop(align(&s.args[0].name))
        }
        other => Atom::Prop(format!("other:{other}")),
    })
}

#[derive(Default, Debug, Clone, Copy)]
struct Bins {
    total: usize,
    equivalent: usize,
    refused: usize,
    wrong: usize,
}

struct Case {
    group: String,
    sentence: String,
    gold: Formula<Atom>,
}

struct Outcome {
    bins: BTreeMap<String, Bins>,
    wrong: Vec<String>,
}

fn run(cases: &[Case], align: &dyn Fn(&str) -> String) -> Outcome {
    let translator = OfflineTranslator::new();
    let mut bins: BTreeMap<String, Bins> = BTreeMap::new();
    let mut wrong = Vec::new();
    for case in cases {
        let b = bins.entry(case.group.clone()).or_default();
        b.total += 1;
        match translator.translate(&case.sentence) {
            Ok(t) => {
                let ours = as_props(&t.formula, align);
                let same = limp_translate::eval::canonical(&ours)
                    == limp_translate::eval::canonical(&case.gold)
                    || matches!(
                        limp_automaton::equivalent(&ours, &case.gold),
                        limp_automaton::Equivalence::Equal
                    );
                if same {
                    b.equivalent += 1;
                } else {
                    b.wrong += 1;
                    wrong.push(format!(
                        "[{}] {}\n    ours: {}\n    gold: {}",
                        case.group, case.sentence, t.formula, case.gold
                    ));
                }
            }
            Err(TranslateError::NotUnderstood { span, text, .. }) => {
                assert_eq!(case.sentence.get(span), Some(text.as_str()));
                b.refused += 1;
            }
            Err(TranslateError::Empty) => b.refused += 1,
        }
    }
    Outcome { bins, wrong }
}

fn report(name: &str, outcome: &Outcome) -> Bins {
    println!("\n## {name}\n");
    println!("| pattern | sentences | equivalent | refused (span quoted) | wrong |");
    println!("| --- | ---: | ---: | ---: | ---: |");
    let mut all = Bins::default();
    for (group, b) in &outcome.bins {
        println!(
            "| {group} | {} | {} | {} | {} |",
            b.total, b.equivalent, b.refused, b.wrong
        );
        all.total += b.total;
        all.equivalent += b.equivalent;
        all.refused += b.refused;
        all.wrong += b.wrong;
    }
    println!(
        "| all | {} | {} | {} | {} |",
        all.total, all.equivalent, all.refused, all.wrong
    );
    for w in &outcome.wrong {
        println!("WRONG {w}");
    }
    all
}

fn read(path: &str) -> Option<String> {
    let p = data().join(path);
    match std::fs::read_to_string(&p) {
        Ok(t) => Some(t),
        Err(_) => {
            println!("skipped: {} not found", p.display());
            None
        }
    }
}

/// Place names for the lifted placeholders (none of them is a word the translator
/// treats specially).
const PLACES: [(&str, &str); 5] = [
    ("a", "kitchen"),
    ("b", "garage"),
    ("c", "library"),
    ("d", "lobby"),
    ("h", "garden"),
];

/// `visit a b and c` -> `visit the kitchen, the garage and the library`.
fn ground_lifted(utterance: &str, props: &[&str]) -> String {
    let words: Vec<&str> = utterance.split_whitespace().collect();
    let is_prop = |w: &str| props.contains(&w);
    let mut out = Vec::new();
    for (k, w) in words.iter().enumerate() {
        if is_prop(w) {
            let place = PLACES.iter().find(|(p, _)| p == w).map_or(*w, |(_, n)| n);
            let comma = words.get(k + 1).is_some_and(|n| is_prop(n));
            out.push(format!("the {place}{}", if comma { "," } else { "" }));
        } else {
            out.push((*w).to_owned());
        }
    }
    out.join(" ")
}

#[test]
fn lang2ltl_lifted_patterns() {
    let Some(text) = read("symbolic_batch12_noperm.csv") else {
        return;
    };
    let mut cases = Vec::new();
    for row in csv(&text).into_iter().skip(1) {
        let [pattern, props, utterance, ltl] = &row[..] else {
            continue;
        };
        let props: Vec<&str> = props
            .trim_matches(|c| c == '[' || c == ']')
            .split(',')
            .map(|p| p.trim().trim_matches('\''))
            .collect();
        let gold = prefix(ltl).unwrap_or_else(|| panic!("{ltl}"));
        cases.push(Case {
            group: pattern.clone(),
            sentence: ground_lifted(utterance, &props),
            gold,
        });
    }
    let align = |name: &str| {
        PLACES
            .iter()
            .find(|(_, n)| canon(n) == canon(name))
            .map_or_else(|| canon(name), |(p, _)| (*p).to_owned())
    };
    let outcome = run(&cases, &align);
    let all = report("Lang2LTL lifted (symbolic_batch12_noperm)", &outcome);
    assert!(all.total > 1000, "{all:?}");
    assert_eq!(all.total, all.equivalent + all.refused + all.wrong);
    assert!(
        all.equivalent >= LIFTED.0 && all.wrong <= LIFTED.1,
        "{all:?}"
    );
}

#[test]
fn lang2ltl_grounded_osm() {
    let mut cases = Vec::new();
    if let Some(text) = read("osm/osm_corlw.csv") {
        for row in csv(&text).into_iter().skip(1) {
            let [sentence, ltl] = &row[..] else { continue };
            cases.push(Case {
                group: "osm_corlw".into(),
                sentence: sentence.clone(),
                gold: infix(ltl).unwrap_or_else(|| panic!("{ltl}")),
            });
        }
    }
    if let Some(text) = read("osm/providence_500.csv") {
        for row in csv(&text).into_iter().skip(1) {
            let [template, sentence, ltl] = &row[..] else {
                continue;
            };
            cases.push(Case {
                group: format!("providence {template}"),
                sentence: sentence.clone(),
                gold: infix(ltl).unwrap_or_else(|| panic!("{ltl}")),
            });
        }
    }
    if cases.is_empty() {
        return;
    }
    let outcome = run(&cases, &canon);
    let all = report(
        "Lang2LTL grounded OSM (osm_corlw, providence_500)",
        &outcome,
    );
    assert_eq!(all.total, all.equivalent + all.refused + all.wrong);
    assert!(all.equivalent >= OSM.0 && all.wrong <= OSM.1, "{all:?}");
}

#[test]
fn lang2ltl_cleanup_world() {
    let Some(text) = read("cleanup_gopalan/cleanup_cleaned.csv") else {
        return;
    };
    // Cleanup World's rooms: the propositions are the rooms' colours.
    let colours = [("b", "blue"), ("c", "green"), ("d", "red"), ("y", "yellow")];
    let mut cases = Vec::new();
    for row in csv(&text).into_iter().skip(1) {
        let [sentence, ltl] = &row[..] else { continue };
        cases.push(Case {
            group: "cleanup".into(),
            sentence: sentence.clone(),
            gold: prefix(ltl).unwrap_or_else(|| panic!("{ltl}")),
        });
    }
    // A referent is a room when its name holds exactly one colour word and a room word
    // (Cleanup World draws its rooms as coloured rectangles and squares).
    let align = move |name: &str| {
        let words: Vec<&str> = name.split('_').collect();
        let found: Vec<&str> = colours
            .iter()
            .filter(|(_, c)| words.contains(c))
            .map(|(p, _)| *p)
            .collect();
        let roomy = words.iter().any(|w| {
            matches!(
                *w,
                "room"
                    | "region"
                    | "area"
                    | "one"
                    | "rooms"
                    | "regions"
                    | "areas"
                    | "rectangle"
                    | "rectangles"
                    | "square"
                    | "squares"
            )
        });
        match found[..] {
            [p] if roomy || words.len() == 1 => p.to_owned(),
            _ => canon(name),
        }
    };
    let outcome = run(&cases, &align);
    let all = report("Lang2LTL Cleanup World (cleanup_cleaned)", &outcome);
    assert!(all.total > 600, "{all:?}");
    assert_eq!(all.total, all.equivalent + all.refused + all.wrong);
    assert!(
        all.equivalent >= CLEANUP.0 && all.wrong <= CLEANUP.1,
        "{all:?}"
    );
}
