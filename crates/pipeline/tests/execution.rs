//! Carrying plans out in the physics simulator under the runtime monitor, on the fixture
//! scenes, with the perturbations of the real world: an object moved after planning, a
//! grasp that fails twice, a corridor that closes, tracking error beside a forbidden
//! region. Every run is judged by the verifier (the monitor's verdict) and, here,
//! independently from the simulator's true trace and object positions.
#![allow(clippy::unwrap_used, missing_docs)]

use std::path::PathBuf;

use limp_pipeline::{Options, Outcome, PlanOutcome};
use limp_scene_io::Scene;
use limp_sim::{Events, Sim, SimConfig};
use nalgebra::{Point2, Point3};

fn scene(name: &str) -> Scene {
    let path: PathBuf = [
        env!("CARGO_MANIFEST_DIR"),
        "../../fixtures/scenes",
        &format!("{name}.json"),
    ]
    .iter()
    .collect();
    limp_pipeline::load_scene(&path).unwrap()
}

fn plan(scene: &Scene, formula: &str) -> Option<limp_pipeline::Plan> {
    let formula = limp_ltl::parse(formula).unwrap();
    match limp_pipeline::plan(scene, &formula, None, &Options::default())
        .unwrap()
        .outcome
    {
        PlanOutcome::Planned(p) => {
            assert!(p.verified);
            Some(p)
        }
        PlanOutcome::Infeasible(_) => None,
    }
}

fn sim(scene: &Scene, events: &str) -> Sim {
    let events = Events::parse(events, "test events", scene).unwrap();
    Sim::new(
        scene,
        SimConfig {
            lookahead: 0.15,
            corner_deviation: 0.02,
            ..SimConfig::default()
        },
        events,
    )
    .unwrap()
}

/// The planar distance from `p` to the segment `a`–`b`.
fn segment_distance(p: Point2<f64>, a: Point2<f64>, b: Point2<f64>) -> f64 {
    let ab = b - a;
    let t = if ab.norm_squared() > 0.0 {
        ((p - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (a + ab * t - p).norm()
}

/// Every true pose of the run keeps the robot's disc out of the scene's obstacles.
fn assert_collision_free(scene: &Scene, sim: &Sim) {
    let grid = scene.nav_grid();
    for p in &sim.trace().poses {
        let q = Point2::new(p.pose.x, p.pose.y);
        let cell = grid.cell_of(q).unwrap();
        assert!(!grid.is_occupied(cell), "inside an obstacle at {q:?}");
    }
}

/// (scene, object referent, object id, place referent, a place the object is moved to).
const DELIVERIES: [(&str, &str, &str, &str, [f64; 3]); 5] = [
    (
        "kitchen_lounge",
        "sprite_can",
        "sprite_1",
        "sink",
        [8.9, 3.6, 0.981],
    ),
    (
        "home",
        "soda_can",
        "soda_can_1",
        "trash_can",
        [7.4, 3.7, 0.821],
    ),
    (
        "lab_lounge",
        "green_plush_toy",
        "plush_toy_green",
        "sink",
        [7.9, 10.2, 0.15],
    ),
    ("apartment", "coke", "coke_1", "sink", [4.0, 1.4, 0.981]),
    (
        "office_floor",
        "coffee_mug",
        "mug_1",
        "front_desk",
        [11.0, 2.4, 0.97],
    ),
];

#[test]
fn a_moved_object_is_found_and_delivered_and_a_grasp_failing_twice_is_retried() {
    for (name, object, id, place, to) in DELIVERIES {
        let scene = scene(name);
        let formula = format!(
            "F(near[{object}] & F(pick[{object}] & F(near[{place}] & F release[{object}, {place}])))"
        );
        let plan = plan(&scene, &formula).unwrap();
        let events = format!(
            r#"{{"format": "limp-sim-events/1", "events": [
                {{"at": 0, "fail_grasp": {{"id": "{id}", "times": 2}}}},
                {{"when_within": {{"distance": 3.5, "object": "{id}"}},
                  "move_object": {{"id": "{id}", "to": [{}, {}, {}]}}}}]}}"#,
            to[0], to[1], to[2]
        );
        let mut sim = sim(&scene, &events);
        let run = limp_pipeline::execute(&plan, &scene, &mut sim, &Options::default()).unwrap();
        assert_eq!(run.outcome, Outcome::Completed, "{name}: {:#?}", run.events);
        assert_eq!(run.verdict, Ok(()), "{name}");
        assert!(run.replans >= 1, "{name}: the move was not noticed");
        // Independently: two failed picks then one that held, a release at a place.
        let skills = &sim.trace().skills;
        let picks: Vec<_> = skills
            .iter()
            .filter(|s| s.object == id && s.place.is_none())
            .collect();
        let slipped = picks
            .iter()
            .filter(|s| !s.done && s.reason.as_deref().is_some_and(|r| r.contains("slipped")))
            .count();
        assert_eq!(slipped, 2, "{name}: {skills:?}");
        assert!(picks.last().is_some_and(|s| s.done), "{name}: {skills:?}");
        let release = skills
            .iter()
            .rfind(|s| s.done && s.place.is_some())
            .unwrap();
        let place_id = release.place.clone().unwrap();
        let rest = sim.object_position(id).unwrap();
        let place_at = sim.object_position(&place_id).unwrap();
        assert!(
            (rest.xy() - place_at.xy()).norm() < 0.5,
            "{name}: {id} rests at {rest:?}, {place_id} is at {place_at:?}"
        );
        assert!(scene.objects().iter().any(|o| o.id == place_id));
        assert_collision_free(&scene, &sim);
    }
}

/// A far destination on every fixture scene: (scene, referent).
const DESTINATIONS: [(&str, &str); 5] = [
    ("kitchen_lounge", "sink"),
    ("home", "bed"),
    ("lab_lounge", "whiteboard"),
    ("office_floor", "staircase"),
    ("apartment", "kettle"),
];

#[test]
fn a_blocked_corridor_is_replanned_around_or_refused_with_the_reason() {
    for (name, target) in DESTINATIONS {
        let scene = scene(name);
        let Some(plan) = plan(&scene, &format!("F near[{target}]")) else {
            panic!("{name}: no plan to {target}")
        };
        let path = plan.steps[0].path.clone().unwrap();
        let at = path[path.len() * 3 / 5];
        let (lo, hi) = (
            [at[0] - 0.3, at[1] - 0.3, 0.0],
            [at[0] + 0.3, at[1] + 0.3, 1.2],
        );
        let events = format!(
            r#"{{"format": "limp-sim-events/1", "events": [
                {{"when_within": {{"distance": 2.0, "point": [{}, {}]}},
                  "add_obstacle": {{"min": {lo:?}, "max": {hi:?}}}}}]}}"#,
            at[0], at[1]
        );
        let mut sim = sim(&scene, &events);
        let run = limp_pipeline::execute(&plan, &scene, &mut sim, &Options::default()).unwrap();
        match &run.outcome {
            Outcome::Completed => assert_eq!(run.verdict, Ok(()), "{name}"),
            Outcome::Infeasible(why) => assert!(!why.reason.is_empty(), "{name}"),
            other => panic!("{name}: {other:?} {:#?}", run.events),
        }
        assert!(
            !sim.trace().events.is_empty(),
            "{name}: the box never appeared"
        );
        // Independently: the disc never overlapped the box.
        let r = scene.robot_radius();
        for p in &sim.trace().poses {
            let dx = (lo[0] - p.pose.x).max(p.pose.x - hi[0]).max(0.0);
            let dy = (lo[1] - p.pose.y).max(p.pose.y - hi[1]).max(0.0);
            assert!(
                dx.hypot(dy) >= r - 0.05,
                "{name}: the robot hit the box at {:?}",
                p.pose
            );
        }
        assert_collision_free(&scene, &sim);
    }
}

#[test]
fn a_wall_across_the_way_ends_the_run_with_the_reason() {
    let scene = scene("home");
    let plan = plan(&scene, "F near[bed]").unwrap();
    let path = plan.steps[0].path.clone().unwrap();
    let at = path[path.len() / 2];
    let b = scene.bounds();
    let events = format!(
        r#"{{"format": "limp-sim-events/1", "events": [
            {{"when_within": {{"distance": 2.5, "point": [{}, {}]}},
              "add_obstacle": {{"min": [{}, {}, 0.0], "max": [{}, {}, 2.0]}}}},
            {{"when_within": {{"distance": 2.5, "point": [{}, {}]}},
              "add_obstacle": {{"min": [{}, {}, 0.0], "max": [{}, {}, 2.0]}}}}]}}"#,
        at[0],
        at[1],
        b.min.x,
        at[1] - 0.1,
        b.max.x,
        at[1] + 0.1,
        at[0],
        at[1],
        at[0] - 0.1,
        b.min.y,
        at[0] + 0.1,
        b.max.y,
    );
    let mut sim = sim(&scene, &events);
    let run = limp_pipeline::execute(&plan, &scene, &mut sim, &Options::default()).unwrap();
    let bed = scene
        .objects()
        .iter()
        .find(|o| o.label == "bed")
        .unwrap()
        .center
        .xy();
    let reached = sim
        .trace()
        .poses
        .iter()
        .any(|p| (Point2::new(p.pose.x, p.pose.y) - bed).norm() <= 1.0);
    match &run.outcome {
        Outcome::Infeasible(why) => {
            assert!(why.to_string().contains("no plan"), "{why}");
            assert!(!reached);
            assert!(run.verdict.is_err());
        }
        Outcome::Completed => assert!(reached && run.verdict.is_ok()),
        other => panic!("{other:?}"),
    }
    assert_collision_free(&scene, &sim);
}

#[test]
fn tracking_error_beside_a_forbidden_region_never_violates_it() {
    let mut tested = 0;
    for (name, goal) in DESTINATIONS {
        let scene = scene(name);
        let free = plan(&scene, &format!("F near[{goal}]")).unwrap();
        let path: Vec<Point2<f64>> = free.steps[0]
            .path
            .iter()
            .flatten()
            .map(|p| Point2::new(p[0], p[1]))
            .collect();
        let start = path[0];
        let end = *path.last().unwrap();
        // The object with a unique label closest to the free path (but not at its ends):
        // forbidding it bends the path round it at θ.
        let mut candidates: Vec<(f64, String, Point3<f64>)> = scene
            .objects()
            .iter()
            .filter(|o| {
                scene
                    .objects()
                    .iter()
                    .filter(|p| p.label == o.label)
                    .count()
                    == 1
            })
            .filter(|o| o.label.chars().all(|c| c.is_ascii_lowercase() || c == ' '))
            .map(|o| {
                let c = o.center.xy();
                let d = path
                    .windows(2)
                    .map(|w| segment_distance(c, w[0], w[1]))
                    .fold(f64::INFINITY, f64::min);
                (d, o.label.replace(' ', "_"), o.center)
            })
            .filter(|(d, _, c)| {
                *d < 1.5 && (c.xy() - start).norm() > 1.2 && (c.xy() - end).norm() > 1.5
            })
            .collect();
        candidates.sort_by(|a, b| a.0.total_cmp(&b.0));
        let Some((plan, label, center)) = candidates.iter().find_map(|(_, label, c)| {
            plan(&scene, &format!("F near[{goal}] & G !near[{label}]"))
                .map(|p| (p, label.clone(), *c))
        }) else {
            eprintln!("{name}: no forbidden object beside the path to {goal}; nothing to test");
            continue;
        };
        tested += 1;
        let mut sim = sim(&scene, r#"{"format": "limp-sim-events/1"}"#);
        let run = limp_pipeline::execute(&plan, &scene, &mut sim, &Options::default()).unwrap();
        let closest = sim
            .trace()
            .poses
            .iter()
            .map(|p| (Point2::new(p.pose.x, p.pose.y) - center.xy()).norm())
            .fold(f64::INFINITY, f64::min);
        assert!(closest > 1.0, "{name}: came {closest:.3} m from {label}");
        if run.outcome == Outcome::Completed {
            assert_eq!(run.verdict, Ok(()), "{name}");
        }
        assert_collision_free(&scene, &sim);
    }
    assert!(
        tested >= 3,
        "only {tested} scenes had an object beside the path"
    );
}
