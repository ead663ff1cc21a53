//! Planning a formula in a scene and verifying any plan against a scene, with the
//! environment, grounder and planner configuration built one way.

use limp_ltl::{Atom, Formula};
use limp_planner::{Environment, Infeasibility, Plan, PlanOutcome, StepMap, Violation};
use limp_scene_io::Scene;

use crate::error::{Error, Result};
use crate::ground::grounder;
use crate::options::Options;

/// What one planning request answers.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanRun {
    /// A plan (already verified: see `plan.verified`), or why none exists.
    pub outcome: PlanOutcome,
    /// The TPSM and goal region of every navigation step of the plan (empty when no
    /// plan exists), for viewers such as the plan MCAP.
    pub maps: Vec<StepMap>,
}

/// The planning environment of a scene: its navigation grid, the robot's start and
/// footprint.
fn environment(scene: &Scene) -> Environment<'_> {
    Environment::new(scene.nav_grid(), scene.robot().start, scene.robot_radius())
}

/// Plans `formula` (translated from `instruction`, when there was one) in `scene`.
///
/// # Errors
/// [`Error::Plan`] when the formula is not a task, a referent grounds to nothing, or an
/// option is out of range. No plan within the search bounds is
/// [`PlanOutcome::Infeasible`], not an error.
pub fn plan(
    scene: &Scene,
    formula: &Formula<Atom>,
    instruction: Option<&str>,
    options: &Options,
) -> Result<PlanRun> {
    options.check()?;
    let map = scene.semantic_map();
    let grounder = grounder(scene, &map, options);
    let (outcome, maps) = limp_planner::plan_with_maps(
        formula,
        instruction,
        scene.name(),
        &environment(scene),
        &grounder,
        &options.planner_config(),
    )
    .map_err(Error::Plan)?;
    let outcome = match outcome {
        PlanOutcome::Planned(mut plan) => {
            plan.pins.clone_from(&options.pins);
            PlanOutcome::Planned(plan)
        }
        infeasible @ PlanOutcome::Infeasible(_) => infeasible,
    };
    match outcome {
        PlanOutcome::Planned(plan) if options.strict => match refuse_ambiguity(&plan) {
            Some(why) => Ok(PlanRun {
                outcome: PlanOutcome::Infeasible(why),
                maps: Vec::new(),
            }),
            None => Ok(PlanRun {
                outcome: PlanOutcome::Planned(plan),
                maps,
            }),
        },
        outcome => Ok(PlanRun { outcome, maps }),
    }
}

/// Under [`Options::strict`], the first singular referent the plan had to choose an
/// instance of, as the reason there is no plan.
fn refuse_ambiguity(plan: &Plan) -> Option<Infeasibility> {
    let r = plan.referents.iter().find(|r| r.ambiguity.is_some())?;
    let ids: Vec<&str> = r.resolved.iter().map(|i| i.id.as_str()).collect();
    Some(Infeasibility {
        subgoal: r.crd.clone(),
        reason: format!(
            "`{}` names one object but {} match ({}); --strict refuses to choose: name \
             it more precisely",
            r.crd,
            ids.len(),
            ids.join(", ")
        ),
    })
}

/// Re-verifies `plan` in `scene`, however it was made: collisions, skill preconditions
/// and the task automaton of the plan's formula, read densely every
/// [`Options::trace_step`]. The inner result is the verdict. The plan's pins
/// ([`Plan::pins`]) are added to those of `options` (the plan's win), so a plan made
/// with a choice in the dialog is grounded the same way.
///
/// # Errors
/// [`Error::Verify`] when the plan's formula does not parse or is not a task, or a
/// referent grounds to nothing or not to its pinned instance.
pub fn verify(plan: &Plan, scene: &Scene, options: &Options) -> Result<Result<(), Violation>> {
    let map = scene.semantic_map();
    let mut options = options.clone();
    options.pins.extend(plan.pins.clone());
    let grounder = grounder(scene, &map, &options);
    limp_planner::verify_plan(plan, &environment(scene), &grounder, options.trace_step)
        .map_err(Error::Verify)
}
