//! Multi-view fusion: detections lifted to 3-D ([`View`]s) are merged into object
//! [`Instance`]s, so that one whiteboard seen in fourteen frames is one instance, while
//! two chairs side by side stay two.
//!
//! # The rule
//! A view joins an existing instance when both hold:
//! 1. the labels are alike: [`label_similarity`] of the view's label and the
//!    instance's label is at least [`FusionConfig::label_similarity`];
//! 2. they meet in 3-D: the *voxel overlap* is at least [`FusionConfig::min_overlap`],
//!    or their centroids are at most [`FusionConfig::max_centroid_distance`] apart,
//!    or the *containment* is at least [`Fusion::min_containment`] (default
//!    [`DEFAULT_MIN_CONTAINMENT`]).
//!
//! The voxel overlap is computed on the grid of edge [`FusionConfig::voxel`]: it is the
//! share of the smaller voxel set whose voxels have a voxel of the other set within one
//! voxel (the 3x3x3 block around them). That one-voxel dilation absorbs depth noise
//! (σ ≈ 1 cm smears a surface over a few 2 cm voxels, differently in every frame) and
//! small pose errors. Dividing by the smaller set lets a partial view (one face of a
//! box) join the instance that already holds the whole box. The centroid is the mean
//! of the voxel centroids, every voxel weighing the same.
//!
//! The containment is the share of the smaller set's voxels that lie inside the larger
//! set's robust box (the 2nd–98th percentile extent of its voxels, grown by
//! [`CONTAINMENT_MARGIN_VOXELS`] on every side). It is there for partial views that see
//! a different part of an object than the views before (the far end of a table past a
//! chair that hides the rest): they share little surface, so the overlap misses them,
//! but they lie within the object's extent. A neighbour lies outside it, or inside only
//! by the margin where the two touch.
//!
//! When several instances qualify, the view joins the one with the largest overlap
//! (then the largest containment, then the nearest centroid, then the lowest index)
//! and the others are merged into it: the view showed that they are one object.
//! [`Fusion::finish`] repeats the same test between instances until nothing merges,
//! because an instance can grow into another after both were created.
//!
//! An instance keeps, per voxel, the sum and count of its points (voxel
//! downsampling), and one [`Evidence`] per view. Its label is the label with the
//! highest summed score over its evidence (ties: the alphabetically first); its score
//! is the mean of its views' scores, so it stays in `[0, 1]` and does not grow with
//! the number of frames.
//!
//! Everything is deterministic: the same views in the same order give the same
//! instances, and [`Fusion::finish`] sorts them.

use std::collections::{BTreeMap, BTreeSet};

use nalgebra::Point3;

use crate::error::{PerceptionError, Result};
use crate::geometry::{InstanceGeometry, instance_geometry};
use limp_crd::Phrase;

use crate::label::{phrase, phrase_similarity};
use crate::voxel::{Summary, VoxelGrid};

/// One detection lifted to 3-D: its mask's points in the map frame.
#[derive(Debug, Clone, PartialEq)]
pub struct View {
    /// The frame id the detection came from.
    pub frame: String,
    /// The detector's label (its query).
    pub label: String,
    /// The detection score, in `[0, 1]` (clamped; NaN counts as 0).
    pub score: f64,
    /// Map-frame points (non-finite ones are ignored).
    pub points: Vec<Point3<f64>>,
}

/// The thresholds of the fusion rule (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FusionConfig {
    /// Voxel edge, metres, for downsampling and overlap. Default 0.02: about twice the
    /// depth noise of an RGB-D camera at 2–3 m and the pixel footprint at 4 m
    /// (fx ≈ 525), fine enough for a mug and coarse enough that a 640x480 mask of
    /// 30,000 points is a few thousand voxels.
    pub voxel: f64,
    /// Least voxel overlap (share of the smaller set, in `(0, 1]`) for "the same
    /// object". Default 0.2: two views of one object from different sides share at
    /// least a face or an edge band and reach 0.3–1, while distinct objects side by side
    /// share only their contact line, a few percent of either.
    pub min_overlap: f64,
    /// Centroid distance, metres, at or below which views are the same object even
    /// without overlap. Default 0.05: half the size of the smallest objects worth
    /// telling apart (two 10 cm mugs side by side have centroids ≥ 10 cm apart); it
    /// catches small objects whose few voxels miss each other under a pose error.
    /// Views of a larger object are caught by the overlap.
    pub max_centroid_distance: f64,
    /// Views with fewer finite points are dropped. Default 20: a 5 cm object at 3 m
    /// covers about 80 pixels at fx 525, 20 at stride 2; fewer points are slivers of a
    /// mask edge or a detection mostly without depth.
    pub min_points: usize,
    /// Least [`label_similarity`] for two labels to be one object, in `[0, 1]`.
    /// Default 0.7: it needs the same head noun (a different head scores at most 0.5)
    /// and modifiers that agree: `plush toy` / `green plush toy` and `table` / `coffee
    /// table` (one names the other: 1) join, while `milk bottle` / `cooking oil bottle` 0.63 and
    /// `red sofa` / `blue sofa` 0.67 (other objects of one kind) stay apart.
    pub label_similarity: f64,
}

impl Default for FusionConfig {
    fn default() -> Self {
        Self {
            voxel: 0.02,
            min_overlap: 0.2,
            max_centroid_distance: 0.05,
            min_points: 20,
            label_similarity: 0.7,
        }
    }
}

impl FusionConfig {
    /// Checks every field.
    ///
    /// # Errors
    /// [`PerceptionError::InvalidParameter`] naming the first bad field.
    pub fn validate(&self) -> Result<()> {
        let bad = |name, expected, value| {
            Err(PerceptionError::InvalidParameter {
                name,
                expected,
                value,
            })
        };
        if !(self.voxel.is_finite() && self.voxel > 0.0) {
            return bad("fusion voxel", "finite and positive", self.voxel);
        }
        if !(self.min_overlap > 0.0 && self.min_overlap <= 1.0) {
            return bad("fusion min_overlap", "in (0, 1]", self.min_overlap);
        }
        if !(self.max_centroid_distance.is_finite() && self.max_centroid_distance >= 0.0) {
            return bad(
                "fusion max_centroid_distance",
                "finite and non-negative",
                self.max_centroid_distance,
            );
        }
        if !(0.0..=1.0).contains(&self.label_similarity) {
            return bad(
                "fusion label_similarity",
                "in [0, 1]",
                self.label_similarity,
            );
        }
        Ok(())
    }
}

/// One detection that went into an instance.
#[derive(Debug, Clone, PartialEq)]
pub struct Evidence {
    /// Its frame id.
    pub frame: String,
    /// Its label.
    pub label: String,
    /// Its score, clamped to `[0, 1]`.
    pub score: f64,
    /// How many finite points it contributed.
    pub points: usize,
}

/// A fused object.
#[derive(Debug, Clone)]
pub struct Instance {
    /// The label with the highest summed score over the evidence.
    label: String,
    /// `label` as grounding reads it, for the label test of every later view.
    phrase: Phrase,
    /// The views that went into it, in the order they were fused.
    evidence: Vec<Evidence>,
    voxels: VoxelGrid,
    summary: Summary,
}

impl Instance {
    /// A one-view instance; `None` when the view has no finite point.
    fn from_view(view: View, voxel: f64) -> Option<Self> {
        let mut voxels = VoxelGrid::new(voxel);
        let points = voxels.extend(&view.points);
        let summary = voxels.summary()?;
        let score = if view.score.is_nan() {
            0.0
        } else {
            view.score.clamp(0.0, 1.0)
        };
        Some(Self {
            phrase: phrase(&view.label),
            label: view.label.clone(),
            evidence: vec![Evidence {
                frame: view.frame,
                label: view.label,
                score,
                points,
            }],
            voxels,
            summary,
        })
    }

    /// The label with the highest summed score over the evidence (ties: the
    /// alphabetically first).
    #[must_use]
    pub fn label(&self) -> &str {
        &self.label
    }

    /// The views that went into it, in the order they were fused.
    #[must_use]
    pub fn evidence(&self) -> &[Evidence] {
        &self.evidence
    }

    /// The robust centre and extent ([`instance_geometry`]) of [`Instance::points`];
    /// `points` in it is the number of voxels.
    #[must_use]
    pub fn geometry(&self) -> InstanceGeometry {
        instance_geometry(&self.voxels.centroids_unordered()).unwrap_or(InstanceGeometry {
            center: self.summary.centroid,
            min: self.summary.centroid,
            max: self.summary.centroid,
            points: 0,
        })
    }

    /// The mean of the evidence scores, in `[0, 1]` (0 without evidence).
    #[must_use]
    pub fn score(&self) -> f64 {
        if self.evidence.is_empty() {
            return 0.0;
        }
        #[allow(clippy::cast_precision_loss, reason = "a few views")]
        let n = self.evidence.len() as f64;
        self.evidence.iter().map(|e| e.score).sum::<f64>() / n
    }

    /// The voxel-downsampled cloud: one centroid per voxel, in voxel order.
    #[must_use]
    pub fn points(&self) -> Vec<Point3<f64>> {
        self.voxels.centroids()
    }

    /// How many distinct frames saw it.
    #[must_use]
    pub fn frames(&self) -> usize {
        self.evidence
            .iter()
            .map(|e| e.frame.as_str())
            .collect::<BTreeSet<_>>()
            .len()
    }

    /// Takes in another instance's points and evidence.
    fn absorb(&mut self, other: Self) {
        self.voxels.merge(other.voxels);
        self.evidence.extend(other.evidence);
        if let Some(s) = self.voxels.summary() {
            self.summary = s;
        }
        let mut sums: BTreeMap<&str, f64> = BTreeMap::new();
        for e in &self.evidence {
            *sums.entry(e.label.as_str()).or_insert(0.0) += e.score;
        }
        let mut best: Option<(&str, f64)> = None;
        for (label, sum) in sums {
            if best.is_none_or(|(_, b)| sum > b) {
                best = Some((label, sum));
            }
        }
        if let Some((label, _)) = best
            && label != self.label
        {
            self.label = label.to_owned();
            self.phrase = phrase(&self.label);
        }
    }
}

/// Fuses views into instances, one view at a time.
#[derive(Debug, Clone)]
pub struct Fusion {
    config: FusionConfig,
    min_containment: f64,
    instances: Vec<Instance>,
}

/// The default [`Fusion::min_containment`]: a partial view of another part of an
/// object lies 85–100 % inside the object's grown robust box in the tests, objects of
/// 20 cm or more touching a same-label neighbour under 25 %.
pub const DEFAULT_MIN_CONTAINMENT: f64 = 0.7;

impl Fusion {
    /// An empty fusion.
    ///
    /// # Errors
    /// [`PerceptionError::InvalidParameter`] for a bad config field.
    pub fn new(config: FusionConfig) -> Result<Self> {
        config.validate()?;
        Ok(Self {
            config,
            min_containment: DEFAULT_MIN_CONTAINMENT,
            instances: Vec::new(),
        })
    }

    /// The fusion with another containment threshold (see the module docs); a value
    /// above 1 turns the containment test off, leaving overlap and centroid distance.
    ///
    /// # Errors
    /// [`PerceptionError::InvalidParameter`] unless `min_containment` is positive.
    pub fn with_min_containment(mut self, min_containment: f64) -> Result<Self> {
        if min_containment.is_nan() || min_containment <= 0.0 {
            return Err(PerceptionError::InvalidParameter {
                name: "fusion min_containment",
                expected: "positive",
                value: min_containment,
            });
        }
        self.min_containment = min_containment;
        Ok(self)
    }

    /// The config in use.
    #[must_use]
    pub fn config(&self) -> &FusionConfig {
        &self.config
    }

    /// The containment threshold in use.
    #[must_use]
    pub fn min_containment(&self) -> f64 {
        self.min_containment
    }

    /// Fuses one view; the index in [`Fusion::instances`] of the instance it joined or
    /// created, `None` when it has fewer than `min_points` finite points (or none).
    /// Joining may merge instances, which shifts the indices of those after them.
    pub fn add(&mut self, view: View) -> Option<usize> {
        let finite = view
            .points
            .iter()
            .filter(|p| p.iter().all(|x| x.is_finite()))
            .count();
        if finite < self.config.min_points {
            return None;
        }
        let new = Instance::from_view(view, self.config.voxel)?;
        let matches: Vec<(usize, Affinity)> = self
            .instances
            .iter()
            .enumerate()
            .filter_map(|(i, inst)| self.affinity(inst, &new).map(|m| (i, m)))
            .collect();
        let Some(&(best, _)) = matches
            .iter()
            .min_by(|a, b| a.1.rank(&b.1).then(a.0.cmp(&b.0)))
        else {
            self.instances.push(new);
            return Some(self.instances.len() - 1);
        };
        // Take the other matches out, highest index first, then put them in in order.
        let mut others = Vec::new();
        for &(i, _) in matches.iter().rev() {
            if i != best {
                others.push(self.instances.remove(i));
            }
        }
        let target = best - matches.iter().filter(|m| m.0 < best).count();
        let inst = &mut self.instances[target];
        for o in others.into_iter().rev() {
            inst.absorb(o);
        }
        inst.absorb(new);
        Some(target)
    }

    /// The instances so far, in creation order (as indexed by [`Fusion::add`]).
    #[must_use]
    pub fn instances(&self) -> &[Instance] {
        &self.instances
    }

    /// Merges the instances that now meet the rule, until none do, and returns them
    /// sorted by label, then by centroid (the mean of the voxel centroids: x, then y,
    /// then z).
    #[must_use]
    pub fn finish(mut self) -> Vec<Instance> {
        let mut inst = std::mem::take(&mut self.instances);
        let mut merged = true;
        while merged {
            merged = false;
            let mut i = 0;
            while i < inst.len() {
                let mut j = i + 1;
                while j < inst.len() {
                    if self.affinity(&inst[i], &inst[j]).is_some() {
                        let other = inst.remove(j);
                        inst[i].absorb(other);
                        merged = true;
                        j = i + 1;
                    } else {
                        j += 1;
                    }
                }
                i += 1;
            }
        }
        inst.sort_by(|a, b| {
            let (ca, cb) = (a.summary.centroid, b.summary.centroid);
            a.label
                .cmp(&b.label)
                .then(ca.x.total_cmp(&cb.x))
                .then(ca.y.total_cmp(&cb.y))
                .then(ca.z.total_cmp(&cb.z))
        });
        inst
    }

    /// How `a` and `b` relate when they are the same object by the rule.
    fn affinity(&self, a: &Instance, b: &Instance) -> Option<Affinity> {
        let config = &self.config;
        if phrase_similarity(&a.phrase, &b.phrase) < config.label_similarity {
            return None;
        }
        let m = Affinity {
            overlap: a.voxels.overlap(&a.summary, &b.voxels, &b.summary),
            containment: a.voxels.containment(
                &a.summary,
                &b.voxels,
                &b.summary,
                CONTAINMENT_MARGIN_VOXELS,
            ),
            distance: (a.summary.centroid - b.summary.centroid).norm(),
        };
        (m.overlap >= config.min_overlap
            || m.containment >= self.min_containment
            || m.distance <= config.max_centroid_distance)
            .then_some(m)
    }
}

/// How two voxel sets relate.
#[derive(Debug, Clone, Copy)]
struct Affinity {
    overlap: f64,
    containment: f64,
    distance: f64,
}

impl Affinity {
    /// Better matches first: more overlap, then more containment, then nearer.
    fn rank(&self, other: &Self) -> std::cmp::Ordering {
        other
            .overlap
            .total_cmp(&self.overlap)
            .then(other.containment.total_cmp(&self.containment))
            .then(self.distance.total_cmp(&other.distance))
    }
}

/// How many voxels the robust box of the larger set is grown by for containment.
pub const CONTAINMENT_MARGIN_VOXELS: i32 = 2;

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, reason = "tests")]

    use super::*;

    /// A `side` m square patch of points on the plane z = `z`, every 1 cm.
    fn patch(x0: f64, y0: f64, z: f64, side: f64) -> Vec<Point3<f64>> {
        let n = (side / 0.01).round() as i32;
        let mut pts = Vec::new();
        for i in 0..n {
            for j in 0..n {
                pts.push(Point3::new(
                    x0 + 0.005 + 0.01 * f64::from(i),
                    y0 + 0.005 + 0.01 * f64::from(j),
                    z,
                ));
            }
        }
        pts
    }

    fn view(frame: &str, label: &str, score: f64, points: Vec<Point3<f64>>) -> View {
        View {
            frame: frame.into(),
            label: label.into(),
            score,
            points,
        }
    }

    #[test]
    fn overlapping_views_merge_and_distinct_ones_do_not() {
        let mut f = Fusion::new(FusionConfig::default()).unwrap();
        // A 0.4 m board, seen twice with a 10 cm shift: overlap 0.75.
        assert_eq!(
            f.add(view("0", "whiteboard", 0.8, patch(0.0, 0.0, 1.0, 0.4))),
            Some(0)
        );
        assert_eq!(
            f.add(view("1", "Whiteboard", 0.6, patch(0.1, 0.0, 1.0, 0.4))),
            Some(0)
        );
        // A chair: different head noun, even where it overlaps.
        assert_eq!(
            f.add(view("1", "chair", 0.9, patch(0.0, 0.0, 1.0, 0.4))),
            Some(1)
        );
        // Another board 1 m away.
        assert_eq!(
            f.add(view("2", "whiteboard", 0.7, patch(1.5, 0.0, 1.0, 0.4))),
            Some(2)
        );
        // Too few points.
        assert_eq!(
            f.add(view("2", "whiteboard", 0.7, patch(3.0, 0.0, 1.0, 0.04))),
            None
        );
        let board = &f.instances()[0];
        assert_eq!(board.label(), "whiteboard");
        assert_eq!(board.frames(), 2);
        assert!((board.score() - 0.7).abs() < 1e-12);
        assert_eq!(board.evidence()[1].points, 1600);
        // 0.5 m x 0.4 m at 2 cm: 25 x 20 voxels.
        assert_eq!(board.points().len(), 500);
        let g = board.geometry();
        assert!(
            (g.center - Point3::new(0.25, 0.2, 1.0)).norm() < 0.02,
            "{g:?}"
        );
        let all = f.finish();
        assert_eq!(all.len(), 3);
        assert_eq!(all[0].label(), "chair");
        assert_eq!(all[1].label(), "whiteboard");
        assert!(all[1].geometry().center.x < all[2].geometry().center.x);
    }

    #[test]
    fn a_bridging_view_merges_two_instances() {
        let mut f = Fusion::new(FusionConfig::default()).unwrap();
        assert_eq!(
            f.add(view("0", "sofa", 0.4, patch(0.0, 0.0, 0.5, 0.4))),
            Some(0)
        );
        assert_eq!(
            f.add(view("1", "sofa", 0.4, patch(0.6, 0.0, 0.5, 0.4))),
            Some(1)
        );
        assert_eq!(
            f.add(view("2", "lamp", 0.5, patch(5.0, 0.0, 0.5, 0.4))),
            Some(2)
        );
        // Covers both (overlap 0.55 with each, centroids 0.3 m from each): joins the
        // first by index and the second merges into it; the lamp moves to index 1.
        assert_eq!(
            f.add(view("3", "red sofa", 0.9, patch(0.2, 0.0, 0.5, 0.6))),
            Some(0)
        );
        assert_eq!(f.instances().len(), 2);
        let sofa = &f.instances()[0];
        assert_eq!(sofa.evidence().len(), 3);
        let frames: Vec<&str> = sofa.evidence().iter().map(|e| e.frame.as_str()).collect();
        assert_eq!(frames, ["0", "1", "3"]);
        // "red sofa" 0.9 beats "sofa" 0.4 + 0.4.
        assert_eq!(sofa.label(), "red sofa");
        assert_eq!(f.instances()[1].label(), "lamp");
    }

    #[test]
    fn finish_merges_instances_that_grew_together() {
        // With a label threshold of 1, "dining table" and "coffee table" (0.67) never
        // merge, not even once a later "dining table" view covers both.
        let config = FusionConfig {
            label_similarity: 1.0,
            ..FusionConfig::default()
        };
        let mut f = Fusion::new(config).unwrap();
        f.add(view("0", "dining table", 0.5, patch(0.0, 0.0, 0.7, 0.3)));
        f.add(view("0", "coffee table", 0.5, patch(0.5, 0.0, 0.7, 0.3)));
        f.add(view("1", "dining table", 0.5, patch(0.0, 0.0, 0.7, 0.8)));
        assert_eq!(f.clone().finish().len(), 2);
        // With the default threshold, a "table" view (it names both: similarity 1)
        // covering both merges them.
        let mut f = Fusion::new(FusionConfig::default()).unwrap();
        f.add(view("0", "dining table", 0.5, patch(0.0, 0.0, 0.7, 0.3)));
        f.add(view("0", "coffee table", 0.5, patch(0.5, 0.0, 0.7, 0.3)));
        assert_eq!(f.instances().len(), 2);
        f.add(view("1", "table", 0.5, patch(0.0, 0.0, 0.7, 0.8)));
        assert_eq!(f.instances().len(), 1);
        assert_eq!(f.finish().len(), 1);
    }

    #[test]
    fn containment_merges_a_view_of_another_part() {
        // A 0.6 m table seen from the front (its top and front face), then from its
        // end (the side face, partly hidden): the side shares only its top two voxel
        // rows with the top (overlap 40 / 320) but lies inside the table's extent.
        let mut top = patch(0.0, 0.0, 0.71, 0.6);
        let mut end = Vec::new();
        for j in 0..30 {
            let z = 0.415 + 0.01 * f64::from(j);
            for i in 0..60 {
                top.push(Point3::new(0.005 + 0.01 * f64::from(i), 0.005, z));
            }
            for i in 20..60 {
                end.push(Point3::new(0.595, 0.005 + 0.01 * f64::from(i), z));
            }
        }
        let mut f = Fusion::new(FusionConfig::default()).unwrap();
        assert_eq!(f.min_containment(), DEFAULT_MIN_CONTAINMENT);
        f.add(view("0", "table", 0.5, top.clone()));
        assert_eq!(f.add(view("1", "table", 0.5, end.clone())), Some(0));
        // Without the containment test they stay apart.
        let mut f = Fusion::new(FusionConfig::default())
            .unwrap()
            .with_min_containment(1.5)
            .unwrap();
        f.add(view("0", "table", 0.5, top));
        assert_eq!(f.add(view("1", "table", 0.5, end)), Some(1));
        assert_eq!(f.finish().len(), 2);
        assert!(
            Fusion::new(FusionConfig::default())
                .unwrap()
                .with_min_containment(f64::NAN)
                .is_err()
        );
    }

    #[test]
    fn centroid_distance_alone_merges_small_objects() {
        let mut f = Fusion::new(FusionConfig::default()).unwrap();
        // Two 5 cm patches 4 cm apart in height (voxel layers 40 and 42: no voxel within
        // one of the other).
        f.add(view("0", "mug", 0.5, patch(0.0, 0.0, 0.81, 0.05)));
        assert_eq!(
            f.add(view("1", "mug", 0.5, patch(0.0, 0.0, 0.85, 0.05))),
            Some(0)
        );
        // 10 cm from the merged centroid (z 0.83): another mug.
        assert_eq!(
            f.add(view("1", "mug", 0.5, patch(0.0, 0.0, 0.93, 0.05))),
            Some(1)
        );
    }

    #[test]
    fn scores_are_clamped_and_bad_points_ignored() {
        let mut f = Fusion::new(FusionConfig::default()).unwrap();
        let mut pts = patch(0.0, 0.0, 0.0, 0.1);
        pts.push(Point3::new(f64::NAN, 0.0, 0.0));
        f.add(view("0", "box", f64::NAN, pts));
        f.add(view("1", "box", 7.0, patch(0.0, 0.0, 0.0, 0.1)));
        let b = &f.instances()[0];
        assert_eq!(b.evidence()[0].points, 100);
        assert!((b.score() - 0.5).abs() < 1e-12);
        assert_eq!(
            f.add(view(
                "2",
                "box",
                1.0,
                vec![Point3::new(f64::NAN, 0.0, 0.0); 50]
            )),
            None
        );
        let mut zero = Fusion::new(FusionConfig {
            min_points: 0,
            ..FusionConfig::default()
        })
        .unwrap();
        assert_eq!(zero.add(view("0", "box", 1.0, Vec::new())), None);
    }

    #[test]
    fn config_is_checked() {
        let d = FusionConfig::default();
        for (c, name) in [
            (
                FusionConfig {
                    voxel: f64::NAN,
                    ..d
                },
                "fusion voxel",
            ),
            (FusionConfig { voxel: 0.0, ..d }, "fusion voxel"),
            (
                FusionConfig {
                    min_overlap: 0.0,
                    ..d
                },
                "fusion min_overlap",
            ),
            (
                FusionConfig {
                    min_overlap: f64::NAN,
                    ..d
                },
                "fusion min_overlap",
            ),
            (
                FusionConfig {
                    max_centroid_distance: -1.0,
                    ..d
                },
                "fusion max_centroid_distance",
            ),
            (
                FusionConfig {
                    label_similarity: f64::NAN,
                    ..d
                },
                "fusion label_similarity",
            ),
        ] {
            let e = Fusion::new(c).unwrap_err();
            assert!(
                matches!(e, PerceptionError::InvalidParameter { name: n, .. } if n == name),
                "{e}"
            );
        }
        assert_eq!(
            Fusion::new(FusionConfig {
                voxel: f64::NAN,
                ..d
            })
            .unwrap_err()
            .to_string(),
            "fusion voxel must be finite and positive, got NaN"
        );
    }
}
