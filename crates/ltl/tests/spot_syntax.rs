//! Spot's formula syntax: every construct Spot prints (`ltlcross`'s `%f`, `randltl`,
//! `ltlfilt`) parses to the formula its limp spelling denotes, and a committed corpus of
//! `randltl` formulas (`fixtures/ltl/randltl_spot.txt`) parses both fully parenthesised
//! and with Spot's minimal parentheses, to the same formula.
//!
//! One test also asks Spot itself, when it is at hand (`../shared/tools/spot` beside the
//! repository, or `$LIMP_SPOT_BIN`), whether limp's print of each corpus formula is
//! equivalent to Spot's text; without Spot it says so on stderr and passes.

#![allow(clippy::unwrap_used, clippy::expect_used, reason = "tests")]

use std::io::Write;
use std::path::PathBuf;
use std::process::{Command, Stdio};

use limp_ltl::{Atom, Formula, parse};

const CORPUS: &str = include_str!("../../../fixtures/ltl/randltl_spot.txt");

fn parsed(text: &str) -> Formula<Atom> {
    parse(text).unwrap_or_else(|e| panic!("{text:?}: {e}"))
}

/// The corpus as (fully parenthesised, minimal parentheses) pairs.
fn corpus() -> Vec<(&'static str, &'static str)> {
    let mut pairs = Vec::new();
    let mut full = None;
    for line in CORPUS.lines() {
        if let Some(text) = line.strip_prefix("full: ") {
            assert!(full.is_none(), "two `full:` lines in a row before {text}");
            full = Some(text);
        } else if let Some(text) = line.strip_prefix("plain: ") {
            let full = full
                .take()
                .expect("a `plain:` line without its `full:` line");
            pairs.push((full, text));
        } else {
            assert!(
                line.is_empty() || line.starts_with('#'),
                "bad line {line:?}"
            );
        }
    }
    assert!(full.is_none(), "a trailing `full:` line");
    pairs
}

#[test]
fn spot_constructs_parse_as_their_limp_spelling() {
    for (spot, limp) in [
        ("0", "false"),
        ("1", "true"),
        ("X(0) | F(1)", "X false | F true"),
        ("a xor b", "!(a <-> b)"),
        ("a ^ b", "!(a <-> b)"),
        ("a ⊕ b", "!(a <-> b)"),
        ("(a) xor (b)", "!(a <-> b)"),
        ("a -> b", "a -> b"),
        ("a <-> b", "a <-> b"),
        ("a W b", "a W b"),
        ("a M b", "a M b"),
        ("a R b", "a V b"),
        ("[]a", "G a"),
        ("<>a", "F a"),
        ("[]<>a -> <>[]b", "G F a -> F G b"),
        ("\"a.b\" U \"Fa\"", "\"a.b\" U \"Fa\""),
        ("(\"X0\") & (X0)", "X0 & X0"),
        (
            "!(G((X((0))) M (!((X((a) xor (b))) -> (c)))))",
            "!G(X false M !(X !(a <-> b) -> c))",
        ),
        // xor sits between | and & (Spot's parsetl.yy), and is left-associative.
        ("a | b xor c & d", "a | !(b <-> c & d)"),
        ("a xor b xor c", "!(!(a <-> b) <-> c)"),
        ("a xor b -> c", "!(a <-> b) -> c"),
        ("a xor b U c", "!(a <-> b U c)"),
        ("!a xor Fb", "!(!a <-> F b)"),
        ("a xor b | c", "!(a <-> b) | c"),
    ] {
        assert_eq!(parsed(spot), parsed(limp), "{spot} against {limp}");
    }
}

#[test]
fn spot_atoms_with_dots_need_quotes() {
    // Spot prints `a.b` bare; limp reads only `[A-Za-z0-9_]` names bare.
    let err = parse("a.b U c").unwrap_err();
    assert_eq!(err.to_string(), "unexpected character `.` at 1..2");
    assert_eq!(
        parsed("\"a.b\" U c"),
        Formula::until(Formula::Atom(Atom::Prop("a.b".into())), parsed("c"))
    );
}

#[test]
fn xor_is_an_operator_and_its_name_is_quoted() {
    assert_eq!(
        parse("xor").unwrap_err().to_string(),
        "expected a formula, found `xor` at 0..3"
    );
    assert_eq!(
        parse("a xor").unwrap_err().to_string(),
        "expected a formula, found end of input at 5..5"
    );
    let prop = Formula::Atom(Atom::Prop("xor".into()));
    assert_eq!(prop.to_string(), "\"xor\"");
    assert_eq!(parsed("\"xor\""), prop);
    // Only the whole lowercase word is the operator, as in Spot.
    assert_eq!(parsed("xorb"), Formula::Atom(Atom::Prop("xorb".into())));
    assert_eq!(parsed("Xor"), Formula::next(parsed("or")));
    // xor prints as the formula it abbreviates.
    assert_eq!(parsed("a xor b").to_string(), "!(a <-> b)");
}

#[test]
fn randltl_corpus_parses_with_and_without_parentheses() {
    let pairs = corpus();
    assert_eq!(pairs.len(), 300);
    for (full, plain) in &pairs {
        let f = parsed(full);
        assert_eq!(parsed(plain), f, "{full} against {plain}");
        assert_eq!(parsed(&f.to_string()), f, "{full}");
    }
}

/// Spot's `bin/` folder: `$LIMP_SPOT_BIN`, or `../shared/tools/spot/bin` beside the repo.
fn spot_bin() -> Option<PathBuf> {
    let dir = match std::env::var_os("LIMP_SPOT_BIN") {
        Some(dir) => PathBuf::from(dir),
        None => PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/tools/spot/bin"),
    };
    dir.join("ltlfilt").is_file().then_some(dir)
}

#[test]
fn spot_agrees_with_limps_reading_of_the_corpus() {
    let Some(bin) = spot_bin() else {
        eprintln!("skipped: Spot not found (set LIMP_SPOT_BIN or put it at ../shared/tools/spot)");
        return;
    };
    // One biconditional per formula, Spot's text against limp's print; ltlfilt keeps
    // those equivalent to `1`, so every line must come back.
    let pairs = corpus();
    let input: String = pairs
        .iter()
        .map(|(full, _)| format!("({full}) <-> ({})\n", parsed(full)))
        .collect();
    let mut child = Command::new(bin.join("ltlfilt"))
        .args(["--equivalent-to=1", "--count"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .expect("ltlfilt runs");
    child
        .stdin
        .take()
        .unwrap()
        .write_all(input.as_bytes())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    let count = String::from_utf8_lossy(&out.stdout);
    assert_eq!(
        count.trim(),
        pairs.len().to_string(),
        "formulas Spot reads as limp does"
    );
}
