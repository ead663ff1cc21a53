//! One Python exception class per Rust error kind, all under `limp_py.LimpError`, and the
//! conversions from each crate's `Error`. Context travels as attributes
//! (`LtlSyntaxError.span`, `SceneError.field`, `GroundingError.closest`), not only text.

use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use pyo3::types::PyList;

pyo3::create_exception!(
    limp_py,
    LimpError,
    PyException,
    "Base class of every error limp raises."
);
pyo3::create_exception!(
    limp_py,
    LtlSyntaxError,
    LimpError,
    "A CRD-LTL formula or referent descriptor does not parse (`.span`, `.source`)."
);
pyo3::create_exception!(
    limp_py,
    TaskError,
    LimpError,
    "The formula is not a task: a part is neither co-safe nor a safety invariant (`.part`, `.reason`)."
);
pyo3::create_exception!(
    limp_py,
    PerceptionError,
    LimpError,
    "RGB-D data that perception cannot use: sizes that disagree, bad depth, intrinsics or pose, a bad fusion setting."
);
pyo3::create_exception!(
    limp_py,
    SceneError,
    LimpError,
    "A scene cannot be read, written or validated."
);
pyo3::create_exception!(
    limp_py,
    SceneIoError,
    SceneError,
    "Reading or writing a scene file failed (`.path`)."
);
pyo3::create_exception!(
    limp_py,
    SceneSpecError,
    SceneError,
    "A scene spec is not JSON of the spec's shape (`.field`, `.line`, `.column`)."
);
pyo3::create_exception!(
    limp_py,
    InvalidSceneError,
    SceneError,
    "A scene's values are invalid (`.errors`: list of (field, id, message))."
);
pyo3::create_exception!(
    limp_py,
    UrdfError,
    SceneError,
    "The robot's URDF cannot be used (`.path`)."
);
pyo3::create_exception!(
    limp_py,
    SceneMcapError,
    SceneError,
    "A file is not a readable limp scene MCAP (corrupt, not a scene, bad message)."
);
pyo3::create_exception!(
    limp_py,
    GroundingError,
    LimpError,
    "A referent descriptor cannot be grounded in the scene (`.crd`)."
);
pyo3::create_exception!(
    limp_py,
    UnknownLabelError,
    GroundingError,
    "No instance is labelled like a noun phrase of the descriptor (`.name`, `.closest`)."
);
pyo3::create_exception!(
    limp_py,
    NoMatchError,
    GroundingError,
    "Labels match, but the spatial constraints reject every instance (`.descriptor`, `.closest`)."
);
pyo3::create_exception!(
    limp_py,
    ConfigError,
    LimpError,
    "A threshold or planner setting is out of range or unknown (`.field`)."
);
pyo3::create_exception!(
    limp_py,
    TranslationError,
    LimpError,
    "An instruction cannot be translated to CRD-LTL (`.span`, `.instruction`)."
);
pyo3::create_exception!(
    limp_py,
    LlmError,
    TranslationError,
    "The LLM translator failed (configuration, network, or no valid answer)."
);
pyo3::create_exception!(
    limp_py,
    PlanError,
    LimpError,
    "A planning or verification request is malformed."
);
pyo3::create_exception!(
    limp_py,
    InfeasibleError,
    PlanError,
    "No plan exists within the search bounds (`.subgoal`, `.reason`)."
);
pyo3::create_exception!(
    limp_py,
    PlanJsonError,
    PlanError,
    "A plan JSON does not follow the schema (`.line`, `.column`)."
);

/// Registers every exception class on the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("LimpError", py.get_type::<LimpError>())?;
    m.add("LtlSyntaxError", py.get_type::<LtlSyntaxError>())?;
    m.add("TaskError", py.get_type::<TaskError>())?;
    m.add("SceneError", py.get_type::<SceneError>())?;
    m.add("SceneIoError", py.get_type::<SceneIoError>())?;
    m.add("SceneSpecError", py.get_type::<SceneSpecError>())?;
    m.add("InvalidSceneError", py.get_type::<InvalidSceneError>())?;
    m.add("UrdfError", py.get_type::<UrdfError>())?;
    m.add("SceneMcapError", py.get_type::<SceneMcapError>())?;
    m.add("GroundingError", py.get_type::<GroundingError>())?;
    m.add("UnknownLabelError", py.get_type::<UnknownLabelError>())?;
    m.add("NoMatchError", py.get_type::<NoMatchError>())?;
    m.add("ConfigError", py.get_type::<ConfigError>())?;
    m.add("TranslationError", py.get_type::<TranslationError>())?;
    m.add("LlmError", py.get_type::<LlmError>())?;
    m.add("PlanError", py.get_type::<PlanError>())?;
    m.add("InfeasibleError", py.get_type::<InfeasibleError>())?;
    m.add("PlanJsonError", py.get_type::<PlanJsonError>())?;
    m.add("PerceptionError", py.get_type::<PerceptionError>())?;
    Ok(())
}

/// Sets attributes on the exception instance of `err`.
fn with_attrs<'py>(py: Python<'py>, err: PyErr, attrs: &[(&str, Bound<'py, PyAny>)]) -> PyErr {
    let value = err.value(py);
    for (name, v) in attrs {
        if let Err(e) = value.setattr(*name, v) {
            return e;
        }
    }
    err
}

fn obj<'py, T: IntoPyObject<'py>>(py: Python<'py>, v: T) -> Bound<'py, PyAny> {
    match v.into_bound_py_any(py) {
        Ok(o) => o,
        Err(_) => py.None().into_bound(py),
    }
}

use pyo3::IntoPyObjectExt;

/// A syntax error in `source` (a formula or descriptor).
pub fn parse_error(py: Python<'_>, source: &str, e: &limp_ltl::ParseError) -> PyErr {
    with_attrs(
        py,
        LtlSyntaxError::new_err(e.to_string()),
        &[
            ("span", obj(py, (e.span.start, e.span.end))),
            ("source", obj(py, source)),
        ],
    )
}

/// An automaton error (the formula is not a task).
pub fn automaton_error(py: Python<'_>, e: &limp_automaton::Error) -> PyErr {
    match e {
        limp_automaton::Error::UnsupportedTask { part, reason } => with_attrs(
            py,
            TaskError::new_err(e.to_string()),
            &[("part", obj(py, part)), ("reason", obj(py, reason))],
        ),
        _ => TaskError::new_err(e.to_string()),
    }
}

/// A scene error.
pub fn scene_error(py: Python<'_>, e: &limp_scene_io::Error) -> PyErr {
    use limp_scene_io::Error as E;
    let msg = e.to_string();
    match e {
        E::Io { path, .. } => with_attrs(
            py,
            SceneIoError::new_err(msg),
            &[("path", obj(py, path.display().to_string()))],
        ),
        E::SpecSyntax {
            field,
            line,
            column,
            ..
        } => with_attrs(
            py,
            SceneSpecError::new_err(msg),
            &[
                ("field", obj(py, field)),
                ("line", obj(py, *line)),
                ("column", obj(py, *column)),
            ],
        ),
        E::Invalid(errors) => {
            let list: Vec<(String, Option<String>, String)> = errors
                .0
                .iter()
                .map(|f| (f.field.clone(), f.id.clone(), f.message.clone()))
                .collect();
            let list = PyList::new(py, list).map(Bound::into_any);
            match list {
                Ok(list) => with_attrs(py, InvalidSceneError::new_err(msg), &[("errors", list)]),
                Err(e) => e,
            }
        }
        E::Urdf { path, .. } => with_attrs(
            py,
            UrdfError::new_err(msg),
            &[("path", obj(py, path.display().to_string()))],
        ),
        E::Mcap { .. } | E::NotAScene { .. } | E::Message { .. } => SceneMcapError::new_err(msg),
        _ => SceneError::new_err(msg),
    }
}

/// A grounding error about descriptor `crd`.
pub fn crd_error(py: Python<'_>, crd: &str, e: &limp_crd::Error) -> PyErr {
    use limp_crd::Error as E;
    let msg = e.to_string();
    let labels = |closest: &[limp_crd::ClosestLabel]| -> Vec<String> {
        closest.iter().map(|c| c.label.clone()).collect()
    };
    match e {
        E::UnknownLabel {
            name,
            descriptor,
            closest,
        } => with_attrs(
            py,
            UnknownLabelError::new_err(msg),
            &[
                ("crd", obj(py, crd)),
                ("name", obj(py, name)),
                ("descriptor", obj(py, descriptor)),
                ("closest", obj(py, labels(closest))),
            ],
        ),
        E::NoMatch {
            descriptor,
            closest,
            ..
        } => with_attrs(
            py,
            NoMatchError::new_err(msg),
            &[
                ("crd", obj(py, crd)),
                ("descriptor", obj(py, descriptor)),
                ("closest", obj(py, labels(closest))),
            ],
        ),
        E::UnknownThreshold { name, .. } | E::InvalidThreshold { name, .. } => {
            with_attrs(py, ConfigError::new_err(msg), &[("field", obj(py, name))])
        }
        E::BadThresholdAssignment { .. } | E::Synonyms { .. } => ConfigError::new_err(msg),
        _ => with_attrs(py, GroundingError::new_err(msg), &[("crd", obj(py, crd))]),
    }
}

/// An offline-translator error about `instruction`.
pub fn translate_error(
    py: Python<'_>,
    instruction: &str,
    e: &limp_translate::TranslateError,
) -> PyErr {
    let span = e.span().map(|s| (s.start, s.end));
    with_attrs(
        py,
        TranslationError::new_err(e.to_string()),
        &[
            ("span", obj(py, span)),
            ("instruction", obj(py, instruction)),
        ],
    )
}

/// An LLM-translator error about `instruction`.
pub fn llm_error(py: Python<'_>, instruction: &str, e: &limp_translate::llm::LlmError) -> PyErr {
    with_attrs(
        py,
        LlmError::new_err(e.to_string()),
        &[
            ("span", py.None().into_bound(py)),
            ("instruction", obj(py, instruction)),
        ],
    )
}

/// A planner error; `formula` is the text of the formula planned or verified.
pub fn planner_error(py: Python<'_>, formula: &str, e: &limp_planner::Error) -> PyErr {
    use limp_planner::Error as E;
    match e {
        E::Task(inner) => automaton_error(py, inner),
        E::Grounding { crd, source } => crd_error(py, crd, source),
        E::Formula(inner) => parse_error(py, formula, inner),
        E::InvalidThreshold { .. } => with_attrs(
            py,
            ConfigError::new_err(e.to_string()),
            &[("field", obj(py, "near"))],
        ),
        E::Config { field, .. } => with_attrs(
            py,
            ConfigError::new_err(e.to_string()),
            &[("field", obj(py, *field))],
        ),
        _ => PlanError::new_err(e.to_string()),
    }
}

/// A plan JSON that does not follow the schema.
pub fn plan_json_error(py: Python<'_>, e: &serde_json::Error) -> PyErr {
    with_attrs(
        py,
        PlanJsonError::new_err(format!("the plan JSON does not follow the schema: {e}")),
        &[("line", obj(py, e.line())), ("column", obj(py, e.column()))],
    )
}

/// No plan exists.
pub fn infeasible(py: Python<'_>, why: &limp_planner::Infeasibility) -> PyErr {
    with_attrs(
        py,
        InfeasibleError::new_err(why.to_string()),
        &[
            ("subgoal", obj(py, &why.subgoal)),
            ("reason", obj(py, &why.reason)),
        ],
    )
}

/// A façade error; `subject` is what was asked about: the instruction translated, the
/// formula planned or verified, or the descriptor grounded.
pub fn pipeline_error(py: Python<'_>, subject: &str, e: &limp_pipeline::Error) -> PyErr {
    use limp_pipeline::Error as E;
    match e {
        E::Scene { source, .. } | E::FixtureScene { source, .. } => scene_error(py, source),
        E::Referent(inner) => crd_error(py, subject, inner),
        E::Translate(inner) => translate_error(py, subject, inner),
        E::LlmSetup(inner) | E::Llm(inner) | E::Baseline(inner) => llm_error(py, subject, inner),
        E::Plan(inner) | E::Verify(inner) => planner_error(py, subject, inner),
        _ => LimpError::new_err(e.to_string()),
    }
}
