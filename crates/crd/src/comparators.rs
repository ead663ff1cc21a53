//! The eight spatial comparators of seed Listing 5 as `docs/grounding.md` defines them.
//!
//! Directions are read in the comparison frame (the viewer frame by default, REP-103:
//! x forward, y left, z up): "left of" is larger y, "in front of" smaller x, "above"
//! larger z. Box tests (the footprint of `isabove`/`isbelow`, the gap of `isnextto`) use
//! the axis-aligned boxes in the map frame, where they are axis-aligned; the viewer is
//! assumed upright (a robot base pose), so the two frames share the vertical axis.
//!
//! Strictness follows the wording: "by more than t" is `>`, "within t" and "≤ t" are `≤`
//! (see [`ComparatorConfig`]).

use nalgebra::{Point3, Vector3};

use crate::config::ComparatorConfig;
use limp_ltl::Comparator;

/// Segments shorter than this (metres) have no direction: `isbetween` never holds on them.
pub const DEGENERATE_SEGMENT: f64 = 1e-9;

/// An instance as the comparators see it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Placed {
    /// Centre in the comparison frame (viewer or map).
    pub position: Point3<f64>,
    /// Centre in the map frame.
    pub center: Point3<f64>,
    /// Full extents of the axis-aligned box in the map frame, when known.
    pub size: Option<Vector3<f64>>,
}

impl Placed {
    /// An instance compared in the map frame.
    pub fn in_map(center: Point3<f64>, size: Option<Vector3<f64>>) -> Self {
        Self {
            position: center,
            center,
            size,
        }
    }
}

/// How the footprint condition of `isabove`/`isbelow` was decided.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[cfg_attr(feature = "serde", serde(tag = "kind", rename_all = "snake_case"))]
pub enum FootprintTest {
    /// The argument has a box: the subject's centre must lie over it, grown by `margin`.
    Box {
        /// Planar distance from the subject's centre to the grown box (0 when over it).
        outside_by: f64,
        /// The margin the box was grown by.
        margin: f64,
    },
    /// The argument has no box: the planar centre distance must be at most `limit`.
    Radius {
        /// Planar distance between the two centres.
        planar_distance: f64,
        /// The largest distance allowed.
        limit: f64,
    },
}

impl FootprintTest {
    /// Whether the subject lies over the argument's footprint.
    pub fn holds(&self) -> bool {
        match *self {
            FootprintTest::Box { outside_by, .. } => outside_by <= 0.0,
            FootprintTest::Radius {
                planar_distance,
                limit,
            } => planar_distance <= limit,
        }
    }

    fn shortfall(&self) -> f64 {
        match *self {
            FootprintTest::Box { outside_by, .. } => outside_by.max(0.0),
            FootprintTest::Radius {
                planar_distance,
                limit,
            } => (planar_distance - limit).max(0.0),
        }
    }
}

/// What `isnextto` measured.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum NextToBasis {
    /// Both have boxes: the gap between the boxes.
    BoxGap,
    /// One has a box: the distance from the other's centre to that box.
    PointToBox,
    /// Neither has a box: the centre distance (against `nextto_center_distance`).
    CenterDistance,
}

/// The comparator-specific part of a [`Measurement`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[cfg_attr(feature = "serde", serde(tag = "kind", rename_all = "snake_case"))]
pub enum Detail {
    /// `isleftof`/`isrightof`/`isinfrontof`/`isbehind`: `value` is the signed offset in the
    /// comparator's direction; it holds when `value > threshold` and `gap ≤ range`.
    Axis {
        /// Planar gap between the two boxes (centre-to-box, or centre distance, where a
        /// box is missing), metres.
        gap: f64,
        /// The largest gap allowed (`direction_range`).
        range: f64,
    },
    /// `isbetween`: `value` is the point-to-segment distance; it holds when
    /// `value ≤ threshold` and the projection lies in `[0, 1]`.
    Between {
        /// Where the subject projects onto the segment, as a fraction from the first
        /// argument (in canonical endpoint order); `None` for a degenerate segment.
        projection: Option<f64>,
        /// Segment length, metres.
        segment_length: f64,
    },
    /// `isabove`/`isbelow`: `value` is the height difference in the comparator's direction
    /// (holds when `> threshold`), and the footprint condition must hold too.
    Vertical {
        /// The footprint condition.
        footprint: FootprintTest,
    },
    /// `isnextto`: `value` is the distance measured; holds when `value ≤ threshold`.
    NextTo {
        /// Which distance was measured.
        basis: NextToBasis,
    },
}

/// One comparator applied to one subject and its argument instances.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Measurement {
    /// Whether the comparator holds.
    pub holds: bool,
    /// The primary measured quantity, metres (see [`Detail`]).
    pub value: f64,
    /// The threshold it was compared against, metres.
    pub threshold: f64,
    /// Comparator-specific detail.
    pub detail: Detail,
}

impl Measurement {
    /// How far (metres, ≥ 0) the subject would have to move to satisfy the comparator:
    /// 0 when it holds (and at a strict boundary). Ranks the nearest miss.
    pub fn shortfall(&self) -> f64 {
        let short = |excess: f64| excess.max(0.0);
        match self.detail {
            Detail::Axis { gap, range } => {
                short(self.threshold - self.value).hypot(short(gap - range))
            }
            Detail::Between {
                projection: None, ..
            } => f64::INFINITY,
            Detail::Between {
                projection: Some(s),
                segment_length,
            } => {
                // Outside the cylinder of radius t around the segment (without end caps):
                // along-axis overshoot and radial excess, combined.
                let along = if s < 0.0 {
                    -s * segment_length
                } else if s > 1.0 {
                    (s - 1.0) * segment_length
                } else {
                    0.0
                };
                let radial = (self.value * self.value - along * along).max(0.0).sqrt();
                along.hypot(short(radial - self.threshold))
            }
            Detail::Vertical { footprint } => {
                short(self.threshold - self.value).hypot(footprint.shortfall())
            }
            Detail::NextTo { .. } => short(self.value - self.threshold),
        }
    }
}

/// Applies `comparator` to `subject` and its arguments (`args.len()` must be
/// `comparator.arity()`; `None` otherwise).
pub fn evaluate(
    comparator: Comparator,
    config: &ComparatorConfig,
    subject: &Placed,
    args: &[&Placed],
) -> Option<Measurement> {
    if args.len() != comparator.arity() {
        return None;
    }
    let a = subject;
    let b = args[0];
    Some(match comparator {
        Comparator::IsBetween => between(config.isbetween, a, b, args[1]),
        Comparator::IsLeftOf => axis(a.position.y - b.position.y, config.isleftof, config, a, b),
        Comparator::IsRightOf => axis(b.position.y - a.position.y, config.isrightof, config, a, b),
        Comparator::IsInFrontOf => axis(
            b.position.x - a.position.x,
            config.isinfrontof,
            config,
            a,
            b,
        ),
        Comparator::IsBehind => axis(a.position.x - b.position.x, config.isbehind, config, a, b),
        Comparator::IsAbove => vertical(a.position.z - b.position.z, config.isabove, config, a, b),
        Comparator::IsBelow => vertical(b.position.z - a.position.z, config.isbelow, config, a, b),
        Comparator::IsNextTo => next_to(config, a, b),
    })
}

fn axis(
    value: f64,
    threshold: f64,
    config: &ComparatorConfig,
    a: &Placed,
    b: &Placed,
) -> Measurement {
    let half = |s: Option<Vector3<f64>>| s.map_or_else(Vector3::zeros, |s| s / 2.0);
    let (ha, hb) = (half(a.size), half(b.size));
    let gap = separation(a.center.x, b.center.x, ha.x, hb.x)
        .hypot(separation(a.center.y, b.center.y, ha.y, hb.y));
    let range = config.direction_range;
    Measurement {
        holds: value > threshold && gap <= range,
        value,
        threshold,
        detail: Detail::Axis { gap, range },
    }
}

fn lexicographic_le(p: &Point3<f64>, q: &Point3<f64>) -> bool {
    let key = |p: &Point3<f64>| [p.x, p.y, p.z];
    let (kp, kq) = (key(p), key(q));
    for i in 0..3 {
        match kp[i].total_cmp(&kq[i]) {
            std::cmp::Ordering::Less => return true,
            std::cmp::Ordering::Greater => return false,
            std::cmp::Ordering::Equal => {}
        }
    }
    true
}

/// True point-to-segment distance with the projection inside the (closed) segment. The
/// endpoints are put in a canonical order first so that `isbetween(a; b, c)` and
/// `isbetween(a; c, b)` agree bit for bit.
fn between(threshold: f64, a: &Placed, b: &Placed, c: &Placed) -> Measurement {
    let (start, end) = if lexicographic_le(&b.position, &c.position) {
        (b.position, c.position)
    } else {
        (c.position, b.position)
    };
    let d = end - start;
    let length = d.norm();
    if length.is_nan() || length <= DEGENERATE_SEGMENT {
        return Measurement {
            holds: false,
            value: (a.position - start).norm(),
            threshold,
            detail: Detail::Between {
                projection: None,
                segment_length: length,
            },
        };
    }
    let s = (a.position - start).dot(&d) / (length * length);
    let closest = start + d * s.clamp(0.0, 1.0);
    let distance = (a.position - closest).norm();
    Measurement {
        holds: (0.0..=1.0).contains(&s) && distance <= threshold,
        value: distance,
        threshold,
        detail: Detail::Between {
            projection: Some(s),
            segment_length: length,
        },
    }
}

/// Per-axis separation of two intervals centred at `c1`, `c2` with half-widths `h1`, `h2`.
fn separation(c1: f64, c2: f64, h1: f64, h2: f64) -> f64 {
    ((c1 - c2).abs() - (h1 + h2)).max(0.0)
}

fn vertical(
    value: f64,
    threshold: f64,
    config: &ComparatorConfig,
    a: &Placed,
    b: &Placed,
) -> Measurement {
    let footprint = match b.size {
        Some(size) => {
            let margin = config.footprint_margin;
            let dx = separation(a.center.x, b.center.x, 0.0, size.x / 2.0 + margin);
            let dy = separation(a.center.y, b.center.y, 0.0, size.y / 2.0 + margin);
            FootprintTest::Box {
                outside_by: dx.hypot(dy),
                margin,
            }
        }
        None => FootprintTest::Radius {
            planar_distance: (a.center.x - b.center.x).hypot(a.center.y - b.center.y),
            limit: config.footprint_radius,
        },
    };
    Measurement {
        holds: value > threshold && footprint.holds(),
        value,
        threshold,
        detail: Detail::Vertical { footprint },
    }
}

fn next_to(config: &ComparatorConfig, a: &Placed, b: &Placed) -> Measurement {
    let gap = |h1: Vector3<f64>, h2: Vector3<f64>| {
        Vector3::new(
            separation(a.center.x, b.center.x, h1.x, h2.x),
            separation(a.center.y, b.center.y, h1.y, h2.y),
            separation(a.center.z, b.center.z, h1.z, h2.z),
        )
        .norm()
    };
    let (value, threshold, basis) = match (a.size, b.size) {
        (Some(sa), Some(sb)) => (
            gap(sa / 2.0, sb / 2.0),
            config.isnextto,
            NextToBasis::BoxGap,
        ),
        (Some(s), None) | (None, Some(s)) => (
            gap(s / 2.0, Vector3::zeros()),
            config.isnextto,
            NextToBasis::PointToBox,
        ),
        (None, None) => (
            (a.center - b.center).norm(),
            config.nextto_center_distance,
            NextToBasis::CenterDistance,
        ),
    };
    Measurement {
        holds: value <= threshold,
        value,
        threshold,
        detail: Detail::NextTo { basis },
    }
}
