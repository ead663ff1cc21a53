//! `limp plan`, the main job: instruction -> CRD-LTL (offline translator by default, the
//! LLM, a baseline, or a given `--ltl`) -> task automaton -> grounded referents -> TPSMs
//! and FMT* paths -> a verified plan, written as plan JSON (`--output`), a top-down SVG
//! (`--svg`), a plan MCAP with every TPSM and the robot moving along the path for
//! Foxglove (`--mcap-out`) and summarised on stdout. The pipeline is `limp_pipeline`'s;
//! this is its shell. Exit 1 when no plan exists (the reason names the failing subgoal),
//! 2 on bad input.

use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::Context;
use limp_ltl::{Atom, Formula};
use limp_pipeline::{Options, Plan, PlanOutcome, Translator, step_label};
use limp_scene_io::Scene;

use crate::diagnostics::render_parse_error;
use crate::exit::Status;
use crate::grounding_args::GroundingArgs;
use crate::llm_args::{self, DialogArgs, LlmArgs, PlannerKind};
use crate::ranges::{MAX_FMT_SAMPLES, MAX_NEAR, positive_up_to};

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
    /// Write a plan MCAP here (atomically): the scene, each navigation step's TPSM, the
    /// path and the robot moving along it, for Foxglove (`docs/scene-mcap.md`).
    #[arg(long)]
    mcap_out: Option<PathBuf>,
    /// θ: `near[x]` holds within this many metres of x, in the plane (more than 0, at
    /// most 1000).
    #[arg(long, default_value_t = Options::default().near,
          value_parser = positive_up_to(MAX_NEAR))]
    near: f64,
    /// FMT* samples per navigation subgoal (doubled on failure, up to 8x; 1 to 100000).
    #[arg(long, default_value_t = Options::default().fmt_samples,
          value_parser = positive_up_to(MAX_FMT_SAMPLES))]
    fmt_samples: usize,
    /// Seed of FMT*'s sampler.
    #[arg(long, default_value_t = Options::default().seed)]
    seed: u64,
    #[command(flatten)]
    grounding: GroundingArgs,
    #[command(flatten)]
    llm: LlmArgs,
    #[command(flatten)]
    dialog: DialogArgs,
}

/// Runs `limp plan`.
pub fn run(args: Args) -> anyhow::Result<Status> {
    let mut options = args.grounding.options()?;
    options.near = args.near;
    options.fmt_samples = args.fmt_samples;
    options.seed = args.seed;
    let scene = limp_pipeline::load_scene(&args.map)?;
    let (formula, pins) = match formula(&args, &scene, &options)? {
        Some(f) => f,
        None => return Ok(Status::NoAnswer),
    };
    options.pins.extend(pins);
    let run = match limp_pipeline::plan(&scene, &formula, args.instruction.as_deref(), &options) {
        Err(e) if crate::exit::is_no_answer(&e) => {
            crate::exit::write_chain(&mut std::io::stderr().lock(), "no answer", &e)?;
            return Ok(Status::NoAnswer);
        }
        run => run?,
    };
    let plan = match run.outcome {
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
        let layers = limp_pipeline::plan_layers(&scene, &plan, &run.maps, json);
        limp_scene_io::write_plan_mcap(&scene, &layers, path)
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    if let Some(path) = &args.svg {
        write_atomic(
            path,
            crate::svg::plan_svg(&scene, &plan, &formula, options.frame).as_bytes(),
        )?;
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

/// Referents pinned to one instance in the dialog (canonical descriptor → instance id).
type Pins = BTreeMap<String, String>;

/// The formula to plan: `--ltl`, a baseline planner's skill sequence, or the translation
/// of `--instruction`, with the referents pinned in the dialog (which grounds them in
/// `scene` under `options`). `None` when the offline translator could not understand the
/// instruction (the reason is printed).
fn formula(
    args: &Args,
    scene: &Scene,
    options: &Options,
) -> anyhow::Result<Option<(Formula<Atom>, Pins)>> {
    if let Some(text) = &args.ltl {
        let f = limp_ltl::parse(text).map_err(|e| {
            anyhow::Error::msg(render_parse_error(text, &e))
                .context("the --ltl formula does not parse")
        })?;
        return Ok(Some((f, BTreeMap::new())));
    }
    let Some(instruction) = args.instruction.as_deref() else {
        anyhow::bail!("give --instruction TEXT or --ltl FORMULA");
    };
    if instruction.trim().is_empty() {
        anyhow::bail!("--instruction is empty: give an instruction in English, or --ltl FORMULA");
    }
    let translator = match (args.planner.baseline(), args.translator) {
        (Some(baseline), _) => Translator::Baseline {
            baseline,
            config: llm_args::config(&args.llm)?,
        },
        (None, TranslatorArg::Llm) => Translator::Llm(llm_args::config(&args.llm)?),
        (None, TranslatorArg::Offline) => Translator::Offline,
    };
    match llm_args::translate(
        &translator,
        &args.dialog,
        instruction,
        Some((scene, options)),
    ) {
        Ok(t) => Ok(Some((t.formula, t.pins))),
        Err(limp_pipeline::Error::Translate(e)) => {
            writeln!(
                std::io::stderr().lock(),
                "cannot translate the instruction: {e}"
            )?;
            Ok(None)
        }
        Err(e) => Err(e.into()),
    }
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
        for nearest in &r.nearest_matches {
            writeln!(out, "    nearest match: {nearest}")?;
        }
        if let Some(a) = &r.ambiguity {
            writeln!(
                out,
                "    ambiguous: one object meant, {} match; the plan chose {} ({}; --strict refuses)",
                ids.len(),
                a.chosen.join(", "),
                a.why
            )?;
        }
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

/// Writes `bytes` to `path` atomically (a temporary file in the same folder, renamed).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    limp_scene_io::write_atomic(path, bytes)
        .with_context(|| format!("cannot write {}", path.display()))
}
