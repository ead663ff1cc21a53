//! Fusion on rendered scenes with seeded depth noise: one box from several frames is one
//! instance with its centre recovered; two same-label boxes side by side stay two; a
//! mask that bleeds onto the wall does not drag the instance; the instance count does
//! not depend on the order of the views.
#![allow(clippy::unwrap_used)]

mod common;

use std::sync::LazyLock;

use common::{add_noise, camera, centre, floor, k, object, shoot, view};
use limp_perception::{
    Fusion, FusionConfig, RenderBox, View, back_project, instance_geometry, mask_points,
};
use nalgebra::Point3;
use proptest::prelude::*;
use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;

const SIGMA: f64 = 0.01;

/// Views of instance 0 from cameras at the given azimuths, 2.2 m away at 1.3 m.
fn views_of(boxes: &[RenderBox], azimuths: &[f64], seed: u64) -> Vec<View> {
    let target = centre(&boxes[1]);
    azimuths
        .iter()
        .enumerate()
        .map(|(i, &deg)| {
            let pose = camera(target, deg, 2.2, 1.3);
            let mut r = shoot(boxes, &pose);
            add_noise(&mut r, SIGMA, seed + i as u64);
            view(&format!("{i:05}"), "cabinet", &r, &pose, 0)
        })
        .collect()
}

fn fuse(views: impl IntoIterator<Item = View>) -> Vec<limp_perception::Instance> {
    let mut f = Fusion::new(FusionConfig::default()).unwrap();
    for v in views {
        f.add(v);
    }
    f.finish()
}

#[test]
fn one_box_from_three_noisy_frames_is_one_instance() {
    let boxes = [floor(), object(0, 2.0, -1.0, [0.5, 0.4, 0.45])];
    // Partial views: each camera sees one or two side faces and the top.
    let views = views_of(&boxes, &[10.0, 130.0, 250.0], 7);
    assert!(views.iter().all(|v| v.points.len() > 1000));
    let mut f = Fusion::new(FusionConfig::default()).unwrap();
    let joined: Vec<Option<usize>> = views.into_iter().map(|v| f.add(v)).collect();
    assert_eq!(joined, [Some(0), Some(0), Some(0)]);
    let all = f.finish();
    assert_eq!(all.len(), 1);
    assert_eq!(all[0].frames(), 3);
    assert_eq!(all[0].label(), "cabinet");
    assert!((all[0].score() - 0.8).abs() < 1e-12);
}

#[test]
fn fused_views_recover_the_centre() {
    let b = object(0, -1.5, 2.0, [0.5, 0.5, 0.9]);
    let boxes = [floor(), b];
    let truth = centre(&b);
    for (azimuths, seed) in [
        (&[45.0, 225.0][..], 1),
        (&[0.0, 120.0, 240.0][..], 2),
        (&[30.0, 120.0, 210.0, 300.0][..], 3),
    ] {
        let all = fuse(views_of(&boxes, azimuths, seed));
        assert_eq!(all.len(), 1, "{azimuths:?}");
        let g = all[0].geometry();
        // The middle of the robust extent is the box centre.
        let error = (g.box_center() - truth).norm();
        assert!(
            error < 0.05,
            "{azimuths:?}: box centre {} is {error:.3} m off",
            g.box_center()
        );
        // The median is right horizontally; the top face, seen from every camera,
        // pulls it up (8-9 cm here).
        let horizontal = (g.center.xy() - truth.xy()).norm();
        assert!(
            horizontal < 0.05,
            "{azimuths:?}: median {} is {horizontal:.3} m off",
            g.center
        );
        assert!(
            (0.0..0.1).contains(&(g.center.z - truth.z)),
            "{azimuths:?}: median {}",
            g.center
        );
        // The robust extent is the box to a few centimetres.
        assert!(
            (g.size() - nalgebra::Vector3::new(0.5, 0.5, 0.9)).amax() < 0.08,
            "{}",
            g.size()
        );
    }
}

#[test]
fn two_same_label_boxes_side_by_side_stay_two() {
    // Chairs 0.45 m wide, centres 0.6 m apart (a 15 cm gap).
    let boxes = [
        floor(),
        object(0, 1.0, 0.0, [0.45, 0.45, 0.8]),
        object(1, 1.0, 0.6, [0.45, 0.45, 0.8]),
    ];
    let target = Point3::new(1.0, 0.3, 0.4);
    let mut views = Vec::new();
    for (i, deg) in [180.0, 150.0, 220.0, 0.0].into_iter().enumerate() {
        let pose = camera(target, deg, 2.5, 1.3);
        let mut r = shoot(&boxes, &pose);
        add_noise(&mut r, SIGMA, 40 + i as u64);
        for id in 0..2 {
            views.push(view(&format!("{i}"), "chair", &r, &pose, id));
        }
    }
    let all = fuse(views);
    assert_eq!(all.len(), 2);
    for b in &boxes[1..] {
        let near: Vec<f64> = all
            .iter()
            .map(|i| (i.geometry().center.xy() - centre(b).xy()).norm())
            .collect();
        // One instance per chair, within 10 cm (partial views bias the median towards
        // the faces seen).
        assert_eq!(near.iter().filter(|&&d| d < 0.1).count(), 1, "{near:?}");
    }
    assert!(all.iter().all(|i| i.frames() == 4));
}

#[test]
fn a_mask_bleeding_onto_the_wall_behind_keeps_its_centre() {
    // A box 2 m in front of a wall; the camera looks at it along -x.
    let b = object(0, 2.0, 0.0, [0.5, 0.5, 0.6]);
    let wall = RenderBox {
        min: [-0.25, -5.0, 0.0],
        max: [-0.05, 5.0, 3.0],
        instance: None,
        rgb: [230, 230, 230],
    };
    let boxes = [floor(), b, wall];
    let pose = camera(centre(&b), 0.0, 2.2, 1.3);
    let mut r = shoot(&boxes, &pose);
    add_noise(&mut r, SIGMA, 99);
    let clean = r.mask(0);
    let n = clean.iter().filter(|&&m| m).count();
    // Bleed: wall pixels next to the box (nearest first by column distance to the mask)
    // until they are 20% of the mask.
    let w = r.width;
    let mut bled = clean.clone();
    let mut wall_pixels: Vec<(usize, usize)> = Vec::new();
    for (i, _) in r
        .instance
        .iter()
        .enumerate()
        .filter(|&(i, &id)| id == 0 && r.depth[i] > 3.5)
    {
        let (u, v) = (i % w, i / w);
        let row = &clean[v * w..(v + 1) * w];
        if let Some(gap) = row
            .iter()
            .enumerate()
            .filter(|(_, m)| **m)
            .map(|(c, _)| c.abs_diff(u))
            .min()
        {
            wall_pixels.push((gap, i));
        }
    }
    wall_pixels.sort_unstable();
    let extra = n / 4; // 20% of the bled mask
    assert!(wall_pixels.len() >= extra);
    for &(_, i) in &wall_pixels[..extra] {
        bled[i] = true;
    }
    let depth = r.depth_view();
    let truth = instance_geometry(&mask_points(&depth, &k(), &pose, &clean).unwrap()).unwrap();
    let robust = instance_geometry(&mask_points(&depth, &k(), &pose, &bled).unwrap()).unwrap();
    let naive =
        instance_geometry(&back_project(&depth, &k(), &pose, Some(&bled), 1).unwrap()).unwrap();
    let off = (robust.center - truth.center).norm();
    let naive_off = (naive.center - truth.center).norm();
    assert!(off < 0.05, "{off}");
    // Without the rule the wall drags the centre (the median is robust, but 20% of
    // the points 2 m away still move it) and stretches the extent to the wall.
    assert!(naive_off > 0.05, "{naive_off}");
    assert!(robust.size().x < 0.7, "{}", robust.size());
    assert!(naive.size().x > 1.5, "{}", naive.size());
}

/// Twelve views of four objects (two of them same-label neighbours) from three frames.
static SCENE_VIEWS: LazyLock<Vec<View>> = LazyLock::new(|| {
    let boxes = [
        floor(),
        object(0, 0.0, 0.0, [0.45, 0.45, 0.8]),
        object(1, 0.0, 0.7, [0.45, 0.45, 0.8]),
        object(2, 0.8, -0.6, [0.9, 0.5, 0.4]),
        object(3, -0.5, -0.9, [0.3, 0.3, 1.0]),
    ];
    let labels = ["chair", "chair", "table", "lamp"];
    let target = Point3::new(0.1, 0.0, 0.4);
    let mut views = Vec::new();
    for (i, deg) in [200.0, 280.0, 340.0].into_iter().enumerate() {
        let pose = camera(target, deg, 3.0, 1.4);
        let mut r = shoot(&boxes, &pose);
        add_noise(&mut r, SIGMA, 500 + i as u64);
        for (id, label) in labels.iter().enumerate() {
            views.push(view(&format!("{i}"), label, &r, &pose, id as u32));
        }
    }
    views
});

#[test]
fn the_scene_fuses_to_four_instances() {
    let all = fuse(SCENE_VIEWS.iter().cloned());
    let labels: Vec<&str> = all.iter().map(|i| i.label()).collect();
    assert_eq!(labels, ["chair", "chair", "lamp", "table"]);
    assert!(
        all.iter().all(|i| i.frames() == 3),
        "{:?}",
        all.iter().map(|i| i.frames()).collect::<Vec<_>>()
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(8))]

    /// The instance count does not depend on the order of the views.
    #[test]
    fn instance_count_is_order_independent(seed in any::<u64>()) {
        let mut views = SCENE_VIEWS.clone();
        views.shuffle(&mut ChaCha8Rng::seed_from_u64(seed));
        let all = fuse(views);
        prop_assert_eq!(all.len(), 4);
    }
}
