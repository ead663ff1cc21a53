//! A direct, unmemoised reading of eq. A.3 — "instance `i` satisfies `x::c(a)` iff its
//! label matches `x` and some other instance `j` satisfies `a` with `c(i, j)`" — evaluated
//! recursively per instance. Exponential in the nesting depth; it exists as the oracle
//! for property tests and as the baseline of the resolution benchmark.

use limp_ltl::Referent;

use crate::resolve::Grounder;

/// Whether instance `x` satisfies `referent` (no explanation, no memo).
pub fn satisfies(grounder: &Grounder<'_>, x: usize, referent: &Referent) -> bool {
    let Some(instance) = grounder.map().instances.get(x) else {
        return false;
    };
    // The similarity hook counts only when no label of the map matches by the rules.
    let matcher = grounder.matcher();
    let query = matcher.phrase(&referent.name);
    let by_rule = |label: &str| {
        matcher
            .rule_match_phrases(&query, &matcher.phrase(label))
            .is_some()
    };
    let label_matches = if grounder.map().instances.iter().any(|i| by_rule(&i.label)) {
        by_rule(&instance.label)
    } else {
        matcher.similar(&query, &instance.label).is_some()
    };
    if !label_matches {
        return false;
    }
    let n = grounder.map().len();
    referent
        .constraints
        .iter()
        .all(|constraint| match constraint.args.as_slice() {
            [a] => (0..n).any(|y| {
                y != x
                    && satisfies(grounder, y, a)
                    && grounder
                        .evaluate(constraint.comparator, x, &[y])
                        .is_some_and(|m| m.holds)
            }),
            [a, b] => (0..n).any(|y| {
                y != x
                    && satisfies(grounder, y, a)
                    && (0..n).any(|z| {
                        z != x
                            && z != y
                            && satisfies(grounder, z, b)
                            && grounder
                                .evaluate(constraint.comparator, x, &[y, z])
                                .is_some_and(|m| m.holds)
                    })
            }),
            _ => false,
        })
}

/// Indices of every instance that satisfies `referent`, in map order.
pub fn resolve(grounder: &Grounder<'_>, referent: &Referent) -> Vec<usize> {
    (0..grounder.map().len())
        .filter(|&x| satisfies(grounder, x, referent))
        .collect()
}
