//! Resolution of nested and chained descriptors on hand-built scenes, with explanations
//! and errors.
#![allow(clippy::unwrap_used)]

use limp_crd::{
    Comparator, Error, Frame, Grounder, Instance, LabelMatch, Referent, Rejection, SemanticMap,
    Verdict, parse_referent, reference,
};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};

fn inst(id: &str, label: &str, x: f64, y: f64, z: f64) -> Instance {
    Instance::new(id, label, Point3::new(x, y, z))
}

/// The seed's example scene: "the brown bag between the television and the kettle on the
/// left of the green seat". Map frame; the viewer stands at the origin facing +x.
fn kitchen() -> SemanticMap {
    SemanticMap::new(vec![
        inst("tv_1", "Television", 0.0, 0.0, 1.0),
        inst("kettle_1", "kettle", 4.0, 2.0, 1.0),
        inst("kettle_2", "kettle", 4.0, -3.0, 1.0),
        inst("seat_1", "green seat", 4.0, 0.0, 0.5),
        inst("seat_2", "red seat", 4.0, -5.0, 0.5),
        inst("bag_1", "brown bag", 2.0, 1.0, 0.5),
        inst("bag_2", "brown bag", 2.0, -1.5, 0.5),
        inst("bag_3", "brown bag", 9.0, 9.0, 0.5),
        inst("sink_1", "sink", 5.0, 3.0, 0.9),
    ])
}

fn ids(map: &SemanticMap, crd: &str) -> Vec<String> {
    let r = parse_referent(crd).unwrap();
    let g = Grounder::new(map, Frame::Map);
    let got = g.ground(&r).unwrap();
    // The memoised set-based resolution agrees with the direct reading of eq. A.3.
    assert_eq!(got.indices, reference::resolve(&g, &r), "{crd}");
    got.ids
}

#[test]
fn plain_names_resolve_to_every_labelled_instance() {
    let map = kitchen();
    assert_eq!(ids(&map, "brown_bag"), ["bag_1", "bag_2", "bag_3"]);
    assert_eq!(ids(&map, "bags"), ["bag_1", "bag_2", "bag_3"]);
    assert_eq!(ids(&map, "seat"), ["seat_1", "seat_2"]);
    assert_eq!(ids(&map, "green_seat"), ["seat_1"]);
    assert_eq!(ids(&map, "tv"), ["tv_1"]);
}

#[test]
fn the_seed_example_resolves_through_nesting() {
    let map = kitchen();
    assert_eq!(ids(&map, "kettle::isleftof(green_seat)"), ["kettle_1"]);
    assert_eq!(
        ids(&map, "kettle::isleftof(seat)"),
        ["kettle_1", "kettle_2"]
    );
    assert_eq!(
        ids(
            &map,
            "brown_bag::isbetween(television,kettle::isleftof(green_seat))"
        ),
        ["bag_1"]
    );
    assert_eq!(
        ids(
            &map,
            "brown_bag::isbetween(kettle::isleftof(green_seat),television)"
        ),
        ["bag_1"]
    );
    // "seat" alone also admits kettle_2 (left of the red seat), which bag_2 is between.
    assert_eq!(
        ids(
            &map,
            "brown_bag::isbetween(television,kettle::isleftof(seat))"
        ),
        ["bag_1", "bag_2"]
    );
}

#[test]
fn chains_require_every_constraint() {
    let map = kitchen();
    assert_eq!(
        ids(&map, "brown_bag::isinfrontof(kettle)"),
        ["bag_1", "bag_2"]
    );
    assert_eq!(
        ids(&map, "brown_bag::isleftof(seat_thing)"),
        Vec::<String>::new()
    );
    // bag_3 at (9, 9) is left of the seat but 10 m away, beyond the directional range;
    // bag_1's 2.24 m gap is over the 2 m range, inside the tolerance band of a singular
    // name: the nearest match.
    assert_eq!(ids(&map, "brown_bag::isleftof(green_seat)"), ["bag_1"]);
    assert_eq!(
        ids(&map, "brown_bag::isleftof(green_seat)::isinfrontof(kettle)"),
        ["bag_1"]
    );
    assert_eq!(
        ids(&map, "brown_bag::isinfrontof(kettle)::isleftof(green_seat)"),
        ["bag_1"]
    );
    assert_eq!(
        ids(
            &map,
            "brown_bag::isrightof(green_seat)::isinfrontof(kettle)"
        ),
        ["bag_2"]
    );
}

#[test]
fn three_levels_of_nesting() {
    let map = kitchen();
    // sink → kettle behind a bag that is left of a seat → ...
    let crd = "sink::isbehind(kettle::isleftof(seat::isbehind(brown_bag::isleftof(green_seat))))";
    assert_eq!(ids(&map, crd), ["sink_1"]);
    let crd = "sink::isbehind(kettle::isleftof(seat::isbehind(brown_bag::isbehind(sink))))";
    assert_eq!(ids(&map, crd), Vec::<String>::new());
}

#[test]
fn an_instance_is_not_compared_with_itself() {
    let chairs = SemanticMap::new(vec![inst("c1", "chair", 0.0, 0.0, 0.0)]);
    assert_eq!(ids(&chairs, "chair::isnextto(chair)"), Vec::<String>::new());
    let chairs = SemanticMap::new(vec![
        inst("c1", "chair", 0.0, 0.0, 0.0),
        inst("c2", "chair", 0.5, 0.0, 0.0),
    ]);
    assert_eq!(ids(&chairs, "chair::isnextto(chair)"), ["c1", "c2"]);
    // isbetween needs two distinct argument instances, both other than the candidate.
    let row = SemanticMap::new(vec![
        inst("c1", "chair", 0.0, 0.0, 0.0),
        inst("c2", "chair", 1.0, 0.0, 0.0),
        inst("c3", "chair", 2.0, 0.0, 0.0),
    ]);
    assert_eq!(ids(&row, "chair::isbetween(chair,chair)"), ["c2"]);
}

#[test]
fn viewer_frame_changes_the_answer() {
    // Two chairs either side of a table along map y; the robot faces map -x, so its left
    // is map -y.
    let map = SemanticMap::new(vec![
        inst("chair_1", "chair", 2.0, 1.0, 0.0),
        inst("chair_2", "chair", 2.0, -1.0, 0.0),
        inst("table_1", "dining table", 2.0, 0.0, 0.0),
    ]);
    let r = parse_referent("chair::isleftof(dining_table)").unwrap();
    assert_eq!(
        Grounder::new(&map, Frame::Map).resolve(&r).unwrap().ids,
        ["chair_1"]
    );
    let pose = Isometry3::from_parts(
        Translation3::new(5.0, 0.0, 0.0),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI),
    );
    assert_eq!(
        Grounder::new(&map, Frame::Viewer(pose))
            .resolve(&r)
            .unwrap()
            .ids,
        ["chair_2"]
    );
}

#[test]
fn explanation_records_candidates_witnesses_and_rejections() {
    let map = kitchen();
    let r =
        parse_referent("brown_bag::isbetween(television,kettle::isleftof(green_seat))").unwrap();
    let res = Grounder::new(&map, Frame::Map).resolve(&r).unwrap();
    let root = res.explanation.root();
    assert_eq!(
        root.descriptor,
        "brown_bag::isbetween(television, kettle::isleftof(green_seat))"
    );
    assert_eq!(root.phrase, "brown bag");
    assert_eq!(root.candidates.len(), 3);
    assert_eq!(root.matches, ["bag_1"]);
    // Argument nodes come first and are linked from the constraint.
    let args = &root.constraints[0].args;
    assert_eq!(res.explanation.nodes[args[0]].matches, ["tv_1"]);
    assert_eq!(
        res.explanation.nodes[args[1]].descriptor,
        "kettle::isleftof(green_seat)"
    );
    assert_eq!(res.explanation.nodes[args[1]].matches, ["kettle_1"]);
    match &root.candidates[0].verdict {
        Verdict::Accepted { witnesses } => {
            assert_eq!(witnesses.len(), 1);
            assert_eq!(witnesses[0].comparator, Comparator::IsBetween);
            assert_eq!(witnesses[0].args, ["tv_1", "kettle_1"]);
            assert!((witnesses[0].measurement.value - 0.5).abs() < 1e-12);
        }
        other => panic!("{other:?}"),
    }
    match &root.candidates[1].verdict {
        Verdict::Rejected {
            constraint: 0,
            reason: Rejection::Comparator { nearest },
        } => {
            assert_eq!(nearest.args, ["tv_1", "kettle_1"]);
            assert!(!nearest.measurement.holds);
            let text = nearest.to_string();
            assert!(text.starts_with("isbetween(tv_1, kettle_1): "), "{text}");
        }
        other => panic!("{other:?}"),
    }
    // The kettle node explains why kettle_2 is out.
    let kettles = &res.explanation.nodes[args[1]];
    match &kettles.candidates[1].verdict {
        Verdict::Rejected {
            reason: Rejection::Comparator { nearest },
            ..
        } => {
            assert_eq!(nearest.args, ["seat_1"]);
            assert_eq!(nearest.measurement.value, -3.0);
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(kettles.candidates[0].label_match, LabelMatch::Exact);
}

#[test]
fn shared_sub_descriptors_are_resolved_once() {
    let map = kitchen();
    let r = parse_referent(
        "brown_bag::isinfrontof(kettle::isleftof(seat))::isleftof(kettle::isleftof(seat))",
    )
    .unwrap();
    let res = Grounder::new(&map, Frame::Map).ground(&r).unwrap();
    let descriptors: Vec<&str> = res
        .explanation
        .nodes
        .iter()
        .map(|n| n.descriptor.as_str())
        .collect();
    assert_eq!(descriptors.len(), 3, "{descriptors:?}");
    assert_eq!(res.explanation.root, 2);
    let root = res.explanation.root();
    assert_eq!(root.constraints[0].args, root.constraints[1].args);
}

#[test]
fn unknown_label_lists_the_closest_labels() {
    let map = kitchen();
    let r = parse_referent("brown_bag::isnextto(kettel)").unwrap();
    let err = Grounder::new(&map, Frame::Map).resolve(&r).unwrap_err();
    match &err {
        Error::UnknownLabel {
            name,
            descriptor,
            closest,
        } => {
            assert_eq!(name, "kettel");
            assert_eq!(descriptor, "kettel");
            assert_eq!(closest[0].label, "kettle");
            assert!(closest.len() <= 5);
        }
        other => panic!("{other:?}"),
    }
    let text = err.to_string();
    assert!(
        text.contains("`kettel`") && text.contains("\"kettle\""),
        "{text}"
    );
}

#[test]
fn no_match_names_the_innermost_empty_descriptor() {
    let map = kitchen();
    let r = parse_referent("brown_bag::isnextto(kettle::isabove(sink))").unwrap();
    let err = Grounder::new(&map, Frame::Map).resolve(&r).unwrap_err();
    match &err {
        Error::NoMatch {
            descriptor,
            node,
            explanation,
            ..
        } => {
            assert_eq!(descriptor, "kettle::isabove(sink)");
            let n = &explanation.nodes[*node];
            assert_eq!(n.candidates.len(), 2);
            assert!(n.candidates.iter().all(|c| !c.verdict.is_accepted()));
        }
        other => panic!("{other:?}"),
    }
    let text = err.to_string();
    assert!(
        text.contains("kettle_1 rejected, nearest miss isabove(sink_1)"),
        "{text}"
    );
    // The outer descriptor's candidates say they had nothing to compare against.
    let res = Grounder::new(&map, Frame::Map).ground(&r).unwrap();
    assert!(res.is_empty());
    match &res.explanation.root().candidates[0].verdict {
        Verdict::Rejected {
            reason: Rejection::NoArguments { comparator },
            ..
        } => {
            assert_eq!(*comparator, Comparator::IsNextTo);
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn malformed_hand_built_descriptors_are_errors() {
    let map = kitchen();
    let g = Grounder::new(&map, Frame::Map);
    let r = Referent::named("bag").with(Comparator::IsBetween, vec![Referent::named("sink")]);
    assert!(matches!(
        g.ground(&r),
        Err(Error::Arity {
            expected: 2,
            found: 1,
            ..
        })
    ));
    let r = Referent::named("__");
    assert!(matches!(g.ground(&r), Err(Error::EmptyName { .. })));
}

#[test]
fn empty_scene() {
    let map = SemanticMap::default();
    let err = Grounder::new(&map, Frame::Map)
        .resolve(&Referent::named("sofa"))
        .unwrap_err();
    assert!(
        err.to_string().ends_with("no label in the scene is close"),
        "{err}"
    );
}

#[test]
fn similarity_hook_extends_matching() {
    let map = kitchen();
    let matcher = limp_crd::LabelMatcher::new().with_similarity(
        |r: &str, l: &str| match (r, l) {
            ("teapot", "kettle") => 0.95,
            ("seat", "brown bag") => 0.99,
            _ => 0.0,
        },
        0.9,
    );
    let g = Grounder::new(&map, Frame::Map).with_matcher(matcher);
    let res = g
        .resolve(&parse_referent("teapot::isleftof(green_seat)").unwrap())
        .unwrap();
    assert_eq!(res.ids, ["kettle_1"]);
    assert_eq!(
        res.explanation.root().candidates[0].label_match,
        LabelMatch::Similar { score: 0.95 }
    );
    // The lowest rank: labels the rules match leave the hook unasked, however high it
    // would score another label.
    let seats = g.ground(&parse_referent("seat").unwrap()).unwrap();
    assert_eq!(seats.ids, ["seat_1", "seat_2"]);
    assert_eq!(
        limp_crd::reference::resolve(&g, &parse_referent("seat").unwrap()),
        seats.indices
    );
}

#[test]
fn explanation_serialises_to_json() {
    let map = kitchen();
    let r =
        parse_referent("brown_bag::isbetween(television,kettle::isleftof(green_seat))").unwrap();
    let res = Grounder::new(&map, Frame::Map).ground(&r).unwrap();
    let json = serde_json::to_value(&res.explanation).unwrap();
    let root = &json["nodes"][json["root"].as_u64().unwrap() as usize];
    assert_eq!(root["name"], "brown_bag");
    assert_eq!(root["matches"], serde_json::json!(["bag_1"]));
    assert_eq!(root["constraints"][0]["comparator"], "isbetween");
    let accepted = &root["candidates"][0];
    assert_eq!(accepted["label_match"]["kind"], "exact");
    assert_eq!(accepted["verdict"]["verdict"], "accepted");
    let witness = &accepted["verdict"]["witnesses"][0];
    assert_eq!(witness["args"], serde_json::json!(["tv_1", "kettle_1"]));
    assert_eq!(witness["measurement"]["holds"], true);
    assert_eq!(witness["measurement"]["detail"]["kind"], "between");
    let rejected = &root["candidates"][1]["verdict"];
    assert_eq!(rejected["verdict"], "rejected");
    assert_eq!(rejected["constraint"], 0);
    assert_eq!(rejected["reason"]["kind"], "comparator");
    assert_eq!(rejected["reason"]["nearest"]["comparator"], "isbetween");
}

#[test]
fn explanation_renders_as_a_tree() {
    let map = kitchen();
    let r = parse_referent("kettle::isleftof(green_seat)::isbehind(green_seat)").unwrap();
    let res = Grounder::new(&map, Frame::Map).ground(&r).unwrap();
    let text = res.explanation.to_string();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(
        lines[0],
        "kettle::isleftof(green_seat)::isbehind(green_seat) → no instance"
    );
    assert_eq!(
        lines[1],
        "  kettle_1 (kettle, exact): rejected; nearest miss isbehind(seat_1): x offset 0.00 m, \
         needs > 0.10 m; gap 2.00 m, needs ≤ 2.00 m"
    );
    assert!(lines[2].starts_with(
        "  kettle_2 (kettle, exact): rejected; nearest miss isleftof(seat_1): y offset -3.00 m"
    ));
    assert_eq!(lines[3], "  green_seat → seat_1");
    assert_eq!(lines[4], "    seat_1 (green seat, exact): accepted");
    assert_eq!(lines[5], "  green_seat → seat_1 (as above)");
    assert_eq!(lines.len(), 6);
}

#[test]
fn a_pin_keeps_only_the_chosen_instance_of_the_pinned_descriptor() {
    let map = kitchen();
    let pins = [("brown_bag".to_owned(), "bag_2".to_owned())].into();
    let g = Grounder::new(&map, Frame::Map).with_pins(pins);
    assert_eq!(g.pins().get("brown_bag").map(String::as_str), Some("bag_2"));
    let got = g.ground(&parse_referent("brown_bag").unwrap()).unwrap();
    assert_eq!(got.ids, ["bag_2"]);
    assert_eq!(got.indices, [6]);
    // Only the pinned text itself: another descriptor is resolved as before.
    let kettles = g.ground(&parse_referent("kettle").unwrap()).unwrap();
    assert_eq!(kettles.ids, ["kettle_1", "kettle_2"]);
}

#[test]
fn a_pin_to_an_instance_the_descriptor_does_not_match_names_it() {
    let map = kitchen();
    let pins = [("kettle".to_owned(), "sink_1".to_owned())].into();
    let g = Grounder::new(&map, Frame::Map).with_pins(pins);
    let e = g.ground(&parse_referent("kettle").unwrap()).unwrap_err();
    assert!(
        matches!(&e, Error::BadPin { id, candidates, .. }
            if id == "sink_1" && candidates == &["kettle_1", "kettle_2"]),
        "{e:?}"
    );
    assert_eq!(
        e.to_string(),
        "`kettle` is pinned to `sink_1`, which is not among its matches (kettle_1, kettle_2)"
    );
    // A pinned descriptor that matches nothing keeps its own diagnosis.
    let pins = [("piano".to_owned(), "sink_1".to_owned())].into();
    let g = Grounder::new(&map, Frame::Map).with_pins(pins);
    let e = g.resolve(&parse_referent("piano").unwrap()).unwrap_err();
    assert!(matches!(e, Error::UnknownLabel { .. }), "{e:?}");
}
