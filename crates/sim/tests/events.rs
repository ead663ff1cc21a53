//! Perturbation events on fixture scenes: timing, distance triggers, moved objects,
//! added obstacles (Blocked, never penetrating), failing grasps, localisation noise, and
//! the field errors of bad events files.
#![allow(clippy::unwrap_used)]

mod common;

use common::{Step, drive, fixture, plan, scene};
use limp_scene_io::Scene;
use limp_sim::{Error, Events, Executor, Progress, Sim, SimConfig, SkillResult};
use nalgebra::Point2;

fn events(scene: &Scene, body: &str) -> Events {
    let text = format!(r#"{{"format": "limp-sim-events/1", "events": [{body}]}}"#);
    Events::parse(&text, "test.json", scene).unwrap()
}

fn fridge_path(scene: &Scene) -> Vec<Point2<f64>> {
    let Step::Go(p) = plan(scene, "F near[fridge]").remove(0) else {
        panic!()
    };
    p
}

#[test]
fn time_event_moves_an_object_at_its_time() {
    let scene = scene("home");
    let ev = events(
        &scene,
        r#"{"at": 1.0, "move_object": {"id": "soda_can_1", "to": [3.0, 3.0, 0.5]}}"#,
    );
    let mut sim = Sim::new(&scene, SimConfig::default(), ev).unwrap();
    let path = fridge_path(&scene);
    sim.start_path(&path).unwrap();
    let dt = sim.config().dt;
    while sim.time() < 0.9 {
        sim.tick().unwrap();
    }
    assert!(sim.trace().events.is_empty());
    assert!((sim.object_position("soda_can_1").unwrap().x - 8.3).abs() < 1e-6);
    while sim.time() < 3.0 {
        sim.tick().unwrap();
    }
    let fired = &sim.trace().events;
    assert_eq!(fired.len(), 1);
    assert!(
        fired[0].time >= 1.0 - 1e-9 && fired[0].time < 1.0 + dt,
        "{}",
        fired[0].time
    );
    assert_eq!(fired[0].action, "move_object");
    // Dropped from 0.5 m, it fell onto the floor.
    let can = sim.object_position("soda_can_1").unwrap();
    assert!(
        (can.x - 3.0).abs() < 0.05 && (can.y - 3.0).abs() < 0.05,
        "{can}"
    );
    assert!((can.z - 0.061).abs() < 0.01, "{can}");
}

#[test]
fn distance_event_fires_when_the_robot_comes_within() {
    let scene = scene("home");
    let ev = events(
        &scene,
        r#"{"when_within": {"distance": 1.5, "object": "fridge_1"}, "localisation_noise": {"sigma": 0.1}}"#,
    );
    let mut sim = Sim::new(&scene, SimConfig::default(), ev).unwrap();
    let path = fridge_path(&scene);
    assert_eq!(drive(&mut sim, &path, 300.0), Progress::Arrived);
    let fired = &sim.trace().events;
    assert_eq!(fired.len(), 1);
    let fridge = Point2::new(7.0, 0.51);
    let poses = &sim.trace().poses;
    let k = poses
        .iter()
        .position(|p| (p.time - fired[0].time).abs() < 1e-9)
        .unwrap();
    assert!((poses[k].pose.position() - fridge).norm() <= 1.5);
    assert!((poses[k - 1].pose.position() - fridge).norm() > 1.5);
}

#[test]
fn added_obstacle_blocks_instead_of_penetrating() {
    let scene = scene("home");
    let path = fridge_path(&scene);
    // A box on the path, 2 m along it.
    let mut s = 0.0;
    let mut at = path[0];
    for w in path.windows(2) {
        let l = (w[1] - w[0]).norm();
        if s + l >= 2.0 {
            at = w[0] + (w[1] - w[0]) * ((2.0 - s) / l);
            break;
        }
        s += l;
    }
    let body = format!(
        r#"{{"at": 0.5, "add_obstacle": {{"min": [{}, {}, 0.0], "max": [{}, {}, 1.0]}}}}"#,
        at.x - 0.3,
        at.y - 0.3,
        at.x + 0.3,
        at.y + 0.3
    );
    let ev = events(&scene, &body);
    let cfg = SimConfig::default();
    let mut sim = Sim::new(&scene, cfg.clone(), ev).unwrap();
    let got = drive(&mut sim, &path, 60.0);
    let Progress::Blocked(why) = got else {
        panic!("{got:?}")
    };
    assert!(why.contains("events[0]"), "{why}");
    let b = sim.added_obstacles()[0];
    for t in &sim.trace().poses {
        let p = t.pose.position();
        let dx = (b.min.x - p.x).max(0.0).max(p.x - b.max.x);
        let dy = (b.min.y - p.y).max(0.0).max(p.y - b.max.y);
        assert!(dx.hypot(dy) >= scene.robot_radius() - cfg.collision_margin - 1e-6);
    }
    // Stopped, with a planned brake (never faster than the limit).
    assert_eq!(sim.velocity().norm(), 0.0);
    let obs = sim.observe().unwrap();
    assert_eq!(obs.obstacles, vec![b]);
    // Still blocked on the next tick.
    assert!(matches!(sim.tick().unwrap(), Progress::Blocked(_)));
}

#[test]
fn fail_grasp_fails_exactly_n_times() {
    let scene = scene("kitchen_lounge");
    let ev = events(
        &scene,
        r#"{"at": 0, "fail_grasp": {"id": "mug_used", "times": 2}}"#,
    );
    let mut sim = Sim::new(&scene, SimConfig::default(), ev).unwrap();
    let Step::Go(path) = plan(&scene, "F near[used_mug]").remove(0) else {
        panic!()
    };
    assert_eq!(drive(&mut sim, &path, 300.0), Progress::Arrived);
    assert!(matches!(
        sim.pick("mug_used").unwrap(),
        SkillResult::Failed(_)
    ));
    assert!(matches!(
        sim.pick("mug_used").unwrap(),
        SkillResult::Failed(_)
    ));
    assert_eq!(sim.pick("mug_used").unwrap(), SkillResult::Done);
}

#[test]
fn localisation_noise_is_seeded_and_only_in_the_report() {
    let scene = scene("home");
    let obs = |seed| {
        let ev = events(&scene, r#"{"at": 0, "localisation_noise": {"sigma": 0.2}}"#);
        let cfg = SimConfig {
            seed,
            ..SimConfig::default()
        };
        let mut sim = Sim::new(&scene, cfg, ev).unwrap();
        let v: Vec<_> = (0..200).map(|_| sim.observe().unwrap().pose).collect();
        (v, sim.pose())
    };
    let (a, truth) = obs(7);
    let (b, _) = obs(7);
    let (c, _) = obs(8);
    assert_eq!(a, b);
    assert_ne!(a, c);
    let n = a.len() as f64;
    let var = a.iter().map(|p| (p.x - truth.x).powi(2)).sum::<f64>() / n;
    assert!((var.sqrt() - 0.2).abs() < 0.05, "sigma {}", var.sqrt());
    assert_eq!(truth.x, 3.0);
}

#[test]
fn observation_sees_objects_within_range_only() {
    let scene = scene("home");
    let mut sim = Sim::new(&scene, SimConfig::default(), Events::none()).unwrap();
    let obs = sim.observe().unwrap();
    let here = obs.pose.position();
    assert!(!obs.objects.is_empty());
    for s in &obs.objects {
        assert!((Point2::new(s.center.x, s.center.y) - here).norm() <= 4.0);
    }
    assert!(!obs.objects.iter().any(|s| s.id == "toilet_1"));
}

fn err(scene: &Scene, text: &str) -> String {
    Events::parse(text, "ev.json", scene)
        .unwrap_err()
        .to_string()
}

#[test]
fn bad_events_files_name_the_field() {
    let scene = scene("home");
    let wrap = |b: &str| format!("{{\"format\": \"limp-sim-events/1\", \"events\": [{b}]}}");
    let ok = r#"{"at": 1, "fail_grasp": {"id": "soda_can_1", "times": 1}}"#;
    let cases = [
        (
            wrap(&format!(
                r#"{ok}, {ok}, {{"at": 1, "move_object": {{"id": "mug_9", "to": [1, 1, 1]}}}}"#
            )),
            "events[2].move_object.id: unknown object \"mug_9\"",
        ),
        (
            wrap(r#"{"at": -1, "fail_grasp": {"id": "soda_can_1", "times": 1}}"#),
            "events[0].at: must be a finite, non-negative time",
        ),
        (
            wrap(r#"{"at": 1, "add_obstacle": {"min": [1, 1, 0], "max": [20, 2, 1]}}"#),
            "events[0].add_obstacle: the box",
        ),
        (
            wrap(r#"{"at": 1, "add_obstacle": {"min": [1, 1, 0], "max": [0.5, 2, 1]}}"#),
            "events[0].add_obstacle.max: must exceed min",
        ),
        (
            wrap(r#"{"at": 1, "move_object": {"id": "soda_can_1", "to": [1, 1, -3]}}"#),
            "events[0].move_object.to: [1, 1, -3] lies outside",
        ),
        (
            wrap(
                r#"{"when_within": {"distance": 0, "point": [1, 1]}, "localisation_noise": {"sigma": 0.1}}"#,
            ),
            "events[0].when_within.distance",
        ),
        (
            wrap(
                r#"{"when_within": {"distance": 1, "object": "x"}, "localisation_noise": {"sigma": 0.1}}"#,
            ),
            "events[0].when_within.object: unknown object \"x\"",
        ),
        (
            wrap(r#"{"at": 1, "localisation_noise": {"sigma": -0.1}}"#),
            "events[0].localisation_noise.sigma",
        ),
        (wrap(r#"{"at": 1}"#), "events[0]: needs exactly one action"),
        (
            wrap(r#"{"localisation_noise": {"sigma": 0.1}}"#),
            "events[0]: needs exactly one trigger",
        ),
        (
            wrap(r#"{"at": 1, "fail_grasp": {"id": "soda_can_1", "times": 0}}"#),
            "events[0].fail_grasp.times: must be at least 1",
        ),
        (
            "{\"format\": \"limp-sim-events/2\"}".to_string(),
            "format: expected \"limp-sim-events/1\"",
        ),
    ];
    for (text, want) in cases {
        let got = err(&scene, &text);
        assert!(got.contains(want), "got {got:?}, want {want:?}");
    }
    // Parse errors carry the line and column, and the field path.
    let text =
        "{\"format\": \"limp-sim-events/1\",\n \"events\": [\n  {\"at\": 1, \"colour\": 3}]}";
    let e = Events::parse(text, "ev.json", &scene).unwrap_err();
    let Error::Parse {
        line,
        column,
        field,
        ..
    } = &e
    else {
        panic!("{e}")
    };
    assert_eq!(*line, 3);
    assert!(*column > 5);
    assert_eq!(field, "events[0].colour");
    assert!(e.to_string().starts_with("ev.json:3:"), "{e}");
    let e = Events::read(&fixture("nope"), &scene).unwrap_err();
    assert!(matches!(e, Error::Io { .. }));
}

#[test]
fn a_byte_order_mark_is_named() {
    let scene = scene("home");
    let text = "\u{feff}{\"format\": \"limp-sim-events/1\", \"events\": []}";
    let msg = err(&scene, text);
    assert!(msg.starts_with("ev.json:1:1"), "{msg}");
    assert!(msg.contains("starts with a UTF-8 byte-order mark"), "{msg}");
}

#[test]
fn bad_config_is_refused() {
    let scene = scene("home");
    let cfg = SimConfig {
        max_accel: f64::NAN,
        ..SimConfig::default()
    };
    let e = Sim::new(&scene, cfg, Events::none()).unwrap_err();
    assert!(e.to_string().starts_with("config.max_accel:"), "{e}");
}
