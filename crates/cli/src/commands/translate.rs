//! `limp translate` (DESIGN §7): an instruction to a CRD-LTL formula, or the evaluation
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
//! in the fixture scenes: each translated formula is planned with `limp_planner` in the
//! scene `DIR/coverage.json` assigns to the instruction (or the instruction's own
//! `scene` field); a success is a plan that was found, verified, and whose trace also
//! satisfies the gold formula. `DIR` defaults to `../scenes` beside the set's folder.

use crate::exit::Status;
use anyhow::Context;
use limp_crd::{Frame, Grounder};
use limp_ltl::{Atom, Formula};
use limp_planner::{PlanOutcome, PlannerConfig};
use limp_scene_io::Scene;
use limp_translate::eval::{LabelledInstruction, PlanCheck, PlanVerdict};
use limp_translate::{OfflineTranslator, TranslateError, Translator};
use std::cell::RefCell;
use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Which translator to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Backend {
    /// The deterministic offline translator (no network).
    Offline,
    /// The two-stage LLM translator (DESIGN §8).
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
    let translator = OfflineTranslator::new();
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
        return evaluate(&translator, path, &options, &mut out);
    }
    match translator.translate(instruction) {
        Ok(t) => {
            let t = crate::llm_args::verify_translation(&args.dialog, instruction, t, &translator)?;
            if args.json {
                let value = serde_json::json!({
                    "translator": translator.name(),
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
        Err(TranslateError::Empty) => {
            anyhow::bail!("--instruction: {}", TranslateError::Empty)
        }
        Err(e) => {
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
    translator: &dyn Translator,
    path: &Path,
    options: &EvalOptions,
    out: &mut impl Write,
) -> anyhow::Result<Status> {
    let set = limp_translate::eval::load(path)?;
    let check = match &options.scenes {
        Some(dir) => Some(FixturePlans::open(dir)?),
        None => None,
    };
    let report = limp_translate::eval::evaluate(
        translator,
        &set,
        check.as_ref().map(|c| c as &dyn PlanCheck),
    )
    .with_context(|| format!("evaluating {}", path.display()))?;
    if let Some(e) = check.as_ref().and_then(|c| c.failure.borrow_mut().take()) {
        return Err(e);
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

/// The plan check of `--eval`: the fixture scenes of a folder, loaded once each, and
/// the coverage table saying which scene each instruction belongs to.
struct FixturePlans {
    dir: PathBuf,
    /// Instruction id (normalised, `NLMD-1`) -> scene stem.
    scene_of: BTreeMap<String, String>,
    scenes: RefCell<BTreeMap<String, Scene>>,
    config: PlannerConfig,
    /// A scene that failed to load (bad input, reported after the evaluation).
    failure: RefCell<Option<anyhow::Error>>,
}

/// `NLMD-01` and `NLMD-1` are the same instruction.
fn normalise_id(id: &str) -> String {
    match id.rsplit_once('-') {
        Some((category, number)) => match number.parse::<u32>() {
            Ok(n) => format!("{category}-{n}"),
            Err(_) => id.to_owned(),
        },
        None => id.to_owned(),
    }
}

impl FixturePlans {
    /// Reads `dir/coverage.json` (optional: without it only instructions that name their
    /// scene are planned).
    fn open(dir: &Path) -> anyhow::Result<Self> {
        anyhow::ensure!(
            dir.is_dir(),
            "the scenes folder {} does not exist (give --scenes DIR or --no-plan)",
            dir.display()
        );
        let coverage = dir.join("coverage.json");
        let mut scene_of = BTreeMap::new();
        if coverage.is_file() {
            let text = std::fs::read_to_string(&coverage)
                .with_context(|| format!("cannot read {}", coverage.display()))?;
            let value: serde_json::Value = serde_json::from_str(&text)
                .with_context(|| format!("{} is not JSON", coverage.display()))?;
            let entries = value
                .get("instructions")
                .and_then(serde_json::Value::as_array)
                .with_context(|| format!("{}: no `instructions` array", coverage.display()))?;
            for (k, entry) in entries.iter().enumerate() {
                let field = |name: &str| {
                    entry
                        .get(name)
                        .and_then(serde_json::Value::as_str)
                        .with_context(|| {
                            format!(
                                "{}: instructions[{k}] has no string `{name}`",
                                coverage.display()
                            )
                        })
                };
                scene_of.insert(normalise_id(field("id")?), field("scene")?.to_owned());
            }
        }
        Ok(Self {
            dir: dir.to_path_buf(),
            scene_of,
            scenes: RefCell::new(BTreeMap::new()),
            config: PlannerConfig::default(),
            failure: RefCell::new(None),
        })
    }

    fn scene_name(&self, instruction: &LabelledInstruction) -> Option<String> {
        instruction
            .scene
            .clone()
            .or_else(|| self.scene_of.get(&normalise_id(&instruction.id)).cloned())
    }

    /// Plans `formula` in `scene` and checks the plan against `gold`.
    fn check_in(
        &self,
        scene: &Scene,
        instruction: &LabelledInstruction,
        formula: &Formula<Atom>,
        gold: &Formula<Atom>,
    ) -> PlanVerdict {
        let map = scene.semantic_map();
        let grounder = Grounder::new(&map, Frame::Viewer(scene.robot_start()));
        let env = crate::commands::plan::environment(scene);
        let outcome = limp_planner::plan(
            formula,
            Some(&instruction.text),
            scene.name(),
            &env,
            &grounder,
            &self.config,
        );
        let plan = match outcome {
            Err(e) => {
                return PlanVerdict::Error {
                    reason: e.to_string(),
                };
            }
            Ok(PlanOutcome::Infeasible(why)) => {
                return PlanVerdict::NoPlan {
                    reason: why.to_string(),
                };
            }
            Ok(PlanOutcome::Planned(plan)) => plan,
        };
        if !plan.verified {
            return PlanVerdict::Rejected {
                reason: plan
                    .verification_error
                    .unwrap_or_else(|| "no reason given".to_owned()),
            };
        }
        let steps = plan.steps.len();
        if formula != gold {
            let mut against_gold = plan;
            against_gold.formula = gold.to_string();
            match limp_planner::verify_plan(&against_gold, &env, &grounder, self.config.trace_step)
            {
                Ok(Ok(())) => {}
                Ok(Err(violation)) => {
                    return PlanVerdict::ViolatesGold {
                        reason: violation.to_string(),
                    };
                }
                Err(e) => {
                    return PlanVerdict::ViolatesGold {
                        reason: e.to_string(),
                    };
                }
            }
        }
        PlanVerdict::Success { steps }
    }
}

impl PlanCheck for FixturePlans {
    fn check(
        &self,
        instruction: &LabelledInstruction,
        formula: &Formula<Atom>,
        gold: &Formula<Atom>,
    ) -> Option<PlanVerdict> {
        let name = self.scene_name(instruction)?;
        let mut scenes = self.scenes.borrow_mut();
        if !scenes.contains_key(&name) {
            let path = self.dir.join(format!("{name}.json"));
            match Scene::from_spec_file(&path) {
                Ok(scene) => {
                    scenes.insert(name.clone(), scene);
                }
                Err(e) => {
                    let error = anyhow::Error::new(e).context(format!(
                        "cannot read the scene {} of {}",
                        path.display(),
                        instruction.id
                    ));
                    self.failure.borrow_mut().get_or_insert(error);
                    return None;
                }
            }
        }
        let scene = scenes.get(&name)?;
        Some(self.check_in(scene, instruction, formula, gold))
    }
}
