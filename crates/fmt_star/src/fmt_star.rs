//! FMT*, the Fast Marching Tree (Janson, Schmerling, Clark & Pavone, "Fast Marching Tree:
//! a Fast Marching Sampling-Based Method for Optimal Motion Planning in Many Dimensions",
//! IJRR 34(7), 2015), Alg. 1-2, with OMPL's `FMT` options.
//!
//! FMT* draws `n` valid samples at once (uniformly, from the bounds or from the cells the
//! checker says hold every valid state, [`ValidityChecker::sampling_cells`]) and grows a
//! tree outward in order of cost-to-come, like a fast-marching wavefront. Expanding the
//! cheapest open node `z`, every unvisited neighbour `x` of `z` picks the open neighbour
//! `y` of *its own* neighbourhood that minimises `cost(y) + |yx|` and only that one edge
//! is collision-checked ("lazy"): if it collides, `x` stays unvisited and may connect
//! later. Nodes connected during one expansion join the open set afterwards; `z` is
//! closed. The search ends when a goal node is expanded (its cost is then final) or the
//! open set empties.
//!
//! Neighbourhoods are either the `k_n - 1` nearest nodes (mutual: `x` is connected from
//! `z` only if `z` is also among the nearest of `x`, as in OMPL) with
//! `k_n = ceil((2 η)^d (e / d) log n)` (OMPL's default, `nearest_k`) or the ball of radius
//! `r_n = η · 2 (1/d)^(1/d) (μ(X_free)/ζ_d)^(1/d) (log n / n)^(1/d)` (the IJRR paper's
//! Theorem 4.1 bound `γ = 2 (1/d)^(1/d) (μ/ζ_d)^(1/d)`, as in OMPL; η is the radius
//! multiplier, 1.1 by default; the older PRM*-style constant `2 (1 + 1/d)^(1/d)` equals
//! this one with η scaled by `(1 + d)^(1/d)`). They are computed lazily on a uniform grid
//! (see [`crate::neighbors`]) and cached in one flat arena.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::error::{Error, Result};
use crate::goal::GoalRegion;
use crate::neighbors::{Grid, NodeIndex, Scratch};
use crate::outcome::{Plan, PlanOutcome, PlanStats};
use crate::postprocess::shortcut;
use crate::smooth::{SmoothingConfig, smooth};
use crate::space::StateSpace;
use crate::termination::Termination;
use crate::validity::{SamplingCells, ValidityChecker};

/// FMT* settings; the fields mirror OMPL's `FMT` setters.
#[derive(Debug, Clone, PartialEq)]
pub struct FmtStarConfig {
    /// Number of valid uniform samples `n` (OMPL `setNumSamples`; default 1000).
    pub num_samples: usize,
    /// η, scaling the connection radius or, in k-nearest mode, `(2η)^d` in `k_n`
    /// (OMPL `setRadiusMultiplier`; default 1.1).
    pub radius_multiplier: f64,
    /// k-nearest neighbourhoods instead of a connection radius (OMPL `setNearestK`;
    /// default true).
    pub nearest_k: bool,
    /// Remember, per node, the parent whose motion check last failed, so that the edge is
    /// not checked again while it stays the node's best choice (OMPL `setCacheCC`, which
    /// keeps every failed pair; default true). The cache never changes a plan, only how
    /// many motions are checked: an edge is checked again only if another failed edge of
    /// the same node came between, which did not happen on any benchmark problem.
    pub cache_collision_checks: bool,
    /// Order the open set by cost-to-come plus the goal's cost-to-go lower bound
    /// (OMPL `setHeuristics`; default false).
    pub heuristics: bool,
    /// Extra goal states drawn from [`GoalRegion::sample`] besides its representatives.
    pub goal_samples: usize,
    /// μ(X_free) for the radius; `None` estimates it from the rejection rate of sampling.
    pub free_space_volume: Option<f64>,
    /// Rejection sampling gives up after `num_samples * max_attempts_factor` draws.
    pub max_attempts_factor: usize,
    /// Seed of the sampler (ChaCha8): equal seeds give equal plans.
    pub seed: u64,
    /// Smooth paths in [`FmtStar::post_process`] after shortcutting (`None`: shortcut
    /// only; default `None`).
    pub smoothing: Option<SmoothingConfig>,
}

impl Default for FmtStarConfig {
    fn default() -> Self {
        Self {
            num_samples: 1000,
            radius_multiplier: 1.1,
            nearest_k: true,
            cache_collision_checks: true,
            heuristics: false,
            goal_samples: 0,
            free_space_volume: None,
            max_attempts_factor: 1000,
            seed: 0,
            smoothing: None,
        }
    }
}

/// Volume of the unit ball in `d` dimensions, ζ_d.
#[must_use]
pub fn unit_ball_volume(d: usize) -> f64 {
    match d {
        0 => 1.0,
        1 => 2.0,
        _ => unit_ball_volume(d - 2) * 2.0 * std::f64::consts::PI / d as f64,
    }
}

/// OMPL's `k_n = ceil((2η)^d (e/d) log n)` (it counts the node itself).
#[must_use]
pub fn nearest_k(d: usize, n: usize, radius_multiplier: f64) -> usize {
    let df = d as f64;
    let k =
        (2.0 * radius_multiplier).powf(df) * (std::f64::consts::E / df) * (n.max(2) as f64).ln();
    #[allow(
        clippy::cast_possible_truncation,
        clippy::cast_sign_loss,
        reason = "positive and modest"
    )]
    let k = k.ceil() as usize;
    k.max(2)
}

/// The connection radius `η · 2 (1/d)^(1/d) (μ_free/ζ_d)^(1/d) (log n / n)^(1/d)`.
#[must_use]
pub fn connection_radius(d: usize, n: usize, radius_multiplier: f64, free_volume: f64) -> f64 {
    let a = 1.0 / d as f64;
    let nf = n.max(2) as f64;
    radius_multiplier
        * 2.0
        * a.powf(a)
        * (free_volume / unit_ball_volume(d)).powf(a)
        * (nf.ln() / nf).powf(a)
}

/// The FMT* planner over a state space `S` and a validity checker `V`.
#[derive(Debug, Clone)]
pub struct FmtStar<const D: usize, S, V> {
    config: FmtStarConfig,
    space: S,
    checker: V,
}

const UNVISITED: u8 = 0;
const OPEN: u8 = 1;
const NEW_OPEN: u8 = 2;
const CLOSED: u8 = 3;
const NONE: u32 = u32::MAX;
/// Grid cell side as a fraction of the expected k-nearest radius, by dimension (finer
/// cells: fewer scanned points outside the ball, more rows; measured in 2D and 3D, where
/// a scanned point costs a fraction of a row, its distance being one lane of a vector).
const CELL_FRACTION: [f64; 5] = [0.5, 0.5, 0.6, 1.2, 0.5];

/// How many draws ahead of its validity check a sample is drawn (and announced to the
/// checker with [`ValidityChecker::prefetch`]).
const SAMPLE_LOOKAHEAD: usize = 8;

/// The sorted samples of one solve and their neighbourhood parameters.
struct Samples<const D: usize> {
    grid: Grid<D>,
    /// The samples, sorted by grid cell.
    pos: Vec<[f64; D]>,
    /// The index of the start node.
    start: usize,
    /// Neighbours per k-nearest neighbourhood.
    k: usize,
    /// The first radius guess of a k-nearest query (the connection radius otherwise).
    r_k: f64,
    /// The connection radius of r-disc neighbourhoods.
    radius: f64,
}

/// An open node in the heap, ordered by `f64::total_cmp` of its key, then by index.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct HeapItem {
    /// The key's bits mapped so that integer order is `f64::total_cmp` order (the mapping
    /// `total_cmp` applies on every comparison, applied once).
    key: i64,
    node: u32,
}
impl HeapItem {
    fn new(key: f64, node: u32) -> Self {
        #[allow(clippy::cast_possible_wrap, reason = "bit reinterpretation")]
        let bits = key.to_bits() as i64;
        #[allow(
            clippy::cast_sign_loss,
            clippy::cast_possible_wrap,
            reason = "bit trick"
        )]
        let key = bits ^ ((((bits >> 63) as u64) >> 1) as i64);
        Self { key, node }
    }
}
impl PartialOrd for HeapItem {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for HeapItem {
    // Reversed: BinaryHeap is a max-heap and we pop the cheapest; ties by node index.
    fn cmp(&self, other: &Self) -> Ordering {
        (other.key, other.node).cmp(&(self.key, self.node))
    }
}

impl<const D: usize, S: StateSpace<D>, V: ValidityChecker> FmtStar<D, S, V> {
    /// A planner with a validated configuration.
    ///
    /// # Errors
    /// [`Error::NoSamples`], [`Error::NotPositive`] or [`Error::EmptyBounds`].
    pub fn new(config: FmtStarConfig, space: S, checker: V) -> Result<Self> {
        if config.num_samples == 0 {
            return Err(Error::NoSamples);
        }
        let positive = |field: &'static str, value: f64| {
            if value.is_finite() && value > 0.0 {
                Ok(())
            } else {
                Err(Error::NotPositive { field, value })
            }
        };
        positive("radius_multiplier", config.radius_multiplier)?;
        if let Some(v) = config.free_space_volume {
            positive("free_space_volume", v)?;
        }
        let (lo, hi) = space.bounds();
        for axis in 0..D {
            if lo[axis].partial_cmp(&hi[axis]) != Some(Ordering::Less) {
                return Err(Error::EmptyBounds {
                    axis,
                    min: lo[axis],
                    max: hi[axis],
                });
            }
        }
        Ok(Self {
            config,
            space,
            checker,
        })
    }

    /// The configuration.
    #[must_use]
    pub fn config(&self) -> &FmtStarConfig {
        &self.config
    }

    /// The validity checker.
    #[must_use]
    pub fn checker(&self) -> &V {
        &self.checker
    }

    /// The state space.
    #[must_use]
    pub fn space(&self) -> &S {
        &self.space
    }

    /// Post-processes a path found by [`FmtStar::solve`]: [`shortcut`], then, if
    /// [`FmtStarConfig::smoothing`] is set, [`smooth`] (which falls back to the shortcut
    /// path unless its result passes the checker and is not longer). Every returned motion
    /// was checked by this planner's checker.
    #[must_use]
    pub fn post_process(&self, path: &[[f64; D]]) -> Vec<[f64; D]> {
        let short = shortcut(path, &self.checker);
        match &self.config.smoothing {
            Some(cfg) => smooth(&short, &self.checker, cfg).path,
            None => short,
        }
    }

    /// Plans from `start` to `goal` with a fresh sample set drawn from `config.seed`.
    pub fn solve<G: GoalRegion<D>>(
        &self,
        start: &[f64; D],
        goal: &G,
        termination: &Termination,
    ) -> Plan<D> {
        self.solve_as::<G, u16>(start, goal, termination)
    }

    /// [`FmtStar::solve`] with neighbour lists of index type `I` when at most 2^16 nodes
    /// were drawn (`u32` otherwise); the plan is the same for every `I`.
    fn solve_as<G: GoalRegion<D>, I: NodeIndex>(
        &self,
        start: &[f64; D],
        goal: &G,
        termination: &Termination,
    ) -> Plan<D> {
        let cfg = &self.config;
        let mut stats = PlanStats::default();
        let plan = |outcome, stats| Plan { outcome, stats };
        if !self.checker.is_valid(start) {
            return plan(PlanOutcome::InvalidStart, stats);
        }
        let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
        let mut points: Vec<[f64; D]> = Vec::with_capacity(cfg.num_samples + 2);
        points.push(*start);
        for g in goal.representatives() {
            if self.checker.is_valid(&g) {
                points.push(g);
            }
        }
        for _ in 0..cfg.goal_samples {
            if let Some(g) = goal.sample(&mut rng).filter(|g| self.checker.is_valid(g)) {
                points.push(g);
            }
        }
        stats.goal_nodes = points.len() - 1;
        if stats.goal_nodes == 0 {
            return plan(PlanOutcome::InvalidGoal, stats);
        }

        // Rejection sampling of the free space (Alg. 1 line 1: SampleFree).
        let timed = termination.is_timed();
        let max_attempts = cfg
            .num_samples
            .saturating_mul(cfg.max_attempts_factor.max(1));
        let mut attempts = 0usize;
        // Draws come from the checker's sampling cells when it has some (uniform over
        // the valid states all the same; a draw outside the bounds is rejected), else
        // from the bounds. They are made SAMPLE_LOOKAHEAD ahead of their check, each
        // announced to the checker then, so that look-ups that miss the cache overlap;
        // the draws and the order of the checks are those of drawing one at a time (the
        // generator is not used after sampling).
        let cells = self.checker.sampling_cells().filter(|c| c.dim() == D);
        let (lo, hi) = self.space.bounds();
        let draw = |rng: &mut ChaCha8Rng| {
            let p = match cells {
                Some(cells) => {
                    let mut p = [0.0; D];
                    cells.draw(rng, &mut p);
                    p
                }
                None => self.space.sample_uniform(rng),
            };
            self.checker.prefetch(&p);
            p
        };
        let mut ahead: [[f64; D]; SAMPLE_LOOKAHEAD] = std::array::from_fn(|_| draw(&mut rng));
        let mut next = 0;
        while stats.samples < cfg.num_samples && attempts < max_attempts {
            let p = std::mem::replace(&mut ahead[next], draw(&mut rng));
            next = (next + 1) % SAMPLE_LOOKAHEAD;
            attempts += 1;
            let inside = cells.is_none() || (0..D).all(|k| p[k] >= lo[k] && p[k] <= hi[k]);
            if inside && self.checker.is_valid(&p) {
                points.push(p);
                stats.samples += 1;
            }
            if timed && attempts.is_multiple_of(1024) && termination.should_stop(0) {
                stats.sample_attempts = attempts;
                return plan(PlanOutcome::Timeout, stats);
            }
        }
        stats.sample_attempts = attempts;
        let n = points.len();
        // The volume the draws were spread over.
        let measure = cells.map_or_else(|| self.space.measure(), SamplingCells::volume);
        #[allow(clippy::cast_precision_loss, reason = "counts far below 2^52")]
        let free_volume = cfg
            .free_space_volume
            .unwrap_or_else(|| measure * (stats.samples.max(1) as f64) / (attempts.max(1) as f64));
        stats.free_volume = free_volume;
        #[allow(clippy::cast_precision_loss, reason = "counts far below 2^52")]
        let density = n as f64 / free_volume;
        let (k, radius) = if cfg.nearest_k {
            (nearest_k(D, n, cfg.radius_multiplier) - 1, 0.0)
        } else {
            (
                0,
                connection_radius(D, n, cfg.radius_multiplier, free_volume),
            )
        };
        stats.k = k;
        stats.radius = radius;
        // Radius expected to hold k points (ζ_d r^d density = k), the first guess of a
        // k-nearest query, and the grid cell about half of it.
        #[allow(clippy::cast_precision_loss, reason = "small")]
        let r_k = if cfg.nearest_k {
            ((k as f64 + 1.0) / (density * unit_ball_volume(D))).powf(1.0 / D as f64) * 1.15
        } else {
            radius
        };
        let cell = if cfg.nearest_k {
            r_k * CELL_FRACTION[D.min(CELL_FRACTION.len() - 1)]
        } else {
            radius * 0.5
        };
        let (grid, order) = Grid::build(lo, hi, cell, &points);
        let pos: Vec<[f64; D]> = order.iter().map(|&o| points[o as usize]).collect();
        drop(points);
        let start_idx = order
            .iter()
            .position(|&o| o == 0)
            .expect("invariant: the start is node 0 before sorting");
        drop(order);

        let samples = Samples {
            grid,
            pos,
            start: start_idx,
            k,
            r_k,
            radius,
        };
        if n <= 1 << 16 {
            self.search::<G, I>(goal, termination, samples, stats)
        } else {
            self.search::<G, u32>(goal, termination, samples, stats)
        }
    }

    /// The FMT* search over prepared samples (Alg. 1 from line 2), with neighbour lists of
    /// index type `I` (which must hold every index of `samples`).
    fn search<G: GoalRegion<D>, I: NodeIndex>(
        &self,
        goal: &G,
        termination: &Termination,
        samples: Samples<D>,
        mut stats: PlanStats,
    ) -> Plan<D> {
        let cfg = &self.config;
        let plan = |outcome, stats| Plan { outcome, stats };
        let timed = termination.is_timed();
        let Samples {
            grid,
            pos,
            start: start_idx,
            k,
            r_k,
            radius,
        } = samples;
        let n = pos.len();
        let mut status = vec![UNVISITED; n];
        // Cost-to-come of OPEN nodes, infinity for every other node (one load decides
        // both "is open" and the bound used to skip the distance). The cost of a node is
        // final when it joins the open set, and only read while it is open.
        let mut open_cost = vec![f64::INFINITY; n];
        let mut parent = vec![NONE; n];
        let mut nb: Vec<(u32, u32)> = vec![(NONE, 0); n];
        // Key of the farthest of the k nearest neighbours of each node (see neighbors).
        let mut kth: Vec<u64> = vec![u64::MAX; n];
        let mut arena: Vec<I> = Vec::with_capacity(if cfg.nearest_k { n * k } else { 0 });
        let mut cand = Scratch::default();
        // The parent whose edge to each node last failed its motion check.
        let mut failed = vec![NONE; if cfg.cache_collision_checks { n } else { 0 }];
        let mut heap: BinaryHeap<HeapItem> = BinaryHeap::new();
        let mut new_open: Vec<(u32, f64)> = Vec::new();

        // In k-nearest mode every list has `want` entries, and a node's list is dead once
        // the node is closed (closed nodes are neither expanded nor connected again): its
        // slot of the arena is reused, so the arena holds about the lists of the wavefront
        // only (fewer pages touched, and the lists read stay in cache).
        let want = k.min(n.saturating_sub(1));
        let mut free: Vec<u32> = Vec::new();
        let mut fresh: Vec<I> = Vec::with_capacity(want);
        let mut neighborhood = |i: usize,
                                hint: f64,
                                nb: &mut Vec<(u32, u32)>,
                                kth: &mut Vec<u64>,
                                (arena, free): (&mut Vec<I>, &mut Vec<u32>),
                                stats: &mut PlanStats| {
            if nb[i].0 == NONE {
                let (a, len) = if cfg.nearest_k {
                    fresh.clear();
                    kth[i] = grid.knn(i, k, hint, &mut cand, &mut fresh);
                    // A dead list's slot if this list fits it, else the arena's end.
                    let slot = if fresh.len() == want {
                        free.pop()
                    } else {
                        None
                    };
                    let a = match slot {
                        Some(a) => {
                            let a = a as usize;
                            arena[a..a + want].copy_from_slice(&fresh);
                            a
                        }
                        None => {
                            arena.extend_from_slice(&fresh);
                            arena.len() - fresh.len()
                        }
                    };
                    (a, fresh.len())
                } else {
                    let a = arena.len();
                    grid.within(&pos, i, radius, arena);
                    (a, arena.len() - a)
                };
                #[allow(
                    clippy::cast_possible_truncation,
                    reason = "arena stays below 2^32 entries"
                )]
                {
                    nb[i] = (a as u32, (a + len) as u32);
                }
                stats.neighborhoods += 1;
            }
            nb[i]
        };

        let heuristic = |p: &[f64; D]| {
            if cfg.heuristics {
                goal.distance_lower_bound(p)
            } else {
                0.0
            }
        };
        status[start_idx] = OPEN;
        open_cost[start_idx] = 0.0;
        let mut z = start_idx;
        let mut iterations = 0u64;
        loop {
            if goal.contains(&pos[z]) {
                let mut path = Vec::new();
                let mut v = z as u32;
                while v != NONE {
                    path.push(pos[v as usize]);
                    v = parent[v as usize];
                }
                path.reverse();
                return plan(
                    PlanOutcome::Exact {
                        path,
                        cost: open_cost[z],
                    },
                    stats,
                );
            }
            if (!timed || iterations.is_multiple_of(32)) && termination.should_stop(iterations) {
                return plan(PlanOutcome::Timeout, stats);
            }
            iterations += 1;
            stats.expanded += 1;
            let (za, zb) = neighborhood(
                z,
                r_k,
                &mut nb,
                &mut kth,
                (&mut arena, &mut free),
                &mut stats,
            );
            // The first guess of a neighbour's k-nearest radius: z's own, a little larger.
            let hint = if cfg.nearest_k {
                Grid::<D>::key_distance(kth[z]) * 1.1
            } else {
                0.0
            };
            for t in za..zb {
                let x = arena[t as usize].get() as usize;
                if status[x] != UNVISITED {
                    continue;
                }
                let (xa, xb) = neighborhood(
                    x,
                    hint,
                    &mut nb,
                    &mut kth,
                    (&mut arena, &mut free),
                    &mut stats,
                );
                // k-nearest neighbourhoods are not symmetric: as OMPL does, only connect x
                // when z is also among the k nearest of x (mutual k-nearest), which is the
                // paper's symmetric r-disc relation in k-nearest form.
                if cfg.nearest_k && grid.key(x, z) > kth[x] {
                    continue;
                }
                let px = pos[x];
                let mut best = f64::INFINITY;
                let mut best_y = NONE;
                // The cost is computed for every neighbour (`open_cost` is infinite for
                // nodes that are not open): whether one is open is data-dependent, so a
                // branch on it mispredicts; an improvement of `best` is rare. Distances
                // four at a time, the neighbours still taken in list order.
                let mut consider = |y: u32, d: f64| {
                    let c = open_cost[y as usize] + d;
                    if c < best {
                        best = c;
                        best_y = y;
                    }
                };
                let mut quads = arena[xa as usize..xb as usize].chunks_exact(4);
                for quad in &mut quads {
                    let y: [u32; 4] = std::array::from_fn(|t| quad[t].get());
                    let d = self.space.distances4(y.map(|y| &pos[y as usize]), &px);
                    for t in 0..4 {
                        consider(y[t], d[t]);
                    }
                }
                for y in quads.remainder() {
                    let y = y.get();
                    consider(y, self.space.distance(&pos[y as usize], &px));
                }
                if best_y == NONE {
                    continue;
                }
                if failed.get(x) == Some(&best_y) {
                    stats.cached_collision_checks += 1;
                    continue;
                }
                stats.collision_checks += 1;
                if self.checker.check_motion(&pos[best_y as usize], &px) {
                    parent[x] = best_y;
                    status[x] = NEW_OPEN;
                    #[allow(clippy::cast_possible_truncation, reason = "n < 2^32")]
                    new_open.push((x as u32, best));
                } else if let Some(f) = failed.get_mut(x) {
                    *f = best_y;
                }
            }
            for &(x, cost) in &new_open {
                let x = x as usize;
                status[x] = OPEN;
                open_cost[x] = cost;
                #[allow(clippy::cast_possible_truncation, reason = "n < 2^32")]
                heap.push(HeapItem::new(cost + heuristic(&pos[x]), x as u32));
            }
            new_open.clear();
            status[z] = CLOSED;
            open_cost[z] = f64::INFINITY;
            let (za, zb) = nb[z];
            if cfg.nearest_k && (zb - za) as usize == want {
                free.push(za);
            }
            match heap.pop() {
                Some(item) => z = item.node as usize,
                None => return plan(PlanOutcome::NoSolution, stats),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::goal::GoalBall;
    use crate::space::EuclideanSpace;

    /// Free outside a disc of radius 0.2 at the centre of the unit square; motions checked
    /// at 0.01 steps.
    struct Disc;
    impl ValidityChecker for Disc {
        fn is_valid(&self, p: &[f64]) -> bool {
            (p[0] - 0.5).powi(2) + (p[1] - 0.5).powi(2) > 0.04
        }
        fn check_motion(&self, a: &[f64], b: &[f64]) -> bool {
            (1..100).all(|t| {
                let s = f64::from(t) / 100.0;
                self.is_valid(&[a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1])])
            })
        }
    }

    #[test]
    fn u16_and_u32_neighbour_lists_give_the_same_plan() {
        for (nearest_k, seed) in [(true, 1), (true, 2), (false, 3)] {
            let config = FmtStarConfig {
                num_samples: 600,
                nearest_k,
                seed,
                ..FmtStarConfig::default()
            };
            let planner =
                FmtStar::new(config, EuclideanSpace::new([0.0; 2], [1.0; 2]), Disc).unwrap();
            let goal = GoalBall {
                center: [0.9, 0.9],
                radius: 0.05,
            };
            let start = [0.1, 0.1];
            let short = planner.solve(&start, &goal, &Termination::never());
            let long = planner.solve_as::<_, u32>(&start, &goal, &Termination::never());
            assert!(short.outcome.is_exact());
            assert_eq!(short, long);
        }
    }

    /// [`Disc`], recording the states it is asked about and announced.
    #[derive(Default)]
    struct Recording {
        checked: std::cell::RefCell<Vec<Vec<f64>>>,
        announced: std::cell::RefCell<Vec<Vec<f64>>>,
    }
    impl ValidityChecker for Recording {
        fn is_valid(&self, p: &[f64]) -> bool {
            self.checked.borrow_mut().push(p.to_vec());
            Disc.is_valid(p)
        }
        fn check_motion(&self, a: &[f64], b: &[f64]) -> bool {
            Disc.check_motion(a, b)
        }
        fn prefetch(&self, p: &[f64]) {
            self.announced.borrow_mut().push(p.to_vec());
        }
    }

    #[test]
    fn samples_are_checked_in_draw_order_after_being_announced() {
        let space = EuclideanSpace::new([0.0; 2], [1.0; 2]);
        let config = FmtStarConfig {
            num_samples: 300,
            seed: 7,
            ..FmtStarConfig::default()
        };
        let planner = FmtStar::new(config, space, Recording::default()).unwrap();
        let goal = GoalBall {
            center: [0.9, 0.9],
            radius: 0.05,
        };
        let plan = planner.solve(&[0.1, 0.1], &goal, &Termination::never());
        let checked = planner.checker().checked.borrow();
        let announced = planner.checker().announced.borrow();
        // Start and goal first, then every draw of the generator, one at a time.
        let draws = &checked[2..2 + plan.stats.sample_attempts];
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        for d in draws {
            assert_eq!(d, &space.sample_uniform(&mut rng).to_vec());
        }
        assert_eq!(
            draws.iter().filter(|d| Disc.is_valid(d)).count(),
            plan.stats.samples
        );
        assert_eq!(plan.stats.samples, 300);
        // Each draw was announced SAMPLE_LOOKAHEAD draws before its check.
        assert_eq!(&announced[..draws.len()], draws);
        assert_eq!(announced.len(), draws.len() + SAMPLE_LOOKAHEAD);
    }

    /// Valid on the left half of the unit square, which its sampling cells cover.
    struct LeftHalf {
        cells: SamplingCells,
        checked: std::cell::RefCell<Vec<[f64; 2]>>,
    }
    impl ValidityChecker for LeftHalf {
        fn is_valid(&self, p: &[f64]) -> bool {
            self.checked.borrow_mut().push([p[0], p[1]]);
            (0.0..0.5).contains(&p[0]) && (0.0..=1.0).contains(&p[1])
        }
        fn check_motion(&self, a: &[f64], b: &[f64]) -> bool {
            self.is_valid(a) && self.is_valid(b)
        }
        fn sampling_cells(&self) -> Option<&SamplingCells> {
            Some(&self.cells)
        }
    }

    #[test]
    fn samples_are_drawn_from_the_checkers_sampling_cells() {
        // The two left columns of cells of side 0.25 from y = -0.25: five rows, the first
        // outside the bounds (its draws are rejected without a check).
        let coords = (0..5u16).flat_map(|j| [0, j, 1, j]).collect();
        let cells = SamplingCells::new(vec![0.0, -0.25], 0.25, coords).unwrap();
        let checker = LeftHalf {
            cells,
            checked: std::cell::RefCell::default(),
        };
        let config = FmtStarConfig {
            num_samples: 800,
            seed: 4,
            ..FmtStarConfig::default()
        };
        let space = EuclideanSpace::new([0.0; 2], [1.0; 2]);
        let planner = FmtStar::new(config, space, checker).unwrap();
        let goal = GoalBall {
            center: [0.4, 0.9],
            radius: 0.05,
        };
        let plan = planner.solve(&[0.1, 0.1], &goal, &Termination::never());
        assert!(plan.outcome.is_exact());
        let checked = planner.checker().checked.borrow();
        let draws = &checked[2..2 + plan.stats.samples];
        assert!(draws.iter().all(|p| planner.checker().cells.contains(p)));
        assert!(draws.iter().all(|p| (0.0..=1.0).contains(&p[1])));
        // A fifth of the draws fell in the row outside the bounds (800 / 4 = 200 expected);
        // the free volume estimate (the cells' volume times the share of valid draws)
        // stays near 1/2.
        let rejected = plan.stats.sample_attempts - plan.stats.samples;
        assert!(rejected > 140 && rejected < 260, "{rejected}");
        assert!(
            (plan.stats.free_volume - 0.5).abs() < 0.05,
            "{}",
            plan.stats.free_volume
        );
    }

    #[test]
    fn heap_order_is_total_cmp_then_node() {
        let keys = [
            0.0,
            -0.0,
            f64::MIN_POSITIVE,
            1e-300,
            1.0,
            1.0 + f64::EPSILON,
            3.5,
            1e300,
            f64::INFINITY,
            -1.0,
            f64::NEG_INFINITY,
            f64::NAN,
        ];
        for &a in &keys {
            for &b in &keys {
                for (na, nb) in [(0, 0), (0, 1), (1, 0), (7, 3)] {
                    let want = b.total_cmp(&a).then(nb.cmp(&na));
                    let got = HeapItem::new(a, na).cmp(&HeapItem::new(b, nb));
                    assert_eq!(got, want, "{a} {na} vs {b} {nb}");
                }
            }
        }
    }
}
