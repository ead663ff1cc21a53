//! `limp scene`: `build` voxelises a scene spec into a scene MCAP (written
//! atomically); `inspect` summarises a scene MCAP (or spec): bounds, resolution,
//! occupancy, robot and a table of objects. Bad specs and corrupt MCAPs exit 2 with the
//! file and the field or topic at fault.

use std::fmt::Write as _;
use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::Context;
use limp_scene_io::Scene;
use serde_json::json;

use crate::exit::Status;

/// Arguments of `limp scene`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(subcommand)]
    command: SceneCommand,
}

#[derive(Debug, clap::Subcommand)]
enum SceneCommand {
    /// Voxelise a scene spec (JSON) into a scene MCAP.
    Build {
        /// The scene spec (`docs/scene-mcap.md`).
        spec: PathBuf,
        /// Where to write the scene MCAP.
        #[arg(short, long)]
        output: PathBuf,
    },
    /// Summarise a scene: bounds, resolution, occupancy, robot, objects.
    Inspect {
        /// A scene MCAP, or a scene spec (`*.json`).
        map: PathBuf,
        /// Print one JSON object instead of the text summary.
        #[arg(long)]
        json: bool,
    },
}

/// Runs `limp scene`.
pub fn run(args: Args) -> anyhow::Result<Status> {
    match args.command {
        SceneCommand::Build { spec, output } => build(&spec, &output),
        SceneCommand::Inspect { map, json } => inspect(&map, json),
    }
}

fn build(spec: &Path, output: &Path) -> anyhow::Result<Status> {
    let scene = Scene::from_spec_file(spec)
        .with_context(|| format!("cannot build the scene spec {}", spec.display()))?;
    limp_scene_io::write_scene_mcap(&scene, output)
        .with_context(|| format!("cannot write {}", output.display()))?;
    let v = scene.voxels();
    let [nx, ny, nz] = v.dims();
    let mut out = std::io::stdout().lock();
    writeln!(
        out,
        "wrote {}: scene `{}`, {nx} x {ny} x {nz} voxels at {} m ({:.2}% occupied), {} objects, {} obstacles",
        output.display(),
        scene.name(),
        scene.resolution(),
        100.0 * v.occupied_fraction(),
        scene.objects().len(),
        scene.obstacles().len(),
    )?;
    Ok(Status::Success)
}

fn v3(p: &[f64]) -> String {
    format!(
        "[{}]",
        p.iter()
            .map(|x| format!("{x}"))
            .collect::<Vec<_>>()
            .join(", ")
    )
}

fn inspect(path: &Path, as_json: bool) -> anyhow::Result<Status> {
    let scene = limp_pipeline::load_scene(path)?;
    let v = scene.voxels();
    let nav = scene.nav_grid();
    let b = scene.bounds();
    let r = scene.robot();
    let mut out = std::io::stdout().lock();
    if as_json {
        let objects: Vec<_> = scene
            .objects()
            .iter()
            .map(|o| {
                json!({
                    "id": o.id, "label": o.label,
                    "center": [o.center.x, o.center.y, o.center.z],
                    "size": o.size.map(|s| [s.x, s.y, s.z]),
                    "score": o.score, "obstacle": o.obstacle,
                })
            })
            .collect();
        let summary = json!({
            "name": scene.name(),
            "frame": scene.frame(),
            "bounds": {"min": [b.min.x, b.min.y, b.min.z], "max": [b.max.x, b.max.y, b.max.z]},
            "resolution": scene.resolution(),
            "voxels": {"dims": v.dims(), "occupied": v.occupied_count(),
                       "occupied_fraction": v.occupied_fraction()},
            "nav": {"dims": nav.dims(), "occupied_fraction": nav.occupied_fraction()},
            "robot": {"start": [r.start.x, r.start.y, r.start.z], "yaw": r.yaw,
                      "radius": r.radius, "height": r.height, "urdf": r.urdf},
            "obstacles": scene.obstacles().len(),
            "objects": objects,
        });
        writeln!(out, "{}", serde_json::to_string_pretty(&summary)?)?;
        return Ok(Status::Success);
    }
    let [nx, ny, nz] = v.dims();
    let mut s = String::new();
    writeln!(s, "scene       {} (frame {})", scene.name(), scene.frame())?;
    if let Some(d) = scene.description() {
        writeln!(s, "            {d}")?;
    }
    writeln!(
        s,
        "bounds      {} .. {} m",
        v3(b.min.coords.as_slice()),
        v3(b.max.coords.as_slice())
    )?;
    writeln!(
        s,
        "resolution  {} m ({nx} x {ny} x {nz} voxels)",
        scene.resolution()
    )?;
    writeln!(
        s,
        "occupancy   {:.2}% of voxels ({} occupied); {:.2}% of the navigation grid",
        100.0 * v.occupied_fraction(),
        v.occupied_count(),
        100.0 * nav.occupied_fraction()
    )?;
    write!(
        s,
        "robot       start {}, yaw {} rad, radius {} m, height {} m",
        v3(r.start.coords.as_slice()),
        r.yaw,
        r.radius,
        r.height
    )?;
    if let Some(u) = &r.urdf {
        write!(s, " (from {u}")?;
        if let Some(f) = &r.footprint {
            write!(
                s,
                ": footprint {:.3} x {:.3} m, height {:.3} m",
                f.length, f.width, f.height
            )?;
        }
        write!(s, ")")?;
    }
    writeln!(s)?;
    writeln!(s, "obstacles   {}", scene.obstacles().len())?;
    writeln!(s, "objects     {}", scene.objects().len())?;
    let rows: Vec<[String; 6]> = scene
        .objects()
        .iter()
        .map(|o| {
            [
                o.id.clone(),
                o.label.clone(),
                v3(o.center.coords.as_slice()),
                o.size.map_or("-".to_owned(), |z| v3(z.as_slice())),
                o.score.map_or("-".to_owned(), |x| format!("{x}")),
                if o.obstacle { "yes" } else { "no" }.to_owned(),
            ]
        })
        .collect();
    if !rows.is_empty() {
        let header = ["id", "label", "center", "size", "score", "obstacle"].map(str::to_owned);
        let mut widths = header.clone().map(|h| h.len());
        for row in &rows {
            for (w, cell) in widths.iter_mut().zip(row) {
                *w = (*w).max(cell.chars().count());
            }
        }
        for row in std::iter::once(&header).chain(&rows) {
            let line: Vec<String> = row
                .iter()
                .zip(widths)
                .map(|(cell, w)| format!("{cell:<w$}"))
                .collect();
            writeln!(s, "  {}", line.join("  ").trim_end())?;
        }
    }
    out.write_all(s.as_bytes())?;
    Ok(Status::Success)
}
