//! The runtime monitor on a point robot that walks the commanded path exactly (a fixed
//! distance per tick), with the perturbations the monitor must handle: an object moved
//! after planning, a grasp that fails, a corridor that closes, drift towards a forbidden
//! region. Every run is judged twice: by the verifier (the monitor's verdict) and by an
//! independent check of the true poses and events here.
#![allow(clippy::unwrap_used, missing_docs)]

use std::collections::HashMap;
use std::path::Path;

use limp_crd::{ComparatorConfig, Frame, Grounder};
use limp_execute::{
    Event, ExecuteOptions, Executor, Fault, Observation, Outcome, Pose2, Progress, Sighting,
    SkillResult, execute,
};
use limp_planner::{Environment, Plan, PlanOutcome, PlannerConfig};
use limp_scene_io::{Aabb, Scene};
use nalgebra::{Point2, Point3, Vector2};

fn scene(name: &str) -> Scene {
    let path = format!(
        "{}/../../fixtures/scenes/{name}.json",
        env!("CARGO_MANIFEST_DIR")
    );
    Scene::from_spec_file(Path::new(&path)).unwrap()
}

fn options(scene: &Scene) -> ExecuteOptions {
    ExecuteOptions::new(
        PlannerConfig::default(),
        Frame::Viewer(scene.robot_start()),
        ComparatorConfig::default(),
    )
}

fn plan(scene: &Scene, formula: &str) -> Plan {
    let formula = limp_ltl::parse(formula).unwrap();
    let map = scene.semantic_map();
    let grounder = Grounder::new(&map, Frame::Viewer(scene.robot_start()));
    let env = Environment::new(scene.nav_grid(), scene.robot().start, scene.robot_radius());
    match limp_planner::plan(
        &formula,
        None,
        scene.name(),
        &env,
        &grounder,
        &PlannerConfig::default(),
    )
    .unwrap()
    {
        PlanOutcome::Planned(p) => {
            assert!(p.verified);
            p
        }
        PlanOutcome::Infeasible(why) => panic!("{why}"),
    }
}

/// A point robot: each tick it moves `step` metres along the path (plus `drift` sideways,
/// to the left of the direction of travel), objects are where the world has them.
struct Walker {
    pose: Point2<f64>,
    path: Vec<Point2<f64>>,
    time: f64,
    step: f64,
    drift: f64,
    objects: HashMap<String, Point3<f64>>,
    held: Option<String>,
    reach: f64,
    /// Picks of an object that fail before one succeeds.
    failing: HashMap<String, usize>,
    /// At this tick, this object moves there.
    moves: Vec<(usize, String, Point3<f64>)>,
    /// Boxes the robot cannot enter (and sees within 3 m).
    walls: Vec<Aabb>,
    ticks: usize,
    /// True poses, one per tick.
    truth: Vec<Point2<f64>>,
    /// Successful skills: (object, place).
    skills: Vec<(String, Option<String>)>,
}

impl Walker {
    fn new(scene: &Scene) -> Self {
        let s = scene.robot().start;
        Self {
            pose: Point2::new(s.x, s.y),
            path: Vec::new(),
            time: 0.0,
            step: 0.05,
            drift: 0.0,
            objects: scene
                .objects()
                .iter()
                .map(|o| (o.id.clone(), o.center))
                .collect(),
            held: None,
            reach: 1.0,
            failing: HashMap::new(),
            moves: Vec::new(),
            walls: Vec::new(),
            ticks: 0,
            truth: vec![Point2::new(s.x, s.y)],
            skills: Vec::new(),
        }
    }

    fn planned_next(&self) -> Option<Point2<f64>> {
        let target = *self.path.first()?;
        let d = target - self.pose;
        if d.norm() <= self.step {
            return Some(target);
        }
        let dir = d / d.norm();
        Some(self.pose + dir * self.step + Vector2::new(-dir.y, dir.x) * self.drift)
    }

    fn in_wall(&self, p: Point2<f64>) -> bool {
        self.walls.iter().any(|w| {
            p.x >= w.min.x - 0.3
                && p.x <= w.max.x + 0.3
                && p.y >= w.min.y - 0.3
                && p.y <= w.max.y + 0.3
        })
    }
}

impl Executor for Walker {
    fn observe(&mut self) -> Result<Observation, Fault> {
        let objects = self
            .objects
            .iter()
            .map(|(id, c)| Sighting {
                id: id.clone(),
                center: *c,
            })
            .collect();
        let obstacles = self
            .walls
            .iter()
            .filter(|w| (nalgebra::center(&w.min, &w.max).xy() - self.pose).norm() < 3.0)
            .copied()
            .collect();
        Ok(Observation {
            time: self.time,
            pose: Pose2 {
                x: self.pose.x,
                y: self.pose.y,
                yaw: 0.0,
            },
            held: self.held.clone(),
            objects,
            obstacles,
        })
    }

    fn start_path(&mut self, path: &[Point2<f64>]) -> Result<(), Fault> {
        self.path = path
            .iter()
            .copied()
            .skip_while(|p| (p - self.pose).norm() < 1e-9)
            .collect();
        Ok(())
    }

    fn next_pose(&mut self) -> Result<Option<Pose2>, Fault> {
        Ok(self.planned_next().map(|p| Pose2 {
            x: p.x,
            y: p.y,
            yaw: 0.0,
        }))
    }

    fn tick(&mut self) -> Result<Progress, Fault> {
        self.ticks += 1;
        self.time += 0.05;
        for (tick, id, to) in &self.moves {
            if *tick == self.ticks {
                self.objects.insert(id.clone(), *to);
            }
        }
        let Some(next) = self.planned_next() else {
            return Ok(Progress::Arrived);
        };
        if self.in_wall(next) {
            self.path.clear();
            return Ok(Progress::Blocked("a box is in the way".to_string()));
        }
        self.pose = next;
        self.truth.push(next);
        if let Some(h) = &self.held {
            let z = self.objects[h].z;
            self.objects
                .insert(h.clone(), Point3::new(next.x, next.y, z));
        }
        if self.path.first().is_some_and(|t| (t - next).norm() < 1e-9) {
            self.path.remove(0);
        }
        Ok(if self.path.is_empty() {
            Progress::Arrived
        } else {
            Progress::Moving
        })
    }

    fn stop(&mut self) -> Result<(), Fault> {
        self.path.clear();
        Ok(())
    }

    fn pick(&mut self, object: &str) -> Result<SkillResult, Fault> {
        let c = self.objects[object];
        if (c.xy() - self.pose).norm() > self.reach {
            return Ok(SkillResult::Failed("out of reach".to_string()));
        }
        if let Some(n) = self.failing.get_mut(object)
            && *n > 0
        {
            *n -= 1;
            return Ok(SkillResult::Failed("the grasp slipped".to_string()));
        }
        self.held = Some(object.to_string());
        self.skills.push((object.to_string(), None));
        Ok(SkillResult::Done)
    }

    fn release(&mut self, object: &str, place: &str) -> Result<SkillResult, Fault> {
        let p = self.objects[place];
        if (p.xy() - self.pose).norm() > self.reach {
            return Ok(SkillResult::Failed("out of reach".to_string()));
        }
        self.objects.insert(
            object.to_string(),
            p + nalgebra::Vector3::new(0.0, 0.0, 0.1),
        );
        self.held = None;
        self.skills
            .push((object.to_string(), Some(place.to_string())));
        Ok(SkillResult::Done)
    }
}

const DELIVER: &str =
    "F(near[sprite_can] & F(pick[sprite_can] & F(near[sink] & F release[sprite_can, sink])))";

fn replans(events: &[Event]) -> Vec<String> {
    events
        .iter()
        .filter_map(|e| match e {
            Event::Replanned { reason, .. } => Some(reason.clone()),
            _ => None,
        })
        .collect()
}

#[test]
fn an_unperturbed_plan_is_carried_out_and_its_trace_verified() {
    let scene = scene("kitchen_lounge");
    let plan = plan(&scene, DELIVER);
    let mut walker = Walker::new(&scene);
    let run = execute(&plan, &scene, &mut walker, &options(&scene)).unwrap();
    assert_eq!(run.outcome, Outcome::Completed, "{:?}", run.events);
    assert_eq!(run.verdict, Ok(()));
    assert_eq!(run.replans, 0);
    assert_eq!(
        walker.skills,
        [
            ("sprite_1".to_string(), None),
            ("sprite_1".to_string(), Some("sink_1".to_string()))
        ]
    );
    let can = walker.objects["sprite_1"].xy();
    assert!((can - walker.objects["sink_1"].xy()).norm() < 1e-9);
}

#[test]
fn an_object_moved_after_planning_is_found_at_its_new_place_and_still_delivered() {
    let scene = scene("kitchen_lounge");
    let plan = plan(&scene, DELIVER);
    let mut walker = Walker::new(&scene);
    // Someone puts the can on the coffee table by the start, early in the run.
    let moved = Point3::new(6.4, 4.3, 0.821);
    walker.moves.push((5, "sprite_1".to_string(), moved));
    let run = execute(&plan, &scene, &mut walker, &options(&scene)).unwrap();
    assert_eq!(run.outcome, Outcome::Completed, "{:?}", run.events);
    assert_eq!(run.verdict, Ok(()));
    let reasons = replans(&run.events);
    assert!(
        reasons.iter().any(|r| r.contains("sprite_1 is at")),
        "{reasons:?}"
    );
    // Independently: released at the sink, ending within reach of it.
    let end = walker.truth.last().unwrap();
    assert!((walker.objects["sprite_1"].xy() - walker.objects["sink_1"].xy()).norm() < 1e-9);
    assert!((end - walker.objects["sink_1"].xy()).norm() <= 1.0 + 1e-9);
    assert_eq!(walker.skills.len(), 2);
}

#[test]
fn a_grasp_failing_twice_is_retried_and_a_grasp_that_never_works_ends_the_run() {
    let scene = scene("kitchen_lounge");
    let plan = plan(&scene, DELIVER);
    let mut walker = Walker::new(&scene);
    walker.failing.insert("sprite_1".to_string(), 2);
    let run = execute(&plan, &scene, &mut walker, &options(&scene)).unwrap();
    assert_eq!(run.outcome, Outcome::Completed, "{:?}", run.events);
    assert_eq!(run.verdict, Ok(()));
    let failures = run
        .events
        .iter()
        .filter(|e| matches!(e, Event::Skill { outcome, .. } if outcome.starts_with("failed")))
        .count();
    assert_eq!(failures, 2);

    let mut walker = Walker::new(&scene);
    walker.failing.insert("sprite_1".to_string(), usize::MAX);
    let run = execute(&plan, &scene, &mut walker, &options(&scene)).unwrap();
    let Outcome::GaveUp(why) = &run.outcome else {
        panic!("{:?}", run.outcome)
    };
    assert!(why.contains("failed"), "{why}");
    assert!(run.verdict.is_err(), "an unfinished task is not verified");
    assert!(walker.skills.is_empty());
}

#[test]
fn a_blocked_corridor_is_replanned_around_or_refused_with_the_reason() {
    let scene = scene("kitchen_lounge");
    let plan = plan(&scene, "F near[sink]");
    // A box across the planned path, a few metres ahead.
    let path = plan.steps[0].path.clone().unwrap();
    let mid = path[path.len() / 2];
    let mut walker = Walker::new(&scene);
    walker.walls.push(Aabb {
        min: Point3::new(mid[0] - 0.3, mid[1] - 0.3, 0.0),
        max: Point3::new(mid[0] + 0.3, mid[1] + 0.3, 1.0),
    });
    let run = execute(&plan, &scene, &mut walker, &options(&scene)).unwrap();
    assert_eq!(run.outcome, Outcome::Completed, "{:?}", run.events);
    assert_eq!(run.verdict, Ok(()));
    assert!(!replans(&run.events).is_empty());
    assert!(walker.truth.iter().all(|p| !walker.in_wall(*p)));
    let sink = walker.objects["sink_1"].xy();
    assert!((walker.truth.last().unwrap() - sink).norm() <= 1.0 + 1e-9);

    // A wall across the whole room: no way is left.
    let mut walker = Walker::new(&scene);
    let b = scene.bounds();
    walker.walls.push(Aabb {
        min: Point3::new(mid[0] - 0.2, b.min.y, 0.0),
        max: Point3::new(mid[0] + 0.2, b.max.y, 1.0),
    });
    let run = execute(&plan, &scene, &mut walker, &options(&scene)).unwrap();
    assert!(
        matches!(run.outcome, Outcome::Infeasible(_) | Outcome::GaveUp(_)),
        "{:?}",
        run.outcome
    );
    assert!(walker.truth.iter().all(|p| !walker.in_wall(*p)));
}

#[test]
fn drift_towards_a_forbidden_region_stops_the_robot_before_it_violates_the_task() {
    let scene = scene("kitchen_lounge");
    let formula = "F near[sink] & G !near[sprite_can]";
    let plan = plan(&scene, formula);
    let mut walker = Walker::new(&scene);
    // Travelling east towards the sink, drifting right: towards the can.
    walker.drift = -0.03;
    let mut opts = options(&scene);
    opts.max_replans = 50;
    let run = execute(&plan, &scene, &mut walker, &opts).unwrap();
    assert!(
        run.events
            .iter()
            .any(|e| matches!(e, Event::Stopped { .. })),
        "{:?}",
        run.events
    );
    // Whatever the outcome, the true trace never came within θ of the can.
    let can = walker.objects["sprite_1"].xy();
    assert!(
        walker.truth.iter().all(|p| (p - can).norm() > 1.0),
        "violated"
    );
    if run.outcome == Outcome::Completed {
        assert_eq!(run.verdict, Ok(()));
    }
}

#[test]
fn a_plan_for_another_scene_is_refused() {
    let kitchen = scene("kitchen_lounge");
    let home = scene("home");
    let plan = plan(&kitchen, "F near[sink]");
    let mut walker = Walker::new(&home);
    let err = execute(&plan, &home, &mut walker, &options(&home)).unwrap_err();
    assert!(err.to_string().contains("kitchen_lounge"), "{err}");
}
