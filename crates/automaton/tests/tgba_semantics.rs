//! The Büchi automata and the equivalence check against the brute-force lasso
//! semantics of `limp_ltl` on random formulas and random lasso words.
#![allow(clippy::unwrap_used)]

use limp_automaton::{Equivalence, Letter, Tgba, equivalent, satisfying_word};
use limp_ltl::semantics::{Lasso, satisfies};
use limp_ltl::{Atom, Formula, strategy};
use proptest::prelude::*;
use std::collections::BTreeSet;

fn letters(t: &Tgba<Atom>, word: &[BTreeSet<Atom>]) -> Vec<Letter> {
    word.iter()
        .map(|s| Letter::from_true_atoms(s.iter().filter_map(|a| t.atoms().binary_search(a).ok())))
        .collect()
}

fn words(n: usize) -> impl Strategy<Value = Vec<Lasso<BTreeSet<Atom>>>> {
    proptest::collection::vec(strategy::lasso(strategy::props(n), 3, 3), 8)
}

fn formula_and_words() -> impl Strategy<Value = (Formula<Atom>, Vec<Lasso<BTreeSet<Atom>>>)> {
    (1usize..=5).prop_flat_map(|n| (strategy::plain_formula(n, 5, 15), words(n)))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn tgba_accepts_iff_formula_holds((f, ws) in formula_and_words()) {
        let t = Tgba::new(&f);
        let ba = t.degeneralize();
        for w in &ws {
            let want = satisfies(&f, w);
            let (p, c) = (letters(&t, w.prefix()), letters(&t, w.cycle()));
            prop_assert_eq!(t.accepts(&p, &c), want, "TGBA, formula {} word {:?}", f, w);
            prop_assert_eq!(ba.accepts(&p, &c), want, "BA, formula {} word {:?}", f, w);
        }
        match satisfying_word(&f) {
            Some(w) => prop_assert!(satisfies(&f, &w), "witness {:?} does not satisfy {}", w, f),
            None => for w in &ws { prop_assert!(!satisfies(&f, w)); },
        }
    }

    #[test]
    fn equivalence_agrees_with_sampling(
        (a, b, ws) in (1usize..=3).prop_flat_map(|n| (strategy::plain_formula(n, 3, 8), strategy::plain_formula(n, 3, 8), words(n)))
    ) {
        match equivalent(&a, &b) {
            Equivalence::Equal => for w in &ws {
                prop_assert_eq!(satisfies(&a, w), satisfies(&b, w), "claimed equal: {} and {} on {:?}", a, b, w);
            },
            Equivalence::Differ { word, in_a_not_b } => {
                prop_assert_eq!(satisfies(&a, &word), in_a_not_b, "{} vs {} on {:?}", a, b, word);
                prop_assert_eq!(satisfies(&b, &word), !in_a_not_b, "{} vs {} on {:?}", a, b, word);
            }
        }
        prop_assert!(equivalent(&a, &limp_ltl::to_nnf(&a)).is_equal());
    }
}

/// Every lasso word over `atoms` with a prefix of at most `max_prefix` letters and a
/// cycle of 1 to `max_cycle` letters.
fn all_lassos(atoms: &[Atom], max_prefix: usize, max_cycle: usize) -> Vec<Lasso<BTreeSet<Atom>>> {
    let letters: Vec<BTreeSet<Atom>> = (0..(1usize << atoms.len()))
        .map(|m| {
            (0..atoms.len())
                .filter(|i| m >> i & 1 == 1)
                .map(|i| atoms[i].clone())
                .collect()
        })
        .collect();
    let words = |len: usize| -> Vec<Vec<BTreeSet<Atom>>> {
        let mut out = vec![Vec::new()];
        for _ in 0..len {
            out = out
                .into_iter()
                .flat_map(|w| {
                    letters.iter().map(move |l| {
                        let mut w2 = w.clone();
                        w2.push(l.clone());
                        w2
                    })
                })
                .collect();
        }
        out
    };
    let mut out = Vec::new();
    for p in 0..=max_prefix {
        for c in 1..=max_cycle {
            for prefix in words(p) {
                for cycle in words(c) {
                    out.push(Lasso::new(prefix.clone(), cycle).unwrap());
                }
            }
        }
    }
    out
}

/// The pattern formulas on which the reductions fire (WDBA minimisation verified by
/// products, syntactic obligations, simulation, implication pruning), checked on every
/// short lasso word.
#[test]
fn reduced_automata_of_patterns_match_semantics_exhaustively() {
    let cases = [
        // (formula, expected acceptance "WDBA" or not, most states)
        (
            "Fp0 -> (((p1 & X(!p0 U p2)) -> X(!p0 U (p2 & Fp3))) U p0)",
            true,
            6,
        ),
        (
            "Fp0 -> (!p0 U (p0 & (!p1 W (p1 W (!p1 W (p1 W G!p1))))))",
            true,
            6,
        ),
        ("!(Gp0 | Gp2 | (G(p0 | FGp1) & G(p2 | FG!p1)))", true, 4),
        ("(p0 & Xp1) R X(((p2 U p3) R p0) U (p2 R p0))", false, 5),
        ("(GFp1 | FGp2) & (GFp2 | FGp3)", false, 6),
        ("G(p0 -> (!p1 U (p1 U (!p1 U (p1 U (p1 & p2))))))", false, 5),
        ("Fp0 & F!p0", true, 4),
        ("F(p0 & F(p1 & Fp2))", true, 4),
        ("G(p0 -> Fp1) & ((Xp0 U Xp1) | !X(p0 U p1))", false, 2),
        // Suspension: conjunctions and disjunctions with suspendable parts.
        ("(GFp1 | FGp2) & (GFp2 | FGp3) & (GFp3 | FGp4)", false, 8),
        ("!(Gp2 | Gp0 | (G(p0 | GFp1) & G(p2 | GF!p1)))", false, 6),
        ("GFp0 -> GFp1", false, 2),
        ("(GFp1 & GFp0) -> GFp2", false, 3),
        ("F(p0 & XGp1) | GFp2", false, 2),
        ("(p0 U p1) & FGp2 & GF!p0", false, 3),
        // Accepting SCCs of `p0 W p1` are not bottom: the plain product.
        ("(p0 W p1) & GFp2", false, 2),
        ("(p0 W p1) & (GFp2 | FGp0)", false, 4),
        // Simplifier rules: U/W with G of the left side, R/M with F, X through binary
        // operators, absorption, complementary operands.
        (
            "G(p0 -> (((p1 & X(!p2 U p3)) -> X(!p2 U (p3 & Fp4))) U (p2 | G((p1 & X(!p2 U p3)) -> X(!p2 U (p3 & Fp4))))))",
            false,
            8,
        ),
        ("p0 U (p1 | Gp0)", true, 2),
        ("p0 W (p1 | Gp0)", true, 2),
        ("p0 R (p1 & Fp0)", true, 2),
        ("p0 M (p1 & Fp0)", true, 2),
        ("(p0 U Gp0) | (p1 R Fp1)", true, 3),
        (
            "(Xp0 U Xp1) & (Xp1 R Xp2) & (Xp0 W Xp2) | (Xp1 M Xp0)",
            true,
            4,
        ),
        ("Fp0 & ((Fp0 & p1) | p2) & (Gp1 | (Gp1 & p2) | p0)", true, 4),
        ("(p0 U p1) | (!p0 R !p1) | p2", false, 1),
        ("X(p0 U Gp1) & X(!p0 R F!p1)", false, 1),
        // F a & s = F(a & s) inside |, merged with the other F's.
        ("!(GFp0 <-> GFp1)", false, 3),
        ("(GFp0 & FGp1) | (FGp0 & GF!p1 & GFp2)", false, 3),
        ("(GFp0 & FGp1) | Fp2", false, 3),
        // (a U b) | G a = a W b, (a R b) & F a = a M b.
        ("(p0 U p1) | Gp0 | p2", true, 3),
        ("(p0 R p1) & Fp0", true, 2),
        ("G(p0 -> G((p1 & XFp2) -> X(!p2 U (p2 & Fp3))))", false, 5),
        // Containment at the top: an implied conjunct, an implying disjunct.
        ("G(p0 -> Fp1) & ((Xp0 U p1) | !X(p0 U (p0 & p1)))", false, 2),
        ("(Fp0 | Gp1) & GFp0", false, 1),
        ("Gp0 | G(p0 & p1)", false, 1),
        ("F(p0 & Xp1) | F(p0 & XFp1)", true, 3),
        // A transient `G a | …` state waits on itself.
        ("G!p0 | F(p0 & (!p1 W p2))", false, 4),
        ("Gp0 | (p0 U p1) | F(p2 & Xp1)", true, 4),
        // G(a & X e) = G(a & e) for eventual e, F(a | X u) = F(a | u) for universal u.
        ("G(p0 & XF(p1 & XFp2))", false, 1),
        // G F(b & e) = G F b & G e for eventual e; F G(b | u) = F G b | F u.
        ("G(p0 & XF(p1 & XF(p2 & XFp3)))", false, 1),
        ("GF(p0 & XFp1)", false, 1),
        ("FG(p0 | Gp1)", false, 3),
        ("F(p2 | G(p0 | XGp1))", false, 4),
        ("F(p0 | XG(p1 | XGp2))", false, 4),
        ("F(XGp0 | p1)", false, 3),
        // Marks inside non-accepting SCCs are cleared before simulation: the copies
        // that committed to the `G` branch with a pending obligation (no accepting
        // cycle) become simulated by the uncommitted states.
        (
            "G(p0 -> ((p1 -> (!p2 U (!p2 & p3 & X(!p2 U p4)))) U (p2 | G(p1 -> (p3 & XFp4)))))",
            false,
            8,
        ),
        ("Fp0 U Gp1", false, 3),
    ];
    for (text, wdba, most) in cases {
        let f = limp_ltl::parse(text).unwrap();
        let t = Tgba::new(&f);
        assert_eq!(
            t.acceptance_names() == ["WDBA"],
            wdba,
            "{text}: {:?}",
            t.acceptance_names()
        );
        assert!(
            t.state_count() <= most,
            "{text}: {} states",
            t.state_count()
        );
        let atoms: Vec<Atom> = t.atoms().to_vec();
        let (prefix, cycle) = if atoms.len() <= 3 { (2, 2) } else { (1, 2) };
        for w in all_lassos(&atoms, prefix, cycle) {
            let (p, c) = (letters(&t, w.prefix()), letters(&t, w.cycle()));
            assert_eq!(t.accepts(&p, &c), satisfies(&f, &w), "{text} on {w:?}");
        }
    }
}

/// Acceptance sets that the same edges carry are merged into one (after the marks
/// outside accepting SCCs are cleared), and the automaton still reads the formula's
/// language on every short lasso word.
#[test]
fn equal_acceptance_sets_are_merged() {
    let cases = [
        // (formula, acceptance sets)
        ("!(Gp2 | Gp0 | (G(p0 | GFp1) & G(p2 | GF!p1)))", 1),
        ("p0 U (p1 & X(p2 U p3))", 1),
        ("Fp0 U Gp1", 1),
        // Two sets on different edges of one accepting SCC stay apart.
        ("GFp0 & GFp1", 2),
    ];
    for (text, sets) in cases {
        let f = limp_ltl::parse(text).unwrap();
        let t = Tgba::new(&f);
        assert_eq!(
            t.acceptance_sets(),
            sets,
            "{text}: {:?}",
            t.acceptance_names()
        );
        assert_eq!(t.acceptance_names().len(), sets, "{text}");
        let atoms: Vec<Atom> = t.atoms().to_vec();
        for w in all_lassos(&atoms, 2, 2) {
            let (p, c) = (letters(&t, w.prefix()), letters(&t, w.cycle()));
            assert_eq!(t.accepts(&p, &c), satisfies(&f, &w), "{text} on {w:?}");
        }
    }
}

/// A random suspendable formula over `n` atoms: `G F a`, `F G a`, or a disjunction or
/// conjunction of two of them (with `a` a random small formula).
fn suspendable(n: usize) -> impl Strategy<Value = Formula<Atom>> {
    use limp_ltl::{BinaryOp, UnaryOp};
    let un = |op, f| Formula::Unary(op, Box::new(f));
    let leaf = (strategy::plain_formula(n, 2, 4), any::<bool>()).prop_map(move |(f, gf)| {
        if gf {
            un(UnaryOp::Globally, un(UnaryOp::Finally, f))
        } else {
            un(UnaryOp::Finally, un(UnaryOp::Globally, f))
        }
    });
    (leaf.clone(), leaf, 0..3u8).prop_map(|(a, b, how)| match how {
        0 => a,
        1 => Formula::Binary(BinaryOp::Or, Box::new(a), Box::new(b)),
        _ => Formula::Binary(BinaryOp::And, Box::new(a), Box::new(b)),
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// Conjunctions and disjunctions of random formulas with suspendable ones, so that
    /// the suspended products and unions are exercised (on their own and nested).
    #[test]
    fn suspended_compositions_accept_iff_formula_holds(
        (f, ws) in (1usize..=3).prop_flat_map(|n| {
            let part = prop_oneof![strategy::plain_formula(n, 3, 8), suspendable(n)];
            (
                proptest::collection::vec((part, any::<bool>()), 2..=4),
                proptest::collection::vec(strategy::lasso(strategy::props(n), 3, 4), 16),
            )
        }).prop_map(|(parts, ws)| {
            let f = parts.into_iter().reduce(|(a, _), (b, and)| {
                let op = if and { limp_ltl::BinaryOp::And } else { limp_ltl::BinaryOp::Or };
                (Formula::Binary(op, Box::new(a), Box::new(b)), and)
            }).map(|(f, _)| f).unwrap();
            (f, ws)
        })
    ) {
        let t = Tgba::new(&f);
        let bare = Tgba::tableau(&f).state_count();
        prop_assert!(t.state_count() <= bare.max(1) * 4, "{}: {} states, tableau {}", f, t.state_count(), bare);
        for w in &ws {
            let (p, c) = (letters(&t, w.prefix()), letters(&t, w.cycle()));
            prop_assert_eq!(t.accepts(&p, &c), satisfies(&f, w), "formula {} word {:?}", f, w);
        }
    }

    /// Larger random formulas than above, so that simulation, implication pruning and
    /// the WDBA check (products with the negation) get exercised.
    #[test]
    fn reduced_tgba_accepts_iff_formula_holds(
        (f, ws) in (2usize..=4).prop_flat_map(|n| (strategy::plain_formula(n, 6, 20), proptest::collection::vec(strategy::lasso(strategy::props(n), 3, 4), 16)))
    ) {
        let t = Tgba::new(&f);
        let ba = t.degeneralize();
        for w in &ws {
            let (p, c) = (letters(&t, w.prefix()), letters(&t, w.cycle()));
            let want = satisfies(&f, w);
            prop_assert_eq!(t.accepts(&p, &c), want, "formula {} word {:?}", f, w);
            prop_assert_eq!(ba.accepts(&p, &c), want, "BA of {} on {:?}", f, w);
        }
    }
}
