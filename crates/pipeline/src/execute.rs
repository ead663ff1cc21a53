//! Carrying out a plan on a robot: the runtime monitor configured from the same
//! [`Options`] that planned it (its replans ground and plan as `plan` does).

use limp_execute::{ExecuteOptions, Execution, Executor};
use limp_planner::Plan;
use limp_scene_io::Scene;

use crate::error::{Error, Result};
use crate::options::Options;

/// The monitor's settings for `options` in `scene` (the viewer frame is the scene's
/// robot start: referents keep the meaning they had when the plan was asked for).
#[must_use]
pub fn execute_options(scene: &Scene, options: &Options) -> ExecuteOptions {
    ExecuteOptions {
        graded: !options.strict,
        ..ExecuteOptions::new(
            options.planner_config(),
            options.frame.in_scene(scene),
            options.comparators,
        )
    }
}

/// Carries out `plan` in `scene` on `executor`, monitoring and replanning
/// (`limp_execute::execute`).
///
/// # Errors
/// [`Error::Execute`] when the plan cannot be run at all (another scene's plan, a
/// formula that does not parse, referents that ground to nothing).
pub fn execute(
    plan: &Plan,
    scene: &Scene,
    executor: &mut dyn Executor,
    options: &Options,
) -> Result<Execution> {
    options.check()?;
    limp_execute::execute(plan, scene, executor, &execute_options(scene, options))
        .map_err(Error::Execute)
}
