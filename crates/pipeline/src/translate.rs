//! From English to the formula to plan: the offline translator or the LLM, the
//! verification dialog (seed Listing 4) over streams the shell gives, or one of the
//! NLMap-SayCan / Code-as-Policies baselines.

use std::collections::BTreeMap;
use std::io::{BufRead, Write};
use std::sync::Arc;

use limp_ltl::{Atom, Formula};
use limp_scene_io::Scene;
use limp_translate::dialog::{
    self, DialogOptions, DialogOutcome, FnReviser, LlmReviser, MatchedObject, Reviser,
};
use limp_translate::llm::baselines::{self, Baseline, BaselinePlan};
use limp_translate::llm::retrieval::{Embedder, ExampleBank, ExampleIndex};
use limp_translate::llm::{ChatClient, LlmConfig, LlmError, LlmTranslation, LlmTranslator};
use limp_translate::{OfflineTranslator, Translation, Translator as _};

use crate::error::{Error, Result};
use crate::ground::{grounder, matched_objects};
use crate::options::Options;

/// Which translator turns the instruction into CRD-LTL.
#[derive(Debug, Clone)]
pub enum Translator {
    /// The deterministic offline translator (no network).
    Offline,
    /// Two-stage prompting of an OpenAI-compatible LLM.
    Llm(LlmConfig),
    /// Two-stage prompting as [`Translator::Llm`], with the stage-1 examples chosen by
    /// `embedder` (sentence embeddings) instead of the built-in TF-IDF.
    LlmEmbedded {
        /// How to reach the LLM.
        config: LlmConfig,
        /// Embeds the instruction and the example bank's instructions.
        embedder: SharedEmbedder,
    },
    /// One of the paper's LLM baselines (seed Listings 6, 7): the LLM lists the skill
    /// steps, and their sequencing formula is planned with LIMP's grounding, FMT* and
    /// verifier. No dialog.
    Baseline {
        /// NLMap-SayCan or Code-as-Policies.
        baseline: Baseline,
        /// How to reach the LLM.
        config: LlmConfig,
    },
}

/// An [`Embedder`] that a [`Translator`] can hold (cloned cheaply, shown by name).
#[derive(Clone)]
pub struct SharedEmbedder(pub Arc<dyn Embedder>);

impl std::fmt::Debug for SharedEmbedder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("SharedEmbedder")
    }
}

impl Embedder for SharedEmbedder {
    fn embed(&self, texts: &[&str]) -> Result<Vec<Vec<f32>>, String> {
        self.0.embed(texts)
    }
}

/// The verification dialog's streams: questions go to `output`, answers (`y`/`n`, then
/// a correction) are read from `input` line by line.
pub struct Dialog<'a> {
    /// Where answers are read.
    pub input: &'a mut dyn BufRead,
    /// Where the referents, subgoals and questions are written.
    pub output: &'a mut dyn Write,
    /// Accept every question without reading `input`.
    pub yes: bool,
    /// The scene to ground the referents in, with the grounding options: each referent
    /// is shown with the objects it matches, and the person may pin it to one of several
    /// ([`Translated::pins`]). `None`: the referents alone.
    pub scene: Option<(&'a Scene, &'a Options)>,
}

impl std::fmt::Debug for Dialog<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Dialog")
            .field("yes", &self.yes)
            .field("scene", &self.scene.map(|(s, _)| s.name()))
            .finish()
    }
}

impl Dialog<'_> {
    /// Runs the dialog on `formula`; a rejection asks `reviser` for a new formula.
    fn run(
        &mut self,
        instruction: &str,
        formula: Formula<Atom>,
        reviser: &mut dyn Reviser,
    ) -> Result<DialogOutcome> {
        let options = DialogOptions {
            yes: self.yes,
            ..DialogOptions::default()
        };
        let map = self.scene.map(|(scene, _)| scene.semantic_map());
        let grounding = self
            .scene
            .zip(map.as_ref())
            .map(|((scene, options), map)| (scene, grounder(scene, map, options)));
        let lister = grounding.as_ref().map(|(scene, grounder)| {
            move |r: &limp_ltl::Referent| -> std::result::Result<Vec<MatchedObject>, String> {
                matched_objects(grounder, scene, r)
            }
        });
        let outcome = dialog::verify(
            &mut self.input,
            &mut self.output,
            instruction,
            formula,
            &dialog::task_structure,
            lister.as_ref().map(|l| l as &dialog::ReferentLister<'_>),
            reviser,
            options,
        )?;
        Ok(outcome)
    }
}

/// What a translator made of an instruction, after the dialog when one ran.
#[derive(Debug, Clone)]
pub struct Translated {
    /// The formula to plan (the one the person accepted).
    pub formula: Formula<Atom>,
    /// The translator's own record.
    pub record: TranslationRecord,
    /// The referents the person pinned to one instance in the dialog (canonical
    /// descriptor → instance id), for [`Options::pins`]; empty without a dialog.
    pub pins: BTreeMap<String, String>,
}

/// A translator's record of how it got to the formula.
#[derive(Debug, Clone)]
pub enum TranslationRecord {
    /// The offline translator: referents, subgoals, and what each phrase became.
    Offline(Translation),
    /// The LLM: both stages' prompts, samples and votes, and the corrections.
    Llm(LlmTranslation),
    /// A baseline: its skill steps, prompt and answers.
    Baseline(BaselinePlan),
}

/// Translates `instruction` with `translator`; with a `dialog`, the person verifies the
/// referents and subgoals, and a rejection re-translates (the offline translator reads
/// the corrected instruction; the LLM is reprompted with seed Listing 3).
///
/// # Errors
/// [`Error::Translate`] when the offline translator refuses, [`Error::LlmSetup`] /
/// [`Error::Llm`] when the LLM cannot be reached or gives no valid formula,
/// [`Error::Baseline`] / [`Error::EmptyBaseline`] when a baseline fails or lists no
/// step, [`Error::Dialog`] when the dialog cannot go on.
pub fn translate(
    instruction: &str,
    translator: &Translator,
    dialog: Option<Dialog<'_>>,
) -> Result<Translated> {
    match translator {
        Translator::Offline => translate_offline(instruction, dialog),
        Translator::Llm(config) => {
            let llm = LlmTranslator::new(config).map_err(Error::LlmSetup)?;
            translate_llm(&llm, instruction, dialog)
        }
        Translator::LlmEmbedded { config, embedder } => {
            let llm = embedded_translator(config, embedder).map_err(Error::LlmSetup)?;
            translate_llm(&llm, instruction, dialog)
        }
        Translator::Baseline { baseline, config } => plan_baseline(config, *baseline, instruction),
    }
}

fn translate_offline(instruction: &str, dialog: Option<Dialog<'_>>) -> Result<Translated> {
    let translator = OfflineTranslator::new();
    let translation = translator.translate(instruction)?;
    let Some(mut dialog) = dialog else {
        return Ok(Translated {
            formula: translation.formula.clone(),
            record: TranslationRecord::Offline(translation),
            pins: BTreeMap::new(),
        });
    };
    let formula = translation.formula.clone();
    let mut latest = translation;
    let mut reviser = FnReviser::new("Please type the corrected instruction:", |_, text: &str| {
        let t = translator.translate(text).map_err(|e| e.to_string())?;
        let formula = t.formula.clone();
        latest = t;
        Ok(formula)
    });
    let outcome = dialog.run(instruction, formula, &mut reviser)?;
    drop(reviser);
    Ok(Translated {
        formula: latest.formula.clone(),
        record: TranslationRecord::Offline(latest),
        pins: outcome.pins,
    })
}

/// The LLM translator with the built-in example bank indexed by `embedder`.
fn embedded_translator(
    config: &LlmConfig,
    embedder: &SharedEmbedder,
) -> Result<LlmTranslator, LlmError> {
    let index = ExampleIndex::with_embedder(ExampleBank::builtin()?, Box::new(embedder.clone()))?;
    Ok(LlmTranslator::with_index(ChatClient::new(config)?, index))
}

fn translate_llm(
    translator: &LlmTranslator,
    instruction: &str,
    dialog: Option<Dialog<'_>>,
) -> Result<Translated> {
    let translation = translator.translate(instruction).map_err(Error::Llm)?;
    let Some(mut dialog) = dialog else {
        return Ok(Translated {
            formula: translation.formula.clone(),
            record: TranslationRecord::Llm(translation),
            pins: BTreeMap::new(),
        });
    };
    let mut reviser = LlmReviser::new(translator, translation);
    let formula = reviser.current.formula.clone();
    let outcome = dialog.run(instruction, formula, &mut reviser)?;
    Ok(Translated {
        formula: outcome.formula,
        record: TranslationRecord::Llm(reviser.current),
        pins: outcome.pins,
    })
}

/// The LLM configuration from `LIMP_LLM_BASE_URL`, `LIMP_LLM_MODEL` and
/// `LIMP_LLM_API_KEY`; a given `base_url` or `model` wins over its variable.
///
/// # Errors
/// [`LlmError`] when the endpoint or model is missing or malformed.
pub fn llm_config_from_env(
    base_url: Option<String>,
    model: Option<String>,
) -> Result<LlmConfig, LlmError> {
    LlmConfig::from_lookup(|name| std::env::var(name).ok(), base_url, model)
}

/// Runs a baseline planner: its skill steps and the sequencing formula they amount to.
fn plan_baseline(config: &LlmConfig, baseline: Baseline, instruction: &str) -> Result<Translated> {
    let client = ChatClient::new(config).map_err(Error::LlmSetup)?;
    let plan = baselines::plan(&client, baseline, instruction).map_err(Error::Baseline)?;
    let formula = plan.formula().ok_or(Error::EmptyBaseline)?;
    Ok(Translated {
        formula,
        record: TranslationRecord::Baseline(plan),
        pins: BTreeMap::new(),
    })
}
