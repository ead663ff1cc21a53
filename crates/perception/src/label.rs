//! How alike two detector labels are, for deciding whether two detections may be the
//! same object: [`label_similarity`], a word-token score in which the head noun (the
//! last word) decides most of it.

use std::collections::BTreeSet;

/// How alike two labels are, in `[0, 1]`.
///
/// Labels are trimmed and lowercased; equal labels score 1. Otherwise both are split
/// into word tokens (runs of letters and digits), with regular plurals folded (`chairs`
/// → `chair`, `boxes` → `box`, `batteries` → `battery`; irregular ones such as `shelves`
/// do not reach their singular), and the score is
///
/// `0.5 * [same head noun] + 0.5 * Jaccard(tokens)`
///
/// where the head noun is the last token. So modifiers lower the score but never undo a
/// shared head: `plush toy` / `green plush toy` is `0.5 + 0.5 * 2/3 = 0.83`, `table` /
/// `coffee table` is `0.75`, while `red sofa` / `red chair` is `0.5 * 1/3 = 0.17` and a
/// different head can reach at most `0.5` (`table lamp` / `lamp table`). A label with
/// no tokens scores 0 against any other. Synonyms (`mug` / `cup`) score 0: the detector
/// queries are the vocabulary.
#[must_use]
pub fn label_similarity(a: &str, b: &str) -> f64 {
    let (a, b) = (a.trim().to_lowercase(), b.trim().to_lowercase());
    if a == b {
        return 1.0;
    }
    let (ta, tb) = (tokens(&a), tokens(&b));
    let (Some(ha), Some(hb)) = (ta.last(), tb.last()) else {
        return 0.0;
    };
    let head = if ha == hb { 0.5 } else { 0.0 };
    let sa: BTreeSet<&str> = ta.iter().map(String::as_str).collect();
    let sb: BTreeSet<&str> = tb.iter().map(String::as_str).collect();
    let shared = sa.intersection(&sb).count();
    let union = sa.union(&sb).count();
    #[allow(clippy::cast_precision_loss, reason = "a label has a few words")]
    let jaccard = shared as f64 / union as f64;
    head + 0.5 * jaccard
}

/// Lowercase word tokens with plurals folded.
fn tokens(s: &str) -> Vec<String> {
    s.split(|c: char| !c.is_alphanumeric())
        .filter(|t| !t.is_empty())
        .map(singular)
        .collect()
}

/// A light English plural fold: `-ies` → `-y`, `-es` after `s`, `x`, `z`, `ch`, `sh`
/// dropped, a final `s` dropped unless after `s`, `u` or `i` (`glass`, `bus`, `iris`) or
/// the word is 3 letters or fewer.
fn singular(t: &str) -> String {
    if let Some(stem) = t.strip_suffix("ies")
        && stem.chars().count() >= 2
    {
        return format!("{stem}y");
    }
    if let Some(stem) = t.strip_suffix("es")
        && ["s", "x", "z", "ch", "sh"]
            .iter()
            .any(|e| stem.ends_with(e))
        && stem.chars().count() >= 2
    {
        return stem.to_owned();
    }
    if let Some(stem) = t.strip_suffix('s')
        && t.chars().count() > 3
        && !["s", "u", "i"].iter().any(|e| stem.ends_with(e))
    {
        return stem.to_owned();
    }
    t.to_owned()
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
        assert!(close(
            label_similarity("plush toy", "green plush toy"),
            0.5 + 0.5 * 2.0 / 3.0
        ));
        assert!(close(label_similarity("red sofa", "red chair"), 0.5 / 3.0));
        assert!(close(label_similarity("table", "coffee table"), 0.75));
        assert!(close(
            label_similarity("dining table", "coffee table"),
            0.5 + 0.5 / 3.0
        ));
        assert!(close(label_similarity("table lamp", "lamp table"), 0.5));
        assert!(close(label_similarity("mug", "cup"), 0.0));
        assert!(close(label_similarity("mug", "---"), 0.0));
        assert!(close(label_similarity("chairs", "chair"), 1.0));
        assert!(close(
            label_similarity("cardboard boxes", "cardboard box"),
            1.0
        ));
        assert!(close(label_similarity("red-sofa", "Red Sofa"), 1.0));
        assert!(close(label_similarity("glass", "glas"), 0.0));
        assert!(close(label_similarity("bus", "bu"), 0.0));
        assert!(close(label_similarity("batteries", "battery"), 1.0));
        // Symmetric and in [0, 1].
        for (a, b) in [("a b c", "c"), ("x", "y z x"), ("big red ball", "ball")] {
            let s = label_similarity(a, b);
            assert!(close(s, label_similarity(b, a)));
            assert!((0.0..=1.0).contains(&s));
        }
    }
}
