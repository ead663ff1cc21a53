//! What viewers show of a plan: each step in a few words, and the plan MCAP's layers
//! (every navigation step's TPSM, goal region and path).

use limp_planner::{Plan, Step, StepMap, StepSkill};
use limp_scene_io::{PathLayer, PlanLayers, Scene, TpsmLayer};
use limp_tpsm::CellValue;

/// A step in a few words: `go near sofa_1 (4.20 m)`, `pick mug_1`.
#[must_use]
pub fn step_label(step: &Step) -> String {
    let target = step.target_id.as_deref().unwrap_or("-");
    match step.skill {
        StepSkill::Near => format!("go near {target} ({:.2} m)", step.length_m.unwrap_or(0.0)),
        StepSkill::Move => format!("move ({:.2} m)", step.length_m.unwrap_or(0.0)),
        StepSkill::Pick => format!("pick {target}"),
        StepSkill::Release => format!("release at {target}"),
    }
}

/// The plan MCAP's layers of `plan` in `scene`: each navigation step's TPSM (from
/// `maps`) with its goal region, each path, and the plan JSON `plan_json`.
#[must_use]
pub fn plan_layers(scene: &Scene, plan: &Plan, maps: &[StepMap], plan_json: String) -> PlanLayers {
    let grid = scene.nav_grid();
    let tpsms = maps
        .iter()
        .map(|m| {
            let mut goal = vec![false; m.tpsm.values().len()];
            for &cell in &m.goal_cells {
                if let Some(g) = goal.get_mut(grid.index(cell)) {
                    *g = true;
                }
            }
            TpsmLayer {
                step: m.step,
                subgoal: plan
                    .steps
                    .get(m.step)
                    .and_then(|s| s.subgoal.clone())
                    .unwrap_or_default(),
                values: m
                    .tpsm
                    .values()
                    .iter()
                    .map(|v| CellValue::as_i8(*v))
                    .collect(),
                goal,
            }
        })
        .collect();
    let paths = plan
        .steps
        .iter()
        .enumerate()
        .filter_map(|(k, step)| {
            step.path.as_ref().map(|points| PathLayer {
                step: k,
                label: step_label(step),
                points: points.clone(),
            })
        })
        .collect();
    PlanLayers {
        tpsms,
        paths,
        plan_json: Some(plan_json),
    }
}
