//! Exact validity checkers for the two rules of `fmt-bench-problem/1`.
//!
//! * [`DiscBoxes`] ("disc_vs_boxes"): a disc (ball) of radius `r` among axis-aligned
//!   boxes. A fine grid marks the cells that are wholly valid or wholly invalid, which
//!   answers most queries with one look-up; elsewhere exact point-box distances, with a
//!   coarser grid listing per cell only the boxes that come within `r` of it. Every
//!   answer is the exact rule's.
//! * [`VoxelEdt`] ("voxel_edt"): voxel occupancy from box membership of voxel centres, the
//!   exact squared EDT (`limp_tpsm::edt`), and a precomputed valid-voxel table.
//!
//! Motions are checked at interior states spaced at most `edge_check_resolution` apart
//! (OMPL's `DiscreteMotionValidator`), in bisection order. Both offer FMT* sampling cells
//! (blocks of 4 fine cells or voxels per axis that are not wholly invalid), so that fewer
//! draws are rejected: 13,039 -> 6,079 draws for 5,000 samples on 2d_boxes200 (seed 1),
//! 22,341 -> 11,089 on 3d_voxel_boxes80.

use limp_fmt_star::{SamplingCells, ValidityChecker, check_motion_discrete};

use crate::problem::{BoxSpec, Collision, Problem};

fn to_array<const D: usize>(v: &[f64]) -> [f64; D] {
    let mut a = [0.0; D];
    a.copy_from_slice(&v[..D]);
    a
}

#[inline]
fn in_box<const D: usize>(p: &[f64; D], lo: &[f64; D], hi: &[f64; D]) -> bool {
    (0..D).all(|k| p[k] >= lo[k] && p[k] <= hi[k])
}

/// Squared Euclidean distance from a point to a box (0 inside).
#[inline]
#[must_use]
pub fn sq_dist_point_box<const D: usize>(p: &[f64; D], lo: &[f64; D], hi: &[f64; D]) -> f64 {
    let mut s = 0.0;
    for k in 0..D {
        let d = (lo[k] - p[k]).max(p[k] - hi[k]).max(0.0);
        s += d * d;
    }
    s
}

fn sq_dist_box_box<const D: usize>(
    alo: &[f64; D],
    ahi: &[f64; D],
    blo: &[f64; D],
    bhi: &[f64; D],
) -> f64 {
    let mut s = 0.0;
    for k in 0..D {
        let d = (blo[k] - ahi[k]).max(alo[k] - bhi[k]).max(0.0);
        s += d * d;
    }
    s
}

/// "disc_vs_boxes": `p` is valid iff it lies in the state bounds and its distance to every
/// box exceeds the robot radius.
#[derive(Debug, Clone)]
pub struct DiscBoxes<const D: usize> {
    lo: [f64; D],
    hi: [f64; D],
    r2: f64,
    boxes: Vec<([f64; D], [f64; D])>,
    inv_cell: f64,
    dims: [usize; D],
    strides: [usize; D],
    cell_start: Vec<u32>,
    cell_boxes: Vec<u32>,
    resolution: f64,
    fine: FineCells<D>,
    sampling: Option<SamplingCells>,
}

/// Fine cells (voxels) per axis of a sampling cell: a sampling cell is left out when all
/// its fine cells (voxels) are wholly invalid.
const SAMPLING_BLOCK: usize = 4;

/// The sampling cells of a grid from `origin` with cells of side `cell` and `dims`: the
/// blocks of `block` cells per axis of which `keep` holds for some cell (by index), or
/// `None` if the blocks do not fit `u16` coordinates.
fn blocks_with<const D: usize>(
    origin: &[f64; D],
    cell: f64,
    dims: &[usize; D],
    strides: &[usize; D],
    block: usize,
    keep: impl Fn(usize) -> bool,
) -> Option<SamplingCells> {
    let bdims: [usize; D] = std::array::from_fn(|k| dims[k].div_ceil(block));
    if bdims.iter().any(|&b| b > usize::from(u16::MAX)) {
        return None;
    }
    let mut coords = Vec::new();
    let (zero, top) = ([0usize; D], bdims.map(|b| b - 1));
    let mut b = zero;
    loop {
        let lo: [usize; D] = std::array::from_fn(|k| b[k] * block);
        let hi: [usize; D] = std::array::from_fn(|k| (lo[k] + block).min(dims[k]) - 1);
        let mut c = lo;
        let any = loop {
            if keep((0..D).map(|k| c[k] * strides[k]).sum()) {
                break true;
            }
            if !next_index(&mut c, &lo, &hi) {
                break false;
            }
        };
        if any {
            #[allow(clippy::cast_possible_truncation, reason = "checked to fit u16")]
            coords.extend(b.iter().map(|&v| v as u16));
        }
        if !next_index(&mut b, &zero, &top) {
            break;
        }
    }
    #[allow(clippy::cast_precision_loss, reason = "small")]
    SamplingCells::new(origin.to_vec(), cell * block as f64, coords)
}

/// A fine cell whose states are all valid.
const FREE: u8 = 0;
/// A fine cell whose states are all invalid.
const BLOCKED: u8 = 1;
/// A fine cell with valid and invalid states, or too close to call.
const MIXED: u8 = 2;

/// The fine grid of [`DiscBoxes`]: per cell [`FREE`], [`BLOCKED`] or [`MIXED`].
#[derive(Debug, Clone)]
struct FineCells<const D: usize> {
    cell: f64,
    inv_cell: f64,
    dims: [usize; D],
    strides: [usize; D],
    class: Vec<u8>,
}

/// Per-axis grid dimensions of cells of side about `cell` over `[lo, hi]` with at most
/// `max_cells` cells (the side grows until they fit), with the side used.
fn grid_dims<const D: usize>(
    lo: &[f64; D],
    hi: &[f64; D],
    cell: f64,
    max_cells: f64,
) -> ([usize; D], [usize; D], f64) {
    let mut cell = cell.max(1e-6);
    while (0..D)
        .map(|k| ((hi[k] - lo[k]) / cell).ceil().max(1.0))
        .product::<f64>()
        > max_cells
    {
        cell *= 1.5;
    }
    let mut dims = [1usize; D];
    let mut strides = [1usize; D];
    let mut total = 1usize;
    for k in 0..D {
        #[allow(
            clippy::cast_possible_truncation,
            clippy::cast_sign_loss,
            reason = "bounded above"
        )]
        let d = ((hi[k] - lo[k]) / cell).ceil().max(1.0) as usize;
        dims[k] = d;
        strides[k] = total;
        total *= d;
    }
    (dims, strides, cell)
}

/// The cell of `x` along axis `k` of a grid from `lo` (clamped into `0..dims`).
#[inline]
fn axis_cell(x: f64, lo: f64, inv_cell: f64, dims: usize) -> usize {
    // Truncation is floor for positive values (and avoids a libm call).
    let x = (x - lo) * inv_cell;
    #[allow(
        clippy::cast_possible_truncation,
        clippy::cast_sign_loss,
        reason = "clamped"
    )]
    let i = if x <= 0.0 {
        0
    } else {
        (x as usize).min(dims - 1)
    };
    i
}

/// Steps the grid index `idx` through the box `first..=last` (axis 0 fastest); false
/// once it has passed the last index.
fn next_index<const D: usize>(idx: &mut [usize; D], first: &[usize; D], last: &[usize; D]) -> bool {
    for k in 0..D {
        if idx[k] < last[k] {
            idx[k] += 1;
            return true;
        }
        idx[k] = first[k];
    }
    false
}

/// Whether bit `v` of the bit table `words` is set.
#[inline]
fn bit(words: &[u64], v: usize) -> bool {
    (words[v / 64] >> (v % 64)) & 1 == 1
}

impl<const D: usize> FineCells<D> {
    /// The blocks of `block` cells per axis (from `lo`) that are not wholly blocked: every
    /// valid state lies in one (a state in a blocked cell is invalid).
    fn sampling_cells(&self, lo: &[f64; D], block: usize) -> Option<SamplingCells> {
        blocks_with(lo, self.cell, &self.dims, &self.strides, block, |c| {
            self.class[c] != BLOCKED
        })
    }

    /// Classifies the cells of side about `cell` over `[lo, hi]` against `boxes` and the
    /// squared radius `r2`. A cell is enlarged by a relative `1e-9` before it is
    /// classified, and the comparisons keep a relative `1e-9` from `r2`, so that a state
    /// rounded into a neighbouring cell, or a distance rounded differently, never gets
    /// an answer other than the exact rule's.
    fn new(
        lo: &[f64; D],
        hi: &[f64; D],
        cell: f64,
        r2: f64,
        boxes: &[([f64; D], [f64; D])],
    ) -> Self {
        let (dims, strides, cell) = grid_dims(lo, hi, cell, 4.0e6);
        let total: usize = dims.iter().product();
        let mut class = vec![FREE; total];
        let scale = lo
            .iter()
            .chain(hi.iter())
            .fold(1.0f64, |m, v| m.max(v.abs()));
        let eps = 1e-9 * scale;
        let r = r2.sqrt();
        let (touch, inside) = (r2 * (1.0 + 1e-9) + 1e-12, r2 * (1.0 - 1e-9) - 1e-12);
        let inv_cell = 1.0 / cell;
        for (blo, bhi) in boxes {
            // The cells that meet the box grown by r.
            let first: [usize; D] =
                std::array::from_fn(|k| axis_cell(blo[k] - r - eps, lo[k], inv_cell, dims[k]));
            let last: [usize; D] =
                std::array::from_fn(|k| axis_cell(bhi[k] + r + eps, lo[k], inv_cell, dims[k]));
            let mut idx = first;
            loop {
                let mut clo = [0.0; D];
                let mut chi = [0.0; D];
                let mut c = 0;
                for k in 0..D {
                    #[allow(clippy::cast_precision_loss, reason = "small")]
                    let i = idx[k] as f64;
                    clo[k] = lo[k] + i * cell - eps;
                    chi[k] = lo[k] + (i + 1.0) * cell + eps;
                    c += idx[k] * strides[k];
                }
                if class[c] != BLOCKED && sq_dist_box_box(&clo, &chi, blo, bhi) <= touch {
                    // The farthest state of the cell from the box (the squared distance
                    // is a sum over axes of convex terms: each is largest at an end).
                    let mut far = 0.0;
                    for k in 0..D {
                        let at = |x: f64| (blo[k] - x).max(x - bhi[k]).max(0.0);
                        let d = at(clo[k]).max(at(chi[k]));
                        far += d * d;
                    }
                    class[c] = if far < inside { BLOCKED } else { MIXED };
                }
                if !next_index(&mut idx, &first, &last) {
                    break;
                }
            }
        }
        Self {
            cell,
            inv_cell,
            dims,
            strides,
            class,
        }
    }
}

impl<const D: usize> DiscBoxes<D> {
    /// The checker for state bounds `[lo, hi]`, robot radius `radius`, obstacle boxes and
    /// motion-check spacing `resolution`; `cell` is the side of the acceleration grid over
    /// `[lo, hi]`.
    #[must_use]
    pub fn new(
        lo: [f64; D],
        hi: [f64; D],
        radius: f64,
        boxes: &[BoxSpec],
        resolution: f64,
        cell: f64,
    ) -> Self {
        let boxes: Vec<([f64; D], [f64; D])> = boxes
            .iter()
            .map(|b| (to_array(&b.min), to_array(&b.max)))
            .collect();
        let (dims, strides, cell) = grid_dims(&lo, &hi, cell, 4.0e6);
        let total: usize = dims.iter().product();
        let r2 = radius * radius;
        let mut cell_start = Vec::with_capacity(total + 1);
        let mut cell_boxes = Vec::new();
        let (zero, top) = ([0usize; D], dims.map(|d| d - 1));
        let mut idx = zero;
        cell_start.push(0);
        loop {
            let mut clo = [0.0; D];
            let mut chi = [0.0; D];
            for k in 0..D {
                #[allow(clippy::cast_precision_loss, reason = "small")]
                let i = idx[k] as f64;
                clo[k] = lo[k] + i * cell;
                chi[k] = lo[k] + (i + 1.0) * cell;
            }
            for (b, (blo, bhi)) in boxes.iter().enumerate() {
                // Slack only adds boxes, so the answer stays exact.
                if sq_dist_box_box(&clo, &chi, blo, bhi) <= r2 * (1.0 + 1e-9) + 1e-12 {
                    #[allow(clippy::cast_possible_truncation, reason = "few boxes")]
                    cell_boxes.push(b as u32);
                }
            }
            #[allow(clippy::cast_possible_truncation, reason = "few boxes per cell")]
            cell_start.push(cell_boxes.len() as u32);
            if !next_index(&mut idx, &zero, &top) {
                break;
            }
        }
        // Fine cells of an eighth of the coarse side (measured on 2d_boxes200: 4 % of
        // them mixed; a quarter or a sixteenth of the side were no faster).
        let fine = FineCells::new(&lo, &hi, cell / 8.0, r2, &boxes);
        let sampling = fine.sampling_cells(&lo, SAMPLING_BLOCK);
        Self {
            lo,
            hi,
            r2,
            boxes,
            inv_cell: 1.0 / cell,
            dims,
            strides,
            cell_start,
            cell_boxes,
            resolution,
            fine,
            sampling,
        }
    }

    /// The checker of a "disc_vs_boxes" problem.
    #[must_use]
    pub fn from_problem(p: &Problem) -> Self {
        Self::new(
            to_array(&p.state_bounds.min),
            to_array(&p.state_bounds.max),
            p.robot_radius,
            &p.obstacles,
            p.edge_check_resolution,
            0.25,
        )
    }

    /// Whether `p` is valid (the exact rule).
    #[inline]
    #[must_use]
    pub fn valid(&self, p: &[f64; D]) -> bool {
        if !in_box(p, &self.lo, &self.hi) {
            return false;
        }
        let fine = &self.fine;
        let f: usize = (0..D)
            .map(|k| axis_cell(p[k], self.lo[k], fine.inv_cell, fine.dims[k]) * fine.strides[k])
            .sum();
        match fine.class[f] {
            FREE => return true,
            BLOCKED => return false,
            _ => {}
        }
        let c: usize = (0..D)
            .map(|k| axis_cell(p[k], self.lo[k], self.inv_cell, self.dims[k]) * self.strides[k])
            .sum();
        let (a, b) = (self.cell_start[c] as usize, self.cell_start[c + 1] as usize);
        self.cell_boxes[a..b].iter().all(|&i| {
            let (lo, hi) = &self.boxes[i as usize];
            sq_dist_point_box(p, lo, hi) > self.r2
        })
    }

    /// The rule without the grid (every box), for tests.
    #[must_use]
    pub fn valid_brute_force(&self, p: &[f64; D]) -> bool {
        in_box(p, &self.lo, &self.hi)
            && self
                .boxes
                .iter()
                .all(|(lo, hi)| sq_dist_point_box(p, lo, hi) > self.r2)
    }
}

impl<const D: usize> ValidityChecker for DiscBoxes<D> {
    fn is_valid(&self, p: &[f64]) -> bool {
        p.len() == D && self.valid(&to_array(p))
    }

    fn check_motion(&self, a: &[f64], b: &[f64]) -> bool {
        let mut s = [0.0; D];
        check_motion_discrete(a, b, self.resolution, &mut s, |q| self.valid(&to_array(q)))
    }

    fn sampling_cells(&self) -> Option<&SamplingCells> {
        self.sampling.as_ref()
    }
}

/// "voxel_edt": the valid-voxel table of a voxel map with a clearance threshold.
#[derive(Debug, Clone)]
pub struct VoxelEdt<const D: usize> {
    lo: [f64; D],
    hi: [f64; D],
    origin: [f64; D],
    inv_res: f64,
    dims: [usize; D],
    strides: [usize; D],
    /// Bit `v % 64` of word `v / 64`: whether voxel `v` is valid (a bit per voxel, so
    /// that a 200 x 200 x 60 map's table, 300 KB, fits the L2 cache).
    valid: Vec<u64>,
    resolution: f64,
    sampling: Option<SamplingCells>,
}

impl<const D: usize> VoxelEdt<D> {
    /// The checker of a "voxel_edt" problem, or `None` for another collision type.
    #[must_use]
    pub fn from_problem(p: &Problem) -> Option<Self> {
        let Collision::VoxelEdt {
            resolution,
            origin,
            dims,
            clearance_vox2,
        } = &p.collision
        else {
            return None;
        };
        let origin: [f64; D] = to_array(origin);
        let mut d = [0usize; D];
        d.copy_from_slice(&dims[..D]);
        // Row-major, last axis fastest (the layout of limp_tpsm::edt).
        let mut strides = [1usize; D];
        for k in (0..D.saturating_sub(1)).rev() {
            strides[k] = strides[k + 1] * d[k + 1];
        }
        let total: usize = d.iter().product();
        let mut occupied = vec![false; total];
        for o in &p.obstacles {
            // Voxels whose centre origin + (i + 0.5) res lies in [min, max].
            let mut lo_i = [0usize; D];
            let mut hi_i = [0usize; D];
            let mut empty = false;
            for k in 0..D {
                let a = ((o.min[k] - origin[k]) / resolution - 0.5).ceil().max(0.0);
                #[allow(clippy::cast_precision_loss, reason = "small")]
                let b = ((o.max[k] - origin[k]) / resolution - 0.5)
                    .floor()
                    .min(d[k] as f64 - 1.0);
                if a > b {
                    empty = true;
                    break;
                }
                #[allow(
                    clippy::cast_possible_truncation,
                    clippy::cast_sign_loss,
                    reason = "clamped to the grid"
                )]
                {
                    lo_i[k] = a as usize;
                    hi_i[k] = b as usize;
                }
            }
            if empty {
                continue;
            }
            let mut idx = lo_i;
            loop {
                let c: usize = (0..D).map(|k| idx[k] * strides[k]).sum();
                occupied[c] = true;
                let mut k = D;
                loop {
                    if k == 0 {
                        break;
                    }
                    k -= 1;
                    idx[k] += 1;
                    if idx[k] <= hi_i[k] {
                        k = usize::MAX;
                        break;
                    }
                    idx[k] = lo_i[k];
                }
                if k != usize::MAX {
                    break;
                }
            }
        }
        let sqd = limp_tpsm::edt::squared_distance_transform(&occupied, &d);
        let mut valid = vec![0u64; sqd.len().div_ceil(64)];
        for (v, &s) in sqd.iter().enumerate() {
            if s > *clearance_vox2 {
                valid[v / 64] |= 1 << (v % 64);
            }
        }
        let (lo, hi): ([f64; D], [f64; D]) =
            (to_array(&p.state_bounds.min), to_array(&p.state_bounds.max));
        // States beyond the map take the nearest edge voxel's answer, so blocks of voxels
        // hold every valid state only if the bounds lie inside the map.
        #[allow(clippy::cast_precision_loss, reason = "small")]
        let inside =
            (0..D).all(|k| lo[k] >= origin[k] && hi[k] <= origin[k] + d[k] as f64 * *resolution);
        let sampling = inside
            .then(|| {
                blocks_with(&origin, *resolution, &d, &strides, SAMPLING_BLOCK, |v| {
                    bit(&valid, v)
                })
            })
            .flatten();
        Some(Self {
            lo,
            hi,
            origin,
            inv_res: 1.0 / resolution,
            dims: d,
            strides,
            valid,
            resolution: p.edge_check_resolution,
            sampling,
        })
    }

    /// Whether `p` is valid (the exact rule).
    #[inline]
    #[must_use]
    pub fn valid(&self, p: &[f64; D]) -> bool {
        let v = self.voxel(p);
        in_box(p, &self.lo, &self.hi) && bit(&self.valid, v)
    }

    /// The index of the voxel holding `p` (clamped to the map).
    #[inline]
    fn voxel(&self, p: &[f64; D]) -> usize {
        (0..D)
            .map(|k| axis_cell(p[k], self.origin[k], self.inv_res, self.dims[k]) * self.strides[k])
            .sum()
    }

    /// Number of valid voxels.
    #[must_use]
    pub fn valid_voxels(&self) -> usize {
        self.valid.iter().map(|w| w.count_ones() as usize).sum()
    }
}

impl<const D: usize> ValidityChecker for VoxelEdt<D> {
    fn is_valid(&self, p: &[f64]) -> bool {
        p.len() == D && self.valid(&to_array(p))
    }

    /// Starts loading the table word of `p` (the table is larger than the L1 cache).
    fn prefetch(&self, p: &[f64]) {
        #[cfg(all(target_arch = "x86_64", target_feature = "sse"))]
        if p.len() == D
            && let Some(entry) = self.valid.get(self.voxel(&to_array(p)) / 64)
        {
            safe_arch::prefetch_t0(entry);
        }
        #[cfg(not(all(target_arch = "x86_64", target_feature = "sse")))]
        let _ = p;
    }

    fn check_motion(&self, a: &[f64], b: &[f64]) -> bool {
        let mut s = [0.0; D];
        check_motion_discrete(a, b, self.resolution, &mut s, |q| self.valid(&to_array(q)))
    }

    fn sampling_cells(&self) -> Option<&SamplingCells> {
        self.sampling.as_ref()
    }
}
