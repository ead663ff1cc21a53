//! One module per subcommand: each has a clap `Args` struct and a `run` function.

pub mod automaton;
pub mod equiv;
pub mod execute;
pub mod fmt;
pub mod formula;
pub mod ground;
pub mod plan;
pub mod scene;
pub mod translate;
pub mod verify;

use std::path::Path;

use anyhow::Context;
use limp_pipeline::Plan;
use limp_scene_io::text::refuse_bom;

/// Reads the plan JSON `limp verify` and `limp execute` take (`limp plan --output`).
fn read_plan(path: &Path) -> anyhow::Result<Plan> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read the plan {}", path.display()))?;
    let not_a_plan = || format!("{} is not a plan JSON", path.display());
    let text = refuse_bom(&text).with_context(not_a_plan)?;
    Plan::from_json(text).with_context(not_a_plan)
}
