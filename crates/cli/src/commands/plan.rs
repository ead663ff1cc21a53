//! `limp plan` (DESIGN §7), the main job: instruction -> CRD-LTL (offline translator by
//! default, the LLM, or a given `--ltl`) -> task automaton -> grounded referents -> TPSMs
//! and FMT* paths -> a verified plan, written as plan JSON (`--output`), a top-down SVG
//! (`--svg`), a plan MCAP with every TPSM for Foxglove (`--mcap-out`) and summarised on
//! stdout. Exit 1 when no plan exists (the reason names the
//! failing subgoal), 2 on bad input.

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::Context;
use limp_crd::Grounder;
use limp_ltl::{Atom, Formula};
use limp_planner::{Environment, Plan, PlanOutcome, PlannerConfig, Step, StepMap, StepSkill};
use limp_scene_io::{PathLayer, PlanLayers, Scene, TpsmLayer};
use limp_tpsm::CellValue;
use limp_translate::{OfflineTranslator, Translator};

use crate::commands::ground::{FrameArg, comparator_config, load_scene};
use crate::diagnostics::render_parse_error;
use crate::exit::Status;
use crate::llm_args::{self, DialogArgs, LlmArgs, PlannerKind};

/// Which translator turns the instruction into CRD-LTL.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum TranslatorArg {
    /// The deterministic offline translator (no network).
    Offline,
    /// Two-stage prompting of an OpenAI-compatible LLM (`LIMP_LLM_*`).
    Llm,
}

/// Arguments of `limp plan`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The instruction in English (optional when `--ltl` is given).
    #[arg(long)]
    instruction: Option<String>,
    /// The scene: a scene MCAP, or a scene spec JSON (`*.json`).
    #[arg(long)]
    map: PathBuf,
    /// The CRD-LTL formula to plan; skips translation.
    #[arg(long)]
    ltl: Option<String>,
    /// Which translator to use when no `--ltl` is given.
    #[arg(long, value_enum, default_value_t = TranslatorArg::Offline)]
    translator: TranslatorArg,
    /// LIMP, or one of the paper's LLM baselines whose skill steps run through the same
    /// grounding, FMT* and verifier.
    #[arg(long, value_enum, default_value_t = PlannerKind::Limp)]
    planner: PlannerKind,
    /// Write the plan JSON here (atomically).
    #[arg(long, short)]
    output: Option<PathBuf>,
    /// Write a top-down SVG of the plan here (atomically).
    #[arg(long)]
    svg: Option<PathBuf>,
    /// Write a plan MCAP here (atomically): the scene, each navigation step's TPSM and
    /// the path, for Foxglove (`docs/scene-mcap.md`).
    #[arg(long)]
    mcap_out: Option<PathBuf>,
    /// θ: `near[x]` holds within this many metres of x, in the plane.
    #[arg(long, default_value_t = 1.0)]
    near: f64,
    /// FMT* samples per navigation subgoal (doubled on failure, up to 8x).
    #[arg(long, default_value_t = 2000)]
    fmt_samples: usize,
    /// Seed of FMT*'s sampler.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Where "left", "in front" and "above" are read.
    #[arg(long, value_enum, default_value_t = FrameArg::Viewer)]
    frame: FrameArg,
    /// Override a comparator threshold, metres (repeatable): `isleftof=0.2`.
    #[arg(long = "comparator-threshold", value_name = "NAME=VALUE")]
    comparator_threshold: Vec<String>,
    #[command(flatten)]
    llm: LlmArgs,
    #[command(flatten)]
    dialog: DialogArgs,
}

/// Runs `limp plan`.
pub fn run(args: Args) -> anyhow::Result<Status> {
    let comparators = comparator_config(&args.comparator_threshold)?;
    let scene = load_scene(&args.map)?;
    let formula = match formula(&args)? {
        Some(f) => f,
        None => return Ok(Status::NoAnswer),
    };
    let config = PlannerConfig {
        near_threshold: args.near,
        samples: args.fmt_samples,
        max_samples: args.fmt_samples.saturating_mul(8),
        seed: args.seed,
        ..PlannerConfig::default()
    };
    let map = scene.semantic_map();
    let frame = args.frame.in_scene(&scene);
    let grounder = Grounder::new(&map, frame).with_config(comparators);
    let env = environment(&scene);
    let (outcome, maps) = limp_planner::plan_with_maps(
        &formula,
        args.instruction.as_deref(),
        scene.name(),
        &env,
        &grounder,
        &config,
    )
    .context("cannot plan")?;
    let plan = match outcome {
        PlanOutcome::Planned(plan) => plan,
        PlanOutcome::Infeasible(why) => {
            writeln!(std::io::stderr().lock(), "{why}")?;
            return Ok(Status::NoAnswer);
        }
    };
    let json = match (&args.output, &args.mcap_out) {
        (None, None) => String::new(),
        _ => plan.to_json().context("cannot serialise the plan")?,
    };
    if let Some(path) = &args.output {
        write_atomic(path, format!("{json}\n").as_bytes())?;
    }
    if let Some(path) = &args.mcap_out {
        let layers = plan_layers(&scene, &plan, &maps, json);
        limp_scene_io::write_plan_mcap(&scene, &layers, path)
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    if let Some(path) = &args.svg {
        write_atomic(path, crate::svg::plan_svg(&scene, &plan).as_bytes())?;
    }
    let mut stdout = std::io::stdout().lock();
    write_summary(&mut stdout, &plan)?;
    stdout.flush()?;
    if !plan.verified {
        writeln!(
            std::io::stderr().lock(),
            "the verifier rejected the plan: {}",
            plan.verification_error
                .as_deref()
                .unwrap_or("unknown reason")
        )?;
        return Ok(Status::NoAnswer);
    }
    Ok(Status::Success)
}

/// The formula to plan: `--ltl`, a baseline planner's skill sequence, or the translation
/// of `--instruction`. `None` when the translator could not understand the instruction
/// (the reason is printed).
fn formula(args: &Args) -> anyhow::Result<Option<Formula<Atom>>> {
    if let Some(text) = &args.ltl {
        let f = limp_ltl::parse(text).map_err(|e| {
            anyhow::Error::msg(render_parse_error(text, &e))
                .context("the --ltl formula does not parse")
        })?;
        return Ok(Some(f));
    }
    let Some(instruction) = args.instruction.as_deref() else {
        anyhow::bail!("give --instruction TEXT or --ltl FORMULA");
    };
    if instruction.trim().is_empty() {
        anyhow::bail!("--instruction is empty: give an instruction in English, or --ltl FORMULA");
    }
    if let Some((_, f)) = llm_args::plan_baseline(&args.llm, args.planner, instruction)? {
        return Ok(Some(f));
    }
    match args.translator {
        TranslatorArg::Llm => Ok(Some(
            llm_args::translate(&args.llm, &args.dialog, instruction)?.formula,
        )),
        TranslatorArg::Offline => {
            let translator = OfflineTranslator::new();
            match translator.translate(instruction) {
                Ok(t) => {
                    let t =
                        llm_args::verify_translation(&args.dialog, instruction, t, &translator)?;
                    Ok(Some(t.formula))
                }
                Err(e) => {
                    writeln!(
                        std::io::stderr().lock(),
                        "cannot translate the instruction: {e}"
                    )?;
                    Ok(None)
                }
            }
        }
    }
}

/// The planning environment of a scene: its navigation grid, the robot's start and
/// footprint.
pub fn environment(scene: &Scene) -> Environment<'_> {
    Environment::new(scene.nav_grid(), scene.robot().start, scene.robot_radius())
}

/// The human summary: formula, referents, subgoals with distances, verdict.
fn write_summary(out: &mut impl Write, plan: &Plan) -> std::io::Result<()> {
    if let Some(instruction) = &plan.instruction {
        writeln!(out, "instruction: {instruction}")?;
    }
    writeln!(out, "formula:     {}", plan.formula)?;
    writeln!(out, "referents:")?;
    for r in &plan.referents {
        let ids: Vec<&str> = r.resolved.iter().map(|i| i.id.as_str()).collect();
        writeln!(out, "  {} -> {}", r.crd, ids.join(", "))?;
    }
    writeln!(out, "steps:")?;
    for (k, step) in plan.steps.iter().enumerate() {
        writeln!(out, "  {}. {}", k + 1, step_label(step))?;
        if let Some(subgoal) = &step.subgoal {
            writeln!(out, "     subgoal: {subgoal}")?;
        }
    }
    writeln!(out, "total length: {:.2} m", plan.total_length_m)?;
    writeln!(
        out,
        "verified: {}",
        if plan.verified { "yes" } else { "NO" }
    )
}

/// A step in a few words: `go near sofa_1 (4.20 m)`, `pick mug_1`.
pub(crate) fn step_label(step: &Step) -> String {
    let target = step.target_id.as_deref().unwrap_or("-");
    match step.skill {
        StepSkill::Near => format!("go near {target} ({:.2} m)", step.length_m.unwrap_or(0.0)),
        StepSkill::Move => format!("move ({:.2} m)", step.length_m.unwrap_or(0.0)),
        StepSkill::Pick => format!("pick {target}"),
        StepSkill::Release => format!("release at {target}"),
    }
}

/// The plan's layers for the plan MCAP: each navigation step's TPSM and path.
fn plan_layers(scene: &Scene, plan: &Plan, maps: &[StepMap], json: String) -> PlanLayers {
    let grid = scene.nav_grid();
    let tpsms = maps
        .iter()
        .map(|m| {
            let mut goal = vec![false; m.tpsm.values().len()];
            for &cell in &m.goal_cells {
                if let Some(g) = goal.get_mut(grid.index(cell)) {
                    *g = true;
                }
            }
            TpsmLayer {
                step: m.step,
                subgoal: plan
                    .steps
                    .get(m.step)
                    .and_then(|s| s.subgoal.clone())
                    .unwrap_or_default(),
                values: m
                    .tpsm
                    .values()
                    .iter()
                    .map(|v| CellValue::as_i8(*v))
                    .collect(),
                goal,
            }
        })
        .collect();
    let paths = plan
        .steps
        .iter()
        .enumerate()
        .filter_map(|(k, step)| {
            step.path.as_ref().map(|points| PathLayer {
                step: k,
                label: step_label(step),
                points: points.clone(),
            })
        })
        .collect();
    PlanLayers {
        tpsms,
        paths,
        plan_json: Some(json),
    }
}

/// Writes `bytes` to `path` atomically (a temporary file in the same folder, renamed).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    limp_scene_io::scene_mcap::write_atomic(path, bytes)
        .with_context(|| format!("cannot write {}", path.display()))
}
