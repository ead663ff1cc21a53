//! `limp fmt`: run FMT* on one benchmark problem (`fmt-bench-problem/1`) and
//! report outcome, cost, solve time and counters. The solve time excludes reading and
//! parsing the file and building the checker (reported as `setup_ms`).

use std::path::PathBuf;
use std::time::{Duration, Instant};

use anyhow::Context;
use limp_bench::checkers::{DiscBoxes, VoxelEdt};
use limp_bench::{Collision, Problem, RunOptions};
use limp_fmt_star::{
    SmoothingConfig, ValidityChecker, check_motion_discrete, nearest_k, shortcut, smooth,
};

use crate::exit::Status;
use crate::ranges::{
    MAX_BENCH_SAMPLES, MAX_NEIGHBOUR_ENTRIES, MAX_RADIUS_MULTIPLIER, MAX_TIME_LIMIT, positive_up_to,
};

/// Arguments of `limp fmt`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The problem file (JSON, format `fmt-bench-problem/1`).
    #[arg(long)]
    pub problem: PathBuf,
    /// Number of samples n (1 to 1000000).
    #[arg(long, default_value_t = 1000, value_parser = positive_up_to(MAX_BENCH_SAMPLES))]
    pub samples: usize,
    /// Sampler seed (equal seeds give equal plans).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Print one JSON object on one line instead of text.
    #[arg(long)]
    pub json: bool,
    /// Use the connection radius instead of k-nearest neighbourhoods.
    #[arg(long)]
    pub radius: bool,
    /// Order the open set by cost-to-come plus the cost-to-go lower bound.
    #[arg(long)]
    pub heuristic: bool,
    /// Do not cache failed motion checks.
    #[arg(long)]
    pub no_cache: bool,
    /// Radius multiplier η (more than 0, at most 10).
    #[arg(long, default_value_t = 1.1, value_parser = positive_up_to(MAX_RADIUS_MULTIPLIER))]
    pub radius_multiplier: f64,
    /// Stop after this many seconds (outcome `timeout`; more than 0, at most 86400).
    #[arg(long, value_parser = positive_up_to(MAX_TIME_LIMIT))]
    pub time_limit: Option<f64>,
    /// Include the path waypoints in the JSON output.
    #[arg(long)]
    pub path: bool,
    /// Also smooth the shortcut path (a convex program solved with clarabel inside free
    /// boxes, checked, falling back to the shortcut path); reports `smoothed`,
    /// `smooth_cost`, `smooth_ms` (not part of `solve_ms`).
    #[arg(long)]
    pub smooth: bool,
}

/// The smoothing post-process of one run.
struct SmoothOut {
    applied: bool,
    cost: f64,
    millis: f64,
    /// Every waypoint valid and every motion valid at 1/8 of the edge-check spacing.
    rechecked: bool,
    path: Vec<Vec<f64>>,
}

fn smooth_with<const D: usize, V: ValidityChecker>(
    checker: &V,
    raw: &[Vec<f64>],
    fine: f64,
) -> anyhow::Result<SmoothOut> {
    let path = raw
        .iter()
        .map(|p| <[f64; D]>::try_from(p.as_slice()))
        .collect::<Result<Vec<_>, _>>()
        .context("path waypoint of the wrong dimension")?;
    let t = Instant::now();
    let short = shortcut(&path, checker);
    let s = smooth(&short, checker, &SmoothingConfig::default());
    let millis = t.elapsed().as_secs_f64() * 1e3;
    let mut scratch = [0.0; D];
    let rechecked = s.path.iter().all(|p| checker.is_valid(p))
        && s.path.windows(2).all(|w| {
            check_motion_discrete(&w[0], &w[1], fine, &mut scratch, |q| checker.is_valid(q))
        });
    Ok(SmoothOut {
        applied: s.applied,
        cost: s.length,
        millis,
        rechecked,
        path: s.path.iter().map(|p| p.to_vec()).collect(),
    })
}

/// Shortcuts and smooths `raw` (the FMT* path) under the problem's validity rule.
fn smooth_path(problem: &Problem, raw: &[Vec<f64>]) -> anyhow::Result<SmoothOut> {
    let fine = problem.edge_check_resolution / 8.0;
    let no_checker = || anyhow::anyhow!("no checker for this problem's collision type");
    match (&problem.collision, problem.dim) {
        (Collision::DiscVsBoxes, 2) => {
            smooth_with::<2, _>(&DiscBoxes::<2>::from_problem(problem), raw, fine)
        }
        (Collision::DiscVsBoxes, 3) => {
            smooth_with::<3, _>(&DiscBoxes::<3>::from_problem(problem), raw, fine)
        }
        (Collision::VoxelEdt { .. }, 2) => smooth_with::<2, _>(
            &VoxelEdt::<2>::from_problem(problem).ok_or_else(no_checker)?,
            raw,
            fine,
        ),
        (Collision::VoxelEdt { .. }, 3) => smooth_with::<3, _>(
            &VoxelEdt::<3>::from_problem(problem).ok_or_else(no_checker)?,
            raw,
            fine,
        ),
        (_, d) => anyhow::bail!("smoothing supports 2 and 3 dimensions, not {d}"),
    }
}

/// Peak resident set size of this process in KiB (Linux `VmHWM`), if known.
fn peak_rss_kib() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

/// Refuses a k-nearest run whose neighbour lists (n · k entries) would exceed
/// [`MAX_NEIGHBOUR_ENTRIES`]: k grows as (2η)^d, so a large η in many dimensions does.
fn check_neighbourhoods(dim: usize, samples: usize, radius_multiplier: f64) -> anyhow::Result<()> {
    let k = nearest_k(dim, samples, radius_multiplier);
    let entries = samples.saturating_mul(k);
    anyhow::ensure!(
        entries <= MAX_NEIGHBOUR_ENTRIES,
        "--samples {samples} with --radius-multiplier {radius_multiplier} in {dim} dimensions \
         keeps {k} neighbours per sample, {entries} in all (at most {MAX_NEIGHBOUR_ENTRIES}); \
         lower either flag, or use --radius"
    );
    Ok(())
}

/// Runs `limp fmt`.
pub fn run(args: Args) -> anyhow::Result<Status> {
    let shown = args.problem.display();
    let text = std::fs::read_to_string(&args.problem)
        .with_context(|| format!("reading problem {shown}"))?;
    let parsing = || format!("parsing problem {shown}");
    let text = limp_scene_io::text::refuse_bom(&text).with_context(parsing)?;
    let problem = Problem::from_json(text).with_context(parsing)?;
    let time_limit = args.time_limit.map(Duration::from_secs_f64);
    if !args.radius {
        check_neighbourhoods(problem.dim, args.samples, args.radius_multiplier)?;
    }
    let opts = RunOptions {
        samples: args.samples,
        seed: args.seed,
        nearest_k: !args.radius,
        heuristics: args.heuristic,
        cache_collision_checks: !args.no_cache,
        radius_multiplier: args.radius_multiplier,
        shortcut: true,
        time_limit,
    };
    let report =
        limp_bench::run(&problem, &opts).with_context(|| format!("running problem {shown}"))?;
    let smoothed = match (args.smooth, report.success) {
        (true, true) => Some(
            smooth_path(&problem, &report.path)
                .with_context(|| format!("smoothing the path of {shown}"))?,
        ),
        _ => None,
    };
    let mut out = std::io::stdout().lock();
    use std::io::Write;
    if args.json {
        let mut value = serde_json::to_value(&report).context("serialising the report")?;
        if let Some(obj) = value.as_object_mut() {
            if !args.path {
                obj.remove("path");
            }
            if let Some(sm) = &smoothed {
                obj.insert("smoothed".to_owned(), sm.applied.into());
                obj.insert("smooth_cost".to_owned(), sm.cost.into());
                obj.insert("smooth_ms".to_owned(), sm.millis.into());
                obj.insert("smooth_rechecked".to_owned(), sm.rechecked.into());
                if args.path {
                    obj.insert("smooth_path".to_owned(), sm.path.clone().into());
                }
            }
            obj.insert("peak_rss_kib".to_owned(), peak_rss_kib().into());
        }
        writeln!(
            out,
            "{}",
            serde_json::to_string(&value).context("serialising the report")?
        )?;
    } else {
        let fmt_opt = |v: Option<f64>| v.map_or("-".to_owned(), |c| format!("{c:.4}"));
        writeln!(
            out,
            "problem {}: {} ({} samples, seed {})",
            report.problem, report.outcome, report.samples, report.seed
        )?;
        writeln!(
            out,
            "cost {} (shortcut {}, reference {})",
            fmt_opt(report.cost),
            fmt_opt(report.shortcut_cost),
            fmt_opt(report.reference_cost)
        )?;
        writeln!(
            out,
            "solve {:.2} ms, setup {:.2} ms; {} collision checks, {} expanded, k = {}",
            report.solve_ms, report.setup_ms, report.collision_checks, report.expanded, report.k
        )?;
        if let Some(sm) = &smoothed {
            writeln!(
                out,
                "smoothed: {} (cost {:.4}, {:.2} ms, 8x denser re-check {})",
                if sm.applied {
                    "yes"
                } else {
                    "no, kept the shortcut path"
                },
                sm.cost,
                sm.millis,
                if sm.rechecked {
                    "passed"
                } else {
                    "failed (informational: the contract is the edge-check spacing)"
                }
            )?;
        }
    }
    if report.success {
        Ok(Status::Success)
    } else {
        if !args.json {
            writeln!(out, "no path: {}", report.outcome)?;
        }
        Ok(Status::NoAnswer)
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, reason = "tests")]
    use super::*;

    /// `--smooth` on the real 2D and 3D benchmark problems: the smoothed path keeps the
    /// endpoints, is not longer than the shortcut path, and passes the problem's checker
    /// (the 2D one also 8x denser than the edge-check spacing).
    #[test]
    fn smoothing_real_problems_is_valid_and_not_longer() {
        let dir = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../../shared/bench/problems/"
        );
        for (name, dense) in [
            ("2d_boxes50_seed1", true),
            ("3d_voxel_boxes80_seed1", false),
        ] {
            let text = std::fs::read_to_string(format!("{dir}{name}.json")).unwrap();
            let problem = Problem::from_json(&text).unwrap();
            let opts = RunOptions {
                samples: 1500,
                seed: 3,
                ..RunOptions::default()
            };
            let report = limp_bench::run(&problem, &opts).unwrap();
            assert!(report.success, "{name}");
            let sm = smooth_path(&problem, &report.path).unwrap();
            assert!(sm.cost <= report.shortcut_cost.unwrap() + 1e-9, "{name}");
            assert_eq!(sm.path.first(), report.path.first());
            assert_eq!(sm.path.last(), report.path.last());
            assert!(sm.rechecked || !dense, "{name}");
            let fine = problem.edge_check_resolution;
            let checker_ok = match problem.dim {
                2 => {
                    let c = DiscBoxes::<2>::from_problem(&problem);
                    sm.path.windows(2).all(|w| c.check_motion(&w[0], &w[1]))
                }
                _ => {
                    let c = VoxelEdt::<3>::from_problem(&problem).unwrap();
                    sm.path.windows(2).all(|w| c.check_motion(&w[0], &w[1]))
                }
            };
            assert!(checker_ok && fine > 0.0, "{name}");
        }
    }
}
