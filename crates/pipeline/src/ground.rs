//! Grounding a referent descriptor in a scene, with the grounder every stage uses.

use limp_crd::{Grounder, LabelMatcher, Referent, Resolution, SemanticMap};
use limp_scene_io::Scene;

use crate::error::{Error, Result};
use crate::options::Options;

/// A referent descriptor resolved against a scene's referent semantic map.
#[derive(Debug, Clone)]
pub struct Grounding {
    /// The scene's referent semantic map the resolution indexes into.
    pub map: SemanticMap,
    /// The matching instances and the explanation of every sub-descriptor.
    pub resolution: Resolution,
    /// Why nothing matches (an unknown label, or the constraint that emptied the set);
    /// `None` when something does.
    pub failure: Option<limp_crd::Error>,
}

/// Resolves `referent` in `scene` with the frame and thresholds of `options`.
///
/// # Errors
/// [`Error::Referent`] for a malformed descriptor; matching nothing is a
/// [`Grounding::failure`], not an error.
pub fn ground(scene: &Scene, referent: &Referent, options: &Options) -> Result<Grounding> {
    let map = scene.semantic_map();
    let grounder = grounder(scene, &map, options);
    let resolution = grounder.ground(referent).map_err(Error::Referent)?;
    let failure = grounder.diagnose(&resolution);
    Ok(Grounding {
        map,
        resolution,
        failure,
    })
}

/// The grounder of `scene`'s semantic map `map` under `options` (with its label
/// similarity, when there is one).
pub(crate) fn grounder<'m>(scene: &Scene, map: &'m SemanticMap, options: &Options) -> Grounder<'m> {
    let grounder = Grounder::new(map, options.frame.in_scene(scene))
        .with_config(options.comparators)
        .with_graded(!options.strict);
    match &options.label_similarity {
        None => grounder,
        Some(hook) => {
            let similarity = hook.similarity.clone();
            let matcher = LabelMatcher::new().with_similarity(
                move |referent: &str, label: &str| similarity.similarity(referent, label),
                hook.threshold,
            );
            grounder.with_matcher(matcher)
        }
    }
}
