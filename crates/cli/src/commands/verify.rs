//! `limp verify --plan plan.json --map scene.mcap` (DESIGN §7): runs the plan verifier on
//! any plan — limp's, hand-edited, or another planner's. Exit 0 verified, 1 rejected
//! (with the first violation), 2 bad input.

use std::io::Write;
use std::path::PathBuf;

use anyhow::Context;
use limp_crd::Grounder;
use limp_planner::{Plan, PlannerConfig};

use crate::commands::ground::{FrameArg, comparator_config, load_scene};
use crate::commands::plan::environment;
use crate::exit::Status;

/// Arguments of `limp verify`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The plan JSON (DESIGN §6, `docs/plan-json.md`).
    #[arg(long)]
    plan: PathBuf,
    /// The scene: a scene MCAP, or a scene spec JSON (`*.json`).
    #[arg(long)]
    map: PathBuf,
    /// Where "left", "in front" and "above" are read (as when the plan was made).
    #[arg(long, value_enum, default_value_t = FrameArg::Viewer)]
    frame: FrameArg,
    /// Override a comparator threshold, metres (repeatable): `isleftof=0.2`.
    #[arg(long = "comparator-threshold", value_name = "NAME=VALUE")]
    comparator_threshold: Vec<String>,
}

/// Runs `limp verify`.
pub fn run(args: Args) -> anyhow::Result<Status> {
    let comparators = comparator_config(&args.comparator_threshold)?;
    let text = std::fs::read_to_string(&args.plan)
        .with_context(|| format!("cannot read the plan {}", args.plan.display()))?;
    let plan = Plan::from_json(&text)
        .with_context(|| format!("{} is not a plan JSON", args.plan.display()))?;
    let scene = load_scene(&args.map)?;
    let map = scene.semantic_map();
    let frame = args.frame.in_scene(&scene);
    let grounder = Grounder::new(&map, frame).with_config(comparators);
    let env = environment(&scene);
    let verdict =
        limp_planner::verify_plan(&plan, &env, &grounder, PlannerConfig::default().trace_step)
            .with_context(|| format!("cannot verify {}", args.plan.display()))?;
    match verdict {
        Ok(()) => {
            writeln!(
                std::io::stdout().lock(),
                "verified: the plan satisfies {}",
                plan.formula
            )?;
            Ok(Status::Success)
        }
        Err(violation) => {
            writeln!(std::io::stderr().lock(), "not verified: {violation}")?;
            Ok(Status::NoAnswer)
        }
    }
}
