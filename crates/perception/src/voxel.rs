//! The sparse voxel grid behind instances and the environment map: per voxel the sum
//! and count of the points that fell in it, so merging two grids is adding counts and
//! the downsampled cloud is one centroid per voxel.

use nalgebra::{Point3, Vector3};
use rustc_hash::FxHashMap;

use crate::geometry::{EXTENT_LOWER_QUANTILE, EXTENT_UPPER_QUANTILE, quantile};

/// A voxel's integer coordinates: `floor(p / voxel)` per axis, saturating at the `i32`
/// range (points that far out share the edge voxels).
pub(crate) type Key = [i32; 3];

#[derive(Debug, Clone, Copy)]
struct Cell {
    sum: Vector3<f64>,
    count: u64,
}

/// Sparse voxels with point sums.
#[derive(Debug, Clone)]
pub(crate) struct VoxelGrid {
    inv: f64,
    cells: FxHashMap<Key, Cell>,
}

impl VoxelGrid {
    /// An empty grid; `voxel` is checked finite and positive by the callers.
    pub(crate) fn new(voxel: f64) -> Self {
        Self {
            inv: 1.0 / voxel,
            cells: FxHashMap::default(),
        }
    }

    #[inline]
    fn key(&self, p: &Point3<f64>) -> Key {
        [
            floor(p.x * self.inv),
            floor(p.y * self.inv),
            floor(p.z * self.inv),
        ]
    }

    /// Adds the finite points; returns how many were added.
    ///
    /// Consecutive points in one voxel (neighbouring pixels of a row) are summed before
    /// the hash map is touched.
    pub(crate) fn extend(&mut self, points: &[Point3<f64>]) -> usize {
        if self.cells.is_empty() {
            self.cells.reserve(points.len() / 4);
        }
        let mut added = 0;
        let mut run: Option<(Key, Cell)> = None;
        for p in points {
            if !p.iter().all(|x| x.is_finite()) {
                continue;
            }
            added += 1;
            let k = self.key(p);
            match &mut run {
                Some((rk, c)) if *rk == k => {
                    c.sum += p.coords;
                    c.count += 1;
                }
                _ => {
                    if let Some((rk, c)) = run.take() {
                        self.add_cell(rk, c);
                    }
                    run = Some((
                        k,
                        Cell {
                            sum: p.coords,
                            count: 1,
                        },
                    ));
                }
            }
        }
        if let Some((rk, c)) = run {
            self.add_cell(rk, c);
        }
        added
    }

    fn add_cell(&mut self, k: Key, c: Cell) {
        self.cells
            .entry(k)
            .and_modify(|s| {
                s.sum += c.sum;
                s.count += c.count;
            })
            .or_insert(c);
    }

    /// Adds another grid of the same voxel size (the larger absorbs the smaller).
    pub(crate) fn merge(&mut self, mut other: Self) {
        if other.cells.len() > self.cells.len() {
            std::mem::swap(&mut self.cells, &mut other.cells);
        }
        for (k, c) in other.cells {
            self.add_cell(k, c);
        }
    }

    pub(crate) fn len(&self) -> usize {
        self.cells.len()
    }

    pub(crate) fn is_empty(&self) -> bool {
        self.cells.is_empty()
    }

    /// One centroid per voxel, in key order.
    pub(crate) fn centroids(&self) -> Vec<Point3<f64>> {
        let mut cells: Vec<(&Key, &Cell)> = self.cells.iter().collect();
        cells.sort_unstable_by_key(|(k, _)| **k);
        cells.into_iter().map(|(_, c)| centroid(c)).collect()
    }

    /// One centroid per voxel, in the map's order (for order-free statistics).
    pub(crate) fn centroids_unordered(&self) -> Vec<Point3<f64>> {
        self.cells.values().map(centroid).collect()
    }

    /// The cached figures of the grid; `None` when empty.
    pub(crate) fn summary(&self) -> Option<Summary> {
        if self.cells.is_empty() {
            return None;
        }
        let mut lo = [i32::MAX; 3];
        let mut hi = [i32::MIN; 3];
        for k in self.cells.keys() {
            for a in 0..3 {
                lo[a] = lo[a].min(k[a]);
                hi[a] = hi[a].max(k[a]);
            }
        }
        let centroids = self.centroids_unordered();
        #[allow(
            clippy::cast_precision_loss,
            reason = "voxel counts are far below 2^52"
        )]
        let n = centroids.len() as f64;
        let mean = centroids.iter().fold(Vector3::zeros(), |s, p| s + p.coords) / n;
        let mut inner_lo = Point3::origin();
        let mut inner_hi = Point3::origin();
        let mut axis = Vec::with_capacity(centroids.len());
        for a in 0..3 {
            axis.clear();
            axis.extend(centroids.iter().map(|p| p[a]));
            inner_lo[a] = quantile(&mut axis, EXTENT_LOWER_QUANTILE);
            inner_hi[a] = quantile(&mut axis, EXTENT_UPPER_QUANTILE);
        }
        Some(Summary {
            lo,
            hi,
            centroid: Point3::from(mean),
            inner_lo,
            inner_hi,
        })
    }

    /// The share of the smaller grid's voxels that have a voxel of the larger grid
    /// within one voxel (the 3x3x3 block around them); 0 when either is empty.
    pub(crate) fn overlap(&self, a: &Summary, other: &Self, b: &Summary) -> f64 {
        if !a.touches(b, 1) {
            return 0.0;
        }
        let (small, large) = if self.len() <= other.len() {
            (self, other)
        } else {
            (other, self)
        };
        let shared = small.cells.keys().filter(|k| large.near(k)).count();
        share(shared, small.len())
    }

    /// The share of the smaller grid's voxel centroids that lie inside the larger
    /// grid's robust box ([`Summary`]'s `inner_lo..inner_hi`) grown by `margin` voxels on
    /// every side; 0 when either is empty. Ties in size compare `self` against `other`.
    pub(crate) fn containment(&self, a: &Summary, other: &Self, b: &Summary, margin: i32) -> f64 {
        if !a.touches(b, margin) {
            return 0.0;
        }
        let ((small, _), (_, large_summary)) = if self.len() <= other.len() {
            ((self, a), (other, b))
        } else {
            ((other, b), (self, a))
        };
        let grow = f64::from(margin) / self.inv;
        let lo = large_summary.inner_lo.coords.add_scalar(-grow);
        let hi = large_summary.inner_hi.coords.add_scalar(grow);
        let inside = small
            .cells
            .values()
            .map(centroid)
            .filter(|p| (0..3).all(|i| lo[i] <= p[i] && p[i] <= hi[i]))
            .count();
        share(inside, small.len())
    }

    /// Whether a voxel is in the grid or next to one that is.
    fn near(&self, k: &Key) -> bool {
        if self.cells.contains_key(k) {
            return true;
        }
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    let n = [
                        k[0].saturating_add(dx),
                        k[1].saturating_add(dy),
                        k[2].saturating_add(dz),
                    ];
                    if self.cells.contains_key(&n) {
                        return true;
                    }
                }
            }
        }
        false
    }
}

/// Cached figures of a grid for the fusion tests.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Summary {
    /// The lowest key per axis.
    pub(crate) lo: Key,
    /// The highest key per axis.
    pub(crate) hi: Key,
    /// The mean of the voxel centroids (every voxel weighs the same, so a near view's
    /// dense pixels do not outweigh a far view's).
    pub(crate) centroid: Point3<f64>,
    /// The per-axis [`EXTENT_LOWER_QUANTILE`] of the voxel centroids.
    pub(crate) inner_lo: Point3<f64>,
    /// The per-axis [`EXTENT_UPPER_QUANTILE`] of the voxel centroids.
    pub(crate) inner_hi: Point3<f64>,
}

impl Summary {
    /// Whether the key boxes come within `margin` voxels of each other on every axis.
    fn touches(&self, other: &Self, margin: i32) -> bool {
        (0..3).all(|i| {
            self.lo[i].saturating_sub(margin) <= other.hi[i]
                && other.lo[i].saturating_sub(margin) <= self.hi[i]
        })
    }
}

#[allow(
    clippy::cast_precision_loss,
    reason = "voxel counts are far below 2^52"
)]
fn share(part: usize, whole: usize) -> f64 {
    if whole == 0 {
        0.0
    } else {
        part as f64 / whole as f64
    }
}

/// `floor(x)` as an `i32`, saturating at the `i32` range (`f64::floor` is a libm call
/// on baseline x86-64).
#[inline]
#[allow(
    clippy::cast_possible_truncation,
    reason = "float-to-int casts saturate, which is the documented edge behaviour"
)]
fn floor(x: f64) -> i32 {
    let t = x as i32;
    if f64::from(t) > x {
        t.saturating_sub(1)
    } else {
        t
    }
}

#[allow(
    clippy::cast_precision_loss,
    reason = "point counts are far below 2^52"
)]
fn centroid(c: &Cell) -> Point3<f64> {
    Point3::from(c.sum / c.count as f64)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, reason = "tests")]

    use super::*;

    #[test]
    fn sums_counts_and_overlap() {
        let mut g = VoxelGrid::new(0.1);
        let added = g.extend(&[
            Point3::new(0.01, 0.02, 0.03),
            Point3::new(0.03, 0.04, 0.05),
            Point3::new(-0.01, 0.0, 0.0),
            Point3::new(f64::NAN, 0.0, 0.0),
            Point3::new(1e300, 0.0, 0.0),
        ]);
        assert_eq!(added, 4);
        assert_eq!(g.len(), 3);
        let c = g.centroids();
        // Key order: [-1, 0, 0] then [0, 0, 0] then the saturated [i32::MAX, 0, 0].
        assert!((c[0] - Point3::new(-0.01, 0.0, 0.0)).norm() < 1e-12);
        assert!((c[1] - Point3::new(0.02, 0.03, 0.04)).norm() < 1e-12);
        assert!(c[2].x > 1e299);

        // Two 10-voxel rows; the second starts 2 voxels above (touching within one
        // voxel only where dilated: none), then 1 voxel above (all near).
        let row = |z: f64| {
            let mut g = VoxelGrid::new(0.1);
            g.extend(
                &(0..10)
                    .map(|i| Point3::new(0.05 + 0.1 * f64::from(i), 0.05, z))
                    .collect::<Vec<_>>(),
            );
            g
        };
        let a = row(0.05);
        let (b, c) = (row(0.25), row(0.15));
        let (sa, sb, sc) = (
            a.summary().unwrap(),
            b.summary().unwrap(),
            c.summary().unwrap(),
        );
        assert!(a.overlap(&sa, &b, &sb).abs() < 1e-12);
        assert!((a.overlap(&sa, &c, &sc) - 1.0).abs() < 1e-12);
        assert_eq!(sa.lo, [0, 0, 0]);
        assert_eq!(sa.hi, [9, 0, 0]);
        assert!((sa.centroid - Point3::new(0.5, 0.05, 0.05)).norm() < 1e-12);

        let mut m = a.clone();
        m.merge(c);
        assert_eq!(m.len(), 20);
        assert!(VoxelGrid::new(0.1).summary().is_none());
    }

    #[test]
    fn floor_saturates() {
        for (x, want) in [
            (2.5, 2),
            (-2.5, -3),
            (-3.0, -3),
            (0.0, 0),
            (-0.0, 0),
            (-1e-300, -1),
            (1e300, i32::MAX),
            (-1e300, i32::MIN),
            (f64::from(i32::MIN) - 0.5, i32::MIN),
        ] {
            assert_eq!(floor(x), want, "{x}");
        }
    }
}
