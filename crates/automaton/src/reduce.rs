//! Post-processing of TGBAs, as in Spot's `postprocessor`: useless-SCC removal,
//! direct-simulation reduction, and WDBA minimisation for obligation languages.
//!
//! * **Pruning** (Spot's `scc_filter`): states that reach no accepting SCC go, and so do
//!   the marks on edges between SCCs and inside non-accepting SCCs, which no accepting
//!   run sees infinitely often. Clearing them before simulation lets a state of a
//!   non-accepting SCC be simulated by one that carries marks (the copies of
//!   `x U (y | G a)` that took the `G a` branch with an obligation still pending are
//!   simulated by the states that did not). Acceptance sets that the same edges carry
//!   are then merged into one.
//!
//! All work happens on [`Aut`], a TGBA whose guards are BDDs of one manager and whose
//! acceptance marks are bit sets (at most 64 sets).
//!
//! * **Direct simulation** (Dill/Hu/Wong-Toi; Etessami & Holzmann; Somenzi & Bloem):
//!   `q` simulates `p` when every edge `p -(g, M)-> p'` is matched, letter by letter, by
//!   edges `q -(h, N)-> q'` with `M ⊆ N` and `q'` simulating `p'`. Mutually similar
//!   states are merged (the quotient keeps the union of their edges), then the letters
//!   of an edge are dropped where a strictly better brother (more marks, or a target
//!   that simulates its target) also reads them ("little brothers"). Both preserve the
//!   language for direct simulation.
//! * **WDBA minimisation** (Dax, Eisinger & Klaedtke 2007; Löding 2001): the powerset
//!   construction on the TGBA gives a deterministic automaton; each of its SCCs is
//!   labelled accepting iff one lasso word looping in it is accepted by the TGBA (for an
//!   obligation language all loops of an SCC agree). Löding's colouring makes the
//!   acceptance of transient states canonical, and DFA minimisation (Hopcroft) then
//!   yields the minimal weak deterministic Büchi automaton.
//! * **Emptiness of products**, used to check a WDBA against the formula when the
//!   formula is not a syntactic obligation: `L(W) = L(φ)` iff `W × A(¬φ)` and
//!   `A(φ) × W̄` are empty, `W̄` being `W` with accepting and rejecting SCCs swapped.

use crate::bdd::{Bdd, FALSE, Ref, TRUE};
use crate::guard::{Gd, GuardArena, Letter};
use rustc_hash::{FxHashMap, FxHashSet};
use std::collections::VecDeque;

/// Acceptance marks as a bit set.
pub(crate) type Marks = u64;

/// The pair of states of each product state (`None`: the second automaton is not
/// running there).
pub(crate) type Pairs = Vec<(usize, Option<usize>)>;

/// One edge of an [`Aut`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct AEdge {
    /// The letters (a non-false BDD over the atoms).
    pub(crate) g: Ref,
    /// The acceptance sets.
    pub(crate) m: Marks,
    /// The target state.
    pub(crate) t: usize,
}

/// A TGBA under post-processing; state 0 is initial.
#[derive(Debug, Clone)]
pub(crate) struct Aut {
    /// Number of acceptance sets (at most 64).
    pub(crate) k: usize,
    /// Outgoing edges per state.
    pub(crate) edges: Vec<Vec<AEdge>>,
    /// Per state, the tableau states it stands for (a disjunction; for labels).
    pub(crate) origin: Vec<Vec<usize>>,
}

/// Largest automaton the quadratic simulation is run on.
const SIMULATION_LIMIT: usize = 400;

impl Aut {
    /// Number of states.
    pub(crate) fn len(&self) -> usize {
        self.edges.len()
    }

    fn all_marks(&self) -> Marks {
        if self.k == 0 {
            0
        } else {
            u64::MAX >> (64 - self.k)
        }
    }

    fn adjacency(&self) -> Vec<Vec<usize>> {
        self.edges
            .iter()
            .map(|es| es.iter().map(|e| e.t).collect())
            .collect()
    }

    /// Whether each SCC (by `comp`) has an internal edge and carries every mark.
    fn accepting_sccs(&self, comp: &[usize]) -> Vec<bool> {
        let count = comp.iter().copied().max().map_or(0, |m| m + 1);
        let mut seen: Vec<Option<Marks>> = vec![None; count];
        for (u, es) in self.edges.iter().enumerate() {
            for e in es {
                if comp[e.t] == comp[u] {
                    let s = seen[comp[u]].get_or_insert(0);
                    *s |= e.m;
                }
            }
        }
        let all = self.all_marks();
        seen.into_iter()
            .map(|s| s.is_some_and(|s| s & all == all))
            .collect()
    }

    /// Removes states that cannot reach an accepting SCC or are unreachable, clears
    /// marks on edges between SCCs and inside non-accepting ones, and renumbers breadth first from state 0.
    pub(crate) fn prune(&mut self) {
        let n = self.len();
        if n == 0 {
            return;
        }
        let comp = tarjan(&self.adjacency());
        let accepting = self.accepting_sccs(&comp);
        let mut rev = vec![Vec::new(); n];
        for (u, es) in self.edges.iter().enumerate() {
            for e in es {
                rev[e.t].push(u);
            }
        }
        let mut useful = vec![false; n];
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
        if !useful[0] {
            self.edges = vec![Vec::new()];
            self.origin = vec![self.origin[0].clone()];
            return;
        }
        let mut new_id = vec![usize::MAX; n];
        let mut order = vec![0];
        new_id[0] = 0;
        let mut i = 0;
        while i < order.len() {
            let u = order[i];
            for e in &self.edges[u] {
                if useful[e.t] && new_id[e.t] == usize::MAX {
                    new_id[e.t] = order.len();
                    order.push(e.t);
                }
            }
            i += 1;
        }
        let edges = order
            .iter()
            .map(|&u| {
                self.edges[u]
                    .iter()
                    .filter(|e| useful[e.t])
                    .map(|e| AEdge {
                        g: e.g,
                        m: if comp[u] == comp[e.t] && accepting[comp[u]] {
                            e.m
                        } else {
                            0
                        },
                        t: new_id[e.t],
                    })
                    .collect()
            })
            .collect();
        self.origin = order.iter().map(|&u| self.origin[u].clone()).collect();
        self.edges = edges;
    }

    /// Merges edges with the same target and marks.
    fn merge_parallel(bdd: &mut Bdd, es: &mut Vec<AEdge>) {
        es.sort_unstable_by_key(|e| (e.t, e.m));
        let mut out: Vec<AEdge> = Vec::with_capacity(es.len());
        for &e in es.iter() {
            match out.last_mut() {
                Some(last) if last.t == e.t && last.m == e.m => last.g = bdd.or(last.g, e.g),
                _ => out.push(e),
            }
        }
        *es = out;
    }
}

/// Tarjan's SCC algorithm (iterative) on an adjacency list; components are numbered
/// in completion order, so every edge goes to a component with a number `<=` its own.
pub(crate) fn tarjan(adj: &[Vec<usize>]) -> Vec<usize> {
    let n = adj.len();
    let mut index = vec![usize::MAX; n];
    let mut low = vec![0; n];
    let mut on_stack = vec![false; n];
    let mut stack = Vec::new();
    let mut comp = vec![usize::MAX; n];
    let mut next_index = 0;
    let mut next_comp = 0;
    for root in 0..n {
        if index[root] != usize::MAX {
            continue;
        }
        let mut call: Vec<(usize, usize)> = vec![(root, 0)];
        index[root] = next_index;
        low[root] = next_index;
        next_index += 1;
        stack.push(root);
        on_stack[root] = true;
        while let Some(&mut (v, ref mut k)) = call.last_mut() {
            if *k < adj[v].len() {
                let w = adj[v][*k];
                *k += 1;
                if index[w] == usize::MAX {
                    index[w] = next_index;
                    low[w] = next_index;
                    next_index += 1;
                    stack.push(w);
                    on_stack[w] = true;
                    call.push((w, 0));
                } else if on_stack[w] {
                    low[v] = low[v].min(index[w]);
                }
            } else {
                call.pop();
                if let Some(&(parent, _)) = call.last() {
                    low[parent] = low[parent].min(low[v]);
                }
                if low[v] == index[v] {
                    while let Some(w) = stack.pop() {
                        on_stack[w] = false;
                        comp[w] = next_comp;
                        if w == v {
                            break;
                        }
                    }
                    next_comp += 1;
                }
            }
        }
    }
    comp
}

/// Largest number of atoms for which [`direct_simulation`] reads guards as truth
/// tables (4096 letters, 64 words a guard).
const TABLE_ATOMS: u32 = 12;

/// Fewest states for which [`direct_simulation`] builds the truth tables.
const TABLE_STATES: usize = 32;

/// Sets of letters as the simulation needs them: unions of edge guards and inclusion.
trait LetterSets {
    type Set;
    fn empty(&mut self) -> Self::Set;
    /// Adds the guard of edge `i` of state `q` to `s`.
    fn add(&mut self, s: &mut Self::Set, q: usize, i: usize);
    /// Whether the guard of edge `i` of state `p` lies within `s`.
    fn within(&mut self, p: usize, i: usize, s: &Self::Set) -> bool;
    /// Whether the guard of edge `i` of state `p` lies within that of edge `j` of `q`.
    fn within_edge(&mut self, p: usize, i: usize, q: usize, j: usize) -> bool;
}

/// Guards as BDDs.
struct BddSets<'a> {
    bdd: &'a mut Bdd,
    aut: &'a Aut,
}

impl LetterSets for BddSets<'_> {
    type Set = Ref;
    fn empty(&mut self) -> Ref {
        FALSE
    }
    fn add(&mut self, s: &mut Ref, q: usize, i: usize) {
        *s = self.bdd.or(*s, self.aut.edges[q][i].g);
    }
    fn within(&mut self, p: usize, i: usize, s: &Ref) -> bool {
        self.bdd.implies(self.aut.edges[p][i].g, *s)
    }
    fn within_edge(&mut self, p: usize, i: usize, q: usize, j: usize) -> bool {
        self.bdd
            .implies(self.aut.edges[p][i].g, self.aut.edges[q][j].g)
    }
}

/// Guards as truth tables over the letters (bit `l`: the letter whose atom `v` is true
/// iff bit `v` of `l` is set).
struct TableSets {
    words: usize,
    tables: Vec<Vec<Vec<u64>>>,
}

impl TableSets {
    /// The tables of `aut`'s guards, or `None` when they mention more than
    /// [`TABLE_ATOMS`] atoms.
    fn new(bdd: &Bdd, aut: &Aut) -> Option<Self> {
        fn max_var(bdd: &Bdd, f: Ref, seen: &mut FxHashSet<Ref>) -> Option<u32> {
            let v = bdd.var(f)?;
            if !seen.insert(f) {
                return Some(v);
            }
            let (lo, hi) = (max_var(bdd, bdd.lo(f), seen), max_var(bdd, bdd.hi(f), seen));
            Some(v.max(lo.unwrap_or(0)).max(hi.unwrap_or(0)))
        }
        let mut seen = FxHashSet::default();
        let atoms = aut
            .edges
            .iter()
            .flatten()
            .filter_map(|e| max_var(bdd, e.g, &mut seen))
            .max()
            .map_or(0, |v| v + 1);
        if atoms > TABLE_ATOMS {
            return None;
        }
        let words = (1usize << atoms).div_ceil(64);
        // Letters (over at least 6 atoms, the unused ones free) with atom `v` true:
        // inside a word the patterns `0xaaaa…`, `0xcccc…`, …; above, whole words.
        const IN_WORD: [u64; 6] = [
            0xaaaa_aaaa_aaaa_aaaa,
            0xcccc_cccc_cccc_cccc,
            0xf0f0_f0f0_f0f0_f0f0,
            0xff00_ff00_ff00_ff00,
            0xffff_0000_ffff_0000,
            0xffff_ffff_0000_0000,
        ];
        let masks: Vec<Vec<u64>> = (0..atoms as usize)
            .map(|v| {
                (0..words)
                    .map(|w| match IN_WORD.get(v) {
                        Some(&m) => m,
                        None if w >> (v - 6) & 1 == 1 => u64::MAX,
                        None => 0,
                    })
                    .collect()
            })
            .collect();
        let mut memo: FxHashMap<Ref, Vec<u64>> = FxHashMap::default();
        fn table(
            bdd: &Bdd,
            f: Ref,
            words: usize,
            masks: &[Vec<u64>],
            memo: &mut FxHashMap<Ref, Vec<u64>>,
        ) -> Vec<u64> {
            match f {
                FALSE => return vec![0; words],
                TRUE => return vec![u64::MAX; words],
                _ => {}
            }
            if let Some(t) = memo.get(&f) {
                return t.clone();
            }
            let v = bdd.var(f).expect("invariant: non-terminal") as usize;
            let lo = table(bdd, bdd.lo(f), words, masks, memo);
            let hi = table(bdd, bdd.hi(f), words, masks, memo);
            let t: Vec<u64> = (0..words)
                .map(|w| (lo[w] & !masks[v][w]) | (hi[w] & masks[v][w]))
                .collect();
            memo.insert(f, t.clone());
            t
        }
        let tables = aut
            .edges
            .iter()
            .map(|es| {
                es.iter()
                    .map(|e| table(bdd, e.g, words, &masks, &mut memo))
                    .collect()
            })
            .collect();
        Some(Self { words, tables })
    }
}

impl LetterSets for TableSets {
    type Set = Vec<u64>;
    fn empty(&mut self) -> Vec<u64> {
        vec![0; self.words]
    }
    fn add(&mut self, s: &mut Vec<u64>, q: usize, i: usize) {
        for (x, y) in s.iter_mut().zip(&self.tables[q][i]) {
            *x |= y;
        }
    }
    fn within(&mut self, p: usize, i: usize, s: &Vec<u64>) -> bool {
        self.tables[p][i].iter().zip(s).all(|(x, y)| x & !y == 0)
    }
    fn within_edge(&mut self, p: usize, i: usize, q: usize, j: usize) -> bool {
        self.tables[p][i]
            .iter()
            .zip(&self.tables[q][j])
            .all(|(x, y)| x & !y == 0)
    }
}

/// The maximal direct simulation: `sim[p][q]` iff `q` simulates `p`.
fn direct_simulation(bdd: &mut Bdd, aut: &Aut) -> Vec<Vec<bool>> {
    // The tables pay for building them on automata with many pairs of states.
    let tables = if aut.len() >= TABLE_STATES {
        TableSets::new(bdd, aut)
    } else {
        None
    };
    match tables {
        Some(mut tables) => simulation_over(&mut tables, aut),
        None => simulation_over(&mut BddSets { bdd, aut }, aut),
    }
}

/// [`direct_simulation`] with the guards read through `sets`.
fn simulation_over<S: LetterSets>(sets: &mut S, aut: &Aut) -> Vec<Vec<bool>> {
    let n = aut.len();
    let mut sim = vec![vec![true; n]; n];
    // Per `q` (the candidate simulator), the letters on which `q` matches an edge to
    // `t` with marks `m`, kept under `t`: the states compared with `q` share many
    // targets and marks. Refuting `sim[p][q]` only changes the covers towards `p`.
    let mut covers: Vec<Vec<(Marks, S::Set)>> = (0..n).map(|_| Vec::new()).collect();
    let mut touched: Vec<usize> = Vec::new();
    loop {
        let mut changed = false;
        for q in 0..n {
            for t in touched.drain(..) {
                covers[t].clear();
            }
            for p in 0..n {
                if p == q || !sim[p][q] {
                    continue;
                }
                let ok = (0..aut.edges[p].len()).all(|i| {
                    let e = aut.edges[p][i];
                    let at = match covers[e.t].iter().position(|(m, _)| *m == e.m) {
                        Some(at) => at,
                        None => {
                            // A simulator with one edge needs no union.
                            if let [f] = aut.edges[q].as_slice() {
                                return e.m & !f.m == 0
                                    && sim[e.t][f.t]
                                    && sets.within_edge(p, i, q, 0);
                            }
                            let mut c = sets.empty();
                            for (j, f) in aut.edges[q].iter().enumerate() {
                                if e.m & !f.m == 0 && sim[e.t][f.t] {
                                    sets.add(&mut c, q, j);
                                }
                            }
                            if covers[e.t].is_empty() {
                                touched.push(e.t);
                            }
                            covers[e.t].push((e.m, c));
                            covers[e.t].len() - 1
                        }
                    };
                    sets.within(p, i, &covers[e.t][at].1)
                });
                if !ok {
                    sim[p][q] = false;
                    changed = true;
                    covers[p].clear();
                }
            }
        }
        if !changed {
            return sim;
        }
    }
}

/// Direct-simulation reduction (see the module docs); the result is pruned.
pub(crate) fn simulate(bdd: &mut Bdd, aut: &Aut) -> Aut {
    let n = aut.len();
    if n <= 1 || n > SIMULATION_LIMIT {
        return aut.clone();
    }
    let sim = direct_simulation(bdd, aut);
    let mut class = vec![usize::MAX; n];
    let mut reps = Vec::new();
    for p in 0..n {
        if class[p] != usize::MAX {
            continue;
        }
        class[p] = reps.len();
        for q in p + 1..n {
            if class[q] == usize::MAX && sim[p][q] && sim[q][p] {
                class[q] = reps.len();
            }
        }
        reps.push(p);
    }
    let count = reps.len();
    let le = |c: usize, d: usize| c == d || sim[reps[c]][reps[d]];
    let mut edges: Vec<Vec<AEdge>> = vec![Vec::new(); count];
    let mut origin: Vec<Vec<usize>> = vec![Vec::new(); count];
    for p in 0..n {
        let c = class[p];
        edges[c].extend(aut.edges[p].iter().map(|e| AEdge {
            g: e.g,
            m: e.m,
            t: class[e.t],
        }));
        if p == reps[c] {
            origin[c].clone_from(&aut.origin[p]);
        }
    }
    for es in &mut edges {
        Aut::merge_parallel(bdd, es);
        // Little brothers: drop letters read by a strictly better edge.
        let old = es.clone();
        let mut kept = Vec::with_capacity(old.len());
        for (i, e) in old.iter().enumerate() {
            let mut dom = FALSE;
            for (j, f) in old.iter().enumerate() {
                if i != j
                    && e.m & !f.m == 0
                    && le(e.t, f.t)
                    && (e.t != f.t || e.m != f.m)
                    && bdd.intersects(e.g, f.g)
                {
                    dom = bdd.or(dom, f.g);
                }
            }
            let g = bdd.diff(e.g, dom);
            if g != FALSE {
                kept.push(AEdge { g, ..*e });
            }
        }
        *es = kept;
    }
    // Make the class of state 0 initial.
    let c0 = class[0];
    let swap = |c: usize| {
        if c == c0 {
            0
        } else if c == 0 {
            c0
        } else {
            c
        }
    };
    let mut out = Aut {
        k: aut.k,
        edges: vec![Vec::new(); count],
        origin: vec![Vec::new(); count],
    };
    for c in 0..count {
        out.edges[swap(c)] = edges[c]
            .iter()
            .map(|e| AEdge { t: swap(e.t), ..*e })
            .collect();
        out.origin[swap(c)] = std::mem::take(&mut origin[c]);
    }
    out.prune();
    out
}

/// A complete deterministic automaton with accepting states (a weak DBA read with
/// state-based Büchi acceptance); state 0 is initial.
#[derive(Debug, Clone)]
pub(crate) struct Dba {
    pub(crate) accepting: Vec<bool>,
    pub(crate) edges: Vec<Vec<(Ref, usize)>>,
    pub(crate) origin: Vec<Vec<usize>>,
}

impl Dba {
    /// The TGBA reading (one acceptance set on the edges leaving accepting states),
    /// or its complement when `complement`.
    pub(crate) fn to_aut(&self, complement: bool) -> Aut {
        Aut {
            k: 1,
            edges: self
                .edges
                .iter()
                .enumerate()
                .map(|(q, es)| {
                    let m = Marks::from(self.accepting[q] != complement);
                    es.iter().map(|&(g, t)| AEdge { g, m, t }).collect()
                })
                .collect(),
            origin: self.origin.clone(),
        }
    }
}

/// The letter with the fewest true atoms in a non-false guard.
fn some_letter(bdd: &Bdd, g: Ref) -> Letter {
    bdd.sat_one(g).map_or_else(Letter::empty, |lits| {
        Letter::from_true_atoms(
            lits.into_iter()
                .filter(|&(_, pos)| pos)
                .map(|(v, _)| v as usize),
        )
    })
}

/// The minimal weak DBA of `aut` by the powerset construction (see the module docs),
/// or `None` when the powerset outgrows `limit` states. Correct when `L(aut)` is an
/// obligation language.
pub(crate) fn wdba(bdd: &mut Bdd, aut: &Aut, limit: usize) -> Option<Dba> {
    let part_limit = 4 * limit;
    let mut index: FxHashMap<Vec<usize>, usize> = FxHashMap::default();
    let mut sets: Vec<Vec<usize>> = vec![vec![0]];
    index.insert(vec![0], 0);
    let mut edges: Vec<Vec<(Ref, usize)>> = Vec::new();
    let mut i = 0;
    while i < sets.len() {
        let mut by_target: Vec<(usize, Ref)> = sets[i]
            .iter()
            .flat_map(|&q| aut.edges[q].iter().map(|e| (e.t, e.g)))
            .collect();
        by_target.sort_unstable_by_key(|e| e.0);
        let mut merged: Vec<(usize, Ref)> = Vec::with_capacity(by_target.len());
        for (t, g) in by_target {
            match merged.last_mut() {
                Some(last) if last.0 == t => last.1 = bdd.or(last.1, g),
                _ => merged.push((t, g)),
            }
        }
        let mut parts: Vec<(Ref, Vec<usize>)> = vec![(TRUE, Vec::new())];
        for (t, g) in merged {
            let mut next = Vec::with_capacity(parts.len() * 2);
            for (h, set) in parts {
                let with = bdd.and(h, g);
                let without = bdd.diff(h, g);
                if with != FALSE {
                    let mut s = set.clone();
                    s.push(t);
                    next.push((with, s));
                }
                if without != FALSE {
                    next.push((without, set));
                }
            }
            if next.len() > part_limit {
                return None;
            }
            parts = next;
        }
        parts.sort_unstable_by(|a, b| a.1.cmp(&b.1));
        let mut out: Vec<(Ref, usize)> = Vec::new();
        let mut last: Option<Vec<usize>> = None;
        for (h, set) in parts {
            if last.as_ref() == Some(&set) {
                if let Some(e) = out.last_mut() {
                    e.0 = bdd.or(e.0, h);
                }
                continue;
            }
            let next = sets.len();
            let id = *index.entry(set.clone()).or_insert(next);
            if id == next {
                if sets.len() >= limit {
                    return None;
                }
                sets.push(set.clone());
            }
            out.push((h, id));
            last = Some(set);
        }
        edges.push(out);
        i += 1;
    }
    let n = sets.len();
    let adj: Vec<Vec<usize>> = edges
        .iter()
        .map(|es| es.iter().map(|e| e.1).collect())
        .collect();
    let comp = tarjan(&adj);
    let count = comp.iter().copied().max().map_or(0, |m| m + 1);
    let mut looping = vec![false; count];
    for (u, es) in adj.iter().enumerate() {
        for &t in es {
            if comp[t] == comp[u] {
                looping[comp[u]] = true;
            }
        }
    }
    // Label each looping SCC with one lasso word through it.
    let mut parent: Vec<Option<(usize, Ref)>> = vec![None; n];
    let mut seen = vec![false; n];
    seen[0] = true;
    let mut queue = VecDeque::from([0usize]);
    while let Some(u) = queue.pop_front() {
        for &(g, t) in &edges[u] {
            if !seen[t] {
                seen[t] = true;
                parent[t] = Some((u, g));
                queue.push_back(t);
            }
        }
    }
    let mut scc_accepting = vec![false; count];
    let mut entry = vec![usize::MAX; count];
    for q in 0..n {
        if entry[comp[q]] == usize::MAX {
            entry[comp[q]] = q;
        }
    }
    for c in 0..count {
        if !looping[c] {
            continue;
        }
        let d = entry[c];
        let mut prefix = Vec::new();
        let mut v = d;
        while let Some((u, g)) = parent[v] {
            prefix.push(some_letter(bdd, g));
            v = u;
        }
        prefix.reverse();
        // Shortest cycle d -> ... -> d inside the SCC.
        let mut back: Vec<Option<(usize, Ref)>> = vec![None; n];
        let mut reached = vec![false; n];
        let mut queue = VecDeque::from([d]);
        let mut closing = None;
        'bfs: while let Some(u) = queue.pop_front() {
            for &(g, t) in &edges[u] {
                if comp[t] != c {
                    continue;
                }
                if t == d {
                    closing = Some((u, g));
                    break 'bfs;
                }
                if !reached[t] {
                    reached[t] = true;
                    back[t] = Some((u, g));
                    queue.push_back(t);
                }
            }
        }
        let (mut u, g) = closing?;
        let mut cycle = vec![some_letter(bdd, g)];
        while u != d {
            let (p, g) = back[u]?;
            cycle.push(some_letter(bdd, g));
            u = p;
        }
        cycle.reverse();
        scc_accepting[c] = accepts(bdd, aut, &prefix, &cycle);
    }
    // Löding's colouring: successors first; acceptance = even colour.
    let mut color = vec![0i64; count];
    let mut succ_max = vec![-1i64; count];
    let mut members: Vec<Vec<usize>> = vec![Vec::new(); count];
    for q in 0..n {
        members[comp[q]].push(q);
    }
    for c in 0..count {
        let mut m = -1i64;
        for &q in &members[c] {
            for &t in &adj[q] {
                if comp[t] != c {
                    m = m.max(color[comp[t]]);
                }
            }
        }
        succ_max[c] = m;
        color[c] = if !looping[c] {
            m.max(0)
        } else if scc_accepting[c] {
            if m < 0 { 0 } else { m + (m & 1) }
        } else if m < 1 {
            1
        } else {
            m + 1 - (m & 1)
        };
    }
    let accepting: Vec<bool> = (0..n).map(|q| color[comp[q]] % 2 == 0).collect();
    // DFA minimisation.
    let mut arena = GuardArena::default();
    let gd_edges: Vec<Vec<(Gd, usize)>> = edges
        .iter()
        .map(|es| es.iter().map(|&(g, t)| (arena.of_bdd(bdd, g), t)).collect())
        .collect();
    let class = crate::task::hopcroft(bdd, &accepting, &gd_edges, &mut arena);
    let classes = class.iter().copied().max().map_or(0, |m| m + 1);
    // Number classes with the initial one first.
    let mut order = vec![usize::MAX; classes];
    let mut reps = Vec::with_capacity(classes);
    let mut queue = VecDeque::from([0usize]);
    order[class[0]] = 0;
    reps.push(0);
    while let Some(q) = queue.pop_front() {
        for &(_, t) in &edges[q] {
            if order[class[t]] == usize::MAX {
                order[class[t]] = reps.len();
                reps.push(t);
                queue.push_back(t);
            }
        }
    }
    let mut dba = Dba {
        accepting: Vec::with_capacity(reps.len()),
        edges: Vec::with_capacity(reps.len()),
        origin: Vec::with_capacity(reps.len()),
    };
    for &q in &reps {
        dba.accepting.push(accepting[q]);
        let mut es: Vec<(Ref, usize)> = edges[q]
            .iter()
            .map(|&(g, t)| (g, order[class[t]]))
            .collect();
        es.sort_unstable_by_key(|e| e.1);
        let mut merged: Vec<(Ref, usize)> = Vec::with_capacity(es.len());
        for (g, t) in es {
            match merged.last_mut() {
                Some(last) if last.1 == t => last.0 = bdd.or(last.0, g),
                _ => merged.push((g, t)),
            }
        }
        dba.edges.push(merged);
        let mut o: Vec<usize> = sets[q]
            .iter()
            .flat_map(|&s| aut.origin[s].iter().copied())
            .collect();
        o.sort_unstable();
        o.dedup();
        dba.origin.push(o);
    }
    Some(dba)
}

/// Whether `aut` accepts the lasso word `prefix · cycle^ω` (exact, by the product with
/// the lasso positions).
pub(crate) fn accepts(bdd: &Bdd, aut: &Aut, prefix: &[Letter], cycle: &[Letter]) -> bool {
    if cycle.is_empty() || aut.len() == 0 {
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
    let id = |q: usize, i: usize| q * len + i;
    let n = aut.len() * len;
    let mut adj: Vec<Vec<usize>> = vec![Vec::new(); n];
    let mut marks: Vec<Vec<Marks>> = vec![Vec::new(); n];
    let mut reach = vec![false; n];
    let mut stack = vec![(0usize, 0usize)];
    reach[0] = true;
    while let Some((q, i)) = stack.pop() {
        let l = letter(i);
        for e in &aut.edges[q] {
            if bdd.eval(e.g, |v| l.contains(v as usize)) {
                let j = succ_pos(i);
                adj[id(q, i)].push(id(e.t, j));
                marks[id(q, i)].push(e.m);
                if !reach[id(e.t, j)] {
                    reach[id(e.t, j)] = true;
                    stack.push((e.t, j));
                }
            }
        }
    }
    let comp = tarjan(&adj);
    let count = comp.iter().copied().max().map_or(0, |m| m + 1);
    let mut seen: Vec<Option<Marks>> = vec![None; count];
    for u in 0..n {
        if !reach[u] {
            continue;
        }
        for (k, &t) in adj[u].iter().enumerate() {
            if comp[t] == comp[u] {
                *seen[comp[u]].get_or_insert(0) |= marks[u][k];
            }
        }
    }
    let all = aut.all_marks();
    seen.iter().any(|s| s.is_some_and(|s| s & all == all))
}

/// Whether the product of `a` and `b` (both read as generalised Büchi automata over
/// the same letters) accepts some word. Needs `a.k + b.k <= 64`.
pub(crate) fn product_nonempty(bdd: &mut Bdd, a: &Aut, b: &Aut) -> bool {
    if a.len() == 0 || b.len() == 0 {
        return false;
    }
    let mut index: FxHashMap<(usize, usize), usize> = FxHashMap::default();
    let mut pairs = vec![(0usize, 0usize)];
    index.insert((0, 0), 0);
    let mut adj: Vec<Vec<usize>> = Vec::new();
    let mut marks: Vec<Vec<Marks>> = Vec::new();
    let mut i = 0;
    while i < pairs.len() {
        let (p, q) = pairs[i];
        let mut out = Vec::new();
        let mut ms = Vec::new();
        for ea in &a.edges[p] {
            for eb in &b.edges[q] {
                if bdd.and(ea.g, eb.g) == FALSE {
                    continue;
                }
                let next = pairs.len();
                let t = *index.entry((ea.t, eb.t)).or_insert(next);
                if t == next {
                    pairs.push((ea.t, eb.t));
                }
                out.push(t);
                ms.push(ea.m | eb.m << a.k);
            }
        }
        adj.push(out);
        marks.push(ms);
        i += 1;
    }
    let comp = tarjan(&adj);
    let count = comp.iter().copied().max().map_or(0, |m| m + 1);
    let mut seen: Vec<Option<Marks>> = vec![None; count];
    for (u, ts) in adj.iter().enumerate() {
        for (k, &t) in ts.iter().enumerate() {
            if comp[t] == comp[u] {
                *seen[comp[u]].get_or_insert(0) |= marks[u][k];
            }
        }
    }
    let k = a.k + b.k;
    let all = if k == 0 { 0 } else { u64::MAX >> (64 - k) };
    seen.iter().any(|s| s.is_some_and(|s| s & all == all))
}

impl Aut {
    /// Drops the acceptance sets that every edge inside an accepting SCC carries: an
    /// accepting run ends in one SCC, so such a set holds on it (the pieces of a split
    /// conjunction are built over the whole formula's sets, most of them trivial), except
    /// one that a cyclic non-accepting SCC misses where it would otherwise become
    /// accepting.
    /// Returns the sets kept, in their old numbering.
    pub(crate) fn drop_trivial_marks(&mut self) -> Vec<usize> {
        let comp = tarjan(&self.adjacency());
        let accepting = self.accepting_sccs(&comp);
        let count = comp.iter().copied().max().map_or(0, |m| m + 1);
        let mut seen: Vec<Option<Marks>> = vec![None; count];
        let mut always = self.all_marks();
        for (u, es) in self.edges.iter().enumerate() {
            for e in es {
                if comp[e.t] == comp[u] {
                    *seen[comp[u]].get_or_insert(0) |= e.m;
                    if accepting[comp[u]] {
                        always &= e.m;
                    }
                }
            }
        }
        // A cyclic non-accepting SCC that would carry every kept set keeps one of the
        // sets it misses.
        for (s, &acc) in seen.iter().zip(&accepting) {
            if let Some(s) = *s
                && !acc
                && s & !always == self.all_marks() & !always
            {
                let missing = self.all_marks() & !s;
                always &= !(missing & missing.wrapping_neg());
            }
        }
        let kept: Vec<usize> = (0..self.k).filter(|&m| always >> m & 1 == 0).collect();
        if always == 0 {
            return kept;
        }
        for es in &mut self.edges {
            for e in es.iter_mut() {
                e.m = kept
                    .iter()
                    .enumerate()
                    .fold(0, |acc, (i, &m)| acc | (e.m >> m & 1) << i);
            }
        }
        self.k = kept.len();
        kept
    }

    /// Merges the acceptance sets that exactly the same edges carry (`Inf(a) & Inf(b)`
    /// is then `Inf(a)`, as in Spot's acceptance simplification): after [`Aut::prune`]
    /// clears the marks outside accepting SCCs, a piece whose accepting SCCs carry all
    /// their sets on the same edges needs one. Returns, per set kept, the old sets it
    /// stands for.
    pub(crate) fn merge_equal_marks(&mut self) -> Vec<Vec<usize>> {
        let mut groups: Vec<Vec<usize>> = Vec::new();
        let mut by_edges: FxHashMap<Vec<(usize, usize)>, usize> = FxHashMap::default();
        for m in 0..self.k {
            let carriers: Vec<(usize, usize)> = self
                .edges
                .iter()
                .enumerate()
                .flat_map(|(u, es)| {
                    es.iter()
                        .enumerate()
                        .filter(move |(_, e)| e.m >> m & 1 == 1)
                        .map(move |(i, _)| (u, i))
                })
                .collect();
            match by_edges.get(&carriers) {
                Some(&g) => groups[g].push(m),
                None => {
                    by_edges.insert(carriers, groups.len());
                    groups.push(vec![m]);
                }
            }
        }
        if groups.len() < self.k {
            for es in &mut self.edges {
                for e in es.iter_mut() {
                    e.m = groups
                        .iter()
                        .enumerate()
                        .fold(0, |acc, (i, g)| acc | (e.m >> g[0] & 1) << i);
                }
            }
            self.k = groups.len();
        }
        groups
    }

    /// Whether every accepting SCC is a bottom SCC (no edge leaves it); after
    /// [`Aut::prune`], exactly when no accepting SCC reaches another one.
    fn accepting_sccs_are_bottom(&self, comp: &[usize], accepting: &[bool]) -> bool {
        self.edges
            .iter()
            .enumerate()
            .all(|(u, es)| !accepting[comp[u]] || es.iter().all(|e| comp[e.t] == comp[u]))
    }
}

/// The product of `a` with `s`, the automaton of a *suspendable* formula (one whose
/// language is insensitive to finite prefixes, `G F p`, `F G p`, …), accepting
/// `L(a) ∩ L(s)`; the marks of `s` follow those of `a` (`a.k + s.k <= 64`). Returns the
/// product and, per product state, its pair of states (`None`: `s` not running).
///
/// When every accepting SCC of `a` is a bottom SCC, `s` is *suspended* (Babiak, Badie,
/// Duret-Lutz, Křetínský & Strejček 2013): it only starts when `a` enters an accepting
/// SCC, which an accepting run of `a` does exactly once and never leaves; the word read
/// from there satisfies `s` iff the whole word does. It starts in a successor of its
/// initial state, on any letter: `s` ignores that letter too. Outside the accepting SCCs
/// the product is a copy of `a` (whose runs there are rejected anyway). Otherwise it is
/// the plain synchronous product. An automaton with no edge at its initial state
/// (`s` unsatisfiable) gives an empty product.
pub(crate) fn suspended_product(bdd: &mut Bdd, a: &Aut, s: &Aut) -> (Aut, Pairs) {
    let comp = tarjan(&a.adjacency());
    let accepting = a.accepting_sccs(&comp);
    let suspend = a.accepting_sccs_are_bottom(&comp, &accepting);
    let runs_s = |p: usize| !suspend || accepting[comp[p]];
    let mut starts: Vec<usize> = s
        .edges
        .first()
        .map_or_else(Vec::new, |es| es.iter().map(|e| e.t).collect());
    starts.sort_unstable();
    starts.dedup();
    let start = (0, runs_s(0).then_some(0));
    explore_pairs(bdd, a, a.k + s.k, start, |bdd, p, q, ea| match q {
        _ if !runs_s(ea.t) => vec![(ea.g, ea.m, None)],
        Some(q) if !suspend || comp[ea.t] == comp[p] => s.edges[q]
            .iter()
            .filter_map(|es| {
                let g = bdd.and(ea.g, es.g);
                (g != FALSE).then_some((g, ea.m | es.m << a.k, Some(es.t)))
            })
            .collect(),
        // Entering an accepting SCC: `s` starts on the rest of the word, and as
        // its language ignores a first letter, it may as well start in any
        // successor of its initial state (which is often a mere choice).
        _ => starts.iter().map(|&r| (ea.g, ea.m, Some(r))).collect(),
    })
}

/// The pairs `(state of a, state of s or None)` reachable from `start`, as an automaton
/// with `k` acceptance sets: `next(bdd, p, q, e)` gives, for the edge `e` of `a` leaving
/// `p` while `s` is in `q`, the product edges as (guard, marks, state of `s`). Returns
/// the automaton (parallel edges merged) and the pair of each of its states.
fn explore_pairs(
    bdd: &mut Bdd,
    a: &Aut,
    k: usize,
    start: (usize, Option<usize>),
    mut next: impl FnMut(&mut Bdd, usize, Option<usize>, &AEdge) -> Vec<(Ref, Marks, Option<usize>)>,
) -> (Aut, Pairs) {
    let mut index: FxHashMap<(usize, Option<usize>), usize> = FxHashMap::default();
    index.insert(start, 0);
    let mut pairs = vec![start];
    let mut edges: Vec<Vec<AEdge>> = Vec::new();
    let mut i = 0;
    while i < pairs.len() {
        let (p, q) = pairs[i];
        let mut out = Vec::new();
        for ea in &a.edges[p] {
            for (g, m, qt) in next(bdd, p, q, ea) {
                let key = (ea.t, qt);
                let fresh = pairs.len();
                let t = *index.entry(key).or_insert(fresh);
                if t == fresh {
                    pairs.push(key);
                }
                out.push(AEdge { g, m, t });
            }
        }
        Aut::merge_parallel(bdd, &mut out);
        edges.push(out);
        i += 1;
    }
    let n = pairs.len();
    (
        Aut {
            k,
            edges,
            origin: (0..n).map(|i| vec![i]).collect(),
        },
        pairs,
    )
}

impl Aut {
    /// Whether every state has an edge for every letter (a run never dies).
    pub(crate) fn is_complete(&self, bdd: &mut Bdd) -> bool {
        self.edges.iter().all(|es| {
            let mut cover = FALSE;
            for e in es {
                cover = bdd.or(cover, e.g);
            }
            cover == TRUE
        })
    }
}

/// The automaton of `L(a) ∪ L(s)` for `s` the automaton of a suspendable formula,
/// without a copy of `s` beside `a` (Babiak et al. 2013's suspension, for a
/// disjunction): `s` runs along `a` while `a` is in its initial SCC, where `s` alone
/// decides acceptance, and is dropped when `a` leaves it. Needs that `a`'s initial SCC is
/// not accepting and its initial state loops on every letter (so a run of `a` can stay
/// there on any word, while `s` checks it), and that `s` is complete (it cannot die
/// before `a` leaves); `None` otherwise. Marks and the returned pairs as in
/// [`suspended_product`].
pub(crate) fn suspended_union(bdd: &mut Bdd, a: &Aut, s: &Aut) -> Option<(Aut, Pairs)> {
    if a.len() == 0 || s.len() == 0 || a.k + s.k >= 64 {
        return None;
    }
    let comp = tarjan(&a.adjacency());
    let accepting = a.accepting_sccs(&comp);
    let c0 = comp[0];
    let mut self_loop = FALSE;
    for e in a.edges[0].iter().filter(|e| e.t == 0) {
        self_loop = bdd.or(self_loop, e.g);
    }
    if accepting[c0] || self_loop != TRUE || !s.is_complete(bdd) {
        return None;
    }
    let (all_a, all_s) = (a.all_marks(), s.all_marks() << a.k);
    let start = (0, Some(0));
    Some(explore_pairs(
        bdd,
        a,
        a.k + s.k,
        start,
        |bdd, _, q, ea| match q {
            Some(q) if comp[ea.t] == c0 => s.edges[q]
                .iter()
                .filter_map(|es| {
                    let g = bdd.and(ea.g, es.g);
                    (g != FALSE).then_some((g, all_a | es.m << a.k, Some(es.t)))
                })
                .collect(),
            _ => vec![(ea.g, ea.m | all_s, None)],
        },
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn edge(g: Ref, m: Marks, t: usize) -> AEdge {
        AEdge { g, m, t }
    }

    /// State 0 loops with set 0 only (a non-accepting SCC over two sets) and moves to
    /// state 1, which loops with both sets.
    fn two_sccs(bdd: &mut Bdd) -> Aut {
        let p = bdd.ithvar(0);
        Aut {
            k: 2,
            edges: vec![
                vec![edge(TRUE, 0b01, 0), edge(p, 0b11, 1)],
                vec![edge(TRUE, 0b11, 1)],
            ],
            origin: vec![vec![0], vec![1]],
        }
    }

    /// Random automata over 3 or 8 atoms: the truth-table and BDD readings of the
    /// guards give the same simulation relation.
    #[test]
    fn simulation_over_tables_and_bdds_agree() {
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut next = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            seed
        };
        for round in 0..128 {
            let atoms: u32 = if round % 2 == 0 { 3 } else { 8 };
            let mut bdd = Bdd::new();
            let n = 2 + (next() % 5) as usize;
            let edges: Vec<Vec<AEdge>> = (0..n)
                .map(|_| {
                    (0..1 + next() % 4)
                        .filter_map(|_| {
                            // A union of up to three random cubes.
                            let mut g = FALSE;
                            for _ in 0..1 + next() % 3 {
                                let lits: Vec<(u32, bool)> = (0..atoms)
                                    .filter_map(|v| match next() % 3 {
                                        0 => None,
                                        r => Some((v, r == 1)),
                                    })
                                    .collect();
                                let c = bdd.cube(&lits);
                                g = bdd.or(g, c);
                            }
                            (g != FALSE).then(|| edge(g, next() & 0b11, next() as usize % n))
                        })
                        .collect()
                })
                .collect();
            let aut = Aut {
                k: 2,
                edges,
                origin: (0..n).map(|q| vec![q]).collect(),
            };
            let mut tables = TableSets::new(&bdd, &aut).expect("at most 8 atoms");
            for (q, es) in aut.edges.iter().enumerate() {
                for (i, e) in es.iter().enumerate() {
                    for l in 0..1usize << atoms {
                        let bit = tables.tables[q][i][l / 64] >> (l % 64) & 1 == 1;
                        assert_eq!(bit, bdd.eval(e.g, |v| l >> v & 1 == 1), "letter {l}");
                    }
                }
            }
            let by_tables = simulation_over(&mut tables, &aut);
            let by_bdds = simulation_over(
                &mut BddSets {
                    bdd: &mut bdd,
                    aut: &aut,
                },
                &aut,
            );
            assert_eq!(by_tables, by_bdds);
        }
    }

    #[test]
    fn prune_clears_marks_outside_accepting_sccs() {
        let mut bdd = Bdd::new();
        let mut aut = two_sccs(&mut bdd);
        aut.prune();
        assert_eq!(aut.edges[0].iter().map(|e| e.m).collect::<Vec<_>>(), [0, 0]);
        assert_eq!(aut.edges[1][0].m, 0b11);
    }

    #[test]
    fn equal_marks_merge_and_different_ones_stay() {
        let mut bdd = Bdd::new();
        let mut aut = two_sccs(&mut bdd);
        // Set 0 and set 1 differ on the loop of state 0: both stay.
        assert_eq!(aut.clone().merge_equal_marks(), [vec![0], vec![1]]);
        aut.prune();
        // After pruning both sets sit on the same edge: one set stands for both.
        assert_eq!(aut.merge_equal_marks(), [vec![0, 1]]);
        assert_eq!(aut.k, 1);
        assert_eq!(aut.edges[1][0].m, 0b1);
        assert!(accepts(&bdd, &aut, &[], &[Letter::from_true_atoms([0])]));
        assert!(!accepts(&bdd, &aut, &[], &[Letter::from_true_atoms([])]));
    }
}
