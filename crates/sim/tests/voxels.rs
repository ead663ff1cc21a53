//! Scenes read from point clouds have only voxels: the band's occupied cells become a
//! voxel collider that blocks the base. Fixture scenes (boxes only) need none.
#![allow(clippy::unwrap_used)]

mod common;

use common::{drive, scene};
use limp_scene_io::{Scene, SceneSpec};
use limp_sim::{Events, Progress, Sim, SimConfig};
use nalgebra::Point2;

fn cloud_scene() -> Scene {
    let spec = SceneSpec::from_json(
        r#"{ "name": "cloud", "bounds": {"min": [0, 0, 0], "max": [4, 3, 2]}, "resolution": 0.1,
          "robot": {"start": [1.0, 1.5, 0.0], "radius": 0.3, "height": 0.8},
          "objects": [{"id": "mug_1", "label": "mug", "center": [3.0, 1.5, 0.8], "obstacle": false}] }"#,
    )
    .unwrap();
    let mut points = Vec::new();
    // A wall at x = 3.95, up to 1 m.
    for j in 0..60 {
        for k in 0..20 {
            points.push([
                3.95,
                0.025 + 0.05 * f64::from(j),
                0.025 + 0.05 * f64::from(k),
            ]);
        }
    }
    Scene::from_points(&spec, &points).unwrap()
}

#[test]
fn voxel_wall_blocks_the_base() {
    let scene = cloud_scene();
    let cfg = SimConfig::default();
    let mut sim = Sim::new(&scene, cfg.clone(), Events::none()).unwrap();
    // 30 columns, 8 cells of the 0.8 m band each.
    assert_eq!(sim.voxel_collider_cells(), 30 * 8);
    let got = drive(
        &mut sim,
        &[Point2::new(1.0, 1.5), Point2::new(3.9, 1.5)],
        60.0,
    );
    assert!(
        matches!(got, Progress::Blocked(ref why) if why.contains("voxels")),
        "{got:?}"
    );
    let max_x = sim
        .trace()
        .poses
        .iter()
        .map(|t| t.pose.x)
        .fold(0.0, f64::max);
    assert!(
        max_x <= 3.9 - (0.3 - cfg.collision_margin) + 1e-6,
        "{max_x}"
    );
    assert!(max_x > 3.0, "stopped early at {max_x}");
}

#[test]
fn fixture_scenes_need_no_voxel_collider() {
    for name in [
        "home",
        "apartment",
        "kitchen_lounge",
        "lab_lounge",
        "office_floor",
    ] {
        let sim = Sim::new(&scene(name), SimConfig::default(), Events::none()).unwrap();
        assert_eq!(sim.voxel_collider_cells(), 0, "{name}");
    }
}
