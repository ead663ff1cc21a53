//! The progressive motion planner (seed Alg. 1): follow the task automaton from its
//! initial state to an accepting one, one transition (subgoal) at a time.
//!
//! At automaton state `S` the planner tries the successors `S'` closest to acceptance
//! first (fewest remaining subgoals, breadth-first over the automaton). A transition is
//! taken either by **navigation** — a TPSM (seed Alg. 2) marks where the automaton would
//! move to `S'` (goal), stay in `S` (free) or go elsewhere (forbidden), and FMT* plans a
//! collision-free path from the current pose to the goal region — or by a **skill**:
//! `pick`/`release` at the current pose, after navigating (within `S`) near the object or
//! receptacle when needed. Every path is re-read exactly through [`crate::trace::Run`], the
//! same semantics the verifier uses, and cut at the first point where the task
//! progresses. When a subgoal fails, the planner backtracks: other goal regions of the
//! same subgoal (e.g. another instance of the referent), then other automaton
//! successors, depth first, within a bound on navigation calls.

use limp_automaton::{Letter, StateId, TaskAutomaton};
use limp_crd::Grounder;
use limp_fmt_star::{EuclideanSpace, FmtStar, FmtStarConfig, Termination, path_length, shortcut};
use limp_ltl::{Atom, BinaryOp, Formula};
use limp_tpsm::{CellValue, LetterGrid, NavGrid, NearDisc, Tpsm};
use nalgebra::{Point2, Point3};

use crate::error::{Error, Result};
use crate::navigation::{CellGoal, TpsmChecker, dilate, free_sampling_cells, reaches_any};
use crate::plan::{
    Ambiguity, AutomatonReport, Plan, ReferentReport, ResolvedInstance, Step, StepSkill,
};
use crate::trace::Run;
use crate::verify::verify_from;
use crate::world::{GroundedAtom, World};

/// Where the robot plans: the navigation grid, its start and its footprint.
#[derive(Debug, Clone, Copy)]
pub struct Environment<'a> {
    /// The 2-D navigation grid of the robot's height band (with clearance).
    pub grid: &'a NavGrid,
    /// The robot's start position in the plane, map frame.
    pub start: Point2<f64>,
    /// The height at which path points are reported (the start's z).
    pub z: f64,
    /// The robot's disc footprint radius, metres.
    pub radius: f64,
}

impl<'a> Environment<'a> {
    /// A robot with a disc footprint of `radius` standing at `start` (map frame; `z` is
    /// the floor it stands on) on `grid`.
    #[must_use]
    pub fn new(grid: &'a NavGrid, start: Point3<f64>, radius: f64) -> Self {
        Self {
            grid,
            start: Point2::new(start.x, start.y),
            z: start.z,
            radius,
        }
    }
}

/// The most FMT* samples one navigation subgoal may be given (`max_samples`): about
/// 130 MB of neighbour lists, far above what a building-sized floor needs, and far below
/// an allocation that aborts the process.
pub const MAX_SAMPLES: usize = 800_000;

/// Planner settings (documented defaults).
#[derive(Debug, Clone, PartialEq)]
pub struct PlannerConfig {
    /// θ: `near[r]` holds within this planar distance of an instance of `r` (1.0 m).
    pub near_threshold: f64,
    /// FMT* samples per navigation subgoal; doubled on failure up to `max_samples` (2000).
    pub samples: usize,
    /// The most FMT* samples one navigation subgoal may use (16000).
    pub max_samples: usize,
    /// Seed of FMT*'s sampler: equal seeds give equal plans (0).
    pub seed: u64,
    /// Bound on navigation (TPSM + FMT*) calls over the whole search, backtracking
    /// included (200).
    pub max_navigation_calls: usize,
    /// Goal regions tried per subgoal before backtracking further (3).
    pub alternatives: usize,
    /// Spacing of the dense re-reading of paths and of motion checks, metres (0.025).
    pub trace_step: f64,
}

impl Default for PlannerConfig {
    fn default() -> Self {
        Self {
            near_threshold: 1.0,
            samples: 2000,
            max_samples: 16000,
            seed: 0,
            max_navigation_calls: 200,
            alternatives: 3,
            trace_step: 0.025,
        }
    }
}

impl PlannerConfig {
    fn validate(&self) -> Result<()> {
        let bad = |field, reason: &str| {
            Err(Error::Config {
                field,
                reason: reason.to_string(),
            })
        };
        if !(self.near_threshold.is_finite() && self.near_threshold > 0.0) {
            return Err(Error::InvalidThreshold {
                value: self.near_threshold,
            });
        }
        if self.samples == 0 || self.max_samples < self.samples {
            return bad("samples", "need 0 < samples <= max_samples");
        }
        if self.max_samples > MAX_SAMPLES {
            return bad(
                "max_samples",
                &format!(
                    "at most {MAX_SAMPLES} FMT* samples per subgoal, got {}",
                    self.max_samples
                ),
            );
        }
        if !(self.trace_step.is_finite() && self.trace_step > 0.0) {
            return bad("trace_step", "must be a positive number of metres");
        }
        Ok(())
    }
}

/// Why no plan exists.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Infeasibility {
    /// The subgoal that failed deepest in the search, in English.
    pub subgoal: String,
    /// Why it failed.
    pub reason: String,
}

impl std::fmt::Display for Infeasibility {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "no plan: subgoal \"{}\" failed: {}",
            self.subgoal, self.reason
        )
    }
}

/// What [`plan`] answers.
#[derive(Debug, Clone, PartialEq)]
#[allow(clippy::large_enum_variant, reason = "returned once per request")]
pub enum PlanOutcome {
    /// A plan, already verified (`plan.verified`).
    Planned(Plan),
    /// No plan exists within the search bounds.
    Infeasible(Infeasibility),
}

/// The TPSM a navigation step of the plan was planned on (seed Alg. 2): what each cell
/// of the navigation grid does to the automaton on the transition `from -> to`, and the
/// goal region FMT* was asked to reach.
#[derive(Debug, Clone, PartialEq)]
pub struct StepMap {
    /// Index of the navigation step in `plan.steps`.
    pub step: usize,
    /// The automaton state the step starts in.
    pub from: StateId,
    /// The automaton state the step is to reach.
    pub to: StateId,
    /// The cell values on the environment's navigation grid.
    pub tpsm: Tpsm,
    /// The goal region: `Progress` cells free for the footprint (and not excluded by
    /// backtracking), `[x, y]` cell indices.
    pub goal_cells: Vec<[usize; 2]>,
}

/// Plans `formula` in `env` with referents resolved by `grounder`.
///
/// # Errors
/// The formula is not a task, a referent matches nothing, or the configuration is bad.
pub fn plan(
    formula: &Formula<Atom>,
    instruction: Option<&str>,
    scene_name: &str,
    env: &Environment<'_>,
    grounder: &Grounder<'_>,
    config: &PlannerConfig,
) -> Result<PlanOutcome> {
    plan_with_maps(formula, instruction, scene_name, env, grounder, config).map(|(o, _)| o)
}

/// [`plan`], also returning the TPSM of every navigation step of the plan (empty when
/// no plan exists), for viewers such as `limp plan --mcap-out`.
///
/// # Errors
/// As [`plan`].
pub fn plan_with_maps(
    formula: &Formula<Atom>,
    instruction: Option<&str>,
    scene_name: &str,
    env: &Environment<'_>,
    grounder: &Grounder<'_>,
    config: &PlannerConfig,
) -> Result<(PlanOutcome, Vec<StepMap>)> {
    plan_resumed(
        formula,
        instruction,
        scene_name,
        env,
        grounder,
        config,
        None,
    )
}

/// Where a replanned remainder starts: the automaton state the robot is really in, the
/// last letter it read there, and the object it holds (the robot stands at the
/// environment's start).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Resume {
    /// The automaton state.
    pub state: StateId,
    /// The last letter read (`None` before the first).
    pub last: Option<Letter>,
    /// The scene id of the held object, if any.
    pub held: Option<String>,
}

/// [`plan_with_maps`] for the rest of a task already under way: the search starts in
/// `resume`'s automaton state, holding its object, at `env.start`; the plan's steps are
/// the remainder only, verified from that state.
///
/// # Errors
/// As [`plan`]; also [`Error::Config`] when `resume` names a state the automaton does
/// not have or an object the scene does not have.
pub fn plan_from(
    formula: &Formula<Atom>,
    instruction: Option<&str>,
    scene_name: &str,
    env: &Environment<'_>,
    grounder: &Grounder<'_>,
    config: &PlannerConfig,
    resume: &Resume,
) -> Result<(PlanOutcome, Vec<StepMap>)> {
    plan_resumed(
        formula,
        instruction,
        scene_name,
        env,
        grounder,
        config,
        Some(resume),
    )
}

fn plan_resumed(
    formula: &Formula<Atom>,
    instruction: Option<&str>,
    scene_name: &str,
    env: &Environment<'_>,
    grounder: &Grounder<'_>,
    config: &PlannerConfig,
    resume: Option<&Resume>,
) -> Result<(PlanOutcome, Vec<StepMap>)> {
    config.validate()?;
    let task = TaskAutomaton::new(formula)?;
    if resume.is_none() && accepts_nothing(&task) {
        let why = Infeasibility {
            subgoal: "the task".to_string(),
            reason: contradiction(formula),
        };
        return Ok((PlanOutcome::Infeasible(why), Vec::new()));
    }
    let world = World::new(grounder, task.atoms(), config.near_threshold)?;
    let initial = match resume {
        None => Run::new(&task),
        Some(r) => resumed_run(&task, &world, r)?,
    };
    let mut search = Search {
        task: &task,
        world: &world,
        env,
        config,
        distance: task.distances_to_acceptance(),
        navigation_calls: 0,
        failure: None,
        maps: Vec::new(),
    };
    let mut run = initial.clone();
    // A resumed run starts where the robot stands: it need not have the full clearance
    // (it may have stopped beside an obstacle that just appeared), but it must not stand
    // in one.
    let start_ok = match resume {
        None => env.grid.is_free(env.start, env.radius),
        Some(_) => env
            .grid
            .cell_of(env.start)
            .is_some_and(|c| !env.grid.is_occupied(c)),
    };
    if !start_ok {
        let why = Infeasibility {
            subgoal: "start".to_string(),
            reason: format!(
                "the start pose ({:.2}, {:.2}) is not collision-free for a robot of radius {:.2} m",
                env.start.x, env.start.y, env.radius
            ),
        };
        return Ok((PlanOutcome::Infeasible(why), Vec::new()));
    }
    run.at(&task, &world, env.start);
    if run.violated {
        let why = Infeasibility {
            subgoal: "start".to_string(),
            reason: "the start pose already violates the task".to_string(),
        };
        return Ok((PlanOutcome::Infeasible(why), Vec::new()));
    }
    let mut steps = Vec::new();
    let found = search.search(&run, env.start, &mut steps, 0);
    let Some(final_run) = found else {
        let failure = search.failure.map(|f| f.1).unwrap_or(Infeasibility {
            subgoal: "the task".to_string(),
            reason: "the task automaton has no accepting path".to_string(),
        });
        return Ok((PlanOutcome::Infeasible(failure), Vec::new()));
    };
    let mut plan = Plan {
        instruction: instruction.map(str::to_string),
        formula: formula.to_string(),
        scene: scene_name.to_string(),
        near_threshold: config.near_threshold,
        referents: referent_reports(&world, &steps),
        automaton: AutomatonReport {
            states: task.state_count(),
            path: final_run.states.clone(),
        },
        total_length_m: steps.iter().filter_map(|s: &Step| s.length_m).sum(),
        steps,
        verified: false,
        verification_error: None,
        pins: std::collections::BTreeMap::new(),
    };
    let verdict = verify_from(&plan, &task, &world, env, config.trace_step, initial);
    plan.verified = verdict.is_ok();
    plan.verification_error = verdict.err().map(|e| e.to_string());
    Ok((PlanOutcome::Planned(plan), search.maps))
}

/// Whether no trace at all satisfies the task: no accepting state is reachable from the
/// initial one, whatever the scene.
fn accepts_nothing(task: &TaskAutomaton<Atom>) -> bool {
    task.distances_to_acceptance()
        .get(task.initial())
        .is_none_or(|&d| d == usize::MAX)
}

/// Why a task that accepts nothing is contradictory: the formula, and the smallest set of
/// its top-level conjuncts found to conflict (a pair when one does).
fn contradiction(formula: &Formula<Atom>) -> String {
    fn conjuncts<'f>(f: &'f Formula<Atom>, out: &mut Vec<&'f Formula<Atom>>) {
        match f {
            Formula::Binary(BinaryOp::And, l, r) => {
                conjuncts(l, out);
                conjuncts(r, out);
            }
            other => out.push(other),
        }
    }
    let mut parts = Vec::new();
    conjuncts(formula, &mut parts);
    let conflicting = |fs: &[&Formula<Atom>]| {
        let joined = Formula::and_all(fs.iter().map(|f| (*f).clone()));
        TaskAutomaton::new(&joined).is_ok_and(|t| accepts_nothing(&t))
    };
    let single = parts.iter().find(|p| conflicting(&[**p])).map(|p| vec![*p]);
    let pair = || {
        parts.iter().enumerate().find_map(|(i, a)| {
            parts[i + 1..]
                .iter()
                .find(|b| conflicting(&[*a, **b]))
                .map(|b| vec![*a, *b])
        })
    };
    let shown = |fs: Vec<&Formula<Atom>>| {
        fs.iter()
            .map(|f| format!("`{f}`"))
            .collect::<Vec<_>>()
            .join(" and ")
    };
    let why = match single.or_else(pair) {
        Some(fs) if fs.len() == 1 => format!("{} can never hold", shown(fs)),
        Some(fs) => format!("{} cannot both hold", shown(fs)),
        None => "its parts cannot all hold together".to_string(),
    };
    format!("the task is contradictory: no robot behaviour satisfies `{formula}`; {why}")
}

/// The referents of `world` as reported in a plan of `steps`, with the ambiguity of
/// every singular referent the steps act on that matched several instances.
pub(crate) fn referent_reports(world: &World<'_>, steps: &[Step]) -> Vec<ReferentReport> {
    world
        .referents()
        .iter()
        .map(|g| {
            let resolved: Vec<ResolvedInstance> = g
                .resolution
                .instances(world.map())
                .map(|i| ResolvedInstance {
                    id: i.id.clone(),
                    label: i.label.clone(),
                    position: [i.center.x, i.center.y, i.center.z],
                })
                .collect();
            let singular = !limp_crd::label::is_plural(&g.resolution.explanation.root().name);
            let ambiguity = (singular && resolved.len() > 1)
                .then(|| ambiguity(&g.crd, resolved.len(), steps))
                .flatten();
            ReferentReport {
                crd: g.crd.clone(),
                resolved,
                ambiguity,
                nearest_matches: nearest_matches(&g.resolution.explanation),
            }
        })
        .collect()
}

/// Every nearest match in an explanation, as `id: witness` (`descriptor: id: witness`
/// below the root).
fn nearest_matches(explanation: &limp_crd::Explanation) -> Vec<String> {
    let root = explanation.root();
    let mut out = Vec::new();
    for node in &explanation.nodes {
        for c in &node.candidates {
            let limp_crd::Verdict::Nearest { witnesses } = &c.verdict else {
                continue;
            };
            let shown: Vec<String> = witnesses
                .iter()
                .map(|w| limp_crd::NearestEvaluation(w).to_string())
                .collect();
            let prefix = if std::ptr::eq(node, root) {
                String::new()
            } else {
                format!("{}: ", node.descriptor)
            };
            out.push(format!("{prefix}{}: {}", c.id, shown.join("; ")));
        }
    }
    out
}

/// The instances the steps targeted for `crd` (the goal of a navigation or pick, the
/// receptacle of a release), or `None` when no step acts on it (an avoided referent
/// means every instance).
fn ambiguity(crd: &str, candidates: usize, steps: &[Step]) -> Option<Ambiguity> {
    let mut chosen: Vec<String> = Vec::new();
    for step in steps {
        let target_arg = match step.skill {
            StepSkill::Near | StepSkill::Pick => step.args.first(),
            StepSkill::Release => step.args.get(1),
            StepSkill::Move => None,
        };
        if target_arg.is_some_and(|a| a == crd)
            && let Some(id) = &step.target_id
            && !chosen.contains(id)
        {
            chosen.push(id.clone());
        }
    }
    (!chosen.is_empty()).then(|| Ambiguity {
        chosen,
        why: format!(
            "the referent names one object and {candidates} match it; the planner's goal \
             region covered all of them and the plan went to the one it reached at the \
             lowest path cost"
        ),
    })
}

/// The run a [`Resume`] describes, checked against the automaton and the world.
fn resumed_run(task: &TaskAutomaton<Atom>, world: &World<'_>, resume: &Resume) -> Result<Run> {
    if resume.state >= task.state_count() {
        return Err(Error::Config {
            field: "resume.state",
            reason: format!(
                "the automaton has {} states, there is no state {}",
                task.state_count(),
                resume.state
            ),
        });
    }
    let held = match &resume.held {
        None => None,
        Some(id) => Some(world.index_of(id).ok_or_else(|| Error::Config {
            field: "resume.held",
            reason: format!("the scene has no object `{id}`"),
        })?),
    };
    let mut run = Run::new(task);
    run.state = resume.state;
    run.states = vec![resume.state];
    run.last.clone_from(&resume.last);
    run.violated = task.is_violated(resume.state);
    run.carry.held = held;
    Ok(run)
}

/// How a transition is attempted.
#[derive(Debug, Clone, Copy)]
enum Move {
    /// Navigate until the automaton moves to the target state.
    Navigate,
    /// Pick `instance` (navigating near it first if needed).
    Pick { instance: usize },
    /// Release the held object at `place` (navigating near it first if needed).
    Release { place: usize },
}

impl Move {
    /// The instance the skill acts on (`None` for navigation).
    fn target(self) -> Option<usize> {
        match self {
            Self::Navigate => None,
            Self::Pick { instance } => Some(instance),
            Self::Release { place } => Some(place),
        }
    }
}

/// A failed navigation attempt.
enum NavFailure {
    /// The TPSM has no goal cell.
    NoGoal,
    /// FMT* found no path to the goal region.
    NoPath,
    /// The search budget is spent.
    Budget,
}

/// A failed attempt: what failed and why, in words.
struct Failed {
    kind: NavFailure,
    reason: String,
}

impl Failed {
    fn new(kind: NavFailure, reason: impl Into<String>) -> Self {
        Self {
            kind,
            reason: reason.into(),
        }
    }
}

/// The TPSM a navigation was planned on and its goal region.
struct NavMap {
    tpsm: Tpsm,
    goal_cells: Vec<[usize; 2]>,
}

/// A successful attempt.
struct Attempted {
    /// Its steps.
    steps: Vec<Step>,
    /// The map of its navigation step (the first step, when there is one).
    map: Option<NavMap>,
    /// The run after the steps.
    run: Run,
    /// The end pose.
    end: Point2<f64>,
}

/// A walked path.
struct Walked {
    /// The path, start first.
    path: Vec<Point2<f64>>,
    /// The run along it.
    run: Run,
    /// The map it was planned on.
    map: NavMap,
}

struct Search<'a, 'm> {
    task: &'a TaskAutomaton<Atom>,
    world: &'a World<'m>,
    env: &'a Environment<'a>,
    config: &'a PlannerConfig,
    distance: Vec<usize>,
    navigation_calls: usize,
    /// The deepest failure so far: (depth, why).
    failure: Option<(usize, Infeasibility)>,
    /// The TPSMs of the navigation steps on the current search branch.
    maps: Vec<StepMap>,
}

impl Search<'_, '_> {
    /// Depth-first search from `run` at `pose`; on success `steps` holds the plan's steps
    /// and the final run is returned.
    fn search(
        &mut self,
        run: &Run,
        pose: Point2<f64>,
        steps: &mut Vec<Step>,
        depth: usize,
    ) -> Option<Run> {
        if self.task.is_accepting(run.state) {
            return Some(run.clone());
        }
        if depth > 4 * self.task.state_count() + 8 {
            return None;
        }
        let from = run.state;
        let mut targets: Vec<StateId> = self
            .task
            .transitions(from)
            .iter()
            .map(|t| t.target)
            .filter(|&t| t != from && !self.task.is_violated(t) && self.distance[t] != usize::MAX)
            .collect();
        targets.sort_by_key(|&t| (self.distance[t], t));
        targets.dedup();
        for to in targets {
            for mv in self.moves(run, pose, from, to) {
                let mut excluded: Vec<Point2<f64>> = Vec::new();
                for _ in 0..self.config.alternatives.max(1) {
                    match self.attempt(run, pose, from, to, mv, &excluded) {
                        Ok(Attempted {
                            steps: step_list,
                            map,
                            run: next_run,
                            end,
                        }) => {
                            let mark = steps.len();
                            let map_mark = self.maps.len();
                            if let Some(NavMap { tpsm, goal_cells }) = map {
                                self.maps.push(StepMap {
                                    step: mark,
                                    from,
                                    to,
                                    tpsm,
                                    goal_cells,
                                });
                            }
                            steps.extend(step_list);
                            if let Some(done) = self.search(&next_run, end, steps, depth + 1) {
                                return Some(done);
                            }
                            steps.truncate(mark);
                            self.maps.truncate(map_mark);
                            excluded.push(end);
                        }
                        Err(Failed { kind, reason }) => {
                            self.record_failure(depth, from, to, reason);
                            if matches!(kind, NavFailure::Budget) {
                                return None;
                            }
                            break;
                        }
                    }
                }
            }
        }
        None
    }

    fn record_failure(&mut self, depth: usize, from: StateId, to: StateId, reason: String) {
        if self.failure.as_ref().is_some_and(|(d, _)| *d > depth) {
            return;
        }
        let subgoal = self.task.subgoal(from, to).english;
        self.failure = Some((depth, Infeasibility { subgoal, reason }));
    }

    /// The ways to attempt `from -> to`: navigation when the guard needs no skill event,
    /// and every pick/release whose event atoms appear positively in the guard.
    fn moves(&self, run: &Run, pose: Point2<f64>, from: StateId, to: StateId) -> Vec<Move> {
        let guard = self.task.guard(from, to);
        let positive = |atoms: &[usize]| {
            guard
                .cubes()
                .iter()
                .any(|c| atoms.iter().any(|a| c.positive.contains(a)))
        };
        let is_event =
            |k: usize| !matches!(self.world.atoms().get(k), Some(GroundedAtom::Near { .. }));
        let mut moves = Vec::new();
        if guard
            .cubes()
            .iter()
            .any(|c| c.positive.iter().all(|&k| !is_event(k)))
        {
            moves.push(Move::Navigate);
        }
        let mut skills: Vec<(f64, Move)> = Vec::new();
        match run.carry.held {
            None => {
                let mut seen = Vec::new();
                for atom in self.world.atoms() {
                    if let GroundedAtom::Pick { instances } = atom {
                        for &i in instances {
                            if !seen.contains(&i) && positive(&self.world.pick_event(i)) {
                                seen.push(i);
                                skills.push((
                                    self.distance_to(pose, i, run),
                                    Move::Pick { instance: i },
                                ));
                            }
                        }
                    }
                }
            }
            Some(held) => {
                let mut seen = Vec::new();
                for (k, atom) in self.world.atoms().iter().enumerate() {
                    if let GroundedAtom::Release { objects, places } = atom {
                        if !objects.contains(&held) || !positive(&[k]) {
                            continue;
                        }
                        for &j in places {
                            if j != held && !seen.contains(&j) {
                                seen.push(j);
                                skills.push((
                                    self.distance_to(pose, j, run),
                                    Move::Release { place: j },
                                ));
                            }
                        }
                    }
                }
            }
        }
        skills.sort_by(|a, b| a.0.total_cmp(&b.0));
        moves.extend(skills.into_iter().map(|(_, m)| m));
        moves
    }

    fn distance_to(&self, pose: Point2<f64>, instance: usize, run: &Run) -> f64 {
        self.world
            .position(instance, &run.carry)
            .map_or(f64::INFINITY, |p| (p - pose).norm())
    }

    /// The atoms of the skill event of `mv` at `pose` (empty for navigation).
    fn event_atoms(&self, mv: Move, run: &Run, pose: Point2<f64>) -> Vec<usize> {
        match (mv, run.carry.held) {
            (Move::Pick { instance }, _) => self.world.pick_event(instance),
            (Move::Release { .. }, Some(held)) => self.world.release_event(held, pose, &run.carry),
            _ => Vec::new(),
        }
    }

    /// One attempt at `from -> to` by `mv`, avoiding goal regions near `excluded`.
    /// Returns the steps, the run after them and the end pose.
    fn attempt(
        &mut self,
        run: &Run,
        pose: Point2<f64>,
        from: StateId,
        to: StateId,
        mv: Move,
        excluded: &[Point2<f64>],
    ) -> std::result::Result<Attempted, Failed> {
        let subgoal = self.task.subgoal(from, to).english;
        let target = mv.target();
        let mut steps = Vec::new();
        let mut run = run.clone();
        let mut end = pose;
        let mut step_map = None;
        // A skill whose preconditions already hold here needs no navigation.
        let skill_here = target
            .is_some_and(|t| excluded.is_empty() && self.skill_works_at(&run, pose, mv, t, to));
        if !skill_here {
            let Walked {
                path,
                run: next,
                map,
            } = self.navigate(&run, pose, from, to, mv, excluded)?;
            end = *path.last().unwrap_or(&pose);
            steps.push(self.navigation_step(&path, &next, from, to, target, &subgoal));
            step_map = Some(map);
            run = next;
        }
        if let Some(t) = target {
            let before = run.clone();
            match mv {
                Move::Pick { instance } => {
                    run.pick(self.task, self.world, instance, end);
                    steps.push(self.skill_step(StepSkill::Pick, instance, &before, &subgoal));
                }
                Move::Release { place } => {
                    run.release(self.task, self.world, place, end);
                    steps.push(self.skill_step(StepSkill::Release, place, &before, &subgoal));
                }
                Move::Navigate => {}
            }
            if run.violated {
                return Err(Failed::new(
                    NavFailure::NoGoal,
                    format!("doing the skill on {} violates the task", self.world.id(t)),
                ));
            }
        }
        if run.violated {
            return Err(Failed::new(
                NavFailure::NoGoal,
                "the task is violated on the way",
            ));
        }
        Ok(Attempted {
            steps,
            map: step_map,
            run,
            end,
        })
    }

    /// Whether doing the skill of `mv` on `target` at `pose` takes the automaton to `to`.
    fn skill_works_at(
        &self,
        run: &Run,
        pose: Point2<f64>,
        mv: Move,
        target: usize,
        to: StateId,
    ) -> bool {
        if !self.world.is_near(pose, target, &run.carry) {
            return false;
        }
        let mut letter = self.world.near_atoms(pose, &run.carry);
        letter.extend(self.event_atoms(mv, run, pose));
        self.task.step(run.state, &Letter::from_true_atoms(letter)) == to
    }

    /// Plans a path from `pose` in state `from` to a pose where the automaton moves to
    /// `to` (navigation) or where the skill of `mv` does (skill moves), staying in `from`
    /// on the way. Returns the path and the run along it.
    fn navigate(
        &mut self,
        run: &Run,
        pose: Point2<f64>,
        from: StateId,
        to: StateId,
        mv: Move,
        excluded: &[Point2<f64>],
    ) -> std::result::Result<Walked, Failed> {
        let grid = self.env.grid;
        let radius = self.env.radius;
        let theta = self.config.near_threshold;
        let (mut discs, always) = self.world.discs(&run.carry);
        // A pseudo-atom marking the skill target's disc.
        let marker = self.task.atoms().len();
        let target = mv.target();
        if let Some(t) = target
            && let Some(center) = self.world.position(t, &run.carry)
        {
            discs.push(NearDisc {
                atom: marker,
                center,
                radius: theta,
            });
        }
        let letters = LetterGrid::new(grid, &discs, &always);
        // The skill event as the cell letters can tell it (the target's atoms only); the
        // exact event at the end pose is re-read by `walk`.
        let event = match (mv, run.carry.held) {
            (Move::Pick { instance }, _) => self.world.pick_event(instance),
            (Move::Release { place }, Some(held)) => self.world.release_at(held, place),
            _ => Vec::new(),
        };
        let task = self.task;
        let tpsm = letters.classify(|letter| {
            let near: Vec<usize> = letter.iter().copied().filter(|&a| a != marker).collect();
            let next = task.step(from, &Letter::from_true_atoms(near.iter().copied()));
            match target {
                None if next == to => CellValue::Progress,
                None if next == from => CellValue::Stay,
                None => CellValue::Violate,
                Some(_) if next != from => CellValue::Violate,
                Some(_) => {
                    let with_event = near.iter().copied().chain(event.iter().copied());
                    if letter.contains(&marker)
                        && task.step(from, &Letter::from_true_atoms(with_event)) == to
                    {
                        CellValue::Progress
                    } else {
                        CellValue::Stay
                    }
                }
            }
        });
        let keep = |cell: &[usize; 2]| {
            let c = grid.cell_center(*cell);
            excluded.iter().all(|e| (c - e).norm() > 2.0 * theta)
        };
        let goal_cells: Vec<[usize; 2]> = tpsm
            .goal_cells(grid, radius)
            .into_iter()
            .filter(keep)
            .collect();
        let what = self.describe_target(from, to, target);
        if goal_cells.is_empty() {
            return Err(Failed::new(
                NavFailure::NoGoal,
                format!("no free cell {what} (robot radius {radius:.2} m, θ = {theta:.2} m)"),
            ));
        }
        let Some(start_cell) = grid.cell_of(pose) else {
            return Err(Failed::new(
                NavFailure::NoPath,
                "the current pose is outside the map",
            ));
        };
        let start_index = grid.index(start_cell);
        let goal = CellGoal::new(grid, &goal_cells, theta / 2.0);
        let base_blocked = tpsm.blocked(grid, radius);
        let violate: Vec<bool> = tpsm
            .values()
            .iter()
            .map(|v| *v == CellValue::Violate)
            .collect();
        for dilation in 0..3 {
            let mut blocked = base_blocked.clone();
            if dilation > 0 {
                dilate(&violate, &mut blocked, grid.dims(), dilation);
            }
            // No goal cell in the start's 8-connected free region: no path can reach
            // one (a continuous path is 8-connected through free cells), now or with
            // more dilation, so FMT* is not run.
            if !reaches_any(&blocked, grid.dims(), start_index, &goal.mask) {
                break;
            }
            let free_cells = blocked.iter().filter(|b| !**b).count();
            let sampling = free_sampling_cells(grid, &blocked, start_index);
            let mut samples = self.config.samples;
            loop {
                if self.navigation_calls >= self.config.max_navigation_calls {
                    return Err(Failed::new(
                        NavFailure::Budget,
                        format!(
                            "search budget of {} navigation calls spent",
                            self.config.max_navigation_calls
                        ),
                    ));
                }
                self.navigation_calls += 1;
                let checker = TpsmChecker::new(
                    grid,
                    &blocked,
                    start_index,
                    self.config.trace_step,
                    sampling.as_ref(),
                );
                let fmt_config = FmtStarConfig {
                    num_samples: samples,
                    seed: self.config.seed.wrapping_add(self.navigation_calls as u64),
                    #[allow(clippy::cast_precision_loss, reason = "cell counts are small")]
                    free_space_volume: Some(
                        (free_cells.max(1) as f64) * grid.resolution() * grid.resolution(),
                    ),
                    ..FmtStarConfig::default()
                };
                let origin = grid.origin();
                let [gx, gy] = grid.dims();
                #[allow(clippy::cast_precision_loss, reason = "cell counts are small")]
                let upper = [
                    origin.x + gx as f64 * grid.resolution(),
                    origin.y + gy as f64 * grid.resolution(),
                ];
                let space = EuclideanSpace::new([origin.x, origin.y], upper);
                let planner = FmtStar::new(fmt_config, space, checker).map_err(|e| {
                    Failed::new(NavFailure::NoPath, format!("navigation planner: {e}"))
                })?;
                let result = planner.solve(&[pose.x, pose.y], &goal, &Termination::never());
                if let Some(path) = result.outcome.path() {
                    let mut path = shortcut(path, planner.checker());
                    // End on the goal cell's centre, where the TPSM's letter is exact.
                    if let Some(last) = path.last().copied()
                        && let Some(cell) = grid.cell_of(Point2::new(last[0], last[1]))
                    {
                        let c = grid.cell_center(cell);
                        if (c.x - last[0]).abs() > 1e-12 || (c.y - last[1]).abs() > 1e-12 {
                            path.push([c.x, c.y]);
                        }
                    }
                    let points: Vec<Point2<f64>> =
                        path.iter().map(|p| Point2::new(p[0], p[1])).collect();
                    if let Some((walked, next)) = self.walk(run, &points, from, to, target, mv) {
                        return Ok(Walked {
                            path: walked,
                            run: next,
                            map: NavMap { tpsm, goal_cells },
                        });
                    }
                    break; // exact re-reading disagreed with the cell letters: dilate
                }
                if samples >= self.config.max_samples {
                    break;
                }
                samples = (samples * 2).min(self.config.max_samples);
            }
        }
        Err(Failed::new(
            NavFailure::NoPath,
            format!(
                "no collision-free path from ({:.2}, {:.2}) to a cell {what}",
                pose.x, pose.y
            ),
        ))
    }

    /// Re-reads `points` exactly; for navigation, cuts the path where the automaton
    /// reaches `to`; for skill moves, checks the path stays in `from` and ends where the
    /// skill works. `None` when the exact reading disagrees.
    fn walk(
        &self,
        run: &Run,
        points: &[Point2<f64>],
        from: StateId,
        to: StateId,
        target: Option<usize>,
        mv: Move,
    ) -> Option<(Vec<Point2<f64>>, Run)> {
        let mut walked = run.clone();
        let mut kept = vec![*points.first()?];
        for pair in points.windows(2) {
            let stop = walked.along(
                self.task,
                self.world,
                pair[0],
                pair[1],
                self.config.trace_step,
                |s| s != from,
            );
            if let Some(p) = stop {
                if target.is_none() && walked.state == to && !walked.violated {
                    kept.push(p);
                    return Some((kept, walked));
                }
                return None;
            }
            kept.push(pair[1]);
        }
        let end = *kept.last()?;
        match target {
            Some(t) if self.skill_works_at(&walked, end, mv, t, to) => Some((kept, walked)),
            _ => None,
        }
    }

    fn describe_target(&self, from: StateId, to: StateId, target: Option<usize>) -> String {
        let names = |atoms: Vec<usize>| -> String {
            let mut parts = Vec::new();
            for k in atoms {
                if let Some(GroundedAtom::Near { instances }) = self.world.atoms().get(k) {
                    let ids: Vec<&str> = instances.iter().map(|&i| self.world.id(i)).collect();
                    parts.push(format!("{} ({})", self.task.atoms()[k], ids.join(", ")));
                }
            }
            parts.join(", ")
        };
        let guard = self.task.guard(from, to);
        let positive: Vec<usize> = guard
            .cubes()
            .iter()
            .flat_map(|c| c.positive.iter().copied())
            .collect();
        let stay = self.task.self_loop_guard(from);
        let negative: Vec<usize> = stay
            .cubes()
            .iter()
            .flat_map(|c| c.negative.iter().copied())
            .collect();
        let mut text = match target {
            Some(t) => format!(
                "within {:.2} m of {}",
                self.config.near_threshold,
                self.world.id(t)
            ),
            None if positive.is_empty() => "where the subgoal holds".to_string(),
            None => format!("where {} holds", names(positive)),
        };
        let forbidden = names(negative);
        if !forbidden.is_empty() {
            text.push_str(&format!(" that stays clear of {forbidden}"));
        }
        text
    }

    fn navigation_step(
        &self,
        path: &[Point2<f64>],
        run: &Run,
        from: StateId,
        to: StateId,
        target: Option<usize>,
        subgoal: &str,
    ) -> Step {
        let end = *path.last().unwrap_or(&self.env.start);
        let guard = self.task.guard(from, to);
        let letter = self.world.near_atoms(end, &run.carry);
        // The near atoms the subgoal asks for that hold at the end.
        let wanted: Vec<usize> = match target {
            Some(_) => Vec::new(),
            None => letter
                .iter()
                .copied()
                .filter(|k| guard.cubes().iter().any(|c| c.positive.contains(k)))
                .collect(),
        };
        let nearest = |instances: &[usize]| {
            instances
                .iter()
                .copied()
                .filter_map(|i| {
                    self.world
                        .position(i, &run.carry)
                        .map(|p| ((p - end).norm(), i))
                })
                .min_by(|a, b| a.0.total_cmp(&b.0))
                .map(|(_, i)| i)
        };
        let (args, target_id) = match (target, wanted.first()) {
            (Some(t), _) => (
                vec![self.describe_instance(t)],
                Some(self.world.id(t).to_string()),
            ),
            (None, Some(&k)) => {
                let instances = match self.world.atoms().get(k) {
                    Some(GroundedAtom::Near { instances }) => instances.clone(),
                    _ => Vec::new(),
                };
                (
                    vec![referent_of(&self.task.atoms()[k])],
                    nearest(&instances).map(|i| self.world.id(i).to_string()),
                )
            }
            (None, None) => (Vec::new(), None),
        };
        let points: Vec<[f64; 3]> = path.iter().map(|p| [p.x, p.y, self.env.z]).collect();
        let flat: Vec<[f64; 2]> = path.iter().map(|p| [p.x, p.y]).collect();
        Step {
            skill: if args.is_empty() {
                StepSkill::Move
            } else {
                StepSkill::Near
            },
            args,
            target_id,
            length_m: Some(path_length(&flat)),
            path: Some(points),
            subgoal: Some(subgoal.to_string()),
        }
    }

    /// The canonical descriptor of the first atom whose referent resolved to `instance`.
    fn describe_instance(&self, instance: usize) -> String {
        for g in self.world.referents() {
            if g.resolution.indices.contains(&instance) {
                return g.crd.clone();
            }
        }
        self.world.id(instance).to_string()
    }

    fn skill_step(&self, skill: StepSkill, target: usize, before: &Run, subgoal: &str) -> Step {
        let args = match (skill, before.carry.held) {
            (StepSkill::Release, Some(held)) => {
                vec![self.describe_instance(held), self.describe_instance(target)]
            }
            _ => vec![self.describe_instance(target)],
        };
        Step {
            skill,
            args,
            target_id: Some(self.world.id(target).to_string()),
            path: None,
            length_m: None,
            subgoal: Some(subgoal.to_string()),
        }
    }
}

/// The referent argument of an atom, canonical (`near[x]` -> `x`).
fn referent_of(atom: &Atom) -> String {
    match atom {
        Atom::Prop(p) => p.clone(),
        Atom::Skill(s) => s.args.first().map(ToString::to_string).unwrap_or_default(),
    }
}
