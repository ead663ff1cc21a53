//! Simulates a real 4-step pick-and-place plan (~20 m) on the `kitchen_lounge` fixture
//! scene and reports the ratio of simulated time to wall time.
#![allow(clippy::unwrap_used, clippy::print_stdout, missing_docs)]

use std::hint::black_box;
use std::path::PathBuf;
use std::time::Instant;

use criterion::{Criterion, criterion_group, criterion_main};
use limp_pipeline::{Options, PlanOutcome};
use limp_scene_io::Scene;
use limp_sim::{Events, Executor, Progress, Sim, SimConfig};
use nalgebra::Point2;

const FORMULA: &str = "F(near[used_mug] & F(pick[used_mug] & F(near[coffee_table] & F release[used_mug, coffee_table])))";

enum Step {
    Go(Vec<Point2<f64>>),
    Pick(String),
    Release(String, String),
}

fn setup() -> (Scene, Vec<Step>, f64) {
    let path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/scenes/kitchen_lounge.json");
    let scene = limp_pipeline::load_scene(&path).unwrap();
    let f = limp_ltl::parse(FORMULA).unwrap();
    let run = limp_pipeline::plan(&scene, &f, None, &Options::default()).unwrap();
    let PlanOutcome::Planned(plan) = run.outcome else {
        panic!("no plan")
    };
    let mut held = String::new();
    let steps = plan
        .steps
        .iter()
        .map(|s| match &s.path {
            Some(p) => Step::Go(p.iter().map(|q| Point2::new(q[0], q[1])).collect()),
            None => {
                let id = s.target_id.clone().unwrap();
                if format!("{:?}", s.skill).eq_ignore_ascii_case("pick") {
                    held.clone_from(&id);
                    Step::Pick(id)
                } else {
                    Step::Release(held.clone(), id)
                }
            }
        })
        .collect();
    (scene, steps, plan.total_length_m)
}

/// Runs the plan once; the simulated seconds.
fn execute(scene: &Scene, steps: &[Step]) -> f64 {
    let mut sim = Sim::new(scene, SimConfig::default(), Events::none()).unwrap();
    for s in steps {
        match s {
            Step::Go(p) => {
                sim.start_path(p).unwrap();
                while sim.tick().unwrap() == Progress::Moving {}
            }
            Step::Pick(o) => {
                sim.pick(o).unwrap();
            }
            Step::Release(o, p) => {
                sim.release(o, p).unwrap();
            }
        }
    }
    sim.time()
}

fn bench(c: &mut Criterion) {
    let (scene, steps, length) = setup();
    let sim_time = execute(&scene, &steps);
    // Our own measurement of the ratio, over a fixed number of runs.
    let runs = 20;
    let t0 = Instant::now();
    for _ in 0..runs {
        black_box(execute(&scene, &steps));
    }
    let wall = t0.elapsed().as_secs_f64() / f64::from(runs);
    println!(
        "plan: {} steps, {length:.1} m; simulated {sim_time:.2} s in {:.2} ms wall per run: {:.0}x real time",
        steps.len(),
        wall * 1e3,
        sim_time / wall
    );
    c.bench_function("sim/kitchen_lounge pick-and-place", |b| {
        b.iter(|| black_box(execute(&scene, &steps)));
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
