//! `limp execute --plan plan.json --map scene.mcap --sim`: carries a plan out in the
//! simulator (`limp-sim`) under the runtime monitor, with the perturbations of an events
//! file. Prints each step, each observation that changed the plan and each replan with
//! its reason; the executed trace is judged by the verifier, and its verdict is the
//! result: exit 0 when the task is done and the trace verified, 1 when it is not (the
//! reason printed), 2 on bad input (an events file naming unknown objects, a plan for
//! another scene, a plan that does not parse). The real robot is driven from Python
//! (`limp_py.execute` with `limp_py.spot.SpotExecutor`).

use std::io::Write;
use std::path::PathBuf;

use anyhow::Context;
use limp_execute::{
    Event, Execution, Executor, Fault, Observation, Outcome, Pose2, Progress, SkillResult,
};
use limp_pipeline::Options;
use limp_scene_io::{ObjectSnapshot, RunLayers, RunPose, Scene};
use limp_sim::{Events, Sim, SimConfig};
use nalgebra::{Point2, Point3};

use crate::exit::Status;
use crate::grounding_args::GroundingArgs;
use crate::ranges::{MAX_FMT_SAMPLES, positive_up_to};

/// Arguments of `limp execute`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The plan JSON to carry out (`limp plan --output`).
    #[arg(long)]
    plan: PathBuf,
    /// The scene the plan was made in: a scene MCAP, or a scene spec JSON (`*.json`).
    #[arg(long)]
    map: PathBuf,
    /// Run the plan in the physics simulator (the only executor of the CLI).
    #[arg(long, required = true)]
    sim: bool,
    /// Perturbations for the simulator (`docs/sim-events.md`).
    #[arg(long)]
    events: Option<PathBuf>,
    /// Seed of the simulator's noise and of replanning.
    #[arg(long, default_value_t = Options::default().seed)]
    seed: u64,
    /// Write the executed trace (true poses, skills, events) here as JSON, atomically.
    #[arg(long)]
    trace: Option<PathBuf>,
    /// Write a run MCAP here (atomically): the scene, the robot over time, the objects as
    /// they move and the run's events, for Foxglove (`docs/scene-mcap.md`).
    #[arg(long)]
    mcap_out: Option<PathBuf>,
    /// FMT* samples per navigation subgoal when replanning (1 to 100000).
    #[arg(long, default_value_t = Options::default().fmt_samples,
          value_parser = positive_up_to(MAX_FMT_SAMPLES))]
    fmt_samples: usize,
    /// The frame and thresholds, as when the plan was made.
    #[command(flatten)]
    grounding: GroundingArgs,
}

/// Runs `limp execute`.
pub fn run(args: Args) -> anyhow::Result<Status> {
    let mut options = args.grounding.options()?;
    options.seed = args.seed;
    options.fmt_samples = args.fmt_samples;
    let plan = super::read_plan(&args.plan)?;
    let scene = limp_pipeline::load_scene(&args.map)?;
    let events = match &args.events {
        Some(path) => Events::read(path, &scene)?,
        None => Events::none(),
    };
    let config = SimConfig {
        seed: args.seed,
        ..SimConfig::default()
    };
    let mut sim = Sim::new(&scene, config, events).context("cannot start the simulator")?;
    let mut recorder = Recorder::new(&mut sim, &scene);
    let execution = limp_pipeline::execute(&plan, &scene, &mut recorder, &options)?;
    let snapshots = recorder.snapshots;
    let trace = sim.trace();
    if let Some(path) = &args.trace {
        trace.write(path)?;
    }
    if let Some(path) = &args.mcap_out {
        let layers = RunLayers {
            poses: trace
                .poses
                .iter()
                .map(|p| RunPose {
                    time: p.time,
                    x: p.pose.x,
                    y: p.pose.y,
                    yaw: p.pose.yaw,
                })
                .collect(),
            objects: snapshots,
            log: execution
                .events
                .iter()
                .map(|e| (e.time(), describe(e)))
                .collect(),
            trace_json: Some(trace.to_json()?),
        };
        limp_scene_io::write_run_mcap(&scene, &layers, path)
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    report(&execution)
}

/// Prints the run and maps its ending to the exit status.
fn report(execution: &Execution) -> anyhow::Result<Status> {
    let mut out = std::io::stdout().lock();
    for event in &execution.events {
        writeln!(out, "[{:7.2} s] {}", event.time(), describe(event))?;
    }
    let verdict = match &execution.verdict {
        Ok(()) => "yes".to_string(),
        Err(violation) => format!("no ({violation})"),
    };
    writeln!(
        out,
        "replans: {}\nexecuted trace verified: {verdict}",
        execution.replans
    )?;
    out.flush()?;
    let why = match &execution.outcome {
        Outcome::Completed if execution.verdict.is_ok() => return Ok(Status::Success),
        Outcome::Completed => "the task was carried out but its trace is not verified".to_string(),
        Outcome::Infeasible(why) => format!("cannot finish the task: {why}"),
        Outcome::GaveUp(why) => format!("gave up: {why}"),
        Outcome::Fault(why) => format!("the robot stopped on a fault: {why}"),
    };
    writeln!(std::io::stderr().lock(), "{why}")?;
    Ok(Status::NoAnswer)
}

fn describe(event: &Event) -> String {
    match event {
        Event::Step { step, what, .. } => format!("step {step}: {what}"),
        Event::Skill {
            skill,
            object,
            place,
            outcome,
            ..
        } => match place {
            Some(place) => format!("{skill} {object} at {place}: {outcome}"),
            None => format!("{skill} {object}: {outcome}"),
        },
        Event::Observed { what, .. } => format!("observed: {what}"),
        Event::Stopped { reason, .. } => format!("stopped: {reason}"),
        Event::Replanned {
            reason,
            from_state,
            steps,
            length_m,
            ..
        } => format!(
            "replanned from automaton state {from_state} ({steps} steps, {length_m:.2} m): {reason}"
        ),
    }
}

/// The simulator, recording where the objects are whenever one moves (for the run
/// MCAP).
struct Recorder<'a> {
    sim: &'a mut Sim,
    scene_centers: Vec<(String, Point3<f64>)>,
    last: Vec<(String, Point3<f64>)>,
    snapshots: Vec<ObjectSnapshot>,
}

impl<'a> Recorder<'a> {
    fn new(sim: &'a mut Sim, scene: &Scene) -> Self {
        let scene_centers: Vec<(String, Point3<f64>)> = scene
            .objects()
            .iter()
            .map(|o| (o.id.clone(), o.center))
            .collect();
        Self {
            sim,
            last: scene_centers.clone(),
            scene_centers,
            snapshots: Vec::new(),
        }
    }

    /// Records a snapshot when an object moved by more than a centimetre.
    fn note(&mut self) {
        let now = self.sim.object_positions();
        let moved = now.iter().any(|(id, c)| {
            self.last
                .iter()
                .find(|(k, _)| k == id)
                .is_none_or(|(_, old)| (c - old).norm() > 0.01)
        });
        if moved {
            let centers = now
                .iter()
                .filter(|(id, c)| {
                    self.scene_centers
                        .iter()
                        .find(|(k, _)| k == id)
                        .is_none_or(|(_, s)| (*c - s).norm() > 1e-9)
                })
                .cloned()
                .collect();
            self.snapshots.push(ObjectSnapshot {
                time: self.sim.time(),
                centers,
            });
            self.last = now;
        }
    }
}

impl Executor for Recorder<'_> {
    fn observe(&mut self) -> Result<Observation, Fault> {
        self.sim.observe()
    }
    fn start_path(&mut self, path: &[Point2<f64>]) -> Result<(), Fault> {
        self.sim.start_path(path)
    }
    fn next_pose(&mut self) -> Result<Option<Pose2>, Fault> {
        self.sim.next_pose()
    }
    fn tick(&mut self) -> Result<Progress, Fault> {
        let progress = self.sim.tick();
        self.note();
        progress
    }
    fn stop(&mut self) -> Result<(), Fault> {
        self.sim.stop()
    }
    fn pick(&mut self, object: &str) -> Result<SkillResult, Fault> {
        let result = self.sim.pick(object);
        self.note();
        result
    }
    fn release(&mut self, object: &str, place: &str) -> Result<SkillResult, Fault> {
        let result = self.sim.release(object, place);
        self.note();
        result
    }
}
