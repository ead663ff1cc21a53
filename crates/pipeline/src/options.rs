//! The settings of one pipeline run, with the CLI's documented defaults.

use std::collections::BTreeMap;
use std::sync::Arc;

use limp_crd::{ComparatorConfig, Frame, LabelSimilarity};
use limp_planner::PlannerConfig;
use limp_scene_io::Scene;

/// How far a navigation subgoal's FMT* sample budget may grow when it fails: the first
/// try uses [`Options::fmt_samples`], doubled on failure up to this many times that.
pub const SAMPLE_GROWTH: usize = 8;

/// The largest [`Options::fmt_samples`]: its growth stays within the planner's
/// [`limp_planner::MAX_SAMPLES`] (100,000).
pub const MAX_FMT_SAMPLES: usize = limp_planner::MAX_SAMPLES / SAMPLE_GROWTH;

/// Where "left", "in front" and "above" are read.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum FrameChoice {
    /// The robot's start pose (REP-103: x forward, y left, z up).
    #[default]
    Viewer,
    /// The scene's map frame.
    Map,
}

impl FrameChoice {
    /// The comparator frame this choice selects in `scene` (the viewer is the robot's
    /// start).
    #[must_use]
    pub fn in_scene(self, scene: &Scene) -> Frame {
        match self {
            FrameChoice::Viewer => Frame::Viewer(scene.robot_start()),
            FrameChoice::Map => Frame::Map,
        }
    }

    /// The name the CLI and Python use: `"viewer"` or `"map"`.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            FrameChoice::Viewer => "viewer",
            FrameChoice::Map => "map",
        }
    }
}

impl std::str::FromStr for FrameChoice {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "viewer" => Ok(FrameChoice::Viewer),
            "map" => Ok(FrameChoice::Map),
            other => Err(format!(
                "unknown frame {other:?}: expected \"viewer\" or \"map\""
            )),
        }
    }
}

/// The similarity cutoff the Python bindings use when none is given: measured with
/// all-MiniLM-L6-v2 (`docs/grounding.md`), it accepts `couch`/"sofa" (0.86),
/// `kitty`/"cat" (0.84) and `cupboard`/"cabinet" (0.74), and rejects related kinds such as
/// `cat`/"dog" (0.66) and `desk`/"table" (0.51).
pub const DEFAULT_SIMILARITY_THRESHOLD: f64 = 0.7;

/// A label similarity (sentence embeddings on the Python side) with its cutoff: a label
/// whose similarity to a referent name reaches `threshold` matches it with the lowest
/// rank, `similar`, consulted only when no label of the scene matches by the rules
/// (`docs/grounding.md`).
#[derive(Clone)]
pub struct SimilarityHook {
    /// The similarity of a referent name (normalised) and a label, in `[0, 1]`.
    pub similarity: Arc<dyn LabelSimilarity>,
    /// The smallest similarity accepted.
    pub threshold: f64,
}

impl std::fmt::Debug for SimilarityHook {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SimilarityHook")
            .field("threshold", &self.threshold)
            .finish_non_exhaustive()
    }
}

/// Hooks are equal when they share the similarity and the threshold.
impl PartialEq for SimilarityHook {
    fn eq(&self, other: &Self) -> bool {
        Arc::ptr_eq(&self.similarity, &other.similarity) && self.threshold == other.threshold
    }
}

/// Every setting a shell can change, for grounding, planning and verification alike.
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    /// θ: `near[x]` holds within this many metres of x, in the plane (1.0).
    pub near: f64,
    /// FMT* samples per navigation subgoal, grown on failure up to [`SAMPLE_GROWTH`]
    /// times (2000).
    pub fmt_samples: usize,
    /// Seed of FMT*'s sampler: equal seeds give equal plans (0).
    pub seed: u64,
    /// Where the comparators read directions (the viewer).
    pub frame: FrameChoice,
    /// The comparator thresholds (their documented defaults).
    pub comparators: ComparatorConfig,
    /// Spacing of the verifier's dense re-reading of paths, metres (0.025).
    pub trace_step: f64,
    /// Label similarity for grounding, beyond the rules (none: the rules alone, as the
    /// CLI).
    pub label_similarity: Option<SimilarityHook>,
    /// Refuse instead of guessing (false): no graded relations (a singular referent's
    /// nearest match within the tolerance band), and a plan that had to choose among
    /// several instances of a singular referent is no plan (`docs/semantics.md`).
    pub strict: bool,
    /// Referents pinned to one instance (canonical descriptor → instance id), as chosen in
    /// the interactive dialog: grounding keeps only that instance (none).
    pub pins: BTreeMap<String, String>,
}

impl Default for Options {
    fn default() -> Self {
        let planner = PlannerConfig::default();
        Self {
            near: planner.near_threshold,
            fmt_samples: planner.samples,
            seed: planner.seed,
            frame: FrameChoice::default(),
            comparators: ComparatorConfig::default(),
            trace_step: planner.trace_step,
            label_similarity: None,
            strict: false,
            pins: BTreeMap::new(),
        }
    }
}

impl Options {
    /// Refuses an `fmt_samples` above [`MAX_FMT_SAMPLES`] by name, before anything is
    /// allocated for it.
    ///
    /// # Errors
    /// [`crate::Error::Plan`] holding [`limp_planner::Error::Config`] for `fmt_samples`.
    pub fn check(&self) -> crate::Result<()> {
        if self.fmt_samples > MAX_FMT_SAMPLES {
            return Err(crate::Error::Plan(limp_planner::Error::Config {
                field: "fmt_samples",
                reason: format!(
                    "must be at most {MAX_FMT_SAMPLES} (FMT* samples per subgoal), got {}",
                    self.fmt_samples
                ),
            }));
        }
        Ok(())
    }

    /// The planner's configuration for these options.
    #[must_use]
    pub fn planner_config(&self) -> PlannerConfig {
        PlannerConfig {
            near_threshold: self.near,
            samples: self.fmt_samples,
            max_samples: self.fmt_samples.saturating_mul(SAMPLE_GROWTH),
            seed: self.seed,
            trace_step: self.trace_step,
            ..PlannerConfig::default()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_options_are_the_planners_defaults() {
        assert_eq!(
            Options::default().planner_config(),
            PlannerConfig::default()
        );
    }

    #[test]
    fn frames_parse_by_name() {
        for frame in [FrameChoice::Viewer, FrameChoice::Map] {
            assert_eq!(frame.name().parse::<FrameChoice>(), Ok(frame));
        }
        let err = "robot".parse::<FrameChoice>().unwrap_err();
        assert!(err.contains("\"robot\""), "{err}");
    }

    #[test]
    fn fmt_samples_are_checked_against_the_planners_cap() {
        let at = Options {
            fmt_samples: MAX_FMT_SAMPLES,
            ..Options::default()
        };
        assert!(at.check().is_ok());
        assert_eq!(at.planner_config().max_samples, limp_planner::MAX_SAMPLES);
        let over = Options {
            fmt_samples: MAX_FMT_SAMPLES + 1,
            ..Options::default()
        };
        let err = over.check().unwrap_err();
        assert!(
            matches!(&err, crate::Error::Plan(limp_planner::Error::Config { field, .. }) if *field == "fmt_samples"),
            "{err}"
        );
    }

    #[test]
    fn the_sample_budget_saturates() {
        let options = Options {
            fmt_samples: usize::MAX / 2,
            ..Options::default()
        };
        assert_eq!(options.planner_config().max_samples, usize::MAX);
    }
}
