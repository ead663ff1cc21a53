//! FMT* on hand-made maps with known optimal costs, checked by an independent exact
//! geometry oracle (segment vs rectangle) and a brute-force visibility-graph optimum.
#![allow(clippy::unwrap_used, clippy::cast_precision_loss, reason = "tests")]

use limp_fmt_star::{
    DiscreteMotionChecker, EuclideanSpace, FmtStar, FmtStarConfig, GoalBall, GoalBalls, GoalCells,
    GoalRegion, PlanOutcome, SmoothingConfig, Termination, ValidityChecker, path_length, shortcut,
    smooth,
};
use proptest::prelude::*;

/// An axis-aligned rectangle `[lo, hi]`.
#[derive(Debug, Clone, Copy)]
struct Rect {
    lo: [f64; 2],
    hi: [f64; 2],
}

impl Rect {
    fn inflate(self, d: f64) -> Self {
        Rect {
            lo: [self.lo[0] - d, self.lo[1] - d],
            hi: [self.hi[0] + d, self.hi[1] + d],
        }
    }
    fn contains(&self, p: &[f64]) -> bool {
        p[0] >= self.lo[0] && p[0] <= self.hi[0] && p[1] >= self.lo[1] && p[1] <= self.hi[1]
    }
    /// Exact: does the segment ab meet the open interior of the rectangle? (Liang-Barsky)
    fn segment_hits_interior(&self, a: &[f64; 2], b: &[f64; 2]) -> bool {
        let (mut t0, mut t1) = (0.0f64, 1.0f64);
        for k in 0..2 {
            let d = b[k] - a[k];
            if d.abs() < 1e-15 {
                if a[k] <= self.lo[k] || a[k] >= self.hi[k] {
                    return false;
                }
            } else {
                let mut ta = (self.lo[k] - a[k]) / d;
                let mut tb = (self.hi[k] - a[k]) / d;
                if ta > tb {
                    std::mem::swap(&mut ta, &mut tb);
                }
                t0 = t0.max(ta);
                t1 = t1.min(tb);
            }
        }
        t1 - t0 > 1e-12
    }
}

/// A point robot in the unit square (scaled by `size`) among rectangles.
#[derive(Debug)]
struct Map {
    size: f64,
    rects: Vec<Rect>,
}

const RES: f64 = 0.004;

impl Map {
    /// The planner's checker: rectangles inflated by the check resolution, so that
    /// discrete motion checks can never slip past a corner of the true rectangles.
    fn checker(&self) -> DiscreteMotionChecker<impl Fn(&[f64]) -> bool + '_> {
        let size = self.size;
        let inflated: Vec<Rect> = self.rects.iter().map(|r| r.inflate(RES * size)).collect();
        DiscreteMotionChecker {
            is_valid: move |p: &[f64]| {
                p.iter().all(|&v| (0.0..=size).contains(&v))
                    && !inflated.iter().any(|r| r.contains(p))
            },
            resolution: RES * size,
        }
    }

    fn space(&self) -> EuclideanSpace<2> {
        EuclideanSpace::new([0.0, 0.0], [self.size, self.size])
    }

    /// Independent oracle: the path crosses no (true) rectangle, exactly.
    fn path_is_free(&self, path: &[[f64; 2]]) -> bool {
        path.windows(2).all(|w| {
            self.rects
                .iter()
                .all(|r| !r.segment_hits_interior(&w[0], &w[1]))
        })
    }

    /// Shortest collision-free path length between a and b around the true rectangles:
    /// Dijkstra on the visibility graph of the rectangle corners.
    fn optimum(&self, a: [f64; 2], b: [f64; 2]) -> f64 {
        let mut nodes = vec![a, b];
        for r in &self.rects {
            for c in [
                [r.lo[0], r.lo[1]],
                [r.lo[0], r.hi[1]],
                [r.hi[0], r.lo[1]],
                [r.hi[0], r.hi[1]],
            ] {
                if c.iter().all(|&v| (0.0..=self.size).contains(&v)) {
                    nodes.push(c);
                }
            }
        }
        let n = nodes.len();
        let mut dist = vec![f64::INFINITY; n];
        let mut done = vec![false; n];
        dist[0] = 0.0;
        for _ in 0..n {
            let u = (0..n)
                .filter(|&i| !done[i])
                .min_by(|&i, &j| dist[i].total_cmp(&dist[j]))
                .unwrap();
            if dist[u].is_infinite() {
                break;
            }
            done[u] = true;
            for v in 0..n {
                if !done[v]
                    && self
                        .rects
                        .iter()
                        .all(|r| !r.segment_hits_interior(&nodes[u], &nodes[v]))
                {
                    let d = dist[u] + limp_fmt_star::euclidean(&nodes[u], &nodes[v]);
                    if d < dist[v] {
                        dist[v] = d;
                    }
                }
            }
        }
        dist[1]
    }
}

fn plan(
    map: &Map,
    n: usize,
    seed: u64,
    start: [f64; 2],
    goal: &impl GoalRegion<2>,
) -> PlanOutcome<2> {
    let config = FmtStarConfig {
        num_samples: n,
        seed,
        ..FmtStarConfig::default()
    };
    let planner = FmtStar::new(config, map.space(), map.checker()).unwrap();
    planner.solve(&start, goal, &Termination::never()).outcome
}

fn wall_with_gap() -> Map {
    // A vertical wall at x ∈ [0.45, 0.55] with a gap y ∈ [0.6, 0.7].
    Map {
        size: 1.0,
        // (walls run past the map border, so that no path slips along the border)
        rects: vec![
            Rect {
                lo: [0.45, -1.0],
                hi: [0.55, 0.6],
            },
            Rect {
                lo: [0.45, 0.7],
                hi: [0.55, 2.0],
            },
        ],
    }
}

fn maze() -> Map {
    // Three staggered walls: the path zig-zags up and down.
    Map {
        size: 10.0,
        rects: vec![
            Rect {
                lo: [2.0, -1.0],
                hi: [2.5, 8.0],
            },
            Rect {
                lo: [4.5, 2.0],
                hi: [5.0, 11.0],
            },
            Rect {
                lo: [7.0, -1.0],
                hi: [7.5, 8.0],
            },
            Rect {
                lo: [0.0, 9.0],
                hi: [1.0, 9.5],
            },
        ],
    }
}

fn assert_exact_near(
    outcome: &PlanOutcome<2>,
    map: &Map,
    optimum: f64,
    goal_radius: f64,
    tol: f64,
) -> f64 {
    let PlanOutcome::Exact { path, cost } = outcome else {
        panic!("expected a path, got {outcome:?}")
    };
    assert!(
        (path_length(path) - cost).abs() < 1e-9,
        "cost is the path length"
    );
    assert!(map.path_is_free(path), "path crosses an obstacle: {path:?}");
    assert!(
        *cost >= optimum - goal_radius - 1e-9,
        "cost {cost} below the optimum {optimum}"
    );
    assert!(
        *cost <= optimum * (1.0 + tol),
        "cost {cost} not within {tol} of {optimum}"
    );
    *cost
}

#[test]
fn empty_square_cost_is_near_the_straight_line() {
    let map = Map {
        size: 1.0,
        rects: vec![],
    };
    let goal = GoalBall {
        center: [0.9, 0.9],
        radius: 0.01,
    };
    let out = plan(&map, 2000, 1, [0.1, 0.1], &goal);
    let opt = 0.8 * 2f64.sqrt();
    assert_exact_near(&out, &map, opt, 0.01, 0.03);
}

#[test]
fn wall_with_a_gap_goes_through_the_gap() {
    let map = wall_with_gap();
    let (s, g) = ([0.1, 0.1], [0.9, 0.1]);
    let opt = map.optimum(s, g);
    // Through the gap's lower corners: (0.45, 0.6) and (0.55, 0.6).
    let hand = 2.0 * (0.35f64.powi(2) + 0.5f64.powi(2)).sqrt() + 0.1;
    assert!((opt - hand).abs() < 1e-9, "{opt} vs {hand}");
    let out = plan(
        &map,
        4000,
        2,
        s,
        &GoalBall {
            center: g,
            radius: 0.01,
        },
    );
    assert_exact_near(&out, &map, opt, 0.01, 0.05);
}

#[test]
fn maze_is_solved_near_optimally() {
    let map = maze();
    let (s, g) = ([1.0, 1.0], [9.0, 1.0]);
    let opt = map.optimum(s, g);
    assert!(opt > 25.0, "the maze forces a detour: {opt}");
    let out = plan(
        &map,
        6000,
        3,
        s,
        &GoalBall {
            center: g,
            radius: 0.1,
        },
    );
    assert_exact_near(&out, &map, opt, 0.1, 0.06);
}

#[test]
fn cost_converges_toward_the_optimum() {
    let map = wall_with_gap();
    let (s, g) = ([0.1, 0.1], [0.9, 0.1]);
    let opt = map.optimum(s, g);
    let goal = GoalBall {
        center: g,
        radius: 0.0,
    };
    let mean_err = |n: usize| {
        let seeds = 0..5u64;
        let total: f64 = seeds
            .clone()
            .map(|seed| plan(&map, n, seed, s, &goal).cost().unwrap() - opt)
            .sum();
        total / 5.0
    };
    let (e1, e2, e3) = (mean_err(300), mean_err(1500), mean_err(8000));
    assert!(e1 > e2 && e2 > e3, "errors {e1} {e2} {e3}");
    assert!(e3 < 0.02 * opt, "error at 8000 samples {e3}");
}

#[test]
fn multi_region_goal_picks_the_cheaper_region() {
    let map = wall_with_gap();
    let s = [0.1, 0.1];
    // Region A behind the wall (far), region B on the start side (near but not closest
    // in straight line from the goal list order).
    let far = GoalBall {
        center: [0.9, 0.1],
        radius: 0.03,
    };
    let near = GoalBall {
        center: [0.3, 0.9],
        radius: 0.03,
    };
    let goal = GoalBalls {
        balls: vec![far, near],
    };
    let out = plan(&map, 3000, 4, s, &goal);
    let path = out.path().unwrap();
    assert!(
        near.contains(path.last().unwrap()),
        "ended at {:?}",
        path.last()
    );
    let opt_near = map.optimum(s, near.center);
    assert!(out.cost().unwrap() <= opt_near * 1.05);

    // The same with goal cells: two clusters of cells, the cheaper one wins.
    let cells = GoalCells::new(
        [0.0, 0.0],
        0.05,
        vec![[17, 1], [18, 1], [17, 2], [1, 15], [2, 15]],
    );
    let out = plan(&map, 3000, 4, s, &cells);
    let end = *out.path().unwrap().last().unwrap();
    assert!(cells.contains(&end) && end[0] < 0.45, "ended at {end:?}");
}

#[test]
fn same_seed_same_plan_other_seed_other_samples() {
    let map = maze();
    let goal = GoalBall {
        center: [9.0, 1.0],
        radius: 0.1,
    };
    let a = plan(&map, 1500, 11, [1.0, 1.0], &goal);
    let b = plan(&map, 1500, 11, [1.0, 1.0], &goal);
    let c = plan(&map, 1500, 12, [1.0, 1.0], &goal);
    assert_eq!(a, b);
    assert!(a.is_exact() && c.is_exact());
    assert_ne!(a, c);
}

#[test]
fn invalid_start_and_goal_are_outcomes() {
    let map = wall_with_gap();
    let goal = GoalBall {
        center: [0.9, 0.1],
        radius: 0.01,
    };
    assert_eq!(
        plan(&map, 100, 0, [0.5, 0.3], &goal),
        PlanOutcome::InvalidStart
    );
    assert_eq!(
        plan(&map, 100, 0, [1.5, 0.3], &goal),
        PlanOutcome::InvalidStart
    );
    let bad = GoalBall {
        center: [0.5, 0.2],
        radius: 0.01,
    };
    assert_eq!(
        plan(&map, 100, 0, [0.1, 0.1], &bad),
        PlanOutcome::InvalidGoal
    );
    assert_eq!(
        plan(&map, 100, 0, [0.1, 0.1], &GoalBalls { balls: vec![] }),
        PlanOutcome::InvalidGoal
    );
}

#[test]
fn enclosed_goal_has_no_solution() {
    let map = Map {
        size: 1.0,
        rects: vec![
            Rect {
                lo: [0.6, 0.6],
                hi: [0.9, 0.65],
            },
            Rect {
                lo: [0.6, 0.85],
                hi: [0.9, 0.9],
            },
            Rect {
                lo: [0.6, 0.6],
                hi: [0.65, 0.9],
            },
            Rect {
                lo: [0.85, 0.6],
                hi: [0.9, 0.9],
            },
        ],
    };
    let out = plan(
        &map,
        1000,
        0,
        [0.1, 0.1],
        &GoalBall {
            center: [0.75, 0.75],
            radius: 0.01,
        },
    );
    assert_eq!(out, PlanOutcome::NoSolution);
}

#[test]
fn termination_by_iterations_times_out() {
    let map = maze();
    let config = FmtStarConfig {
        num_samples: 2000,
        ..FmtStarConfig::default()
    };
    let planner = FmtStar::new(config, map.space(), map.checker()).unwrap();
    let plan = planner.solve(
        &[1.0, 1.0],
        &GoalBall {
            center: [9.0, 1.0],
            radius: 0.1,
        },
        &Termination::iterations(100),
    );
    assert_eq!(plan.outcome, PlanOutcome::Timeout);
    assert!(plan.stats.expanded == 100);
}

#[test]
fn radius_mode_and_heuristic_mode_find_near_optimal_paths() {
    let map = maze();
    let (s, g) = ([1.0, 1.0], [9.0, 1.0]);
    let opt = map.optimum(s, g);
    let goal = GoalBall {
        center: g,
        radius: 0.1,
    };
    for (nearest_k, heuristics) in [(false, false), (true, true), (false, true)] {
        let config = FmtStarConfig {
            num_samples: 5000,
            seed: 5,
            nearest_k,
            heuristics,
            ..FmtStarConfig::default()
        };
        let planner = FmtStar::new(config, map.space(), map.checker()).unwrap();
        let plan = planner.solve(&s, &goal, &Termination::never());
        // The IJRR radius is the smallest that is asymptotically optimal: fewer neighbours
        // than OMPL's k-nearest default, so a looser bound at this n.
        let tol = if nearest_k { 0.07 } else { 0.10 };
        assert_exact_near(&plan.outcome, &map, opt, 0.1, tol);
        if nearest_k {
            assert!(plan.stats.k > 10);
        } else {
            assert!(plan.stats.radius > 0.0);
        }
    }
}

#[test]
fn heuristic_expands_fewer_nodes() {
    let map = Map {
        size: 1.0,
        rects: vec![],
    };
    let goal = GoalBall {
        center: [0.5, 0.5],
        radius: 0.01,
    };
    let run = |heuristics| {
        let config = FmtStarConfig {
            num_samples: 3000,
            seed: 1,
            heuristics,
            ..FmtStarConfig::default()
        };
        FmtStar::new(config, map.space(), map.checker())
            .unwrap()
            .solve(&[0.1, 0.1], &goal, &Termination::never())
    };
    let (plain, guided) = (run(false), run(true));
    assert!(
        guided.stats.expanded * 2 < plain.stats.expanded,
        "{:?} {:?}",
        guided.stats,
        plain.stats
    );
    assert!(guided.outcome.cost().unwrap() < plain.outcome.cost().unwrap() * 1.02);
}

#[test]
fn start_inside_goal_is_a_zero_cost_path() {
    let map = Map {
        size: 1.0,
        rects: vec![],
    };
    let out = plan(
        &map,
        10,
        0,
        [0.5, 0.5],
        &GoalBall {
            center: [0.5, 0.51],
            radius: 0.05,
        },
    );
    assert_eq!(
        out,
        PlanOutcome::Exact {
            path: vec![[0.5, 0.5]],
            cost: 0.0
        }
    );
}

#[test]
fn three_dimensional_free_cube() {
    let space = EuclideanSpace::new([0.0; 3], [1.0; 3]);
    let checker = DiscreteMotionChecker {
        is_valid: |p: &[f64]| p.iter().all(|v| (0.0..=1.0).contains(v)),
        resolution: 0.01,
    };
    let config = FmtStarConfig {
        num_samples: 3000,
        seed: 9,
        ..FmtStarConfig::default()
    };
    let planner = FmtStar::new(config, space, checker).unwrap();
    let plan = planner.solve(
        &[0.1; 3],
        &GoalBall {
            center: [0.9; 3],
            radius: 0.0,
        },
        &Termination::never(),
    );
    let opt = 0.8 * 3f64.sqrt();
    let cost = plan.outcome.cost().unwrap();
    assert!(cost >= opt && cost < opt * 1.05, "{cost} vs {opt}");
}

#[test]
fn configuration_errors() {
    let map = Map {
        size: 1.0,
        rects: vec![],
    };
    let bad = |config| {
        FmtStar::new(config, map.space(), map.checker())
            .err()
            .unwrap()
            .to_string()
    };
    assert!(
        bad(FmtStarConfig {
            num_samples: 0,
            ..FmtStarConfig::default()
        })
        .contains("num_samples")
    );
    assert!(
        bad(FmtStarConfig {
            radius_multiplier: f64::NAN,
            ..FmtStarConfig::default()
        })
        .contains("radius_multiplier")
    );
    let inverted = EuclideanSpace::new([1.0, 0.0], [0.0, 1.0]);
    assert!(FmtStar::new(FmtStarConfig::default(), inverted, map.checker()).is_err());
}

/// Smoothing (raw and shortcut paths) on the hand-made maps: the result is free under the
/// exact oracle, not longer, keeps the endpoints, and on the raw FMT* path really
/// shortens it.
#[test]
fn smoothing_keeps_paths_free_and_not_longer() {
    let cases = [
        (wall_with_gap(), [0.1, 0.1], [0.9, 0.1], 0.01, 4000),
        (maze(), [1.0, 1.0], [9.0, 1.0], 0.1, 6000),
    ];
    for (map, s, g, r, n) in cases {
        let out = plan(
            &map,
            n,
            5,
            s,
            &GoalBall {
                center: g,
                radius: r,
            },
        );
        let raw = out.path().unwrap().to_vec();
        let short = shortcut(&raw, &map.checker());
        for input in [&raw, &short] {
            let sm = smooth(input, &map.checker(), &SmoothingConfig::default());
            assert!(
                map.path_is_free(&sm.path),
                "smoothed path crosses an obstacle"
            );
            assert!(sm.path.iter().all(|p| map.checker().is_valid(p)));
            assert!(sm.length <= path_length(input) + 1e-9);
            assert!((sm.length - path_length(&sm.path)).abs() < 1e-9);
            assert_eq!(sm.path.first(), input.first());
            assert_eq!(sm.path.last(), input.last());
        }
        let sm = smooth(&raw, &map.checker(), &SmoothingConfig::default());
        assert!(sm.applied, "the jagged FMT* path is smoothed");
        assert!(
            sm.length < path_length(&raw) - 1e-3,
            "{} vs {}",
            sm.length,
            path_length(&raw)
        );
        assert!(sm.length >= map.optimum(s, g) - r - 1e-9);
    }
}

/// A checker that knows its clearance (distance to the inflated rectangles and the map
/// border): smoothing uses boxes inside the free balls.
struct ClearanceChecker<'a> {
    map: &'a Map,
    inner: DiscreteMotionChecker<StatePredicate<'a>>,
}

type StatePredicate<'a> = Box<dyn Fn(&[f64]) -> bool + 'a>;

impl ValidityChecker for ClearanceChecker<'_> {
    fn is_valid(&self, p: &[f64]) -> bool {
        self.inner.is_valid(p)
    }
    fn check_motion(&self, a: &[f64], b: &[f64]) -> bool {
        self.inner.check_motion(a, b)
    }
    fn clearance(&self, p: &[f64]) -> Option<f64> {
        let size = self.map.size;
        let mut c = p
            .iter()
            .map(|&v| v.min(size - v))
            .fold(f64::INFINITY, f64::min);
        for r in &self.map.rects {
            let r = r.inflate(RES * size);
            let dx = (r.lo[0] - p[0]).max(p[0] - r.hi[0]).max(0.0);
            let dy = (r.lo[1] - p[1]).max(p[1] - r.hi[1]).max(0.0);
            c = c.min((dx * dx + dy * dy).sqrt());
        }
        Some(c.max(0.0))
    }
}

#[test]
fn smoothing_with_a_known_clearance_and_through_post_process() {
    let map = maze();
    let (s, g) = ([1.0, 1.0], [9.0, 1.0]);
    let checker = ClearanceChecker {
        map: &map,
        inner: DiscreteMotionChecker {
            is_valid: Box::new(map.checker().is_valid),
            resolution: RES * map.size,
        },
    };
    let config = FmtStarConfig {
        num_samples: 6000,
        seed: 9,
        smoothing: Some(SmoothingConfig::default()),
        ..FmtStarConfig::default()
    };
    let planner = FmtStar::new(config, map.space(), checker).unwrap();
    let goal = GoalBall {
        center: g,
        radius: 0.1,
    };
    let out = planner.solve(&s, &goal, &Termination::never()).outcome;
    let raw = out.path().unwrap();
    let sm = smooth(raw, planner.checker(), &SmoothingConfig::default());
    assert!(sm.applied);
    assert!(map.path_is_free(&sm.path));
    assert!(sm.length < path_length(raw));
    let post = planner.post_process(raw);
    assert!(map.path_is_free(&post));
    assert!(path_length(&post) <= path_length(&shortcut(raw, planner.checker())) + 1e-9);
    assert_eq!(post.last(), raw.last());
}

fn random_map() -> impl Strategy<Value = Map> {
    prop::collection::vec(
        (0.05..0.85f64, 0.05..0.85f64, 0.03..0.3f64, 0.03..0.3f64),
        0..7,
    )
    .prop_map(|v| Map {
        size: 1.0,
        rects: v
            .into_iter()
            .map(|(x, y, w, h)| Rect {
                lo: [x, y],
                hi: [(x + w).min(1.0), (y + h).min(1.0)],
            })
            // keep the start and goal corners free
            .filter(|r| {
                !r.inflate(0.05).contains(&[0.02, 0.02]) && !r.inflate(0.05).contains(&[0.98, 0.98])
            })
            .collect(),
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]
    /// Paths never cross obstacles (exact oracle), their cost is their length, and no
    /// cost beats the visibility-graph optimum; shortcutting keeps all of that.
    #[test]
    fn random_maps_paths_are_free_and_not_below_optimum(map in random_map(), seed in 0u64..1000) {
        let (s, g) = ([0.02, 0.02], [0.98, 0.98]);
        let out = plan(&map, 600, seed, s, &GoalBall { center: g, radius: 0.0 });
        let opt = map.optimum(s, g);
        if let PlanOutcome::Exact { path, cost } = &out {
            prop_assert!(map.path_is_free(path));
            prop_assert!((path_length(path) - cost).abs() < 1e-9);
            prop_assert!(*cost >= opt - 1e-9);
            let short = shortcut(path, &map.checker());
            prop_assert!(map.path_is_free(&short));
            prop_assert!(path_length(&short) <= cost + 1e-9);
            prop_assert!(path_length(&short) >= opt - 1e-9);
            prop_assert_eq!(short.first(), path.first());
            prop_assert_eq!(short.last(), path.last());
            // Smoothing never makes the path invalid or longer.
            let sm = smooth(path, &map.checker(), &SmoothingConfig::default());
            prop_assert!(map.path_is_free(&sm.path));
            prop_assert!(sm.length <= cost + 1e-9);
            prop_assert!(sm.length >= opt - 1e-9);
            prop_assert_eq!(sm.path.first(), path.first());
            prop_assert_eq!(sm.path.last(), path.last());
        } else {
            // A failure is only allowed where the inflated map really blocks the way or
            // the sample set is too thin; with no obstacles it must succeed.
            prop_assert!(!map.rects.is_empty(), "{out:?}");
        }
    }
}

/// The cache of failed motion checks answers some checks and changes no plan: every
/// check it answers is one the uncached planner makes (and sees fail).
#[test]
fn collision_check_cache_saves_checks_and_changes_no_plan() {
    let cases = [
        (wall_with_gap(), [0.1, 0.1], [0.9, 0.1], 0.02),
        (maze(), [1.0, 1.0], [9.0, 1.0], 0.2),
    ];
    for (map, start, goal, radius) in cases {
        let goal = GoalBall {
            center: goal,
            radius,
        };
        for seed in 1..=4 {
            let run = |cache_collision_checks| {
                let config = FmtStarConfig {
                    num_samples: 3000,
                    seed,
                    cache_collision_checks,
                    ..FmtStarConfig::default()
                };
                let planner = FmtStar::new(config, map.space(), map.checker()).unwrap();
                planner.solve(&start, &goal, &Termination::never())
            };
            let (cached, uncached) = (run(true), run(false));
            assert!(cached.outcome.is_exact());
            assert_eq!(cached.outcome, uncached.outcome);
            assert_eq!(uncached.stats.cached_collision_checks, 0);
            assert!(cached.stats.cached_collision_checks > 0);
            assert_eq!(
                cached.stats.collision_checks + cached.stats.cached_collision_checks,
                uncached.stats.collision_checks
            );
        }
    }
}

/// FMT* as Alg. 1 of the paper states it with OMPL's k-nearest options, written for
/// clarity: the same samples (the same generator draws), k-nearest by sorting every
/// other sample by exact distance, mutual neighbourhoods, the cheapest open neighbour as
/// parent, and a cost-ordered open set; no grid, no arena, no cache. Returns the path and
/// its cost when a goal sample is expanded.
fn reference_fmt(
    map: &Map,
    n: usize,
    seed: u64,
    start: [f64; 2],
    goal: &GoalBall<2>,
) -> Option<(Vec<[f64; 2]>, f64)> {
    use limp_fmt_star::StateSpace;
    use rand::SeedableRng;
    let checker = map.checker();
    let space = map.space();
    let mut pts = vec![start];
    pts.extend(
        goal.representatives()
            .into_iter()
            .filter(|g| checker.is_valid(g)),
    );
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut drawn = 0;
    while drawn < n {
        let p = space.sample_uniform(&mut rng);
        if checker.is_valid(&p) {
            pts.push(p);
            drawn += 1;
        }
    }
    let m = pts.len();
    let k = limp_fmt_star::nearest_k(2, m, 1.1) - 1;
    let near: Vec<Vec<usize>> = (0..m)
        .map(|i| {
            let mut others: Vec<usize> = (0..m).filter(|&j| j != i).collect();
            others.sort_by(|&a, &b| {
                let da = limp_fmt_star::squared_euclidean(&pts[a], &pts[i]);
                let db = limp_fmt_star::squared_euclidean(&pts[b], &pts[i]);
                da.total_cmp(&db).then(a.cmp(&b))
            });
            others.truncate(k);
            others
        })
        .collect();
    let mut cost = vec![f64::INFINITY; m];
    let mut parent = vec![usize::MAX; m];
    let (mut open, mut closed) = (vec![false; m], vec![false; m]);
    cost[0] = 0.0;
    open[0] = true;
    loop {
        let z = (0..m)
            .filter(|&i| open[i])
            .min_by(|&a, &b| cost[a].total_cmp(&cost[b]))?;
        if goal.contains(&pts[z]) {
            let mut path = vec![pts[z]];
            let mut v = z;
            while parent[v] != usize::MAX {
                v = parent[v];
                path.push(pts[v]);
            }
            path.reverse();
            return Some((path, cost[z]));
        }
        let mut joined = Vec::new();
        for &x in &near[z] {
            if open[x] || closed[x] || !near[x].contains(&z) {
                continue;
            }
            let best = near[x]
                .iter()
                .filter(|&&y| open[y])
                .map(|&y| (cost[y] + limp_fmt_star::euclidean(&pts[y], &pts[x]), y))
                .min_by(|a, b| a.0.total_cmp(&b.0));
            if let Some((c, y)) = best
                && checker.check_motion(&pts[y], &pts[x])
            {
                cost[x] = c;
                parent[x] = y;
                joined.push(x);
            }
        }
        for x in joined {
            open[x] = true;
        }
        open[z] = false;
        closed[z] = true;
    }
}

/// On random maps the planner finds exactly the reference's path (and cost), or, like
/// it, none.
#[test]
fn plans_equal_the_reference_fmt_on_random_maps() {
    use rand::{Rng, SeedableRng};
    let mut exact = 0;
    for case in 0..24u64 {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1000 + case);
        let rects = (0..rng.random_range(0..14))
            .map(|_| {
                let lo = [rng.random_range(0.0..0.9), rng.random_range(0.0..0.9)];
                let size = [rng.random_range(0.02..0.3), rng.random_range(0.02..0.3)];
                Rect {
                    lo,
                    hi: [lo[0] + size[0], lo[1] + size[1]],
                }
            })
            .collect();
        let map = Map { size: 1.0, rects };
        let checker = map.checker();
        let free = |rng: &mut rand_chacha::ChaCha8Rng| loop {
            let p = [rng.random_range(0.0..1.0), rng.random_range(0.0..1.0)];
            if checker.is_valid(&p) {
                return p;
            }
        };
        let (start, center) = (free(&mut rng), free(&mut rng));
        let goal = GoalBall {
            center,
            radius: 0.05,
        };
        let n = rng.random_range(100..700);
        let seed = rng.random();
        let config = FmtStarConfig {
            num_samples: n,
            seed,
            ..FmtStarConfig::default()
        };
        let planner = FmtStar::new(config, map.space(), map.checker()).unwrap();
        let got = planner.solve(&start, &goal, &Termination::never()).outcome;
        match reference_fmt(&map, n, seed, start, &goal) {
            Some((path, cost)) => {
                assert_eq!(got.path(), Some(&path[..]), "case {case}");
                assert_eq!(got.cost(), Some(cost), "case {case}");
                exact += 1;
            }
            None => assert!(!got.is_exact(), "case {case}"),
        }
    }
    assert!(exact >= 16, "{exact} of 24 cases have a path");
}
