//! `limp verify --plan plan.json --map scene.mcap`: runs the plan verifier on
//! any plan — limp's, hand-edited, or another planner's. Exit 0 verified, 1 rejected
//! (with the first violation), 2 bad input.

use std::io::Write;
use std::path::PathBuf;

use anyhow::Context;

use crate::exit::Status;
use crate::grounding_args::GroundingArgs;

/// Arguments of `limp verify`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The plan JSON (`docs/plan-json.md`).
    #[arg(long)]
    plan: PathBuf,
    /// The scene: a scene MCAP, or a scene spec JSON (`*.json`).
    #[arg(long)]
    map: PathBuf,
    /// The frame and thresholds, as when the plan was made.
    #[command(flatten)]
    grounding: GroundingArgs,
}

/// Runs `limp verify`.
pub fn run(args: Args) -> anyhow::Result<Status> {
    let options = args.grounding.options()?;
    let plan = super::read_plan(&args.plan)?;
    let scene = limp_pipeline::load_scene(&args.map)?;
    let verdict = match limp_pipeline::verify(&plan, &scene, &options) {
        Err(e) if crate::exit::is_no_answer(&e) => {
            crate::exit::write_chain(&mut std::io::stderr().lock(), "not verified", &e)?;
            return Ok(Status::NoAnswer);
        }
        verdict => verdict.with_context(|| format!("cannot verify {}", args.plan.display()))?,
    };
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
