//! `translate`, `plan`, `verify` and `Plan`: the shell of `limp_pipeline`, the same
//! façade `limp plan` runs on, with the GIL released while translating, planning and
//! verifying; equal inputs give the CLI's plan JSON byte for byte.

use std::sync::Arc;

use limp_ltl::{Atom, Formula};
use limp_pipeline::{Options, Plan, PlanOutcome, Translator};
use numpy::{IntoPyArray, PyArray2, ndarray::Array2};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

use crate::embed::{self, PyEmbedder};
use crate::errors;
use crate::formula::{PyFormula, formula_arg};
use crate::scene::{PyScene, grounding_options};

/// The methods an embedder needs for `translator`: `similarity` for grounding, and
/// `embed` too when the LLM retrieves its examples with it.
fn embedder_methods(translator: &str) -> &'static [&'static str] {
    if translator == "llm" {
        &["similarity", "embed"]
    } else {
        &["similarity"]
    }
}

/// Translates `instruction`; with an `embedder`, the LLM's stage-1 examples are the bank's
/// nearest by its embeddings (the offline translator does not use it).
fn translate_text(
    py: Python<'_>,
    instruction: &str,
    translator: &str,
    embedder: Option<&Arc<PyEmbedder>>,
) -> PyResult<Formula<Atom>> {
    let translator = match translator {
        "offline" => Translator::Offline,
        "llm" => {
            let config = limp_pipeline::llm_config_from_env(None, None)
                .map_err(|e| errors::llm_error(py, instruction, &e))?;
            match embedder {
                None => Translator::Llm(config),
                Some(embedder) => Translator::LlmEmbedded {
                    config,
                    embedder: embed::shared(embedder),
                },
            }
        }
        other => {
            return Err(PyValueError::new_err(format!(
                "unknown translator {other:?}: expected \"offline\" or \"llm\""
            )));
        }
    };
    let translated = py.detach(|| limp_pipeline::translate(instruction, &translator, None));
    if let Some(embedder) = embedder {
        embedder.raise_kept()?;
    }
    translated
        .map(|t| t.formula)
        .map_err(|e| errors::pipeline_error(py, instruction, &e))
}

/// Translates an English instruction to a CRD-LTL formula. `translator`: `"offline"`
/// (deterministic, no network) or `"llm"` (an OpenAI-compatible endpoint configured by
/// `LIMP_LLM_BASE_URL`, `LIMP_LLM_MODEL`, `LIMP_LLM_API_KEY`). `embedder`: an object with
/// `embed(texts) -> (n, d) array` (`limp_py.embedding.SentenceEmbedder`) that chooses the
/// LLM's in-context examples instead of TF-IDF. Raises `TranslationError` (with `.span`)
/// or `LlmError`.
#[pyfunction]
#[pyo3(signature = (instruction, translator = "offline", *, embedder = None))]
pub fn translate(
    py: Python<'_>,
    instruction: &str,
    translator: &str,
    embedder: Option<&Bound<'_, PyAny>>,
) -> PyResult<PyFormula> {
    let embedder = embed::embedder_arg(embedder, &["embed"])?;
    translate_text(py, instruction, translator, embedder.as_ref()).map(|inner| PyFormula { inner })
}

/// A verified task-and-motion plan (the plan JSON of `docs/plan-json.md`).
#[pyclass(module = "limp_py._native", name = "Plan", frozen)]
#[derive(Debug)]
pub struct PyPlan {
    pub(crate) inner: Plan,
}

#[pymethods]
impl PyPlan {
    /// A plan from its JSON (raises `PlanJsonError`).
    #[staticmethod]
    fn from_json(py: Python<'_>, text: &str) -> PyResult<Self> {
        Plan::from_json(text)
            .map(|inner| Self { inner })
            .map_err(|e| errors::plan_json_error(py, &e))
    }

    /// The plan JSON, exactly as `limp plan --output` writes it (without the final
    /// newline).
    fn to_json(&self) -> PyResult<String> {
        self.inner
            .to_json()
            .map_err(|e| PyValueError::new_err(e.to_string()))
    }

    /// The steps as dicts (`skill`, `args`, `target_id`, and for navigation `path`,
    /// `length_m`, `subgoal`), as in the plan JSON.
    #[getter]
    fn steps<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let text = serde_json::to_string(&self.inner.steps)
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        py.import("json")?.call_method1("loads", (text,))
    }

    /// The navigation paths, one `N x 3` float64 array of waypoints (map frame, metres)
    /// per navigation step, in step order.
    #[getter]
    fn paths<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyArray2<f64>>>> {
        self.inner
            .steps
            .iter()
            .filter_map(|s| s.path.as_ref())
            .map(|path| {
                let flat: Vec<f64> = path.iter().flatten().copied().collect();
                let array = Array2::from_shape_vec((path.len(), 3), flat)
                    .map_err(|e| PyValueError::new_err(e.to_string()))?;
                Ok(array.into_pyarray(py))
            })
            .collect()
    }

    /// The verifier's verdict on the whole plan.
    #[getter]
    fn verified(&self) -> bool {
        self.inner.verified
    }

    /// Why the verifier rejected the plan, when it did.
    #[getter]
    fn verification_error(&self) -> Option<&str> {
        self.inner.verification_error.as_deref()
    }

    /// The CRD-LTL formula planned, canonical text.
    #[getter]
    fn formula(&self) -> &str {
        &self.inner.formula
    }

    /// The instruction, when the plan came from one.
    #[getter]
    fn instruction(&self) -> Option<&str> {
        self.inner.instruction.as_deref()
    }

    /// The scene's name.
    #[getter]
    fn scene(&self) -> &str {
        &self.inner.scene
    }

    /// θ, the near threshold, metres.
    #[getter]
    fn near_threshold(&self) -> f64 {
        self.inner.near_threshold
    }

    /// Sum of the navigation steps' lengths, metres.
    #[getter]
    fn total_length_m(&self) -> f64 {
        self.inner.total_length_m
    }

    /// Every referent with the ids of the instances it resolved to.
    #[getter]
    fn referents(&self) -> Vec<(String, Vec<String>)> {
        self.inner
            .referents
            .iter()
            .map(|r| {
                (
                    r.crd.clone(),
                    r.resolved.iter().map(|i| i.id.clone()).collect(),
                )
            })
            .collect()
    }

    /// The task-automaton states the plan passes through, initial first.
    #[getter]
    fn automaton_path(&self) -> Vec<usize> {
        self.inner.automaton.path.clone()
    }

    fn __repr__(&self) -> String {
        format!(
            "Plan(formula={:?}, steps={}, verified={})",
            self.inner.formula,
            self.inner.steps.len(),
            self.inner.verified
        )
    }
}

/// Plans an instruction or a formula in `scene`, as `limp plan` does, with the GIL
/// released. Give `formula` (a `Formula` or text; wins) or `instruction` (translated by
/// `translator`). Options as the CLI's flags: `near` (θ, metres), `fmt_samples`, `seed`,
/// `frame`, `thresholds`. `embedder` (`limp_py.embedding.SentenceEmbedder`) matches
/// labels no rule matches when their similarity reaches `similarity_threshold` (default
/// 0.7), and with `translator="llm"` chooses the LLM's examples too. `strict` refuses
/// instead of guessing (`--strict`: no nearest matches, no choosing among several
/// instances of a singular referent). Raises `InfeasibleError` when no plan exists; a plan the verifier rejects is returned with
/// `verified == False`.
#[pyfunction]
#[pyo3(signature = (scene, instruction = None, formula = None, *, translator = "offline",
    near = 1.0, fmt_samples = 2000, seed = 0, frame = "viewer", thresholds = None,
    embedder = None, similarity_threshold = None, strict = false))]
#[allow(clippy::too_many_arguments, reason = "mirrors the CLI's flags")]
pub fn plan(
    py: Python<'_>,
    scene: &PyScene,
    instruction: Option<&str>,
    formula: Option<&Bound<'_, PyAny>>,
    translator: &str,
    near: f64,
    fmt_samples: usize,
    seed: u64,
    frame: &str,
    thresholds: Option<&Bound<'_, PyDict>>,
    embedder: Option<&Bound<'_, PyAny>>,
    similarity_threshold: Option<f64>,
    strict: bool,
) -> PyResult<PyPlan> {
    let embedder = embed::embedder_arg(embedder, embedder_methods(translator))?;
    let options = embed::with_similarity(
        Options {
            near,
            fmt_samples,
            seed,
            strict,
            ..grounding_options(py, frame, thresholds)?
        },
        embedder.as_ref(),
        similarity_threshold,
    )?;
    let f = match (formula, instruction) {
        (Some(f), _) => formula_arg(f)?,
        (None, Some(text)) => translate_text(py, text, translator, embedder.as_ref())?,
        (None, None) => {
            return Err(PyValueError::new_err("give an instruction or a formula"));
        }
    };
    let run = py.detach(|| limp_pipeline::plan(&scene.inner, &f, instruction, &options));
    if let Some(embedder) = &embedder {
        embedder.raise_kept()?;
    }
    match run.map(|r| r.outcome) {
        Ok(PlanOutcome::Planned(inner)) => Ok(PyPlan { inner }),
        Ok(PlanOutcome::Infeasible(why)) => Err(errors::infeasible(py, &why)),
        Err(e) => Err(errors::pipeline_error(py, &f.to_string(), &e)),
    }
}

/// Re-verifies a plan (a `Plan` or plan JSON text) against `scene`, independently of how
/// it was made: collisions, skill preconditions and the task automaton. Returns the
/// verdict; `verify_reason` says why not. `embedder` and `similarity_threshold` as for
/// `plan` (a plan grounded with an embedder needs it to be re-verified). Raises for bad
/// input (`PlanJsonError`, `LtlSyntaxError`, `TaskError`, `GroundingError`).
#[pyfunction]
#[pyo3(signature = (plan, scene, *, frame = "viewer", thresholds = None, trace_step = 0.025,
    embedder = None, similarity_threshold = None))]
#[allow(clippy::too_many_arguments, reason = "mirrors the CLI's flags")]
pub fn verify(
    py: Python<'_>,
    plan: &Bound<'_, PyAny>,
    scene: &PyScene,
    frame: &str,
    thresholds: Option<&Bound<'_, PyDict>>,
    trace_step: f64,
    embedder: Option<&Bound<'_, PyAny>>,
    similarity_threshold: Option<f64>,
) -> PyResult<bool> {
    verify_reason(
        py,
        plan,
        scene,
        frame,
        thresholds,
        trace_step,
        embedder,
        similarity_threshold,
    )
    .map(|r| r.is_none())
}

/// As `verify`, but returns `None` for a valid plan and the first violation otherwise.
#[pyfunction]
#[pyo3(signature = (plan, scene, *, frame = "viewer", thresholds = None, trace_step = 0.025,
    embedder = None, similarity_threshold = None))]
#[allow(clippy::too_many_arguments, reason = "mirrors the CLI's flags")]
pub fn verify_reason(
    py: Python<'_>,
    plan: &Bound<'_, PyAny>,
    scene: &PyScene,
    frame: &str,
    thresholds: Option<&Bound<'_, PyDict>>,
    trace_step: f64,
    embedder: Option<&Bound<'_, PyAny>>,
    similarity_threshold: Option<f64>,
) -> PyResult<Option<String>> {
    let owned;
    let p: &Plan = if let Ok(p) = plan.cast::<PyPlan>() {
        owned = p.get().inner.clone();
        &owned
    } else if let Ok(s) = plan.cast::<PyString>() {
        owned = Plan::from_json(s.to_str()?).map_err(|e| errors::plan_json_error(py, &e))?;
        &owned
    } else {
        return Err(PyTypeError::new_err("expected a Plan or plan JSON text"));
    };
    let embedder = embed::embedder_arg(embedder, &["similarity"])?;
    let options = embed::with_similarity(
        Options {
            trace_step,
            ..grounding_options(py, frame, thresholds)?
        },
        embedder.as_ref(),
        similarity_threshold,
    )?;
    let verdict = py.detach(|| limp_pipeline::verify(p, &scene.inner, &options));
    if let Some(embedder) = &embedder {
        embedder.raise_kept()?;
    }
    match verdict {
        Ok(Ok(())) => Ok(None),
        Ok(Err(violation)) => Ok(Some(violation.to_string())),
        Err(e) => Err(errors::pipeline_error(py, &p.formula, &e)),
    }
}
