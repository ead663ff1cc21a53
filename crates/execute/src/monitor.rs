//! The runtime monitor: carries out a verified plan on an [`Executor`] while the world
//! differs from the map.
//!
//! After every control tick it reads the task automaton on the observed pose (densely,
//! every `trace_step`, as the verifier reads a plan). Before a tick it checks the
//! segment to the pose the executor announces ([`Executor::next_pose`]): a tick that
//! would enter the automaton's rejecting sink (a persistent constraint such as
//! `G !near[door]`) or leave the free space of the robot's footprint does not happen;
//! the robot stops and replans. It also replans when the way is blocked, when an object
//! is seen away from where the scene has it, when an obstacle the scene lacks comes into
//! view, when a skill keeps failing, or when the plan's steps are done but the task is
//! not. A replan updates the scene with what was observed ([`Scene::with_changes`]) and
//! runs the progressive planner **from the automaton state, pose and held object the
//! robot really has** ([`limp_planner::plan_from`]), within a bound on replans; an
//! infeasible remainder ends the run with the planner's reason.
//!
//! The executed trace (observed poses over time and the skill events) is then judged by
//! the verifier against the plan's formula, in the scene as last observed, with the
//! robot's disc shrunk by the tracking tolerance ([`ExecuteOptions::tracking_tolerance`]:
//! an executor follows a path within a few centimetres, while the navigation grid's free
//! space is exact to the cell). Replans keep a margin from obstacles
//! ([`ExecuteOptions::tracking_margin`]) so that tracking error stays inside it.

use limp_automaton::{StateId, TaskAutomaton};
use limp_crd::{ComparatorConfig, Frame, Grounder, SemanticMap};
use limp_ltl::Atom;
use limp_planner::trace::{Run, samples};
use limp_planner::{
    Environment, Infeasibility, Plan, PlanOutcome, PlannerConfig, Resume, Step, StepSkill,
    Violation, World,
};
use limp_scene_io::{Aabb, Scene, SceneChanges};
use nalgebra::{Point2, Point3};

use crate::executor::{Executor, Fault, Observation, Pose2, Progress, SkillResult};

/// Navigation calls a replan with the tracking margin may make before the monitor tries
/// without the margin.
const MARGIN_SEARCH_CALLS: usize = 24;

/// How the monitor runs a plan.
#[derive(Debug, Clone, PartialEq)]
pub struct ExecuteOptions {
    /// The planner's settings for replanning (θ, samples, seed, trace step).
    pub planner: PlannerConfig,
    /// Where comparators read directions. The viewer frame stays the robot's start pose
    /// of the original request: a referent means what it meant when it was asked for.
    pub frame: Frame,
    /// The comparator thresholds.
    pub comparators: ComparatorConfig,
    /// Graded relations for singular referents (true; false under `--strict`), as the
    /// plan was grounded.
    pub graded: bool,
    /// Replans allowed before the run gives up (5).
    pub max_replans: usize,
    /// Tries of one pick or release before replanning (3).
    pub skill_attempts: usize,
    /// An object seen farther than this from where the scene has it has moved, metres
    /// (0.25).
    pub moved_tolerance: f64,
    /// Control ticks allowed over the whole run (100 000).
    pub max_ticks: usize,
    /// Extra clearance replans keep from obstacles, metres, so that the executor's
    /// tracking error stays in the footprint's free space (0.1; a replan that finds no
    /// way with it tries without).
    pub tracking_margin: f64,
    /// How far the executor may track inside the footprint's free space, metres (0.05,
    /// one cell of the fixture scenes): a tick is refused, and the executed trace
    /// rejected, where the robot's disc shrunk by this much is not free.
    pub tracking_tolerance: f64,
    /// Monitor the run (true): check each tick before it happens and replan. Off, the
    /// plan runs open loop and the first failure ends it; the trace is judged either way.
    pub monitor: bool,
}

impl ExecuteOptions {
    /// The defaults above, with these planner, frame and comparator settings.
    #[must_use]
    pub fn new(planner: PlannerConfig, frame: Frame, comparators: ComparatorConfig) -> Self {
        Self {
            planner,
            frame,
            comparators,
            graded: true,
            max_replans: 5,
            skill_attempts: 3,
            moved_tolerance: 0.25,
            max_ticks: 100_000,
            tracking_margin: 0.1,
            tracking_tolerance: 0.05,
            monitor: true,
        }
    }
}

/// Something that happened during the run, in order, for the person watching.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Event {
    /// A plan step starts.
    Step {
        /// Seconds since the start.
        time: f64,
        /// 1-based step number in the current plan.
        step: usize,
        /// What the step does.
        what: String,
    },
    /// A skill was tried.
    Skill {
        /// Seconds since the start.
        time: f64,
        /// `pick` or `release`.
        skill: String,
        /// The object.
        object: String,
        /// Where it was released.
        #[serde(skip_serializing_if = "Option::is_none")]
        place: Option<String>,
        /// `done`, or why it failed.
        outcome: String,
    },
    /// An observation changed the plan.
    Observed {
        /// Seconds since the start.
        time: f64,
        /// What was seen.
        what: String,
    },
    /// The robot stopped before a tick.
    Stopped {
        /// Seconds since the start.
        time: f64,
        /// Why.
        reason: String,
    },
    /// A new plan for the rest of the task.
    Replanned {
        /// Seconds since the start.
        time: f64,
        /// Why.
        reason: String,
        /// The automaton state it starts from.
        from_state: StateId,
        /// Its steps.
        steps: usize,
        /// Its length, metres.
        length_m: f64,
    },
}

impl Event {
    /// When it happened, seconds since the start.
    #[must_use]
    pub fn time(&self) -> f64 {
        match self {
            Event::Step { time, .. }
            | Event::Skill { time, .. }
            | Event::Observed { time, .. }
            | Event::Stopped { time, .. }
            | Event::Replanned { time, .. } => *time,
        }
    }
}

/// One instant of the executed trace.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct TimedPose {
    /// Seconds since the start.
    pub time: f64,
    /// The observed pose.
    pub pose: Pose2,
}

/// A skill that succeeded, as the executed trace records it.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SkillEvent {
    /// Seconds since the start.
    pub time: f64,
    /// Pick or release.
    pub skill: StepSkill,
    /// The object.
    pub object: String,
    /// Where it was released.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub place: Option<String>,
    /// The step's referent arguments (canonical descriptors).
    pub args: Vec<String>,
    /// Index into the poses: the skill happened after that pose.
    pub after_pose: usize,
}

/// What the robot did: observed poses over time and the skills that succeeded.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize)]
pub struct ExecutedTrace {
    /// Observed poses, one per tick (the start first).
    pub poses: Vec<TimedPose>,
    /// Skill events in order.
    pub skills: Vec<SkillEvent>,
}

impl ExecutedTrace {
    /// The trace as a plan over `formula` (one navigation step between skills, each
    /// skill a step), so that the verifier can judge it.
    #[must_use]
    pub fn to_plan(&self, formula: &str, scene: &str, near_threshold: f64) -> Plan {
        let point = |p: &TimedPose| [p.pose.x, p.pose.y, 0.0];
        let mut steps = Vec::new();
        let mut from = 0;
        let mut navigation = |upto: usize, steps: &mut Vec<Step>| {
            if upto > from {
                let path: Vec<[f64; 3]> = self.poses[from..upto].iter().map(point).collect();
                steps.push(Step {
                    skill: StepSkill::Move,
                    args: Vec::new(),
                    target_id: None,
                    length_m: Some(polyline_length(&path)),
                    path: Some(path),
                    subgoal: None,
                });
                from = upto;
            }
        };
        for skill in &self.skills {
            navigation((skill.after_pose + 1).min(self.poses.len()), &mut steps);
            steps.push(Step {
                skill: skill.skill,
                args: skill.args.clone(),
                target_id: Some(match skill.skill {
                    StepSkill::Release => skill.place.clone().unwrap_or_default(),
                    _ => skill.object.clone(),
                }),
                path: None,
                length_m: None,
                subgoal: None,
            });
        }
        navigation(self.poses.len(), &mut steps);
        Plan {
            instruction: None,
            formula: formula.to_string(),
            scene: scene.to_string(),
            near_threshold,
            referents: Vec::new(),
            automaton: limp_planner::AutomatonReport {
                states: 0,
                path: Vec::new(),
            },
            total_length_m: steps.iter().filter_map(|s| s.length_m).sum(),
            steps,
            verified: false,
            verification_error: None,
            pins: std::collections::BTreeMap::new(),
        }
    }
}

fn polyline_length(path: &[[f64; 3]]) -> f64 {
    path.windows(2)
        .map(|w| ((w[1][0] - w[0][0]).powi(2) + (w[1][1] - w[0][1]).powi(2)).sqrt())
        .sum()
}

/// How a run ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// Every step was carried out and the task automaton accepts.
    Completed,
    /// A replan found no way to finish the task from where the robot is.
    Infeasible(Infeasibility),
    /// The replan budget or the tick budget ran out.
    GaveUp(String),
    /// The robot reported a fault; it was stopped.
    Fault(String),
}

/// The result of carrying out a plan.
#[derive(Debug, Clone)]
pub struct Execution {
    /// How it ended.
    pub outcome: Outcome,
    /// What happened, in order.
    pub events: Vec<Event>,
    /// The executed trace.
    pub trace: ExecutedTrace,
    /// The scene as last observed.
    pub scene: Scene,
    /// How many times the monitor replanned.
    pub replans: usize,
    /// The verifier's verdict on the executed trace, in the scene as last observed.
    pub verdict: Result<(), Violation>,
}

/// Why the monitor could not start.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The plan's formula does not parse or is not a task, or a referent grounds to
    /// nothing in the scene.
    #[error("the plan does not fit the scene")]
    Plan(#[source] limp_planner::Error),
    /// The plan is for another scene.
    #[error("the plan is for the scene \"{plan}\", not \"{scene}\"")]
    OtherScene {
        /// The plan's scene name.
        plan: String,
        /// The scene's name.
        scene: String,
    },
    /// The plan's formula does not parse.
    #[error("the plan's formula does not parse")]
    Formula(#[source] limp_ltl::ParseError),
}

/// Carries out `plan` in `scene` on `executor` (see the module docs).
///
/// # Errors
/// [`Error`] when the plan cannot be run at all; everything that happens once the robot
/// moves is in the [`Execution`].
pub fn execute(
    plan: &Plan,
    scene: &Scene,
    executor: &mut dyn Executor,
    options: &ExecuteOptions,
) -> Result<Execution, Error> {
    if plan.scene != scene.name() {
        return Err(Error::OtherScene {
            plan: plan.scene.clone(),
            scene: scene.name().to_string(),
        });
    }
    let formula = limp_ltl::parse(&plan.formula).map_err(Error::Formula)?;
    let task = TaskAutomaton::new(&formula).map_err(|e| Error::Plan(e.into()))?;
    let mut planner = options.planner.clone();
    planner.near_threshold = plan.near_threshold;
    let mut monitor = Monitor {
        task: &task,
        formula: &formula,
        options,
        planner,
        scene: scene.clone(),
        events: Vec::new(),
        trace: ExecutedTrace::default(),
        run: Run::new(&task),
        ticks: 0,
        replans: 0,
        time: 0.0,
    };
    // Check the plan grounds before the robot moves.
    {
        let map = monitor.scene.semantic_map();
        let grounder = monitor.grounder(&map);
        World::new(&grounder, task.atoms(), plan.near_threshold).map_err(Error::Plan)?;
    }
    let outcome = monitor.run(executor, plan.clone());
    let verdict = monitor.judge(plan);
    Ok(Execution {
        outcome,
        events: monitor.events,
        trace: monitor.trace,
        scene: monitor.scene,
        replans: monitor.replans,
        verdict,
    })
}

/// Why following a plan stopped short.
enum Interrupt {
    /// Replan, with the scene changes seen and the reason.
    Replan(SceneChanges, String),
    /// The run is over.
    End(Outcome),
}

struct Monitor<'a> {
    task: &'a TaskAutomaton<Atom>,
    formula: &'a limp_ltl::Formula<Atom>,
    options: &'a ExecuteOptions,
    planner: PlannerConfig,
    scene: Scene,
    events: Vec<Event>,
    trace: ExecutedTrace,
    run: Run,
    ticks: usize,
    replans: usize,
    time: f64,
}

impl Monitor<'_> {
    fn grounder<'m>(&self, map: &'m SemanticMap) -> Grounder<'m> {
        Grounder::new(map, self.options.frame)
            .with_config(self.options.comparators)
            .with_graded(self.options.graded)
    }

    /// Follows `plan`, replanning as needed, until the task is done or cannot be.
    fn run(&mut self, executor: &mut dyn Executor, mut plan: Plan) -> Outcome {
        let first = match executor.observe() {
            Ok(o) => o,
            Err(Fault(why)) => return Outcome::Fault(why),
        };
        self.time = first.time;
        self.trace.poses.push(TimedPose {
            time: first.time,
            pose: first.pose,
        });
        {
            let map = self.scene.semantic_map();
            let grounder = self.grounder(&map);
            let Ok(world) = World::new(&grounder, self.task.atoms(), self.planner.near_threshold)
            else {
                return Outcome::GaveUp("the plan's referents no longer ground".to_string());
            };
            self.run.at(self.task, &world, first.pose.position());
        }
        loop {
            let interrupt = self.follow(executor, &plan);
            let (changes, reason) = match interrupt {
                Interrupt::End(outcome) => {
                    let _ = executor.stop();
                    return outcome;
                }
                Interrupt::Replan(changes, reason) => (changes, reason),
            };
            if let Err(Fault(why)) = executor.stop() {
                return Outcome::Fault(why);
            }
            if !self.options.monitor {
                return Outcome::GaveUp(format!("{reason} (not monitored: no replanning)"));
            }
            if self.replans >= self.options.max_replans {
                return Outcome::GaveUp(format!(
                    "{reason}; the bound of {} replans is reached",
                    self.options.max_replans
                ));
            }
            self.replans += 1;
            match self.replan(executor, changes, &reason) {
                Ok(next) => plan = next,
                Err(outcome) => return outcome,
            }
        }
    }

    /// Carries out the steps of `plan` until it ends or something calls for a replan.
    fn follow(&mut self, executor: &mut dyn Executor, plan: &Plan) -> Interrupt {
        let map = self.scene.semantic_map();
        let grounder = self.grounder(&map);
        let Ok(world) = World::new(&grounder, self.task.atoms(), self.planner.near_threshold)
        else {
            return Interrupt::End(Outcome::GaveUp(
                "the plan's referents no longer ground in the observed scene".to_string(),
            ));
        };
        for (k, step) in plan.steps.iter().enumerate() {
            self.events.push(Event::Step {
                time: self.time,
                step: k + 1,
                what: describe(step),
            });
            let result = match step.skill {
                StepSkill::Near | StepSkill::Move => self.navigate(executor, &world, step),
                StepSkill::Pick | StepSkill::Release => self.skill(executor, &world, step),
            };
            if let Some(interrupt) = result {
                return interrupt;
            }
            if self.run.violated {
                return Interrupt::End(Outcome::GaveUp(
                    "the observed run violates the task".to_string(),
                ));
            }
        }
        if self.task.is_accepting(self.run.state) {
            Interrupt::End(Outcome::Completed)
        } else {
            Interrupt::Replan(
                SceneChanges::default(),
                "the plan's steps are done but the task is not".to_string(),
            )
        }
    }

    /// Follows a navigation step's path tick by tick.
    fn navigate(
        &mut self,
        executor: &mut dyn Executor,
        world: &World<'_>,
        step: &Step,
    ) -> Option<Interrupt> {
        let here = self.pose().position();
        let mut path = vec![here];
        path.extend(
            step.path
                .iter()
                .flatten()
                .map(|p| Point2::new(p[0], p[1]))
                .filter(|p| (p - here).norm() > 1e-9),
        );
        if path.len() < 2 {
            return None;
        }
        if let Err(Fault(why)) = executor.start_path(&path) {
            return Some(Interrupt::End(Outcome::Fault(why)));
        }
        loop {
            if self.ticks >= self.options.max_ticks {
                return Some(Interrupt::End(Outcome::GaveUp(format!(
                    "the bound of {} control ticks is reached",
                    self.options.max_ticks
                ))));
            }
            let next = match executor.next_pose() {
                Ok(next) => next,
                Err(Fault(why)) => return Some(Interrupt::End(Outcome::Fault(why))),
            };
            if let Some(next) = next
                && let Some(reason) = self.refuse(world, next)
            {
                self.events.push(Event::Stopped {
                    time: self.time,
                    reason: reason.clone(),
                });
                return Some(Interrupt::Replan(SceneChanges::default(), reason));
            }
            let progress = match executor.tick() {
                Ok(p) => p,
                Err(Fault(why)) => return Some(Interrupt::End(Outcome::Fault(why))),
            };
            self.ticks += 1;
            let observation = match executor.observe() {
                Ok(o) => o,
                Err(Fault(why)) => return Some(Interrupt::End(Outcome::Fault(why))),
            };
            self.record(world, &observation);
            if let Some(replan) = self.replan_on_changes(world, &observation) {
                return Some(replan);
            }
            match progress {
                Progress::Moving => {}
                Progress::Arrived => return None,
                Progress::Blocked(reason) => {
                    let changes = SceneChanges {
                        added: observation.obstacles.clone(),
                        ..SceneChanges::default()
                    };
                    let reason = format!("the way is blocked: {reason}");
                    self.events.push(Event::Observed {
                        time: self.time,
                        what: reason.clone(),
                    });
                    return Some(Interrupt::Replan(changes, reason));
                }
            }
        }
    }

    /// Why the tick to `next` must not happen, if it must not: it would enter the
    /// rejecting sink or leave the footprint's free space (read every trace step).
    fn refuse(&self, world: &World<'_>, next: Pose2) -> Option<String> {
        if !self.options.monitor {
            return None;
        }
        let grid = self.scene.nav_grid();
        let radius = self.tracked_radius();
        let mut run = self.run.clone();
        let step = self.planner.trace_step.max(1e-3);
        let here = self.pose().position();
        for p in samples(here, next.position(), step) {
            if !grid.is_free(p, radius) {
                return Some(format!(
                    "the next tick from ({:.2}, {:.2}) would take the robot out of free space at ({:.2}, {:.2})",
                    here.x, here.y, p.x, p.y
                ));
            }
            run.at(self.task, world, p);
            if run.violated {
                return Some(format!(
                    "the next tick would violate the task at ({:.2}, {:.2})",
                    p.x, p.y
                ));
            }
        }
        None
    }

    /// Records an observation: the trace and the automaton's reading along the way.
    fn record(&mut self, world: &World<'_>, observation: &Observation) {
        let from = self.pose().position();
        let step = self.planner.trace_step.max(1e-3);
        for p in samples(from, observation.pose.position(), step) {
            self.run.at(self.task, world, p);
        }
        self.time = observation.time;
        self.trace.poses.push(TimedPose {
            time: observation.time,
            pose: observation.pose,
        });
    }

    /// The scene changes an observation shows, if any matter: an object seen away from
    /// where the scene (and what the robot carried) has it, an obstacle the scene lacks.
    fn changes(&self, world: &World<'_>, observation: &Observation) -> Option<SceneChanges> {
        if !self.options.monitor {
            return None;
        }
        let mut changes = SceneChanges::default();
        for seen in &observation.objects {
            if observation.held.as_deref() == Some(seen.id.as_str()) {
                continue;
            }
            let Some(instance) = world.index_of(&seen.id) else {
                continue;
            };
            let Some(expected) = world.position(instance, &self.run.carry) else {
                continue;
            };
            let planar = Point2::new(seen.center.x, seen.center.y);
            if (planar - expected).norm() > self.options.moved_tolerance {
                changes.moved.push((seen.id.clone(), seen.center));
            }
        }
        for b in &observation.obstacles {
            if !self.scene_has(b) {
                changes.added.push(*b);
            }
        }
        (!changes.moved.is_empty() || !changes.added.is_empty()).then_some(changes)
    }

    /// A replan when `observation` shows scene changes that matter (logged as observed).
    fn replan_on_changes(
        &mut self,
        world: &World<'_>,
        observation: &Observation,
    ) -> Option<Interrupt> {
        let changes = self.changes(world, observation)?;
        let what = describe_changes(&changes);
        self.events.push(Event::Observed {
            time: self.time,
            what: what.clone(),
        });
        Some(Interrupt::Replan(changes, what))
    }

    /// Whether the scene already has the obstacle `b` (an obstacle box equal to it).
    fn scene_has(&self, b: &Aabb) -> bool {
        self.scene
            .obstacles()
            .iter()
            .any(|o| (o.aabb.min - b.min).norm() < 1e-6 && (o.aabb.max - b.max).norm() < 1e-6)
    }

    /// Carries out a pick or release step, trying up to `skill_attempts` times.
    fn skill(
        &mut self,
        executor: &mut dyn Executor,
        world: &World<'_>,
        step: &Step,
    ) -> Option<Interrupt> {
        let Some(target) = step.target_id.clone() else {
            return Some(Interrupt::End(Outcome::GaveUp(
                "a skill step without a target".to_string(),
            )));
        };
        let Some(instance) = world.index_of(&target) else {
            return Some(Interrupt::End(Outcome::GaveUp(format!(
                "the scene has no object `{target}`"
            ))));
        };
        let held = self.run.carry.held.map(|h| world.id(h).to_string());
        let (skill_name, object, place) = match step.skill {
            StepSkill::Pick => ("pick", target.clone(), None),
            _ => match &held {
                Some(h) => ("release", h.clone(), Some(target.clone())),
                None => {
                    return Some(Interrupt::Replan(
                        SceneChanges::default(),
                        "nothing is held to release".to_string(),
                    ));
                }
            },
        };
        let mut last_failure = String::new();
        let mut last_seen = Vec::new();
        for _ in 0..self.options.skill_attempts.max(1) {
            let result = match step.skill {
                StepSkill::Pick => executor.pick(&object),
                _ => executor.release(&object, &target),
            };
            let result = match result {
                Ok(r) => r,
                Err(Fault(why)) => return Some(Interrupt::End(Outcome::Fault(why))),
            };
            let observation = match executor.observe() {
                Ok(o) => o,
                Err(Fault(why)) => return Some(Interrupt::End(Outcome::Fault(why))),
            };
            self.record(world, &observation);
            let outcome = match &result {
                SkillResult::Done => "done".to_string(),
                SkillResult::Failed(why) => format!("failed: {why}"),
            };
            self.events.push(Event::Skill {
                time: self.time,
                skill: skill_name.to_string(),
                object: object.clone(),
                place: place.clone(),
                outcome,
            });
            match result {
                SkillResult::Done => {
                    let pose = observation.pose.position();
                    match step.skill {
                        StepSkill::Pick => self.run.pick(self.task, world, instance, pose),
                        _ => self.run.release(self.task, world, instance, pose),
                    }
                    self.trace.skills.push(SkillEvent {
                        time: self.time,
                        skill: step.skill,
                        object: object.clone(),
                        place: place.clone(),
                        args: step.args.clone(),
                        after_pose: self.trace.poses.len() - 1,
                    });
                    return None;
                }
                SkillResult::Failed(why) => {
                    last_failure = why;
                    last_seen.clone_from(&observation.objects);
                    if let Some(replan) = self.replan_on_changes(world, &observation) {
                        return Some(replan);
                    }
                }
            }
        }
        // The replan uses where the object and the place really are, however little they
        // are off (a small offset can put a target just out of reach).
        let moved = last_seen
            .into_iter()
            .filter(|s| s.id == object || s.id == target)
            .filter(|s| {
                self.scene
                    .objects()
                    .iter()
                    .find(|o| o.id == s.id)
                    .is_some_and(|o| (o.center - s.center).norm() > 1e-3)
            })
            .map(|s| (s.id, s.center))
            .collect();
        Some(Interrupt::Replan(
            SceneChanges {
                moved,
                ..SceneChanges::default()
            },
            format!(
                "{skill_name} of `{object}` failed {} times: {last_failure}",
                self.options.skill_attempts.max(1)
            ),
        ))
    }

    /// Updates the scene and plans the rest of the task from where the robot is.
    fn replan(
        &mut self,
        executor: &mut dyn Executor,
        mut changes: SceneChanges,
        reason: &str,
    ) -> Result<Plan, Outcome> {
        let observation = executor
            .observe()
            .map_err(|Fault(why)| Outcome::Fault(why))?;
        let pose = observation.pose;
        // Objects the robot released rest where it put them: the scene learns them too.
        {
            let map = self.scene.semantic_map();
            let grounder = self.grounder(&map);
            if let Ok(world) = World::new(&grounder, self.task.atoms(), self.planner.near_threshold)
            {
                for &(instance, rest) in &self.run.carry.moved {
                    let id = world.id(instance).to_string();
                    if !changes.moved.iter().any(|(m, _)| *m == id) {
                        let z = self
                            .scene
                            .objects()
                            .iter()
                            .find(|o| o.id == id)
                            .map_or(0.0, |o| o.center.z);
                        let seen = observation.objects.iter().find(|s| s.id == id);
                        let center = seen.map_or(Point3::new(rest.x, rest.y, z), |s| s.center);
                        changes.moved.push((id, center));
                    }
                }
            }
        }
        changes.robot_at = Some((pose.x, pose.y, pose.yaw));
        let held = observation.held.clone();
        let scene = self.scene.with_changes(&changes).map_err(|e| {
            Outcome::GaveUp(format!("{reason}; the observed scene is invalid: {e}"))
        })?;
        self.scene = scene;
        self.run.carry.moved.clear();
        let map = self.scene.semantic_map();
        let grounder = self.grounder(&map);
        let resume = Resume {
            state: self.run.state,
            last: self.run.last.clone(),
            held,
        };
        let radius = self.scene.robot_radius();
        let margin = self.options.tracking_margin.max(0.0);
        let mut planned = None;
        // With the margin the search gets a small budget (few navigation calls, no growth
        // of the sample count): where it finds a way it finds it quickly, and where it
        // does not, the plain search should not wait for it.
        let with_margin = PlannerConfig {
            max_navigation_calls: self.planner.max_navigation_calls.min(MARGIN_SEARCH_CALLS),
            max_samples: self.planner.samples,
            ..self.planner.clone()
        };
        for (r, config) in [(radius + margin, &with_margin), (radius, &self.planner)] {
            let env = Environment::new(self.scene.nav_grid(), self.scene.robot().start, r);
            let attempt = limp_planner::plan_from(
                self.formula,
                None,
                self.scene.name(),
                &env,
                &grounder,
                config,
                &resume,
            );
            // The remainder is checked as the executed trace will be: from the run so far,
            // with the tracked disc.
            let done = match &attempt {
                Ok((PlanOutcome::Planned(p), _)) => self.remainder_holds(p, &grounder),
                _ => false,
            };
            planned = Some(attempt);
            if done || margin == 0.0 {
                break;
            }
        }
        let Some(planned) = planned else {
            return Err(Outcome::GaveUp(format!("{reason}; cannot replan")));
        };
        match planned {
            Err(e) => Err(Outcome::GaveUp(format!("{reason}; cannot replan: {e}"))),
            Ok((PlanOutcome::Infeasible(why), _)) => Err(Outcome::Infeasible(why)),
            Ok((PlanOutcome::Planned(next), _)) => {
                self.events.push(Event::Replanned {
                    time: self.time,
                    reason: reason.to_string(),
                    from_state: self.run.state,
                    steps: next.steps.len(),
                    length_m: next.total_length_m,
                });
                Ok(next)
            }
        }
    }

    /// Whether the remainder `plan` passes the verifier from the run so far, with the
    /// tracked disc.
    fn remainder_holds(&self, plan: &Plan, grounder: &Grounder<'_>) -> bool {
        let Ok(world) = World::new(grounder, self.task.atoms(), self.planner.near_threshold) else {
            return false;
        };
        let env = Environment::new(
            self.scene.nav_grid(),
            self.scene.robot().start,
            self.tracked_radius(),
        );
        limp_planner::verify_from(
            plan,
            self.task,
            &world,
            &env,
            self.planner.trace_step,
            self.run.clone(),
        )
        .is_ok()
    }

    /// The disc an executed trace must keep free: the robot's, shrunk by the tracking
    /// tolerance.
    fn tracked_radius(&self) -> f64 {
        (self.scene.robot_radius() - self.options.tracking_tolerance.max(0.0)).max(0.0)
    }

    fn pose(&self) -> Pose2 {
        self.trace.poses.last().map_or(
            Pose2 {
                x: 0.0,
                y: 0.0,
                yaw: 0.0,
            },
            |p| p.pose,
        )
    }

    /// The verifier's verdict on the executed trace, in the scene as last observed, from
    /// the pose the run started at.
    fn judge(&self, plan: &Plan) -> Result<(), Violation> {
        let executed = self
            .trace
            .to_plan(&plan.formula, self.scene.name(), plan.near_threshold);
        let start = self
            .trace
            .poses
            .first()
            .map_or(self.scene.robot().start, |p| {
                Point3::new(p.pose.x, p.pose.y, self.scene.robot().start.z)
            });
        let map = self.scene.semantic_map();
        let grounder = self.grounder(&map);
        let env = Environment::new(self.scene.nav_grid(), start, self.tracked_radius());
        match limp_planner::verify_plan(&executed, &env, &grounder, self.planner.trace_step) {
            Ok(verdict) => verdict,
            Err(e) => Err(Violation::Malformed {
                step: 0,
                what: e.to_string(),
            }),
        }
    }
}

/// A step in words.
fn describe(step: &Step) -> String {
    let target = step.target_id.as_deref().unwrap_or("-");
    match step.skill {
        StepSkill::Near => format!("go near {target}"),
        StepSkill::Move => "move".to_string(),
        StepSkill::Pick => format!("pick {target}"),
        StepSkill::Release => format!("release at {target}"),
    }
}

/// Scene changes in words.
fn describe_changes(changes: &SceneChanges) -> String {
    let mut parts: Vec<String> = changes
        .moved
        .iter()
        .map(|(id, c)| format!("{id} is at ({:.2}, {:.2}, {:.2})", c.x, c.y, c.z))
        .collect();
    parts.extend(changes.added.iter().map(|b| {
        format!(
            "an obstacle at ({:.2}, {:.2})-({:.2}, {:.2})",
            b.min.x, b.min.y, b.max.x, b.max.y
        )
    }));
    parts.join("; ")
}
