//! Letters and guards: the public, self-contained view of symbolic letter sets.
//!
//! A [`Letter`] is one valuation of the atoms (the set of atom indices that are true at
//! one instant). A [`Guard`] is a set of letters printed as an irredundant
//! sum-of-products: a disjunction of [`Cube`]s (conjunctions of literals). Guards are
//! produced from canonical BDDs, so equal sets of letters always print the same way;
//! an automaton never has one edge per minterm.

use crate::bdd::{Bdd, Lit, Ref};
use std::cmp::Ordering;
use std::fmt;
use std::sync::{Arc, OnceLock};

/// One valuation of the atoms: the set of atom indices that are true.
#[derive(Debug, Clone, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Letter {
    words: Vec<u64>,
}

impl Letter {
    /// The letter where every atom is false.
    pub fn empty() -> Self {
        Self::default()
    }

    /// The letter where exactly the atoms `true_atoms` (indices) are true.
    pub fn from_true_atoms(true_atoms: impl IntoIterator<Item = usize>) -> Self {
        let mut l = Self::default();
        for i in true_atoms {
            l.insert(i);
        }
        l
    }

    /// Makes atom `i` true.
    pub fn insert(&mut self, i: usize) {
        let w = i / 64;
        if self.words.len() <= w {
            self.words.resize(w + 1, 0);
        }
        self.words[w] |= 1 << (i % 64);
    }

    /// Makes atom `i` false.
    pub fn remove(&mut self, i: usize) {
        if let Some(w) = self.words.get_mut(i / 64) {
            *w &= !(1 << (i % 64));
        }
        while self.words.last() == Some(&0) {
            self.words.pop();
        }
    }

    /// Whether atom `i` is true.
    pub fn contains(&self, i: usize) -> bool {
        self.words
            .get(i / 64)
            .is_some_and(|w| w >> (i % 64) & 1 == 1)
    }

    /// The true atoms, ascending.
    pub fn true_atoms(&self) -> impl Iterator<Item = usize> + '_ {
        self.words.iter().enumerate().flat_map(|(w, &bits)| {
            (0..64)
                .filter(move |b| bits >> b & 1 == 1)
                .map(move |b| w * 64 + b)
        })
    }
}

/// A conjunction of literals over atom indices (both lists ascending, disjoint).
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Cube {
    /// Atoms that must be true.
    pub positive: Vec<usize>,
    /// Atoms that must be false.
    pub negative: Vec<usize>,
}

impl Cube {
    /// Whether `letter` satisfies every literal.
    pub fn holds(&self, letter: &Letter) -> bool {
        self.positive.iter().all(|&i| letter.contains(i))
            && !self.negative.iter().any(|&i| letter.contains(i))
    }

    /// The literals in atom order, as `(atom index, polarity)`.
    pub fn literals(&self) -> Vec<(usize, bool)> {
        let mut lits: Vec<(usize, bool)> = self
            .positive
            .iter()
            .map(|&i| (i, true))
            .chain(self.negative.iter().map(|&i| (i, false)))
            .collect();
        lits.sort_unstable();
        lits
    }
}

/// A set of letters as an irredundant sum-of-products. No cube means `false`; a single
/// empty cube means `true`.
///
/// Guards are compact: the cubes of all guards of one automaton live in one shared,
/// immutable buffer (each literal one `u32`), so building an automaton with hundreds of
/// thousands of edges allocates once for all its guards. [`Guard::cubes`] materialises
/// the [`Cube`] list on first use.
pub struct Guard {
    /// Encoded cubes: per cube its literal count, then its literals `atom << 1 | positive`.
    data: Arc<Vec<u32>>,
    start: u32,
    end: u32,
    cubes: OnceLock<Vec<Cube>>,
}

impl Clone for Guard {
    fn clone(&self) -> Self {
        Self {
            data: Arc::clone(&self.data),
            start: self.start,
            end: self.end,
            cubes: OnceLock::new(),
        }
    }
}

impl PartialEq for Guard {
    fn eq(&self, other: &Self) -> bool {
        self.encoded() == other.encoded()
    }
}

impl Eq for Guard {}

impl std::hash::Hash for Guard {
    fn hash<H: std::hash::Hasher>(&self, state: &mut H) {
        self.encoded().hash(state);
    }
}

impl fmt::Debug for Guard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Guard({self})")
    }
}

/// Collects the encoded cubes of many guards into one buffer (see [`Guard`]), and the
/// guards under construction ([`Gd`]) whose cubes point into it.
#[derive(Debug, Default)]
pub(crate) struct GuardArena {
    pub(crate) data: Vec<u32>,
}

/// A guard stored in a [`GuardArena`]: the range of its encoding.
#[derive(Debug, Clone, Copy)]
pub(crate) struct GuardRange(u32, u32);

/// The encoding of a literal.
pub(crate) fn encode(v: u32, pos: bool) -> u32 {
    v << 1 | u32::from(pos)
}

fn decode(w: u32) -> Lit {
    (w >> 1, w & 1 == 1)
}

impl GuardArena {
    fn begin(&self) -> u32 {
        u32::try_from(self.data.len()).expect("invariant: fewer than 2^32 guard words")
    }

    fn push_cube(&mut self, lits: impl ExactSizeIterator<Item = Lit>) {
        self.data
            .push(u32::try_from(lits.len()).expect("invariant: short cube"));
        for (v, pos) in lits {
            self.data.push(encode(v, pos));
        }
    }

    /// Stores a cube (literals sorted by variable) as a guard under construction.
    pub(crate) fn cube(&mut self, lits: &[Lit]) -> Gd {
        self.push_cube(lits.iter().copied());
        let end = self.begin();
        let len = u32::try_from(lits.len()).expect("invariant: short cube");
        Gd::cube(end - len, len)
    }

    /// The encoded literals of a cube guard.
    pub(crate) fn get(&self, start: u32, len: u32) -> &[u32] {
        &self.data[start as usize..(start + len) as usize]
    }

    /// The canonical guard of a non-false BDD.
    pub(crate) fn of_bdd(&mut self, bdd: &Bdd, f: Ref) -> Gd {
        match bdd.as_cube(f) {
            Some(cube) => self.cube(&cube),
            None => Gd::bdd(f),
        }
    }

    /// The BDD of a guard.
    pub(crate) fn to_bdd(&self, bdd: &mut Bdd, g: Gd) -> Ref {
        match g.as_bdd() {
            None => {
                let mut r = crate::bdd::TRUE;
                for &w in self.get(g.0, g.1).iter().rev() {
                    let (v, pos) = decode(w);
                    r = if pos {
                        bdd.node_with(v, crate::bdd::FALSE, r)
                    } else {
                        bdd.node_with(v, r, crate::bdd::FALSE)
                    };
                }
                r
            }
            Some(r) => r,
        }
    }

    /// The union of two guards.
    pub(crate) fn or(&mut self, bdd: &mut Bdd, a: Gd, b: Gd) -> Gd {
        let x = self.to_bdd(bdd, a);
        let y = self.to_bdd(bdd, b);
        let r = bdd.or(x, y);
        self.of_bdd(bdd, r)
    }

    /// A total order on guards, `Equal` iff they denote the same letters.
    pub(crate) fn cmp(&self, a: Gd, b: Gd) -> Ordering {
        match (a.as_bdd(), b.as_bdd()) {
            (None, None) => self.get(a.0, a.1).cmp(self.get(b.0, b.1)),
            (None, Some(_)) => Ordering::Less,
            (Some(_), None) => Ordering::Greater,
            (Some(x), Some(y)) => x.cmp(&y),
        }
    }

    /// The public form of a guard: a cube is already stored (its length word precedes
    /// it); a BDD is appended as its irredundant sum-of-products.
    pub(crate) fn range(&mut self, bdd: &mut Bdd, g: Gd) -> GuardRange {
        match g.as_bdd() {
            None => GuardRange(g.0 - 1, g.0 + g.1),
            Some(r) => self.bdd(bdd, r),
        }
    }

    /// The guard of a BDD, as its irredundant sum-of-products (cubes shortest first).
    pub(crate) fn bdd(&mut self, bdd: &mut Bdd, f: Ref) -> GuardRange {
        let start = self.begin();
        let mut cubes = bdd.isop(f);
        cubes.sort_by(|a, b| a.len().cmp(&b.len()).then_with(|| a.cmp(b)));
        for c in cubes {
            self.push_cube(c.into_iter());
        }
        GuardRange(start, self.begin())
    }

    /// The encoding of a stored guard.
    pub(crate) fn words(&self, r: GuardRange) -> &[u32] {
        &self.data[r.0 as usize..r.1 as usize]
    }

    /// Freezes the buffer; `guard` then turns ranges into guards.
    pub(crate) fn freeze(self) -> FrozenGuards {
        FrozenGuards {
            data: Arc::new(self.data),
        }
    }
}

/// A frozen [`GuardArena`].
#[derive(Debug)]
pub(crate) struct FrozenGuards {
    data: Arc<Vec<u32>>,
}

impl FrozenGuards {
    pub(crate) fn guard(&self, r: GuardRange) -> Guard {
        Guard {
            data: Arc::clone(&self.data),
            start: r.0,
            end: r.1,
            cubes: OnceLock::new(),
        }
    }
}

/// The cubes of an encoded guard (see [`Guard`]).
pub(crate) fn encoded_cubes(mut rest: &[u32]) -> impl Iterator<Item = CubeLits<'_>> + '_ {
    std::iter::from_fn(move || {
        let (&len, tail) = rest.split_first()?;
        let (lits, tail) = tail.split_at(len as usize);
        rest = tail;
        Some(CubeLits(lits))
    })
}

/// The literals of one encoded cube.
#[derive(Debug, Clone, Copy)]
pub(crate) struct CubeLits<'a>(&'a [u32]);

impl CubeLits<'_> {
    /// `(atom, polarity)` in atom order.
    pub(crate) fn iter(&self) -> impl Iterator<Item = (usize, bool)> + '_ {
        self.0.iter().map(|&w| {
            let (v, pos) = decode(w);
            (v as usize, pos)
        })
    }

    /// Number of positive literals.
    pub(crate) fn positives(&self) -> usize {
        self.0.iter().filter(|&&w| w & 1 == 1).count()
    }

    /// Whether `letter` satisfies every literal.
    pub(crate) fn holds(&self, letter: &Letter) -> bool {
        self.iter().all(|(i, pos)| letter.contains(i) == pos)
    }
}

impl Guard {
    fn from_words(words: Vec<u32>) -> Self {
        let end = u32::try_from(words.len()).expect("invariant: short guard");
        Self {
            data: Arc::new(words),
            start: 0,
            end,
            cubes: OnceLock::new(),
        }
    }

    /// The guard `false` (no letter).
    pub fn never() -> Self {
        Self::from_words(Vec::new())
    }

    /// The guard `true` (every letter).
    pub fn always() -> Self {
        Self::from_words(vec![0])
    }

    pub(crate) fn from_bdd(bdd: &mut Bdd, f: Ref) -> Self {
        let mut a = GuardArena::default();
        let r = a.bdd(bdd, f);
        a.freeze().guard(r)
    }

    fn encoded(&self) -> &[u32] {
        &self.data[self.start as usize..self.end as usize]
    }

    /// The cubes without materialising them.
    pub(crate) fn cube_lits(&self) -> impl Iterator<Item = CubeLits<'_>> + '_ {
        encoded_cubes(self.encoded())
    }

    /// The cubes of the sum-of-products.
    pub fn cubes(&self) -> &[Cube] {
        self.cubes.get_or_init(|| {
            self.cube_lits()
                .map(|c| {
                    let mut cube = Cube {
                        positive: Vec::new(),
                        negative: Vec::new(),
                    };
                    for (i, pos) in c.iter() {
                        if pos {
                            cube.positive.push(i);
                        } else {
                            cube.negative.push(i);
                        }
                    }
                    cube
                })
                .collect()
        })
    }

    /// Whether the guard is `true`.
    pub fn is_true(&self) -> bool {
        self.encoded() == [0]
    }

    /// Whether the guard is `false`.
    pub fn is_false(&self) -> bool {
        self.start == self.end
    }

    /// Whether `letter` is in the set.
    pub fn holds(&self, letter: &Letter) -> bool {
        self.cube_lits().any(|c| c.holds(letter))
    }

    /// Prints the guard with atom `i` rendered by `name(i)`, Spot style:
    /// `a & !b | c`, `true`, `false`.
    pub fn to_text(&self, name: impl Fn(usize) -> String) -> String {
        self.render(&name, " & ", " | ", "!")
    }

    /// Prints compactly as in the seed's Listing 4 (`A&!B`).
    pub fn to_compact_text(&self, name: impl Fn(usize) -> String) -> String {
        self.render(&name, "&", " | ", "!")
    }

    fn render(&self, name: &dyn Fn(usize) -> String, and: &str, or: &str, not: &str) -> String {
        if self.is_false() {
            return "false".to_string();
        }
        if self.is_true() {
            return "true".to_string();
        }
        // `&` binds tighter than `|` (Spot's precedence): no parentheses are needed.
        let parts: Vec<String> = self
            .cube_lits()
            .map(|c| {
                let lits: Vec<String> = c
                    .iter()
                    .map(|(i, pos)| {
                        if pos {
                            name(i)
                        } else {
                            format!("{not}{}", name(i))
                        }
                    })
                    .collect();
                lits.join(and)
            })
            .collect();
        parts.join(or)
    }
}

/// A guard under construction, canonical like a BDD but cheap for the common case of a
/// single cube: either a cube (a range of a literal arena, literals in variable order)
/// or a BDD that is not a cube. Equal letter sets have equal representations, so two
/// `Gd`s denote the same guard iff [`GuardArena::cmp`] says `Equal`. Never `false`.
/// Two words (automata have hundreds of thousands of them): `(start, len)` of a cube,
/// whose encoded literals are `arena.data[start..start + len]` (preceded by the length
/// word), or `(f, BDD)` for a BDD `f` with at least two cubes in every cover.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Gd(u32, u32);

/// The second word of a [`Gd`] that is a BDD (no cube is that long).
const BDD: u32 = u32::MAX;

impl Gd {
    /// The cube guard of `arena.data[start..start + len]`.
    pub(crate) fn cube(start: u32, len: u32) -> Self {
        debug_assert!(len < BDD);
        Self(start, len)
    }

    /// The guard of a BDD that is not a cube.
    pub(crate) fn bdd(f: Ref) -> Self {
        Self(f, BDD)
    }

    /// The BDD, if the guard is not stored as a cube.
    fn as_bdd(self) -> Option<Ref> {
        (self.1 == BDD).then_some(self.0)
    }
}

impl fmt::Display for Guard {
    /// Prints with atoms as `p0`, `p1`, ... (use [`Guard::to_text`] for real names).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.to_text(|i| format!("p{i}")))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn letter_set_operations() {
        let mut l = Letter::from_true_atoms([0, 70, 3]);
        assert!(l.contains(70) && l.contains(0) && !l.contains(1));
        assert_eq!(l.true_atoms().collect::<Vec<_>>(), vec![0, 3, 70]);
        l.remove(70);
        assert_eq!(l, Letter::from_true_atoms([3, 0]));
    }

    #[test]
    fn guard_from_bdd_prints_sum_of_products() {
        let mut b = Bdd::new();
        let x = b.ithvar(0);
        let y = b.ithvar(1);
        let ny = b.not(y);
        let f = b.and(x, ny);
        let g = Guard::from_bdd(&mut b, f);
        assert_eq!(g.to_compact_text(|i| ["A", "B"][i].to_string()), "A&!B");
        assert!(g.holds(&Letter::from_true_atoms([0])));
        assert!(!g.holds(&Letter::from_true_atoms([0, 1])));
        let h = b.or(x, y);
        assert_eq!(Guard::from_bdd(&mut b, h).to_string(), "p0 | p1");
        assert!(Guard::from_bdd(&mut b, crate::bdd::TRUE).is_true());
        assert!(Guard::from_bdd(&mut b, crate::bdd::FALSE).is_false());
    }
}
