//! Following real planner paths on fixture scenes: tracking error, clearance, speed and
//! acceleration limits, arrival, determinism.
#![allow(clippy::unwrap_used)]

mod common;

use common::{Step, distance_to_path, drive, plan, scene};
use limp_sim::{Events, Executor, Progress, Sim, SimConfig, Trace};
use nalgebra::{Point2, Vector2};

fn check_limits(trace: &Trace, cfg: &SimConfig) {
    check_limits_until(trace, cfg, trace.poses.len());
}

/// The limits over the first `n` poses.
fn check_limits_until(trace: &Trace, cfg: &SimConfig, n: usize) {
    let trace = &Trace {
        poses: trace.poses[..n].to_vec(),
        ..trace.clone()
    };
    let p: Vec<Vector2<f64>> = trace
        .poses
        .iter()
        .map(|t| Vector2::new(t.pose.x, t.pose.y))
        .collect();
    for w in trace.poses.windows(2) {
        assert!((w[1].time - w[0].time - cfg.dt).abs() < 1e-9);
    }
    for w in p.windows(2) {
        let v = (w[1] - w[0]).norm() / cfg.dt;
        assert!(v <= cfg.max_speed + 1e-9, "speed {v}");
    }
    for w in p.windows(3) {
        let a = (w[2] - 2.0 * w[1] + w[0]).norm() / (cfg.dt * cfg.dt);
        assert!(a <= cfg.max_accel + 1e-6, "acceleration {a}");
    }
}

fn follow_plan(name: &str, formula: &str) -> (Sim, Vec<Vec<Point2<f64>>>) {
    let scene = scene(name);
    let cfg = SimConfig::default();
    let mut sim = Sim::new(&scene, cfg.clone(), Events::none()).unwrap();
    let mut paths = Vec::new();
    for step in plan(&scene, formula) {
        match step {
            Step::Go(path) => {
                let from = sim.trace().poses.len() - 1;
                let got = drive(&mut sim, &path, 300.0);
                assert_eq!(got, Progress::Arrived, "{name}: {formula}");
                let end = *path.last().unwrap();
                assert!((sim.pose().position() - end).norm() <= cfg.arrive_tolerance);
                let worst = sim.trace().poses[from..]
                    .iter()
                    .map(|t| distance_to_path(t.pose.position(), &path))
                    .fold(0.0, f64::max);
                assert!(worst <= 0.15, "{name}: tracking error {worst:.3} m");
                for t in &sim.trace().poses[from..] {
                    let p = t.pose.position();
                    assert!(
                        scene
                            .nav_grid()
                            .is_free(p, scene.robot_radius() - cfg.collision_margin),
                        "{name}: pose {p} inside an obstacle"
                    );
                }
                paths.push(path);
            }
            Step::Pick(o) => {
                assert_eq!(
                    sim.pick(&o).unwrap(),
                    limp_sim::SkillResult::Done,
                    "pick {o}"
                );
            }
            Step::Release(o, p) => {
                assert_eq!(
                    sim.release(&o, &p).unwrap(),
                    limp_sim::SkillResult::Done,
                    "release {o} on {p}"
                );
            }
        }
    }
    check_limits(sim.trace(), &cfg);
    (sim, paths)
}

#[test]
fn follows_planner_paths_on_fixture_scenes() {
    for (name, formula) in [
        ("home", "F near[fridge]"),
        ("apartment", "F near[fridge]"),
        ("office_floor", "F near[elevator]"),
    ] {
        let (sim, paths) = follow_plan(name, formula);
        assert!(!paths.is_empty());
        assert!(sim.trace().poses.len() > 10);
    }
}

#[test]
fn trace_is_not_the_planned_polyline() {
    let (sim, paths) = follow_plan("home", "F near[fridge]");
    let off = sim
        .trace()
        .poses
        .iter()
        .map(|t| distance_to_path(t.pose.position(), &paths[0]))
        .fold(0.0, f64::max);
    assert!(off > 1e-4, "the executed trace should cut corners a little");
}

#[test]
fn same_seed_same_trace() {
    let run = || follow_plan("home", "F near[fridge]").0.trace().clone();
    let (a, b) = (run(), run());
    assert_eq!(a, b);
    let back: Trace = serde_json::from_str(&a.to_json().unwrap()).unwrap();
    assert_eq!(back, a);
    assert_eq!(a.format, "limp-trace/1");
}

#[test]
fn next_pose_predicts_the_tick() {
    let scene = scene("home");
    let mut sim = Sim::new(&scene, SimConfig::default(), Events::none()).unwrap();
    assert_eq!(sim.next_pose().unwrap(), None);
    let Step::Go(path) = plan(&scene, "F near[fridge]").remove(0) else {
        panic!()
    };
    sim.start_path(&path).unwrap();
    for _ in 0..200 {
        let predicted = sim.next_pose().unwrap().unwrap();
        let p = sim.tick().unwrap();
        assert_eq!(sim.pose(), predicted);
        if p != Progress::Moving {
            break;
        }
    }
}

mod property {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

        /// Any two-segment path from the start: limits hold, the base never enters an
        /// obstacle, and it either arrives or reports Blocked.
        #[test]
        fn random_paths_respect_limits_and_obstacles(
            a in (-3.0f64..3.0, -1.0f64..3.0),
            b in (-3.0f64..3.0, -1.0f64..3.0),
        ) {
            let scene = common::scene("home");
            let cfg = SimConfig::default();
            let mut sim = Sim::new(&scene, cfg.clone(), Events::none()).unwrap();
            let s = sim.pose().position();
            let path = [s, Point2::new(s.x + a.0, s.y + a.1), Point2::new(s.x + a.0 + b.0, s.y + a.1 + b.1)];
            let got = drive(&mut sim, &path, 120.0);
            prop_assert!(matches!(got, Progress::Arrived | Progress::Blocked(_)), "{:?}", got);
            // An emergency stop (the next pose itself would collide) is the one place
            // where the acceleration limit may be exceeded: at the last tick.
            let emergency = matches!(&got, Progress::Blocked(why) if why.contains("emergency"));
            let n = sim.trace().poses.len();
            check_limits_until(sim.trace(), &cfg, if emergency { n - 1 } else { n });
            for t in &sim.trace().poses {
                prop_assert!(sim.blocked_at(t.pose.position()).is_none());
            }
        }
    }
}
