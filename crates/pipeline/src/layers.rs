//! What viewers show of a plan: each step in a few words, and the plan MCAP's layers
//! (every navigation step's TPSM, goal region and path, and the robot carrying the plan
//! out at a nominal pace).

use limp_planner::{Plan, Step, StepMap, StepSkill};
use limp_scene_io::{PathLayer, PlanLayers, RunPose, Scene, TpsmLayer};
use limp_tpsm::CellValue;

/// The nominal base speed of the plan MCAP's motion, m/s.
const NOMINAL_SPEED: f64 = 0.5;
/// The nominal turning rate (in place, before each path segment), rad/s.
const NOMINAL_YAW_RATE: f64 = 1.0;
/// How long a pick or a release takes in the nominal motion, seconds.
const NOMINAL_SKILL_SECONDS: f64 = 2.0;
/// Largest time between two poses of the nominal motion, seconds.
const POSE_PERIOD: f64 = 0.1;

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

/// The plan carried out at a nominal pace: the robot turns in place towards each path
/// segment at [`NOMINAL_YAW_RATE`], drives it at [`NOMINAL_SPEED`], and stands still for
/// [`NOMINAL_SKILL_SECONDS`] per pick or release.
#[derive(Debug, Clone, PartialEq)]
struct NominalMotion {
    /// The base poses after the start, in time order, at most 0.1 s apart.
    poses: Vec<RunPose>,
    /// When each step begins, seconds since the start (one per step).
    step_starts: Vec<f64>,
}

/// The nominal motion of `plan` from `scene`'s robot start.
fn nominal_motion(scene: &Scene, plan: &Plan) -> NominalMotion {
    let robot = scene.robot();
    let mut now = RunPose {
        time: 0.0,
        x: robot.start.x,
        y: robot.start.y,
        yaw: robot.yaw,
    };
    let mut poses = Vec::new();
    let mut step_starts = Vec::with_capacity(plan.steps.len());
    for step in &plan.steps {
        step_starts.push(now.time);
        match &step.path {
            Some(path) => {
                for p in path {
                    let (dx, dy) = (p[0] - now.x, p[1] - now.y);
                    let length = dx.hypot(dy);
                    if length < 1e-9 {
                        continue;
                    }
                    let turn = angle_between(now.yaw, dy.atan2(dx));
                    sweep(&mut poses, &mut now, turn.abs() / NOMINAL_YAW_RATE, |t| {
                        (0.0, 0.0, turn * t)
                    });
                    sweep(&mut poses, &mut now, length / NOMINAL_SPEED, |t| {
                        (dx * t, dy * t, 0.0)
                    });
                }
            }
            None => now.time += NOMINAL_SKILL_SECONDS,
        }
    }
    NominalMotion { poses, step_starts }
}

/// Moves `now` over `duration` seconds by `delta(t)` (x, y, yaw offsets at the fraction
/// `t` in [0, 1] of the way), pushing a pose at least every [`POSE_PERIOD`].
fn sweep(
    poses: &mut Vec<RunPose>,
    now: &mut RunPose,
    duration: f64,
    delta: impl Fn(f64) -> (f64, f64, f64),
) {
    if duration <= 0.0 {
        return;
    }
    let from = *now;
    #[allow(
        clippy::cast_possible_truncation,
        clippy::cast_sign_loss,
        reason = "a positive, bounded number of poses"
    )]
    let n = ((duration / POSE_PERIOD).ceil() as usize).max(1);
    for i in 1..=n {
        #[allow(clippy::cast_precision_loss, reason = "few poses")]
        let t = i as f64 / n as f64;
        let (dx, dy, dyaw) = delta(t);
        *now = RunPose {
            time: from.time + duration * t,
            x: from.x + dx,
            y: from.y + dy,
            yaw: from.yaw + dyaw,
        };
        poses.push(*now);
    }
}

/// The signed turn from heading `from` to heading `to`, in (−π, π].
fn angle_between(from: f64, to: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    let d = (to - from).rem_euclid(TAU);
    if d > PI { d - TAU } else { d }
}

/// The plan MCAP's layers of `plan` in `scene`: each navigation step's TPSM (from
/// `maps`) with its goal region, each path, the nominal motion with each step at the
/// time it begins, and the plan JSON `plan_json`.
#[must_use]
pub fn plan_layers(scene: &Scene, plan: &Plan, maps: &[StepMap], plan_json: String) -> PlanLayers {
    let grid = scene.nav_grid();
    let motion = nominal_motion(scene, plan);
    let start_of = |k: usize| motion.step_starts.get(k).copied().unwrap_or(0.0);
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
                time: start_of(m.step),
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
    let events = plan
        .steps
        .iter()
        .enumerate()
        .map(|(k, step)| (start_of(k), format!("step {}: {}", k + 1, step_label(step))))
        .collect();
    PlanLayers {
        tpsms,
        paths,
        poses: motion.poses,
        events,
        plan_json: Some(plan_json),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_2, PI};

    #[test]
    fn turns_take_the_short_way() {
        assert!((angle_between(0.0, FRAC_PI_2) - FRAC_PI_2).abs() < 1e-12);
        assert!((angle_between(0.1, -0.1) + 0.2).abs() < 1e-12);
        assert!((angle_between(3.0, -3.0) - (2.0 * PI - 6.0)).abs() < 1e-12);
        assert!((angle_between(0.0, PI) - PI).abs() < 1e-12);
    }

    #[test]
    fn a_sweep_ends_where_it_should_with_poses_at_most_a_period_apart() {
        let mut poses = Vec::new();
        let mut now = RunPose {
            time: 1.0,
            x: 0.0,
            y: 0.0,
            yaw: 0.0,
        };
        sweep(&mut poses, &mut now, 0.95, |t| (2.0 * t, 0.0, 0.0));
        assert_eq!(poses.len(), 10);
        assert!((now.time - 1.95).abs() < 1e-12);
        assert!((now.x - 2.0).abs() < 1e-12);
        assert_eq!(poses.last(), Some(&now));
        sweep(&mut poses, &mut now, 0.0, |t| (t, t, t));
        assert_eq!(poses.len(), 10);
    }
}
