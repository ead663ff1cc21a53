//! The 3-D voxel environment map: a regular occupancy grid over the scene's bounds.
//!
//! # Cell ↔ metre convention
//!
//! A grid has an `origin` (the lower corner of its bounds, metres, map frame), an edge
//! length `resolution` (metres) and `dims = [nx, ny, nz]` cells per axis. Cell `i` along
//! an axis covers the half-open interval `[origin + i·res, origin + (i+1)·res)` and its
//! centre is at `origin + (i + ½)·res`. A point `p` lies in cell `floor((p - origin)/res)`;
//! points on the grid's upper faces belong to the last cell. Cells are stored row-major
//! with x fastest: `index = (iz·ny + iy)·nx + ix`, one bit per cell in a flat `Vec<u64>`.
//!
//! Boxes are voxelised conservatively: every cell the box overlaps with positive volume is
//! occupied, so a 10 cm wall at 5 cm resolution that starts on a cell face fills exactly
//! two cells, and a box thinner than a cell still fills one.

use nalgebra::Point3;

use crate::error::{Error, Result};
use crate::nav::NavGrid;

/// The most cells a grid may have (2^31: 256 MiB of occupancy bits).
pub const MAX_CELLS: usize = 1 << 31;

/// Tolerance, in cell units, for floating-point noise when snapping metres to cell faces
/// (`0.1 / 0.05` is `2.0000000000000004`).
pub(crate) const SNAP_EPS: f64 = 1e-6;

/// Number of cells needed to cover `extent` metres at `resolution`.
pub(crate) fn cells_for(extent: f64, resolution: f64) -> usize {
    let n = (extent / resolution - SNAP_EPS).ceil();
    if n < 1.0 { 1 } else { n as usize }
}

/// A fixed-size bitset, one bit per cell.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Bits {
    words: Vec<u64>,
    len: usize,
}

impl Bits {
    pub(crate) fn new(len: usize) -> Self {
        Self {
            words: vec![0; len.div_ceil(64)],
            len,
        }
    }

    #[inline]
    pub(crate) fn get(&self, i: usize) -> bool {
        self.words[i / 64] >> (i % 64) & 1 == 1
    }

    #[inline]
    pub(crate) fn set(&mut self, i: usize, value: bool) {
        let mask = 1u64 << (i % 64);
        if value {
            self.words[i / 64] |= mask;
        } else {
            self.words[i / 64] &= !mask;
        }
    }

    /// Set bits `start..end` (one contiguous run).
    pub(crate) fn set_range(&mut self, start: usize, end: usize) {
        for i in start..end {
            self.set(i, true);
        }
    }

    pub(crate) fn count_ones(&self) -> usize {
        self.words.iter().map(|w| w.count_ones() as usize).sum()
    }

    /// Indices of the set bits, in increasing order.
    pub(crate) fn iter_ones(&self) -> impl Iterator<Item = usize> + '_ {
        self.words.iter().enumerate().flat_map(|(w, &word)| {
            let mut rest = word;
            std::iter::from_fn(move || {
                if rest == 0 {
                    return None;
                }
                let bit = rest.trailing_zeros() as usize;
                rest &= rest - 1;
                Some(w * 64 + bit)
            })
        })
    }

    pub(crate) fn len(&self) -> usize {
        self.len
    }
}

/// What [`VoxelMap::insert_points`] did with a point cloud.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct PointImport {
    /// Points that fell inside the grid (each marks its cell occupied).
    pub inserted: usize,
    /// Finite points outside the grid's bounds (ignored).
    pub outside: usize,
    /// Points with a NaN or infinite coordinate (ignored).
    pub non_finite: usize,
}

/// 3-D occupancy grid over axis-aligned bounds (see the module docs for the convention).
#[derive(Debug, Clone, PartialEq)]
pub struct VoxelMap {
    origin: Point3<f64>,
    resolution: f64,
    dims: [usize; 3],
    bits: Bits,
}

impl VoxelMap {
    /// An empty map covering `[min, max]` at `resolution` metres per cell. The number of
    /// cells per axis is `ceil((max - min) / resolution)` (at least 1), so the grid's upper
    /// corner may lie up to one cell beyond `max`.
    ///
    /// # Errors
    /// Non-finite or inverted bounds, a resolution that is not positive and finite, or more
    /// than [`MAX_CELLS`] cells.
    pub fn new(min: Point3<f64>, max: Point3<f64>, resolution: f64) -> Result<Self> {
        check_resolution(resolution)?;
        let finite = min.iter().chain(max.iter()).all(|v| v.is_finite());
        if !finite || (0..3).any(|a| min[a] >= max[a]) {
            return Err(Error::InvalidBounds {
                min: [min.x, min.y, min.z],
                max: [max.x, max.y, max.z],
            });
        }
        let dims = [0, 1, 2].map(|a| cells_for(max[a] - min[a], resolution));
        Self::with_dims(min, resolution, dims)
    }

    /// An empty map with its lower corner at `origin` and `dims` cells per axis.
    ///
    /// # Errors
    /// A non-finite origin, a bad resolution, a zero extent or too many cells.
    pub fn with_dims(origin: Point3<f64>, resolution: f64, dims: [usize; 3]) -> Result<Self> {
        check_resolution(resolution)?;
        if !origin.iter().all(|v| v.is_finite()) || dims.contains(&0) {
            let max = [0, 1, 2].map(|a| origin[a] + dims[a] as f64 * resolution);
            return Err(Error::InvalidBounds {
                min: [origin.x, origin.y, origin.z],
                max,
            });
        }
        let cells = dims
            .iter()
            .try_fold(1usize, |acc, &n| acc.checked_mul(n))
            .filter(|&c| c <= MAX_CELLS)
            .ok_or_else(|| Error::TooManyCells {
                dims: dims.to_vec(),
                cells: dims.iter().fold(1usize, |acc, &n| acc.saturating_mul(n)),
                limit: MAX_CELLS,
            })?;
        Ok(Self {
            origin,
            resolution,
            dims,
            bits: Bits::new(cells),
        })
    }

    /// Lower corner of the grid, metres.
    pub fn origin(&self) -> Point3<f64> {
        self.origin
    }

    /// Upper corner of the grid: `origin + dims · resolution`.
    pub fn upper(&self) -> Point3<f64> {
        Point3::from([0, 1, 2].map(|a| self.origin[a] + self.dims[a] as f64 * self.resolution))
    }

    /// Cell edge length, metres.
    pub fn resolution(&self) -> f64 {
        self.resolution
    }

    /// Cells per axis, `[nx, ny, nz]`.
    pub fn dims(&self) -> [usize; 3] {
        self.dims
    }

    /// Total number of cells.
    pub fn len(&self) -> usize {
        self.bits.len()
    }

    /// Whether the grid has no cells (never true for a constructed map).
    pub fn is_empty(&self) -> bool {
        self.bits.len() == 0
    }

    /// Flat index of a cell (x fastest). The cell must be inside the grid.
    #[inline]
    pub fn index(&self, cell: [usize; 3]) -> usize {
        let [nx, ny, _] = self.dims;
        (cell[2] * ny + cell[1]) * nx + cell[0]
    }

    /// The cell containing `p`, or `None` outside the grid or for non-finite `p`.
    pub fn cell_of(&self, p: &Point3<f64>) -> Option<[usize; 3]> {
        let mut cell = [0; 3];
        for (a, slot) in cell.iter_mut().enumerate() {
            *slot = axis_cell(p[a], self.origin[a], self.resolution, self.dims[a])?;
        }
        Some(cell)
    }

    /// Centre of a cell, metres.
    pub fn cell_center(&self, cell: [usize; 3]) -> Point3<f64> {
        Point3::from([0, 1, 2].map(|a| self.origin[a] + (cell[a] as f64 + 0.5) * self.resolution))
    }

    /// Whether a cell is occupied. The cell must be inside the grid.
    #[inline]
    pub fn is_occupied(&self, cell: [usize; 3]) -> bool {
        self.bits.get(self.index(cell))
    }

    /// Whether the cell containing `p` is occupied (`false` outside the grid).
    pub fn is_occupied_at(&self, p: &Point3<f64>) -> bool {
        self.cell_of(p).is_some_and(|c| self.is_occupied(c))
    }

    /// Mark one cell occupied or free. The cell must be inside the grid.
    pub fn set_occupied(&mut self, cell: [usize; 3], occupied: bool) {
        let i = self.index(cell);
        self.bits.set(i, occupied);
    }

    /// Mark every cell overlapping the axis-aligned box `[min, max]` occupied (clipped to
    /// the grid). Returns how many cells the box covers inside the grid.
    pub fn fill_box(&mut self, min: &Point3<f64>, max: &Point3<f64>) -> usize {
        let mut lo = [0usize; 3];
        let mut hi = [0usize; 3];
        for a in 0..3 {
            let (l, h) = axis_range(
                min[a],
                max[a],
                self.origin[a],
                self.resolution,
                self.dims[a],
            );
            if l >= h {
                return 0;
            }
            lo[a] = l;
            hi[a] = h;
        }
        for iz in lo[2]..hi[2] {
            for iy in lo[1]..hi[1] {
                let start = self.index([lo[0], iy, iz]);
                self.bits.set_range(start, start + (hi[0] - lo[0]));
            }
        }
        (hi[0] - lo[0]) * (hi[1] - lo[1]) * (hi[2] - lo[2])
    }

    /// Point-cloud import: mark the cell of every point occupied. Points outside the grid
    /// or with non-finite coordinates are counted and ignored.
    pub fn insert_points<I>(&mut self, points: I) -> PointImport
    where
        I: IntoIterator<Item = Point3<f64>>,
    {
        let mut report = PointImport::default();
        for p in points {
            if !p.iter().all(|v| v.is_finite()) {
                report.non_finite += 1;
            } else if let Some(cell) = self.cell_of(&p) {
                self.set_occupied(cell, true);
                report.inserted += 1;
            } else {
                report.outside += 1;
            }
        }
        report
    }

    /// Voxelise an `N x 3` point cloud given as rows `[x, y, z]` into a new map over
    /// `[min, max]` at `resolution`.
    ///
    /// # Errors
    /// As [`VoxelMap::new`].
    pub fn from_points(
        min: Point3<f64>,
        max: Point3<f64>,
        resolution: f64,
        points: &[[f64; 3]],
    ) -> Result<(Self, PointImport)> {
        let mut map = Self::new(min, max, resolution)?;
        let report = map.insert_points(points.iter().map(|&p| Point3::from(p)));
        Ok((map, report))
    }

    /// Number of occupied cells.
    pub fn occupied_count(&self) -> usize {
        self.bits.count_ones()
    }

    /// Fraction of cells that are occupied, in `[0, 1]`.
    pub fn occupied_fraction(&self) -> f64 {
        self.occupied_count() as f64 / self.len() as f64
    }

    /// The occupied cells, in flat-index order.
    pub fn occupied_cells(&self) -> impl Iterator<Item = [usize; 3]> + '_ {
        let [nx, ny, _] = self.dims;
        self.bits
            .iter_ones()
            .map(move |i| [i % nx, (i / nx) % ny, i / (nx * ny)])
    }

    /// The 2-D navigation view for a robot standing on `floor` (metres, map z) that is
    /// `height` metres tall: a column is blocked when any voxel whose centre lies in
    /// `[floor, floor + height]` is occupied. Obstacles entirely below the floor (a floor
    /// slab) or above the robot (a ceiling, a shelf top above its head) do not block.
    ///
    /// # Errors
    /// A non-finite floor or height, or a negative height.
    pub fn nav_grid(&self, floor: f64, height: f64) -> Result<NavGrid> {
        if !floor.is_finite() || !height.is_finite() || height < 0.0 {
            return Err(Error::InvalidHeightBand { floor, height });
        }
        let [nx, ny, nz] = self.dims;
        let res = self.resolution;
        let eps = SNAP_EPS * res;
        let band: Vec<usize> = (0..nz)
            .filter(|&iz| {
                let zc = self.origin.z + (iz as f64 + 0.5) * res;
                zc >= floor - eps && zc <= floor + height + eps
            })
            .collect();
        let mut occupied = vec![false; nx * ny];
        for &iz in &band {
            let layer = iz * nx * ny;
            for (j, slot) in occupied.iter_mut().enumerate() {
                *slot |= self.bits.get(layer + j);
            }
        }
        NavGrid::from_occupancy(
            nalgebra::Point2::new(self.origin.x, self.origin.y),
            res,
            [nx, ny],
            &occupied,
        )
    }
}

pub(crate) fn check_resolution(resolution: f64) -> Result<()> {
    if resolution.is_finite() && resolution > 0.0 {
        Ok(())
    } else {
        Err(Error::InvalidResolution { value: resolution })
    }
}

/// Cell index of coordinate `v` along one axis, `None` outside `[origin, origin + n·res]`.
pub(crate) fn axis_cell(v: f64, origin: f64, res: f64, n: usize) -> Option<usize> {
    let t = (v - origin) / res;
    if !t.is_finite() || t < -SNAP_EPS || t > n as f64 + SNAP_EPS {
        return None;
    }
    // `as` truncates toward zero, which is the floor for the non-negative `t.max(0.0)`
    // (and needs no libm call on baseline x86-64).
    Some((t.max(0.0) as usize).min(n - 1))
}

/// Half-open cell range `[lo, hi)` overlapped with positive length by `[min, max]`.
fn axis_range(min: f64, max: f64, origin: f64, res: f64, n: usize) -> (usize, usize) {
    if !(min.is_finite() && max.is_finite()) || max <= min {
        return (0, 0);
    }
    let lo = ((min - origin) / res + SNAP_EPS).floor();
    let hi = ((max - origin) / res - SNAP_EPS).ceil();
    let clamp = |v: f64| v.clamp(0.0, n as f64) as usize;
    let (lo, hi) = (clamp(lo), clamp(hi));
    // A box thinner than the snapping tolerance still covers the cell it sits in.
    if hi <= lo && lo < n && ((max - origin) / res) > lo as f64 && ((min - origin) / res) < n as f64
    {
        return (lo, lo + 1);
    }
    (lo, hi)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn map(max: [f64; 3], res: f64) -> VoxelMap {
        VoxelMap::new(Point3::origin(), Point3::from(max), res).unwrap()
    }

    #[test]
    fn dims_round_up_and_tolerate_float_noise() {
        let m = map([12.0, 10.0, 2.5], 0.05);
        assert_eq!(m.dims(), [240, 200, 50]);
        let m = map([0.3, 0.1, 0.12], 0.05);
        assert_eq!(m.dims(), [6, 2, 3]);
        assert!((m.upper().z - 0.15).abs() < 1e-12);
    }

    #[test]
    fn rejects_bad_geometry() {
        let o = Point3::origin();
        assert!(matches!(
            VoxelMap::new(o, Point3::new(1.0, 1.0, 1.0), 0.0),
            Err(Error::InvalidResolution { .. })
        ));
        assert!(matches!(
            VoxelMap::new(o, Point3::new(1.0, 1.0, 1.0), f64::NAN),
            Err(Error::InvalidResolution { .. })
        ));
        assert!(matches!(
            VoxelMap::new(o, Point3::new(1.0, 0.0, 1.0), 0.1),
            Err(Error::InvalidBounds { .. })
        ));
        assert!(matches!(
            VoxelMap::new(o, Point3::new(1e6, 1e6, 1e6), 0.01),
            Err(Error::TooManyCells { .. })
        ));
        assert!(matches!(
            VoxelMap::with_dims(o, 0.1, [usize::MAX, 2, 2]),
            Err(Error::TooManyCells { .. })
        ));
    }

    #[test]
    fn wall_on_cell_faces_fills_exactly_its_cells() {
        let mut m = map([1.0, 1.0, 1.0], 0.05);
        let n = m.fill_box(&Point3::new(0.0, 0.0, 0.0), &Point3::new(1.0, 0.1, 0.5));
        assert_eq!(n, 20 * 2 * 10);
        assert_eq!(m.occupied_count(), 400);
        assert!(m.is_occupied([0, 1, 9]));
        assert!(!m.is_occupied([0, 2, 0]));
        assert!(!m.is_occupied([0, 0, 10]));
    }

    #[test]
    fn thin_box_fills_one_layer_and_outside_box_nothing() {
        let mut m = map([1.0, 1.0, 1.0], 0.1);
        assert_eq!(
            m.fill_box(
                &Point3::new(0.21, 0.21, 0.5),
                &Point3::new(0.22, 0.22, 0.5000001)
            ),
            1
        );
        assert!(m.is_occupied([2, 2, 5]));
        assert_eq!(
            m.fill_box(&Point3::new(2.0, 0.0, 0.0), &Point3::new(3.0, 1.0, 1.0)),
            0
        );
        // Clipped to the grid.
        assert_eq!(
            m.fill_box(&Point3::new(-5.0, -5.0, -5.0), &Point3::new(0.1, 0.1, 0.1)),
            1
        );
    }

    #[test]
    fn point_import_counts_and_snaps() {
        let pts = [
            [0.01, 0.01, 0.01],
            [1.0, 1.0, 1.0], // on the upper faces: last cell
            [1.5, 0.0, 0.0],
            [f64::NAN, 0.0, 0.0],
            [0.55, 0.05, 0.95],
        ];
        let (m, r) =
            VoxelMap::from_points(Point3::origin(), Point3::new(1.0, 1.0, 1.0), 0.1, &pts).unwrap();
        assert_eq!(
            r,
            PointImport {
                inserted: 3,
                outside: 1,
                non_finite: 1
            }
        );
        assert!(m.is_occupied([0, 0, 0]));
        assert!(m.is_occupied([9, 9, 9]));
        assert!(m.is_occupied([5, 0, 9]));
        assert_eq!(m.occupied_count(), 3);
    }

    #[test]
    fn occupied_cells_round_trip_through_centres() {
        let mut m = map([2.0, 1.5, 1.0], 0.05);
        m.fill_box(&Point3::new(0.3, 0.2, 0.0), &Point3::new(0.7, 0.9, 0.4));
        let centres: Vec<[f64; 3]> = m
            .occupied_cells()
            .map(|c| {
                let p = m.cell_center(c);
                // Stored as float32 in scene MCAPs.
                [p.x as f32 as f64, p.y as f32 as f64, p.z as f32 as f64]
            })
            .collect();
        let (back, r) =
            VoxelMap::from_points(Point3::origin(), Point3::new(2.0, 1.5, 1.0), 0.05, &centres)
                .unwrap();
        assert_eq!(r.inserted, centres.len());
        assert_eq!(back, m);
    }

    #[test]
    fn nav_view_uses_the_height_band() {
        let mut m = map([1.0, 1.0, 2.0], 0.1);
        m.fill_box(&Point3::new(0.0, 0.0, 1.5), &Point3::new(0.5, 1.0, 2.0)); // shelf overhead
        m.fill_box(&Point3::new(0.8, 0.8, 0.0), &Point3::new(0.9, 0.9, 0.3)); // box on floor
        let nav = m.nav_grid(0.0, 0.9).unwrap();
        assert_eq!(nav.dims(), [10, 10]);
        assert!(!nav.is_occupied([2, 2]));
        assert!(nav.is_occupied([8, 8]));
        let tall = m.nav_grid(0.0, 1.8).unwrap();
        assert!(tall.is_occupied([2, 2]));
        assert!(m.nav_grid(0.0, -1.0).is_err());
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]

        /// fill_box marks exactly the cells whose interiors the box overlaps (brute force
        /// over cells with exact rational-free reasoning: test on a 0.25 m grid).
        #[test]
        fn fill_box_matches_cell_overlap(
            a in prop::array::uniform3(-0.5..2.5f64),
            b in prop::array::uniform3(-0.5..2.5f64),
        ) {
            let mut m = map([2.0, 2.0, 2.0], 0.25);
            let lo = Point3::from([0, 1, 2].map(|i| a[i].min(b[i])));
            let hi = Point3::from([0, 1, 2].map(|i| a[i].max(b[i])));
            m.fill_box(&lo, &hi);
            for iz in 0..8 { for iy in 0..8 { for ix in 0..8 {
                let c = [ix, iy, iz];
                let overlaps = (0..3).all(|k| {
                    let c0 = c[k] as f64 * 0.25;
                    let c1 = c0 + 0.25;
                    hi[k].min(c1) - lo[k].max(c0) > 1e-6 * 0.25
                });
                // Boxes thinner than the tolerance on some axis may fill their one cell.
                let thin = (0..3).any(|k| hi[k] - lo[k] <= 1e-6);
                if !thin {
                    prop_assert_eq!(m.is_occupied(c), overlaps, "cell {:?}", c);
                }
            }}}
        }

        #[test]
        fn every_inserted_point_lies_in_its_cell(p in prop::array::uniform3(0.0..3.0f64)) {
            let mut m = map([3.0, 3.0, 3.0], 0.07);
            let p = Point3::from(p);
            let r = m.insert_points([p]);
            prop_assert_eq!(r.inserted, 1);
            let c = m.cell_of(&p).unwrap();
            let centre = m.cell_center(c);
            for k in 0..3 {
                prop_assert!((p[k] - centre[k]).abs() <= 0.035 + 1e-9);
            }
        }
    }
}
