//! Command-line options and glue for the LLM translator (`--translator llm`), the
//! verification dialog (`--interactive`, `--yes`) and the NLMap-SayCan /
//! Code-as-Policies baselines (`--planner saycan|cap`), shared by `limp translate` and
//! `limp plan`.
//!
//! The flags win over the environment (`LIMP_LLM_BASE_URL`, `LIMP_LLM_MODEL`,
//! `LIMP_LLM_API_KEY`, read by `limp_pipeline::llm_config_from_env`). The dialog reads
//! answers line by line from stdin and writes to stderr, so stdout keeps only the
//! command's result (the formula is its last line).

use std::io::Write;
use std::time::Duration;

use limp_pipeline::{Baseline, Dialog, Options, Translated, TranslationRecord, Translator};
use limp_scene_io::Scene;
use limp_translate::dialog;
use limp_translate::llm::{LlmConfig, LlmError, LlmTranslation};

use crate::exit::Status;
use crate::ranges::{MAX_LLM_TIMEOUT, positive_up_to};

/// How to reach the LLM (flags win over the environment).
#[derive(Debug, Clone, clap::Args)]
pub struct LlmArgs {
    /// Base URL of an OpenAI-compatible chat API, up to /v1 (default: $LIMP_LLM_BASE_URL).
    #[arg(long, value_name = "URL")]
    pub llm_base_url: Option<String>,
    /// Model name (default: $LIMP_LLM_MODEL). The key comes from $LIMP_LLM_API_KEY only.
    #[arg(long, value_name = "NAME")]
    pub llm_model: Option<String>,
    /// LLM samples per stage; the most frequent valid answer wins.
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u32).range(1..=20))]
    pub samples: u32,
    /// Seconds to wait for one LLM answer (more than 0, at most 3600).
    #[arg(long, default_value_t = 60.0, value_name = "SECONDS",
          value_parser = positive_up_to(MAX_LLM_TIMEOUT))]
    pub llm_timeout: f64,
}

/// The verification dialog of seed Listing 4.
#[derive(Debug, Clone, clap::Args)]
pub struct DialogArgs {
    /// Verify the referents and subgoals in a dialog (answers y/n are read from stdin).
    #[arg(long)]
    pub interactive: bool,
    /// With --interactive: accept every verification question (for scripts).
    #[arg(long)]
    pub yes: bool,
}

/// Which planner turns the instruction into skills (`limp plan`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum PlannerKind {
    /// LIMP: translate to CRD-LTL, then the task automaton.
    Limp,
    /// NLMap-SayCan baseline (seed Listing 6): the LLM lists the skill steps.
    Saycan,
    /// Code-as-Policies baseline (seed Listing 7): the LLM writes a restricted program.
    Cap,
}

impl PlannerKind {
    /// The baseline this planner is, `None` for LIMP itself.
    pub fn baseline(self) -> Option<Baseline> {
        match self {
            PlannerKind::Limp => None,
            PlannerKind::Saycan => Some(Baseline::SayCan),
            PlannerKind::Cap => Some(Baseline::CodeAsPolicies),
        }
    }
}

/// The LLM configuration from the flags and the environment.
pub fn config(args: &LlmArgs) -> anyhow::Result<LlmConfig> {
    let mut config =
        limp_pipeline::llm_config_from_env(args.llm_base_url.clone(), args.llm_model.clone())?;
    config.samples = args.samples as usize;
    config.timeout = Duration::from_secs_f64(args.llm_timeout);
    Ok(config)
}

/// Translates with `translator`; with `--interactive`, the verification dialog reads
/// answers from stdin and writes its questions to stderr. With a `scene` (`limp plan`)
/// the dialog lists the objects each referent matches and lets the person pin one
/// ([`Translated::pins`]).
pub fn translate(
    translator: &Translator,
    dialog_args: &DialogArgs,
    instruction: &str,
    scene: Option<(&Scene, &Options)>,
) -> Result<Translated, limp_pipeline::Error> {
    if !dialog_args.interactive {
        return limp_pipeline::translate(instruction, translator, None);
    }
    let stdin = std::io::stdin();
    let mut input = stdin.lock();
    let mut output = std::io::stderr().lock();
    let dialog = Dialog {
        input: &mut input,
        output: &mut output,
        yes: dialog_args.yes,
        scene,
    };
    limp_pipeline::translate(instruction, translator, Some(dialog))
}

/// `limp translate --translator llm`: translates (and verifies with `--interactive`),
/// then prints the referents, the subgoals and, as the last line, the formula; or with
/// `--json` one JSON object. An LLM that gives no valid formula is exit 1 (the reason
/// quotes its last answer); configuration, network and dialog failures are errors.
pub fn run_translate(
    llm: &LlmArgs,
    dialog_args: &DialogArgs,
    instruction: &str,
    json: bool,
    out: &mut impl Write,
) -> anyhow::Result<Status> {
    let translated = config(llm).map(Translator::Llm).and_then(|translator| {
        translate(&translator, dialog_args, instruction, None).map_err(anyhow::Error::from)
    });
    let (formula, translation) = match translated {
        Ok(Translated {
            formula,
            record: TranslationRecord::Llm(translation),
            ..
        }) => (formula, translation),
        Ok(_) => anyhow::bail!("the LLM translator gave another translator's record"),
        Err(e)
            if e.chain()
                .any(|c| matches!(c.downcast_ref(), Some(LlmError::NoValidAnswer { .. }))) =>
        {
            let mut err = std::io::stderr().lock();
            writeln!(err, "limp translate: {e:#}")?;
            return Ok(Status::NoAnswer);
        }
        Err(e) => return Err(e),
    };
    let subgoals: Vec<String> = dialog::task_structure(&formula)
        .map(|guards| guards.iter().map(limp_ltl::guard_english).collect())
        .unwrap_or_default();
    if json {
        let mut value = translation_json(&translation);
        value["formula"] = serde_json::Value::String(formula.to_string());
        value["referents"] = formula
            .skill_arguments()
            .iter()
            .map(|r| r.to_string())
            .collect();
        value["subgoals"] = subgoals.into();
        writeln!(out, "{}", serde_json::to_string_pretty(&value)?)?;
    } else {
        writeln!(out, "Referents:")?;
        for r in formula.skill_arguments() {
            writeln!(out, "  * {r}")?;
        }
        writeln!(out, "Subgoals:")?;
        for (i, s) in subgoals.iter().enumerate() {
            writeln!(out, "  {}. {s}", i + 1)?;
        }
        writeln!(out, "{formula}")?;
    }
    Ok(Status::Success)
}

/// The JSON record of an LLM translation for `--json` (no configuration, so no key).
pub fn translation_json(translation: &LlmTranslation) -> serde_json::Value {
    serde_json::json!({
        "translator": "llm",
        "instruction": translation.instruction,
        "formula": translation.formula.to_string(),
        "stage1": translation.stage1,
        "stage2": translation.stage2,
        "corrections": translation.corrections,
    })
}
