//! Helpers shared by the integration tests: fixture scenes, planner paths, driving.
#![allow(dead_code, clippy::unwrap_used)]

use std::path::PathBuf;

use limp_pipeline::{Options, PlanOutcome};
use limp_scene_io::Scene;
use limp_sim::{Executor, Progress, Sim};
use nalgebra::Point2;

pub fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/scenes")
        .join(format!("{name}.json"))
}

pub fn scene(name: &str) -> Scene {
    limp_pipeline::load_scene(&fixture(name)).unwrap()
}

/// A navigation or skill step of a real plan.
#[derive(Debug, Clone)]
pub enum Step {
    Go(Vec<Point2<f64>>),
    Pick(String),
    Release(String, String),
}

/// The steps of the planner's plan for `formula` in `scene`.
pub fn plan(scene: &Scene, formula: &str) -> Vec<Step> {
    let f = limp_ltl::parse(formula).unwrap();
    let run = limp_pipeline::plan(scene, &f, None, &Options::default()).unwrap();
    let PlanOutcome::Planned(plan) = run.outcome else {
        panic!("no plan for {formula}");
    };
    let mut held = None;
    plan.steps
        .iter()
        .map(|s| {
            if let Some(p) = &s.path {
                Step::Go(p.iter().map(|q| Point2::new(q[0], q[1])).collect())
            } else {
                let id = s.target_id.clone().unwrap();
                match format!("{:?}", s.skill).to_lowercase().as_str() {
                    "pick" => {
                        held = Some(id.clone());
                        Step::Pick(id)
                    }
                    "release" => Step::Release(held.take().unwrap(), id),
                    other => panic!("unexpected skill {other}"),
                }
            }
        })
        .collect()
}

/// Ticks until the path ends (or `max_time` passes); the last progress.
pub fn drive(sim: &mut Sim, path: &[Point2<f64>], max_time: f64) -> Progress {
    sim.start_path(path).unwrap();
    let until = sim.time() + max_time;
    loop {
        let p = sim.tick().unwrap();
        if p != Progress::Moving || sim.time() >= until {
            return p;
        }
    }
}

/// Distance from `p` to the polyline `path`.
pub fn distance_to_path(p: Point2<f64>, path: &[Point2<f64>]) -> f64 {
    if path.len() == 1 {
        return (p - path[0]).norm();
    }
    path.windows(2)
        .map(|w| {
            let ab = w[1] - w[0];
            let l2 = ab.norm_squared();
            let t = if l2 > 0.0 {
                ((p - w[0]).dot(&ab) / l2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            (w[0] + ab * t - p).norm()
        })
        .fold(f64::INFINITY, f64::min)
}
