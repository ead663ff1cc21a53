//! Transition-based generalised Büchi automata (TGBA) for any LTL formula, their
//! degeneralisation into state-based Büchi automata, and the emptiness check.
//!
//! # Construction (Couvreur 1999, as in Spot's `ltl2tgba_fm`, then Spot's post-processing)
//!
//! 1. Pre-simplification into hash-consed NNF (module `formula`), with the pure
//!    eventuality/universality rules; for [`Tgba::new`], language containment at the
//!    top-level `&`/`|` (an operand implied by, or implying, the others is dropped when
//!    the tableau of the counterexample formula is empty).
//! 2. The symbolic tableau of module `expand`, with one *promise* variable `P[f]` per
//!    eventuality `f` (`F`, `U`, `M`): states are conjunctions of obligations, and a
//!    transition that does not promise `P[f]` belongs to acceptance set `f` (the
//!    eventuality was fulfilled or is not pending). The transitions of a state are the
//!    prime implicants of its expansion `T` (letters, minimal promises, weakest
//!    successor); a disjunctive successor gives one nondeterministic edge per prime.
//!    Cheap syntactic implication between obligations drops implied obligations from
//!    successors and the letters of dominated transitions (`Gp & (GFp | FGq)` → `Gp`).
//! 3. Transitions to the same successor with the same acceptance marks are merged
//!    (guards are BDDs, printed as irredundant sums of products); a transition whose
//!    letters are covered by one to the same successor with strictly more marks is
//!    dropped (it is dominated). States with equal expansions are one state, and
//!    bisimilar states are merged.
//! 4. Post-processing (module `reduce`, [`Tgba::new`] only): useless-SCC removal (with
//!    the marks outside accepting SCCs), a
//!    self-loop on every letter a transient `G a | …` state can wait on (see
//!    `waiting_guard`), direct-simulation reduction (quotient and "little brothers"), and WDBA
//!    minimisation when the result is smaller and the formula is an obligation
//!    (trusted for syntactic obligations, otherwise checked by two product emptiness
//!    checks against the negation's tableau); the WDBA has one acceptance set named
//!    `WDBA`.
//! 5. Suspension (Babiak, Badie, Duret-Lutz, Křetínský & Strejček 2013), also
//!    [`Tgba::new`] only: a conjunction with *suspendable* conjuncts (insensitive to
//!    finite prefixes: `G F p`, `F G p | G F q`) is translated part by part, each
//!    suspendable automaton joining the product only once the rest has reached an
//!    accepting SCC; a disjunction `ψ | s` with a complete automaton for `s` runs `s`
//!    only in `ψ`'s initial SCC. Each product is reduced as in step 4, and a small
//!    result is compared with the reduced tableau of the whole formula (the smaller
//!    wins), which sees implications across the parts. Acceptance sets that the same
//!    edges of the result carry are merged.
//! 6. Useless-SCC removal: states that cannot reach an accepting strongly connected
//!    component are removed, and marks outside accepting SCCs are cleared.
//!
//! A run is accepting iff it takes transitions of every acceptance set infinitely often.

use crate::bdd::{FALSE, Lit, Ref};
use crate::expand::Expander;
use crate::formula::{self, Fid, Node, Store};
use crate::guard::{Guard, Letter};
use crate::reduce;
use limp_ltl::Formula;
use limp_ltl::semantics::Lasso;
use rustc_hash::FxHashMap;
use std::collections::{BTreeSet, VecDeque};
use std::fmt::Display;

/// One transition of a [`Tgba`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Edge {
    /// The state reached.
    pub target: usize,
    /// The letters that take it.
    pub guard: Guard,
    /// The acceptance sets it belongs to, ascending.
    pub marks: Vec<usize>,
}

/// One state of a [`Tgba`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TgbaState {
    /// The pending obligations, in Spot syntax.
    pub label: String,
    /// Outgoing transitions.
    pub edges: Vec<Edge>,
}

/// A transition-based generalised Büchi automaton (or, after
/// [`Tgba::degeneralize`], a state-based Büchi automaton whose accepting states have all
/// their outgoing edges in set 0).
#[derive(Debug, Clone)]
pub struct Tgba<A> {
    atoms: Vec<A>,
    formula: String,
    /// One name per acceptance set (the eventuality it tracks).
    acceptance: Vec<String>,
    states: Vec<TgbaState>,
    state_based: bool,
}

impl<A: Clone + Ord + Display> Tgba<A> {
    /// Translates `f` into a TGBA accepting exactly the words that satisfy `f`.
    pub fn new(f: &Formula<A>) -> Self {
        let atoms = formula::alphabet(&[f]);
        let mut store = Store::new();
        let root = formula::intern(&mut store, f, false, &atoms);
        Self::build(atoms, store, root, true)
    }

    /// The tableau of `f` without the post-processing (direct simulation, WDBA
    /// minimisation): what [`Tgba::new`] starts from, for comparisons and emptiness
    /// checks.
    pub fn tableau(f: &Formula<A>) -> Self {
        let atoms = formula::alphabet(&[f]);
        let mut store = Store::new();
        let root = formula::intern(&mut store, f, false, &atoms);
        Self::build(atoms, store, root, false)
    }

    /// Translates `root`; `reduce` runs the post-processing of module `reduce`
    /// (simulation, WDBA minimisation, suspension of conjuncts), which an emptiness
    /// check does not need.
    pub(crate) fn build(atoms: Vec<A>, mut store: Store, root: Fid, reduce: bool) -> Self {
        let n_atoms = u32::try_from(atoms.len()).expect("invariant: fewer than 2^32 atoms");
        let root = if reduce {
            drop_contained(&mut store, root, n_atoms)
        } else {
            root
        };
        let name = |i: u32| atoms[i as usize].to_string();
        let text = store.to_text(root, &name);
        let k = crate::expand::eventuality_count(&store, root);
        // The negation shares the expander (and so the BDD manager) for the WDBA check.
        let neg = reduce.then(|| store.negation(root));
        let roots: Vec<Fid> = std::iter::once(root).chain(neg).collect();
        let mut exp = Expander::new(store, &roots, n_atoms, true);
        let names: Vec<String> = exp.promises[..k]
            .iter()
            .map(|&p| exp.store.to_text(p, &name))
            .collect();
        let k_total = exp.promise_count();
        let (acceptance, states) = if reduce && k_total < 64 {
            let sets = Sets {
                k,
                names: &names,
                atom: &name,
            };
            let mut whole = piece(&mut exp, root, neg, true, &sets);
            let groups = whole.aut.merge_equal_marks();
            let names = groups
                .iter()
                .map(|g| {
                    g.iter()
                        .map(|&m| whole.names[m].as_str())
                        .collect::<Vec<_>>()
                        .join(" & ")
                })
                .collect();
            whole.names = names;
            let states = (0..whole.aut.len())
                .map(|q| TgbaState {
                    label: whole.labels[q].clone(),
                    edges: whole.aut.edges[q]
                        .iter()
                        .map(|e| Edge {
                            target: e.t,
                            guard: Guard::from_bdd(&mut exp.bdd, e.g),
                            marks: (0..whole.aut.k).filter(|&m| e.m >> m & 1 == 1).collect(),
                        })
                        .collect(),
                })
                .collect();
            (whole.names, states)
        } else {
            let (residuals, raw_edges) = tableau(&mut exp, root, k);
            let (reps, raw_edges) = bisimulation_quotient(&mut exp.bdd, &raw_edges);
            let states = reps
                .iter()
                .zip(&raw_edges)
                .map(|(&r, edges)| {
                    let rf = exp.state_formula(residuals[r]);
                    TgbaState {
                        label: exp.store.to_text(rf, &name),
                        edges: edges
                            .iter()
                            .map(|(g, marks, t)| Edge {
                                target: *t,
                                guard: Guard::from_bdd(&mut exp.bdd, *g),
                                marks: marks.clone(),
                            })
                            .collect(),
                    }
                })
                .collect();
            (names, states)
        };
        let mut tgba = Self {
            atoms,
            formula: text,
            acceptance,
            states,
            state_based: false,
        };
        tgba.remove_useless();
        tgba
    }
}

/// Language-containment simplification of the top-level `&` or `|` of `f` (Spot's
/// `containment_checks`, at the top only: deeper ones saved no state on the pattern
/// formulas and cost time): a conjunct implied by the others, or a disjunct implying
/// the others, is dropped when the tableau of the counterexample formula
/// (`others & !c`, `c & !others`) is empty. Only for two to four operands, and each
/// tableau is given up above 64 states (the operand is then kept).
fn drop_contained(store: &mut Store, f: Fid, n_atoms: u32) -> Fid {
    let (is_and, operands) = match store.node(f) {
        Node::And(cs) => (true, cs.to_vec()),
        Node::Or(cs) => (false, cs.to_vec()),
        _ => return f,
    };
    if operands.len() > 4 || store.is_propositional(f) {
        return f;
    }
    let mut kept = operands.clone();
    let mut i = 0;
    while i < kept.len() && kept.len() > 1 {
        let c = kept[i];
        let others: Vec<Fid> = kept
            .iter()
            .enumerate()
            .filter(|&(j, _)| j != i)
            .map(|(_, &x)| x)
            .collect();
        let witness = if is_and {
            let rest = store.and(others);
            let not_c = store.negation(c);
            store.and2(rest, not_c)
        } else {
            let rest = store.or(others);
            let not_rest = store.negation(rest);
            store.and2(c, not_rest)
        };
        if unsatisfiable(store, witness, n_atoms, 64) {
            kept.remove(i);
        } else {
            i += 1;
        }
    }
    match (kept.len() == operands.len(), is_and) {
        (true, _) => f,
        (false, true) => store.and(kept),
        (false, false) => store.or(kept),
    }
}

/// Whether `f` is unsatisfiable: its pruned tableau has no accepting run. `false`
/// (unknown) when the tableau has more than `cap` states.
fn unsatisfiable(store: &Store, f: Fid, n_atoms: u32, cap: usize) -> bool {
    if f == Store::FALSE {
        return true;
    }
    let k = crate::expand::eventuality_count(store, f);
    if k >= 64 {
        return false;
    }
    let mut exp = Expander::new(store.clone(), &[f], n_atoms, true);
    let Some((_, edges)) = capped_tableau(&mut exp, f, k, cap) else {
        return false;
    };
    let mut aut = to_aut(&edges, k);
    aut.prune();
    // After pruning, the initial state keeps an edge iff it reaches an accepting SCC.
    aut.edges[0].is_empty()
}

/// What the pieces of one formula's automaton share: the acceptance sets are its first
/// `k` eventualities, named `names`; `atom` names the atoms in state labels.
struct Sets<'a> {
    k: usize,
    names: &'a [String],
    atom: &'a dyn Fn(u32) -> String,
}

/// A reduced automaton with a label per state and a name per acceptance set.
struct Piece {
    /// `origin` of each state is just itself.
    aut: reduce::Aut,
    labels: Vec<String>,
    names: Vec<String>,
}

/// The post-processed tableau of `f` (module docs, steps 2–4), marks over the
/// acceptance sets of `sets`. `neg`, the negation of `f`, lets a WDBA of a
/// formula that is not a syntactic obligation be checked by products; without it only
/// syntactic obligations get one.
fn reduced_tableau(exp: &mut Expander, f: Fid, neg: Option<Fid>, sets: &Sets) -> Piece {
    capped_reduced_tableau(exp, f, neg, usize::MAX, sets).expect("invariant: no cap")
}

/// [`reduced_tableau`], or `None` when the tableau has more than `cap` states.
fn capped_reduced_tableau(
    exp: &mut Expander,
    f: Fid,
    neg: Option<Fid>,
    cap: usize,
    sets: &Sets,
) -> Option<Piece> {
    let k = sets.k;
    let (residuals, raw_edges) = capped_tableau(exp, f, k, cap)?;
    let (reps, raw_edges) = bisimulation_quotient(&mut exp.bdd, &raw_edges);
    let residuals: Vec<Ref> = reps.iter().map(|&q| residuals[q]).collect();
    let mut acceptance = sets.names.to_vec();
    let mut aut = to_aut(&raw_edges, k);
    aut.prune();
    let all_marks = if k == 0 { 0 } else { u64::MAX >> (64 - k) };
    let comp = reduce::tarjan(
        &aut.edges
            .iter()
            .map(|es| es.iter().map(|e| e.t).collect())
            .collect::<Vec<Vec<usize>>>(),
    );
    for q in 0..aut.len() {
        let on_cycle = aut.edges[q].iter().any(|e| e.t == q)
            || (0..aut.len()).any(|r| r != q && comp[r] == comp[q]);
        if on_cycle {
            continue;
        }
        let rf = exp.state_formula(residuals[aut.origin[q][0]]);
        if let Some(g) = waiting_guard(exp, rf) {
            aut.edges[q].push(reduce::AEdge {
                g,
                m: all_marks,
                t: q,
            });
        }
    }
    let mut aut = simulated(exp, &aut);
    if let Some(w) = smaller_wdba(exp, &aut, exp.store.is_obligation(f), neg) {
        aut = w;
        acceptance = vec!["WDBA".to_string()];
    }
    let mut texts: FxHashMap<usize, String> = FxHashMap::default();
    let labels = (0..aut.len())
        .map(|q| {
            let parts: Vec<String> = aut.origin[q]
                .iter()
                .map(|&o| {
                    texts
                        .entry(o)
                        .or_insert_with(|| {
                            let rf = exp.state_formula(residuals[o]);
                            exp.store.to_text(rf, sets.atom)
                        })
                        .clone()
                })
                .collect();
            disjunction(&parts)
        })
        .collect();
    aut.origin = (0..aut.len()).map(|q| vec![q]).collect();
    Some(Piece {
        aut,
        labels,
        names: acceptance,
    })
}

/// For a state formula `G a | d1 | … | dn` (`a` propositional), the letters on which a
/// state of no cycle can loop to itself with every mark: `a` and what keeps each
/// disjunct's language after a prefix of such letters (`x` for `x U y` and `x W y`,
/// `b` for `G b`, every letter for a purely eventual disjunct). Staying forever reads
/// a word of `G a`; leaving after `n` loops reads such a prefix before a word of the
/// state's language, which stays in it. The disjuncts' waiting states then become
/// simulated by the state (`G !p | (!q U p)`: two states, not three). `None` when the
/// formula has no such form or the guard is empty.
fn waiting_guard(exp: &mut Expander, f: Fid) -> Option<Ref> {
    let Node::Or(ds) = exp.store.node(f).clone() else {
        return None;
    };
    let mut has_g = false;
    let mut guard = crate::bdd::TRUE;
    for &d in ds.iter() {
        let keep = match exp.store.node(d).clone() {
            Node::Globally(b) => {
                let g = propositional_bdd(exp, b);
                has_g |= g.is_some();
                g
            }
            Node::Until(x, _) | Node::WeakUntil(x, _) => propositional_bdd(exp, x),
            _ if exp.store.is_eventual(d) => Some(crate::bdd::TRUE),
            _ => None,
        }?;
        guard = exp.bdd.and(guard, keep);
    }
    (has_g && guard != FALSE).then_some(guard)
}

/// The BDD over the atoms of a propositional formula.
fn propositional_bdd(exp: &mut Expander, f: Fid) -> Option<Ref> {
    match exp.store.node(f).clone() {
        Node::True => Some(crate::bdd::TRUE),
        Node::False => Some(FALSE),
        Node::Lit(a, pos) => Some(exp.bdd.literal(a, pos)),
        Node::And(cs) | Node::Or(cs) => {
            let is_and = matches!(exp.store.node(f), Node::And(_));
            let mut acc = if is_and { crate::bdd::TRUE } else { FALSE };
            for &c in cs.iter() {
                let b = propositional_bdd(exp, c)?;
                acc = if is_and {
                    exp.bdd.and(acc, b)
                } else {
                    exp.bdd.or(acc, b)
                };
            }
            Some(acc)
        }
        _ => None,
    }
}

/// The label of a state standing for several: the disjunction of theirs.
fn disjunction(parts: &[String]) -> String {
    match parts {
        [] => "false".to_string(),
        [one] => one.clone(),
        _ => parts
            .iter()
            .map(|p| format!("({p})"))
            .collect::<Vec<_>>()
            .join(" | "),
    }
}

/// The minimal WDBA of `aut` (whose language is that of `f`) when it is smaller (or as
/// small, for a syntactic obligation) and right: `trusted` says `f` is a syntactic
/// obligation; otherwise `neg`, the negation of `f`, checks it by two product
/// emptiness checks, and without `neg` no WDBA is tried.
fn smaller_wdba(
    exp: &mut Expander,
    aut: &reduce::Aut,
    trusted: bool,
    neg: Option<Fid>,
) -> Option<reduce::Aut> {
    // Without a syntactic guarantee the WDBA is only worth trying (it must then pass two
    // product checks) on small automata.
    if aut.len() <= 1 || aut.len() > if trusted { 1536 } else { 64 } || !(trusted || neg.is_some())
    {
        return None;
    }
    let k_total = exp.promise_count();
    let dba = reduce::wdba(&mut exp.bdd, aut, 4 * aut.len() + 16)?;
    let mut w = dba.to_aut(false);
    w.prune();
    if !(w.len() < aut.len() || (w.len() == aut.len() && trusted)) {
        return None;
    }
    let ok = trusted
        || neg.is_some_and(|nf| {
            let (_, neg_edges) = tableau(exp, nf, k_total);
            let mut a_neg = to_aut(&neg_edges, k_total);
            a_neg.prune();
            let full = dba.to_aut(false);
            let complement = dba.to_aut(true);
            !reduce::product_nonempty(&mut exp.bdd, &full, &a_neg)
                && !reduce::product_nonempty(&mut exp.bdd, aut, &complement)
        });
    ok.then_some(w)
}

/// The reduced automaton of `f`: by [`suspended_conjunction`] or
/// [`suspended_disjunction`] where they apply, otherwise [`reduced_tableau`].
/// `unions` allows [`suspended_disjunction`].
fn piece(exp: &mut Expander, f: Fid, neg: Option<Fid>, unions: bool, sets: &Sets) -> Piece {
    let composed = match exp.store.node(f) {
        Node::And(conjuncts) => suspended_conjunction(exp, f, &conjuncts.clone(), neg, sets),
        Node::Or(disjuncts) if unions => {
            suspended_disjunction(exp, f, &disjuncts.clone(), neg, sets)
        }
        _ => None,
    };
    let Some(composed) = composed else {
        return reduced_tableau(exp, f, neg, sets);
    };
    // The tableau of the whole can still be smaller (its implication pruning sees
    // across the parts: `(F p | q) & G F p` is `G F p`). For small composed automata
    // it is tried while it stays within reach of their size; larger ones are where the
    // tableau blows up (`(G F p1 | F G p2) & … & (G F p6 | F G p7)`: 730 states, and
    // over a second to explore its first 72). On the benchmark families it only won
    // on composed automata of up to 6 states.
    if composed.aut.len() > 16 {
        return composed;
    }
    let cap = 2 * composed.aut.len() + 16;
    match capped_reduced_tableau(exp, f, neg, cap, sets) {
        Some(whole) if whole.aut.len() <= composed.aut.len() => whole,
        _ => composed,
    }
}

/// [`reduced_tableau`] without the acceptance sets that every cycle carries.
fn trimmed_tableau(exp: &mut Expander, f: Fid, sets: &Sets) -> Piece {
    trimmed(reduced_tableau(exp, f, None, sets))
}

/// `piece` without the acceptance sets that every cycle carries.
fn trimmed(mut piece: Piece) -> Piece {
    let kept = piece.aut.drop_trivial_marks();
    piece.names = kept.iter().map(|&m| piece.names[m].clone()).collect();
    piece
}

/// The product pieces' labels: `p & r`, or `p` alone where the second automaton is
/// not running.
fn pair_labels(
    aut: &reduce::Aut,
    pairs: &reduce::Pairs,
    first: &Piece,
    second: &Piece,
    join: &str,
) -> Vec<String> {
    (0..aut.len())
        .map(|q| {
            let (p, r) = pairs[aut.origin[q][0]];
            match r {
                None => first.labels[p].clone(),
                Some(r) if first.labels[p] == "true" && join == "&" => second.labels[r].clone(),
                Some(r) => format!("({}) {join} ({})", first.labels[p], second.labels[r]),
            }
        })
        .collect()
}

/// The piece of a product of `first` and `second` (`join` is `&` or `|`, for the
/// labels): pruned and simulation-reduced, with the acceptance sets of both side by
/// side.
fn reduced_product(
    exp: &mut Expander,
    (mut aut, pairs): (reduce::Aut, reduce::Pairs),
    first: Piece,
    second: Piece,
    join: &str,
) -> Piece {
    aut.prune();
    let mut aut = simulated(exp, &aut);
    let labels = pair_labels(&aut, &pairs, &first, &second, join);
    aut.origin = (0..aut.len()).map(|q| vec![q]).collect();
    let mut names = first.names;
    names.extend(second.names);
    Piece { aut, labels, names }
}

/// Simulation reduction, twice when the second pass still shrinks it.
fn simulated(exp: &mut Expander, aut: &reduce::Aut) -> reduce::Aut {
    let once = reduce::simulate(&mut exp.bdd, aut);
    let twice = reduce::simulate(&mut exp.bdd, &once);
    if twice.len() < once.len() {
        twice
    } else {
        once
    }
}

/// Replaces `whole` by its minimal WDBA where [`smaller_wdba`] finds one.
fn with_wdba(exp: &mut Expander, whole: Piece, f: Fid, neg: Option<Fid>) -> Piece {
    let Some(w) = smaller_wdba(exp, &whole.aut, exp.store.is_obligation(f), neg) else {
        return whole;
    };
    let labels = w
        .origin
        .iter()
        .map(|o| {
            disjunction(
                &o.iter()
                    .map(|&q| whole.labels[q].clone())
                    .collect::<Vec<_>>(),
            )
        })
        .collect();
    Piece {
        aut: reduce::Aut {
            origin: (0..w.len()).map(|q| vec![q]).collect(),
            ..w
        },
        labels,
        names: vec!["WDBA".to_string()],
    }
}

/// A disjunction `ψ | s` whose suspendable disjuncts `s` have complete automata,
/// translated by [`reduce::suspended_union`] (`G F p | F G q`: two states, not four).
/// `None` when the union does not apply.
fn suspended_disjunction(
    exp: &mut Expander,
    f: Fid,
    disjuncts: &[Fid],
    neg: Option<Fid>,
    sets: &Sets,
) -> Option<Piece> {
    let mut complete = Vec::new();
    let mut others = Vec::new();
    for &d in disjuncts {
        if exp.store.is_suspendable(d) {
            let p = trimmed_tableau(exp, d, sets);
            if p.aut.is_complete(&mut exp.bdd) {
                complete.push(d);
                continue;
            }
        }
        others.push(d);
    }
    if complete.is_empty() || others.is_empty() {
        return None;
    }
    let (psi, s) = (exp.store.or(others), exp.store.or(complete));
    let a = trimmed_tableau(exp, psi, sets);
    let s = trimmed_tableau(exp, s, sets);
    let union = reduce::suspended_union(&mut exp.bdd, &a.aut, &s.aut)?;
    let whole = reduced_product(exp, union, a, s, "|");
    Some(with_wdba(exp, whole, f, neg))
}

/// A conjunction with suspendable conjuncts (`G F p`, `F G p | G F q`, …), translated
/// piece by piece: the other conjuncts together, then each suspendable one, joined by
/// [`reduce::suspended_product`] (each suspendable automaton only runs once the rest
/// has reached an accepting SCC) and reduced after each product. `None` when no
/// conjunct is suspendable or the acceptance sets would not fit in 64.
fn suspended_conjunction(
    exp: &mut Expander,
    f: Fid,
    conjuncts: &[Fid],
    neg: Option<Fid>,
    sets: &Sets,
) -> Option<Piece> {
    let (suspendable, rest): (Vec<Fid>, Vec<Fid>) = conjuncts
        .iter()
        .partition(|&&c| exp.store.is_suspendable(c));
    if suspendable.is_empty() {
        return None;
    }
    let rest = exp.store.and(rest);
    let parts: Vec<Fid> = std::iter::once(rest).chain(suspendable).collect();
    // The conjuncts' own suspended unions (`G F p | F G q` in two states) keep the
    // automaton in each conjunct's initial SCC, where it is accepting, so the later
    // conjuncts cannot be suspended there: the product is built with and without
    // them, and the smaller kept.
    let mut best: Option<Piece> = None;
    for unions in [false, true] {
        let pieces: Vec<Piece> = parts
            .iter()
            .map(|&g| trimmed(piece(exp, g, None, unions, sets)))
            .collect();
        if pieces.iter().map(|p| p.aut.k).sum::<usize>() >= 64 {
            return None;
        }
        let mut pieces = pieces.into_iter();
        let mut whole = pieces.next()?;
        for s in pieces {
            let product = reduce::suspended_product(&mut exp.bdd, &whole.aut, &s.aut);
            whole = reduced_product(exp, product, whole, s, "&");
        }
        if best.as_ref().is_none_or(|b| whole.aut.len() < b.aut.len()) {
            best = Some(whole);
        }
    }
    let whole = best?;
    Some(with_wdba(exp, whole, f, neg))
}

/// Edge lists `(guard, marks, target)` per state.
type RawEdges = Vec<Vec<(Ref, Vec<usize>, usize)>>;

/// The tableau of `root` (see the module docs): the state BDDs and their edges, with
/// marks over the first `k` eventualities.
fn tableau(exp: &mut Expander, root: Fid, k: usize) -> (Vec<Ref>, RawEdges) {
    capped_tableau(exp, root, k, usize::MAX).expect("invariant: no cap")
}

/// [`tableau`], or `None` once it has more than `cap` states.
fn capped_tableau(
    exp: &mut Expander,
    root: Fid,
    k: usize,
    cap: usize,
) -> Option<(Vec<Ref>, RawEdges)> {
    let n_atoms = exp.n_atoms;
    let init = exp.lift(root);
    // States are identified by their expansion `T`: two obligation sets with the
    // same expansion have the same transitions (e.g. `G F a` and `F a & G F a`).
    let mut index: FxHashMap<Ref, usize> = FxHashMap::default();
    let mut residuals = vec![init];
    let t0 = exp.compose(init);
    index.insert(t0, 0);
    let mut raw_edges: RawEdges = Vec::new();
    let mut q = 0;
    while q < residuals.len() {
        if residuals.len() > cap {
            return None;
        }
        let s = residuals[q];
        let t = exp.compose(s);
        // Each cube of the irredundant cover of `T` (monotone in the promise and
        // obligation variables) is a transition: letters, promises, a conjunction of
        // obligations (TGBA states are conjunctions; disjunctions give
        // nondeterminism). The cover contains every transition with minimal promises
        // and weakest target; the others are pruned as dominated.
        let mut items: Vec<(Vec<u32>, Vec<Lit>, Ref)> = Vec::new();
        let (next_base, promise_base) = (exp.next_base, exp.promise_base);
        let mut transition = |letters: Ref, rest: &[Lit]| {
            let mut promised = Vec::new();
            let mut conj = Vec::new();
            for &(v, pos) in rest {
                if v >= next_base {
                    conj.push((v, pos));
                } else if pos {
                    promised.push(v - promise_base);
                }
            }
            items.push((promised, conj, letters));
        };
        // Up to 1024 letter classes, or few whose rest is not a single cube: split `T` by
        // letters, then take the prime implicants of each (monotone) rest, which are
        // exact. Otherwise (`G p1 | … | G p12`: 4096 classes, each a disjunction) the
        // cover of `T` over all its variables avoids enumerating the letter classes.
        let pieces = exp.split(t, n_atoms);
        let disjunctive = pieces
            .iter()
            .filter(|&&(_, rest)| exp.bdd.as_cube(rest).is_none())
            .count();
        if pieces.len() <= 1024 || disjunctive <= 64 {
            for &(ag, rest) in pieces.iter() {
                if let Some(cube) = exp.bdd.as_cube(rest) {
                    transition(ag, &cube);
                    continue;
                }
                let primes = exp.monotone_primes(rest);
                for p in exp.primes(primes) {
                    transition(ag, p);
                }
            }
        } else {
            for cube in exp.bdd.isop(t) {
                let (letter, rest): (Vec<Lit>, Vec<Lit>) =
                    cube.into_iter().partition(|&(v, _)| v < n_atoms);
                let g = exp.bdd.sorted_cube(&letter);
                transition(g, &rest);
            }
        }
        // (target, marks) -> guard
        let mut merged: FxHashMap<(usize, Vec<usize>), Ref> = FxHashMap::default();
        for (promised, conj, ag) in exp.simplify_guarded(items) {
            let state = exp.bdd.cube(&conj);
            let next = residuals.len();
            let key = exp.compose(state);
            let target = *index.entry(key).or_insert(next);
            if target == next {
                residuals.push(state);
            }
            let marks: Vec<usize> = (0..k)
                .filter(|&m| !promised.iter().any(|&p| p as usize == m))
                .collect();
            let g = merged.entry((target, marks)).or_insert(FALSE);
            *g = exp.bdd.or(*g, ag);
        }
        raw_edges.push(undominated(&mut exp.bdd, merged.into_iter().collect()));
        q += 1;
    }
    Some((residuals, raw_edges))
}

/// The post-processing form of a tableau (marks as bit sets, `k < 64`).
fn to_aut(edges: &RawEdges, k: usize) -> reduce::Aut {
    reduce::Aut {
        k,
        edges: edges
            .iter()
            .map(|es| {
                es.iter()
                    .map(|(g, marks, t)| reduce::AEdge {
                        g: *g,
                        m: marks.iter().fold(0, |m, &i| m | 1 << i),
                        t: *t,
                    })
                    .collect()
            })
            .collect(),
        origin: (0..edges.len()).map(|i| vec![i]).collect(),
    }
}

impl<A> Tgba<A> {
    /// The atoms, in index order.
    pub fn atoms(&self) -> &[A] {
        &self.atoms
    }

    /// The translated formula after pre-simplification, in Spot syntax.
    pub fn formula(&self) -> &str {
        &self.formula
    }

    /// The states; state 0 is initial.
    pub fn states(&self) -> &[TgbaState] {
        &self.states
    }

    /// Number of states.
    pub fn state_count(&self) -> usize {
        self.states.len()
    }

    /// Number of transitions (edges; one edge may carry several letters).
    pub fn edge_count(&self) -> usize {
        self.states.iter().map(|s| s.edges.len()).sum()
    }

    /// Number of acceptance sets.
    pub fn acceptance_sets(&self) -> usize {
        self.acceptance.len()
    }

    /// The eventuality tracked by each acceptance set, in Spot syntax.
    pub fn acceptance_names(&self) -> &[String] {
        &self.acceptance
    }

    /// Whether this is a state-based Büchi automaton (from [`Tgba::degeneralize`]).
    pub fn is_state_based(&self) -> bool {
        self.state_based
    }

    /// Whether state `q` is accepting in the state-based reading (only meaningful when
    /// [`Tgba::is_state_based`]: all its outgoing edges carry set 0).
    pub fn is_accepting_state(&self, q: usize) -> bool {
        self.state_based
            && self.states[q]
                .edges
                .first()
                .is_some_and(|e| !e.marks.is_empty())
    }

    /// Whether the automaton accepts the lasso word `prefix · cycle^ω` given as letters.
    ///
    /// Explores the product of the automaton with the lasso positions; exact.
    pub fn accepts(&self, prefix: &[Letter], cycle: &[Letter]) -> bool {
        if cycle.is_empty() || self.states.is_empty() {
            return false;
        }
        let len = prefix.len() + cycle.len();
        let letter = |i: usize| {
            if i < prefix.len() {
                &prefix[i]
            } else {
                &cycle[i - prefix.len()]
            }
        };
        let succ_pos = |i: usize| if i + 1 < len { i + 1 } else { prefix.len() };
        // Product graph on (state, position).
        let n = self.states.len() * len;
        let id = |q: usize, i: usize| q * len + i;
        let mut adj: Vec<Vec<(usize, &[usize])>> = vec![Vec::new(); n];
        let mut reach = vec![false; n];
        let mut stack = vec![(0, 0)];
        reach[id(0, 0)] = true;
        while let Some((q, i)) = stack.pop() {
            for e in &self.states[q].edges {
                if e.guard.holds(letter(i)) {
                    let j = succ_pos(i);
                    adj[id(q, i)].push((id(e.target, j), &e.marks));
                    if !reach[id(e.target, j)] {
                        reach[id(e.target, j)] = true;
                        stack.push((e.target, j));
                    }
                }
            }
        }
        let graph: Vec<Vec<(usize, Vec<usize>)>> = adj
            .into_iter()
            .map(|v| v.into_iter().map(|(t, m)| (t, m.to_vec())).collect())
            .collect();
        let comp = tarjan(&graph);
        accepting_components(&graph, &comp, self.acceptance_sets())
            .iter()
            .enumerate()
            .any(|(c, &acc)| acc && (0..n).any(|v| reach[v] && comp[v] == c))
    }

    /// A lasso word accepted by the automaton, or `None` if its language is empty.
    ///
    /// The prefix is a shortest path (in transitions) to an accepting strongly
    /// connected component; the cycle then visits every acceptance set within it, each
    /// leg a shortest path. Letters take the fewest true atoms their guard allows.
    pub fn accepted_word(&self) -> Option<(Vec<Letter>, Vec<Letter>)> {
        if self.states.is_empty() {
            return None;
        }
        let graph = self.graph();
        let comp = tarjan(&graph);
        let accepting = accepting_components(&graph, &comp, self.acceptance_sets());
        // Shortest prefix to an accepting component.
        let parents = bfs(&graph, 0, |_| true);
        let entry = (0..self.states.len())
            .filter(|&v| parents[v].is_some() && accepting[comp[v]])
            .min_by_key(|&v| path_to(&parents, v).len())?;
        let prefix_edges = path_to(&parents, entry);
        let c = comp[entry];
        let inside = |v: usize| comp[v] == c;
        let mut cycle_edges: Vec<(usize, usize)> = Vec::new();
        let mut current = entry;
        let mut missing: BTreeSet<usize> = (0..self.acceptance_sets()).collect();
        while let Some(&m) = missing.iter().next() {
            // Shortest path inside the component to an edge carrying mark m.
            let par = bfs(&graph, current, inside);
            let best = (0..graph.len())
                .filter(|&u| par[u].is_some())
                .flat_map(|u| {
                    graph[u]
                        .iter()
                        .enumerate()
                        .filter(|(_, (t, ms))| inside(*t) && ms.contains(&m))
                        .map(move |(k, _)| (u, k))
                })
                .min_by_key(|&(u, _)| path_to(&par, u).len())
                .expect("invariant: an accepting component has every mark");
            let mut leg = path_to(&par, best.0);
            leg.push((best.0, best.1));
            for &(u, k) in &leg {
                for mk in &graph[u][k].1 {
                    missing.remove(mk);
                }
            }
            current = graph[best.0][best.1].0;
            cycle_edges.extend(leg);
        }
        // Close the cycle back to the entry (at least one edge).
        if cycle_edges.is_empty() || current != entry {
            if cycle_edges.is_empty() {
                let k = graph[entry]
                    .iter()
                    .position(|(t, _)| inside(*t))
                    .expect("invariant: non-trivial SCC");
                cycle_edges.push((entry, k));
                current = graph[entry][k].0;
            }
            if current != entry {
                let par = bfs(&graph, current, inside);
                cycle_edges.extend(path_to(&par, entry));
            }
        }
        let letter_of = |(u, k): (usize, usize)| cheapest_letter(&self.states[u].edges[k].guard);
        Some((
            prefix_edges.into_iter().map(letter_of).collect(),
            cycle_edges.into_iter().map(letter_of).collect(),
        ))
    }

    /// [`Tgba::accepted_word`] with letters as sets of atoms.
    pub fn accepted_lasso(&self) -> Option<Lasso<BTreeSet<A>>>
    where
        A: Clone + Ord,
    {
        let (p, c) = self.accepted_word()?;
        let conv = |l: Letter| {
            l.true_atoms()
                .filter_map(|i| self.atoms.get(i).cloned())
                .collect::<BTreeSet<A>>()
        };
        Lasso::new(
            p.into_iter().map(conv).collect(),
            c.into_iter().map(conv).collect(),
        )
    }

    /// Whether the language is empty.
    pub fn is_empty(&self) -> bool {
        self.accepted_word().is_none()
    }

    /// Degeneralises into a state-based Büchi automaton (one acceptance set, carried by
    /// every outgoing edge of an accepting state), with the usual level counter: state
    /// `(q, i)` waits for set `i`; an edge advances the level past every set it carries,
    /// and reaching level `k` makes the target accepting.
    pub fn degeneralize(&self) -> Self
    where
        A: Clone,
    {
        let k = self.acceptance_sets();
        if self.state_based {
            return self.clone();
        }
        let advance = |mut lvl: usize, marks: &[usize]| {
            if lvl == k {
                lvl = 0;
            }
            while lvl < k && marks.contains(&lvl) {
                lvl += 1;
            }
            lvl
        };
        // Level k means "accepting"; with k == 0 every state is accepting.
        let start = (0usize, 0usize);
        let mut index: FxHashMap<(usize, usize), usize> = FxHashMap::default();
        let mut order = vec![start];
        index.insert(start, 0);
        let mut states = Vec::new();
        let mut i = 0;
        while i < order.len() {
            let (q, lvl) = order[i];
            let accepting = k == 0 || lvl == k;
            let mut edges = Vec::new();
            for e in &self.states[q].edges {
                let nl = if k == 0 { 0 } else { advance(lvl, &e.marks) };
                let key = (e.target, nl);
                let next = order.len();
                let t = *index.entry(key).or_insert(next);
                if t == next {
                    order.push(key);
                }
                edges.push(Edge {
                    target: t,
                    guard: e.guard.clone(),
                    marks: if accepting { vec![0] } else { vec![] },
                });
            }
            let label = if k == 0 {
                self.states[q].label.clone()
            } else {
                format!("{} [{lvl}]", self.states[q].label)
            };
            states.push(TgbaState { label, edges });
            i += 1;
        }
        let mut ba = Self {
            atoms: self.atoms.clone(),
            formula: self.formula.clone(),
            acceptance: vec!["Büchi".to_string()],
            states,
            state_based: true,
        };
        ba.remove_useless();
        ba
    }

    fn graph(&self) -> Vec<Vec<(usize, Vec<usize>)>> {
        self.states
            .iter()
            .map(|s| {
                s.edges
                    .iter()
                    .map(|e| (e.target, e.marks.clone()))
                    .collect()
            })
            .collect()
    }

    /// Removes states that cannot reach an accepting SCC and clears marks on edges
    /// outside accepting SCCs (keeps state-based marks intact).
    fn remove_useless(&mut self) {
        let graph = self.graph();
        let n = graph.len();
        let comp = tarjan(&graph);
        let accepting = accepting_components(&graph, &comp, self.acceptance_sets());
        let mut useful = vec![false; n];
        let mut rev = vec![Vec::new(); n];
        for (u, es) in graph.iter().enumerate() {
            for (t, _) in es {
                rev[*t].push(u);
            }
        }
        let mut stack: Vec<usize> = (0..n).filter(|&v| accepting[comp[v]]).collect();
        for &v in &stack {
            useful[v] = true;
        }
        while let Some(v) = stack.pop() {
            for &u in &rev[v] {
                if !useful[u] {
                    useful[u] = true;
                    stack.push(u);
                }
            }
        }
        if n == 0 || !useful[0] {
            self.states = vec![TgbaState {
                label: "false".to_string(),
                edges: Vec::new(),
            }];
            return;
        }
        // Renumber useful states reachable from 0, breadth first.
        let mut new_id = vec![usize::MAX; n];
        let mut order = vec![0];
        new_id[0] = 0;
        let mut i = 0;
        while i < order.len() {
            let u = order[i];
            for e in &self.states[u].edges {
                if useful[e.target] && new_id[e.target] == usize::MAX {
                    new_id[e.target] = order.len();
                    order.push(e.target);
                }
            }
            i += 1;
        }
        let state_based = self.state_based;
        let states = order
            .iter()
            .map(|&u| {
                let s = &self.states[u];
                TgbaState {
                    label: s.label.clone(),
                    edges: s
                        .edges
                        .iter()
                        .filter(|e| useful[e.target])
                        .map(|e| Edge {
                            target: new_id[e.target],
                            guard: e.guard.clone(),
                            marks: if state_based || comp[u] == comp[e.target] {
                                e.marks.clone()
                            } else {
                                Vec::new()
                            },
                        })
                        .collect(),
                }
            })
            .collect();
        self.states = states;
    }
}

/// Edges `(guard, marks, target)` from `((target, marks), guard)` pairs, dropping the
/// letters of dominated transitions (same target, strictly fewer marks).
fn undominated(
    bdd: &mut crate::bdd::Bdd,
    mut list: Vec<((usize, Vec<usize>), Ref)>,
) -> Vec<(Ref, Vec<usize>, usize)> {
    list.sort_unstable_by(|a, b| a.0.cmp(&b.0));
    // Marks as bit sets where they fit (the usual case), for the subset tests.
    let masks: Option<Vec<u128>> = list
        .iter()
        .map(|((_, marks), _)| {
            marks
                .iter()
                .try_fold(0u128, |m, &i| (i < 128).then(|| m | 1 << i))
        })
        .collect();
    let strict_subset = |a: usize, b: usize| match &masks {
        Some(ms) => ms[a] != ms[b] && ms[a] & !ms[b] == 0,
        None => {
            let (x, y) = (&list[a].0.1, &list[b].0.1);
            y.len() > x.len() && x.iter().all(|m| y.contains(m))
        }
    };
    let mut edges = Vec::with_capacity(list.len());
    let mut i = 0;
    while i < list.len() {
        let target = list[i].0.0;
        let mut j = i;
        while j < list.len() && list[j].0.0 == target {
            j += 1;
        }
        for a in i..j {
            let mut dom = FALSE;
            for (b, entry) in list.iter().enumerate().take(j).skip(i) {
                if a != b && strict_subset(a, b) {
                    dom = bdd.or(dom, entry.1);
                }
            }
            let g = if dom == FALSE {
                list[a].1
            } else {
                bdd.diff(list[a].1, dom)
            };
            if g != FALSE {
                edges.push((g, list[a].0.1.clone(), target));
            }
        }
        i = j;
    }
    edges
}

/// Merges bisimilar states (same marks and guards to bisimilar targets) by Moore
/// partition refinement. Returns the representative of each new state (state 0 is the
/// class of the old state 0, the rest numbered breadth first) and the quotient edges.
#[allow(
    clippy::type_complexity,
    reason = "edge lists of (guard, marks, target)"
)]
fn bisimulation_quotient(
    bdd: &mut crate::bdd::Bdd,
    edges: &[Vec<(Ref, Vec<usize>, usize)>],
) -> (Vec<usize>, Vec<Vec<(Ref, Vec<usize>, usize)>>) {
    let n = edges.len();
    let mut class = vec![0usize; n];
    let mut count = 1;
    let signature = |bdd: &mut crate::bdd::Bdd, class: &[usize], q: usize| {
        let mut merged: FxHashMap<(usize, Vec<usize>), Ref> = FxHashMap::default();
        for (g, marks, t) in &edges[q] {
            let e = merged.entry((class[*t], marks.clone())).or_insert(FALSE);
            *e = bdd.or(*e, *g);
        }
        let mut sig: Vec<((usize, Vec<usize>), Ref)> = merged.into_iter().collect();
        sig.sort_unstable();
        sig
    };
    loop {
        let mut ids: FxHashMap<(usize, Vec<((usize, Vec<usize>), Ref)>), usize> =
            FxHashMap::default();
        let mut next = vec![0; n];
        for q in 0..n {
            let sig = signature(bdd, &class, q);
            let len = ids.len();
            next[q] = *ids.entry((class[q], sig)).or_insert(len);
        }
        if ids.len() == count {
            break;
        }
        count = ids.len();
        class = next;
    }
    let mut rep = vec![usize::MAX; count];
    for q in (0..n).rev() {
        rep[class[q]] = q;
    }
    // Breadth-first numbering from the initial class.
    let mut order = vec![usize::MAX; count];
    order[class[0]] = 0;
    let mut seq = vec![class[0]];
    let mut i = 0;
    while i < seq.len() {
        let c = seq[i];
        for (_, _, t) in &edges[rep[c]] {
            if order[class[*t]] == usize::MAX {
                order[class[*t]] = seq.len();
                seq.push(class[*t]);
            }
        }
        i += 1;
    }
    let reps: Vec<usize> = seq.iter().map(|&c| rep[c]).collect();
    let quotient = reps
        .iter()
        .map(|&q| {
            let sig = signature(bdd, &class, q);
            let list = sig
                .into_iter()
                .map(|((c, marks), g)| ((order[c], marks), g))
                .collect();
            undominated(bdd, list)
        })
        .collect();
    (reps, quotient)
}

/// The letter of `guard` with the fewest true atoms among its cubes' minimal letters.
pub(crate) fn cheapest_letter(guard: &Guard) -> Letter {
    guard
        .cubes()
        .iter()
        .min_by_key(|c| c.positive.len())
        .map_or_else(Letter::empty, |c| {
            Letter::from_true_atoms(c.positive.iter().copied())
        })
}

/// Tarjan's SCC algorithm on a graph whose edges carry acceptance sets; returns the
/// component of each vertex, numbered as [`crate::reduce::tarjan`] numbers them.
pub(crate) fn tarjan(graph: &[Vec<(usize, Vec<usize>)>]) -> Vec<usize> {
    let adjacency: Vec<Vec<usize>> = graph
        .iter()
        .map(|edges| edges.iter().map(|(to, _)| *to).collect())
        .collect();
    crate::reduce::tarjan(&adjacency)
}

/// Whether each component has an internal edge and internal edges covering all `k` sets.
pub(crate) fn accepting_components(
    graph: &[Vec<(usize, Vec<usize>)>],
    comp: &[usize],
    k: usize,
) -> Vec<bool> {
    let count = comp.iter().copied().max().map_or(0, |m| m + 1);
    let mut seen: Vec<Option<BTreeSet<usize>>> = vec![None; count];
    for (u, es) in graph.iter().enumerate() {
        for (t, marks) in es {
            if comp[*t] == comp[u] {
                seen[comp[u]]
                    .get_or_insert_with(BTreeSet::new)
                    .extend(marks.iter().copied());
            }
        }
    }
    seen.into_iter()
        .map(|s| s.is_some_and(|s| s.len() >= k && (0..k).all(|m| s.contains(&m))))
        .collect()
}

/// Breadth-first search from `start` over vertices allowed by `keep`; the parent edge
/// `(vertex, edge index)` of each reached vertex (`Some(None)`-like: start has parent
/// `Some((start, usize::MAX))`).
fn bfs(
    graph: &[Vec<(usize, Vec<usize>)>],
    start: usize,
    keep: impl Fn(usize) -> bool,
) -> Vec<Option<(usize, usize)>> {
    let mut parent = vec![None; graph.len()];
    parent[start] = Some((start, usize::MAX));
    let mut queue = VecDeque::from([start]);
    while let Some(u) = queue.pop_front() {
        for (k, (t, _)) in graph[u].iter().enumerate() {
            if keep(*t) && parent[*t].is_none() {
                parent[*t] = Some((u, k));
                queue.push_back(*t);
            }
        }
    }
    parent
}

/// The edges `(vertex, edge index)` from the BFS start to `v`.
fn path_to(parent: &[Option<(usize, usize)>], mut v: usize) -> Vec<(usize, usize)> {
    let mut path = Vec::new();
    while let Some((u, k)) = parent[v] {
        if k == usize::MAX {
            break;
        }
        path.push((u, k));
        v = u;
    }
    path.reverse();
    path
}

#[cfg(test)]
mod tests {
    use super::*;
    use limp_ltl::{BinaryOp, UnaryOp};

    fn p(name: &str) -> Formula<String> {
        Formula::Atom(name.to_string())
    }
    fn un(op: UnaryOp, x: Formula<String>) -> Formula<String> {
        Formula::Unary(op, Box::new(x))
    }

    #[test]
    fn gf_a_has_one_state_and_one_set() {
        let t = Tgba::new(&un(UnaryOp::Globally, un(UnaryOp::Finally, p("a"))));
        assert_eq!(t.state_count(), 1);
        assert_eq!(t.acceptance_sets(), 1);
        let a = Letter::from_true_atoms([0]);
        assert!(t.accepts(&[], &[a.clone(), Letter::empty()]));
        assert!(!t.accepts(&[a], &[Letter::empty()]));
    }

    #[test]
    fn unsatisfiable_is_empty_and_word_is_accepted() {
        let a = p("a");
        let f = Formula::Binary(
            BinaryOp::And,
            Box::new(un(UnaryOp::Globally, a.clone())),
            Box::new(un(UnaryOp::Finally, un(UnaryOp::Not, a))),
        );
        assert!(Tgba::new(&f).is_empty());
        let g = Formula::Binary(
            BinaryOp::Until,
            Box::new(p("a")),
            Box::new(un(UnaryOp::Globally, p("b"))),
        );
        let t = Tgba::new(&g);
        let (pre, cyc) = t.accepted_word().unwrap();
        assert!(t.accepts(&pre, &cyc));
        let ba = t.degeneralize();
        assert!(ba.accepts(&pre, &cyc));
    }
}
