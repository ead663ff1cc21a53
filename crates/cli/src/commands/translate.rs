//! `limp translate`: an instruction to a CRD-LTL formula, or the evaluation
//! of a translator on a labelled instruction set.
//!
//! ```text
//! limp translate --instruction TEXT [--translator offline|llm] [--json]
//! limp translate --eval fixtures/instructions/dev150.json [--scenes DIR | --no-plan]
//!                [--json] [--rows]
//! ```
//! The formula is the last line of stdout. A refusal prints the span that could not be
//! mapped and exits 1; an empty instruction is bad input (exit 2).
//!
//! `--eval` reports, per category, equivalence with the gold formulas and plan success
//! in the fixture scenes: each translated formula is planned (`limp_pipeline::eval`) in the
//! scene `DIR/coverage.json` assigns to the instruction (or the instruction's own
//! `scene` field); a success is a plan that was found, verified, and whose trace also
//! satisfies the gold formula. `DIR` defaults to `../scenes` beside the set's folder.

use crate::exit::Status;
use anyhow::Context;
use limp_pipeline::eval::FixturePlans;
use limp_pipeline::{Translated, TranslationRecord, Translator};
use limp_translate::eval::{PlanCheck, PlanVerdict};
use limp_translate::{OfflineTranslator, TranslateError, Translator as _};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Which translator to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Backend {
    /// The deterministic offline translator (no network).
    Offline,
    /// The two-stage LLM translator (`docs/llm.md`).
    Llm,
}

/// Arguments of `limp translate`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The instruction to translate.
    #[arg(long, required_unless_present = "eval", conflicts_with = "eval")]
    pub instruction: Option<String>,
    /// Evaluate on a labelled instruction set instead (per-category accuracy).
    #[arg(long, value_name = "FILE")]
    pub eval: Option<PathBuf>,
    /// The translator.
    #[arg(long, value_enum, default_value = "offline")]
    pub translator: Backend,
    /// Print JSON (formula, referents, subgoals, phrase map; or the evaluation report).
    #[arg(long)]
    pub json: bool,
    /// With `--eval`: also list every instruction's outcome.
    #[arg(long, requires = "eval")]
    pub rows: bool,
    /// With `--eval`: the fixture scenes folder (scene specs and `coverage.json`) to plan
    /// every translated instruction in; default `../scenes` beside the set's folder.
    #[arg(
        long,
        value_name = "DIR",
        requires = "eval",
        conflicts_with = "no_plan"
    )]
    pub scenes: Option<PathBuf>,
    /// With `--eval`: only compare formulas, do not plan.
    #[arg(long, requires = "eval")]
    pub no_plan: bool,
    #[command(flatten)]
    pub llm: crate::llm_args::LlmArgs,
    #[command(flatten)]
    pub dialog: crate::llm_args::DialogArgs,
}

/// Runs `limp translate`.
pub fn run(args: Args) -> anyhow::Result<Status> {
    let mut out = std::io::stdout().lock();
    let instruction = args.instruction.as_deref().unwrap_or_default();
    if args.translator == Backend::Llm {
        anyhow::ensure!(
            args.eval.is_none(),
            "`--eval` runs the offline translator only; drop `--translator llm`"
        );
        return crate::llm_args::run_translate(
            &args.llm,
            &args.dialog,
            instruction,
            args.json,
            &mut out,
        );
    }
    if let Some(path) = &args.eval {
        let scenes = if args.no_plan {
            None
        } else {
            Some(match &args.scenes {
                Some(dir) => dir.clone(),
                None => default_scenes_dir(path),
            })
        };
        let options = EvalOptions {
            json: args.json,
            rows: args.rows,
            scenes,
        };
        return evaluate(&OfflineTranslator::new(), path, &options, &mut out);
    }
    match crate::llm_args::translate(&Translator::Offline, &args.dialog, instruction, None) {
        Ok(Translated {
            record: TranslationRecord::Offline(t),
            ..
        }) => {
            if args.json {
                let value = serde_json::json!({
                    "translator": OfflineTranslator::new().name(),
                    "instruction": instruction,
                    "formula": t.formula.to_string(),
                    "referents": t.referents.iter().map(ToString::to_string).collect::<Vec<_>>(),
                    "subgoals": t.subgoals,
                    "phrase_map": t.phrase_map,
                });
                writeln!(out, "{}", serde_json::to_string_pretty(&value)?)?;
            } else {
                writeln!(out, "Referents:")?;
                for r in &t.referents {
                    writeln!(out, "  * {r}")?;
                }
                writeln!(out, "Subgoals:")?;
                for (i, s) in t.subgoals.iter().enumerate() {
                    writeln!(out, "  {}. {s}", i + 1)?;
                }
                writeln!(out, "{}", t.formula)?;
            }
            Ok(Status::Success)
        }
        Ok(_) => anyhow::bail!("the offline translator gave another translator's record"),
        Err(limp_pipeline::Error::Translate(TranslateError::Empty)) => {
            anyhow::bail!("--instruction: {}", TranslateError::Empty)
        }
        Err(limp_pipeline::Error::Translate(e)) => {
            let mut err = std::io::stderr().lock();
            writeln!(err, "limp translate: {e}")?;
            if let TranslateError::NotUnderstood { span, .. } = &e {
                writeln!(err, "  {instruction}")?;
                let pad = instruction
                    .get(..span.start)
                    .map_or(0, |p| p.chars().count());
                let width = instruction
                    .get(span.clone())
                    .map_or(1, |p| p.chars().count().max(1));
                writeln!(err, "  {}{}", " ".repeat(pad), "^".repeat(width))?;
            }
            Ok(Status::NoAnswer)
        }
        Err(e) => Err(e.into()),
    }
}

/// How `--eval` runs and prints.
struct EvalOptions {
    json: bool,
    rows: bool,
    /// The fixture scenes folder, when plans are checked.
    scenes: Option<PathBuf>,
}

/// `fixtures/instructions/x.json` -> `fixtures/scenes`.
fn default_scenes_dir(set: &Path) -> PathBuf {
    let folder = set.parent().unwrap_or_else(|| Path::new("."));
    let folder = if folder.as_os_str().is_empty() {
        Path::new(".")
    } else {
        folder
    };
    folder.join("..").join("scenes")
}

fn evaluate(
    translator: &dyn limp_translate::Translator,
    path: &Path,
    options: &EvalOptions,
    out: &mut impl Write,
) -> anyhow::Result<Status> {
    let set = limp_translate::eval::load(path)?;
    let check = match &options.scenes {
        Some(dir) => {
            anyhow::ensure!(
                dir.is_dir(),
                "the scenes folder {} does not exist (give --scenes DIR or --no-plan)",
                dir.display()
            );
            Some(FixturePlans::open(dir)?)
        }
        None => None,
    };
    let report = limp_translate::eval::evaluate(
        translator,
        &set,
        check.as_ref().map(|c| c as &dyn PlanCheck),
    )
    .with_context(|| format!("evaluating {}", path.display()))?;
    if let Some(e) = check.as_ref().and_then(FixturePlans::take_failure) {
        return Err(e.into());
    }
    if options.json {
        writeln!(out, "{}", serde_json::to_string_pretty(&report)?)?;
        return Ok(Status::Success);
    }
    if options.rows {
        for row in &report.rows {
            let line = match &row.outcome {
                limp_translate::eval::Outcome::Correct { .. } => "ok".to_owned(),
                limp_translate::eval::Outcome::Wrong { formula, witness } => {
                    format!("WRONG {formula}  (differs on {witness})")
                }
                limp_translate::eval::Outcome::Refused { reason, .. } => {
                    format!("refused: {reason}")
                }
            };
            let plan = match (&row.plan, &row.gold_plan) {
                (Some(p), _) => format!("  [plan: {}]", verdict_text(p)),
                (None, Some(_)) => "  [plan: not translated]".to_owned(),
                (None, None) => String::new(),
            };
            writeln!(out, "{:<8} {line}{plan}", row.id)?;
        }
    }
    writeln!(
        out,
        "translator: {} on {}",
        report.translator,
        path.display()
    )?;
    if let Some(dir) = &options.scenes {
        writeln!(
            out,
            "plans: limp_planner (default settings) in the scenes of {}; success = found, verified, and satisfies the gold formula",
            dir.display()
        )?;
    }
    write!(out, "{}", report.to_markdown())?;
    Ok(Status::Success)
}

fn verdict_text(v: &PlanVerdict) -> String {
    match v {
        PlanVerdict::Success { steps } => format!("ok, {steps} steps"),
        PlanVerdict::NoPlan { reason } => format!("none: {reason}"),
        PlanVerdict::Rejected { reason } => format!("rejected by the verifier: {reason}"),
        PlanVerdict::ViolatesGold { reason } => format!("violates the gold formula: {reason}"),
        PlanVerdict::Error { reason } => format!("cannot plan: {reason}"),
    }
}
