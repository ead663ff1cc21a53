//! Brute-force LTL semantics on lasso words `u v^ω`: the reference that other crates'
//! property tests (automata, progression, the plan verifier) check against.
//!
//! A lasso `u v^ω` (prefix `u`, non-empty cycle `v`) has `|u| + |v|` distinct positions;
//! the successor of the last one is the first cycle position. Every subformula is
//! evaluated at every position bottom-up: `X` reads the successor, `U` is the least
//! fixpoint of `b ∨ (a ∧ X(a U b))`, computed by two backward sweeps over the cycle (the
//! first sweep already gets the first cycle position right, as any witness is reached
//! before coming back to it) and one over the prefix. `R`, `W`, `M`, `F`, `G` are
//! reduced to `U` by their dualities. Standard LTL over infinite words (`docs/formulas.md`).
//!
//! Letters are generic: a [`Valuation`] (a set of true atoms) or any letter type with a
//! closure saying which atoms hold in it ([`evaluate_with`]).
//!
//! ```
//! use std::collections::BTreeSet;
//! use limp_ltl::semantics::{Lasso, satisfies};
//! let f = limp_ltl::parse("F(a & X G b)").unwrap();
//! let letter = |names: &[&str]| names.iter().map(|n| limp_ltl::Atom::prop(*n)).collect::<BTreeSet<_>>();
//! let word = Lasso::new(vec![letter(&[]), letter(&["a"])], vec![letter(&["b"])]).unwrap();
//! assert!(satisfies(&f, &word));
//! ```

use std::collections::{BTreeSet, HashSet};
use std::hash::{BuildHasher, Hash};

use crate::ast::{BinaryOp, Formula, UnaryOp};

/// An ultimately periodic infinite word `prefix · cycle^ω` (the cycle is never empty).
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct Lasso<L> {
    pub(crate) prefix: Vec<L>,
    pub(crate) cycle: Vec<L>,
}

impl<L> Lasso<L> {
    /// The word `prefix · cycle^ω`; `None` when `cycle` is empty.
    pub fn new(prefix: Vec<L>, cycle: Vec<L>) -> Option<Self> {
        if cycle.is_empty() {
            None
        } else {
            Some(Lasso { prefix, cycle })
        }
    }

    /// The infinite word of a finite trace in which the last letter repeats forever
    /// (`docs/formulas.md`: the robot rests at its final pose); `None` for an empty trace.
    pub fn from_finite_trace(mut trace: Vec<L>) -> Option<Self> {
        let last = trace.pop()?;
        Some(Lasso {
            prefix: trace,
            cycle: vec![last],
        })
    }

    /// The prefix `u`.
    pub fn prefix(&self) -> &[L] {
        &self.prefix
    }

    /// The cycle `v` (non-empty).
    pub fn cycle(&self) -> &[L] {
        &self.cycle
    }

    /// Number of distinct positions, `|u| + |v|`.
    pub fn positions(&self) -> usize {
        self.prefix.len() + self.cycle.len()
    }

    /// The letter at distinct position `i < positions()`; positions past the end wrap
    /// around the cycle, so this is the letter at position `i` of the infinite word.
    pub fn letter(&self, i: usize) -> &L {
        if i < self.prefix.len() {
            &self.prefix[i]
        } else {
            &self.cycle[(i - self.prefix.len()) % self.cycle.len()]
        }
    }

    /// The distinct position after `i < positions()`.
    pub fn successor(&self, i: usize) -> usize {
        if i + 1 < self.positions() {
            i + 1
        } else {
            self.prefix.len()
        }
    }
}

/// A letter that says which atoms are true in it.
pub trait Valuation<A> {
    /// Whether `atom` holds in this letter.
    fn holds(&self, atom: &A) -> bool;
}

impl<A: Ord> Valuation<A> for BTreeSet<A> {
    fn holds(&self, atom: &A) -> bool {
        self.contains(atom)
    }
}

impl<A: Hash + Eq, S: BuildHasher> Valuation<A> for HashSet<A, S> {
    fn holds(&self, atom: &A) -> bool {
        self.contains(atom)
    }
}

/// Whether `word` satisfies `formula` (at position 0), letters being sets of true atoms.
pub fn satisfies<A, L: Valuation<A>>(formula: &Formula<A>, word: &Lasso<L>) -> bool {
    evaluate_with(formula, word, |letter, atom| letter.holds(atom))
}

/// Whether `word` satisfies `formula`, with `holds(letter, atom)` deciding the atoms.
pub fn evaluate_with<A, L>(
    formula: &Formula<A>,
    word: &Lasso<L>,
    holds: impl FnMut(&L, &A) -> bool,
) -> bool {
    truth_values_with(formula, word, holds)[0]
}

/// The truth value of `formula` at each distinct position of `word`.
pub fn truth_values_with<A, L>(
    formula: &Formula<A>,
    word: &Lasso<L>,
    mut holds: impl FnMut(&L, &A) -> bool,
) -> Vec<bool> {
    let evaluator = Evaluator {
        prefix: word.prefix.len(),
        positions: word.positions(),
    };
    evaluator.eval(formula, &mut |i, atom| holds(word.letter(i), atom))
}

struct Evaluator {
    prefix: usize,
    positions: usize,
}

impl Evaluator {
    fn eval<A>(&self, formula: &Formula<A>, atom: &mut impl FnMut(usize, &A) -> bool) -> Vec<bool> {
        let n = self.positions;
        match formula {
            Formula::Bool(b) => vec![*b; n],
            Formula::Atom(a) => (0..n).map(|i| atom(i, a)).collect(),
            Formula::Unary(op, g) => {
                let g = self.eval(g, atom);
                match op {
                    UnaryOp::Not => not(g),
                    UnaryOp::Next => (0..n).map(|i| g[self.successor(i)]).collect(),
                    UnaryOp::Finally => self.until(&vec![true; n], &g),
                    UnaryOp::Globally => not(self.until(&vec![true; n], &not(g))),
                }
            }
            Formula::Binary(op, l, r) => {
                let a = self.eval(l, atom);
                let b = self.eval(r, atom);
                match op {
                    BinaryOp::And => zip(&a, &b, |x, y| x && y),
                    BinaryOp::Or => zip(&a, &b, |x, y| x || y),
                    BinaryOp::Implies => zip(&a, &b, |x, y| !x || y),
                    BinaryOp::Equiv => zip(&a, &b, |x, y| x == y),
                    BinaryOp::Until => self.until(&a, &b),
                    // a R b = !(!a U !b)
                    BinaryOp::Release => not(self.until(&not(a), &not(b))),
                    // a W b = !(!b U (!a & !b))
                    BinaryOp::WeakUntil => {
                        let neither = zip(&a, &b, |x, y| !x && !y);
                        not(self.until(&not(b), &neither))
                    }
                    // a M b = b U (a & b)
                    BinaryOp::StrongRelease => {
                        let both = zip(&a, &b, |x, y| x && y);
                        self.until(&b, &both)
                    }
                }
            }
        }
    }

    fn successor(&self, i: usize) -> usize {
        if i + 1 < self.positions {
            i + 1
        } else {
            self.prefix
        }
    }

    /// Least fixpoint of `v = b | (a & X v)` on the lasso.
    fn until(&self, a: &[bool], b: &[bool]) -> Vec<bool> {
        let (k, n) = (self.prefix, self.positions);
        let mut v = vec![false; n];
        for _ in 0..2 {
            for i in (k..n).rev() {
                let next = v[self.successor(i)];
                v[i] = b[i] || (a[i] && next);
            }
        }
        for i in (0..k).rev() {
            v[i] = b[i] || (a[i] && v[i + 1]);
        }
        v
    }
}

fn not(mut v: Vec<bool>) -> Vec<bool> {
    for x in &mut v {
        *x = !*x;
    }
    v
}

fn zip(a: &[bool], b: &[bool], f: impl Fn(bool, bool) -> bool) -> Vec<bool> {
    a.iter().zip(b).map(|(&x, &y)| f(x, y)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Atom, parse};

    fn word(prefix: &[&[&str]], cycle: &[&[&str]]) -> Lasso<BTreeSet<Atom>> {
        let letter = |names: &&[&str]| {
            names
                .iter()
                .map(|n| Atom::prop(*n))
                .collect::<BTreeSet<_>>()
        };
        Lasso::new(
            prefix.iter().map(letter).collect(),
            cycle.iter().map(letter).collect(),
        )
        .unwrap()
    }

    fn sat(text: &str, w: &Lasso<BTreeSet<Atom>>) -> bool {
        satisfies(&parse(text).unwrap(), w)
    }

    #[test]
    fn hand_computed_lassos() {
        // a a b (c)^ω
        let w = word(&[&["a"], &["a"], &["b"]], &[&["c"]]);
        assert!(sat("a U b", &w));
        assert!(!sat("a U c", &w));
        assert!(sat("F G c", &w));
        assert!(!sat("G F a", &w));
        assert!(sat("X X b", &w));
        assert!(sat("a W b", &w));
        assert!(!sat("b R a", &w)); // a must hold until and including b: fails at position 2
        assert!(sat("(a | b) U c", &w));
        assert!(sat("X X X G c", &w));
        // (a b)^ω: infinitely often both.
        let w = word(&[], &[&["a"], &["b"]]);
        assert!(sat("G F a & G F b", &w));
        assert!(!sat("F G a", &w));
        assert!(sat("G(a -> X b)", &w));
        assert!(sat("G(a <-> X !a)", &w));
        assert!(sat("a W false", &word(&[], &[&["a"]])));
        assert!(!sat("a U false", &word(&[], &[&["a"]])));
        assert!(sat("b M a", &word(&[&["a"]], &[&["a", "b"]])));
        assert!(!sat("b M a", &word(&[], &[&["a"]])));
        assert!(sat("b R a", &word(&[], &[&["a"]])));
    }

    #[test]
    fn until_needs_its_witness_in_the_cycle() {
        // a^ω with b only in the prefix before a ¬a.
        let w = word(&[&["a"], &[]], &[&["a"], &["a", "b"], &["a"]]);
        let truth = truth_values_with(&parse("a U b").unwrap(), &w, |l, x| l.contains(x));
        assert_eq!(truth, vec![false, false, true, true, true]);
        assert!(sat("X X G F b", &w));
    }

    #[test]
    fn finite_traces_repeat_their_last_letter() {
        let letter = |names: &[&str]| {
            names
                .iter()
                .map(|n| Atom::prop(*n))
                .collect::<BTreeSet<_>>()
        };
        let w = Lasso::from_finite_trace(vec![letter(&["a"]), letter(&["b"])]).unwrap();
        assert!(sat("a & X G b", &w));
        assert_eq!(w.positions(), 2);
        assert!(Lasso::<BTreeSet<Atom>>::from_finite_trace(vec![]).is_none());
    }
}
