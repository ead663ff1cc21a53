//! Pick and release on fixture scenes: reach, carrying, settling on the place, a whole
//! pick-and-place plan from the planner.
#![allow(clippy::unwrap_used)]

mod common;

use common::{Step, drive, plan, scene};
use limp_sim::{Events, Executor, Progress, Sim, SimConfig, SkillKind, SkillResult};
use nalgebra::Point2;

pub const PICK_AND_PLACE: &str = "F(near[used_mug] & F(pick[used_mug] & F(near[coffee_table] & F release[used_mug, coffee_table])))";

fn is_failed(r: &SkillResult) -> bool {
    matches!(r, SkillResult::Failed(_))
}

#[test]
fn pick_out_of_reach_fails_and_within_reach_succeeds() {
    let scene = scene("kitchen_lounge");
    let mut sim = Sim::new(&scene, SimConfig::default(), Events::none()).unwrap();
    // The mug is ~9.8 m from the start.
    let r = sim.pick("mug_used").unwrap();
    assert!(is_failed(&r), "{r:?}");
    assert_eq!(sim.held(), None);
    let steps = plan(&scene, PICK_AND_PLACE);
    let Step::Go(path) = &steps[0] else {
        panic!("{steps:?}")
    };
    assert_eq!(drive(&mut sim, path, 300.0), Progress::Arrived);
    let mug = sim.object_position("mug_used").unwrap();
    let d = (Point2::new(mug.x, mug.y) - sim.pose().position()).norm();
    assert!(d <= sim.config().reach, "{d}");
    assert_eq!(sim.pick("mug_used").unwrap(), SkillResult::Done);
    assert_eq!(sim.held(), Some("mug_used"));
    // Holding already: a second pick fails.
    assert!(is_failed(&sim.pick("coke_2").unwrap()));
    let obs = sim.observe().unwrap();
    assert_eq!(obs.held.as_deref(), Some("mug_used"));
    let skills = &sim.trace().skills;
    assert_eq!(skills.len(), 3);
    assert!(!skills[0].done && skills[1].done && !skills[2].done);
    assert_eq!(skills[1].skill, SkillKind::Pick);
}

#[test]
fn pick_and_place_plan_carries_and_settles_the_mug() {
    let scene = scene("kitchen_lounge");
    let mut sim = Sim::new(&scene, SimConfig::default(), Events::none()).unwrap();
    let steps = plan(&scene, PICK_AND_PLACE);
    assert_eq!(steps.len(), 4, "{steps:?}");
    let mut carried = 0;
    for step in steps {
        match step {
            Step::Go(path) => {
                sim.start_path(&path).unwrap();
                loop {
                    let p = sim.tick().unwrap();
                    if sim.held().is_some() {
                        // The held object rides with the base.
                        let m = sim.object_position("mug_used").unwrap();
                        let b = sim.pose().position();
                        assert!((Point2::new(m.x, m.y) - b).norm() < 1e-3);
                        carried += 1;
                    }
                    if p != Progress::Moving {
                        assert_eq!(p, Progress::Arrived);
                        break;
                    }
                }
            }
            Step::Pick(o) => assert_eq!(sim.pick(&o).unwrap(), SkillResult::Done),
            Step::Release(o, p) => {
                assert_eq!(sim.release(&o, &p).unwrap(), SkillResult::Done);
            }
        }
    }
    assert!(carried > 20);
    assert_eq!(sim.held(), None);
    // On the coffee table: z on its top, x/y over its box.
    let table = scene
        .objects()
        .iter()
        .find(|o| o.id == "coffee_table_1")
        .unwrap();
    let tb = table.aabb().unwrap();
    let mug = sim.object_position("mug_used").unwrap();
    let half = 0.1 / 2.0;
    assert!(
        (mug.z - (tb.max.z + half)).abs() < 0.01,
        "mug z {} table top {}",
        mug.z,
        tb.max.z
    );
    assert!(mug.x >= tb.min.x && mug.x <= tb.max.x && mug.y >= tb.min.y && mug.y <= tb.max.y);
    // Other objects did not move.
    let coke = scene.objects().iter().find(|o| o.id == "coke_2").unwrap();
    assert!((sim.object_position("coke_2").unwrap() - coke.center).norm() < 1e-6);
}

#[test]
fn release_needs_the_held_object_and_a_place_in_reach() {
    let scene = scene("kitchen_lounge");
    let mut sim = Sim::new(&scene, SimConfig::default(), Events::none()).unwrap();
    assert!(is_failed(&sim.release("mug_used", "table_1").unwrap()));
    let steps = plan(&scene, PICK_AND_PLACE);
    let Step::Go(path) = &steps[0] else { panic!() };
    drive(&mut sim, path, 300.0);
    assert_eq!(sim.pick("mug_used").unwrap(), SkillResult::Done);
    // The coffee table is ~11 m away.
    let r = sim.release("mug_used", "coffee_table_1").unwrap();
    assert!(is_failed(&r), "{r:?}");
    assert_eq!(sim.held(), Some("mug_used"));
    assert!(is_failed(
        &sim.release("mug_used", "no_such_place").unwrap()
    ));
    // The sink's counter is within reach: releasing there works and it settles on top.
    let r = sim.release("mug_used", "sink_1").unwrap();
    assert_eq!(r, SkillResult::Done);
    let sink = scene
        .objects()
        .iter()
        .find(|o| o.id == "sink_1")
        .unwrap()
        .aabb()
        .unwrap();
    let mug = sim.object_position("mug_used").unwrap();
    assert!((mug.z - (sink.max.z + 0.05)).abs() < 0.01, "{mug}");
}
