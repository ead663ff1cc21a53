//! Nearest-neighbour queries on a uniform grid over the sample set.
//!
//! The nodes are stored sorted by grid cell (row-major, axis 0 fastest), so the cells of
//! one row of a query ball are one contiguous index range: a query scans a few contiguous
//! slices of the point arrays, and only the rows (and, per row, the cells) that meet the
//! ball, not its bounding cube. Coordinates are kept a second time as `f32`, one array
//! per axis, so that a row's squared distances are computed [`LANES`] at a time (`wide`
//! vectors) and the points inside are picked from a bit mask.
//!
//! **k-nearest order.** A neighbour's key is `(f32 squared distance bits) << 32 | index`;
//! the `k` nearest are the `k` smallest keys (so distances equal to f32 precision are
//! ordered by index, and the relation is exactly reproducible: [`Grid::key`] recomputes
//! the same bits). A query starts with a radius guess (in 2D, from the number of points in
//! the cells around it) and grows it until `k` points lie inside; every point within the
//! final radius was looked at, so the answer is exact.

#![allow(
    clippy::needless_range_loop,
    reason = "coordinate loops index several arrays at once"
)]

use std::ops::Range;

use wide::f32x16;

use crate::fmt_star::unit_ball_volume;
use crate::space::squared_euclidean;

/// The type of the node indices in neighbour lists: `u16` when every index of the sorted
/// points fits (up to 65,536 points: half the memory, and half the first-touch page faults,
/// of `u32`), else `u32`.
pub(crate) trait NodeIndex: Copy {
    /// Index `j` (which fits).
    fn from_index(j: usize) -> Self;
    /// The index held in the low bits of a neighbour key (see the module doc).
    fn from_key(key: u64) -> Self;
    /// The index as a `u32`.
    fn get(self) -> u32;
}

impl NodeIndex for u16 {
    #[inline]
    fn from_index(j: usize) -> Self {
        #[allow(clippy::cast_possible_truncation, reason = "the caller's n <= 2^16")]
        let j = j as u16;
        j
    }
    #[inline]
    fn from_key(key: u64) -> Self {
        #[allow(clippy::cast_possible_truncation, reason = "the caller's n <= 2^16")]
        let j = key as u16;
        j
    }
    #[inline]
    fn get(self) -> u32 {
        u32::from(self)
    }
}

impl NodeIndex for u32 {
    #[inline]
    fn from_index(j: usize) -> Self {
        #[allow(clippy::cast_possible_truncation, reason = "n < 2^32")]
        let j = j as u32;
        j
    }
    #[inline]
    fn from_key(key: u64) -> Self {
        #[allow(
            clippy::cast_possible_truncation,
            reason = "low 32 bits hold the index"
        )]
        let j = key as u32;
        j
    }
    #[inline]
    fn get(self) -> u32 {
        self
    }
}

/// A uniform grid of cells over points sorted by cell.
#[derive(Debug, Clone)]
pub(crate) struct Grid<const D: usize> {
    lo: [f64; D],
    cell: f64,
    inv_cell: f64,
    dims: [usize; D],
    strides: [usize; D],
    /// `start[c]..start[c + 1]` are the points of cell `c`.
    start: Vec<u32>,
    /// The sorted points in `f32`, one array per axis, each followed by [`LANES`]
    /// padding entries so that a chunk starting at any point can be read whole.
    coords: [Vec<f32>; D],
    /// Number of points.
    n: usize,
    /// Safety margin (metres) added to scanned radii, covering the `f32` rounding of the
    /// coordinates.
    margin: f64,
}

/// How many times `want` points the first radius of a 2D k-nearest query expects to hold
/// (see [`Grid::density_radius`]; 1.15-1.25 measured best on the 2D benchmark maps).
const DENSITY_MARGIN: f64 = 1.2;

/// Outer-axis cells whose slab distances one query precomputes.
const SLABS: usize = 16;

/// Points whose distances one step of a scan computes together (one mask of results).
const LANES: usize = 2 * VECTOR;
/// Lanes of one `f32x16`.
const VECTOR: usize = 16;

/// Reusable buffers of [`Grid::knn`].
#[derive(Debug, Default)]
pub(crate) struct Scratch {
    /// The keys of the candidates.
    buf: Vec<u64>,
    /// The candidates of the distance bucket that holds the wanted boundary.
    side: Vec<u64>,
}

/// Distance buckets of the k-nearest selection, counted down from the query radius:
/// bucket `b` holds the keys whose squared distance's `f32` bits `>> BUCKET_SHIFT` are
/// the radius's minus `b` (32 buckets per octave of squared distance; the last bucket
/// also takes everything nearer).
const BUCKETS: usize = 64;
const BUCKET_SHIFT: u32 = 18;

/// The selection bucket of a key; `top` is the query radius's `f32` bits `>> BUCKET_SHIFT`.
#[inline]
fn bucket(key: u64, top: u32) -> usize {
    #[allow(clippy::cast_possible_truncation, reason = "the high 32 bits")]
    let bits = (key >> 32) as u32 >> BUCKET_SHIFT;
    (top.wrapping_sub(bits) as usize).min(BUCKETS - 1)
}

/// Whether `lo <= key < hi`, as one unsigned comparison (`lo <= hi`).
#[inline]
fn in_range(key: u64, lo: u64, hi: u64) -> bool {
    key.wrapping_sub(lo) < hi - lo
}

/// The ordering key of neighbour `j` at `f32` squared distance `d2`.
#[inline]
fn make_key(d2: f32, j: usize) -> u64 {
    (u64::from(d2.to_bits()) << 32) | j as u64
}

impl<const D: usize> Grid<D> {
    /// Builds the grid over `points` (cells of side about `cell`, at most about `4 n`
    /// cells) and returns it with the permutation that sorts the points by cell:
    /// `order[new] = old`.
    pub(crate) fn build(
        lo: [f64; D],
        hi: [f64; D],
        cell: f64,
        points: &[[f64; D]],
    ) -> (Self, Vec<u32>) {
        let n = points.len();
        let mut cell = if cell.is_finite() && cell > 0.0 {
            cell
        } else {
            1.0
        };
        let extent: [f64; D] = std::array::from_fn(|k| (hi[k] - lo[k]).max(1e-12));
        #[allow(clippy::cast_precision_loss, reason = "small")]
        let max_cells = (4 * n + 64) as f64;
        loop {
            let cells: f64 = extent.iter().map(|e| (e / cell).ceil().max(1.0)).product();
            if cells <= max_cells {
                break;
            }
            cell *= 1.25;
        }
        let mut dims = [1usize; D];
        let mut strides = [1usize; D];
        let mut total = 1usize;
        for k in 0..D {
            #[allow(
                clippy::cast_possible_truncation,
                clippy::cast_sign_loss,
                reason = "bounded above by max_cells"
            )]
            let d = (extent[k] / cell).ceil().max(1.0) as usize;
            dims[k] = d;
            strides[k] = total;
            total *= d;
        }
        let scale = points
            .iter()
            .flat_map(|p| p.iter())
            .chain(lo.iter())
            .chain(hi.iter())
            .fold(0.0f64, |m, v| m.max(v.abs()));
        let mut grid = Self {
            lo,
            cell,
            inv_cell: 1.0 / cell,
            dims,
            strides,
            start: Vec::new(),
            coords: std::array::from_fn(|_| Vec::new()),
            n,
            margin: 1e-5 * scale + 1e-9,
        };
        #[allow(clippy::cast_possible_truncation, reason = "cell count < 2^32")]
        let cell_of: Vec<u32> = points.iter().map(|p| grid.cell_index(p) as u32).collect();
        let mut start = vec![0u32; total + 1];
        for &c in &cell_of {
            start[c as usize + 1] += 1;
        }
        for c in 0..total {
            start[c + 1] += start[c];
        }
        let mut fill = start.clone();
        let mut order = vec![0u32; n];
        for (old, &c) in cell_of.iter().enumerate() {
            let slot = &mut fill[c as usize];
            #[allow(clippy::cast_possible_truncation, reason = "n < 2^32")]
            {
                order[*slot as usize] = old as u32;
            }
            *slot += 1;
        }
        for (k, axis) in grid.coords.iter_mut().enumerate() {
            axis.reserve_exact(n + LANES);
            #[allow(clippy::cast_possible_truncation, reason = "f32 copy for the scan")]
            axis.extend(order.iter().map(|&o| points[o as usize][k] as f32));
            // Padding lanes are never kept (NaN compares false) nor read as neighbours.
            axis.resize(n + LANES, f32::NAN);
        }
        grid.start = start;
        (grid, order)
    }

    #[inline]
    fn coord(&self, x: f64, k: usize) -> usize {
        // A signed conversion is a single instruction (plus the saturation fix-up) where
        // an unsigned one is several; the grid has far fewer than 2^31 cells per axis.
        #[allow(
            clippy::cast_possible_truncation,
            reason = "saturating, clamped to the grid"
        )]
        let c = ((x - self.lo[k]) * self.inv_cell) as i32;
        #[allow(
            clippy::cast_sign_loss,
            clippy::cast_possible_truncation,
            clippy::cast_possible_wrap,
            reason = "clamped to [0, dims)"
        )]
        let c = c.clamp(0, self.dims[k] as i32 - 1) as usize;
        c
    }

    fn cell_index(&self, p: &[f64; D]) -> usize {
        (0..D).map(|k| self.coord(p[k], k) * self.strides[k]).sum()
    }

    /// Squared distance from `x` to the slab of cell `i` along axis `k` (the first and
    /// last cells extend to infinity, as points outside the bounds are clamped into them).
    #[inline]
    fn slab_d2(&self, x: f64, k: usize, i: usize) -> f64 {
        #[allow(clippy::cast_precision_loss, reason = "small")]
        let a = self.lo[k] + i as f64 * self.cell;
        let b = a + self.cell;
        let d = if i > 0 && x < a {
            a - x
        } else if i + 1 < self.dims[k] && x > b {
            x - b
        } else {
            0.0
        };
        d * d
    }

    /// Calls `f` with the point ranges of the cells meeting the ball `q`, `r` (row by row:
    /// per row of axis 0 only the cells within the ball's chord), unless the ball's
    /// bounding cube covers the whole grid: then it returns true and calls nothing.
    #[inline(always)]
    fn for_each_row(&self, q: &[f64; D], r: f64, mut f: impl FnMut(Range<usize>)) -> bool {
        let mut qlo = [0usize; D];
        let mut qhi = [0usize; D];
        let mut all = true;
        for k in 0..D {
            qlo[k] = self.coord(q[k] - r, k);
            qhi[k] = self.coord(q[k] + r, k);
            all &= qlo[k] == 0 && qhi[k] == self.dims[k] - 1;
        }
        let r2 = r * r;
        if all {
            return true;
        }
        // Squared distances from q to the slabs of the outer axes' cells in range (the
        // cube side is at most SLABS cells in practice; longer ranges compute on the fly).
        let mut slab = [[0.0f64; SLABS]; D];
        for k in 1..D {
            for (s, i) in slab[k].iter_mut().zip(qlo[k]..=qhi[k]) {
                *s = self.slab_d2(q[k], k, i);
            }
        }
        let slab_of = |k: usize, i: usize| {
            let o = i - qlo[k];
            if o < SLABS {
                slab[k][o]
            } else {
                self.slab_d2(q[k], k, i)
            }
        };
        let mut idx = qlo;
        loop {
            let mut base = 0usize;
            let mut d2 = 0.0;
            for k in 1..D {
                base += idx[k] * self.strides[k];
                d2 += slab_of(k, idx[k]);
            }
            if d2 <= r2 {
                let w = (r2 - d2).sqrt();
                let a = self.start[base + self.coord(q[0] - w, 0)] as usize;
                let b = self.start[base + self.coord(q[0] + w, 0) + 1] as usize;
                if a < b {
                    f(a..b);
                }
            }
            let mut k = 1;
            loop {
                if k >= D {
                    return false;
                }
                idx[k] += 1;
                if idx[k] <= qhi[k] {
                    break;
                }
                idx[k] = qlo[k];
                k += 1;
            }
        }
    }

    /// A first radius for `want` neighbours of `q`: the radius whose ball would hold
    /// [`DENSITY_MARGIN`] times `want` points at the density of the cells that meet the
    /// cube of half-side `r` around `q` (`r` itself if those cells are empty).
    ///
    /// In 2D this predicts the `k`-th distance better than a neighbour's (obstacles thin
    /// the points near some queries only): fewer points to order and fewer second passes,
    /// 3-4 % less solve time on the 2D benchmark maps. The 3D cells are larger than the
    /// ball (see `CELL_FRACTION` in [`crate::fmt_star`]), and the guess was 2-5 % slower.
    fn density_radius(&self, q: &[f64; D], r: f64, want: usize) -> f64 {
        let mut lo = [0usize; D];
        let mut hi = [0usize; D];
        for k in 0..D {
            lo[k] = self.coord(q[k] - r, k);
            hi[k] = self.coord(q[k] + r, k);
        }
        let mut idx = lo;
        let mut count = 0usize;
        'rows: loop {
            let base: usize = (1..D).map(|k| idx[k] * self.strides[k]).sum();
            count += (self.start[base + hi[0] + 1] - self.start[base + lo[0]]) as usize;
            for k in 1..D {
                idx[k] += 1;
                if idx[k] <= hi[k] {
                    continue 'rows;
                }
                idx[k] = lo[k];
            }
            break;
        }
        if count == 0 {
            return r;
        }
        let cells: usize = (0..D).map(|k| hi[k] - lo[k] + 1).product();
        #[allow(
            clippy::cast_precision_loss,
            clippy::cast_possible_wrap,
            reason = "small"
        )]
        let volume = cells as f64 * self.cell.powi(D as i32);
        #[allow(clippy::cast_precision_loss, reason = "small counts")]
        let ball = want as f64 * DENSITY_MARGIN * volume / count as f64;
        (ball / unit_ball_volume(D)).powf(1.0 / D as f64)
    }

    /// The key of `j` as a neighbour of `i` (see the module doc); symmetric in the
    /// distance bits.
    #[inline]
    pub(crate) fn key(&self, i: usize, j: usize) -> u64 {
        let mut s = 0.0f32;
        for axis in &self.coords {
            let d = axis[j] - axis[i];
            s += d * d;
        }
        make_key(s, j)
    }

    /// The `f32` squared distances from `q` of the `V` vectors of points from `j` on (in
    /// the first `V * VECTOR` entries) and the bit mask of those within `r2` (`None` past
    /// the padded arrays).
    #[inline(always)]
    fn distances<const V: usize>(
        &self,
        q: &[f32x16; D],
        r2: f32x16,
        j: usize,
    ) -> Option<([f32; LANES], u32)> {
        let mut d2 = [f32x16::ZERO; V];
        for (axis, &qk) in self.coords.iter().zip(q) {
            let chunk = axis.get(j..j + V * VECTOR)?;
            for (h, part) in d2.iter_mut().zip(chunk.chunks_exact(VECTOR)) {
                let mut lanes = [0.0f32; VECTOR];
                lanes.copy_from_slice(part);
                let d = f32x16::new(lanes) - qk;
                *h += d * d;
            }
        }
        let mut dist = [0.0f32; LANES];
        let mut mask = 0u32;
        for (v, h) in d2.iter().enumerate() {
            dist[v * VECTOR..(v + 1) * VECTOR].copy_from_slice(&h.to_array());
            mask |= h.simd_le(r2).to_bitmask() << (v * VECTOR);
        }
        Some((dist, mask))
    }

    /// Appends to `buf[*m..]` the keys of the points `range` other than the query `own`
    /// within squared distance `r2` of its coordinates `q` (`f32`, summed in axis order as in [`Grid::key`]),
    /// [`LANES`] points at a time, counting them per [`bucket`] in `hist`.
    #[inline(always)]
    fn scan(
        &self,
        (q, own): (&[f32x16; D], usize),
        (r2, top): (f32x16, u32),
        range: Range<usize>,
        buf: &mut [u64],
        m: &mut usize,
        hist: &mut [u32; BUCKETS],
    ) {
        let mut j = range.start;
        while j < range.end {
            let rest = range.end - j;
            // A tail of at most one vector's points is scanned one vector wide.
            let step = if rest <= VECTOR {
                self.distances::<1>(q, r2, j)
            } else {
                self.distances::<2>(q, r2, j)
            };
            let Some((dist, mut mask)) = step else {
                return;
            };
            if rest < LANES {
                mask &= (1u32 << rest) - 1;
            }
            let own_lane = own.wrapping_sub(j);
            if own_lane < LANES {
                mask &= !(1u32 << own_lane);
            }
            while mask != 0 {
                let t = mask.trailing_zeros() as usize;
                let key = make_key(dist[t], j + t);
                buf[*m] = key;
                hist[bucket(key, top)] += 1;
                *m += 1;
                mask &= mask - 1;
            }
            j += LANES;
        }
    }

    /// Appends to `out` the `k` points nearest to point `i` (excluding `i`; the `k`
    /// smallest keys), starting the search at radius `r0`. Returns the largest of their
    /// keys (0 if there is none).
    ///
    /// The scan skips `i` itself, so the answer is the `k` smallest keys of the
    /// candidates (duplicates of `i` included). The scan counts the candidates per
    /// distance [`bucket`], so only those of the bucket that holds the `k`-th key are
    /// ordered, and the rest is kept or dropped by one comparison each, without
    /// data-dependent branches.
    pub(crate) fn knn<I: NodeIndex>(
        &self,
        i: usize,
        k: usize,
        r0: f64,
        scratch: &mut Scratch,
        out: &mut Vec<I>,
    ) -> u64 {
        let n = self.n;
        if k == 0 || n < 2 {
            return 0;
        }
        // The k nearest of the other points.
        let want = k.min(n - 1);
        // At most n points are kept, so buffers of n keys never overflow. Zeroed
        // allocations: their pages are only touched (faulted in) as far as they are used.
        if scratch.buf.len() < n {
            scratch.buf = vec![0; n];
            scratch.side = vec![0; n];
        }
        let buf = &mut scratch.buf[..];
        let qf: [f32; D] = std::array::from_fn(|a| self.coords[a][i]);
        let q = qf.map(f64::from);
        let qv = qf.map(f32x16::splat);
        let mut r = if r0.is_finite() && r0 > 0.0 {
            r0
        } else {
            self.cell
        };
        if D <= 2 {
            r = self.density_radius(&q, r, want);
        }
        let (m, top, hist) = loop {
            #[allow(clippy::cast_possible_truncation, reason = "f32 comparison radius")]
            let r2 = (r * r) as f32;
            let top = r2.to_bits() >> BUCKET_SHIFT;
            let r2v = f32x16::splat(r2);
            let mut m = 0usize;
            let mut hist = [0u32; BUCKETS];
            let all = self.for_each_row(&q, r + self.margin, |range| {
                self.scan((&qv, i), (r2v, top), range, buf, &mut m, &mut hist);
            });
            if all {
                // The cube covered the grid: every other point is a candidate.
                let others = (0..n).filter(|&j| j != i);
                for (slot, j) in buf.iter_mut().zip(others) {
                    *slot = self.key(i, j);
                }
                return Self::select_smallest(want, &mut buf[..n - 1], out);
            }
            if m >= want {
                break (m, top, hist);
            }
            #[allow(clippy::cast_precision_loss, reason = "small counts")]
            let ratio = ((want + 1) as f64 / (m + 1) as f64).powf(1.0 / D as f64);
            r *= (ratio * 1.1).clamp(1.2, 4.0);
        };
        if m == want {
            return Self::select_smallest(want, &mut buf[..m], out);
        }
        // The bucket `b` of the want-th key; `nearer` keys lie in the buckets after it.
        let mut nearer = m;
        let mut b = 0;
        while b + 1 < BUCKETS && nearer - hist[b] as usize >= want {
            nearer -= hist[b] as usize;
            b += 1;
        }
        let nearer = nearer - hist[b] as usize;
        #[allow(clippy::cast_possible_truncation, reason = "b < BUCKETS")]
        let bits_b = match top.checked_sub(b as u32) {
            // The last bucket also holds everything nearer: radius far too large.
            Some(bits_b) if b + 1 < BUCKETS => u64::from(bits_b) << BUCKET_SHIFT,
            _ => return Self::select_smallest(want, &mut buf[..m], out),
        };
        // Bucket b is the key range [lo, hi); the nearer buckets lie below lo.
        let (lo, hi) = (bits_b << 32, (bits_b + (1 << BUCKET_SHIFT)) << 32);
        let cand = &buf[..m];
        let side = &mut scratch.side[..];
        let base = out.len();
        // One spare slot: the branch-free compaction writes every key and keeps some.
        out.resize(base + nearer + 1, I::from_key(0));
        let slots = &mut out[base..];
        let (mut s, mut kept) = (0usize, 0usize);
        for &c in cand {
            side[s] = c;
            s += usize::from(in_range(c, lo, hi));
            slots[kept] = I::from_key(c);
            kept += usize::from(c < lo);
        }
        let need = want - nearer;
        if s < need || kept != nearer {
            // Unreachable (the counts are the histogram's); the full selection is exact.
            out.truncate(base);
            return Self::select_smallest(want, &mut buf[..m], out);
        }
        out.truncate(base + kept);
        let (first, &mut t, _) = side[..s].select_nth_unstable(need - 1);
        out.extend(first.iter().chain([&t]).map(|&c| I::from_key(c)));
        t
    }

    /// Appends to `out` the `want` smallest of `keys` (at most all of them); returns their
    /// largest (0 if there is none).
    fn select_smallest<I: NodeIndex>(want: usize, keys: &mut [u64], out: &mut Vec<I>) -> u64 {
        let mut cand = &mut keys[..];
        if want == 0 {
            return 0;
        }
        if cand.len() > want {
            cand.select_nth_unstable(want - 1);
            cand = &mut cand[..want];
        }
        out.extend(cand.iter().map(|&c| I::from_key(c)));
        cand.iter().copied().max().unwrap_or(0)
    }

    /// The distance of the farthest neighbour encoded in a key (as returned by
    /// [`Grid::knn`]).
    #[inline]
    pub(crate) fn key_distance(key: u64) -> f64 {
        #[allow(clippy::cast_possible_truncation, reason = "high 32 bits hold the f32")]
        let bits = (key >> 32) as u32;
        f64::from(f32::from_bits(bits)).sqrt()
    }

    /// Appends to `out` every point within distance `r` of `points[i]` (exact, in `f64`),
    /// excluding `i`. `points` are the sorted points the grid was built on.
    pub(crate) fn within<I: NodeIndex>(
        &self,
        points: &[[f64; D]],
        i: usize,
        r: f64,
        out: &mut Vec<I>,
    ) {
        let q = points[i];
        let r2 = r * r;
        let mut keep = |range: Range<usize>| {
            for j in range {
                if j != i && squared_euclidean(&points[j], &q) <= r2 {
                    out.push(I::from_index(j));
                }
            }
        };
        if self.for_each_row(&q, r + self.margin, &mut keep) {
            keep(0..points.len());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Brute force over all points with the same key definition (f32 squared distance of
    /// the f32 coordinates, ties by index).
    fn brute_knn<const D: usize>(pts: &[[f64; D]], i: usize, k: usize) -> Vec<u32> {
        let f = |p: &[f64; D]| p.map(|v| v as f32);
        let q = f(&pts[i]);
        let mut v: Vec<u64> = (0..pts.len())
            .filter(|&j| j != i)
            .map(|j| {
                let p = f(&pts[j]);
                let mut d2 = 0.0f32;
                for a in 0..D {
                    let d = p[a] - q[a];
                    d2 += d * d;
                }
                make_key(d2, j)
            })
            .collect();
        v.sort_unstable();
        v.truncate(k);
        let mut out: Vec<u32> = v.into_iter().map(|x| x as u32).collect();
        out.sort_unstable();
        out
    }

    fn check<const D: usize>(raw: &[[f64; D]], k: usize, cell: f64, r0: f64, lo: f64, hi: f64) {
        let (grid, order) = Grid::build([lo; D], [hi; D], cell, raw);
        let pts: Vec<[f64; D]> = order.iter().map(|&o| raw[o as usize]).collect();
        let mut cand = Scratch::default();
        for i in 0..pts.len() {
            let mut out: Vec<u32> = Vec::new();
            let kth = grid.knn(i, k, r0, &mut cand, &mut out);
            // The u16 lists are the same lists.
            let mut short: Vec<u16> = Vec::new();
            assert_eq!(grid.knn(i, k, r0, &mut cand, &mut short), kth);
            assert_eq!(short.iter().map(|&j| u32::from(j)).collect::<Vec<_>>(), out);
            out.sort_unstable();
            let want = brute_knn(&pts, i, k);
            assert_eq!(out, want, "point {i}");
            // Membership by key agrees with the list.
            for j in 0..pts.len() {
                if j != i {
                    let member = grid.key(i, j) <= kth;
                    assert_eq!(member, want.binary_search(&(j as u32)).is_ok(), "{i} {j}");
                }
            }
            let mut w: Vec<u32> = Vec::new();
            grid.within(&pts, i, 0.2, &mut w);
            let mut short: Vec<u16> = Vec::new();
            grid.within(&pts, i, 0.2, &mut short);
            assert_eq!(short.iter().map(|&j| u32::from(j)).collect::<Vec<_>>(), w);
            w.sort_unstable();
            let want: Vec<u32> = (0..pts.len() as u32)
                .filter(|&j| {
                    // The same bound as `within`: squared distance <= r * r.
                    j as usize != i && squared_euclidean(&pts[i], &pts[j as usize]) <= 0.2 * 0.2
                })
                .collect();
            assert_eq!(w, want);
        }
    }

    #[test]
    fn points_outside_the_bounds_are_found() {
        let pts = [
            [-0.5, 0.5],
            [0.05, 0.5],
            [1.6, 0.5],
            [0.95, 0.5],
            [0.5, 0.5],
        ];
        check(&pts, 2, 0.1, 0.05, 0.0, 1.0);
        check(&pts, 4, 0.1, 0.05, 0.0, 1.0);
        check(&pts, 9, 0.1, 0.05, 0.0, 1.0);
    }

    #[test]
    fn rows_of_every_length_modulo_the_chunk_width() {
        // One grid row holding 1..=2 LANES + 1 points: each row range ends in every
        // position of a chunk of LANES points.
        for len in 1..=2 * LANES + 1 {
            let pts: Vec<[f64; 2]> = (0..len).map(|t| [0.025 * t as f64, 0.5]).collect();
            check(&pts, 3, 0.2, 0.05, 0.0, 1.0);
            check(&pts, len, 0.2, 0.05, 0.0, 1.0);
        }
    }

    #[test]
    fn in_range_is_the_half_open_interval() {
        let edges = [0, 1, 5, 1 << 32, (1 << 32) + 7, u64::MAX - 1, u64::MAX];
        for &lo in &edges {
            for &hi in edges.iter().filter(|&&hi| hi >= lo) {
                for &key in &edges {
                    for key in [key.wrapping_sub(1), key, key.wrapping_add(1)] {
                        assert_eq!(
                            in_range(key, lo, hi),
                            lo <= key && key < hi,
                            "{key} {lo} {hi}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn duplicates_on_both_sides_of_the_query_in_one_scan_step() {
        // The query skips only itself: its duplicates before and after it in the sorted
        // order are neighbours at distance 0, ordered by index, for every k.
        let mut pts = vec![[0.5, 0.5]; 5];
        pts.extend((0..40).map(|t| [0.3 + 0.01 * t as f64, 0.5 + 0.001 * t as f64]));
        pts.extend([[0.5, 0.5]; 4]);
        for k in [1, 3, 4, 8, 9, 10, 30, 60] {
            check(&pts, k, 0.3, 0.005, 0.0, 1.0);
        }
    }

    #[test]
    fn duplicate_points_are_ordered_by_index() {
        let pts = [[0.3, 0.3]; 6];
        check(&pts, 3, 0.1, 0.01, 0.0, 1.0);
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        #[test]
        fn knn_matches_brute_force_2d(pts in prop::collection::vec(prop::array::uniform2(0.0..1.0f64), 1..120),
                                      k in 1usize..20, cell in 0.01..0.6f64, r0 in 0.001..0.5f64) {
            check(&pts, k, cell, r0, 0.0, 1.0);
        }
        #[test]
        fn knn_matches_brute_force_3d(pts in prop::collection::vec(prop::array::uniform3(0.0..1.0f64), 1..80),
                                      k in 1usize..20, cell in 0.01..0.6f64, r0 in 0.001..0.5f64) {
            check(&pts, k, cell, r0, 0.0, 1.0);
        }
        #[test]
        fn knn_matches_brute_force_far_from_origin(pts in prop::collection::vec(prop::array::uniform2(100.0..101.0f64), 1..80),
                                      k in 1usize..12, cell in 0.01..0.6f64, r0 in 0.001..0.5f64) {
            check(&pts, k, cell, r0, 100.0, 101.0);
        }
    }
}
