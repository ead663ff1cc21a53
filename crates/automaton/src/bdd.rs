//! A small reduced ordered binary decision diagram (ROBDD) package.
//!
//! Guards (sets of letters over the atoms) and automaton states (sets of pending
//! obligations) are both represented as BDDs, as in Spot's translator: two guards or two
//! states are equal exactly when their node ids are equal. Variables are ordered by index
//! (variable 0 is at the top). Nodes are never freed: a manager lives as long as one
//! construction.
//!
//! Operations: `and`, `or`, `not`, `ite`, evaluation on a letter, one satisfying
//! assignment, and the Minato–Morreale irredundant sum-of-products (ISOP) used to print
//! guards.

#![allow(
    dead_code,
    reason = "parts used only by the TGBA construction, landing next"
)]

use rustc_hash::FxHashMap;

/// A BDD node id inside one [`Bdd`] manager. `FALSE` and `TRUE` are the terminals.
pub(crate) type Ref = u32;

/// The constant false.
pub(crate) const FALSE: Ref = 0;
/// The constant true.
pub(crate) const TRUE: Ref = 1;

const TERMINAL_VAR: u32 = u32::MAX;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
struct Node {
    var: u32,
    lo: Ref,
    hi: Ref,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
enum Op {
    And = 0,
    Or = 1,
    Not = 2,
    Ite = 3,
}

/// A lossy, direct-mapped operation cache (as in BuDDy/CUDD): constant memory, a
/// collision overwrites the old entry. Keys are `(op, a, b, c)`.
#[derive(Debug, Clone)]
struct OpCache {
    keys: Vec<[u32; 4]>,
    values: Vec<Ref>,
    mask: usize,
}

impl OpCache {
    fn new(log2: u32) -> Self {
        let size = 1usize << log2;
        Self {
            keys: vec![[u32::MAX; 4]; size],
            values: vec![0; size],
            mask: size - 1,
        }
    }

    fn slot(&self, key: &[u32; 4]) -> usize {
        let h = (u64::from(key[0]))
            .wrapping_mul(0x9E37_79B9_7F4A_7C15)
            .wrapping_add(u64::from(key[1]).wrapping_mul(0xC2B2_AE3D_27D4_EB4F))
            .wrapping_add(u64::from(key[2]).wrapping_mul(0x1656_67B1_9E37_79F9))
            .wrapping_add(u64::from(key[3]).wrapping_mul(0x27D4_EB2F_1656_67C5));
        #[allow(clippy::cast_possible_truncation, reason = "hash bits")]
        let h = (h >> 17) as usize;
        h & self.mask
    }

    fn get(&self, key: [u32; 4]) -> Option<Ref> {
        let i = self.slot(&key);
        (self.keys[i] == key).then(|| self.values[i])
    }

    fn put(&mut self, key: [u32; 4], value: Ref) {
        let i = self.slot(&key);
        self.keys[i] = key;
        self.values[i] = value;
    }

    fn clear(&mut self) {
        self.keys.iter_mut().for_each(|k| *k = [u32::MAX; 4]);
    }

    /// Doubles the table when the node count outgrows it (up to 2^24 entries).
    fn grow_for(&mut self, nodes: usize) {
        if nodes > self.keys.len() && self.keys.len() < (1 << 24) {
            let log2 = (self.keys.len() * 2).trailing_zeros();
            *self = Self::new(log2);
        }
    }
}

/// The working memory of one ISOP computation: cubes as ranges of `lits`, and the
/// memo from `(lower, upper)` to the cover and the range of its cubes.
#[derive(Debug, Default)]
struct IsopScratch {
    lits: Vec<Lit>,
    cubes: Vec<(usize, usize)>,
    memo: FxHashMap<(Ref, Ref), (Ref, usize, usize)>,
}

/// One literal of a cube: variable index and polarity.
pub(crate) type Lit = (u32, bool);

/// A BDD manager: the node table, the unique table and the operation caches.
#[derive(Debug, Clone)]
pub(crate) struct Bdd {
    nodes: Vec<Node>,
    unique: FxHashMap<Node, Ref>,
    cache: OpCache,
}

impl Default for Bdd {
    fn default() -> Self {
        Self::new()
    }
}

impl Bdd {
    /// An empty manager holding only the two terminals.
    pub(crate) fn new() -> Self {
        let terminal = |v| Node {
            var: TERMINAL_VAR,
            lo: v,
            hi: v,
        };
        Self {
            nodes: vec![terminal(FALSE), terminal(TRUE)],
            unique: FxHashMap::default(),
            cache: OpCache::new(12),
        }
    }

    /// Number of nodes allocated so far (terminals included).
    pub(crate) fn node_count(&self) -> usize {
        self.nodes.len()
    }

    /// The top variable of `f`, or `None` for a terminal.
    pub(crate) fn var(&self, f: Ref) -> Option<u32> {
        let v = self.nodes[f as usize].var;
        (v != TERMINAL_VAR).then_some(v)
    }

    fn level(&self, f: Ref) -> u32 {
        self.nodes[f as usize].var
    }

    /// The else-child (variable false) of a non-terminal node.
    pub(crate) fn lo(&self, f: Ref) -> Ref {
        self.nodes[f as usize].lo
    }

    /// The then-child (variable true) of a non-terminal node.
    pub(crate) fn hi(&self, f: Ref) -> Ref {
        self.nodes[f as usize].hi
    }

    fn mk(&mut self, var: u32, lo: Ref, hi: Ref) -> Ref {
        if lo == hi {
            return lo;
        }
        let node = Node { var, lo, hi };
        if let Some(&r) = self.unique.get(&node) {
            return r;
        }
        let r = Ref::try_from(self.nodes.len()).expect("invariant: fewer than 2^32 BDD nodes");
        self.nodes.push(node);
        self.unique.insert(node, r);
        if self.nodes.len().is_power_of_two() {
            self.cache.grow_for(self.nodes.len());
        }
        r
    }

    /// The node `var ? hi : lo`; `var` must be above every variable of `lo` and `hi`.
    pub(crate) fn node_with(&mut self, var: u32, lo: Ref, hi: Ref) -> Ref {
        debug_assert!(self.level(lo) > var && self.level(hi) > var);
        self.mk(var, lo, hi)
    }

    /// The function "variable `v` is true".
    pub(crate) fn ithvar(&mut self, v: u32) -> Ref {
        self.mk(v, FALSE, TRUE)
    }

    /// The literal `v` (positive) or `!v`.
    pub(crate) fn literal(&mut self, v: u32, positive: bool) -> Ref {
        if positive {
            self.mk(v, FALSE, TRUE)
        } else {
            self.mk(v, TRUE, FALSE)
        }
    }

    /// The conjunction of literals.
    pub(crate) fn cube(&mut self, lits: &[Lit]) -> Ref {
        let mut sorted: Vec<Lit> = lits.to_vec();
        sorted.sort_unstable();
        let mut r = TRUE;
        for &(v, pos) in sorted.iter().rev() {
            r = if pos {
                self.mk(v, FALSE, r)
            } else {
                self.mk(v, r, FALSE)
            };
        }
        r
    }

    /// The conjunction of literals already sorted by variable (no duplicates).
    pub(crate) fn sorted_cube(&mut self, lits: &[Lit]) -> Ref {
        let mut r = TRUE;
        for &(v, pos) in lits.iter().rev() {
            r = if pos {
                self.mk(v, FALSE, r)
            } else {
                self.mk(v, r, FALSE)
            };
        }
        r
    }

    fn cofactors(&self, f: Ref, var: u32) -> (Ref, Ref) {
        let n = self.nodes[f as usize];
        if n.var == var { (n.lo, n.hi) } else { (f, f) }
    }

    /// Conjunction.
    pub(crate) fn and(&mut self, a: Ref, b: Ref) -> Ref {
        if a == FALSE || b == FALSE {
            return FALSE;
        }
        if a == TRUE {
            return b;
        }
        if b == TRUE || a == b {
            return a;
        }
        self.apply(Op::And, a, b)
    }

    /// Disjunction.
    pub(crate) fn or(&mut self, a: Ref, b: Ref) -> Ref {
        if a == TRUE || b == TRUE {
            return TRUE;
        }
        if a == FALSE {
            return b;
        }
        if b == FALSE || a == b {
            return a;
        }
        self.apply(Op::Or, a, b)
    }

    fn apply(&mut self, op: Op, a: Ref, b: Ref) -> Ref {
        let (a, b) = if a <= b { (a, b) } else { (b, a) };
        let key = [op as u32, a, b, 0];
        if let Some(r) = self.cache.get(key) {
            return r;
        }
        let var = self.level(a).min(self.level(b));
        let (a0, a1) = self.cofactors(a, var);
        let (b0, b1) = self.cofactors(b, var);
        let (lo, hi) = match op {
            Op::And => (self.and(a0, b0), self.and(a1, b1)),
            _ => (self.or(a0, b0), self.or(a1, b1)),
        };
        let r = self.mk(var, lo, hi);
        self.cache.put(key, r);
        r
    }

    /// Negation.
    pub(crate) fn not(&mut self, a: Ref) -> Ref {
        match a {
            FALSE => TRUE,
            TRUE => FALSE,
            _ => {
                let key = [Op::Not as u32, a, 0, 0];
                if let Some(r) = self.cache.get(key) {
                    return r;
                }
                let n = self.nodes[a as usize];
                let lo = self.not(n.lo);
                let hi = self.not(n.hi);
                let r = self.mk(n.var, lo, hi);
                self.cache.put(key, r);
                r
            }
        }
    }

    /// `a & !b`.
    pub(crate) fn diff(&mut self, a: Ref, b: Ref) -> Ref {
        let nb = self.not(b);
        self.and(a, nb)
    }

    /// If-then-else: `(f & g) | (!f & h)`.
    pub(crate) fn ite(&mut self, f: Ref, g: Ref, h: Ref) -> Ref {
        if f == TRUE {
            return g;
        }
        if f == FALSE {
            return h;
        }
        if g == h {
            return g;
        }
        if g == TRUE && h == FALSE {
            return f;
        }
        if g == TRUE {
            return self.or(f, h);
        }
        if h == FALSE {
            return self.and(f, g);
        }
        let key = [Op::Ite as u32, f, g, h];
        if let Some(r) = self.cache.get(key) {
            return r;
        }
        let var = self.level(f).min(self.level(g)).min(self.level(h));
        let (f0, f1) = self.cofactors(f, var);
        let (g0, g1) = self.cofactors(g, var);
        let (h0, h1) = self.cofactors(h, var);
        let lo = self.ite(f0, g0, h0);
        let hi = self.ite(f1, g1, h1);
        let r = self.mk(var, lo, hi);
        self.cache.put(key, r);
        r
    }

    /// Whether `a & b` is satisfiable, without building it.
    pub(crate) fn intersects(&self, a: Ref, b: Ref) -> bool {
        if a == FALSE || b == FALSE {
            return false;
        }
        if a == TRUE || b == TRUE || a == b {
            return true;
        }
        let var = self.level(a).min(self.level(b));
        let (a0, a1) = self.cofactors(a, var);
        let (b0, b1) = self.cofactors(b, var);
        self.intersects(a0, b0) || self.intersects(a1, b1)
    }

    /// Whether `a` implies `b`: a walk of both BDDs, like [`Bdd::intersects`], that
    /// builds no node (the simulation of module `reduce` asks it for many pairs of
    /// guards).
    pub(crate) fn implies(&self, a: Ref, b: Ref) -> bool {
        if a == FALSE || b == TRUE || a == b {
            return true;
        }
        if a == TRUE || b == FALSE {
            return false;
        }
        let var = self.level(a).min(self.level(b));
        let (a0, a1) = self.cofactors(a, var);
        let (b0, b1) = self.cofactors(b, var);
        self.implies(a0, b0) && self.implies(a1, b1)
    }

    /// Evaluates `f` under an assignment given as a predicate on variables.
    pub(crate) fn eval(&self, mut f: Ref, value: impl Fn(u32) -> bool) -> bool {
        loop {
            match f {
                FALSE => return false,
                TRUE => return true,
                _ => {
                    let n = self.nodes[f as usize];
                    f = if value(n.var) { n.hi } else { n.lo };
                }
            }
        }
    }

    /// One satisfying cube of `f` that prefers false values (fewest true variables on
    /// the chosen path), or `None` if `f` is false.
    pub(crate) fn sat_one(&self, mut f: Ref) -> Option<Vec<Lit>> {
        if f == FALSE {
            return None;
        }
        let mut lits = Vec::new();
        while f != TRUE {
            let n = self.nodes[f as usize];
            if n.lo != FALSE {
                lits.push((n.var, false));
                f = n.lo;
            } else {
                lits.push((n.var, true));
                f = n.hi;
            }
        }
        Some(lits)
    }

    /// The variables `f` depends on, ascending.
    pub(crate) fn support(&self, f: Ref) -> Vec<u32> {
        let mut seen = rustc_hash::FxHashSet::default();
        let mut vars = std::collections::BTreeSet::new();
        let mut stack = vec![f];
        while let Some(g) = stack.pop() {
            if g <= TRUE || !seen.insert(g) {
                continue;
            }
            let n = self.nodes[g as usize];
            vars.insert(n.var);
            stack.push(n.lo);
            stack.push(n.hi);
        }
        vars.into_iter().collect()
    }

    /// An irredundant sum-of-products cover of `f` (Minato–Morreale ISOP): a list of
    /// cubes whose disjunction is exactly `f`, none of which can be dropped and none of
    /// whose literals can be removed. Deterministic for a given `f`.
    pub(crate) fn isop(&mut self, f: Ref) -> Vec<Vec<Lit>> {
        if f == FALSE {
            return Vec::new();
        }
        if let Some(cube) = self.as_cube(f) {
            return vec![cube];
        }
        let mut scratch = IsopScratch::default();
        let (_, start, end) = self.isop_rec(f, f, &mut scratch);
        scratch.cubes[start..end]
            .iter()
            .map(|&(s, e)| {
                let mut c = scratch.lits[s..e].to_vec();
                c.sort_unstable();
                c
            })
            .collect()
    }

    /// The literals of `f` if it is a single cube (every node has a false child).
    pub(crate) fn as_cube(&self, mut f: Ref) -> Option<Vec<Lit>> {
        if f == FALSE {
            return None;
        }
        let mut lits = Vec::new();
        while f != TRUE {
            let n = self.nodes[f as usize];
            if n.lo == FALSE {
                lits.push((n.var, true));
                f = n.hi;
            } else if n.hi == FALSE {
                lits.push((n.var, false));
                f = n.lo;
            } else {
                return None;
            }
        }
        Some(lits)
    }

    /// ISOP of an incompletely specified function with on-set `lower` and
    /// on-set-plus-don't-care `upper` (`lower` implies `upper`). Returns the BDD of the
    /// cover and its cubes, `scratch.cubes[start..end]`.
    fn isop_rec(
        &mut self,
        lower: Ref,
        upper: Ref,
        scratch: &mut IsopScratch,
    ) -> (Ref, usize, usize) {
        if lower == FALSE {
            return (FALSE, 0, 0);
        }
        if upper == TRUE {
            let at = scratch.lits.len();
            scratch.cubes.push((at, at));
            return (TRUE, scratch.cubes.len() - 1, scratch.cubes.len());
        }
        if let Some(&r) = scratch.memo.get(&(lower, upper)) {
            return r;
        }
        let var = self.level(lower).min(self.level(upper));
        let (l0, l1) = self.cofactors(lower, var);
        let (u0, u1) = self.cofactors(upper, var);
        // Part that needs !var: on-set of the low cofactor not coverable by the high one.
        let nu1 = self.not(u1);
        let lo_only = self.and(l0, nu1);
        let (c0, s0, e0) = self.isop_rec(lo_only, u0, scratch);
        let nu0 = self.not(u0);
        let hi_only = self.and(l1, nu0);
        let (c1, s1, e1) = self.isop_rec(hi_only, u1, scratch);
        // Remaining on-set, covered by cubes without this variable.
        let nc0 = self.not(c0);
        let rest0 = self.and(l0, nc0);
        let nc1 = self.not(c1);
        let rest1 = self.and(l1, nc1);
        let rest = self.or(rest0, rest1);
        let both = self.and(u0, u1);
        let (cs, ss, es) = self.isop_rec(rest, both, scratch);
        // `!x & c0 | x & c1`: `c0` and `c1` lie below `var`.
        let t = self.mk(var, c0, c1);
        let cover = self.or(t, cs);
        // The cubes of the low part with `!var`, of the high part with `var`, then the
        // rest unchanged.
        let start = scratch.cubes.len();
        for (range, pos) in [(s0..e0, false), (s1..e1, true)] {
            for i in range {
                let (s, e) = scratch.cubes[i];
                let at = scratch.lits.len();
                scratch.lits.extend_from_within(s..e);
                scratch.lits.push((var, pos));
                scratch.cubes.push((at, scratch.lits.len()));
            }
        }
        scratch.cubes.extend_from_within(ss..es);
        let result = (cover, start, scratch.cubes.len());
        scratch.memo.insert((lower, upper), result);
        result
    }

    /// Existential quantification of every variable `>= first` (keeps the part of `f`
    /// over the variables above `first`).
    pub(crate) fn exists_from(
        &mut self,
        f: Ref,
        first: u32,
        memo: &mut FxHashMap<Ref, Ref>,
    ) -> Ref {
        if f <= TRUE {
            return f;
        }
        let n = self.nodes[f as usize];
        if n.var >= first {
            return TRUE;
        }
        if let Some(&r) = memo.get(&f) {
            return r;
        }
        let lo = self.exists_from(n.lo, first, memo);
        let hi = self.exists_from(n.hi, first, memo);
        let r = self.mk(n.var, lo, hi);
        memo.insert(f, r);
        r
    }

    /// Drops the operation caches (keeps the nodes), to bound memory between phases.
    pub(crate) fn clear_caches(&mut self) {
        self.cache.clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn all_assignments(n: u32) -> impl Iterator<Item = u32> {
        0..(1u32 << n)
    }

    #[test]
    fn canonical_and_or() {
        let mut b = Bdd::new();
        let x = b.ithvar(0);
        let y = b.ithvar(1);
        let xy = b.and(x, y);
        let yx = b.and(y, x);
        assert_eq!(xy, yx);
        let nx = b.not(x);
        let ny = b.not(y);
        let nor = b.or(nx, ny);
        assert_eq!(b.not(xy), nor);
        assert_eq!(b.and(x, nx), FALSE);
        assert_eq!(b.or(x, nx), TRUE);
    }

    /// The function over 4 variables whose truth table is `table` (bit `m`: the
    /// assignment with variable `v` true iff bit `v` of `m` is set).
    fn from_table(b: &mut Bdd, table: u32) -> Ref {
        let mut f = FALSE;
        for m in all_assignments(4) {
            if table >> m & 1 == 1 {
                let lits: Vec<Lit> = (0..4).map(|v| (v, m >> v & 1 == 1)).collect();
                let c = b.cube(&lits);
                f = b.or(f, c);
            }
        }
        f
    }

    #[test]
    fn isop_covers_exactly_and_is_irredundant() {
        // Random functions over 4 variables given as truth tables.
        for table in [0x6996u32, 0x8001, 0xfffe, 0x0f0f, 0x1234, 0xe8e8, 0x7ff7] {
            let mut b = Bdd::new();
            let f = from_table(&mut b, table);
            let cubes = b.isop(f);
            let mut cover = FALSE;
            for c in &cubes {
                let cb = b.cube(c);
                assert!(b.implies(cb, f), "cube outside the function");
                cover = b.or(cover, cb);
            }
            assert_eq!(cover, f, "cover differs for {table:#x}");
            for i in 0..cubes.len() {
                let mut rest = FALSE;
                for (j, c) in cubes.iter().enumerate() {
                    if j != i {
                        let cb = b.cube(c);
                        rest = b.or(rest, cb);
                    }
                }
                assert_ne!(rest, f, "cube {i} is redundant for {table:#x}");
            }
        }
    }

    #[test]
    fn implies_agrees_with_truth_tables() {
        let tables = [
            0x6996u32, 0x8001, 0xfffe, 0x0f0f, 0x1234, 0xe8e8, 0x7ff7, 0, 0xffff,
        ];
        let mut b = Bdd::new();
        let fs: Vec<Ref> = tables
            .iter()
            .map(|&table| from_table(&mut b, table))
            .collect();
        for (i, &f) in fs.iter().enumerate() {
            for (j, &g) in fs.iter().enumerate() {
                let want = tables[i] & !tables[j] & 0xffff == 0;
                assert_eq!(
                    b.implies(f, g),
                    want,
                    "{:#x} => {:#x}",
                    tables[i],
                    tables[j]
                );
            }
        }
    }

    #[test]
    fn ite_matches_definition() {
        let mut b = Bdd::new();
        let x = b.ithvar(0);
        let y = b.ithvar(1);
        let z = b.ithvar(2);
        let r = b.ite(x, y, z);
        for m in all_assignments(3) {
            let v = |i: u32| m >> i & 1 == 1;
            let want = if v(0) { v(1) } else { v(2) };
            assert_eq!(b.eval(r, v), want);
        }
    }

    #[test]
    fn sat_one_and_exists() {
        let mut b = Bdd::new();
        let x = b.ithvar(0);
        let y = b.ithvar(3);
        let nx = b.not(x);
        let f = b.and(nx, y);
        let lits = b.sat_one(f).unwrap();
        assert_eq!(lits, vec![(0, false), (3, true)]);
        let mut memo = FxHashMap::default();
        assert_eq!(b.exists_from(f, 1, &mut memo), nx);
        assert_eq!(b.support(f), vec![0, 3]);
    }
}
