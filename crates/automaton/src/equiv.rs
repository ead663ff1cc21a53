//! Language equivalence and inclusion of two formulas, with a counterexample word.
//!
//! `a` is included in `b` iff `a & !b` has no accepting run: the TGBA of `a & !b` is
//! exactly the product of the automata of `a` and `!b` (the tableau conjoins the
//! obligations), so one translation plus an emptiness check decides inclusion; two
//! inclusions decide equivalence. When they differ, the counterexample is a lasso word
//! `u v^ω` found by the emptiness check (shortest prefix to an accepting component,
//! then a short cycle through every acceptance set).

use crate::formula::{self, Store};
use crate::tgba::Tgba;
use limp_ltl::Formula;
use limp_ltl::semantics::Lasso;
use std::collections::BTreeSet;
use std::fmt::{self, Display};

/// A lasso word over sets of true atoms (letters list only the true atoms).
pub type Word<A> = Lasso<BTreeSet<A>>;

/// The answer of [`equivalent`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Equivalence<A> {
    /// Both formulas accept the same infinite words.
    Equal,
    /// They differ on `word`: it satisfies the first formula and not the second when
    /// `in_a_not_b`, and the other way round otherwise.
    Differ {
        /// A lasso word on which they differ.
        word: Word<A>,
        /// Whether `word` satisfies `a` (and not `b`).
        in_a_not_b: bool,
    },
}

impl<A> Equivalence<A> {
    /// Whether the formulas are equivalent.
    pub fn is_equal(&self) -> bool {
        matches!(self, Self::Equal)
    }
}

/// The answer of [`inclusion`]: whether every word of `a` satisfies `b`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Inclusion<A> {
    /// `a` implies `b`.
    Included,
    /// `word` satisfies `a` but not `b`.
    NotIncluded(Word<A>),
}

/// A word satisfying `a & !b`, if any.
fn difference<A: Clone + Ord + Display>(
    a: &Formula<A>,
    b: &Formula<A>,
    atoms: &[A],
) -> Option<Word<A>> {
    let mut store = Store::new();
    let fa = formula::intern(&mut store, a, false, atoms);
    let nb = formula::intern(&mut store, b, true, atoms);
    let root = store.and2(fa, nb);
    Tgba::build(atoms.to_vec(), store, root, false).accepted_lasso()
}

/// Decides whether `a` and `b` are language-equivalent over infinite words; when they
/// are not, returns a lasso word on which they differ.
///
/// ```
/// use limp_ltl::{Formula, UnaryOp};
/// use limp_automaton::{equivalent, Equivalence};
/// let a = Formula::Atom("a".to_string());
/// let ff = Formula::Unary(UnaryOp::Finally, Box::new(Formula::Unary(UnaryOp::Finally, Box::new(a.clone()))));
/// let f = Formula::Unary(UnaryOp::Finally, Box::new(a.clone()));
/// assert!(equivalent(&ff, &f).is_equal());
/// assert!(matches!(equivalent(&f, &a), Equivalence::Differ { in_a_not_b: true, .. }));
/// ```
pub fn equivalent<A: Clone + Ord + Display>(a: &Formula<A>, b: &Formula<A>) -> Equivalence<A> {
    let atoms = formula::alphabet(&[a, b]);
    if let Some(word) = difference(a, b, &atoms) {
        return Equivalence::Differ {
            word,
            in_a_not_b: true,
        };
    }
    if let Some(word) = difference(b, a, &atoms) {
        return Equivalence::Differ {
            word,
            in_a_not_b: false,
        };
    }
    Equivalence::Equal
}

/// Decides whether every word satisfying `a` satisfies `b`.
pub fn inclusion<A: Clone + Ord + Display>(a: &Formula<A>, b: &Formula<A>) -> Inclusion<A> {
    let atoms = formula::alphabet(&[a, b]);
    match difference(a, b, &atoms) {
        Some(w) => Inclusion::NotIncluded(w),
        None => Inclusion::Included,
    }
}

/// A lasso word satisfying `f`, or `None` when `f` is unsatisfiable.
pub fn satisfying_word<A: Clone + Ord + Display>(f: &Formula<A>) -> Option<Word<A>> {
    Tgba::new(f).accepted_lasso()
}

/// Prints a word Spot style: letters as conjunctions over `atoms` (every atom, negated
/// when false), separated by `; `, the cycle in `cycle{…}`.
pub fn format_word<A: Display + Ord>(word: &Word<A>, atoms: &[A]) -> String {
    struct L<'a, A>(&'a BTreeSet<A>, &'a [A]);
    impl<A: Display + Ord> Display for L<'_, A> {
        fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
            if self.1.is_empty() {
                return f.write_str("true");
            }
            for (i, a) in self.1.iter().enumerate() {
                if i > 0 {
                    f.write_str(" & ")?;
                }
                if self.0.contains(a) {
                    write!(f, "{a}")?;
                } else {
                    write!(f, "!{a}")?;
                }
            }
            Ok(())
        }
    }
    let pre: Vec<String> = word
        .prefix()
        .iter()
        .map(|l| L(l, atoms).to_string())
        .collect();
    let cyc: Vec<String> = word
        .cycle()
        .iter()
        .map(|l| L(l, atoms).to_string())
        .collect();
    let mut out = pre.join("; ");
    if !out.is_empty() {
        out.push_str("; ");
    }
    out.push_str("cycle{");
    out.push_str(&cyc.join("; "));
    out.push('}');
    out
}

/// The sorted atoms of both formulas (the alphabet a counterexample is printed over).
pub fn shared_atoms<A: Clone + Ord>(a: &Formula<A>, b: &Formula<A>) -> Vec<A> {
    formula::alphabet(&[a, b])
}
