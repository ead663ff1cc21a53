//! Python embedders behind the core's hooks: an object with `similarity(a, b) -> float`
//! is a [`LabelSimilarity`] for grounding, one with `embed(texts) -> (n, d) array` an
//! [`Embedder`] for the LLM translator's example retrieval
//! (`limp_py.embedding.SentenceEmbedder` has both).
//!
//! The core runs with the GIL released; every call into the object reacquires it. A
//! Python exception raised inside is kept (the first one), the call reports "no
//! similarity" or an embedding error to the core, and the shell re-raises the kept
//! exception once the core returns ([`PyEmbedder::raise_kept`]).

use std::sync::{Arc, Mutex, PoisonError};

use limp_pipeline::{
    DEFAULT_SIMILARITY_THRESHOLD, Embedder, LabelSimilarity, Options, SharedEmbedder,
    SimilarityHook,
};
use numpy::PyReadonlyArray2;
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// A Python embedder object, shared with the core.
#[derive(Debug)]
pub struct PyEmbedder {
    object: Py<PyAny>,
    kept: Mutex<Option<PyErr>>,
}

impl PyEmbedder {
    /// Wraps `object`, which must have every method of `methods` (a `TypeError`
    /// naming the first missing one otherwise).
    pub fn new(object: &Bound<'_, PyAny>, methods: &[&str]) -> PyResult<Arc<Self>> {
        for method in methods {
            if !object.hasattr(*method)? {
                return Err(PyTypeError::new_err(format!(
                    "embedder must have a `{method}` method (see limp_py.embedding.SentenceEmbedder), got {}",
                    object.get_type().name()?
                )));
            }
        }
        Ok(Arc::new(Self {
            object: object.clone().unbind(),
            kept: Mutex::new(None),
        }))
    }

    /// Keeps `err` unless an earlier exception is already kept.
    fn keep(&self, err: PyErr) {
        let mut kept = self.kept.lock().unwrap_or_else(PoisonError::into_inner);
        kept.get_or_insert(err);
    }

    /// `Err` with the first exception the object raised while the core ran, if any.
    pub fn raise_kept(&self) -> PyResult<()> {
        let kept = self
            .kept
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .take();
        kept.map_or(Ok(()), Err)
    }

    fn call_embed(&self, py: Python<'_>, texts: &[&str]) -> PyResult<Vec<Vec<f32>>> {
        let raw = self
            .object
            .bind(py)
            .call_method1("embed", (texts.to_vec(),))?;
        let kwargs = PyDict::new(py);
        kwargs.set_item("dtype", "float32")?;
        let array = py
            .import("numpy")?
            .call_method("asarray", (raw,), Some(&kwargs))?;
        let array: PyReadonlyArray2<'_, f32> = array.extract().map_err(|_| {
            PyValueError::new_err("embedder.embed must return a 2-D array (one row per text)")
        })?;
        Ok(array
            .as_array()
            .rows()
            .into_iter()
            .map(|row| row.to_vec())
            .collect())
    }
}

impl LabelSimilarity for PyEmbedder {
    fn similarity(&self, referent: &str, label: &str) -> f64 {
        Python::attach(|py| {
            self.object
                .bind(py)
                .call_method1("similarity", (referent, label))
                .and_then(|score| score.extract::<f64>())
                .unwrap_or_else(|err| {
                    self.keep(err);
                    f64::NAN
                })
        })
    }
}

impl Embedder for PyEmbedder {
    fn embed(&self, texts: &[&str]) -> Result<Vec<Vec<f32>>, String> {
        Python::attach(|py| {
            self.call_embed(py, texts).map_err(|err| {
                let reason = err.to_string();
                self.keep(err);
                reason
            })
        })
    }
}

/// The embedder argument of a call: `None`, or an object with every method of
/// `methods`.
pub fn embedder_arg(
    embedder: Option<&Bound<'_, PyAny>>,
    methods: &[&str],
) -> PyResult<Option<Arc<PyEmbedder>>> {
    embedder.map(|e| PyEmbedder::new(e, methods)).transpose()
}

/// `options` with `embedder` (when given) as their label similarity, cut off at
/// `threshold` (default [`DEFAULT_SIMILARITY_THRESHOLD`]; it must lie in `[0, 1]`, and
/// means nothing without an embedder).
pub fn with_similarity(
    mut options: Options,
    embedder: Option<&Arc<PyEmbedder>>,
    threshold: Option<f64>,
) -> PyResult<Options> {
    let Some(embedder) = embedder else {
        return match threshold {
            None => Ok(options),
            Some(_) => Err(PyValueError::new_err(
                "similarity_threshold needs an embedder (embedder=SentenceEmbedder())",
            )),
        };
    };
    let threshold = threshold.unwrap_or(DEFAULT_SIMILARITY_THRESHOLD);
    if !(0.0..=1.0).contains(&threshold) {
        return Err(PyValueError::new_err(format!(
            "similarity_threshold must be in [0, 1], got {threshold}"
        )));
    }
    options.label_similarity = Some(SimilarityHook {
        similarity: embedder.clone(),
        threshold,
    });
    Ok(options)
}

/// `embedder` as the example retrieval of the LLM translator.
pub fn shared(embedder: &Arc<PyEmbedder>) -> SharedEmbedder {
    SharedEmbedder(embedder.clone())
}
