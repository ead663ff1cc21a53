//! Hand-computed geometry for every comparator, boundaries exactly at the default
//! thresholds, in the map frame and in rotated viewer frames.
#![allow(clippy::unwrap_used)]

use limp_crd::{
    Comparator, ComparatorConfig, Detail, FootprintTest as Footprint, Frame, Grounder, Instance,
    NextToBasis, SemanticMap,
};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use std::f64::consts::FRAC_PI_2;

use Comparator::*;

fn point(id: &str, x: f64, y: f64, z: f64) -> Instance {
    Instance::new(id, id, Point3::new(x, y, z))
}

fn boxed(id: &str, c: [f64; 3], size: [f64; 3]) -> Instance {
    Instance::new(id, id, Point3::new(c[0], c[1], c[2]))
        .with_size(Vector3::new(size[0], size[1], size[2]))
}

/// Evaluates `comparator(a; rest...)` on a two- or three-instance map in `frame`.
fn eval(frame: Frame, comparator: Comparator, instances: Vec<Instance>) -> limp_crd::Measurement {
    let map = SemanticMap::new(instances);
    let g = Grounder::new(&map, frame);
    let args: Vec<usize> = (1..map.len()).collect();
    g.evaluate(comparator, 0, &args).unwrap()
}

fn holds(comparator: Comparator, instances: Vec<Instance>) -> bool {
    eval(Frame::Map, comparator, instances).holds
}

#[test]
fn left_and_right_are_strict_at_the_threshold() {
    let b = || point("b", 0.0, 0.0, 0.0);
    assert!(holds(IsLeftOf, vec![point("a", 0.0, 0.5, 0.0), b()]));
    let m = eval(Frame::Map, IsLeftOf, vec![point("a", 0.0, 0.1, 0.0), b()]);
    assert_eq!(
        (m.value, m.threshold, m.holds),
        (0.1, 0.1, false),
        "exactly 0.1 m is not more than 0.1 m"
    );
    assert!(holds(IsLeftOf, vec![point("a", 0.0, 0.1 + 1e-9, 0.0), b()]));
    assert!(!holds(IsLeftOf, vec![point("a", 5.0, -0.5, 0.0), b()]));

    assert!(holds(IsRightOf, vec![point("a", 0.0, -0.5, 0.0), b()]));
    let m = eval(Frame::Map, IsRightOf, vec![point("a", 0.0, -0.1, 0.0), b()]);
    assert_eq!((m.value, m.holds), (0.1, false));
    assert!(holds(
        IsRightOf,
        vec![point("a", 0.0, -0.1 - 1e-9, 0.0), b()]
    ));
    assert!(!holds(IsRightOf, vec![point("a", 0.0, 0.5, 0.0), b()]));
    // Height does not matter, nor depth within the range.
    assert!(holds(IsLeftOf, vec![point("a", -1.5, 0.5, 2.0), b()]));
}

#[test]
fn directional_comparators_hold_only_within_their_range() {
    let b = || boxed("b", [0.0, 0.0, 0.0], [1.0, 1.0, 1.0]);
    // Points: the gap is the planar distance from the point to b's box.
    let m = eval(Frame::Map, IsLeftOf, vec![point("a", 0.0, 2.5, 0.0), b()]);
    assert_eq!(
        m.detail,
        Detail::Axis {
            gap: 2.0,
            range: 2.0
        }
    );
    assert!(m.holds, "a gap of exactly the range holds");
    let m = eval(
        Frame::Map,
        IsLeftOf,
        vec![point("a", 0.0, 2.5 + 1e-9, 0.0), b()],
    );
    assert!(!m.holds);
    assert!((m.shortfall() - 1e-9).abs() < 1e-12, "{}", m.shortfall());
    // Boxes: 1.2 m behind the edge and 1.6 m aside is a 2.0 m planar gap (3-4-5).
    let a = || boxed("a", [-1.8, 2.2, 0.0], [0.2, 0.2, 0.2]);
    let m = eval(Frame::Map, IsLeftOf, vec![a(), b()]);
    assert!((m.value - 2.2).abs() < 1e-12);
    let Detail::Axis { gap, .. } = m.detail else {
        panic!("{:?}", m.detail)
    };
    assert!((gap - 2.0).abs() < 1e-9, "{gap}");
    // The chair 7.8 m along the axis is left of the desk but out of range.
    assert!(!holds(IsLeftOf, vec![point("a", 0.0, 8.3, 0.0), b()]));
    // The range is configurable.
    let map = SemanticMap::new(vec![point("a", 0.0, 8.3, 0.0), b()]);
    let config = ComparatorConfig {
        direction_range: 8.0,
        ..ComparatorConfig::default()
    };
    let g = Grounder::new(&map, Frame::Map).with_config(config);
    assert!(g.evaluate(IsLeftOf, 0, &[1]).unwrap().holds);
    // The offset still has to be there: a box right beside is within range, not left.
    assert!(!holds(IsRightOf, vec![point("a", 0.0, 1.0, 0.0), b()]));
}

#[test]
fn front_and_behind_are_strict_at_the_threshold() {
    let b = || point("b", 0.0, 0.0, 0.0);
    assert!(holds(IsInFrontOf, vec![point("a", -0.5, 0.0, 0.0), b()]));
    let m = eval(
        Frame::Map,
        IsInFrontOf,
        vec![point("a", -0.1, 0.0, 0.0), b()],
    );
    assert_eq!((m.value, m.holds), (0.1, false));
    assert!(holds(
        IsInFrontOf,
        vec![point("a", -0.1 - 1e-9, 1.5, 0.0), b()]
    ));
    assert!(!holds(IsInFrontOf, vec![point("a", 0.5, 0.0, 0.0), b()]));

    assert!(holds(IsBehind, vec![point("a", 0.25, 0.0, 0.0), b()]));
    let m = eval(Frame::Map, IsBehind, vec![point("a", 0.1, 0.0, 0.0), b()]);
    assert_eq!((m.value, m.holds), (0.1, false));
    assert!(holds(IsBehind, vec![point("a", 0.1 + 1e-9, 0.0, 0.0), b()]));
    assert!(!holds(IsBehind, vec![point("a", -0.25, 0.0, 0.0), b()]));
}

#[test]
fn between_is_a_true_point_to_segment_distance() {
    let ends = || vec![point("b", 0.0, 0.0, 0.0), point("c", 4.0, 0.0, 0.0)];
    let with = |a: Instance| {
        let mut v = vec![a];
        v.extend(ends());
        eval(Frame::Map, IsBetween, v)
    };
    // Exactly 1.0 m from the middle of the segment: within t (inclusive).
    let m = with(point("a", 2.0, 1.0, 0.0));
    assert!(m.holds);
    assert_eq!(m.value, 1.0);
    assert_eq!(
        m.detail,
        Detail::Between {
            projection: Some(0.5),
            segment_length: 4.0
        }
    );
    assert!(!with(point("a", 2.0, 1.0 + 1e-9, 0.0)).holds);
    assert!(with(point("a", 2.0, 0.0, 0.0)).holds);
    assert!(with(point("a", 3.0, 0.0, -0.75)).holds, "distance is 3-D");
    // Projection at the ends of the closed segment still counts.
    assert!(with(point("a", 0.0, 0.5, 0.0)).holds);
    assert!(with(point("a", 4.0, 0.0, 0.5)).holds);
    // On the line but beyond an end: a cross-product "distance" would be 0 here.
    let m = with(point("a", -0.5, 0.0, 0.0));
    assert!(!m.holds);
    assert_eq!(m.value, 0.5, "distance to the nearest end, not to the line");
    assert_eq!(
        m.detail,
        Detail::Between {
            projection: Some(-0.125),
            segment_length: 4.0
        }
    );
    let m = with(point("a", 5.0, 0.5, 0.0));
    assert!(!m.holds);
    assert_eq!(
        m.detail,
        Detail::Between {
            projection: Some(1.25),
            segment_length: 4.0
        }
    );
    // A slanted segment (3-4-5 triangle): 0.5 m off its middle, perpendicular.
    let m = eval(
        Frame::Map,
        IsBetween,
        vec![
            point("a", 1.5 + 0.4, 2.0 - 0.3, 0.0),
            point("b", 0.0, 0.0, 0.0),
            point("c", 3.0, 4.0, 0.0),
        ],
    );
    assert!(m.holds);
    assert!((m.value - 0.5).abs() < 1e-12, "{}", m.value);
}

#[test]
fn between_a_degenerate_segment_never_holds() {
    let m = eval(
        Frame::Map,
        IsBetween,
        vec![
            point("a", 1.0, 0.0, 0.0),
            point("b", 1.0, 0.0, 0.0),
            point("c", 1.0, 0.0, 0.0),
        ],
    );
    assert!(!m.holds);
    assert_eq!(
        m.detail,
        Detail::Between {
            projection: None,
            segment_length: 0.0
        }
    );
}

#[test]
fn above_needs_height_and_footprint() {
    // Table top centred at the origin, 2 m × 1 m; grown by 0.1 m: |x| ≤ 1.1, |y| ≤ 0.6.
    let table = || boxed("table", [0.0, 0.0, 0.0], [2.0, 1.0, 0.8]);
    assert!(holds(IsAbove, vec![point("mug", 0.5, 0.2, 0.45), table()]));
    // Exactly at the grown edge: over the footprint (inclusive).
    assert!(holds(IsAbove, vec![point("mug", 1.1, 0.6, 0.45), table()]));
    let m = eval(
        Frame::Map,
        IsAbove,
        vec![point("mug", 1.6, 0.0, 0.45), table()],
    );
    assert!(
        !m.holds,
        "a mug on the counter beside the table is higher, but not above it"
    );
    match m.detail {
        Detail::Vertical {
            footprint: Footprint::Box { outside_by, margin },
        } => {
            assert!((outside_by - 0.5).abs() < 1e-12);
            assert_eq!(margin, 0.1);
        }
        other => panic!("{other:?}"),
    }
    assert!(!holds(
        IsAbove,
        vec![point("mug", 1.1 + 1e-9, 0.0, 0.45), table()]
    ));
    // Height: strictly more than 0.05 m.
    let m = eval(
        Frame::Map,
        IsAbove,
        vec![point("mug", 0.0, 0.0, 0.05), table()],
    );
    assert_eq!((m.value, m.holds), (0.05, false));
    assert!(holds(
        IsAbove,
        vec![point("mug", 0.0, 0.0, 0.05 + 1e-9), table()]
    ));
    assert!(!holds(IsAbove, vec![point("mug", 0.0, 0.0, -0.5), table()]));
}

#[test]
fn above_without_a_box_uses_planar_distance() {
    let lamp = || point("lamp", 0.0, 0.0, 0.0);
    let m = eval(Frame::Map, IsAbove, vec![point("a", 0.5, 0.0, 1.0), lamp()]);
    assert!(
        m.holds,
        "planar distance exactly 0.5 m is within the default"
    );
    assert_eq!(
        m.detail,
        Detail::Vertical {
            footprint: Footprint::Radius {
                planar_distance: 0.5,
                limit: 0.5
            }
        }
    );
    assert!(!holds(
        IsAbove,
        vec![point("a", 0.5 + 1e-9, 0.0, 1.0), lamp()]
    ));
    assert!(holds(IsAbove, vec![point("a", 0.0, -0.5, 1.0), lamp()]));
    // The subject's own box does not matter, only the argument's.
    let mut a = boxed("a", [0.0, 0.7, 1.0], [3.0, 3.0, 0.1]);
    assert!(!holds(IsAbove, vec![a.clone(), lamp()]));
    a.size = None;
    assert!(!holds(IsAbove, vec![a, lamp()]));
}

#[test]
fn below_needs_depth_and_the_arguments_footprint() {
    let desk = || boxed("desk", [0.0, 0.0, 0.75], [1.2, 0.6, 0.05]);
    assert!(holds(IsBelow, vec![point("bin", 0.3, 0.1, 0.2), desk()]));
    assert!(
        !holds(IsBelow, vec![point("bin", 1.0, 0.1, 0.2), desk()]),
        "beside the desk"
    );
    assert!(
        !holds(IsBelow, vec![point("lamp", 0.0, 0.0, 1.5), desk()]),
        "above the desk"
    );
    let m = eval(
        Frame::Map,
        IsBelow,
        vec![point("a", 0.0, 0.0, -0.05), point("b", 0.0, 0.0, 0.0)],
    );
    assert_eq!((m.value, m.holds), (0.05, false));
    assert!(holds(
        IsBelow,
        vec![
            point("a", 0.0, 0.0, -0.05 - 1e-9),
            point("b", 0.0, 0.0, 0.0)
        ]
    ));
}

#[test]
fn next_to_uses_box_gaps() {
    let a = || boxed("a", [0.0, 0.0, 0.0], [1.0, 1.0, 1.0]);
    let m = eval(
        Frame::Map,
        IsNextTo,
        vec![a(), boxed("b", [1.5, 0.0, 0.0], [1.0, 1.0, 1.0])],
    );
    assert_eq!(
        (m.value, m.threshold, m.holds),
        (0.5, 0.5, true),
        "gap exactly 0.5 m"
    );
    assert_eq!(
        m.detail,
        Detail::NextTo {
            basis: NextToBasis::BoxGap
        }
    );
    let m = eval(
        Frame::Map,
        IsNextTo,
        vec![a(), boxed("b", [2.0, 0.0, 0.0], [1.0, 1.0, 1.0])],
    );
    assert_eq!((m.value, m.holds), (1.0, false));
    let m = eval(
        Frame::Map,
        IsNextTo,
        vec![a(), boxed("b", [1.5, 1.5, 0.0], [1.0, 1.0, 1.0])],
    );
    assert!(!m.holds, "diagonal gap is Euclidean: {}", m.value);
    assert!((m.value - 0.5f64.hypot(0.5)).abs() < 1e-12);
    let m = eval(
        Frame::Map,
        IsNextTo,
        vec![a(), boxed("b", [0.2, 0.0, 0.0], [1.0, 1.0, 1.0])],
    );
    assert_eq!((m.value, m.holds), (0.0, true), "overlapping boxes");
    // A long sofa: its far end is next to the lamp although the centres are 1.4 m apart.
    let sofa = boxed("sofa", [0.0, 0.0, 0.4], [2.4, 0.9, 0.8]);
    let lamp = boxed("lamp", [1.4, 0.0, 0.4], [0.3, 0.3, 0.8]);
    assert!(holds(IsNextTo, vec![sofa, lamp]));
}

#[test]
fn next_to_without_boxes() {
    // One box: distance from the other centre to it, against the box-gap threshold.
    let m = eval(
        Frame::Map,
        IsNextTo,
        vec![point("p", 1.0, 0.0, 0.0), boxed("b", [0.0; 3], [1.0; 3])],
    );
    assert_eq!((m.value, m.holds), (0.5, true));
    assert_eq!(
        m.detail,
        Detail::NextTo {
            basis: NextToBasis::PointToBox
        }
    );
    assert!(!holds(
        IsNextTo,
        vec![boxed("b", [0.0; 3], [1.0; 3]), point("p", 1.25, 0.0, 0.0)]
    ));
    // No box: centre distance ≤ 1.0 m.
    let m = eval(
        Frame::Map,
        IsNextTo,
        vec![point("a", 0.0, 0.0, 0.0), point("b", 0.0, 1.0, 0.0)],
    );
    assert_eq!((m.value, m.threshold, m.holds), (1.0, 1.0, true));
    assert_eq!(
        m.detail,
        Detail::NextTo {
            basis: NextToBasis::CenterDistance
        }
    );
    assert!(!holds(
        IsNextTo,
        vec![point("a", 0.0, 0.0, 0.0), point("b", 0.0, 1.0 + 1e-9, 0.0)]
    ));
}

fn yawed(x: f64, y: f64, yaw: f64) -> Frame {
    Frame::Viewer(Isometry3::from_parts(
        Translation3::new(x, y, 0.0),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw),
    ))
}

#[test]
fn viewer_frame_reads_directions_from_the_robot() {
    // The robot stands at (5, 5) facing map +y: its left is map -x, its front map +y.
    let viewer = yawed(5.0, 5.0, FRAC_PI_2);
    let west = || point("west", 4.0, 6.0, 0.0);
    let east = || point("east", 6.0, 6.0, 0.0);
    assert!(eval(viewer, IsLeftOf, vec![west(), east()]).holds);
    assert!(eval(viewer, IsRightOf, vec![east(), west()]).holds);
    assert!(!eval(viewer, IsInFrontOf, vec![west(), east()]).holds);
    // In the map frame the same pair is side by side in y, and west is in front (smaller x).
    assert!(!eval(Frame::Map, IsLeftOf, vec![west(), east()]).holds);
    assert!(!eval(Frame::Map, IsRightOf, vec![west(), east()]).holds);
    assert!(eval(Frame::Map, IsInFrontOf, vec![west(), east()]).holds);
    // Near means a smaller viewer x: the nearer object is in front of the farther one.
    let near = || point("near", 5.0, 7.0, 0.0);
    let far = || point("far", 5.0, 9.0, 0.0);
    assert!(eval(viewer, IsInFrontOf, vec![near(), far()]).holds);
    assert!(eval(viewer, IsBehind, vec![far(), near()]).holds);
    let m = eval(viewer, IsBehind, vec![far(), near()]);
    assert!((m.value - 2.0).abs() < 1e-12);
}

#[test]
fn viewer_facing_backwards_swaps_left_and_right() {
    let viewer = yawed(0.0, 0.0, std::f64::consts::PI);
    let a = || point("a", 0.0, 1.0, 0.0);
    let b = || point("b", 0.0, -1.0, 0.0);
    assert!(eval(Frame::Map, IsLeftOf, vec![a(), b()]).holds);
    assert!(eval(viewer, IsRightOf, vec![a(), b()]).holds);
    assert!(!eval(viewer, IsLeftOf, vec![a(), b()]).holds);
}

#[test]
fn default_viewer_is_the_map_frame() {
    let a = || point("a", 0.0, 0.5, 0.0);
    let b = || point("b", 0.0, 0.0, 0.0);
    assert_eq!(
        eval(Frame::default(), IsLeftOf, vec![a(), b()]),
        eval(Frame::Map, IsLeftOf, vec![a(), b()])
    );
}

#[test]
fn vertical_and_box_tests_in_a_yawed_viewer_frame() {
    // Box tests use the map-frame boxes; height is the same in an upright viewer frame.
    let viewer = yawed(3.0, -2.0, 1.0);
    let table = || boxed("table", [0.0, 0.0, 0.4], [2.0, 1.0, 0.8]);
    assert!(eval(viewer, IsAbove, vec![point("mug", 0.9, 0.4, 0.85), table()]).holds);
    assert!(!eval(viewer, IsAbove, vec![point("mug", 0.4, 0.9, 0.85), table()]).holds);
    let a = boxed("a", [0.0, 0.0, 0.0], [1.0, 1.0, 1.0]);
    let b = boxed("b", [1.4, 0.0, 0.0], [1.0, 1.0, 1.0]);
    assert!(eval(viewer, IsNextTo, vec![a, b]).holds);
}

#[test]
fn thresholds_are_configurable() {
    let map = SemanticMap::new(vec![point("a", 0.0, 0.15, 0.0), point("b", 0.0, 0.0, 0.0)]);
    let mut config = ComparatorConfig::default();
    assert!(
        Grounder::new(&map, Frame::Map)
            .evaluate(IsLeftOf, 0, &[1])
            .unwrap()
            .holds
    );
    config.set("isleftof", 0.2).unwrap();
    let g = Grounder::new(&map, Frame::Map).with_config(config);
    let m = g.evaluate(IsLeftOf, 0, &[1]).unwrap();
    assert_eq!((m.threshold, m.holds), (0.2, false));
}

#[test]
fn wrong_argument_count_is_none() {
    let map = SemanticMap::new(vec![point("a", 0.0, 0.0, 0.0), point("b", 1.0, 0.0, 0.0)]);
    let g = Grounder::new(&map, Frame::Map);
    assert!(g.evaluate(IsBetween, 0, &[1]).is_none());
    assert!(g.evaluate(IsLeftOf, 0, &[1, 1]).is_none());
    assert!(g.evaluate(IsLeftOf, 0, &[7]).is_none());
}

#[test]
fn shortfall_is_the_distance_to_satisfaction() {
    let m = |a: Instance, rest: Vec<Instance>, c| {
        let mut v = vec![a];
        v.extend(rest);
        eval(Frame::Map, c, v)
    };
    let ends = || vec![point("b", 0.0, 0.0, 0.0), point("c", 4.0, 0.0, 0.0)];
    // 3 m off the middle of the segment: 2 m outside the 1 m cylinder.
    assert!((m(point("a", 2.0, 3.0, 0.0), ends(), IsBetween).shortfall() - 2.0).abs() < 1e-12);
    // 0.5 m beyond the end, 0.5 m off the axis (inside the radius): 0.5 m.
    assert!((m(point("a", 4.5, 0.5, 0.0), ends(), IsBetween).shortfall() - 0.5).abs() < 1e-12);
    // 3 m beyond the end, 4 m off the axis: hypot(3, 3).
    let s = m(point("a", 7.0, 4.0, 0.0), ends(), IsBetween).shortfall();
    assert!((s - 18f64.sqrt()).abs() < 1e-12, "{s}");
    assert_eq!(
        m(point("a", 2.0, 0.5, 0.0), ends(), IsBetween).shortfall(),
        0.0
    );
    // Axis: how much further to go.
    let s = m(
        point("a", 0.0, -0.4, 0.0),
        vec![point("b", 0.0, 0.0, 0.0)],
        IsLeftOf,
    )
    .shortfall();
    assert!((s - 0.5).abs() < 1e-12);
    assert_eq!(
        m(
            point("a", 0.0, 0.4, 0.0),
            vec![point("b", 0.0, 0.0, 0.0)],
            IsLeftOf
        )
        .shortfall(),
        0.0
    );
    // Vertical: 0.3 m too low and 0.4 m outside the planar radius -> 0.5 m.
    let s = m(
        point("a", 0.9, 0.0, -0.25),
        vec![point("b", 0.0, 0.0, 0.0)],
        IsAbove,
    )
    .shortfall();
    assert!((s - 0.5).abs() < 1e-12, "{s}");
}
