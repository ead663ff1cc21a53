//! How alike two detector labels are, for deciding whether two detections may be the
//! same object: [`label_similarity`], a word-token score in which the head noun (the
//! last word) decides most of it. Words are read as grounding reads them
//! (`limp_crd::LabelMatcher::phrase`: lowercase, plurals folded, synonyms canonical), so
//! a detection under `dustbin` and one under `trash can` are one bin.

use std::collections::BTreeSet;

use limp_crd::{LabelMatcher, Phrase};

/// How alike two labels are, in `[0, 1]`.
///
/// Both labels become grounding's phrases (words lowercased and singular, a synonym
/// replaced by its group's canonical phrase). They score 1 when grounding's label rule
/// lets one name the other (`sofa` names `red sofa`, `table` names `nightstand`, equal
/// phrases name each other): a detector asked for either fires on the object. Otherwise
/// the score is
///
/// `0.5 * [same head noun] + 0.5 * Jaccard(words)`
///
/// where the head noun is the last word. So modifiers lower the score but never undo a
/// shared head: `green plush toy` / `soft plush toy` is `0.5 + 0.5 * 2/4 = 0.75`, while `red sofa` / `red chair` is `0.5 * 1/3 = 0.17` and a
/// different head can reach at most `0.5` (`table lamp` / `lamp table`). A label with
/// no words scores 0 against any other; two empty labels score 1.
#[must_use]
pub fn label_similarity(a: &str, b: &str) -> f64 {
    phrase_similarity(&phrase(a), &phrase(b))
}

/// A label as grounding reads it.
pub(crate) fn phrase(label: &str) -> Phrase {
    LabelMatcher::new().phrase(label)
}

/// [`label_similarity`] of labels already read as phrases ([`phrase`]).
pub(crate) fn phrase_similarity(pa: &Phrase, pb: &Phrase) -> f64 {
    let matcher = LabelMatcher::new();
    // The built-in matcher has no similarity hook, so the label texts it would pass
    // to one are not needed.
    if pa == pb
        || matcher.match_phrases(pa, pb, "").is_some()
        || matcher.match_phrases(pb, pa, "").is_some()
    {
        return 1.0;
    }
    let (Some(ha), Some(hb)) = (pa.head(), pb.head()) else {
        return 0.0;
    };
    let head = if ha == hb { 0.5 } else { 0.0 };
    let sa: BTreeSet<&str> = pa.words.iter().map(String::as_str).collect();
    let sb: BTreeSet<&str> = pb.words.iter().map(String::as_str).collect();
    let shared = sa.intersection(&sb).count();
    let union = sa.union(&sb).count();
    #[allow(clippy::cast_precision_loss, reason = "a label has a few words")]
    let jaccard = shared as f64 / union as f64;
    head + 0.5 * jaccard
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-9
    }

    #[test]
    fn cases() {
        assert!(close(label_similarity("Whiteboard", " whiteboard "), 1.0));
        assert!(close(label_similarity("", "  "), 1.0));
        // One names the other.
        assert!(close(label_similarity("plush toy", "green plush toy"), 1.0));
        assert!(close(label_similarity("table", "coffee table"), 1.0));
        assert!(close(label_similarity("sofa", "Red Sofas"), 1.0));
        // Otherwise the head and the words decide.
        assert!(close(
            label_similarity("green plush toy", "soft plush toy"),
            0.5 + 0.5 * 2.0 / 4.0
        ));
        assert!(close(
            label_similarity("red sofa", "blue sofa"),
            0.5 + 0.5 / 3.0
        ));
        assert!(close(label_similarity("red sofa", "red chair"), 0.5 / 3.0));
        assert!(close(
            label_similarity("dining table", "coffee table"),
            0.5 + 0.5 / 3.0
        ));
        assert!(close(label_similarity("table lamp", "lamp table"), 0.5));
        assert!(close(label_similarity("mug", "---"), 0.0));
        assert!(close(label_similarity("chairs", "chair"), 1.0));
        assert!(close(
            label_similarity("cardboard boxes", "cardboard box"),
            1.0
        ));
        assert!(close(label_similarity("red-sofa", "Red Sofa"), 1.0));
        assert!(close(label_similarity("batteries", "battery"), 1.0));
        // Synonyms are one object, as grounding reads them.
        assert!(close(label_similarity("dustbin", "trash can"), 1.0));
        assert!(close(label_similarity("garbage bin", "trash bin"), 1.0));
        // Symmetric and in [0, 1].
        for (a, b) in [("a b c", "c"), ("x", "y z x"), ("big red ball", "ball")] {
            let s = label_similarity(a, b);
            assert!(close(s, label_similarity(b, a)));
            assert!((0.0..=1.0).contains(&s));
        }
    }
}
