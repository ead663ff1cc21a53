//! Planning the rest of a task from where a robot really is: an automaton state, the last
//! letter read and the object held.
#![allow(clippy::unwrap_used, missing_docs)]

use limp_automaton::TaskAutomaton;
use limp_crd::{Frame, Grounder};
use limp_planner::{Environment, PlanOutcome, PlannerConfig, Resume, StepSkill};
use limp_scene_io::Scene;

const DELIVER: &str =
    "F(near[sprite_can] & F(pick[sprite_can] & F(near[sink] & F release[sprite_can, sink])))";

fn kitchen() -> Scene {
    let path = format!(
        "{}/../../fixtures/scenes/kitchen_lounge.json",
        env!("CARGO_MANIFEST_DIR")
    );
    Scene::from_spec_file(std::path::Path::new(&path)).unwrap()
}

#[test]
fn a_resumed_plan_holds_its_object_and_plans_only_the_rest() {
    let scene = kitchen();
    let formula = limp_ltl::parse(DELIVER).unwrap();
    let map = scene.semantic_map();
    let grounder = Grounder::new(&map, Frame::Viewer(scene.robot_start()));
    let env = Environment::new(scene.nav_grid(), scene.robot().start, scene.robot_radius());
    let config = PlannerConfig::default();
    let (PlanOutcome::Planned(full), _) =
        limp_planner::plan_with_maps(&formula, None, scene.name(), &env, &grounder, &config)
            .unwrap()
    else {
        panic!("no plan")
    };
    // The state after the pick: the full plan's automaton path, two subgoals in.
    let task = TaskAutomaton::new(&formula).unwrap();
    let after_pick = full.automaton.path[2];
    assert!(!task.is_accepting(after_pick));
    let resume = Resume {
        state: after_pick,
        last: None,
        held: Some("sprite_1".to_string()),
    };
    let (PlanOutcome::Planned(rest), _) = limp_planner::plan_from(
        &formula,
        None,
        scene.name(),
        &env,
        &grounder,
        &config,
        &resume,
    )
    .unwrap() else {
        panic!("no remainder")
    };
    assert!(rest.verified, "{:?}", rest.verification_error);
    assert_eq!(rest.automaton.path.first(), Some(&after_pick));
    let skills: Vec<StepSkill> = rest.steps.iter().map(|s| s.skill).collect();
    assert!(!skills.contains(&StepSkill::Pick), "{skills:?}");
    assert_eq!(skills.last(), Some(&StepSkill::Release));
    assert_eq!(
        rest.steps.last().unwrap().target_id.as_deref(),
        Some("sink_1")
    );

    // A state the automaton lacks, an object the scene lacks.
    for bad in [
        Resume {
            state: 999,
            last: None,
            held: None,
        },
        Resume {
            state: after_pick,
            last: None,
            held: Some("unicorn_1".to_string()),
        },
    ] {
        let err =
            limp_planner::plan_from(&formula, None, scene.name(), &env, &grounder, &config, &bad)
                .unwrap_err();
        assert!(matches!(err, limp_planner::Error::Config { .. }), "{err}");
    }
    // A sample budget beyond the cap is refused before anything is allocated for it.
    let huge = PlannerConfig {
        max_samples: limp_planner::MAX_SAMPLES + 1,
        ..config.clone()
    };
    let err = limp_planner::plan(&formula, None, scene.name(), &env, &grounder, &huge).unwrap_err();
    assert!(
        matches!(
            err,
            limp_planner::Error::Config {
                field: "max_samples",
                ..
            }
        ),
        "{err}"
    );
}
