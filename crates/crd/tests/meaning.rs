//! The grounding cases a user trial found wrong, each resolved as the rules say
//! (`docs/semantics.md`), with the explanation naming the rule: label ranks, the
//! directional range, graded relations for singular referents, and anchors.
#![allow(clippy::unwrap_used)]

use limp_crd::{Frame, Grounder, Instance, LabelMatch, SemanticMap, Verdict, parse_referent};
use nalgebra::{Point3, Vector3};

fn boxed(id: &str, label: &str, c: [f64; 2], size: [f64; 3]) -> Instance {
    Instance::new(id, label, Point3::new(c[0], c[1], size[2] / 2.0))
        .with_size(Vector3::new(size[0], size[1], size[2]))
}

const BIN: [f64; 3] = [0.4, 0.4, 0.6];
const CHAIR: [f64; 3] = [0.5, 0.5, 0.9];
const DESK: [f64; 3] = [1.4, 0.7, 0.75];

fn ground<'m>(g: &Grounder<'m>, crd: &str) -> limp_crd::Resolution {
    let r = parse_referent(crd).unwrap();
    let res = g.ground(&r).unwrap();
    assert_eq!(res.indices, limp_crd::reference::resolve(g, &r), "{crd}");
    res
}

fn verdict_of<'a>(res: &'a limp_crd::Resolution, id: &str) -> &'a Verdict {
    &res.explanation
        .root()
        .candidates
        .iter()
        .find(|c| c.id == id)
        .unwrap()
        .verdict
}

#[test]
fn an_exact_label_beats_a_synonym() {
    let map = SemanticMap::new(vec![
        boxed("trash_can_1", "trash can", [1.0, 0.0], BIN),
        boxed("dustbin_1", "dustbin", [5.0, 0.0], BIN),
    ]);
    let g = Grounder::new(&map, Frame::Map);
    let res = ground(&g, "dustbin");
    assert_eq!(res.ids, ["dustbin_1"]);
    let root = res.explanation.root();
    assert_eq!(root.candidates[0].label_match, LabelMatch::Synonym);
    assert!(matches!(
        verdict_of(&res, "trash_can_1"),
        Verdict::Outranked {
            by: LabelMatch::Exact,
            ..
        }
    ));
    assert!(
        res.explanation
            .to_string()
            .contains("trash_can_1 (trash can, synonym)")
    );
    // Without the exact label the synonym serves.
    let map = SemanticMap::new(vec![boxed("trash_can_1", "trash can", [1.0, 0.0], BIN)]);
    assert_eq!(
        ground(&Grounder::new(&map, Frame::Map), "dustbin").ids,
        ["trash_can_1"]
    );
}

#[test]
fn an_exact_label_beats_a_qualified_one_sharing_a_word() {
    let map = SemanticMap::new(vec![
        boxed("elevator_1", "purple elevator", [0.0, 0.0], [1.5, 0.1, 2.1]),
        boxed(
            "elevator_2",
            "purple door elevator",
            [6.0, 0.0],
            [1.5, 0.1, 2.1],
        ),
    ]);
    let g = Grounder::new(&map, Frame::Map);
    assert_eq!(ground(&g, "purple_elevator").ids, ["elevator_1"]);
    assert_eq!(ground(&g, "elevator").ids, ["elevator_1", "elevator_2"]);
}

#[test]
fn a_better_rank_that_fails_its_constraints_does_not_hide_a_worse_one_that_passes() {
    // "the dustbin next to the sofa": the exact dustbin is across the room.
    let map = SemanticMap::new(vec![
        boxed("sofa_1", "sofa", [0.0, 0.0], [2.0, 0.9, 0.85]),
        boxed("trash_can_1", "trash can", [1.3, 0.0], BIN),
        boxed("dustbin_1", "dustbin", [8.0, 0.0], BIN),
    ]);
    let g = Grounder::new(&map, Frame::Map).with_graded(false);
    assert_eq!(ground(&g, "dustbin::isnextto(sofa)").ids, ["trash_can_1"]);
}

#[test]
fn directional_comparators_have_a_range() {
    // "the chair to the right of the white desk" (viewer facing +x, right = -y): one chair
    // at the desk, one 7.8 m further along the same side at another desk.
    let map = SemanticMap::new(vec![
        boxed("desk_white", "white desk", [0.0, 0.0], DESK),
        boxed("chair_near", "chair", [0.0, -0.8], CHAIR),
        boxed("desk_2", "desk", [0.0, -8.6], DESK),
        boxed("chair_far", "chair", [0.0, -8.6 - 0.3 - 0.8], CHAIR),
    ]);
    let g = Grounder::new(&map, Frame::Map);
    let res = ground(&g, "chair::isrightof(white_desk)");
    assert_eq!(res.ids, ["chair_near"]);
    let Verdict::Rejected { reason, .. } = verdict_of(&res, "chair_far") else {
        panic!("chair_far should be rejected")
    };
    let text = format!("{reason}");
    assert!(text.contains("needs ≤ 2.00 m"), "{text}");
    // With only the far chair, even the tolerance band (4 m) refuses it.
    let map = SemanticMap::new(vec![
        boxed("desk_white", "white desk", [0.0, 0.0], DESK),
        boxed("chair_far", "chair", [0.0, -8.0], CHAIR),
    ]);
    let g = Grounder::new(&map, Frame::Map);
    assert!(ground(&g, "chair::isrightof(white_desk)").ids.is_empty());
}

#[test]
fn singular_next_to_is_graded_and_strict_refuses() {
    // "the brown bag next to the green seat" at a 0.70 m gap (threshold 0.5 m).
    let map = SemanticMap::new(vec![
        boxed("seat_1", "green seat", [0.0, 0.0], [0.8, 0.8, 0.85]),
        boxed(
            "bag_1",
            "brown bag",
            [0.4 + 0.7 + 0.2, 0.0],
            [0.4, 0.2, 0.4],
        ),
        boxed("bag_2", "brown bag", [6.0, 0.0], [0.4, 0.2, 0.4]),
    ]);
    let g = Grounder::new(&map, Frame::Map);
    let res = ground(&g, "brown_bag::isnextto(green_seat)");
    assert_eq!(res.ids, ["bag_1"]);
    assert!(matches!(verdict_of(&res, "bag_1"), Verdict::Nearest { .. }));
    let text = res.explanation.to_string();
    assert!(text.contains("nearest match"), "{text}");
    assert!(
        text.contains("isnextto(seat_1): gap 0.70 m, over the 0.50 m threshold"),
        "{text}"
    );
    // Strict: no answer.
    let strict = Grounder::new(&map, Frame::Map).with_graded(false);
    assert!(
        ground(&strict, "brown_bag::isnextto(green_seat)")
            .ids
            .is_empty()
    );
    // A plural referent means every bag that is next to it: never graded.
    assert!(
        ground(&g, "brown_bags::isnextto(green_seat)")
            .ids
            .is_empty()
    );
    // Two bags in the band are both returned (an ambiguity the plan reports).
    let mut two = map.instances.clone();
    two.push(boxed("bag_3", "brown bag", [-1.2, 0.0], [0.4, 0.2, 0.4]));
    let map = SemanticMap::new(two);
    let g = Grounder::new(&map, Frame::Map);
    assert_eq!(
        ground(&g, "brown_bag::isnextto(green_seat)").ids,
        ["bag_1", "bag_3"]
    );
}

#[test]
fn anchors_widen_to_every_rank_only_when_needed() {
    // "the computer on the table": the plain table has none, the white table has one.
    let map = SemanticMap::new(vec![
        boxed("table_1", "table", [0.0, 0.0], [1.2, 0.8, 0.76]),
        boxed("table_white", "white table", [4.0, 0.0], [1.2, 0.8, 0.76]),
        Instance::new("computer_1", "computer", Point3::new(4.0, 0.0, 0.98))
            .with_size(Vector3::new(0.5, 0.2, 0.45)),
    ]);
    let g = Grounder::new(&map, Frame::Map);
    assert_eq!(ground(&g, "computer::isabove(table)").ids, ["computer_1"]);
    // As a target, "the table" is the exact one.
    assert_eq!(ground(&g, "table").ids, ["table_1"]);
}
