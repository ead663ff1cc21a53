//! Python bindings of limp: the compiled module `limp_py._native`.
//!
//! A thin shell: conversions between Python/numpy values and the core types, the GIL
//! released around planning, and one Python exception class per Rust error kind. No
//! planning logic lives here.
//!
//! 1. [`errors`], the exception classes under `LimpError` and the error mapping.
//! 2. [`formula`], `Formula`, `parse_formula`, `equivalent`.
//! 3. [`automaton`], `Automaton`.
//! 4. [`scene`], `Scene`, `ground`, `ground_explained`.
//! 5. [`plan`], `translate`, `plan`, `verify`, `Plan`.
//! 6. [`embed`], Python embedders (`limp_py.embedding`) as the core's label-similarity
//!    and example-retrieval hooks.
//! 7. [`execute`], `execute`, `SimExecutor`, `Execution`.

pub mod automaton;
pub mod embed;
pub mod errors;
pub mod execute;
pub mod formula;
pub mod perception;
pub mod plan;
pub mod scene;

use pyo3::prelude::*;

/// The compiled module `limp_py._native`.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    errors::register(m)?;
    m.add_class::<formula::PyFormula>()?;
    m.add_class::<automaton::PyAutomaton>()?;
    m.add_function(wrap_pyfunction!(formula::parse_formula, m)?)?;
    m.add_function(wrap_pyfunction!(formula::equivalent, m)?)?;
    m.add_class::<scene::PyScene>()?;
    m.add_function(wrap_pyfunction!(scene::ground, m)?)?;
    m.add_function(wrap_pyfunction!(scene::ground_explained, m)?)?;
    m.add_class::<plan::PyPlan>()?;
    m.add_function(wrap_pyfunction!(plan::translate, m)?)?;
    m.add_function(wrap_pyfunction!(plan::plan, m)?)?;
    m.add_function(wrap_pyfunction!(plan::verify, m)?)?;
    m.add_function(wrap_pyfunction!(plan::verify_reason, m)?)?;
    m.add_class::<execute::PySimExecutor>()?;
    m.add_class::<execute::PyExecution>()?;
    m.add_function(wrap_pyfunction!(execute::execute, m)?)?;
    m.add_class::<perception::PyFusion>()?;
    m.add_class::<perception::PyEnvironmentMap>()?;
    m.add_function(wrap_pyfunction!(perception::perception_back_project, m)?)?;
    m.add_function(wrap_pyfunction!(perception::perception_render, m)?)?;
    m.add_function(wrap_pyfunction!(perception::perception_look_at, m)?)?;
    m.add_function(wrap_pyfunction!(perception::label_matches, m)?)?;
    Ok(())
}
