//! A scene as the robot found it: objects moved, obstacles added, the robot elsewhere.
#![allow(clippy::unwrap_used, missing_docs)]

use limp_scene_io::{Aabb, Scene, SceneChanges};
use nalgebra::{Point2, Point3};

fn home() -> Scene {
    let path = format!(
        "{}/../../fixtures/scenes/home.json",
        env!("CARGO_MANIFEST_DIR")
    );
    Scene::from_spec_file(std::path::Path::new(&path)).unwrap()
}

#[test]
fn moved_obstacles_vacate_their_cells_and_added_boxes_block_navigation() {
    let scene = home();
    let can = scene
        .objects()
        .iter()
        .find(|o| o.obstacle && o.id == "trash_can_1")
        .unwrap();
    let old = Point2::new(can.center.x, can.center.y);
    assert!(!scene.nav_grid().is_free(old, 0.1));
    let new_center = Point3::new(5.0, 2.0, can.center.z);
    let wall = Aabb {
        min: Point3::new(1.0, 2.5, 0.0),
        max: Point3::new(2.0, 2.7, 1.0),
    };
    let changed = scene
        .with_changes(&SceneChanges {
            moved: vec![("trash_can_1".to_string(), new_center)],
            added: vec![wall],
            robot_at: Some((3.5, 1.5, 1.0)),
        })
        .unwrap();
    let g = changed.nav_grid();
    assert!(g.is_free(old, 0.1), "the old place is free");
    assert!(!changed.nav_grid().is_free(Point2::new(5.0, 2.0), 0.1));
    assert!(!changed.nav_grid().is_free(Point2::new(1.5, 2.6), 0.05));
    assert!(scene.nav_grid().is_free(Point2::new(1.5, 2.6), 0.05));
    let moved = changed
        .objects()
        .iter()
        .find(|o| o.id == "trash_can_1")
        .unwrap();
    assert_eq!(moved.center, new_center);
    assert_eq!(changed.robot().start, Point3::new(3.5, 1.5, 0.0));
    assert_eq!(changed.robot().yaw, 1.0);
    assert_eq!(changed.obstacles().len(), scene.obstacles().len() + 1);
    // Changes add up: a second box gets its own id.
    let twice = changed
        .with_changes(&SceneChanges {
            added: vec![wall],
            ..SceneChanges::default()
        })
        .unwrap();
    assert_eq!(twice.obstacles().len(), scene.obstacles().len() + 2);
}

#[test]
fn changes_that_do_not_fit_are_named() {
    let scene = home();
    let err = scene
        .with_changes(&SceneChanges {
            moved: vec![("unicorn_1".to_string(), Point3::new(1.0, 1.0, 0.0))],
            ..SceneChanges::default()
        })
        .unwrap_err();
    assert!(
        err.to_string().contains("unicorn_1") || format!("{err:?}").contains("unicorn_1"),
        "{err:?}"
    );
    let outside = scene.with_changes(&SceneChanges {
        added: vec![Aabb {
            min: Point3::new(50.0, 50.0, 0.0),
            max: Point3::new(51.0, 51.0, 1.0),
        }],
        ..SceneChanges::default()
    });
    assert!(outside.is_err());
}
