//! Set-based resolution of a descriptor against the referent semantic map (seed §A4,
//! eq. A.2–A.3, refined as `docs/semantics.md` §3 says):
//!
//! `S(x::c(a)) = { i ∈ L(x) | ∃ j ∈ S(a), j ≠ i : c(i, j) }`, where `L(x)` are the
//! instances whose label matches `x`; a chain `x::c1(a)::c2(b)` requires every
//! constraint, `isbetween` quantifies over pairs of distinct instances, and arguments
//! recurse. An instance is never compared with itself ("the chair next to the chair" is
//! another chair). The refinements, tried in tiers until a candidate passes: the
//! arguments' best-ranked answers, then every argument instance that passed; then, for
//! a singular name, both again in the tolerance band (graded relations, off with
//! [`Grounder::with_graded`]). Of the candidates that pass, the best label rank is kept.
//! Every distinct sub-descriptor is resolved once per call (memoised), and every distinct
//! label is matched once per name.

use std::collections::{BTreeMap, HashMap};
use std::rc::Rc;

use limp_ltl::{Constraint, Referent};

use crate::comparators::{self, Measurement, Placed};
use crate::config::ComparatorConfig;
use crate::error::Error;
use crate::explain::{
    Candidate, ConstraintNode, Evaluation, Explanation, Node, Rejection, Verdict,
};
use crate::frame::Frame;
use crate::label::{ClosestLabel, LabelMatch, LabelMatcher, Phrase};
use crate::map::{Instance, SemanticMap};

/// How many closest labels errors list.
pub const CLOSEST_LABELS: usize = 5;

/// The outcome of resolving one descriptor.
#[derive(Debug, Clone, PartialEq)]
pub struct Resolution {
    /// The descriptor in canonical form.
    pub descriptor: String,
    /// Indices (into [`SemanticMap::instances`]) of the matching instances, in map order.
    pub indices: Vec<usize>,
    /// Ids of the matching instances, in map order.
    pub ids: Vec<String>,
    /// Why: every sub-descriptor's candidates and verdicts.
    pub explanation: Explanation,
}

impl Resolution {
    /// Whether no instance matched.
    pub fn is_empty(&self) -> bool {
        self.indices.is_empty()
    }

    /// The matching instances of `map` (the map this was resolved against).
    pub fn instances<'a>(
        &'a self,
        map: &'a SemanticMap,
    ) -> impl Iterator<Item = &'a Instance> + 'a {
        self.indices.iter().filter_map(|&i| map.instances.get(i))
    }
}

/// One distinct label of the map with the instances that carry it.
#[derive(Debug, Clone)]
struct LabelGroup {
    label: String,
    phrase: Phrase,
    instances: Vec<usize>,
}

/// Resolves descriptors against one semantic map, in one frame, with one comparator
/// configuration and one label matcher.
#[derive(Debug)]
pub struct Grounder<'m> {
    map: &'m SemanticMap,
    frame: Frame,
    config: ComparatorConfig,
    matcher: LabelMatcher,
    placed: Vec<Placed>,
    groups: Vec<LabelGroup>,
    graded: bool,
    pins: BTreeMap<String, String>,
}

impl<'m> Grounder<'m> {
    /// A grounder over `map`, reading directions in `frame`, with the default thresholds
    /// and the default label matcher.
    pub fn new(map: &'m SemanticMap, frame: Frame) -> Self {
        let placed = map
            .instances
            .iter()
            .map(|i| Placed {
                position: frame.from_map(&i.center),
                center: i.center,
                size: i.size,
            })
            .collect();
        let mut grounder = Self {
            map,
            frame,
            config: ComparatorConfig::default(),
            matcher: LabelMatcher::new(),
            placed,
            groups: Vec::new(),
            graded: true,
            pins: BTreeMap::new(),
        };
        grounder.group_labels();
        grounder
    }

    fn group_labels(&mut self) {
        let mut index: HashMap<&str, usize> = HashMap::new();
        let mut groups: Vec<LabelGroup> = Vec::new();
        for (i, instance) in self.map.instances.iter().enumerate() {
            let g = *index.entry(instance.label.as_str()).or_insert_with(|| {
                groups.push(LabelGroup {
                    label: instance.label.clone(),
                    phrase: self.matcher.phrase(&instance.label),
                    instances: Vec::new(),
                });
                groups.len() - 1
            });
            groups[g].instances.push(i);
        }
        self.groups = groups;
    }

    /// The same grounder with other thresholds.
    #[must_use]
    pub fn with_config(mut self, config: ComparatorConfig) -> Self {
        self.config = config;
        self
    }

    /// The same grounder with another label matcher.
    #[must_use]
    pub fn with_matcher(mut self, matcher: LabelMatcher) -> Self {
        self.matcher = matcher;
        self.group_labels();
        self
    }

    /// The same grounder with graded relations on (the default) or off (`--strict`): when
    /// no candidate of a singular referent passes its constraints, those that pass within
    /// the tolerance band ([`ComparatorConfig::tolerance_band`]) are accepted as the
    /// nearest match ([`Verdict::Nearest`]).
    #[must_use]
    pub fn with_graded(mut self, graded: bool) -> Self {
        self.graded = graded;
        self
    }

    /// The map resolved against.
    pub fn map(&self) -> &'m SemanticMap {
        self.map
    }

    /// The comparison frame.
    pub fn frame(&self) -> &Frame {
        &self.frame
    }

    /// The thresholds.
    pub fn config(&self) -> &ComparatorConfig {
        &self.config
    }

    /// The label matcher.
    pub fn matcher(&self) -> &LabelMatcher {
        &self.matcher
    }

    /// Instance `index` as the comparators see it (centre in the comparison frame).
    pub fn placed(&self, index: usize) -> Option<&Placed> {
        self.placed.get(index)
    }

    /// Applies one comparator to instances of the map, by index (`None` for an index out
    /// of range or the wrong number of arguments).
    pub fn evaluate(
        &self,
        comparator: limp_ltl::Comparator,
        subject: usize,
        args: &[usize],
    ) -> Option<Measurement> {
        self.evaluate_with(&self.config, comparator, subject, args)
    }

    /// [`Grounder::evaluate`] at other thresholds (the tolerance band of graded relations).
    pub fn evaluate_with(
        &self,
        config: &ComparatorConfig,
        comparator: limp_ltl::Comparator,
        subject: usize,
        args: &[usize],
    ) -> Option<Measurement> {
        let subject = self.placed.get(subject)?;
        let args: Option<Vec<&Placed>> = args.iter().map(|&a| self.placed.get(a)).collect();
        comparators::evaluate(comparator, config, subject, &args?)
    }

    /// Whether graded relations are on ([`Grounder::with_graded`]).
    pub fn is_graded(&self) -> bool {
        self.graded
    }

    /// The instances (index, why) whose label matches the noun phrase `name`, in map order.
    pub fn label_candidates(&self, name: &str) -> Vec<(usize, LabelMatch)> {
        let query = self.matcher.phrase(name);
        self.candidates_for(&query)
    }

    /// The rule matches (exact, head noun) when any label has one; otherwise the labels
    /// the similarity hook accepts (the lowest rank, `similar`).
    fn candidates_for(&self, query: &Phrase) -> Vec<(usize, LabelMatch)> {
        let mut out = Vec::new();
        if query.words.is_empty() {
            return out;
        }
        for group in &self.groups {
            if let Some(kind) = self.matcher.rule_match_phrases(query, &group.phrase) {
                out.extend(group.instances.iter().map(|&i| (i, kind)));
            }
        }
        if out.is_empty() {
            for group in &self.groups {
                if let Some(kind) = self.matcher.similar(query, &group.label) {
                    out.extend(group.instances.iter().map(|&i| (i, kind)));
                }
            }
        }
        out.sort_by_key(|(i, _)| *i);
        out
    }

    /// The scene's labels closest to `name`, best first (for error messages).
    pub fn closest_labels(&self, name: &str) -> Vec<ClosestLabel> {
        self.matcher.closest_labels(
            name,
            self.groups.iter().map(|g| g.label.as_str()),
            CLOSEST_LABELS,
        )
    }

    /// Resolves `referent` to every matching instance (possibly none), with the
    /// explanation.
    ///
    /// # Errors
    /// For a malformed descriptor: [`Error::Arity`] (a constraint with the wrong
    /// number of arguments) or [`Error::EmptyName`]; and [`Error::BadPin`] when the
    /// descriptor is pinned ([`Grounder::with_pins`]) to an instance it does not match.
    pub fn ground(&self, referent: &Referent) -> Result<Resolution, Error> {
        let mut session = Session {
            grounder: self,
            memo: HashMap::new(),
            names: HashMap::new(),
            nodes: Vec::new(),
            sets: Vec::new(),
        };
        let root = session.node(referent)?;
        let indices = self.pinned(referent, &session.sets[root].best)?;
        let ids = indices
            .iter()
            .map(|&i| self.map.instances[i].id.clone())
            .collect();
        Ok(Resolution {
            descriptor: referent.to_string(),
            indices,
            ids,
            explanation: Explanation {
                root,
                nodes: session.nodes,
            },
        })
    }

    /// Resolves `referent` to at least one instance.
    ///
    /// # Errors
    /// As [`Grounder::ground`], and when nothing matches: [`Error::UnknownLabel`] when a
    /// noun phrase matches no label in the scene, otherwise [`Error::NoMatch`] naming the
    /// innermost sub-descriptor the spatial constraints emptied (see
    /// [`Grounder::diagnose`]).
    pub fn resolve(&self, referent: &Referent) -> Result<Resolution, Error> {
        let resolution = self.ground(referent)?;
        match self.diagnose(&resolution) {
            Some(error) => Err(error),
            None => Ok(resolution),
        }
    }

    /// Why `resolution` (from this grounder) is empty, or `None` when it is not: the first
    /// sub-descriptor, innermost first, that resolved to no instance although all its
    /// arguments did.
    pub fn diagnose(&self, resolution: &Resolution) -> Option<Error> {
        if !resolution.is_empty() {
            return None;
        }
        let explanation = &resolution.explanation;
        let (index, node) = explanation
            .nodes
            .iter()
            .enumerate()
            .find(|(_, n)| n.matches.is_empty())?;
        let closest = self.closest_labels(&node.name);
        Some(if node.candidates.is_empty() {
            Error::UnknownLabel {
                name: node.name.clone(),
                descriptor: node.descriptor.clone(),
                closest,
            }
        } else {
            Error::NoMatch {
                descriptor: node.descriptor.clone(),
                node: index,
                closest,
                explanation: Box::new(explanation.clone()),
            }
        })
    }
}

/// Pins: a person's choice of one instance for a descriptor (the interactive dialog).
impl Grounder<'_> {
    /// The same grounder with `pins` (canonical descriptor → instance id): a descriptor
    /// whose canonical text is pinned resolves to that instance alone, when it is among
    /// the instances the descriptor resolves to. Only the descriptor itself is pinned,
    /// not the same text inside another descriptor's constraints.
    #[must_use]
    pub fn with_pins(mut self, pins: BTreeMap<String, String>) -> Self {
        self.pins = pins;
        self
    }

    /// The pins ([`Grounder::with_pins`]).
    pub fn pins(&self) -> &BTreeMap<String, String> {
        &self.pins
    }

    /// `indices` (the root resolution of `referent`) narrowed to its pinned instance.
    fn pinned(&self, referent: &Referent, indices: &[usize]) -> Result<Vec<usize>, Error> {
        let descriptor = referent.to_string();
        let Some(id) = self.pins.get(&descriptor) else {
            return Ok(indices.to_vec());
        };
        if indices.is_empty() {
            // Nothing to choose from: the diagnosis of the empty resolution says why.
            return Ok(Vec::new());
        }
        let id_of = |i: usize| self.map.instances.get(i).map(|x| x.id.as_str());
        match indices.iter().find(|&&i| id_of(i) == Some(id.as_str())) {
            Some(&i) => Ok(vec![i]),
            None => Err(Error::BadPin {
                descriptor,
                id: id.clone(),
                candidates: indices
                    .iter()
                    .filter_map(|&i| id_of(i).map(str::to_owned))
                    .collect(),
            }),
        }
    }
}

/// The state of one [`Grounder::ground`] call: the memo of sub-descriptors.
struct Session<'g, 'm, 'r> {
    grounder: &'g Grounder<'m>,
    memo: HashMap<&'r Referent, usize>,
    names: HashMap<&'r str, Rc<Labelled>>,
    nodes: Vec<Node>,
    sets: Vec<Sets>,
}

/// The instances a sub-descriptor resolved to (`best`: its best label rank) and every
/// candidate that passed its constraints whatever its rank (`wide`), by index.
#[derive(Default)]
struct Sets {
    best: Vec<usize>,
    wide: Vec<usize>,
}

/// A noun phrase and the instances whose label matches it.
type Labelled = (Phrase, Vec<(usize, LabelMatch)>);

/// A passing (`Ok`) or nearest failing (`Err`) argument tuple, by instance index.
type Check = Result<(Vec<usize>, Measurement), Option<(Vec<usize>, Measurement)>>;

impl<'r> Session<'_, '_, 'r> {
    fn node(&mut self, referent: &'r Referent) -> Result<usize, Error> {
        if let Some(&index) = self.memo.get(referent) {
            return Ok(index);
        }
        for constraint in &referent.constraints {
            let expected = constraint.comparator.arity();
            if constraint.args.len() != expected {
                return Err(Error::Arity {
                    descriptor: referent.to_string(),
                    comparator: constraint.comparator.name(),
                    expected,
                    found: constraint.args.len(),
                });
            }
        }
        let mut constraint_nodes = Vec::with_capacity(referent.constraints.len());
        for constraint in &referent.constraints {
            let args = constraint
                .args
                .iter()
                .map(|a| self.node(a))
                .collect::<Result<Vec<_>, _>>()?;
            constraint_nodes.push(ConstraintNode {
                comparator: constraint.comparator,
                args,
            });
        }
        let labelled = self.labelled(&referent.name);
        if labelled.0.words.is_empty() {
            return Err(Error::EmptyName {
                descriptor: referent.to_string(),
            });
        }
        let g = self.grounder;
        let verdicts_at = |config: &ComparatorConfig, wide: bool| -> Vec<Verdict> {
            labelled
                .1
                .iter()
                .map(|&(x, _)| {
                    self.verdict(x, &referent.constraints, &constraint_nodes, config, wide)
                })
                .collect()
        };
        // Arguments at their best label rank first, then every rank that passed
        // ("the computer on the table" may mean the "white table").
        let widens = constraint_nodes
            .iter()
            .flat_map(|c| &c.args)
            .any(|&a| self.sets[a].wide.len() > self.sets[a].best.len());
        let arg_tiers: &[bool] = if widens { &[false, true] } else { &[false] };
        let strict = arg_tiers.iter().map(|&wide| verdicts_at(&g.config, wide));
        let mut verdicts = Vec::new();
        for tier in strict {
            let found = tier.iter().any(Verdict::is_accepted);
            verdicts = tier;
            if found {
                break;
            }
        }
        // A node none of whose comparators the band widens would be checked again at the
        // same thresholds.
        let banded = referent
            .constraints
            .iter()
            .any(|c| ComparatorConfig::band_widens(c.comparator));
        let graded = g.graded
            && banded
            && !crate::label::is_plural(&referent.name)
            && !verdicts.iter().any(Verdict::is_accepted);
        if graded {
            let band = g.config.tolerance_band();
            for &wide in arg_tiers {
                let tier = verdicts_at(&band, wide);
                if !tier.iter().any(Verdict::is_accepted) {
                    continue;
                }
                for (verdict, nearest) in verdicts.iter_mut().zip(tier) {
                    if let Verdict::Accepted { witnesses } = nearest {
                        *verdict = Verdict::Nearest { witnesses };
                    }
                }
                break;
            }
        }
        outrank(&labelled.1, &mut verdicts);
        let mut candidates = Vec::with_capacity(labelled.1.len());
        let mut set = Sets::default();
        for (&(x, label_match), verdict) in labelled.1.iter().zip(verdicts) {
            if verdict.is_accepted() {
                set.best.push(x);
            }
            if verdict.passes() {
                set.wide.push(x);
            }
            let instance = &g.map.instances[x];
            candidates.push(Candidate {
                id: instance.id.clone(),
                label: instance.label.clone(),
                label_match,
                rank: label_match.rank(),
                verdict,
            });
        }
        let node = Node {
            descriptor: referent.to_string(),
            name: referent.name.clone(),
            phrase: labelled.0.to_string(),
            constraints: constraint_nodes,
            matches: set
                .best
                .iter()
                .map(|&i| g.map.instances[i].id.clone())
                .collect(),
            candidates,
        };
        self.nodes.push(node);
        self.sets.push(set);
        let index = self.nodes.len() - 1;
        self.memo.insert(referent, index);
        Ok(index)
    }

    fn labelled(&mut self, name: &'r str) -> Rc<Labelled> {
        let g = self.grounder;
        self.names
            .entry(name)
            .or_insert_with(|| {
                let phrase = g.matcher.phrase(name);
                let candidates = g.candidates_for(&phrase);
                Rc::new((phrase, candidates))
            })
            .clone()
    }

    fn verdict(
        &self,
        x: usize,
        constraints: &[Constraint],
        nodes: &[ConstraintNode],
        config: &ComparatorConfig,
        wide: bool,
    ) -> Verdict {
        let g = self.grounder;
        let ids = |args: Vec<usize>| -> Vec<String> {
            args.into_iter()
                .map(|i| g.map.instances[i].id.clone())
                .collect()
        };
        let mut witnesses = Vec::with_capacity(constraints.len());
        for (k, (constraint, node)) in constraints.iter().zip(nodes).enumerate() {
            let comparator = constraint.comparator;
            match self.check(x, node, config, wide) {
                Ok((args, measurement)) => {
                    witnesses.push(Evaluation {
                        comparator,
                        args: ids(args),
                        measurement,
                    });
                }
                Err(nearest) => {
                    let reason = match nearest {
                        Some((args, measurement)) => Rejection::Comparator {
                            nearest: Evaluation {
                                comparator,
                                args: ids(args),
                                measurement,
                            },
                        },
                        None => Rejection::NoArguments { comparator },
                    };
                    return Verdict::Rejected {
                        constraint: k,
                        reason,
                    };
                }
            }
        }
        Verdict::Accepted { witnesses }
    }

    /// Existential check of one constraint for candidate `x` (eq. A.3), over the
    /// arguments' best-rank instances or (`wide`) every instance that passed.
    fn check(
        &self,
        x: usize,
        node: &ConstraintNode,
        config: &ComparatorConfig,
        wide: bool,
    ) -> Check {
        let g = self.grounder;
        let set = |a: usize| {
            let sets = &self.sets[a];
            if wide { &sets.wide } else { &sets.best }
        };
        let subject = &g.placed[x];
        let mut nearest: Option<(Vec<usize>, Measurement)> = None;
        let mut consider = |args: &[usize], m: Measurement| -> bool {
            if m.holds {
                return true;
            }
            let better = nearest
                .as_ref()
                .is_none_or(|(_, best)| m.shortfall() < best.shortfall());
            if better {
                nearest = Some((args.to_vec(), m));
            }
            false
        };
        let comparator = node.comparator;
        match node.args.as_slice() {
            [a] => {
                for &y in set(*a) {
                    if y == x {
                        continue;
                    }
                    let m = comparators::evaluate(comparator, config, subject, &[&g.placed[y]]);
                    if let Some(m) = m
                        && consider(&[y], m)
                    {
                        return Ok((vec![y], m));
                    }
                }
            }
            [a, b] => {
                for &y in set(*a) {
                    if y == x {
                        continue;
                    }
                    for &z in set(*b) {
                        if z == x || z == y {
                            continue;
                        }
                        let args = [&g.placed[y], &g.placed[z]];
                        if let Some(m) = comparators::evaluate(comparator, config, subject, &args)
                            && consider(&[y, z], m)
                        {
                            return Ok((vec![y, z], m));
                        }
                    }
                }
            }
            _ => {}
        }
        Err(nearest)
    }
}

/// Keeps the accepted candidates of the best label rank; the others become
/// [`Verdict::Outranked`].
fn outrank(labelled: &[(usize, LabelMatch)], verdicts: &mut [Verdict]) {
    let Some(best) = labelled
        .iter()
        .zip(verdicts.iter())
        .filter(|(_, v)| v.is_accepted())
        .map(|((_, m), _)| *m)
        .min_by_key(LabelMatch::rank)
    else {
        return;
    };
    for ((_, label_match), verdict) in labelled.iter().zip(verdicts.iter_mut()) {
        if label_match.rank() > best.rank()
            && let Verdict::Accepted { witnesses } | Verdict::Nearest { witnesses } = verdict
        {
            *verdict = Verdict::Outranked {
                witnesses: std::mem::take(witnesses),
                by: best,
            };
        }
    }
}
