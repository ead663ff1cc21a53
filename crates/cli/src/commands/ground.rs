//! `limp ground`: resolve a composable referent descriptor against a scene's
//! referent semantic map and print the matching instance ids — one per line, or one JSON
//! object with the explanation (`--json`). Exit 1 when nothing matches (with the reason
//! and the scene's closest labels), 2 on a bad descriptor, threshold or scene.

use std::io::Write;
use std::path::PathBuf;

use limp_crd::{ComparatorConfig, Error as CrdError, Resolution, SemanticMap};
use limp_pipeline::FrameChoice;
use serde_json::{Value, json};

use crate::diagnostics::render_parse_error;
use crate::exit::Status;
use crate::grounding_args::GroundingArgs;

/// Arguments of `limp ground`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The scene: a scene MCAP, or a scene spec JSON (`*.json`).
    #[arg(long)]
    map: PathBuf,
    /// Print one JSON object (matches and the full explanation) instead of ids.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    grounding: GroundingArgs,
    /// The referent descriptor, e.g. `chair::isleftof(dining_table)`.
    crd: String,
}

/// Runs `limp ground`.
pub fn run(args: Args) -> anyhow::Result<Status> {
    let referent = limp_crd::parse_referent(&args.crd).map_err(|err| {
        anyhow::Error::msg(render_parse_error(&args.crd, &err))
            .context("the referent descriptor does not parse")
    })?;
    let options = args.grounding.options()?;
    let scene = limp_pipeline::load_scene(&args.map)?;
    let grounding = limp_pipeline::ground(&scene, &referent, &options)?;
    let (resolution, failure) = (&grounding.resolution, grounding.failure);

    let mut stdout = std::io::stdout().lock();
    if args.json {
        let report = to_json(
            resolution,
            &grounding.map,
            options.frame,
            &options.comparators,
            failure.as_ref(),
        )?;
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

fn to_json(
    resolution: &Resolution,
    map: &SemanticMap,
    frame: FrameChoice,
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
        "frame": frame.name(),
        "thresholds": thresholds,
        "matches": matches,
        "failure": failure,
        "explanation": serde_json::to_value(&resolution.explanation)?,
    }))
}
