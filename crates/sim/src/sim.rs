//! The simulator: [`Sim`] carries out a plan in a rapier3d world built from a scene,
//! driven tick by tick through [`limp_execute::Executor`]. It fires the perturbation
//! events, keeps the executed [`Trace`], and reports observations (with localisation
//! noise when an event asks for it).

use std::collections::HashMap;

use limp_execute::{Executor, Fault, Observation, Pose2, Progress, Sighting, SkillResult};
use limp_scene_io::{Aabb, Scene};
use nalgebra::{Point2, Point3, Vector2};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::config::SimConfig;
use crate::controller::{BaseState, Decision, Tracker};
use crate::error::Result;
use crate::events::{Action, Event, Events, Trigger};
use crate::trace::{EventRecord, SkillKind, SkillRecord, TRACE_FORMAT, Trace, TracePose};
use crate::world::World;

/// Height above the place's top at which a released object is let go, metres.
const DROP_HEIGHT: f64 = 0.01;

/// A simulated robot in a scene. See the crate docs for an example.
///
/// How the [`Executor`] calls behave here:
/// - `start_path` replaces the path; the base keeps its current velocity (no jump).
/// - `next_pose` is exactly the pose the next `tick` moves to unless an event fires in
///   between (events fire at the end of a tick); at the end of a path, or blocked, it is
///   the current pose.
/// - `tick` advances time and physics by `dt`. It reports `Arrived` once within
///   `arrive_tolerance` of the path's end at a speed the next tick can stop from (the
///   path is then dropped; later ticks without a path also report `Arrived`, time still
///   advancing), and `Blocked` once the base has braked to a stop before geometry on
///   the path (or, when the next pose itself would collide, after an emergency stop).
/// - `stop` zeroes the velocity at once and drops the path.
/// - `pick` and `release` take no simulated time, except the settling steps of a
///   release (`settle_steps · dt`).
pub struct Sim {
    config: SimConfig,
    world: World,
    state: BaseState,
    tracker: Option<Tracker>,
    time: f64,
    ticks: u64,
    events: Vec<(Event, bool)>,
    fail_grasps: HashMap<String, u32>,
    noise: f64,
    rng: ChaCha8Rng,
    held: Option<usize>,
    added: Vec<Aabb>,
    trace: Trace,
    index: HashMap<String, usize>,
}

impl std::fmt::Debug for Sim {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Sim")
            .field("time", &self.time)
            .field("pose", &self.pose())
            .field("held", &self.held())
            .finish_non_exhaustive()
    }
}

impl Sim {
    /// A simulator of `scene` with `config`, perturbed by `events` (validated here
    /// against the scene). The robot starts at the scene's start pose, at rest.
    ///
    /// # Errors
    /// [`crate::Error::Config`] for a bad configuration, [`crate::Error::Invalid`] for an
    /// event that does not fit the scene.
    pub fn new(scene: &Scene, config: SimConfig, events: Events) -> Result<Self> {
        config.validate()?;
        events.validate(scene)?;
        let world = World::new(scene, config.dt, config.collision_margin);
        let robot = scene.robot();
        let state = BaseState {
            pos: Point2::new(robot.start.x, robot.start.y),
            vel: Vector2::zeros(),
            yaw: robot.yaw,
        };
        let index = world
            .objects
            .iter()
            .enumerate()
            .map(|(k, o)| (o.id.clone(), k))
            .collect();
        let trace = Trace {
            format: TRACE_FORMAT.to_string(),
            scene: scene.name().to_string(),
            dt: config.dt,
            seed: config.seed,
            poses: vec![TracePose {
                time: 0.0,
                pose: to_pose(&state),
            }],
            skills: Vec::new(),
            events: Vec::new(),
        };
        let rng = ChaCha8Rng::seed_from_u64(config.seed);
        let mut sim = Self {
            config,
            world,
            state,
            tracker: None,
            time: 0.0,
            ticks: 0,
            events: events.events.into_iter().map(|e| (e, false)).collect(),
            fail_grasps: HashMap::new(),
            noise: 0.0,
            rng,
            held: None,
            added: Vec::new(),
            trace,
            index,
        };
        sim.fire_events();
        Ok(sim)
    }

    /// The configuration.
    #[must_use]
    pub fn config(&self) -> &SimConfig {
        &self.config
    }

    /// Simulated seconds since the start.
    #[must_use]
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The true base pose (never noisy).
    #[must_use]
    pub fn pose(&self) -> Pose2 {
        to_pose(&self.state)
    }

    /// The true base velocity, m/s.
    #[must_use]
    pub fn velocity(&self) -> Vector2<f64> {
        self.state.vel
    }

    /// The id of the held object.
    #[must_use]
    pub fn held(&self) -> Option<&str> {
        self.held
            .and_then(|k| self.world.objects.get(k))
            .map(|o| o.id.as_str())
    }

    /// The executed trace so far.
    #[must_use]
    pub fn trace(&self) -> &Trace {
        &self.trace
    }

    /// The true current box centre of every scene object, in scene order.
    #[must_use]
    pub fn object_positions(&self) -> Vec<(String, Point3<f64>)> {
        (0..self.world.objects.len())
            .filter_map(|k| {
                let c = self.world.object_center(k)?;
                Some((self.world.objects[k].id.clone(), c))
            })
            .collect()
    }

    /// The true current box centre of object `id`.
    #[must_use]
    pub fn object_position(&self, id: &str) -> Option<Point3<f64>> {
        self.index
            .get(id)
            .and_then(|&k| self.world.object_center(k))
    }

    /// The obstacles added by events so far.
    #[must_use]
    pub fn added_obstacles(&self) -> &[Aabb] {
        &self.added
    }

    /// How many occupied voxels of the height band were added as a voxel collider
    /// (those no obstacle box explains: scenes read from point clouds).
    #[must_use]
    pub fn voxel_collider_cells(&self) -> usize {
        self.world.voxel_count
    }

    /// Why the robot's footprint (shrunk by the collision margin) would collide at `p`.
    #[must_use]
    pub fn blocked_at(&self, p: Point2<f64>) -> Option<String> {
        self.world.blocked_at(p)
    }

    fn decide(&self) -> Option<Decision> {
        let tracker = self.tracker.as_ref()?;
        let world = &self.world;
        Some(tracker.decide(&self.state, &self.config, &|p| world.blocked_at(p)))
    }

    /// Advances physics and time by one period with the base at its current state.
    fn advance(&mut self) {
        self.world.move_base(self.state.pos, self.state.yaw);
        if let Some(k) = self.held {
            let c = self.world.carry_center(k, self.state.pos);
            self.world.move_held(k, &c);
        }
        self.world.step();
        self.ticks += 1;
        // Time from the tick count, so that it does not drift.
        self.time = self.ticks as f64 * self.config.dt;
        self.trace.poses.push(TracePose {
            time: self.time,
            pose: to_pose(&self.state),
        });
        self.fire_events();
    }

    fn fire_events(&mut self) {
        let pos = self.state.pos;
        // Queries must see an added box before the next step; moved bodies are seen
        // after the next step (a body-type change must go through a physics step first:
        // rapier's collision-only update trips over it).
        let (mut added, mut moved) = (false, false);
        for i in 0..self.events.len() {
            if self.events[i].1 {
                continue;
            }
            let due = match &self.events[i].0.trigger {
                Trigger::At(t) => self.time + 1e-9 >= *t,
                Trigger::NearObject { distance, object } => self
                    .object_position(object)
                    .is_some_and(|c| (Point2::new(c.x, c.y) - pos).norm() <= *distance),
                Trigger::NearPoint { distance, point } => (point - pos).norm() <= *distance,
            };
            if !due {
                continue;
            }
            self.events[i].1 = true;
            let action = self.events[i].0.action.clone();
            self.trace.events.push(EventRecord {
                time: self.time,
                index: i,
                action: action.name().to_string(),
            });
            match action {
                Action::MoveObject { id, to } => {
                    if let Some(&k) = self.index.get(&id) {
                        if self.held == Some(k) {
                            // Taken out of the gripper.
                            self.held = None;
                        }
                        self.world.place_object(k, &to);
                        moved = true;
                    }
                }
                Action::AddObstacle(b) => {
                    self.world
                        .add_static_box(&b, format!("obstacle added by events[{i}]"));
                    self.added.push(b);
                    added = true;
                }
                Action::FailGrasp { id, times } => {
                    *self.fail_grasps.entry(id).or_insert(0) += times;
                }
                Action::LocalisationNoise { sigma } => self.noise = sigma,
            }
        }
        if added && !moved {
            self.world.refresh();
        }
    }

    fn gaussian(&mut self) -> f64 {
        // Box–Muller.
        let u1: f64 = self.rng.random::<f64>().max(f64::MIN_POSITIVE);
        let u2: f64 = self.rng.random::<f64>();
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }

    fn record_skill(
        &mut self,
        skill: SkillKind,
        object: &str,
        place: Option<&str>,
        r: &SkillResult,
    ) {
        let (done, reason) = match r {
            SkillResult::Done => (true, None),
            SkillResult::Failed(why) => (false, Some(why.clone())),
        };
        self.trace.skills.push(SkillRecord {
            time: self.time,
            skill,
            object: object.to_string(),
            place: place.map(str::to_string),
            done,
            reason,
        });
    }

    fn try_pick(&mut self, object: &str) -> SkillResult {
        let Some(&k) = self.index.get(object) else {
            return SkillResult::Failed(format!("unknown object \"{object}\""));
        };
        if let Some(h) = self.held() {
            return SkillResult::Failed(format!("already holding \"{h}\""));
        }
        let Some(c) = self.world.object_center(k) else {
            return SkillResult::Failed(format!("object \"{object}\" has no body"));
        };
        let d = (Point2::new(c.x, c.y) - self.state.pos).norm();
        if d > self.config.reach {
            return SkillResult::Failed(format!(
                "\"{object}\" is out of reach: {d:.2} m > {:.2} m",
                self.config.reach
            ));
        }
        if let Some(n) = self.fail_grasps.get_mut(object)
            && *n > 0
        {
            *n -= 1;
            return SkillResult::Failed(format!("the grasp of \"{object}\" slipped"));
        }
        self.world.hold_object(k);
        let carry = self.world.carry_center(k, self.state.pos);
        self.world.set_held_position(k, &carry);
        self.held = Some(k);
        SkillResult::Done
    }

    fn try_release(&mut self, object: &str, place: &str) -> SkillResult {
        let Some(&k) = self.index.get(object) else {
            return SkillResult::Failed(format!("unknown object \"{object}\""));
        };
        if self.held != Some(k) {
            return SkillResult::Failed(format!("not holding \"{object}\""));
        }
        let Some(&pk) = self.index.get(place) else {
            return SkillResult::Failed(format!("unknown place \"{place}\""));
        };
        if pk == k {
            return SkillResult::Failed("cannot release an object onto itself".to_string());
        }
        let Some(pb) = self.world.object_box(pk) else {
            return SkillResult::Failed(format!("place \"{place}\" has no body"));
        };
        let size = self.world.objects[k].size;
        let base = self.state.pos;
        let reach = self.config.reach;
        // Nearest point of the place's footprint: the reach test.
        let near = Point2::new(
            base.x.clamp(pb.min.x, pb.max.x),
            base.y.clamp(pb.min.y, pb.max.y),
        );
        let d = (near - base).norm();
        if d > reach {
            return SkillResult::Failed(format!(
                "\"{place}\" is out of reach: {d:.2} m > {reach:.2} m"
            ));
        }
        let centre = Point2::new(pb.center().x, pb.center().y);
        let spot = if (centre - base).norm() <= reach {
            centre
        } else {
            // The nearest point of the top face, inset by the object's half size where
            // the face is large enough.
            let inset = |lo: f64, hi: f64, h: f64| {
                if hi - lo > 2.0 * h {
                    (lo + h, hi - h)
                } else {
                    let m = (lo + hi) / 2.0;
                    (m, m)
                }
            };
            let (x0, x1) = inset(pb.min.x, pb.max.x, size.x / 2.0);
            let (y0, y1) = inset(pb.min.y, pb.max.y, size.y / 2.0);
            Point2::new(base.x.clamp(x0, x1), base.y.clamp(y0, y1))
        };
        let target = Point3::new(spot.x, spot.y, pb.max.z + size.z / 2.0 + DROP_HEIGHT);
        self.held = None;
        self.world.place_object(k, &target);
        for _ in 0..self.config.settle_steps {
            self.advance();
        }
        SkillResult::Done
    }
}

fn to_pose(s: &BaseState) -> Pose2 {
    Pose2 {
        x: s.pos.x,
        y: s.pos.y,
        yaw: s.yaw,
    }
}

fn planar_box_distance(b: &Aabb, p: Point2<f64>) -> f64 {
    let dx = (b.min.x - p.x).max(0.0).max(p.x - b.max.x);
    let dy = (b.min.y - p.y).max(0.0).max(p.y - b.max.y);
    dx.hypot(dy)
}

impl Executor for Sim {
    fn observe(&mut self) -> std::result::Result<Observation, Fault> {
        let mut pose = self.pose();
        if self.noise > 0.0 {
            pose.x += self.noise * self.gaussian();
            pose.y += self.noise * self.gaussian();
        }
        let here = self.state.pos;
        let range = self.config.sensing_range;
        let objects = (0..self.world.objects.len())
            .filter_map(|k| {
                let c = self.world.object_center(k)?;
                ((Point2::new(c.x, c.y) - here).norm() <= range).then(|| Sighting {
                    id: self.world.objects[k].id.clone(),
                    center: c,
                })
            })
            .collect();
        let obstacles = self
            .added
            .iter()
            .filter(|b| planar_box_distance(b, here) <= range)
            .copied()
            .collect();
        Ok(Observation {
            time: self.time,
            pose,
            held: self.held().map(str::to_string),
            objects,
            obstacles,
        })
    }

    fn start_path(&mut self, path: &[Point2<f64>]) -> std::result::Result<(), Fault> {
        if let Some(i) = path
            .iter()
            .position(|p| !p.x.is_finite() || !p.y.is_finite())
        {
            return Err(Fault(format!("path point {i} is not finite")));
        }
        self.tracker = Some(Tracker::new(self.state.pos, path));
        Ok(())
    }

    fn next_pose(&mut self) -> std::result::Result<Option<Pose2>, Fault> {
        Ok(match self.decide() {
            None => None,
            Some(Decision::Move { next, .. }) => Some(to_pose(&next)),
            Some(Decision::Arrive | Decision::Block { .. }) => Some(self.pose()),
        })
    }

    fn tick(&mut self) -> std::result::Result<Progress, Fault> {
        let progress = match self.decide() {
            None => Progress::Arrived,
            Some(Decision::Move { next, progress }) => {
                self.state = next;
                if let Some(t) = self.tracker.as_mut() {
                    t.set_progress(progress);
                }
                Progress::Moving
            }
            Some(Decision::Arrive) => {
                self.state.vel = Vector2::zeros();
                self.tracker = None;
                Progress::Arrived
            }
            Some(Decision::Block { reason }) => {
                self.state.vel = Vector2::zeros();
                Progress::Blocked(reason)
            }
        };
        self.advance();
        Ok(progress)
    }

    fn stop(&mut self) -> std::result::Result<(), Fault> {
        self.state.vel = Vector2::zeros();
        self.tracker = None;
        Ok(())
    }

    fn pick(&mut self, object: &str) -> std::result::Result<SkillResult, Fault> {
        let r = self.try_pick(object);
        self.record_skill(SkillKind::Pick, object, None, &r);
        Ok(r)
    }

    fn release(&mut self, object: &str, place: &str) -> std::result::Result<SkillResult, Fault> {
        let r = self.try_release(object, place);
        self.record_skill(SkillKind::Release, object, Some(place), &r);
        Ok(r)
    }
}
