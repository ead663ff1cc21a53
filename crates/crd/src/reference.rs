//! A direct, unmemoised reading of the resolution rule (`docs/semantics.md`): "instance
//! `i` satisfies `x::c(a)` iff its label matches `x` and some other instance `j` of the
//! resolution of `a` satisfies `c(i, j)`" (eq. A.3; the similarity hook only where no label
//! matches by the rules), then the two refinements: a singular
//! referent that no candidate satisfies takes those that satisfy it within the tolerance
//! band (graded relations), and only the candidates of the best label rank are kept.
//! Every argument is resolved again for every candidate, so this is exponential in the
//! nesting depth; it exists as the oracle for property tests and as the baseline of the
//! resolution benchmark.

use limp_ltl::Referent;

use crate::config::ComparatorConfig;
use crate::label::is_plural;
use crate::resolve::Grounder;

/// Whether instance `x` satisfies every constraint of `referent` at the thresholds
/// `config`, over its arguments' best-rank resolutions or (`wide`) every instance of
/// theirs that passed.
fn satisfies_at(
    grounder: &Grounder<'_>,
    config: &ComparatorConfig,
    wide: bool,
    x: usize,
    referent: &Referent,
) -> bool {
    let args = |a: &Referent| {
        let (best, passing) = resolve_both(grounder, a);
        if wide { passing } else { best }
    };
    let holds = |comparator, args: &[usize]| {
        grounder
            .evaluate_with(config, comparator, x, args)
            .is_some_and(|m| m.holds)
    };
    referent
        .constraints
        .iter()
        .all(|constraint| match constraint.args.as_slice() {
            [a] => args(a)
                .into_iter()
                .any(|y| y != x && holds(constraint.comparator, &[y])),
            [a, b] => {
                let (ys, zs) = (args(a), args(b));
                ys.iter().any(|&y| {
                    y != x
                        && zs
                            .iter()
                            .any(|&z| z != x && z != y && holds(constraint.comparator, &[y, z]))
                })
            }
            _ => false,
        })
}

/// The instances `referent` resolves to (its best label rank) and every candidate that
/// passed whatever its rank, both in map order.
fn resolve_both(grounder: &Grounder<'_>, referent: &Referent) -> (Vec<usize>, Vec<usize>) {
    // The similarity hook counts only when no label of the map matches by the rules.
    let matcher = grounder.matcher();
    let query = matcher.phrase(&referent.name);
    let instances = &grounder.map().instances;
    let by_rule = |label: &str| matcher.rule_match_phrases(&query, &matcher.phrase(label));
    let any_rule = instances.iter().any(|i| by_rule(&i.label).is_some());
    let labelled: Vec<(usize, u8)> = instances
        .iter()
        .enumerate()
        .filter_map(|(x, i)| {
            let kind = if any_rule {
                by_rule(&i.label)
            } else {
                matcher.similar(&query, &i.label)
            };
            Some((x, kind?.rank()))
        })
        .collect();
    let passing = |config: &ComparatorConfig, wide: bool| -> Vec<(usize, u8)> {
        labelled
            .iter()
            .copied()
            .filter(|&(x, _)| satisfies_at(grounder, config, wide, x, referent))
            .collect()
    };
    let mut tiers = vec![(*grounder.config(), false), (*grounder.config(), true)];
    if grounder.is_graded() && !referent.constraints.is_empty() && !is_plural(&referent.name) {
        let band = grounder.config().tolerance_band();
        tiers.extend([(band, false), (band, true)]);
    }
    let accepted = tiers
        .iter()
        .map(|(config, wide)| passing(config, *wide))
        .find(|tier| !tier.is_empty())
        .unwrap_or_default();
    let best = accepted.iter().map(|&(_, rank)| rank).min();
    let top = accepted
        .iter()
        .filter(|&&(_, rank)| Some(rank) == best)
        .map(|&(x, _)| x)
        .collect();
    (top, accepted.into_iter().map(|(x, _)| x).collect())
}

/// Indices of every instance `referent` resolves to, in map order.
pub fn resolve(grounder: &Grounder<'_>, referent: &Referent) -> Vec<usize> {
    resolve_both(grounder, referent).0
}
