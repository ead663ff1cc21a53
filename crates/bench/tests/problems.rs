//! The real benchmark problems: parsing, exact checkers against brute force, and the
//! harness end to end.
#![allow(clippy::unwrap_used, reason = "tests")]

use limp_bench::checkers::{DiscBoxes, VoxelEdt, sq_dist_point_box};
use limp_bench::{BoxSpec as Aabb, Collision, Problem, RunOptions, run};
use limp_fmt_star::ValidityChecker;
use proptest::prelude::*;

fn problems_dir() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/bench/problems")
}

fn load(name: &str) -> Problem {
    let text = std::fs::read_to_string(problems_dir().join(name)).unwrap();
    Problem::from_json(&text).unwrap()
}

fn all() -> Vec<Problem> {
    let mut names: Vec<_> = std::fs::read_dir(problems_dir())
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| n.ends_with(".json"))
        .collect();
    names.sort();
    assert!(names.len() >= 5);
    names.iter().map(|n| load(n)).collect()
}

#[test]
fn every_problem_parses_and_validates() {
    for p in all() {
        assert_eq!(p.dim, p.start.len());
        assert!(p.reference.is_some(), "{}", p.name);
    }
}

#[test]
fn malformed_problems_name_the_field() {
    let mut text = std::fs::read_to_string(problems_dir().join("2d_boxes10_seed1.json")).unwrap();
    let err = Problem::from_json(&text.replace("fmt-bench-problem/1", "fmt-bench-problem/9"))
        .unwrap_err();
    assert!(err.to_string().contains("fmt-bench-problem/9"), "{err}");
    text = text.replacen("\"start\": [\n  1.0,\n  1.0\n ]", "\"start\": [1.0]", 1);
    let err = Problem::from_json(&text).unwrap_err();
    assert!(err.to_string().contains("`start`"), "{err}");
    assert!(Problem::from_json("{").is_err());
    assert!(Problem::from_json("{\"format\": \"fmt-bench-problem/1\"}").is_err());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]
    #[test]
    fn disc_boxes_grid_is_exact(x in -0.5..20.5f64, y in -0.5..20.5f64) {
        for name in ["2d_boxes10_seed1.json", "2d_boxes200_seed1.json"] {
            let p = load(name);
            let c = DiscBoxes::<2>::from_problem(&p);
            prop_assert_eq!(c.valid(&[x, y]), c.valid_brute_force(&[x, y]));
        }
    }
}

/// States at distance `r (1 + t)` from every box of the map (beside faces and beyond
/// corners, `t` from -1e-3 to 1e-3 down to the last bits), where the fine cells of the
/// checker are mixed or just classified: each answer is the brute-force rule's.
#[test]
fn disc_boxes_fine_cells_are_exact_at_the_clearance_boundary() {
    for name in ["2d_boxes10_seed1.json", "2d_boxes200_seed1.json"] {
        let p = load(name);
        let c = DiscBoxes::<2>::from_problem(&p);
        let cells = c.sampling_cells().unwrap();
        let r = p.robot_radius;
        let mut differ = [0usize; 2];
        for o in &p.obstacles {
            let (lo, hi) = ([o.min[0], o.min[1]], [o.max[0], o.max[1]]);
            // Beside the four faces (at three places along each) and beyond the corners.
            let mut anchors = Vec::new();
            for f in [0.1, 0.5, 0.93] {
                let x = lo[0] + f * (hi[0] - lo[0]);
                let y = lo[1] + f * (hi[1] - lo[1]);
                anchors.push(([x, lo[1]], [0.0, -1.0]));
                anchors.push(([x, hi[1]], [0.0, 1.0]));
                anchors.push(([lo[0], y], [-1.0, 0.0]));
                anchors.push(([hi[0], y], [1.0, 0.0]));
            }
            let s = std::f64::consts::FRAC_1_SQRT_2;
            for (corner, dir) in [
                (lo, [-s, -s]),
                ([hi[0], lo[1]], [s, -s]),
                (hi, [s, s]),
                ([lo[0], hi[1]], [-s, s]),
            ] {
                anchors.push((corner, dir));
            }
            for (a, dir) in anchors {
                for t in [-1e-3, -1e-6, -1e-9, -1e-12, 0.0, 1e-12, 1e-9, 1e-6, 1e-3] {
                    let q = [a[0] + dir[0] * r * (1.0 + t), a[1] + dir[1] * r * (1.0 + t)];
                    let brute = c.valid_brute_force(&q);
                    assert_eq!(c.valid(&q), brute, "{name} {q:?}");
                    // Every valid state lies in a sampling cell.
                    assert!(!brute || cells.contains(&q), "{name} {q:?}");
                    differ[usize::from(brute)] += 1;
                }
            }
        }
        // Both answers occur (the states straddle the boundary).
        assert!(differ[0] > 100 && differ[1] > 100, "{name} {differ:?}");
    }
}

fn arb_boxes<const D: usize>() -> impl Strategy<Value = Vec<Aabb>> {
    prop::collection::vec(
        (
            prop::array::uniform::<_, D>(0.0..4.0f64),
            prop::array::uniform::<_, D>(0.0..1.5f64),
        ),
        0..12,
    )
    .prop_map(|v| {
        v.into_iter()
            .map(|(lo, size)| Aabb {
                min: lo.to_vec(),
                max: (0..D).map(|k| lo[k] + size[k]).collect(),
            })
            .collect()
    })
}

/// The fine cells never change an answer, and every valid state lies in a sampling cell.
fn exact_on_random_map<const D: usize>(
    boxes: &[Aabb],
    r: f64,
    cell: f64,
    pts: &[[f64; D]],
) -> Result<(), TestCaseError> {
    let c = DiscBoxes::<D>::new([0.0; D], [4.0; D], r, boxes, 0.05, cell);
    let cells = c.sampling_cells().unwrap();
    for q in pts {
        prop_assert_eq!(c.valid(q), c.valid_brute_force(q), "{:?}", q);
        prop_assert!(!c.valid(q) || cells.contains(q), "{:?}", q);
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    /// Random boxes, radius and acceleration grid.
    #[test]
    fn disc_boxes_are_exact_on_random_maps_2d(boxes in arb_boxes::<2>(), r in 0.01..0.8f64,
                                              cell in 0.05..1.0f64,
                                              pts in prop::collection::vec(prop::array::uniform2(-0.2..4.2f64), 300)) {
        exact_on_random_map(&boxes, r, cell, &pts)?;
    }
    #[test]
    fn disc_boxes_are_exact_on_random_maps_3d(boxes in arb_boxes::<3>(), r in 0.01..0.8f64,
                                              cell in 0.1..1.0f64,
                                              pts in prop::collection::vec(prop::array::uniform3(-0.2..4.2f64), 300)) {
        exact_on_random_map(&boxes, r, cell, &pts)?;
    }
}

#[test]
fn disc_boxes_boundary_cases() {
    let boxes = [Aabb {
        min: vec![1.0, 1.0],
        max: vec![2.0, 2.0],
    }];
    let c = DiscBoxes::<2>::new([0.0, 0.0], [3.0, 3.0], 0.5, &boxes, 0.05, 0.3);
    assert!(!c.is_valid(&[1.5, 1.5])); // inside
    assert!(!c.is_valid(&[0.5, 1.5])); // distance exactly r: invalid
    assert!(c.is_valid(&[0.49, 1.5]));
    let d = 0.5 / 2f64.sqrt();
    assert!(!c.is_valid(&[1.0 - d * 0.99, 1.0 - d * 0.99])); // corner region
    assert!(c.is_valid(&[1.0 - d * 1.01, 1.0 - d * 1.01]));
    assert!(!c.is_valid(&[3.01, 0.1])); // outside state bounds
    assert!(!c.check_motion(&[0.2, 1.5], &[2.8, 1.5]));
    assert!(c.check_motion(&[0.2, 0.2], &[2.8, 0.2]));
    assert_eq!(
        sq_dist_point_box(&[0.0, 0.0], &[1.0, 1.0], &[2.0, 2.0]),
        2.0
    );
}

#[test]
fn voxel_edt_matches_brute_force_on_a_small_map() {
    let text = std::fs::read_to_string(problems_dir().join("3d_voxel_boxes20_seed1.json")).unwrap();
    let mut p = Problem::from_json(&text).unwrap();
    // Coarsen to 0.25 m voxels (40 x 40 x 12) so brute force is cheap.
    p.collision = Collision::VoxelEdt {
        resolution: 0.25,
        origin: vec![0.0; 3],
        dims: vec![40, 40, 12],
        clearance_vox2: 2.0,
    };
    let c = VoxelEdt::<3>::from_problem(&p).unwrap();
    let cells = c.sampling_cells().unwrap();
    let center = |i: usize| 0.25 * (i as f64 + 0.5);
    let occupied = |x: f64, y: f64, z: f64| {
        p.obstacles.iter().any(|o| {
            x >= o.min[0]
                && x <= o.max[0]
                && y >= o.min[1]
                && y <= o.max[1]
                && z >= o.min[2]
                && z <= o.max[2]
        })
    };
    let mut occ = Vec::new();
    for i in 0..40 {
        for j in 0..40 {
            for k in 0..12 {
                if occupied(center(i), center(j), center(k)) {
                    occ.push((i as i64, j as i64, k as i64));
                }
            }
        }
    }
    assert!(!occ.is_empty());
    let mut checked = 0;
    for i in (0..40).step_by(3) {
        for j in (0..40).step_by(3) {
            for k in 0..12 {
                let p3 = [center(i), center(j), center(k)];
                let in_bounds = (0..3)
                    .all(|a| p3[a] >= p.state_bounds.min[a] && p3[a] <= p.state_bounds.max[a]);
                let sqd = occ
                    .iter()
                    .map(|&(a, b, c)| {
                        (a - i as i64).pow(2) + (b - j as i64).pow(2) + (c - k as i64).pow(2)
                    })
                    .min()
                    .unwrap();
                assert_eq!(c.is_valid(&p3), in_bounds && sqd > 2, "voxel {i} {j} {k}");
                assert!(!c.is_valid(&p3) || cells.contains(&p3), "voxel {i} {j} {k}");
                checked += 1;
            }
        }
    }
    assert!(checked > 1000);
}

#[test]
fn harness_solves_every_problem_near_the_reference() {
    for p in all() {
        let opts = RunOptions {
            samples: 1000,
            seed: 1,
            ..RunOptions::default()
        };
        let r = run(&p, &opts).unwrap();
        assert!(r.success, "{}: {:?}", p.name, r.outcome);
        // The contract checks edges at edge_check_resolution only; an 8x denser re-check
        // can catch a voxel corner clipped between two checked states (3D), never a box
        // crossed by a disc (2D: walls are much thicker than the spacing).
        if p.dim == 2 {
            assert!(r.path_rechecked, "{}", p.name);
        }
        let reference = p.reference.as_ref().unwrap();
        let cost = r.cost.unwrap();
        assert!(
            cost >= reference.lb_straight.unwrap() - p.goal.radius,
            "{}: {cost}",
            p.name
        );
        assert!(
            cost < reference.cost * 1.15,
            "{}: {cost} vs {}",
            p.name,
            reference.cost
        );
        let short = r.shortcut_cost.unwrap();
        assert!(short <= cost + 1e-9);
        assert!(r.collision_checks > 0 && r.k > 0);
        let first = &r.path[0];
        assert_eq!(first, &p.start);
    }
}
