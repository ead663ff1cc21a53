//! Rendering and back-projection agree: mask points lie on their box, and projecting a
//! back-projected point gives its pixel and depth again, for random cameras.
#![allow(clippy::unwrap_used)]

mod common;

use common::{HEIGHT, WIDTH, camera, floor, k, object, shoot, surface_distance};
use limp_perception::{
    DepthView, Intrinsics, RenderBox, back_project, look_at, mask_points, render,
};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use proptest::prelude::*;

#[test]
fn mask_points_lie_on_their_box() {
    let boxes = [
        floor(),
        object(0, 3.0, 1.0, [0.5, 0.4, 0.45]),
        object(1, 3.6, 1.0, [0.3, 0.3, 0.9]),
        object(2, 2.4, 2.0, [1.2, 0.6, 0.75]),
    ];
    let target = Point3::new(3.0, 1.3, 0.4);
    for (i, deg) in [200.0, 250.0, 330.0].into_iter().enumerate() {
        let pose = camera(target, deg, 2.5, 1.3);
        let r = shoot(&boxes, &pose);
        for id in 0..3 {
            let b = &boxes[id as usize + 1];
            let mask = r.mask(id);
            let pts = back_project(&r.depth_view(), &k(), &pose, Some(&mask), 1).unwrap();
            assert!(pts.len() > 200, "view {i}, box {id}: {} points", pts.len());
            let worst = pts
                .iter()
                .map(|p| surface_distance(b, p))
                .fold(0.0, f64::max);
            assert!(worst < 1e-6, "view {i}, box {id}: {worst}");
            // The outlier rule keeps most of a clean mask (it may trim the far end of a
            // top face seen at a grazing angle).
            let kept = mask_points(&r.depth_view(), &k(), &pose, &mask).unwrap();
            assert!(
                kept.len() * 10 >= pts.len() * 9,
                "view {i}, box {id}: {} of {}",
                kept.len(),
                pts.len()
            );
        }
        // Pixels without a box (above the horizon) have no depth and no instance; the
        // floor has depth and no instance.
        assert_eq!(r.instance.len(), WIDTH * HEIGHT);
        assert!(
            r.depth
                .iter()
                .zip(&r.instance)
                .all(|(&d, &i)| d > 0.0 || i == 0)
        );
        assert!(r.depth[..WIDTH].iter().all(|&d| d == 0.0));
        assert!(r.depth[(HEIGHT - 1) * WIDTH..].iter().all(|&d| d > 0.0));
    }
}

/// A rotation from three angles.
fn rotation(a: f64, b: f64, c: f64) -> UnitQuaternion<f64> {
    UnitQuaternion::from_euler_angles(a, b, c)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// back_project then project: the same pixel and depth.
    #[test]
    fn back_projection_inverts_projection(
        w in 1usize..9, h in 1usize..7,
        fx in 50.0..1500.0_f64, fy in 50.0..1500.0_f64,
        cx in -5.0..15.0_f64, cy in -5.0..15.0_f64,
        t in prop::array::uniform3(-20.0..20.0_f64),
        angles in prop::array::uniform3(-3.1..3.1_f64),
        depths in prop::collection::vec(prop_oneof![Just(0.0_f32), Just(f32::NAN), 0.1..30.0_f32], 54),
        stride in 1usize..3,
    ) {
        let d = &depths[..w * h];
        let depth = DepthView::new(w, h, d).unwrap();
        let k = Intrinsics::new(fx, fy, cx, cy).unwrap();
        let pose = Isometry3::from_parts(Translation3::new(t[0], t[1], t[2]), rotation(angles[0], angles[1], angles[2]));
        let pts = back_project(&depth, &k, &pose, None, stride).unwrap();
        let mut expected = Vec::new();
        for v in (0..h).step_by(stride) {
            for u in (0..w).step_by(stride) {
                let z = d[v * w + u];
                if z > 0.0 {
                    expected.push((u, v, z));
                }
            }
        }
        prop_assert_eq!(pts.len(), expected.len());
        for (p, (u, v, z)) in pts.iter().zip(expected) {
            let c = pose.inverse_transform_point(p);
            prop_assert!((c.z - f64::from(z)).abs() < 1e-9 * (1.0 + c.z));
            let (pu, pv) = k.project(&c).unwrap();
            prop_assert!((pu - u as f64).abs() < 1e-7 && (pv - v as f64).abs() < 1e-7, "{} {} vs {} {}", pu, pv, u, v);
        }
    }

    /// A random box seen by a random camera aimed at it: its mask points lie on it.
    #[test]
    fn rendered_points_lie_on_random_boxes(
        c in prop::array::uniform3(-50.0..50.0_f64),
        size in prop::array::uniform3(0.05..2.0_f64),
        eye in prop::array::uniform3(-4.0..4.0_f64),
        f in 40.0..400.0_f64,
    ) {
        let b = RenderBox {
            min: [c[0] - size[0] / 2.0, c[1] - size[1] / 2.0, c[2] - size[2] / 2.0],
            max: [c[0] + size[0] / 2.0, c[1] + size[1] / 2.0, c[2] + size[2] / 2.0],
            instance: Some(0),
            rgb: [1, 2, 3],
        };
        let offset = Vector3::from(eye);
        prop_assume!(offset.norm() > 1.5 * size.iter().copied().fold(0.0, f64::max));
        let centre = Point3::from(c);
        let pose = look_at(centre + offset, centre);
        let k = Intrinsics::new(f, f, 19.5, 14.5).unwrap();
        let r = render(&[b], &k, 40, 30, &pose, 100.0).unwrap();
        let mask = r.mask(0);
        // The centre pixel sees the box.
        prop_assert!(mask[15 * 40 + 20]);
        let pts = back_project(&r.depth_view(), &k, &pose, Some(&mask), 1).unwrap();
        for p in &pts {
            let d = surface_distance(&b, p);
            prop_assert!(d < 1e-6, "{} off the surface at {}", d, p);
        }
    }
}
