//! The one error type of limp-crd.

use std::fmt::Write as _;

use crate::comparators::{Detail, NextToBasis};
use crate::explain::{Explanation, Rejection, Verdict};
use crate::label::ClosestLabel;
use crate::shown::{compact, quote};

/// Everything that can go wrong in configuring comparators or resolving a descriptor.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// [`crate::ComparatorConfig::set`] got a name it does not know.
    #[error("unknown comparator threshold `{}` (known: {known})", quote(.name))]
    UnknownThreshold {
        /// The name given.
        name: String,
        /// The known names, comma-separated.
        known: String,
    },
    /// A threshold must be a finite, non-negative number of metres.
    #[error("threshold `{}` must be a finite number ≥ 0, got {}", quote(.name), compact(*.value))]
    InvalidThreshold {
        /// The threshold's name.
        name: String,
        /// The value given.
        value: f64,
    },
    /// A `--comparator-threshold` assignment that is not `name=number`.
    #[error("expected `name=number` (e.g. `isleftof=0.2`), got `{}`", quote(.text))]
    BadThresholdAssignment {
        /// The text given.
        text: String,
    },
    /// A synonym table line is malformed.
    #[error("synonym table line {line}: {reason}")]
    Synonyms {
        /// 1-based line number.
        line: usize,
        /// What is wrong.
        reason: String,
    },
    /// A constraint has the wrong number of arguments (hand-built descriptors only; the
    /// parser rejects these).
    #[error(
        "`{comparator}` takes {expected} argument(s), got {found} in `{}`",
        quote(.descriptor)
    )]
    Arity {
        /// The descriptor holding the constraint.
        descriptor: String,
        /// The comparator's name.
        comparator: &'static str,
        /// How many it takes.
        expected: usize,
        /// How many it got.
        found: usize,
    },
    /// A referent name with no words in it.
    #[error("referent `{}` has an empty name", quote(.descriptor))]
    EmptyName {
        /// The descriptor.
        descriptor: String,
    },
    /// No instance's label matches the noun phrase `name` (inside `descriptor`).
    #[error(
        "no instance in the scene is labelled like `{}`{}{}",
        quote(.name),
        within(descriptor, name),
        list_labels(closest)
    )]
    UnknownLabel {
        /// The noun phrase that matched no label.
        name: String,
        /// The (sub-)descriptor it occurs in.
        descriptor: String,
        /// The scene's labels closest to `name`, best first.
        closest: Vec<ClosestLabel>,
    },
    /// Instances carry the labels, but the spatial constraints reject every one.
    #[error(
        "`{}` matches no instance: {}{}",
        quote(.descriptor),
        rejections(explanation, *node),
        widening(explanation, *node)
    )]
    NoMatch {
        /// The innermost (sub-)descriptor that resolved to no instance although its
        /// arguments did.
        descriptor: String,
        /// Index of that descriptor's node in `explanation`.
        node: usize,
        /// The scene's labels closest to the descriptor's noun phrase, best first.
        closest: Vec<ClosestLabel>,
        /// The full explanation of the resolution.
        explanation: Box<Explanation>,
    },
    /// A pinned instance ([`crate::Grounder::with_pins`]) is not among the instances the
    /// descriptor resolves to.
    #[error(
        "`{}` is pinned to `{}`, which is not among its matches ({})",
        quote(.descriptor),
        quote(.id),
        list_ids(candidates)
    )]
    BadPin {
        /// The pinned descriptor, canonical form.
        descriptor: String,
        /// The pinned instance id.
        id: String,
        /// The ids the descriptor resolves to without the pin.
        candidates: Vec<String>,
    },
}

fn list_ids(ids: &[String]) -> String {
    if ids.is_empty() {
        "none".to_owned()
    } else {
        ids.join(", ")
    }
}

fn within(descriptor: &str, name: &str) -> String {
    if descriptor == name {
        String::new()
    } else {
        format!(" (in `{}`)", quote(descriptor))
    }
}

fn list_labels(closest: &[ClosestLabel]) -> String {
    if closest.is_empty() {
        return "; no label in the scene is close".to_owned();
    }
    let labels: Vec<String> = closest.iter().map(|c| format!("\"{}\"", c.label)).collect();
    format!("; closest labels: {}", labels.join(", "))
}

/// How to widen the threshold that stopped the nearest miss among `node`'s candidates:
/// the threshold's name and the value that would accept it (rounded up to 5 cm), as the
/// CLI's `--comparator-threshold` takes it. Empty when no distance threshold stopped it.
fn widening(explanation: &Explanation, node: usize) -> String {
    let Some(node) = explanation.nodes.get(node) else {
        return String::new();
    };
    let nearest = node
        .candidates
        .iter()
        .filter_map(|c| match &c.verdict {
            Verdict::Rejected {
                reason: Rejection::Comparator { nearest },
                ..
            } => Some((c.id.as_str(), nearest)),
            _ => None,
        })
        .min_by(|a, b| {
            a.1.measurement
                .shortfall()
                .total_cmp(&b.1.measurement.shortfall())
        });
    let Some((id, evaluation)) = nearest else {
        return String::new();
    };
    let m = &evaluation.measurement;
    let (name, needed) = match m.detail {
        Detail::NextTo { basis } => {
            let name = if basis == NextToBasis::CenterDistance {
                "nextto_center_distance"
            } else {
                "isnextto"
            };
            (name, m.value)
        }
        Detail::Axis { gap, range } if gap > range && m.value > m.threshold => {
            ("direction_range", gap)
        }
        Detail::Between {
            projection: Some(p),
            ..
        } if (0.0..=1.0).contains(&p) => ("isbetween", m.value),
        _ => return String::new(),
    };
    if !needed.is_finite() {
        return String::new();
    }
    // Rounded up to 5 cm, not past a value already on the grid (0.70 stays 0.70).
    let value = (needed * 20.0 - 1e-9).ceil() / 20.0;
    format!(
        " (to accept {id}, widen `{name}` to {}: --comparator-threshold {name}={})",
        compact(value),
        compact(value)
    )
}

fn rejections(explanation: &Explanation, node: usize) -> String {
    let Some(node) = explanation.nodes.get(node) else {
        return String::new();
    };
    let mut out = String::new();
    for (i, c) in node.candidates.iter().enumerate() {
        if i > 0 {
            out.push_str("; ");
        }
        match &c.verdict {
            Verdict::Rejected { reason, .. } => {
                let _ = write!(out, "{} rejected, {reason}", c.id);
            }
            Verdict::Accepted { .. } => {
                let _ = write!(out, "{} accepted", c.id);
            }
            Verdict::Nearest { .. } => {
                let _ = write!(out, "{} accepted as the nearest match", c.id);
            }
            Verdict::Outranked { by, .. } => {
                let _ = write!(out, "{} outranked by a {} label", c.id, by.rule());
            }
        }
    }
    out
}
