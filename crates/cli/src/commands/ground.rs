//! `limp ground` (DESIGN §7): resolve a composable referent descriptor against a scene's
//! referent semantic map and print the matching instance ids — one per line, or one JSON
//! object with the explanation (`--json`). Exit 1 when nothing matches (with the reason
//! and the scene's closest labels), 2 on a bad descriptor, threshold or scene.

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::Context;
use limp_crd::{ComparatorConfig, Error as CrdError, Frame, Grounder, Resolution, SemanticMap};
use limp_scene_io::Scene;
use serde_json::{Value, json};

use crate::diagnostics::render_parse_error;
use crate::exit::Status;

/// The frame comparator directions are read in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum FrameArg {
    /// The robot's start pose (REP-103: x forward, y left, z up).
    Viewer,
    /// The scene's map frame.
    Map,
}

impl FrameArg {
    /// The comparator frame this option selects in `scene` (the viewer is the robot start).
    pub fn in_scene(self, scene: &Scene) -> Frame {
        match self {
            FrameArg::Viewer => Frame::Viewer(scene.robot_start()),
            FrameArg::Map => Frame::Map,
        }
    }
}

/// Arguments of `limp ground`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The scene: a scene MCAP, or a scene spec JSON (`*.json`).
    #[arg(long)]
    map: PathBuf,
    /// Where "left", "in front" and "above" are read.
    #[arg(long, value_enum, default_value_t = FrameArg::Viewer)]
    frame: FrameArg,
    /// Print one JSON object (matches and the full explanation) instead of ids.
    #[arg(long)]
    json: bool,
    /// Override a comparator threshold, metres (repeatable): `isleftof=0.2`. Names:
    /// isbetween, isabove, isbelow, isleftof, isrightof, isinfrontof, isbehind, isnextto,
    /// nextto_center_distance, footprint_margin, footprint_radius.
    #[arg(long = "comparator-threshold", value_name = "NAME=VALUE")]
    comparator_threshold: Vec<String>,
    /// The referent descriptor, e.g. `chair::isleftof(dining_table)`.
    crd: String,
}

/// Runs `limp ground`.
pub fn run(args: Args) -> anyhow::Result<Status> {
    let referent = limp_crd::parse_referent(&args.crd).map_err(|err| {
        anyhow::Error::msg(render_parse_error(&args.crd, &err))
            .context("the referent descriptor does not parse")
    })?;
    let config = comparator_config(&args.comparator_threshold)?;
    let scene = load_scene(&args.map)?;
    let map = scene.semantic_map();
    let frame = args.frame.in_scene(&scene);
    let grounder = Grounder::new(&map, frame).with_config(config);
    let resolution = grounder
        .ground(&referent)
        .context("the referent descriptor is malformed")?;
    let failure = grounder.diagnose(&resolution);

    let mut stdout = std::io::stdout().lock();
    if args.json {
        let report = to_json(&resolution, &map, args.frame, &config, failure.as_ref())?;
        writeln!(stdout, "{}", serde_json::to_string_pretty(&report)?)?;
    } else {
        for id in &resolution.ids {
            writeln!(stdout, "{id}")?;
        }
    }
    stdout.flush()?;
    match failure {
        None => Ok(Status::Success),
        Some(error) => {
            let mut stderr = std::io::stderr().lock();
            writeln!(stderr, "no match: {error}")?;
            Ok(Status::NoAnswer)
        }
    }
}

/// The comparator thresholds of `--comparator-threshold NAME=VALUE` (repeatable) over the
/// defaults.
pub fn comparator_config(assignments: &[String]) -> anyhow::Result<ComparatorConfig> {
    let mut config = ComparatorConfig::default();
    for assignment in assignments {
        config
            .set_from_str(assignment)
            .context("bad --comparator-threshold")?;
    }
    Ok(config)
}

/// Reads a scene MCAP, or a scene spec when the file name ends in `.json`.
pub fn load_scene(path: &Path) -> anyhow::Result<Scene> {
    let is_spec = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("json"));
    let scene = if is_spec {
        Scene::from_spec_file(path)
    } else {
        limp_scene_io::read_scene_mcap(path)
    };
    scene.with_context(|| format!("cannot read the scene {}", path.display()))
}

fn to_json(
    resolution: &Resolution,
    map: &SemanticMap,
    frame: FrameArg,
    config: &ComparatorConfig,
    failure: Option<&CrdError>,
) -> anyhow::Result<Value> {
    let matches: Vec<Value> = resolution
        .instances(map)
        .map(|i| {
            json!({
                "id": i.id,
                "label": i.label,
                "position": [i.center.x, i.center.y, i.center.z],
                "size": i.size.map(|s| [s.x, s.y, s.z]),
                "score": i.score,
            })
        })
        .collect();
    let thresholds: serde_json::Map<String, Value> = ComparatorConfig::NAMES
        .iter()
        .filter_map(|name| Some(((*name).to_owned(), json!(config.get(name)?))))
        .collect();
    let failure = failure.map(|error| {
        let (kind, descriptor, closest) = match error {
            CrdError::UnknownLabel {
                descriptor,
                closest,
                ..
            } => ("unknown_label", descriptor, closest),
            CrdError::NoMatch {
                descriptor,
                closest,
                ..
            } => ("no_match", descriptor, closest),
            _ => ("error", &resolution.descriptor, &Vec::new()),
        };
        json!({
            "kind": kind,
            "descriptor": descriptor,
            "message": error.to_string(),
            "closest_labels": closest,
        })
    });
    Ok(json!({
        "crd": resolution.descriptor,
        "frame": match frame { FrameArg::Viewer => "viewer", FrameArg::Map => "map" },
        "thresholds": thresholds,
        "matches": matches,
        "failure": failure,
        "explanation": serde_json::to_value(&resolution.explanation)?,
    }))
}
