//! Property tests: opposite comparators exclude each other, `isbetween` is symmetric in
//! its arguments, moving the whole scene together with the viewer changes nothing, the
//! memoised resolution agrees with the direct reading of the rule (eq. A.3 with
//! graded relations and label ranks), and label
//! normalisation is idempotent.
#![allow(clippy::unwrap_used)]

use limp_crd::label::{normalize, words};
use limp_crd::{
    Comparator, ComparatorConfig, Frame, Grounder, Instance, LabelMatcher, Referent, SemanticMap,
    Verdict, reference,
};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use proptest::prelude::*;

const LABELS: [&str; 6] = ["chair", "red chair", "table", "lamp", "sofa", "couch"];
const NAMES: [&str; 6] = ["chair", "red_chair", "table", "lamp", "couch", "blue_chair"];

fn coord() -> impl Strategy<Value = f64> {
    -5.0..5.0f64
}

fn instance(boxes: bool) -> impl Strategy<Value = (usize, [f64; 3], Option<[f64; 3]>)> {
    let size = if boxes {
        proptest::option::of([0.1..2.0f64, 0.1..2.0, 0.1..2.0]).boxed()
    } else {
        Just(None).boxed()
    };
    (0..LABELS.len(), [coord(), coord(), coord()], size)
}

fn scene(boxes: bool, max: usize) -> impl Strategy<Value = SemanticMap> {
    proptest::collection::vec(instance(boxes), 0..max).prop_map(|v| {
        SemanticMap::new(
            v.into_iter()
                .enumerate()
                .map(|(i, (l, c, s))| {
                    let mut inst =
                        Instance::new(format!("o{i}"), LABELS[l], Point3::new(c[0], c[1], c[2]));
                    inst.size = s.map(|s| Vector3::new(s[0], s[1], s[2]));
                    inst
                })
                .collect(),
        )
    })
}

fn pose() -> impl Strategy<Value = Isometry3<f64>> {
    (
        coord(),
        coord(),
        -1.0..1.0f64,
        -std::f64::consts::PI..std::f64::consts::PI,
    )
        .prop_map(|(x, y, z, yaw)| {
            Isometry3::from_parts(
                Translation3::new(x, y, z),
                UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw),
            )
        })
}

fn comparator() -> impl Strategy<Value = Comparator> {
    proptest::sample::select(Comparator::ALL.to_vec())
}

fn referent() -> impl Strategy<Value = Referent> {
    let leaf = proptest::sample::select(NAMES.to_vec()).prop_map(Referent::named);
    leaf.prop_recursive(3, 12, 2, |inner| {
        (
            proptest::sample::select(NAMES.to_vec()),
            proptest::collection::vec((comparator(), inner.clone(), inner), 0..3),
        )
            .prop_map(|(name, links)| {
                links
                    .into_iter()
                    .fold(Referent::named(name), |r, (c, a, b)| {
                        let args = if c.arity() == 2 { vec![a, b] } else { vec![a] };
                        r.with(c, args)
                    })
            })
    })
}

fn config() -> impl Strategy<Value = ComparatorConfig> {
    proptest::collection::vec(0.0..2.0f64, ComparatorConfig::NAMES.len()).prop_map(|values| {
        let mut c = ComparatorConfig::default();
        for (name, v) in ComparatorConfig::NAMES.iter().zip(values) {
            c.set(name, v).unwrap();
        }
        c
    })
}

fn holds(g: &Grounder<'_>, c: Comparator, x: usize, args: &[usize]) -> bool {
    g.evaluate(c, x, args).unwrap().holds
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn opposite_comparators_exclude_each_other(map in scene(true, 6), pose in pose(), config in config()) {
        for frame in [Frame::Map, Frame::Viewer(pose)] {
            let g = Grounder::new(&map, frame).with_config(config);
            for a in 0..map.len() {
                for b in 0..map.len() {
                    prop_assert!(!(holds(&g, Comparator::IsLeftOf, a, &[b]) && holds(&g, Comparator::IsRightOf, a, &[b])));
                    prop_assert!(!(holds(&g, Comparator::IsInFrontOf, a, &[b]) && holds(&g, Comparator::IsBehind, a, &[b])));
                    prop_assert!(!(holds(&g, Comparator::IsAbove, a, &[b]) && holds(&g, Comparator::IsBelow, a, &[b])));
                    // A directional relation is never its own converse.
                    prop_assert!(!(holds(&g, Comparator::IsLeftOf, a, &[b]) && holds(&g, Comparator::IsLeftOf, b, &[a])));
                    prop_assert!(!(holds(&g, Comparator::IsBehind, a, &[b]) && holds(&g, Comparator::IsBehind, b, &[a])));
                    // isleftof(a, b) iff isrightof(b, a) when both thresholds agree.
                    let same = g.config().isleftof == g.config().isrightof;
                    if same {
                        prop_assert_eq!(holds(&g, Comparator::IsLeftOf, a, &[b]), holds(&g, Comparator::IsRightOf, b, &[a]));
                    }
                    // isnextto is symmetric.
                    prop_assert_eq!(holds(&g, Comparator::IsNextTo, a, &[b]), holds(&g, Comparator::IsNextTo, b, &[a]));
                }
            }
        }
    }

    #[test]
    fn between_is_symmetric_in_its_arguments(map in scene(false, 6), pose in pose(), config in config()) {
        for frame in [Frame::Map, Frame::Viewer(pose)] {
            let g = Grounder::new(&map, frame).with_config(config);
            for a in 0..map.len() {
                for b in 0..map.len() {
                    for c in 0..map.len() {
                        let m1 = g.evaluate(Comparator::IsBetween, a, &[b, c]).unwrap();
                        let m2 = g.evaluate(Comparator::IsBetween, a, &[c, b]).unwrap();
                        prop_assert_eq!(m1, m2);
                    }
                }
            }
        }
    }

    #[test]
    fn moving_scene_and_viewer_together_changes_nothing(
        map in scene(false, 6), pose in pose(), motion in pose(), config in config(),
    ) {
        let moved = SemanticMap::new(map.instances.iter().map(|i| {
            let mut j = i.clone();
            j.center = motion.transform_point(&i.center);
            j
        }).collect());
        let g1 = Grounder::new(&map, Frame::Viewer(pose)).with_config(config);
        let g2 = Grounder::new(&moved, Frame::Viewer(motion * pose)).with_config(config);
        let n = map.len();
        // Distinct instances only, as in resolution (an instance coinciding with itself
        // sits exactly on every zero threshold).
        for c in Comparator::ALL {
            for a in 0..n {
                for b in (0..n).filter(|&b| b != a) {
                    if c.arity() == 1 {
                        let (m1, m2) = (g1.evaluate(c, a, &[b]).unwrap(), g2.evaluate(c, a, &[b]).unwrap());
                        prop_assert_eq!(m1.holds, m2.holds, "{:?} {} {}", c, m1.value, m2.value);
                        prop_assert!((m1.value - m2.value).abs() < 1e-9);
                    } else {
                        for d in (0..n).filter(|&d| d != a && d != b) {
                            let m1 = g1.evaluate(c, a, &[b, d]).unwrap();
                            let m2 = g2.evaluate(c, a, &[b, d]).unwrap();
                            prop_assert_eq!(m1.holds, m2.holds);
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn quarter_turns_of_boxed_scenes_change_nothing(
        map in scene(true, 6), pose in pose(), turns in 0..4u8, shift in [coord(), coord(), coord()],
    ) {
        let yaw = f64::from(turns) * std::f64::consts::FRAC_PI_2;
        let motion = Isometry3::from_parts(
            Translation3::new(shift[0], shift[1], shift[2]),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw),
        );
        let moved = SemanticMap::new(map.instances.iter().map(|i| {
            let mut j = i.clone();
            j.center = motion.transform_point(&i.center);
            j.size = i.size.map(|s| if turns % 2 == 1 { Vector3::new(s.y, s.x, s.z) } else { s });
            j
        }).collect());
        let g1 = Grounder::new(&map, Frame::Viewer(pose));
        let g2 = Grounder::new(&moved, Frame::Viewer(motion * pose));
        for c in Comparator::ALL.into_iter().filter(|c| c.arity() == 1) {
            for a in 0..map.len() {
                for b in 0..map.len() {
                    let (m1, m2) = (g1.evaluate(c, a, &[b]).unwrap(), g2.evaluate(c, a, &[b]).unwrap());
                    prop_assert_eq!(m1.holds, m2.holds, "{:?}", c);
                }
            }
        }
    }

    #[test]
    fn memoised_resolution_agrees_with_the_direct_reading(
        map in scene(true, 9), r in referent(), pose in pose(), graded in any::<bool>(),
    ) {
        let g = Grounder::new(&map, Frame::Viewer(pose)).with_graded(graded);
        let res = g.ground(&r).unwrap();
        prop_assert_eq!(&res.indices, &reference::resolve(&g, &r));
        // The explanation is consistent with the answer.
        let root = res.explanation.root();
        let accepted: Vec<&str> = root.candidates.iter()
            .filter(|c| c.verdict.is_accepted()).map(|c| c.id.as_str()).collect();
        prop_assert_eq!(accepted, res.ids.iter().map(String::as_str).collect::<Vec<_>>());
        for c in &root.candidates {
            match &c.verdict {
                Verdict::Accepted { witnesses }
                | Verdict::Nearest { witnesses }
                | Verdict::Outranked { witnesses, .. } => {
                    prop_assert_eq!(witnesses.len(), r.constraints.len());
                    prop_assert!(witnesses.iter().all(|w| w.measurement.holds && !w.args.contains(&c.id)));
                }
                Verdict::Rejected { constraint, .. } => prop_assert!(*constraint < r.constraints.len()),
            }
        }
        // Empty answers always come with a diagnosis, non-empty ones never.
        prop_assert_eq!(g.diagnose(&res).is_some(), res.is_empty());
    }

    #[test]
    fn chains_are_intersections_at_the_best_rank(map in scene(true, 9), r in referent()) {
        // Strictly (no grading), the candidates that pass a chain are those that pass each
        // of its constraints alone, and the chain keeps the best label rank among them.
        let g = Grounder::new(&map, Frame::Map).with_graded(false);
        let passing = |referent: &Referent| -> Vec<(String, u8)> {
            let res = g.ground(referent).unwrap();
            res.explanation.root().candidates.iter()
                .filter(|c| !matches!(c.verdict, Verdict::Rejected { .. }))
                .map(|c| (c.id.clone(), c.label_match.rank()))
                .collect()
        };
        let mut both = passing(&Referent::named(r.name.clone()));
        for c in &r.constraints {
            let single = passing(&Referent { name: r.name.clone(), constraints: vec![c.clone()] });
            both.retain(|x| single.contains(x));
        }
        let best = both.iter().map(|(_, rank)| *rank).min();
        let expected: Vec<String> =
            both.into_iter().filter(|(_, rank)| Some(*rank) == best).map(|(id, _)| id).collect();
        prop_assert_eq!(g.ground(&r).unwrap().ids, expected);
    }

    #[test]
    fn normalisation_is_idempotent(text in "[A-Za-z _-]{0,30}") {
        let once = normalize(&text);
        prop_assert_eq!(normalize(&once), once.clone());
        prop_assert_eq!(words(&once), words(&text));
    }

    #[test]
    fn normalisation_is_idempotent_on_any_text(text in "\\PC{0,20}") {
        let once = normalize(&text);
        prop_assert_eq!(normalize(&once), once);
    }

    #[test]
    fn matching_is_invariant_under_normalisation(
        q in "[a-z]{1,8}(_[a-z]{1,8}){0,2}s?", l in "[a-z]{1,8}( [a-z]{1,8}){0,2}s?",
    ) {
        let m = LabelMatcher::new();
        prop_assert_eq!(m.matches(&q, &l), m.matches(&normalize(&q), &normalize(&l)));
        prop_assert_eq!(m.matches(&q.to_uppercase(), &l.replace(' ', "_")), m.matches(&q, &l));
        // A referent always matches its own label.
        prop_assert!(m.matches(&l, &l).is_some());
    }
}
