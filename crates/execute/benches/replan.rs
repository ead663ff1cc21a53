//! A replan after an observed change, as the runtime monitor does it: the scene updated
//! with what was seen (`Scene::with_changes`: an object seen up to 2.5 m away, the robot 40 % along its way)
//! and the rest of a pick-and-place task planned from the automaton state the robot is
//! in (`limp_planner::plan_from`), on four fixture scenes. Target: under 50 ms.
#![allow(clippy::unwrap_used, missing_docs)]

use std::path::PathBuf;

use criterion::{Criterion, criterion_group, criterion_main};
use limp_crd::{Frame, Grounder};
use limp_planner::{Environment, PlanOutcome, PlannerConfig, Resume};
use limp_scene_io::{Scene, SceneChanges};
use nalgebra::Point3;

/// (scene, object referent, object id, place referent).
const TASKS: [(&str, &str, &str, &str); 4] = [
    ("kitchen_lounge", "sprite_can", "sprite_1", "sink"),
    ("home", "soda_can", "soda_can_1", "trash_can"),
    ("lab_lounge", "green_plush_toy", "plush_toy_green", "sink"),
    ("apartment", "coke", "coke_1", "sink"),
];

fn scene(name: &str) -> Scene {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join(format!("../../fixtures/scenes/{name}.json"));
    Scene::from_spec_file(&path).unwrap()
}

/// The replan as the monitor makes it: update the scene, ground, plan the rest from
/// `resume` keeping the tracking margin, and without it if that finds no way. The number
/// of steps planned (0: none).
fn replan(
    scene: &Scene,
    formula: &limp_ltl::Formula<limp_ltl::Atom>,
    changes: &SceneChanges,
    resume: &Resume,
) -> usize {
    let seen = scene.with_changes(changes).unwrap();
    let map = seen.semantic_map();
    let grounder = Grounder::new(&map, Frame::Viewer(scene.robot_start()));
    let plain = PlannerConfig::default();
    let with_margin = PlannerConfig {
        max_navigation_calls: 24,
        max_samples: plain.samples,
        ..PlannerConfig::default()
    };
    for (radius, config) in [
        (seen.robot_radius() + 0.1, &with_margin),
        (seen.robot_radius(), &plain),
    ] {
        let env = Environment::new(seen.nav_grid(), seen.robot().start, radius);
        let (outcome, _) =
            limp_planner::plan_from(formula, None, seen.name(), &env, &grounder, config, resume)
                .unwrap();
        match outcome {
            PlanOutcome::Planned(p) => return p.steps.len(),
            PlanOutcome::Infeasible(_) => {}
        }
    }
    0
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("replan");
    group.sample_size(20);
    for (name, object, id, place) in TASKS {
        let scene = scene(name);
        let formula = limp_ltl::parse(&format!(
            "F(near[{object}] & F(pick[{object}] & F(near[{place}] & F release[{object}, {place}])))"
        ))
        .unwrap();
        // The robot is 40 % along its planned way to the object when it sees the object
        // elsewhere.
        let map = scene.semantic_map();
        let grounder = Grounder::new(&map, Frame::Viewer(scene.robot_start()));
        let env = Environment::new(scene.nav_grid(), scene.robot().start, scene.robot_radius());
        let config = PlannerConfig::default();
        let PlanOutcome::Planned(first) =
            limp_planner::plan(&formula, None, name, &env, &grounder, &config).unwrap()
        else {
            panic!("{name}: no plan")
        };
        let path = first.steps[0].path.clone().unwrap();
        let [x, y, _] = path[path.len() * 2 / 5];
        let start = scene.robot().start;
        let target = scene.objects().iter().find(|o| o.id == id).unwrap().center;
        let toward = (target - start).xy();
        // Seen between 0.8 m and 2.5 m from where the scene has it, towards the open
        // floor the robot came from: the first such place that leaves it reachable.
        let resume = Resume {
            state: limp_automaton::TaskAutomaton::new(&formula)
                .unwrap()
                .initial(),
            ..Resume::default()
        };
        let back = -toward / toward.norm();
        let changes = [0.8, 1.5, 2.5]
            .iter()
            .map(|d| SceneChanges {
                moved: vec![(
                    id.to_string(),
                    Point3::new(target.x + back.x * d, target.y + back.y * d, target.z),
                )],
                added: Vec::new(),
                robot_at: Some((x, y, 0.0)),
            })
            .find(|c| replan(&scene, &formula, c, &resume) >= 4)
            .unwrap();
        group.bench_function(name, |b| {
            b.iter(|| replan(&scene, &formula, &changes, &resume))
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
