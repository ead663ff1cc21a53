//! The task automaton against the brute-force lasso semantics of `limp_ltl`: a finite
//! trace is accepted iff `trace · last^ω` satisfies the formula (`docs/formulas.md`).
#![allow(clippy::unwrap_used)]

use limp_automaton::{Letter, TaskAutomaton};
use limp_ltl::semantics::{Lasso, satisfies};
use limp_ltl::{Atom, strategy};
use proptest::prelude::*;
use std::collections::BTreeSet;

fn to_letter(t: &TaskAutomaton<Atom>, set: &BTreeSet<Atom>) -> Letter {
    Letter::from_true_atoms(set.iter().filter_map(|a| t.atom_index(a)))
}

fn traces(n: usize) -> impl Strategy<Value = Vec<Vec<BTreeSet<Atom>>>> {
    let atoms = strategy::props(n);
    let letter = proptest::sample::subsequence(atoms, 0..=n)
        .prop_map(|v| v.into_iter().collect::<BTreeSet<_>>());
    proptest::collection::vec(proptest::collection::vec(letter, 1..=7), 8)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn task_automaton_matches_lasso_semantics(
        (f, ts) in (1usize..=4).prop_flat_map(|n| (strategy::plain_formula(n, 5, 15), traces(n)))
    ) {
        let t = TaskAutomaton::new_unchecked(&f);
        for trace in ts {
            let letters: Vec<Letter> = trace.iter().map(|s| to_letter(&t, s)).collect();
            let want = satisfies(&f, &Lasso::from_finite_trace(trace.clone()).unwrap());
            prop_assert_eq!(t.accepts(&letters), want, "formula {} trace {:?}", f, trace);
        }
    }

    #[test]
    fn task_automaton_is_deterministic_and_complete(f in strategy::plain_formula(3, 4, 12)) {
        let t = TaskAutomaton::new_unchecked(&f);
        let n = t.atoms().len();
        for q in 0..t.state_count() {
            for m in 0..(1usize << n) {
                let l = Letter::from_true_atoms((0..n).filter(|i| m >> i & 1 == 1));
                let hits = t.transitions(q).iter().filter(|tr| tr.guard.holds(&l)).count();
                prop_assert_eq!(hits, 1);
            }
        }
        if let Some(v) = t.violated() {
            prop_assert!(t.self_loop_guard(v).is_true());
            prop_assert!(!t.is_accepting(v));
        }
    }
}

/// The number of states of the minimal DFA equivalent to `t`, by Moore refinement on
/// explicit letters (a brute-force reference for the symbolic Hopcroft refinement).
fn explicit_minimal_size(t: &TaskAutomaton<Atom>) -> usize {
    let n = t.atoms().len();
    let letters: Vec<Letter> = (0..(1usize << n))
        .map(|m| Letter::from_true_atoms((0..n).filter(|i| m >> i & 1 == 1)))
        .collect();
    let delta: Vec<Vec<usize>> = (0..t.state_count())
        .map(|q| letters.iter().map(|l| t.step(q, l)).collect())
        .collect();
    // Reachable states only.
    let mut reach = vec![false; t.state_count()];
    let mut stack = vec![t.initial()];
    reach[t.initial()] = true;
    while let Some(q) = stack.pop() {
        for &r in &delta[q] {
            if !reach[r] {
                reach[r] = true;
                stack.push(r);
            }
        }
    }
    let states: Vec<usize> = (0..t.state_count()).filter(|&q| reach[q]).collect();
    let mut class: Vec<usize> = (0..t.state_count())
        .map(|q| usize::from(t.is_accepting(q)))
        .collect();
    loop {
        let mut ids = std::collections::HashMap::new();
        let mut next = class.clone();
        for &q in &states {
            let sig: Vec<usize> = delta[q].iter().map(|&r| class[r]).collect();
            let len = ids.len();
            next[q] = *ids.entry((class[q], sig)).or_insert(len);
        }
        let before = states
            .iter()
            .map(|&q| class[q])
            .collect::<BTreeSet<_>>()
            .len();
        class = next;
        if ids.len() == before {
            return ids.len();
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn task_automaton_is_minimal(f in (1usize..=4).prop_flat_map(|n| strategy::plain_formula(n, 5, 15))) {
        let t = TaskAutomaton::new_unchecked(&f);
        prop_assert_eq!(explicit_minimal_size(&t), t.state_count(), "formula {}", f);
    }
}
