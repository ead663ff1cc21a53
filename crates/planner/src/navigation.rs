//! FMT* on a TPSM: the validity checker, the goal region and the sampling cells of one
//! navigation subgoal, and the dilation of the TPSM's forbidden cells that the planner
//! retries with when the exact re-reading of a path disagrees with the cell letters.
//!
//! A state is valid when its cell is not blocked (too close to an obstacle for the
//! footprint, or a TPSM violation; [`limp_tpsm::Tpsm::blocked`]); the start cell is
//! always valid, so the robot may leave a cell it stands in. Motions are checked at the
//! points [`crate::trace::samples`] gives, the same points the verifier re-reads.

use limp_fmt_star::{GoalRegion, SamplingCells, ValidityChecker};
use limp_tpsm::NavGrid;
use nalgebra::Point2;

use crate::trace::samples;

/// Marks every cell within `radius` cells (Chebyshev) of a `source` cell in `out`.
pub(crate) fn dilate(source: &[bool], out: &mut [bool], dims: [usize; 2], radius: usize) {
    let [nx, ny] = dims;
    for (i, _) in source.iter().enumerate().filter(|(_, s)| **s) {
        let (x, y) = (i % nx, i / nx);
        for yy in y.saturating_sub(radius)..=(y + radius).min(ny - 1) {
            for xx in x.saturating_sub(radius)..=(x + radius).min(nx - 1) {
                out[yy * nx + xx] = true;
            }
        }
    }
}

/// Validity for FMT*: a point is valid when its cell is not blocked; the start cell is
/// always valid. The free cells are FMT*'s sampling cells, so that no draw is wasted on
/// a blocked cell.
pub(crate) struct TpsmChecker<'a> {
    grid: &'a NavGrid,
    blocked: &'a [bool],
    start_index: usize,
    step: f64,
    sampling: Option<&'a SamplingCells>,
}

impl<'a> TpsmChecker<'a> {
    /// The checker of `blocked` (one flag per cell of `grid`, row-major) for a robot
    /// starting in cell `start_index`, motions read every `step` metres, sampling
    /// `sampling` (from [`free_sampling_cells`]).
    pub(crate) fn new(
        grid: &'a NavGrid,
        blocked: &'a [bool],
        start_index: usize,
        step: f64,
        sampling: Option<&'a SamplingCells>,
    ) -> Self {
        Self {
            grid,
            blocked,
            start_index,
            step,
            sampling,
        }
    }

    fn valid_point(&self, p: Point2<f64>) -> bool {
        self.grid.cell_of(p).is_some_and(|c| {
            let i = self.grid.index(c);
            i == self.start_index || !self.blocked.get(i).copied().unwrap_or(true)
        })
    }
}

impl ValidityChecker for TpsmChecker<'_> {
    fn is_valid(&self, p: &[f64]) -> bool {
        p.len() >= 2 && self.valid_point(Point2::new(p[0], p[1]))
    }

    fn check_motion(&self, a: &[f64], b: &[f64]) -> bool {
        if a.len() < 2 || b.len() < 2 {
            return false;
        }
        samples(Point2::new(a[0], a[1]), Point2::new(b[0], b[1]), self.step)
            .all(|p| self.valid_point(p))
    }

    fn sampling_cells(&self) -> Option<&SamplingCells> {
        self.sampling
    }
}

/// The cells of `grid` that `blocked` leaves free, and the start cell (always valid), as
/// FMT* sampling cells (`None` if the grid is too large for `u16` cell coordinates).
pub(crate) fn free_sampling_cells(
    grid: &NavGrid,
    blocked: &[bool],
    start: usize,
) -> Option<SamplingCells> {
    let [nx, ny] = grid.dims();
    if u16::try_from(nx).is_err() || u16::try_from(ny).is_err() {
        return None;
    }
    #[allow(clippy::cast_possible_truncation, reason = "both dims fit u16")]
    let coords = (0..nx * ny)
        .filter(|&i| i == start || !blocked.get(i).copied().unwrap_or(true))
        .flat_map(|i| [(i % nx) as u16, (i / nx) as u16])
        .collect();
    let origin = grid.origin();
    SamplingCells::new(vec![origin.x, origin.y], grid.resolution(), coords)
}

/// Whether a cell with `target[i]` can be reached from `start` through cells that
/// `blocked` leaves free, moving to any of the 8 neighbours (the start itself counts as
/// free). An over-approximation of where a collision-free path can go: a path between
/// two cells passes through cells that touch side by side or corner to corner.
pub(crate) fn reaches_any(
    blocked: &[bool],
    dims: [usize; 2],
    start: usize,
    target: &[bool],
) -> bool {
    let [nx, ny] = dims;
    if start >= nx * ny {
        return false;
    }
    let mut seen = vec![false; nx * ny];
    let mut stack = vec![start];
    seen[start] = true;
    while let Some(i) = stack.pop() {
        if target.get(i).copied().unwrap_or(false) {
            return true;
        }
        let (x, y) = (i % nx, i / nx);
        for dy in -1_isize..=1 {
            for dx in -1_isize..=1 {
                let (Some(qx), Some(qy)) = (x.checked_add_signed(dx), y.checked_add_signed(dy))
                else {
                    continue;
                };
                if qx >= nx || qy >= ny {
                    continue;
                }
                let j = qy * nx + qx;
                if !seen[j] && !blocked.get(j).copied().unwrap_or(true) {
                    seen[j] = true;
                    stack.push(j);
                }
            }
        }
    }
    false
}

/// The TPSM goal region for FMT*: membership by cell, with one representative per block
/// of the lattice (so that every goal component is represented without injecting every
/// cell into the sample set).
pub(crate) struct CellGoal<'a> {
    grid: &'a NavGrid,
    /// Goal membership by cell index.
    pub(crate) mask: Vec<bool>,
    representatives: Vec<[f64; 2]>,
}

impl<'a> CellGoal<'a> {
    /// The goal `cells` of `grid`, one representative per square of `block` metres.
    pub(crate) fn new(grid: &'a NavGrid, cells: &[[usize; 2]], block: f64) -> Self {
        let [nx, ny] = grid.dims();
        let mut mask = vec![false; nx * ny];
        for c in cells {
            mask[grid.index(*c)] = true;
        }
        #[allow(
            clippy::cast_possible_truncation,
            clippy::cast_sign_loss,
            reason = "positive, small"
        )]
        let stride = ((block / grid.resolution()).floor() as usize).max(1);
        let mut seen = std::collections::HashSet::new();
        let mut representatives = Vec::new();
        for &[x, y] in cells {
            if seen.insert((x / stride, y / stride)) {
                let c = grid.cell_center([x, y]);
                representatives.push([c.x, c.y]);
            }
        }
        Self {
            grid,
            mask,
            representatives,
        }
    }
}

impl GoalRegion<2> for CellGoal<'_> {
    fn contains(&self, p: &[f64; 2]) -> bool {
        self.grid
            .cell_of(Point2::new(p[0], p[1]))
            .is_some_and(|c| self.mask.get(self.grid.index(c)).copied().unwrap_or(false))
    }

    fn representatives(&self) -> Vec<[f64; 2]> {
        self.representatives.clone()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use limp_fmt_star::{EuclideanSpace, FmtStar, FmtStarConfig, PlanOutcome, Termination};

    /// 10 m x 6 m at 0.1 m with a wall at x ∈ [4.5, 5.0) leaving a 1.2 m gap at
    /// y ∈ [2.4, 3.6).
    fn wall_grid() -> NavGrid {
        let (nx, ny) = (100, 60);
        let mut occ = vec![false; nx * ny];
        for iy in (0..ny).filter(|iy| !(24..36).contains(iy)) {
            for ix in 45..50 {
                occ[iy * nx + ix] = true;
            }
        }
        NavGrid::from_occupancy(Point2::new(0.0, 0.0), 0.1, [nx, ny], &occ).unwrap()
    }

    /// The cells a disc of `radius` cannot stand in (as `Tpsm::blocked` marks them).
    fn footprint_blocked(grid: &NavGrid, radius: f64) -> Vec<bool> {
        let [nx, ny] = grid.dims();
        (0..nx * ny)
            .map(|i| {
                let c = [i % nx, i / nx];
                grid.is_occupied(c) || grid.clearance(c) < radius
            })
            .collect()
    }

    /// FMT* from (1, 1) on the wall grid's 10 m x 6 m.
    fn plan_from_start(
        grid: &NavGrid,
        blocked: &[bool],
        goal: &CellGoal<'_>,
        samples: usize,
    ) -> limp_fmt_star::Plan<2> {
        let start = grid.index(grid.cell_of(Point2::new(1.0, 1.0)).unwrap());
        let sampling = free_sampling_cells(grid, blocked, start);
        let checker = TpsmChecker::new(grid, blocked, start, 0.025, sampling.as_ref());
        let config = FmtStarConfig {
            num_samples: samples,
            seed: 1,
            ..FmtStarConfig::default()
        };
        let space = EuclideanSpace::new([0.0, 0.0], [10.0, 6.0]);
        let planner = FmtStar::new(config, space, checker).unwrap();
        planner.solve(&[1.0, 1.0], goal, &Termination::never())
    }

    #[test]
    fn plans_through_the_gap_and_every_point_along_the_path_is_free() {
        let grid = wall_grid();
        let blocked = footprint_blocked(&grid, 0.3);
        let cells: Vec<[usize; 2]> = (80..83)
            .flat_map(|x| (8..11).map(move |y| [x, y]))
            .collect();
        let goal = CellGoal::new(&grid, &cells, 0.5);
        let plan = plan_from_start(&grid, &blocked, &goal, 3000);
        let PlanOutcome::Exact { path, cost } = plan.outcome else {
            panic!("{:?}", plan.outcome)
        };
        assert!(goal.contains(path.last().unwrap()));
        // Through the gap: longer than the straight line, at most a little above the
        // path over the gap's corner region.
        assert!(cost > 7.0 && cost < 9.5, "{cost}");
        for w in path.windows(2) {
            for p in samples(
                Point2::new(w[0][0], w[0][1]),
                Point2::new(w[1][0], w[1][1]),
                0.01,
            ) {
                let cell = grid.cell_of(p).unwrap();
                assert!(!blocked[grid.index(cell)], "{p:?}");
            }
        }
    }

    #[test]
    fn a_blocked_column_closes_the_gap_and_a_blocked_goal_is_invalid() {
        let grid = wall_grid();
        let mut blocked = footprint_blocked(&grid, 0.3);
        for iy in 0..60 {
            blocked[iy * 100 + 47] = true;
        }
        let goal = CellGoal::new(&grid, &[[80, 10]], 0.5);
        assert_eq!(
            plan_from_start(&grid, &blocked, &goal, 1500).outcome,
            PlanOutcome::NoSolution
        );
        // A goal cell in the wall's shadow is not a valid goal.
        let shadow = CellGoal::new(&grid, &[[46, 10]], 0.5);
        let free = footprint_blocked(&grid, 0.3);
        assert_eq!(
            plan_from_start(&grid, &free, &shadow, 500).outcome,
            PlanOutcome::InvalidGoal
        );
    }

    #[test]
    fn reachability_goes_round_walls_and_through_corners_but_not_through_walls() {
        // 5 x 3, a wall in column 2 with a gap at its top row:
        //   . . . . .      y = 2
        //   . . # . .      y = 1
        //   . . # . .      y = 0
        let dims = [5, 3];
        let mut blocked = vec![false; 15];
        blocked[2] = true;
        blocked[7] = true;
        let target = |i: usize| {
            let mut t = vec![false; 15];
            t[i] = true;
            t
        };
        assert!(reaches_any(&blocked, dims, 0, &target(4)));
        blocked[12] = true; // close the gap
        assert!(!reaches_any(&blocked, dims, 0, &target(4)));
        // Corner to corner: (1, 1) and (2, 2) touch diagonally past blocked (2, 1), (1, 2).
        let mut blocked = vec![true; 15];
        blocked[6] = false;
        blocked[12] = false;
        assert!(reaches_any(&blocked, dims, 6, &target(12)));
        // A blocked target cell is never reached; an out-of-grid start reaches nothing.
        assert!(!reaches_any(&blocked, dims, 6, &target(7)));
        assert!(!reaches_any(&blocked, dims, 99, &target(12)));
    }

    #[test]
    fn dilation_marks_the_chebyshev_neighbourhood_within_the_grid() {
        let dims = [5, 4];
        let mut source = vec![false; 20];
        source[0] = true; // (0, 0): a corner
        source[2 * 5 + 3] = true; // (3, 2)
        let mut out = vec![false; 20];
        dilate(&source, &mut out, dims, 1);
        let marked: Vec<[usize; 2]> = (0..20)
            .filter(|&i| out[i])
            .map(|i| [i % 5, i / 5])
            .collect();
        let expected = [
            [0, 0],
            [1, 0],
            [0, 1],
            [1, 1],
            [2, 1],
            [3, 1],
            [4, 1],
            [2, 2],
            [3, 2],
            [4, 2],
            [2, 3],
            [3, 3],
            [4, 3],
        ];
        let mut expected = expected.to_vec();
        expected.sort_by_key(|c| (c[1], c[0]));
        assert_eq!(marked, expected);
    }

    /// Every state the navigation checker accepts lies in its sampling cells, which are
    /// the free cells and the start cell.
    #[test]
    fn sampling_cells_hold_every_valid_state() {
        let (nx, ny) = (37, 23);
        let grid =
            NavGrid::from_occupancy(Point2::new(-1.0, 2.0), 0.1, [nx, ny], &vec![false; nx * ny])
                .unwrap();
        let blocked: Vec<bool> = (0..nx * ny).map(|i| (i * 7919) % 5 < 2).collect();
        let start = (0..nx * ny).find(|&i| blocked[i]).unwrap();
        let cells = free_sampling_cells(&grid, &blocked, start).unwrap();
        assert_eq!(cells.len(), blocked.iter().filter(|b| !**b).count() + 1);
        let checker = TpsmChecker::new(&grid, &blocked, start, 0.05, Some(&cells));
        let mut valid = 0;
        for a in 0..400 {
            for b in 0..250 {
                let p = [
                    -1.0 + 3.7 * f64::from(a) / 400.0,
                    2.0 + 2.3 * f64::from(b) / 250.0,
                ];
                if checker.is_valid(&p) {
                    valid += 1;
                    assert!(cells.contains(&p), "{p:?}");
                }
            }
        }
        assert!(valid > 40_000, "{valid}");
    }
}
