//! Symbolic one-step expansion of formulas (the tableau rule of Couvreur's FM
//! translation, as in Spot's `ltl2tgba_fm`), shared by the TGBA and the task automaton.
//!
//! A *state* is a BDD over "obligation" variables `N[f]`, one per non-boolean subformula
//! `f` of the input (literals, `X`, `F`, `G`, `U`, `R`, `W`, `M` nodes): the state stands
//! for the boolean combination of those formulas. Because BDDs are canonical, two states
//! are equal exactly when their obligations are propositionally equivalent.
//!
//! The expansion `e(f)` of a formula is a BDD over the atoms (what must hold now), the
//! promise variables `P[f]` (one per eventuality, only for the TGBA) and the obligation
//! variables (what must hold from the next step on):
//!
//! ```text
//! e(a U b) = e(b) | (e(a) & P[a U b] & N[a U b])     e(F a) = e(a) | (P[F a] & N[F a])
//! e(a R b) = e(b) & (e(a) | N[a R b])                e(G a) = e(a) & N[G a]
//! e(a W b) = e(b) | (e(a) & N[a W b])                e(X a) = lift(a)
//! e(a M b) = e(b) & (e(a) | (P[a M b] & N[a M b]))
//! ```
//!
//! where `lift(a)` is `a` with its non-boolean subformulas replaced by their `N`
//! variables. The successors of a state `S` are read off `T = S[N[f] := e(f)]`: the
//! variable order puts atoms first, then promises, then obligations, so each path through
//! the atom (and promise) levels of `T` ends in a node that *is* the successor state.

#![allow(
    dead_code,
    reason = "promise variables are used by the TGBA construction, landing next"
)]

use crate::bdd::{Bdd, FALSE, Lit, Ref, TRUE};
use crate::formula::{Fid, Node, Store};
use rustc_hash::FxHashMap;
use std::rc::Rc;

/// A list of `(guard, successor)` pairs sorted by successor, successors distinct.
pub(crate) type Split = Rc<Vec<(Ref, Ref)>>;

/// A list of cubes (the prime implicants of a function) stored in the expander: the
/// cube descriptors `prime_cubes[start..end]`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Primes {
    start: u32,
    end: u32,
}

/// An empty entry of a dense per-node memo.
const NO_MEMO: Ref = Ref::MAX;

/// The expansion engine for one input formula.
#[derive(Debug)]
pub(crate) struct Expander {
    pub(crate) store: Store,
    pub(crate) bdd: Bdd,
    /// Number of atoms: BDD variables `0..n_atoms`.
    pub(crate) n_atoms: u32,
    /// First promise variable.
    pub(crate) promise_base: u32,
    /// First obligation variable (`promise_base + number of promises`).
    pub(crate) next_base: u32,
    /// Formula of each obligation variable (`next_base + i`).
    obligations: Vec<Fid>,
    obligation_var: FxHashMap<Fid, u32>,
    /// Eventuality of each promise variable (`promise_base + i`).
    pub(crate) promises: Vec<Fid>,
    promise_var: FxHashMap<Fid, u32>,
    expansion: FxHashMap<Fid, Ref>,
    lasso: FxHashMap<Fid, Ref>,
    compose_memo: FxHashMap<Ref, Ref>,
    /// `lasso_guard` of each node (`NO_MEMO` when not computed), by node id.
    lasso_memo: Vec<Ref>,
    split_memo: FxHashMap<(Ref, u32), Split>,
    /// Per node of `T`: the target of the [`Expander::reach`] call that last computed
    /// it (`NO_MEMO`: none) and the result (a lossy memo: one target per node).
    reach_memo: Vec<(Ref, Ref)>,
    primes_memo: FxHashMap<Ref, Primes>,
    /// The cubes of the prime lists, as ranges of `prime_lits`.
    prime_cubes: Vec<(usize, usize)>,
    prime_lits: Vec<Lit>,
    /// Syntactic implication between leaves (built on first use).
    implied_by: Option<Vec<Vec<bool>>>,
}

impl Expander {
    /// Prepares the expansion of the formulas `roots` (all sharing `store`), over
    /// `n_atoms` atoms, with promise variables when `with_promises`.
    pub(crate) fn new(store: Store, roots: &[Fid], n_atoms: u32, with_promises: bool) -> Self {
        let mut leaves = Vec::new();
        let mut eventualities = Vec::new();
        let mut seen = rustc_hash::FxHashSet::default();
        for &r in roots {
            collect(&store, r, &mut seen, &mut leaves, &mut eventualities);
        }
        let promise_base = n_atoms;
        let n_promises = if with_promises {
            eventualities.len()
        } else {
            0
        };
        let next_base = promise_base + u32::try_from(n_promises).expect("invariant: few promises");
        let obligation_var = leaves
            .iter()
            .enumerate()
            .map(|(i, &f)| {
                (
                    f,
                    next_base + u32::try_from(i).expect("invariant: few leaves"),
                )
            })
            .collect();
        let (promises, promise_var) = if with_promises {
            let pv = eventualities
                .iter()
                .enumerate()
                .map(|(i, &f)| {
                    (
                        f,
                        promise_base + u32::try_from(i).expect("invariant: few promises"),
                    )
                })
                .collect();
            (eventualities, pv)
        } else {
            (Vec::new(), FxHashMap::default())
        };
        Self {
            store,
            bdd: Bdd::new(),
            n_atoms,
            promise_base,
            next_base,
            obligations: leaves,
            obligation_var,
            promises,
            promise_var,
            expansion: FxHashMap::default(),
            lasso: FxHashMap::default(),
            compose_memo: FxHashMap::default(),
            lasso_memo: Vec::new(),
            split_memo: FxHashMap::default(),
            reach_memo: Vec::new(),
            implied_by: None,
            primes_memo: FxHashMap::default(),
            prime_cubes: Vec::new(),
            prime_lits: Vec::new(),
        }
    }

    /// Number of eventualities (acceptance sets of the TGBA).
    pub(crate) fn promise_count(&self) -> usize {
        self.promises.len()
    }

    /// The formula of obligation variable `var`.
    pub(crate) fn obligation(&self, var: u32) -> Fid {
        self.obligations[(var - self.next_base) as usize]
    }

    /// `lift(f)`: the state standing for formula `f`.
    pub(crate) fn lift(&mut self, f: Fid) -> Ref {
        match self.store.node(f).clone() {
            Node::True => TRUE,
            Node::False => FALSE,
            Node::And(cs) => {
                let mut r = TRUE;
                for c in cs.iter() {
                    let x = self.lift(*c);
                    r = self.bdd.and(r, x);
                }
                r
            }
            Node::Or(cs) => {
                let mut r = FALSE;
                for c in cs.iter() {
                    let x = self.lift(*c);
                    r = self.bdd.or(r, x);
                }
                r
            }
            _ => {
                let v = self.obligation_var[&f];
                self.bdd.ithvar(v)
            }
        }
    }

    /// `e(f)`, memoised.
    fn expand(&mut self, f: Fid) -> Ref {
        if let Some(&r) = self.expansion.get(&f) {
            return r;
        }
        let r = match self.store.node(f).clone() {
            Node::True => TRUE,
            Node::False => FALSE,
            Node::Lit(a, pos) => self.bdd.literal(a, pos),
            Node::And(cs) => {
                let mut r = TRUE;
                for c in cs.iter() {
                    let x = self.expand(*c);
                    r = self.bdd.and(r, x);
                }
                r
            }
            Node::Or(cs) => {
                let mut r = FALSE;
                for c in cs.iter() {
                    let x = self.expand(*c);
                    r = self.bdd.or(r, x);
                }
                r
            }
            Node::Next(a) => self.lift(a),
            Node::Finally(a) => {
                let now = self.expand(a);
                let later = self.postpone(f);
                self.bdd.or(now, later)
            }
            Node::Globally(a) => {
                let now = self.expand(a);
                let n = self.next_var(f);
                self.bdd.and(now, n)
            }
            Node::Until(a, b) => {
                let eb = self.expand(b);
                let ea = self.expand(a);
                let later = self.postpone(f);
                let keep = self.bdd.and(ea, later);
                self.bdd.or(eb, keep)
            }
            Node::Release(a, b) => {
                let eb = self.expand(b);
                let ea = self.expand(a);
                let n = self.next_var(f);
                let either = self.bdd.or(ea, n);
                self.bdd.and(eb, either)
            }
            Node::WeakUntil(a, b) => {
                let eb = self.expand(b);
                let ea = self.expand(a);
                let n = self.next_var(f);
                let keep = self.bdd.and(ea, n);
                self.bdd.or(eb, keep)
            }
            Node::StrongRelease(a, b) => {
                let eb = self.expand(b);
                let ea = self.expand(a);
                let later = self.postpone(f);
                let either = self.bdd.or(ea, later);
                self.bdd.and(eb, either)
            }
        };
        self.expansion.insert(f, r);
        r
    }

    fn next_var(&mut self, f: Fid) -> Ref {
        let v = self.obligation_var[&f];
        self.bdd.ithvar(v)
    }

    /// `P[f] & N[f]` (just `N[f]` without promises).
    fn postpone(&mut self, f: Fid) -> Ref {
        let n = self.next_var(f);
        match self.promise_var.get(&f) {
            Some(&p) => {
                let pv = self.bdd.ithvar(p);
                self.bdd.and(pv, n)
            }
            None => n,
        }
    }

    /// `T = S[N[f] := e(f)]`: the one-step expansion of state `s`.
    pub(crate) fn compose(&mut self, s: Ref) -> Ref {
        if s <= TRUE {
            return s;
        }
        if let Some(&r) = self.compose_memo.get(&s) {
            return r;
        }
        let var = self.bdd.var(s).expect("invariant: non-terminal");
        let (lo, hi) = (self.bdd.lo(s), self.bdd.hi(s));
        let f = self.obligation(var);
        let ef = self.expand(f);
        let clo = self.compose(lo);
        let chi = self.compose(hi);
        let r = self.bdd.ite(ef, chi, clo);
        self.compose_memo.insert(s, r);
        r
    }

    /// The letters `σ` such that state `s` holds on the constant word `σ^ω`.
    ///
    /// On a constant word every temporal operator collapses: `X a`, `F a`, `G a` are
    /// `a`; `a U b` and `a R b` are `b`; `a W b` is `a | b`; `a M b` is `a & b`.
    pub(crate) fn lasso_guard(&mut self, s: Ref) -> Ref {
        if s <= TRUE {
            return s;
        }
        if let Some(&r) = self.lasso_memo.get(s as usize)
            && r != NO_MEMO
        {
            return r;
        }
        let var = self.bdd.var(s).expect("invariant: non-terminal");
        let (lo, hi) = (self.bdd.lo(s), self.bdd.hi(s));
        let f = self.obligation(var);
        let lf = self.lasso_formula(f);
        let llo = self.lasso_guard(lo);
        let lhi = self.lasso_guard(hi);
        let r = self.bdd.ite(lf, lhi, llo);
        let i = s as usize;
        if i >= self.lasso_memo.len() {
            let len = (i + 1).max(2 * self.lasso_memo.len());
            self.lasso_memo.resize(len, NO_MEMO);
        }
        self.lasso_memo[i] = r;
        r
    }

    fn lasso_formula(&mut self, f: Fid) -> Ref {
        if let Some(&r) = self.lasso.get(&f) {
            return r;
        }
        let r = match self.store.node(f).clone() {
            Node::True => TRUE,
            Node::False => FALSE,
            Node::Lit(a, pos) => self.bdd.literal(a, pos),
            Node::And(cs) => {
                let mut r = TRUE;
                for c in cs.iter() {
                    let x = self.lasso_formula(*c);
                    r = self.bdd.and(r, x);
                }
                r
            }
            Node::Or(cs) => {
                let mut r = FALSE;
                for c in cs.iter() {
                    let x = self.lasso_formula(*c);
                    r = self.bdd.or(r, x);
                }
                r
            }
            Node::Next(a) | Node::Finally(a) | Node::Globally(a) => self.lasso_formula(a),
            Node::Until(_, b) | Node::Release(_, b) => self.lasso_formula(b),
            Node::WeakUntil(a, b) => {
                let x = self.lasso_formula(a);
                let y = self.lasso_formula(b);
                self.bdd.or(x, y)
            }
            Node::StrongRelease(a, b) => {
                let x = self.lasso_formula(a);
                let y = self.lasso_formula(b);
                self.bdd.and(x, y)
            }
        };
        self.lasso.insert(f, r);
        r
    }

    /// Splits `t` at variable `boundary`: the pairs `(guard over variables < boundary,
    /// node at or below the boundary)`, sorted by node, guards disjoint and covering.
    pub(crate) fn split(&mut self, t: Ref, boundary: u32) -> Split {
        match self.bdd.var(t) {
            None => return Rc::new(vec![(TRUE, t)]),
            Some(v) if v >= boundary => return Rc::new(vec![(TRUE, t)]),
            Some(_) => {}
        }
        if let Some(r) = self.split_memo.get(&(t, boundary)) {
            return Rc::clone(r);
        }
        let var = self.bdd.var(t).expect("invariant: non-terminal");
        let lo = self.split(self.bdd.lo(t), boundary);
        let hi = self.split(self.bdd.hi(t), boundary);
        // Merge join on the successor: the guard of a successor reached on both sides
        // is `mk(var, g_lo, g_hi)`, on one side only `mk(var, g, FALSE)` or its mirror.
        let mut out = Vec::with_capacity(lo.len().max(hi.len()));
        let (mut i, mut j) = (0, 0);
        while i < lo.len() || j < hi.len() {
            let take_lo = j == hi.len() || (i < lo.len() && lo[i].1 <= hi[j].1);
            let take_hi = i == lo.len() || (j < hi.len() && hi[j].1 <= lo[i].1);
            let (glo, ghi, s) = match (take_lo, take_hi) {
                (true, true) => {
                    let r = (lo[i].0, hi[j].0, lo[i].1);
                    i += 1;
                    j += 1;
                    r
                }
                (true, false) => {
                    let r = (lo[i].0, FALSE, lo[i].1);
                    i += 1;
                    r
                }
                _ => {
                    let r = (FALSE, hi[j].0, hi[j].1);
                    j += 1;
                    r
                }
            };
            let g = self.bdd.node_with(var, glo, ghi);
            out.push((g, s));
        }
        let r = Rc::new(out);
        self.split_memo.insert((t, boundary), Rc::clone(&r));
        r
    }

    /// The letters (variables below `boundary`) on which `t` leads to the node `target`
    /// at or below the boundary: the guard of `target` in [`Expander::split`], for one
    /// target only.
    pub(crate) fn reach(&mut self, t: Ref, boundary: u32, target: Ref) -> Ref {
        let nodes = self.bdd.node_count();
        if self.reach_memo.len() < nodes {
            self.reach_memo.resize(nodes, (NO_MEMO, FALSE));
        }
        self.reach_rec(t, boundary, target)
    }

    /// [`Expander::reach`] below `t` (an existing node).
    fn reach_rec(&mut self, t: Ref, boundary: u32, target: Ref) -> Ref {
        match self.bdd.var(t) {
            Some(v) if v < boundary => {
                let (memo_target, r) = self.reach_memo[t as usize];
                if memo_target == target {
                    return r;
                }
                let lo = self.reach_rec(self.bdd.lo(t), boundary, target);
                let hi = self.reach_rec(self.bdd.hi(t), boundary, target);
                let r = self.bdd.node_with(v, lo, hi);
                self.reach_memo[t as usize] = (target, r);
                r
            }
            _ => {
                if t == target {
                    TRUE
                } else {
                    FALSE
                }
            }
        }
    }

    /// Simplifies the transitions of one expansion, each `(promises, conjunction of
    /// obligations, letters)`, by cheap syntactic implication between obligations: an
    /// obligation implied by another of the same conjunction is dropped (`Gp & GFp` is
    /// `Gp`), and a transition loses the letters on which another one dominates it
    /// (no more promises and a target its own target implies: with `Gp | (Gp & Fq)`
    /// only `Gp` remains).
    pub(crate) fn simplify_guarded(
        &mut self,
        items: Vec<(Vec<u32>, Vec<Lit>, Ref)>,
    ) -> Vec<(Vec<u32>, Vec<Lit>, Ref)> {
        if self.implied_by.is_none() {
            let table = self.implication_table();
            self.implied_by = Some(table);
        }
        let imp = self.implied_by.as_ref().expect("invariant: just built");
        let base = self.next_base;
        let ix = |v: u32| (v - base) as usize;
        let implies = |f: u32, g: u32| !imp.is_empty() && imp[ix(f)][ix(g)];
        // Drop obligations implied inside a conjunction, then merge equal keys.
        let mut keyed: FxHashMap<(Vec<u32>, Vec<Lit>), Ref> = FxHashMap::default();
        let mut order: Vec<(Vec<u32>, Vec<Lit>)> = Vec::new();
        for (p, c, g) in items {
            let c2: Vec<Lit> = c
                .iter()
                .copied()
                .filter(|&(g, pos)| {
                    !pos || !c
                        .iter()
                        .any(|&(f, fp)| fp && f != g && implies(f, g) && !(implies(g, f) && g < f))
                })
                .collect();
            let key = (p, c2);
            match keyed.get_mut(&key) {
                Some(r) => *r = self.bdd.or(*r, g),
                None => {
                    keyed.insert(key.clone(), g);
                    order.push(key);
                }
            }
        }
        let items: Vec<(Vec<u32>, Vec<Lit>, Ref)> = order
            .into_iter()
            .map(|k| {
                let g = keyed[&k];
                (k.0, k.1, g)
            })
            .collect();
        let stronger = |c: &[Lit], d: &[Lit]| {
            d.iter().all(|&(g, gp)| {
                c.iter()
                    .any(|&(f, fp)| f == g && fp == gp || (fp && gp && implies(f, g)))
            })
        };
        let subset = |a: &[u32], b: &[u32]| a.iter().all(|x| b.contains(x));
        let dominates = |d: &(Vec<u32>, Vec<Lit>, Ref), c: &(Vec<u32>, Vec<Lit>, Ref)| {
            subset(&d.0, &c.0) && stronger(&c.1, &d.1)
        };
        // The pairwise dominance test is quadratic: skipped on very wide states
        // (`Fp1 & … & Fp12` has 4096 transitions per state, none dominated).
        if items.len() > 256 {
            return items;
        }
        let mut out = Vec::with_capacity(items.len());
        for (i, c) in items.iter().enumerate() {
            let mut dom = FALSE;
            for (j, d) in items.iter().enumerate() {
                if j != i
                    && dominates(d, c)
                    && (!dominates(c, d) || j < i)
                    && self.bdd.intersects(c.2, d.2)
                {
                    dom = self.bdd.or(dom, d.2);
                }
            }
            let g = if dom == FALSE {
                c.2
            } else {
                self.bdd.diff(c.2, dom)
            };
            if g != FALSE {
                out.push((c.0.clone(), c.1.clone(), g));
            }
        }
        out
    }

    /// The transitive closure of the syntactic implications between leaves (`[i][j]`:
    /// leaf `i` implies leaf `j`); empty beyond 512 leaves.
    fn implication_table(&mut self) -> Vec<Vec<bool>> {
        let n = self.obligations.len();
        let mut imp = vec![vec![false; n]; n];
        if n <= 512 {
            let mut memo = FxHashMap::default();
            for (i, row) in imp.iter_mut().enumerate() {
                for (j, cell) in row.iter_mut().enumerate() {
                    *cell = i != j
                        && implies(
                            &self.store,
                            self.obligations[i],
                            self.obligations[j],
                            &mut memo,
                        );
                }
            }
            // Transitive closure (Warshall).
            for k in 0..n {
                let row_k = imp[k].clone();
                for (i, row) in imp.iter_mut().enumerate() {
                    if row[k] {
                        for (j, cell) in row.iter_mut().enumerate() {
                            if row_k[j] && i != j {
                                *cell = true;
                            }
                        }
                    }
                }
            }
        }
        if n > 512 {
            return Vec::new();
        }
        imp
    }

    /// The prime implicants of a monotone (positive) function, memoised: for
    /// `f = !x & f0 | x & f1` (so `f0 <= f1`), the primes of `f0` and `x & p` for each
    /// prime `p` of `f1` that does not imply `f0`. Read them with
    /// [`Expander::primes`].
    pub(crate) fn monotone_primes(&mut self, f: Ref) -> Primes {
        if let Some(&r) = self.primes_memo.get(&f) {
            return r;
        }
        let start = match f {
            FALSE => self.prime_cubes.len(),
            TRUE => {
                let at = self.prime_lits.len();
                self.prime_cubes.push((at, at));
                self.prime_cubes.len() - 1
            }
            _ => {
                let var = self.bdd.var(f).expect("invariant: non-terminal");
                let (f0, f1) = (self.bdd.lo(f), self.bdd.hi(f));
                let p0 = self.monotone_primes(f0);
                let p1 = self.monotone_primes(f1);
                let start = self.prime_cubes.len();
                self.prime_cubes
                    .extend_from_within(p0.start as usize..p0.end as usize);
                for i in p1.start as usize..p1.end as usize {
                    let (s, e) = self.prime_cubes[i];
                    let p = &self.prime_lits[s..e];
                    if !self.bdd.eval(f0, |v| p.iter().any(|&(w, _)| w == v)) {
                        let at = self.prime_lits.len();
                        self.prime_lits.push((var, true));
                        self.prime_lits.extend_from_within(s..e);
                        self.prime_cubes.push((at, self.prime_lits.len()));
                    }
                }
                start
            }
        };
        let r = Primes {
            start: u32::try_from(start).expect("invariant: fewer than 2^32 prime cubes"),
            end: u32::try_from(self.prime_cubes.len())
                .expect("invariant: fewer than 2^32 prime cubes"),
        };
        self.primes_memo.insert(f, r);
        r
    }

    /// The cubes of a list returned by [`Expander::monotone_primes`].
    pub(crate) fn primes(&self, p: Primes) -> impl Iterator<Item = &[Lit]> + '_ {
        self.prime_cubes[p.start as usize..p.end as usize]
            .iter()
            .map(|&(s, e)| &self.prime_lits[s..e])
    }

    /// Drops the split memo (it can grow large on wide automata).
    pub(crate) fn clear_split_memo(&mut self) {
        self.split_memo.clear();
    }

    /// The state `s` printed as a formula (an irredundant sum of products of its
    /// obligations).
    pub(crate) fn state_formula(&mut self, s: Ref) -> Fid {
        let cubes = self.bdd.isop(s);
        let mut disjuncts = Vec::with_capacity(cubes.len());
        for cube in cubes {
            let mut conj = Vec::with_capacity(cube.len());
            for (v, pos) in cube {
                let f = self.obligation(v);
                // States are monotone in their obligations; a negative literal cannot
                // occur, but print it faithfully if it ever does.
                conj.push(if pos { f } else { self.store.negation(f) });
            }
            disjuncts.push(self.store.and(conj));
        }
        self.store.or(disjuncts)
    }
}

/// Cheap syntactic implication `f ⇒ g` (Somenzi & Bloem's rules, as in Spot's
/// `syntactic_implication`): sound, not complete.
pub(crate) fn implies(
    store: &Store,
    f: Fid,
    g: Fid,
    memo: &mut FxHashMap<(Fid, Fid), bool>,
) -> bool {
    if f == g || g == Store::TRUE || f == Store::FALSE {
        return true;
    }
    if let Some(&r) = memo.get(&(f, g)) {
        return r;
    }
    // Provisional answer for cycles through the memo.
    memo.insert((f, g), false);
    let r = implies_rules(store, f, g, memo);
    memo.insert((f, g), r);
    r
}

fn implies_rules(store: &Store, f: Fid, g: Fid, memo: &mut FxHashMap<(Fid, Fid), bool>) -> bool {
    let (nf, ng) = (store.node(f).clone(), store.node(g).clone());
    // Decompose the right side first where it is a plain boolean.
    match &ng {
        Node::And(cs) => return cs.iter().all(|&c| implies(store, f, c, memo)),
        Node::Or(cs) if cs.iter().any(|&c| implies(store, f, c, memo)) => return true,
        _ => {}
    }
    match &nf {
        Node::Or(cs) => return cs.iter().all(|&c| implies(store, c, g, memo)),
        Node::And(cs) if cs.iter().any(|&c| implies(store, c, g, memo)) => return true,
        _ => {}
    }
    // G a ⇒ a, G a ⇒ X G a and friends: G a ⇒ g when a ⇒ g.
    if let Node::Globally(a) = nf
        && implies(store, a, g, memo)
    {
        return true;
    }
    match (nf, ng) {
        (_, Node::Finally(b)) => {
            implies(store, f, b, memo)
                || matches!(store.node(f), Node::Finally(a) if implies(store, *a, b, memo))
                || matches!(store.node(f), Node::Until(_, a) if implies(store, *a, b, memo))
                || matches!(store.node(f), Node::StrongRelease(x, y) if implies(store, *x, b, memo) && implies(store, *y, b, memo))
        }
        (Node::Globally(a), Node::Globally(b)) => implies(store, a, b, memo),
        (Node::Finally(a), Node::Globally(b)) => {
            // F G x ⇒ G F y when x ⇒ y.
            matches!((store.node(a), store.node(b)), (Node::Globally(x), Node::Finally(y)) if implies(store, *x, *y, memo))
        }
        (Node::Globally(a), Node::Release(_, b)) | (Node::Globally(a), Node::WeakUntil(b, _)) => {
            implies(store, a, b, memo)
        }
        (_, Node::Until(a, b)) => {
            implies(store, f, b, memo)
                || matches!(store.node(f), Node::Until(c, d) if implies(store, *c, a, memo) && implies(store, *d, b, memo))
        }
        (_, Node::WeakUntil(a, b)) => {
            implies(store, f, b, memo)
                || matches!(store.node(f), Node::WeakUntil(c, d) | Node::Until(c, d) if implies(store, *c, a, memo) && implies(store, *d, b, memo))
        }
        (_, Node::Release(a, b)) => {
            // f ⇒ a & b suffices; so does f = c R d with c ⇒ a, d ⇒ b.
            (implies(store, f, a, memo) && implies(store, f, b, memo))
                || matches!(store.node(f), Node::Release(c, d) | Node::StrongRelease(c, d) if implies(store, *c, a, memo) && implies(store, *d, b, memo))
        }
        (_, Node::StrongRelease(a, b)) => implies(store, f, a, memo) && implies(store, f, b, memo),
        (Node::Next(a), Node::Next(b)) => implies(store, a, b, memo),
        _ => false,
    }
}

/// The number of eventualities of `root` (its acceptance sets): they come first in the
/// promise variables of an [`Expander`] whose first root is `root`.
pub(crate) fn eventuality_count(store: &Store, root: Fid) -> usize {
    let mut seen = rustc_hash::FxHashSet::default();
    let (mut leaves, mut eventualities) = (Vec::new(), Vec::new());
    collect(store, root, &mut seen, &mut leaves, &mut eventualities);
    eventualities.len()
}

/// Collects the non-boolean subformulas (obligation leaves) in DFS order and the
/// eventualities (`F`, `U`, `M`).
fn collect(
    store: &Store,
    f: Fid,
    seen: &mut rustc_hash::FxHashSet<Fid>,
    leaves: &mut Vec<Fid>,
    eventualities: &mut Vec<Fid>,
) {
    if !seen.insert(f) {
        return;
    }
    let node = store.node(f).clone();
    match &node {
        Node::True | Node::False => return,
        Node::And(_) | Node::Or(_) => {}
        _ => leaves.push(f),
    }
    if matches!(
        node,
        Node::Finally(_) | Node::Until(..) | Node::StrongRelease(..)
    ) {
        eventualities.push(f);
    }
    match node {
        Node::True | Node::False | Node::Lit(..) => {}
        Node::And(cs) | Node::Or(cs) => {
            for c in cs.iter() {
                collect(store, *c, seen, leaves, eventualities);
            }
        }
        Node::Next(a) | Node::Finally(a) | Node::Globally(a) => {
            collect(store, a, seen, leaves, eventualities)
        }
        Node::Until(a, b)
        | Node::Release(a, b)
        | Node::WeakUntil(a, b)
        | Node::StrongRelease(a, b) => {
            collect(store, a, seen, leaves, eventualities);
            collect(store, b, seen, leaves, eventualities);
        }
    }
}
