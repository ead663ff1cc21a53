//! Reading a scene in any supported form.

use std::path::Path;

use limp_scene_io::Scene;

use crate::error::{Error, Result};

/// Reads a scene MCAP, or a scene spec when the file name ends in `.json` (any case).
///
/// # Errors
/// [`Error::Scene`] naming the file, with the reader's error as its source.
pub fn load_scene(path: &Path) -> Result<Scene> {
    let is_spec = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("json"));
    let scene = if is_spec {
        Scene::from_spec_file(path)
    } else {
        limp_scene_io::read_scene_mcap(path)
    };
    scene.map_err(|source| Error::Scene {
        path: path.to_owned(),
        source,
    })
}
