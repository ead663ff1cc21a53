//! Subgoals in the form of the seed's verification dialog (Listing 4): each transition
//! of the task automaton as a logical expression over letter aliases (`A&!B`) plus its
//! English reading (`limp_ltl::guard_english`).
//!
//! Atoms get the aliases `A B C D E H I J K L N O P Q S T V Y Z`, then `A2 B2 …`, in
//! order of first appearance in the input formula (left to right), as in Listing 4 where
//! `F(A & F(B & F(C & F D)))` names its atoms in reading order. The letters that are LTL
//! operators (`F G M R U W X`) are skipped, so that a formula over aliases reads one way
//! (`F A` never reads as `FF`).

use crate::guard::Guard;
use crate::task::{StateId, TaskAutomaton};
use limp_ltl::{BinaryOp, Describe, Formula, UnaryOp};

/// One subgoal: a transition of the task automaton, ready for the dialog.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Subgoal {
    /// The state the subgoal starts in.
    pub from: StateId,
    /// The state it reaches.
    pub to: StateId,
    /// The transition guard over aliases, Listing 4 style (`A&!B`).
    pub expression: String,
    /// The English reading of the guard.
    pub english: String,
    /// What must stay true while working towards it (the self-loop guard of `from`),
    /// over aliases.
    pub constraint: String,
}

/// The alias letters: the alphabet without the LTL operator letters.
const LETTERS: &[char] = &[
    'A', 'B', 'C', 'D', 'E', 'H', 'I', 'J', 'K', 'L', 'N', 'O', 'P', 'Q', 'S', 'T', 'V', 'Y', 'Z',
];

/// The alias of the `n`-th atom: `A`…`Z` without the operator letters, then `A2`, `B2`, …
/// (see the module docs).
pub fn alias(n: usize) -> String {
    let letter = LETTERS[n % LETTERS.len()];
    match n / LETTERS.len() {
        0 => letter.to_string(),
        round => format!("{letter}{}", round + 1),
    }
}

/// The guard as a formula over the atoms (a disjunction of conjunctions of literals).
pub fn guard_formula<A: Clone>(guard: &Guard, atoms: &[A]) -> Formula<A> {
    guard_formula_by(guard, atoms, |_, _| ())
}

/// [`guard_formula`] with each cube's literals in the order of `key(atom, positive)`
/// (stable: equal keys keep the atoms' index order).
pub fn guard_formula_by<A: Clone, K: Ord>(
    guard: &Guard,
    atoms: &[A],
    key: impl Fn(usize, bool) -> K,
) -> Formula<A> {
    if guard.is_false() {
        return Formula::Bool(false);
    }
    let mut disjuncts = guard.cubes().iter().map(|c| {
        let mut literals = c.literals();
        literals.sort_by_key(|&(i, pos)| key(i, pos));
        let mut lits = literals.into_iter().map(|(i, pos)| {
            let a = Formula::Atom(atoms[i].clone());
            if pos {
                a
            } else {
                Formula::Unary(UnaryOp::Not, Box::new(a))
            }
        });
        let first = lits.next().unwrap_or(Formula::Bool(true));
        lits.fold(first, |acc, l| {
            Formula::Binary(BinaryOp::And, Box::new(acc), Box::new(l))
        })
    });
    let first = disjuncts.next().unwrap_or(Formula::Bool(false));
    disjuncts.fold(first, |acc, d| {
        Formula::Binary(BinaryOp::Or, Box::new(acc), Box::new(d))
    })
}

impl<A: Clone> TaskAutomaton<A> {
    /// The alias of each atom index (see the module docs).
    pub fn aliases(&self) -> Vec<String> {
        let mut out = vec![String::new(); self.atoms().len()];
        for (rank, &i) in self.appearance().iter().enumerate() {
            out[i] = alias(rank);
        }
        out
    }

    /// A guard over aliases, Listing 4 style (`A&!B | C`), literals in alias order.
    pub fn alias_text(&self, guard: &Guard) -> String {
        if guard.is_true() || guard.is_false() {
            return guard.to_string();
        }
        let aliases = self.aliases();
        let mut rank = vec![0; self.atoms().len()];
        for (r, &i) in self.appearance().iter().enumerate() {
            rank[i] = r;
        }
        let cubes: Vec<String> = guard
            .cubes()
            .iter()
            .map(|c| {
                let mut lits = c.literals();
                lits.sort_by_key(|&(i, _)| rank[i]);
                let parts: Vec<String> = lits
                    .into_iter()
                    .map(|(i, pos)| format!("{}{}", if pos { "" } else { "!" }, aliases[i]))
                    .collect();
                parts.join("&")
            })
            .collect();
        cubes.join(" | ")
    }

    /// The subgoal of the transition `from -> to`.
    pub fn subgoal(&self, from: StateId, to: StateId) -> Subgoal
    where
        A: Describe,
    {
        let guard = self.guard(from, to);
        Subgoal {
            from,
            to,
            expression: self.alias_text(&guard),
            english: limp_ltl::guard_english(&guard_formula(&guard, self.atoms())),
            constraint: self.alias_text(&self.self_loop_guard(from)),
        }
    }

    /// The subgoals along a path of states.
    pub fn subgoals(&self, states: &[StateId]) -> Vec<Subgoal>
    where
        A: Describe,
    {
        states
            .windows(2)
            .map(|w| self.subgoal(w[0], w[1]))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn aliases_skip_the_operator_letters_and_then_count_rounds() {
        let names: Vec<String> = (0..40).map(alias).collect();
        assert_eq!(names[..6], ["A", "B", "C", "D", "E", "H"]);
        assert_eq!(names[18], "Z");
        assert_eq!(names[19..21], ["A2", "B2"]);
        assert_eq!(names[38..40], ["A3", "B3"]);
        let operators = ["F", "G", "M", "R", "U", "W", "X"];
        assert!(
            names
                .iter()
                .all(|n| !operators.iter().any(|o| n.starts_with(o)))
        );
        let distinct: std::collections::HashSet<&String> = names.iter().collect();
        assert_eq!(distinct.len(), names.len());
    }
}
