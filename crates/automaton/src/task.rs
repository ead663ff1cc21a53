//! The task automaton: a deterministic, complete, minimal automaton over finite traces
//! that the planner follows (`docs/formulas.md`).
//!
//! # What "accepting" means
//!
//! A plan's trace is a non-empty finite word `w = w_0 … w_{n-1}` of letters (the atoms
//! true at each sampled instant, the first letter being the start pose). limp
//! reads it as the infinite word `w_0 … w_{n-2} · (w_{n-1})^ω` in which the robot rests
//! at its final pose forever. The task automaton accepts `w` **iff that lasso word
//! satisfies φ**: `is_accepting(run(w))`, where `run` starts in [`TaskAutomaton::initial`]
//! (before any letter) and takes one [`TaskAutomaton::step`] per letter. For a co-safe
//! formula this is the good-prefix reading; for a safety constraint (`G !x`) it means
//! the constraint held on every letter of the trace, the last one included.
//!
//! # Construction
//!
//! 1. Formula progression, symbolically: a state is a canonical BDD of pending
//!    obligations (module `expand`); its successors and their guards are read off
//!    the one-step expansion `T` by walking the paths of its atom levels (each path a
//!    cube of letters, so most guards need no BDD of their own; targets reached by
//!    several paths get their guard from `T`). The residual after reading `σ` is
//!    `prog(φ, σ)`.
//! 2. The "rest holds on `last^ω`" check: residual `r` reached by letter `σ` accepts iff
//!    `σ^ω ⊨ r`, a propositional condition on `σ` (temporal operators collapse on a
//!    constant word). Each state is therefore a pair (residual, accept bit).
//! 3. Hopcroft's partition refinement over symbolic letters (a splitter class splits
//!    every class by the letters leading into it) merges language-equivalent states:
//!    the result is the minimal complete DFA of the
//!    lasso-reading language. All states from which no accepting trace exists merge
//!    into the rejecting sink "violated"; the accepting state whose every transition
//!    loops or goes to "violated" is the sink "done" (for `F a & G !b`, "done" keeps the
//!    self-loop `!b`: `b` stays forbidden for the whole task).
//!
//! # Which formulas are tasks
//!
//! [`TaskAutomaton::new`] accepts positive boolean combinations of co-safe formulas
//! (literals, `&`, `|`, `X`, `F`, `U`, `M`), safety formulas (`G`, `R`, `W` over safety
//! parts) and triggered invariants `G(trigger -> co-safe)` such as `G(p -> (q U r))`.
//! Anything else (`G F a`, `F G a`, …) is reported as [`Error::UnsupportedTask`] naming
//! the offending subformula. [`TaskAutomaton::new_unchecked`] builds the automaton of
//! the lasso reading for any formula.

use crate::bdd::{FALSE, Ref, TRUE};
use crate::error::Error;
use crate::expand::Expander;
use crate::formula::{self, Fid, Node, Store};
use crate::guard::{Gd, Guard, GuardArena, GuardRange, Letter, encode, encoded_cubes};
use limp_ltl::Formula;
use std::collections::VecDeque;
use std::fmt::Display;

/// Index of a state of a [`TaskAutomaton`].
pub type StateId = usize;

/// One outgoing transition of a task-automaton state.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Transition {
    /// The state reached.
    pub target: StateId,
    /// The letters that take it (disjoint from the state's other guards).
    pub guard: Guard,
}

/// One state of a [`TaskAutomaton`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TaskState {
    /// Whether a trace ending in this state is accepted (see the module docs).
    pub accepting: bool,
    /// The residual obligation (what is left of φ), in Spot syntax.
    pub residual: String,
    /// Outgoing transitions, one per target, self-loop included; the guards partition
    /// the letters (the automaton is complete and deterministic).
    pub transitions: Vec<Transition>,
}

/// The deterministic task automaton of a formula (see the module docs).
#[derive(Debug, Clone)]
pub struct TaskAutomaton<A> {
    atoms: Vec<A>,
    formula: String,
    states: Vec<TaskState>,
    violated: Option<StateId>,
    done: Option<StateId>,
    appearance: Vec<usize>,
}

impl<A: Clone + Ord + Display> TaskAutomaton<A> {
    /// Builds the task automaton of `f`, which must be a task (co-safe goal plus safety
    /// constraints, see the module docs).
    ///
    /// # Errors
    /// [`Error::UnsupportedTask`] naming the offending subformula.
    pub fn new(f: &Formula<A>) -> Result<Self, Error> {
        let atoms = formula::alphabet(&[f]);
        let mut store = Store::new();
        let root = formula::intern(&mut store, f, false, &atoms);
        let name = |i: u32| atoms[i as usize].to_string();
        if let Some((part, reason)) = unsupported_part(&store, root) {
            return Err(Error::UnsupportedTask {
                part: store.to_text(part, &name),
                reason: reason.to_string(),
            });
        }
        let appearance = formula::appearance_order(f, &atoms);
        Ok(Self::build(atoms, store, root, appearance))
    }

    /// Builds the automaton of the lasso reading for any formula, skipping the task
    /// check (a finite trace is accepted iff `trace · last^ω` satisfies `f`).
    pub fn new_unchecked(f: &Formula<A>) -> Self {
        let atoms = formula::alphabet(&[f]);
        let mut store = Store::new();
        let root = formula::intern(&mut store, f, false, &atoms);
        let appearance = formula::appearance_order(f, &atoms);
        Self::build(atoms, store, root, appearance)
    }

    fn build(atoms: Vec<A>, store: Store, root: Fid, appearance: Vec<usize>) -> Self {
        let n_atoms = u32::try_from(atoms.len()).expect("invariant: fewer than 2^32 atoms");
        let text = store.to_text(root, &|i| atoms[i as usize].to_string());
        let mut exp = Expander::new(store, &[root], n_atoms, false);
        let mut raw = explore(&mut exp, root);
        let min = minimize(&mut exp, &mut raw);
        let name = |i: u32| atoms[i as usize].to_string();
        let mut arena = std::mem::take(&mut raw.lits);
        // Each list is freed as soon as it is converted, so that the next ones reuse
        // its memory (here and below).
        let mut ranges: Vec<Vec<(GuardRange, usize)>> = min
            .edges
            .into_iter()
            .map(|es| {
                es.into_iter()
                    .map(|(t, g)| (arena.range(&mut exp.bdd, g), t))
                    .collect()
            })
            .collect();
        // Residual texts in the order of `min` (the order in which the store interns
        // the state formulas).
        let mut residuals: Vec<String> = min
            .residual
            .iter()
            .map(|&res| {
                let rf = exp.state_formula(res);
                exp.store.to_text(rf, &name)
            })
            .collect();
        let rank = progress_order(&ranges, &arena, min.dead);
        let frozen = arena.freeze();
        let mut by_rank = vec![0; rank.len()];
        for (q, &r) in rank.iter().enumerate() {
            by_rank[r] = q;
        }
        // Per state, `rank of target << 32 | edge index`, sorted: transitions by target.
        let mut sorted: Vec<u64> = Vec::new();
        let states: Vec<TaskState> = by_rank
            .iter()
            .map(|&q| {
                let es = std::mem::take(&mut ranges[q]);
                sorted.clear();
                sorted.extend(
                    es.iter()
                        .enumerate()
                        .map(|(i, &(_, t))| u64::from(id32(rank[t])) << 32 | u64::from(id32(i))),
                );
                sorted.sort_unstable();
                TaskState {
                    accepting: min.accepting[q],
                    residual: std::mem::take(&mut residuals[q]),
                    transitions: sorted
                        .iter()
                        .map(|&key| {
                            #[allow(clippy::cast_possible_truncation, reason = "packed halves")]
                            let (target, i) = ((key >> 32) as usize, key as u32 as usize);
                            Transition {
                                target,
                                guard: frozen.guard(es[i].0),
                            }
                        })
                        .collect(),
                }
            })
            .collect();
        let violated = min.dead.map(|d| rank[d]);
        let done = (0..states.len()).find(|&q| {
            states[q].accepting
                && states[q]
                    .transitions
                    .iter()
                    .all(|t| t.target == q || Some(t.target) == violated)
        });
        Self {
            atoms,
            formula: text,
            states,
            violated,
            done,
            appearance,
        }
    }
}

impl<A> TaskAutomaton<A> {
    /// The atoms, in index order (guards and letters refer to these indices).
    pub fn atoms(&self) -> &[A] {
        &self.atoms
    }

    /// The index of `atom`, if the formula mentions it.
    pub fn atom_index(&self, atom: &A) -> Option<usize>
    where
        A: Ord,
    {
        self.atoms.binary_search(atom).ok()
    }

    /// The atom indices in order of first appearance in the input formula.
    pub fn appearance(&self) -> &[usize] {
        &self.appearance
    }

    /// The formula after pre-simplification (NNF), in Spot syntax.
    pub fn formula(&self) -> &str {
        &self.formula
    }

    /// The initial state (before the first letter). Always 0.
    pub fn initial(&self) -> StateId {
        0
    }

    /// All states, indexed by [`StateId`], numbered in breadth-first order.
    pub fn states(&self) -> &[TaskState] {
        &self.states
    }

    /// Number of states.
    pub fn state_count(&self) -> usize {
        self.states.len()
    }

    /// Number of transitions (self-loops included).
    pub fn transition_count(&self) -> usize {
        self.states.iter().map(|s| s.transitions.len()).sum()
    }

    /// The outgoing transitions of `q` (self-loop included).
    pub fn transitions(&self, q: StateId) -> &[Transition] {
        &self.states[q].transitions
    }

    /// The outgoing transitions of `q` other than its self-loop.
    pub fn successors(&self, q: StateId) -> impl Iterator<Item = &Transition> {
        self.states[q]
            .transitions
            .iter()
            .filter(move |t| t.target != q)
    }

    /// What must stay true while travelling in `q`: the guard of its self-loop
    /// (`false` if every letter leaves `q`).
    pub fn self_loop_guard(&self, q: StateId) -> Guard {
        self.states[q]
            .transitions
            .iter()
            .find(|t| t.target == q)
            .map_or_else(Guard::never, |t| t.guard.clone())
    }

    /// The guard of the transition `from -> to` (`false` if there is none).
    pub fn guard(&self, from: StateId, to: StateId) -> Guard {
        self.states[from]
            .transitions
            .iter()
            .find(|t| t.target == to)
            .map_or_else(Guard::never, |t| t.guard.clone())
    }

    /// The letter in which exactly the atoms satisfying `holds` are true.
    pub fn letter(&self, holds: impl Fn(&A) -> bool) -> Letter {
        Letter::from_true_atoms((0..self.atoms.len()).filter(|&i| holds(&self.atoms[i])))
    }

    /// The state reached from `q` on `letter`.
    pub fn step(&self, q: StateId, letter: &Letter) -> StateId {
        self.states[q]
            .transitions
            .iter()
            .find(|t| t.guard.holds(letter))
            .map_or(q, |t| t.target)
    }

    /// The state reached from the initial state after `trace`.
    pub fn run<'a>(&self, trace: impl IntoIterator<Item = &'a Letter>) -> StateId {
        trace
            .into_iter()
            .fold(self.initial(), |q, l| self.step(q, l))
    }

    /// Whether the finite `trace` is accepted (the lasso reading, see the module docs).
    pub fn accepts<'a>(&self, trace: impl IntoIterator<Item = &'a Letter>) -> bool {
        self.is_accepting(self.run(trace))
    }

    /// Whether a trace ending in `q` is accepted.
    pub fn is_accepting(&self, q: StateId) -> bool {
        self.states[q].accepting
    }

    /// Whether `q` is the rejecting sink: no continuation can be accepted any more.
    pub fn is_violated(&self, q: StateId) -> bool {
        self.violated == Some(q)
    }

    /// Whether `q` is the accepting sink "done": the goal is reached and only the
    /// persistent constraints (its self-loop guard) remain.
    pub fn is_done(&self, q: StateId) -> bool {
        self.done == Some(q)
    }

    /// The rejecting sink "violated", if reachable.
    pub fn violated(&self) -> Option<StateId> {
        self.violated
    }

    /// The accepting sink "done", if there is one.
    pub fn done(&self) -> Option<StateId> {
        self.done
    }
}

/// The new number of each state: the order in which Dijkstra's algorithm settles
/// them from the initial state under the default path cost
/// ([`crate::paths::subgoal_cost`]), the rejecting sink `dead` last: along the
/// preferred accepting path, state numbers increase. `edges[q]` lists `(guard, target)`.
fn progress_order(
    edges: &[Vec<(GuardRange, usize)>],
    arena: &GuardArena,
    dead: Option<StateId>,
) -> Vec<usize> {
    use std::cmp::Reverse;
    let n = edges.len();
    let mut rank = vec![usize::MAX; n];
    let mut dist = vec![f64::INFINITY; n];
    let mut heap = std::collections::BinaryHeap::new();
    dist[0] = 0.0;
    heap.push((Reverse(OrdF64(0.0)), Reverse(0usize)));
    let mut next = 0;
    while let Some((Reverse(OrdF64(d)), Reverse(q))) = heap.pop() {
        if rank[q] != usize::MAX || d > dist[q] {
            continue;
        }
        rank[q] = next;
        next += 1;
        for &(g, t) in &edges[q] {
            if Some(t) == dead || rank[t] != usize::MAX {
                continue;
            }
            let nd = d + crate::paths::cost_of_cubes(encoded_cubes(arena.words(g)));
            if nd < dist[t] {
                dist[t] = nd;
                heap.push((Reverse(OrdF64(nd)), Reverse(t)));
            }
        }
    }
    for r in rank.iter_mut() {
        if *r == usize::MAX {
            *r = next;
            next += 1;
        }
    }
    rank
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct OrdF64(f64);
impl Eq for OrdF64 {}
impl PartialOrd for OrdF64 {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for OrdF64 {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&other.0)
    }
}

/// The explored (unminimised) automaton.
struct Raw {
    /// Residual BDD of each state; state 0 is initial.
    residual: Vec<Ref>,
    accepting: Vec<bool>,
    /// Per state, `(guard, target)`, targets distinct.
    edges: Vec<Vec<(Gd, usize)>>,
    /// The literals of the cube guards.
    lits: GuardArena,
}

/// Most letter-paths enumerated for one state before falling back to the memoised
/// BDD split (the paths of a BDD can be exponentially more than its nodes).
const PATH_BUDGET: usize = 1 << 16;

/// Explores the reachable (residual, accept bit) pairs.
///
/// The successors of a residual `s` are read off `T = compose(s)` by enumerating the
/// paths through its atom levels: each path is a cube of letters (the variables it
/// tests), ending in the successor residual. The accept bit of a successor `r` reached
/// by letter `σ` is `σ ∈ lasso_guard(r)`; the path is extended only by the variables
/// that this guard tests and the path leaves open. Paths that reach the same
/// (residual, bit) are joined with a BDD union; a lone path is the guard itself, so the
/// common case builds no BDD node per edge.
fn explore(exp: &mut Expander, root: Fid) -> Raw {
    let n_atoms = exp.n_atoms;
    let init = exp.lift(root);
    // The raw id of each (residual, bit), indexed by the residual's BDD node (node ids
    // are dense), and the state whose edges a residual's other bit shares.
    let mut index: Vec<[u32; 2]> = Vec::new();
    let mut by_residual: Vec<u32> = Vec::new();
    let mut raw = Raw {
        residual: vec![init],
        accepting: vec![false],
        edges: Vec::new(),
        lits: GuardArena::default(),
    };
    dense(&mut index, init, [NONE; 2])[0] = 0;
    let mut walker = PathWalker {
        path: Vec::new(),
        assign: vec![0; n_atoms as usize],
        leaves: Vec::new(),
        repeated: Vec::new(),
        seen: Vec::new(),
        walk: 0,
        budget: PATH_BUDGET,
        n_atoms,
    };
    // Per raw target, the index of its edge in the state being expanded (+ stamp).
    let mut slot: Vec<(usize, usize)> = vec![(usize::MAX, 0)];
    let mut q = 0;
    while q < raw.residual.len() {
        let s = raw.residual[q];
        let other = dense(&mut by_residual, s, NONE);
        if *other != NONE {
            let e = raw.edges[*other as usize].clone();
            raw.edges.push(e);
            q += 1;
            continue;
        }
        *other = id32(q);
        let t = exp.compose(s);
        walker.start(exp.bdd.node_count());
        let complete = walker.walk(exp, &mut raw.lits, t);
        let mut edges: Vec<(Gd, usize)> = Vec::new();
        // Targets reached by several paths: their guards are recomputed below.
        let mut multi: Vec<usize> = Vec::new();
        let mut add = |raw: &mut Raw,
                       slot: &mut Vec<(usize, usize)>,
                       edges: &mut Vec<(Gd, usize)>,
                       g: Gd,
                       succ: Ref,
                       bit: bool| {
            let next = raw.residual.len();
            let cell = &mut dense(&mut index, succ, [NONE; 2])[usize::from(bit)];
            if *cell == NONE {
                *cell = id32(next);
                raw.residual.push(succ);
                raw.accepting.push(bit);
                slot.push((usize::MAX, 0));
            }
            let id = *cell as usize;
            if slot[id].0 == q {
                multi.push(slot[id].1);
            } else {
                slot[id] = (q, edges.len());
                edges.push((g, id));
            }
        };
        if complete {
            for &(g, succ, bit) in &walker.leaves {
                add(&mut raw, &mut slot, &mut edges, g, succ, bit);
            }
            for &(succ, bit) in &walker.repeated {
                let id = index[succ as usize][usize::from(bit)] as usize;
                multi.push(slot[id].1);
            }
        } else {
            // Too many paths: split `T` symbolically.
            let split = exp.split(t, n_atoms);
            for &(g, succ) in split.iter() {
                let acc = exp.lasso_guard(succ);
                let g1 = exp.bdd.and(g, acc);
                let g0 = exp.bdd.diff(g, acc);
                for (gb, bit) in [(g1, true), (g0, false)] {
                    if gb != FALSE {
                        let gd = raw.lits.of_bdd(&exp.bdd, gb);
                        add(&mut raw, &mut slot, &mut edges, gd, succ, bit);
                    }
                }
            }
            exp.clear_split_memo();
        }
        multi.sort_unstable();
        multi.dedup();
        for &k in &multi {
            let target = edges[k].1;
            let (succ, bit) = (raw.residual[target], raw.accepting[target]);
            let mut g = exp.reach(t, n_atoms, succ);
            let acc = exp.lasso_guard(succ);
            g = if bit {
                exp.bdd.and(g, acc)
            } else {
                exp.bdd.diff(g, acc)
            };
            edges[k].0 = raw.lits.of_bdd(&exp.bdd, g);
        }
        raw.edges.push(edges);
        q += 1;
    }
    raw
}

/// "No entry" in the dense per-node tables of [`explore`].
const NONE: u32 = u32::MAX;

/// The entry of node `r` in a dense per-node table, grown with `empty` entries.
fn dense<T: Copy>(table: &mut Vec<T>, r: Ref, empty: T) -> &mut T {
    let i = r as usize;
    if i >= table.len() {
        table.resize((i + 1).max(2 * table.len()), empty);
    }
    &mut table[i]
}

fn id32(i: usize) -> u32 {
    u32::try_from(i).expect("invariant: fewer than 2^32 states")
}

/// Enumerates the letter-paths of one expansion `T` (see [`explore`]).
struct PathWalker {
    /// The encoded literals of the current path, in the order they were chosen.
    path: Vec<u32>,
    /// Per atom: 0 free, 1 false, 2 true on the current path.
    assign: Vec<u8>,
    /// `(cube, successor, bit)` for the first path to each target, cubes stored in the
    /// arena.
    leaves: Vec<(Gd, Ref, bool)>,
    /// The targets `(successor, bit)` reached by more than one path (their guard is
    /// not a cube, so no cube is stored for their other paths).
    repeated: Vec<(Ref, bool)>,
    /// Per node of `T` and bit: `walk << 1` when the current walk reached it, `| 1`
    /// when more than once.
    seen: Vec<[u64; 2]>,
    /// Number of the current walk (from 1).
    walk: u64,
    budget: usize,
    n_atoms: u32,
}

impl PathWalker {
    /// Prepares a new walk of an expansion whose nodes are below `nodes`.
    fn start(&mut self, nodes: usize) {
        self.leaves.clear();
        self.repeated.clear();
        self.budget = PATH_BUDGET;
        self.walk += 1;
        if self.seen.len() < nodes {
            self.seen.resize(nodes.max(2 * self.seen.len()), [0; 2]);
        }
    }

    /// Walks the atom levels of `t`; `false` when the budget ran out.
    fn walk(&mut self, exp: &mut Expander, out: &mut GuardArena, t: Ref) -> bool {
        match exp.bdd.var(t) {
            Some(v) if v < self.n_atoms => {
                for (child, value) in [(exp.bdd.lo(t), false), (exp.bdd.hi(t), true)] {
                    if self.known_repeated(exp, child) {
                        // One more path to a target whose guard is recomputed anyway.
                        if self.budget == 0 {
                            return false;
                        }
                        self.budget -= 1;
                        continue;
                    }
                    self.branch(v, value);
                    let ok = self.walk(exp, out, child);
                    self.unbranch(v);
                    if !ok {
                        return false;
                    }
                }
                true
            }
            _ => {
                let acc = exp.lasso_guard(t);
                self.bit(exp, out, acc, t, false)
            }
        }
    }

    /// Whether `t` is a successor (below the atom levels) whose accept bit is the same
    /// on every letter and which this walk already reached by more than one path.
    fn known_repeated(&mut self, exp: &mut Expander, t: Ref) -> bool {
        if exp.bdd.var(t).is_some_and(|v| v < self.n_atoms) {
            return false;
        }
        let acc = exp.lasso_guard(t);
        acc <= TRUE && self.seen[t as usize][usize::from(acc == TRUE)] == self.walk << 1 | 1
    }

    /// Resolves the accept bit of successor `succ` on the current path.
    fn bit(
        &mut self,
        exp: &Expander,
        out: &mut GuardArena,
        mut acc: Ref,
        succ: Ref,
        extended: bool,
    ) -> bool {
        loop {
            match acc {
                FALSE | TRUE => {
                    if self.budget == 0 {
                        return false;
                    }
                    self.budget -= 1;
                    let bit = acc == TRUE;
                    let seen = &mut self.seen[succ as usize][usize::from(bit)];
                    if *seen >> 1 == self.walk {
                        if *seen & 1 == 0 {
                            *seen |= 1;
                            self.repeated.push((succ, bit));
                        }
                        return true;
                    }
                    *seen = self.walk << 1;
                    let len = u32::try_from(self.path.len()).expect("invariant: short path");
                    out.data.push(len);
                    let start = out.data.len();
                    out.data.extend_from_slice(&self.path);
                    if extended {
                        out.data[start..].sort_unstable();
                    }
                    let start = u32::try_from(start).expect("invariant: fewer than 2^32 words");
                    self.leaves.push((Gd::cube(start, len), succ, bit));
                    return true;
                }
                _ => {
                    let v = exp.bdd.var(acc).expect("invariant: non-terminal");
                    match self.assign[v as usize] {
                        1 => acc = exp.bdd.lo(acc),
                        2 => acc = exp.bdd.hi(acc),
                        _ => {
                            let (lo, hi) = (exp.bdd.lo(acc), exp.bdd.hi(acc));
                            self.branch(v, false);
                            let ok = self.bit(exp, out, lo, succ, true);
                            self.unbranch(v);
                            if !ok {
                                return false;
                            }
                            self.branch(v, true);
                            let ok = self.bit(exp, out, hi, succ, true);
                            self.unbranch(v);
                            return ok;
                        }
                    }
                }
            }
        }
    }

    fn branch(&mut self, v: u32, value: bool) {
        self.path.push(encode(v, value));
        self.assign[v as usize] = 1 + u8::from(value);
    }

    fn unbranch(&mut self, v: u32) {
        self.path.pop();
        self.assign[v as usize] = 0;
    }
}

struct Minimal {
    /// The rejecting sink (no accepting state reachable), if any.
    dead: Option<usize>,
    residual: Vec<Ref>,
    accepting: Vec<bool>,
    /// Per state, `(target, guard)`.
    edges: Vec<Vec<(usize, Gd)>>,
}

/// Hopcroft partition refinement over symbolic letters, then the quotient numbered
/// breadth-first from the initial state, with edges merged per target.
///
/// A splitter `S` (a block) splits every block by `g_q(S)`, the letters that take `q`
/// into `S` (canonical, `false` when no edge enters `S`). Two states are equivalent
/// iff `g_q(C) = g_q'(C)` for every class `C` of the final partition, so the fixpoint
/// is the coarsest bisimulation, i.e. the minimal DFA. As in Hopcroft's algorithm,
/// when a block that is not waiting splits, all its parts but the largest are queued:
/// `g_q(B \ B1) = g_q(B) & !g_q(B1)` makes the last part redundant. Only edges into
/// the splitter are touched, so the large unions of guards that a Moore round builds
/// for coarse classes are never formed.
fn minimize(exp: &mut Expander, raw: &mut Raw) -> Minimal {
    let class = hopcroft(&mut exp.bdd, &raw.accepting, &raw.edges, &mut raw.lits);
    let count = class.iter().copied().max().map_or(0, |m| m + 1);
    let n = raw.residual.len();
    let mut rep = vec![usize::MAX; count];
    for q in (0..n).rev() {
        rep[class[q]] = q;
    }
    // The edges of each class (those of its representative), merged per target class.
    let mut sig_edges: Vec<Vec<(usize, Gd)>> = Vec::with_capacity(count);
    // Per target class: the class whose edges are being merged, and the edge's position.
    let mut slot: Vec<(usize, usize)> = vec![(usize::MAX, 0); count];
    for (c, &q) in rep.iter().enumerate() {
        let mut merged: Vec<(usize, Gd)> = Vec::with_capacity(raw.edges[q].len());
        for &(g, t) in &raw.edges[q] {
            let tc = class[t];
            if slot[tc].0 == c {
                let k = slot[tc].1;
                merged[k].1 = raw.lits.or(&mut exp.bdd, merged[k].1, g);
            } else {
                slot[tc] = (c, merged.len());
                merged.push((tc, g));
            }
        }
        sig_edges.push(merged);
    }
    // The raw edges are no longer needed: free them for what is built next.
    raw.edges = Vec::new();
    // Number classes breadth-first from the initial state's class (the targets of a
    // class in increasing class number), the dead class (the rejecting sink, from
    // which no accepting class is reachable) last.
    let mut alive = vec![false; count];
    let mut preds = vec![Vec::new(); count];
    for (c, es) in sig_edges.iter().enumerate() {
        for &(t, _) in es {
            preds[t].push(c);
        }
    }
    let mut stack: Vec<usize> = (0..count).filter(|&c| raw.accepting[rep[c]]).collect();
    for &c in &stack {
        alive[c] = true;
    }
    while let Some(c) = stack.pop() {
        for &p in &preds[c] {
            if !alive[p] {
                alive[p] = true;
                stack.push(p);
            }
        }
    }
    let mut order = vec![usize::MAX; count];
    let mut queue = VecDeque::from([class[0]]);
    let mut assigned = 1;
    order[class[0]] = 0;
    let mut seq = Vec::with_capacity(count);
    let mut dead = None;
    let mut fresh: Vec<usize> = Vec::new();
    while let Some(c) = queue.pop_front() {
        seq.push(c);
        fresh.clear();
        for &(t, _) in &sig_edges[c] {
            if order[t] == usize::MAX {
                if !alive[t] && t != class[0] {
                    dead = Some(t);
                    continue;
                }
                // Numbered below, once the new targets are sorted.
                order[t] = 0;
                fresh.push(t);
            }
        }
        fresh.sort_unstable();
        for &t in &fresh {
            order[t] = assigned;
            assigned += 1;
            queue.push_back(t);
        }
    }
    if let Some(d) = dead {
        order[d] = assigned;
        seq.push(d);
    }
    let mut m = Minimal {
        dead: if alive[class[0]] {
            dead.map(|_| seq.len() - 1)
        } else {
            Some(0)
        },
        residual: Vec::new(),
        accepting: Vec::new(),
        edges: Vec::new(),
    };
    for &c in &seq {
        let q = rep[c];
        m.residual.push(raw.residual[q]);
        m.accepting.push(raw.accepting[q]);
        let mut es = std::mem::take(&mut sig_edges[c]);
        for e in &mut es {
            e.0 = order[e.0];
        }
        m.edges.push(es);
    }
    m
}

/// The coarsest stable partition of a complete deterministic automaton (see
/// [`minimize`]): a class id per state, classes numbered from 0. `edges[q]` lists
/// `(guard, target)` with distinct targets and guards partitioning the letters.
pub(crate) fn hopcroft(
    bdd: &mut crate::bdd::Bdd,
    accepting: &[bool],
    edges: &[Vec<(Gd, usize)>],
    lits: &mut GuardArena,
) -> Vec<usize> {
    let n = accepting.len();
    // Predecessor edges, compressed rows.
    let mut start = vec![0usize; n + 1];
    for es in edges {
        for &(_, t) in es {
            start[t + 1] += 1;
        }
    }
    for i in 0..n {
        start[i + 1] += start[i];
    }
    let mut fill = start.clone();
    let mut preds: Vec<(u32, Gd)> = vec![(0, Gd::bdd(FALSE)); start[n]];
    for (q, es) in edges.iter().enumerate() {
        let qq = u32::try_from(q).expect("invariant: fewer than 2^32 states");
        for &(g, t) in es {
            preds[fill[t]] = (qq, g);
            fill[t] += 1;
        }
    }
    // The partition: block of each state, members of each block, position in it.
    let mut block = vec![0usize; n];
    let mut members: Vec<Vec<usize>> = Vec::new();
    let mut pos = vec![0usize; n];
    let (acc, rej): (Vec<usize>, Vec<usize>) = (0..n).partition(|&q| accepting[q]);
    for part in [acc, rej] {
        if part.is_empty() {
            continue;
        }
        let b = members.len();
        for (i, &q) in part.iter().enumerate() {
            block[q] = b;
            pos[q] = i;
        }
        members.push(part);
    }
    let mut waiting: Vec<usize> = Vec::new();
    let mut in_waiting: Vec<bool> = vec![false; members.len()];
    if members.len() == 2 {
        let smaller = usize::from(members[1].len() < members[0].len());
        waiting.push(smaller);
        in_waiting[smaller] = true;
    }
    let mut into: Vec<Option<Gd>> = vec![None; n];
    let mut touched: Vec<usize> = Vec::new();
    let mut splitter: Vec<usize> = Vec::new();
    let mut groups: Vec<(usize, usize)> = Vec::new();
    let mut sizes: Vec<(usize, usize)> = Vec::new();
    while let Some(s) = waiting.pop() {
        if members.len() == n {
            // Every block is a single state: nothing is left to split.
            break;
        }
        in_waiting[s] = false;
        splitter.clear();
        splitter.extend_from_slice(&members[s]);
        for &t in &splitter {
            for &(q, g) in &preds[start[t]..start[t + 1]] {
                let q = q as usize;
                into[q] = Some(match into[q] {
                    None => {
                        touched.push(q);
                        g
                    }
                    Some(old) => lits.or(bdd, old, g),
                });
            }
        }
        {
            let lits = &*lits;
            let key = |q: usize| into[q].expect("invariant: touched");
            touched.sort_unstable_by(|&x, &y| {
                block[x]
                    .cmp(&block[y])
                    .then_with(|| lits.cmp(key(x), key(y)))
            });
        }
        let mut i = 0;
        while i < touched.len() {
            let b = block[touched[i]];
            let mut j = i;
            while j < touched.len() && block[touched[j]] == b {
                j += 1;
            }
            // Groups of equal `into` within touched[i..j].
            groups.clear();
            let mut k = i;
            while k < j {
                let gk = into[touched[k]].expect("invariant: touched");
                let mut l = k + 1;
                while l < j
                    && lits
                        .cmp(into[touched[l]].expect("invariant: touched"), gk)
                        .is_eq()
                {
                    l += 1;
                }
                groups.push((k, l));
                k = l;
            }
            let untouched = members[b].len() - (j - i);
            if groups.len() > 1 || untouched > 0 {
                // The part that keeps id `b`: the untouched rest, or else the largest group.
                let keep = if untouched > 0 {
                    None
                } else {
                    groups
                        .iter()
                        .enumerate()
                        .max_by_key(|(_, (k, l))| l - k)
                        .map(|(gi, _)| gi)
                };
                sizes.clear();
                sizes.push((untouched, b));
                for (gi, &(k, l)) in groups.iter().enumerate() {
                    if Some(gi) == keep {
                        sizes[0] = (l - k, b);
                        continue;
                    }
                    let nb = members.len();
                    let mut part = Vec::with_capacity(l - k);
                    for &q in &touched[k..l] {
                        // Remove q from block b (swap-remove, fixing positions).
                        let p = pos[q];
                        let last = members[b].pop().expect("invariant: q is a member");
                        if last != q {
                            members[b][p] = last;
                            pos[last] = p;
                        }
                        block[q] = nb;
                        pos[q] = part.len();
                        part.push(q);
                    }
                    sizes.push((part.len(), nb));
                    members.push(part);
                    in_waiting.push(false);
                }
                if in_waiting[b] {
                    for &(_, nb) in &sizes[1..] {
                        waiting.push(nb);
                        in_waiting[nb] = true;
                    }
                } else {
                    let largest = sizes
                        .iter()
                        .max_by_key(|(size, _)| *size)
                        .map(|&(_, id)| id);
                    for &(_, id) in sizes.iter() {
                        if Some(id) != largest {
                            waiting.push(id);
                            in_waiting[id] = true;
                        }
                    }
                }
            }
            i = j;
        }
        for &q in &touched {
            into[q] = None;
        }
        touched.clear();
    }
    block
}

/// The first subformula (in the boolean skeleton of `f`) that makes it not a task.
fn unsupported_part(store: &Store, f: Fid) -> Option<(Fid, &'static str)> {
    if store.is_cosafe(f) || store.is_safety(f) {
        return None;
    }
    match store.node(f) {
        Node::And(cs) | Node::Or(cs) => cs.iter().find_map(|&c| unsupported_part(store, c)),
        Node::Globally(a) => {
            if invariant_body_ok(store, *a) {
                None
            } else if matches!(store.node(*a), Node::Finally(_)) {
                Some((
                    f,
                    "a recurrence (G F): it asks for something infinitely often, which no finite plan completes",
                ))
            } else {
                Some((
                    f,
                    "an invariant whose body is neither safety nor `trigger -> co-safe`",
                ))
            }
        }
        Node::Finally(a) if matches!(store.node(*a), Node::Globally(_)) => Some((
            f,
            "a persistence (F G): it asks for something to hold forever from some point on",
        )),
        _ => Some((
            f,
            "neither co-safe (F, U, M, X) nor a safety invariant (G, R, W)",
        )),
    }
}

/// Whether `G a` is a supported invariant: `a` is safety, a conjunction of supported
/// bodies, or a disjunction with a propositional trigger whose other parts are co-safe
/// or safety (`!p | (q U r)`).
fn invariant_body_ok(store: &Store, a: Fid) -> bool {
    if store.is_safety(a) {
        return true;
    }
    match store.node(a) {
        Node::And(cs) => cs.iter().all(|&c| invariant_body_ok(store, c)),
        Node::Or(cs) => {
            cs.iter().any(|&c| store.is_propositional(c))
                && cs.iter().all(|&c| store.is_cosafe(c) || store.is_safety(c))
        }
        _ => false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use limp_ltl::{BinaryOp, UnaryOp};

    fn p(name: &str) -> Formula<String> {
        Formula::Atom(name.to_string())
    }
    fn f(x: Formula<String>) -> Formula<String> {
        Formula::Unary(UnaryOp::Finally, Box::new(x))
    }
    fn g(x: Formula<String>) -> Formula<String> {
        Formula::Unary(UnaryOp::Globally, Box::new(x))
    }
    fn not(x: Formula<String>) -> Formula<String> {
        Formula::Unary(UnaryOp::Not, Box::new(x))
    }
    fn and(a: Formula<String>, b: Formula<String>) -> Formula<String> {
        Formula::Binary(BinaryOp::And, Box::new(a), Box::new(b))
    }
    fn letter(t: &TaskAutomaton<String>, names: &[&str]) -> Letter {
        Letter::from_true_atoms(
            names
                .iter()
                .map(|n| t.atom_index(&(*n).to_string()).unwrap()),
        )
    }

    #[test]
    fn sequence_has_n_plus_one_states() {
        // F(a & F(b & F c)): 4 states, a chain with "done" at the end, no violation.
        let phi = f(and(p("a"), f(and(p("b"), f(p("c"))))));
        let t = TaskAutomaton::new(&phi).unwrap();
        assert_eq!(t.state_count(), 4);
        assert!(t.violated().is_none());
        let done = t.done().unwrap();
        assert!(t.is_accepting(done) && t.self_loop_guard(done).is_true());
        let q1 = t.step(0, &letter(&t, &["a"]));
        assert_eq!(t.guard(0, q1).to_text(|i| t.atoms()[i].clone()), "a & !b");
        assert!(t.accepts(&[letter(&t, &["a"]), letter(&t, &["b"]), letter(&t, &["c"])]));
        assert!(!t.accepts(&[letter(&t, &["a"]), letter(&t, &["c"])]));
        assert!(t.accepts(&[letter(&t, &["a", "b", "c"])]));
    }

    #[test]
    fn persistent_constraint_persists() {
        // F a & G !b: b stays forbidden after a is reached.
        let phi = and(f(p("a")), g(not(p("b"))));
        let t = TaskAutomaton::new(&phi).unwrap();
        assert_eq!(t.state_count(), 3);
        let a = letter(&t, &["a"]);
        let b = letter(&t, &["b"]);
        let none = Letter::empty();
        let done = t.step(0, &a);
        assert!(t.is_done(done) && t.is_accepting(done));
        assert_eq!(
            t.self_loop_guard(done).to_text(|i| t.atoms()[i].clone()),
            "!b"
        );
        let v = t.step(done, &b);
        assert!(t.is_violated(v));
        assert!(!t.accepts(&[a.clone(), none.clone(), b.clone()]));
        assert!(t.accepts(&[none.clone(), a.clone(), none]));
        assert!(!t.accepts(&[b, a]));
    }

    #[test]
    fn and_f_is_exponential_and_minimal() {
        let mut phi = f(p("a"));
        for x in ["b", "c", "d"] {
            phi = and(phi, f(p(x)));
        }
        let t = TaskAutomaton::new(&phi).unwrap();
        assert_eq!(t.state_count(), 16);
    }

    #[test]
    fn recurrence_is_rejected_with_the_part_named() {
        let phi = and(f(p("a")), g(f(p("b"))));
        match TaskAutomaton::new(&phi) {
            Err(Error::UnsupportedTask { part, .. }) => assert_eq!(part, "GFb"),
            other => panic!("expected an error, got {other:?}"),
        }
        // Triggered invariants are fine: G(p -> (q U r)) & F s.
        let until = Formula::Binary(BinaryOp::Until, Box::new(p("q")), Box::new(p("r")));
        let trig = g(Formula::Binary(
            BinaryOp::Implies,
            Box::new(p("p")),
            Box::new(until),
        ));
        assert!(TaskAutomaton::new(&and(trig, f(p("s")))).is_ok());
    }
}
