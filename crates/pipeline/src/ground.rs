//! Grounding a referent descriptor in a scene, with the grounder every stage uses.

use limp_crd::{Grounder, LabelMatcher, Referent, Resolution, SemanticMap};
use limp_scene_io::Scene;
use limp_translate::dialog::MatchedObject;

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
/// similarity, when there is one, and its pins).
pub(crate) fn grounder<'m>(scene: &Scene, map: &'m SemanticMap, options: &Options) -> Grounder<'m> {
    let grounder = Grounder::new(map, options.frame.in_scene(scene))
        .with_config(options.comparators)
        .with_graded(!options.strict)
        .with_pins(options.pins.clone());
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

/// The objects `referent` grounds to with `grounder` (over `scene`'s semantic map), as the
/// interactive dialog lists them (planar distance from the robot's start); `Err` says why
/// there are none.
pub(crate) fn matched_objects(
    grounder: &Grounder<'_>,
    scene: &Scene,
    referent: &Referent,
) -> std::result::Result<Vec<MatchedObject>, String> {
    let resolution = grounder.ground(referent).map_err(|e| e.to_string())?;
    if let Some(failure) = grounder.diagnose(&resolution) {
        return Err(failure.to_string());
    }
    let start = scene.robot().start;
    Ok(resolution
        .instances(grounder.map())
        .map(|i| MatchedObject {
            id: i.id.clone(),
            label: i.label.clone(),
            x: i.center.x,
            y: i.center.y,
            distance: (i.center.x - start.x).hypot(i.center.y - start.y),
        })
        .collect())
}
