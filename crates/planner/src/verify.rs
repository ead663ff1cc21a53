//! The plan verifier: re-reads a whole plan densely and checks it against the formula,
//! the scene and the robot, independently of how the plan was made (limp's planner, a
//! hand edit, another planner).
//!
//! Checked: every step's `target_id` is an instance of the scene (and, where the step
//! names a referent of the formula, one that referent resolved to); navigation paths are
//! continuous from the current pose and collision-free for the robot's disc footprint at
//! every sampled point (`trace_step` apart); `pick` happens near its object with an empty
//! gripper; `release` happens near its receptacle while holding an object; the trace
//! (see [`crate::trace`]) never enters the automaton's rejecting sink; and the run ends in
//! an accepting state. The first failure is reported with the step and the point.

use limp_automaton::TaskAutomaton;
use limp_crd::Grounder;
use limp_ltl::Atom;
use nalgebra::Point2;

use crate::error::Result;
use crate::plan::{Plan, Step, StepSkill};
use crate::progressive::Environment;
use crate::trace::{Run, samples};
use crate::world::World;

/// Why a plan fails verification.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Violation {
    /// A step names an instance the scene does not have.
    #[error("step {step}: `{id}` is not an instance of the scene")]
    UnknownInstance {
        /// 1-based step number.
        step: usize,
        /// The id.
        id: String,
    },
    /// A step's target is not one of the instances its referent resolved to.
    #[error("step {step}: `{id}` is not an instance of `{crd}` (it resolved to {resolved})")]
    WrongInstance {
        /// 1-based step number.
        step: usize,
        /// The id.
        id: String,
        /// The referent.
        crd: String,
        /// The ids it resolved to.
        resolved: String,
    },
    /// A step lacks a field it needs.
    #[error("step {step}: {what}")]
    Malformed {
        /// 1-based step number.
        step: usize,
        /// What is missing or wrong.
        what: String,
    },
    /// A path point is in collision for the robot's footprint.
    #[error("step {step}: the robot collides at ({x:.3}, {y:.3})")]
    Collision {
        /// 1-based step number.
        step: usize,
        /// The point.
        x: f64,
        /// The point.
        y: f64,
    },
    /// A skill's precondition does not hold.
    #[error("step {step}: {what}")]
    Precondition {
        /// 1-based step number.
        step: usize,
        /// What does not hold.
        what: String,
    },
    /// The trace violates the formula.
    #[error("step {step}: the task is violated at ({x:.3}, {y:.3})")]
    TaskViolated {
        /// 1-based step number.
        step: usize,
        /// The point.
        x: f64,
        /// The point.
        y: f64,
    },
    /// The plan ends before the task is done.
    #[error("the plan ends before the task is done (still to do: {residual})")]
    Unfinished {
        /// What remains of the formula.
        residual: String,
    },
}

/// Verifies `plan` in `env`, grounding its formula with `grounder` and θ from the plan.
///
/// # Errors
/// The outer `Result` is for bad input (the formula does not parse or is not a task, a
/// referent matches nothing); the inner one is the verdict.
pub fn verify_plan(
    plan: &Plan,
    env: &Environment<'_>,
    grounder: &Grounder<'_>,
    trace_step: f64,
) -> Result<std::result::Result<(), Violation>> {
    let formula = limp_ltl::parse(&plan.formula)?;
    let task = TaskAutomaton::new(&formula)?;
    let world = World::new(grounder, task.atoms(), plan.near_threshold)?;
    Ok(verify(plan, &task, &world, env, trace_step))
}

/// Verifies `plan` against an already built automaton and world.
///
/// # Errors
/// The first [`Violation`] found.
pub fn verify(
    plan: &Plan,
    task: &TaskAutomaton<Atom>,
    world: &World<'_>,
    env: &Environment<'_>,
    trace_step: f64,
) -> std::result::Result<(), Violation> {
    verify_from(plan, task, world, env, trace_step, Run::new(task))
}

/// [`verify`] for a plan that starts where `run` left off (a replanned remainder: the
/// automaton state, last letter and held object of the run so far) at `env.start`.
///
/// # Errors
/// The first [`Violation`] found.
pub fn verify_from(
    plan: &Plan,
    task: &TaskAutomaton<Atom>,
    world: &World<'_>,
    env: &Environment<'_>,
    trace_step: f64,
    mut run: Run,
) -> std::result::Result<(), Violation> {
    let step_len = trace_step.max(1e-3);
    let mut pose = env.start;
    let check_point =
        |run: &Run, p: Point2<f64>, step: usize| -> std::result::Result<(), Violation> {
            if !env.grid.is_free(p, env.radius) {
                return Err(Violation::Collision {
                    step,
                    x: p.x,
                    y: p.y,
                });
            }
            if run.violated {
                return Err(Violation::TaskViolated {
                    step,
                    x: p.x,
                    y: p.y,
                });
            }
            Ok(())
        };
    run.at(task, world, pose);
    check_point(&run, pose, 0)?;
    for (k, step) in plan.steps.iter().enumerate() {
        let number = k + 1;
        let target = match &step.target_id {
            Some(id) => Some(
                world
                    .index_of(id)
                    .ok_or_else(|| Violation::UnknownInstance {
                        step: number,
                        id: id.clone(),
                    })?,
            ),
            None => None,
        };
        check_target(world, step, number, target)?;
        match step.skill {
            StepSkill::Near | StepSkill::Move => {
                let Some(path) = step.path.as_ref().filter(|p| !p.is_empty()) else {
                    return Err(Violation::Malformed {
                        step: number,
                        what: "a navigation step needs a non-empty `path`".to_string(),
                    });
                };
                for point in path {
                    if !point.iter().all(|v| v.is_finite()) {
                        return Err(Violation::Malformed {
                            step: number,
                            what: "a path point is not finite".to_string(),
                        });
                    }
                    let next = Point2::new(point[0], point[1]);
                    for p in samples(pose, next, step_len) {
                        run.at(task, world, p);
                        check_point(&run, p, number)?;
                    }
                    pose = next;
                }
                if let (StepSkill::Near, Some(t)) = (step.skill, target)
                    && !world.is_near(pose, t, &run.carry)
                {
                    return Err(Violation::Precondition {
                        step: number,
                        what: format!(
                            "the path ends farther than θ = {:.2} m from `{}`",
                            world.theta(),
                            world.id(t)
                        ),
                    });
                }
            }
            StepSkill::Pick => {
                let t = target.ok_or_else(|| Violation::Malformed {
                    step: number,
                    what: "a pick step needs a `target_id`".to_string(),
                })?;
                if let Some(held) = run.carry.held {
                    return Err(Violation::Precondition {
                        step: number,
                        what: format!(
                            "cannot pick `{}` while holding `{}`",
                            world.id(t),
                            world.id(held)
                        ),
                    });
                }
                in_reach(world, &run, pose, t, number)?;
                run.pick(task, world, t, pose);
                check_point(&run, pose, number)?;
            }
            StepSkill::Release => {
                let t = target.ok_or_else(|| Violation::Malformed {
                    step: number,
                    what: "a release step needs a `target_id`".to_string(),
                })?;
                if run.carry.held.is_none() {
                    return Err(Violation::Precondition {
                        step: number,
                        what: "cannot release: the robot holds nothing".to_string(),
                    });
                }
                in_reach(world, &run, pose, t, number)?;
                run.release(task, world, t, pose);
                check_point(&run, pose, number)?;
            }
        }
    }
    if !task.is_accepting(run.state) {
        return Err(Violation::Unfinished {
            residual: task
                .states()
                .get(run.state)
                .map(|s| s.residual.clone())
                .unwrap_or_default(),
        });
    }
    Ok(())
}

/// A step's target must be an instance of the referent the step names, where that
/// referent is one of the formula's.
fn check_target(
    world: &World<'_>,
    step: &Step,
    number: usize,
    target: Option<usize>,
) -> std::result::Result<(), Violation> {
    let Some(t) = target else {
        return Ok(());
    };
    let crd = match step.skill {
        StepSkill::Release => step.args.get(1),
        _ => step.args.first(),
    };
    let Some(crd) = crd else {
        return Ok(());
    };
    if let Some(g) = world.referents().iter().find(|g| &g.crd == crd)
        && !g.resolution.indices.contains(&t)
    {
        return Err(Violation::WrongInstance {
            step: number,
            id: world.id(t).to_string(),
            crd: crd.clone(),
            resolved: g.resolution.ids.join(", "),
        });
    }
    Ok(())
}

/// A skill's precondition: its target is within θ of the robot.
fn in_reach(
    world: &World<'_>,
    run: &Run,
    pose: Point2<f64>,
    target: usize,
    step: usize,
) -> std::result::Result<(), Violation> {
    if world.is_near(pose, target, &run.carry) {
        return Ok(());
    }
    Err(Violation::Precondition {
        step,
        what: format!(
            "`{}` is out of reach (farther than θ = {:.2} m)",
            world.id(target),
            world.theta()
        ),
    })
}
