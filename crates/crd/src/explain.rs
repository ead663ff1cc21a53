//! Explanations as data: for every (sub-)descriptor of a resolution, the instances whose
//! label matched, and for each whether it was accepted (with a witness per constraint) or
//! which comparator rejected it (with the nearest miss). The verification dialog and the
//! error messages are rendered from this.

use std::fmt;

use limp_ltl::Comparator;

use crate::comparators::{Detail, FootprintTest, Measurement, NextToBasis};
use crate::label::LabelMatch;
use crate::shown::{compact, quote};

/// The explanation of one resolution: one [`Node`] per distinct sub-descriptor (shared
/// sub-descriptors appear once), the root being the descriptor that was resolved.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Explanation {
    /// Index of the resolved descriptor in `nodes`.
    pub root: usize,
    /// Every distinct sub-descriptor, arguments before the descriptors that use them.
    pub nodes: Vec<Node>,
}

impl Explanation {
    /// The node of the resolved descriptor.
    pub fn root(&self) -> &Node {
        &self.nodes[self.root]
    }
}

/// The resolution of one (sub-)descriptor.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Node {
    /// The descriptor in canonical form (`kettle::isleftof(green_seat)`).
    pub descriptor: String,
    /// Its noun phrase as written (`kettle`).
    pub name: String,
    /// The noun phrase after normalisation and synonyms (`kettle`).
    pub phrase: String,
    /// Its constraints in source order, each with the nodes of its arguments.
    pub constraints: Vec<ConstraintNode>,
    /// Every instance whose label matched the noun phrase, in map order.
    pub candidates: Vec<Candidate>,
    /// Ids of the accepted candidates, in map order.
    pub matches: Vec<String>,
}

/// One `::comparator(args)` link of a node.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct ConstraintNode {
    /// The comparator.
    #[cfg_attr(feature = "serde", serde(serialize_with = "serialize_comparator"))]
    pub comparator: Comparator,
    /// Indices (into [`Explanation::nodes`]) of the argument descriptors.
    pub args: Vec<usize>,
}

/// An instance whose label matched, and the verdict of the constraints on it.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Candidate {
    /// Instance id.
    pub id: String,
    /// Instance label.
    pub label: String,
    /// Why the label matched.
    pub label_match: LabelMatch,
    /// The rule's rank, 1 (exact) to 4 (similar): [`LabelMatch::rank`].
    pub rank: u8,
    /// Accepted or rejected, and why.
    pub verdict: Verdict,
}

/// Whether a candidate satisfied all its constraints.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[cfg_attr(feature = "serde", serde(tag = "verdict", rename_all = "snake_case"))]
pub enum Verdict {
    /// Every constraint holds; one witness evaluation per constraint, in order.
    Accepted {
        /// The first argument instances (in map order) that satisfied each constraint.
        witnesses: Vec<Evaluation>,
    },
    /// Every constraint holds, but instances whose label matches at a better rank passed
    /// too, and a referent resolves to the best rank that has any.
    Outranked {
        /// The witnesses, as for [`Verdict::Accepted`].
        witnesses: Vec<Evaluation>,
        /// The better rank that passed.
        by: LabelMatch,
    },
    /// No candidate passes at the thresholds, and this one passes within the tolerance
    /// band (`isnextto` gap up to 2 t, directional range up to 2 g): a graded relation,
    /// the nearest match. Accepted unless grading is off (`--strict`).
    Nearest {
        /// The witnesses, measured against the tolerance band's thresholds.
        witnesses: Vec<Evaluation>,
    },
    /// The constraint at index `constraint` (the first that fails) rejected it.
    Rejected {
        /// Index of the failing constraint in [`Node::constraints`].
        constraint: usize,
        /// Why no argument instances satisfied it.
        reason: Rejection,
    },
}

impl Verdict {
    /// Whether the candidate was accepted.
    pub fn is_accepted(&self) -> bool {
        matches!(self, Verdict::Accepted { .. } | Verdict::Nearest { .. })
    }

    /// Whether the candidate passed its constraints, accepted or outranked (an
    /// outranked instance still serves as an argument when no better-ranked one does).
    pub fn passes(&self) -> bool {
        !matches!(self, Verdict::Rejected { .. })
    }
}

/// Why a constraint rejected a candidate.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[cfg_attr(feature = "serde", serde(tag = "kind", rename_all = "snake_case"))]
pub enum Rejection {
    /// The comparator failed for every argument instance; `nearest` came closest.
    Comparator {
        /// The nearest miss (smallest shortfall; the first such in map order).
        nearest: Evaluation,
    },
    /// The argument descriptors have no instances to compare against (none matched, or
    /// only the candidate itself, which is never compared with itself).
    NoArguments {
        /// The comparator.
        #[cfg_attr(feature = "serde", serde(serialize_with = "serialize_comparator"))]
        comparator: Comparator,
    },
}

/// One comparator applied to a candidate and specific argument instances.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Evaluation {
    /// The comparator.
    #[cfg_attr(feature = "serde", serde(serialize_with = "serialize_comparator"))]
    pub comparator: Comparator,
    /// Ids of the argument instances, in argument order.
    pub args: Vec<String>,
    /// What was measured.
    pub measurement: Measurement,
}

#[cfg(feature = "serde")]
fn serialize_comparator<S: serde::Serializer>(c: &Comparator, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(c.name())
}

impl fmt::Display for Evaluation {
    /// `isleftof(green_seat_1): y offset -0.30 m, needs > 0.10 m; gap 0.40 m, needs ≤ 2.00 m`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}({}): ", self.comparator.name(), self.args.join(", "))?;
        let m = &self.measurement;
        let m2 = |v: f64| compact(v).places(2);
        match m.detail {
            Detail::Axis { gap, range } => {
                let axis = match self.comparator {
                    Comparator::IsLeftOf | Comparator::IsRightOf => "y",
                    _ => "x",
                };
                write!(
                    f,
                    "{axis} offset {} m, needs > {} m; gap {} m, needs ≤ {} m",
                    m2(m.value),
                    m2(m.threshold),
                    m2(gap),
                    m2(range)
                )
            }
            Detail::Between {
                projection: None, ..
            } => {
                write!(f, "the two arguments coincide, no segment between them")
            }
            Detail::Between {
                projection: Some(s),
                segment_length,
            } => write!(
                f,
                "{} m from the {} m segment (needs ≤ {} m), projection at {} (needs 0..1)",
                m2(m.value),
                m2(segment_length),
                m2(m.threshold),
                m2(s)
            ),
            Detail::Vertical { footprint } => {
                write!(
                    f,
                    "height difference {} m (needs > {} m), ",
                    m2(m.value),
                    m2(m.threshold)
                )?;
                match footprint {
                    FootprintTest::Box { outside_by, margin } => write!(
                        f,
                        "{} m outside the footprint grown by {} m (needs 0)",
                        m2(outside_by),
                        m2(margin)
                    ),
                    FootprintTest::Radius {
                        planar_distance,
                        limit,
                    } => write!(
                        f,
                        "planar distance {} m (needs ≤ {} m)",
                        m2(planar_distance),
                        m2(limit)
                    ),
                }
            }
            Detail::NextTo { basis } => {
                let what = match basis {
                    NextToBasis::BoxGap => "box gap",
                    NextToBasis::PointToBox => "centre-to-box distance",
                    NextToBasis::CenterDistance => "centre distance",
                };
                write!(f, "{what} {} m, needs ≤ {} m", m2(m.value), m2(m.threshold))
            }
        }
    }
}

impl fmt::Display for Explanation {
    /// An indented tree, root first, one line per descriptor and per candidate:
    ///
    /// ```text
    /// kettle::isleftof(green_seat) → kettle_1
    ///   kettle_1 (kettle, exact): accepted; isleftof(seat_1): y offset 2.00 m, needs > 0.10 m; gap 0.50 m, needs ≤ 2.00 m
    ///   kettle_2 (kettle, exact): rejected; nearest miss isleftof(seat_1): y offset -3.00 m, needs > 0.10 m; gap 0.50 m, needs ≤ 2.00 m
    ///   green_seat → seat_1
    ///     seat_1 (green seat, exact): accepted
    /// ```
    /// A sub-descriptor used more than once is expanded at its first use only.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut shown = vec![false; self.nodes.len()];
        self.write_node(f, self.root, 0, &mut shown)
    }
}

impl Explanation {
    fn write_node(
        &self,
        f: &mut fmt::Formatter<'_>,
        index: usize,
        depth: usize,
        shown: &mut [bool],
    ) -> fmt::Result {
        let Some(node) = self.nodes.get(index) else {
            return Ok(());
        };
        let indent = "  ".repeat(depth);
        let matches = if node.matches.is_empty() {
            "no instance".to_owned()
        } else {
            node.matches.join(", ")
        };
        if shown[index] {
            return writeln!(f, "{indent}{} → {matches} (as above)", node.descriptor);
        }
        shown[index] = true;
        writeln!(f, "{indent}{} → {matches}", node.descriptor)?;
        if node.candidates.is_empty() {
            writeln!(
                f,
                "{indent}  no instance is labelled like `{}`",
                quote(&node.name)
            )?;
        }
        for c in &node.candidates {
            write!(
                f,
                "{indent}  {} ({}, {}): ",
                c.id,
                c.label,
                c.label_match.rule()
            )?;
            let witnesses = match &c.verdict {
                Verdict::Accepted { witnesses } => {
                    f.write_str("accepted")?;
                    witnesses
                }
                Verdict::Nearest { witnesses } => {
                    f.write_str(
                        "accepted as the nearest match (no candidate passes at the \
                         thresholds; this one within the tolerance band)",
                    )?;
                    for w in witnesses {
                        write!(f, "; {}", NearestEvaluation(w))?;
                    }
                    writeln!(f)?;
                    continue;
                }
                Verdict::Outranked { witnesses, by } => {
                    write!(f, "passes, but outranked by {} labels", by.rule())?;
                    witnesses
                }
                Verdict::Rejected { reason, .. } => {
                    writeln!(f, "rejected; {reason}")?;
                    continue;
                }
            };
            for w in witnesses {
                write!(f, "; {w}")?;
            }
            writeln!(f)?;
        }
        for constraint in &node.constraints {
            for &arg in &constraint.args {
                self.write_node(f, arg, depth + 1, shown)?;
            }
        }
        Ok(())
    }
}

impl fmt::Display for Rejection {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Rejection::Comparator { nearest } => write!(f, "nearest miss {nearest}"),
            Rejection::NoArguments { comparator } => {
                write!(
                    f,
                    "{}: no other instance to compare against",
                    comparator.name()
                )
            }
        }
    }
}

/// A witness of a nearest match, measured in the tolerance band (twice the threshold or
/// range), shown against the threshold it is over: "gap 0.70 m, over the 0.50 m
/// threshold".
pub struct NearestEvaluation<'a>(pub &'a Evaluation);

impl fmt::Display for NearestEvaluation<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let w = self.0;
        let m = &w.measurement;
        let over = match m.detail {
            Detail::NextTo { .. } if m.value > m.threshold / 2.0 => {
                Some(("gap", m.value, "threshold", m.threshold / 2.0))
            }
            Detail::Axis { gap, range } if gap > range / 2.0 => {
                Some(("gap", gap, "range", range / 2.0))
            }
            _ => None,
        };
        match over {
            Some((what, value, name, limit)) => write!(
                f,
                "{}({}): {what} {} m, over the {} m {name}",
                w.comparator.name(),
                w.args.join(", "),
                compact(value).places(2),
                compact(limit).places(2)
            ),
            None => write!(f, "{w}"),
        }
    }
}
