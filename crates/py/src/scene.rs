//! `Scene` (a validated `limp_scene_io::Scene`: from a spec, a scene MCAP) and `ground`
//! (a referent descriptor resolved against the scene's semantic map, as `limp ground`).

use std::path::PathBuf;

use limp_pipeline::Options;
use limp_scene_io::{Scene, SceneSpec};
use numpy::PyReadonlyArray2;
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

use crate::{embed, errors};

/// A validated scene with its derived maps (voxels, navigation grid, semantic map).
#[pyclass(module = "limp_py._native", name = "Scene", frozen)]
#[derive(Debug)]
pub struct PyScene {
    pub(crate) inner: Scene,
}

fn json_module(py: Python<'_>) -> PyResult<Bound<'_, PyModule>> {
    py.import("json")
}

/// `v.tolist()` for numpy arrays and scalars, `v` itself otherwise.
fn as_list<'py>(v: Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    if v.hasattr("tolist")? {
        v.call_method0("tolist")
    } else {
        Ok(v)
    }
}

/// The JSON text of `objects`: a list of dicts, or a dict of columns (`{"id": [...],
/// "label": [...], "center": N x 3 array, ...}`, one row per object). numpy arrays and
/// scalars anywhere in them are read through `tolist()`.
fn objects_to_json(py: Python<'_>, objects: &Bound<'_, PyAny>) -> PyResult<String> {
    let tolist = py
        .import("operator")?
        .call_method1("methodcaller", ("tolist",))?;
    let rows = match objects.cast::<PyDict>() {
        Ok(columns) => {
            let ids = columns
                .get_item("id")?
                .ok_or_else(|| PyValueError::new_err("objects as columns need an `id` column"))?;
            let n = as_list(ids)?.len()?;
            let rows: Vec<Bound<'_, PyDict>> = (0..n).map(|_| PyDict::new(py)).collect();
            for (key, column) in columns.iter() {
                let column = as_list(column)?;
                if column.len()? != n {
                    return Err(PyValueError::new_err(format!(
                        "objects[{}] has {} rows, objects['id'] has {n}",
                        key.repr()?,
                        column.len()?
                    )));
                }
                for (k, row) in rows.iter().enumerate() {
                    row.set_item(&key, column.get_item(k)?)?;
                }
            }
            pyo3::types::PyList::new(py, rows)?.into_any()
        }
        Err(_) => objects.clone(),
    };
    let kwargs = PyDict::new(py);
    kwargs.set_item("default", tolist)?;
    json_module(py)?
        .call_method("dumps", (rows,), Some(&kwargs))
        .map_err(|e| {
            PyTypeError::new_err(format!(
                "objects must be a list of dicts or a dict of columns of JSON-like values or numpy arrays: {e}"
            ))
        })?
        .extract()
}

#[pymethods]
impl PyScene {
    /// A scene from a spec (`docs/scene-mcap.md`): a `dict`, JSON text (a `str` starting with `{`),
    /// or the path of a spec file (`str` or `os.PathLike`; a `robot.urdf` is resolved
    /// against the file's folder). Raises a `SceneError` subclass on bad input.
    #[staticmethod]
    fn from_spec(py: Python<'_>, spec: &Bound<'_, PyAny>) -> PyResult<Self> {
        let text: Option<String> = if spec.cast::<PyDict>().is_ok() {
            Some(
                json_module(py)?
                    .call_method1("dumps", (spec,))?
                    .extract::<String>()?,
            )
        } else if let Ok(s) = spec.cast::<PyString>() {
            let s = s.to_str()?;
            s.trim_start().starts_with('{').then(|| s.to_owned())
        } else {
            None
        };
        let scene = match text {
            Some(text) => SceneSpec::from_json(&text).and_then(|s| Scene::from_spec(&s, None)),
            None => {
                let path: PathBuf = spec.extract().map_err(|_| {
                    PyTypeError::new_err("expected a dict, JSON text or the path of a spec file")
                })?;
                py.detach(|| Scene::from_spec_file(&path))
            }
        };
        scene
            .map(|inner| Self { inner })
            .map_err(|e| errors::scene_error(py, &e))
    }

    /// A scene from perception output: `points`, an `N x 3` float64 array of map-frame
    /// points (read without a copy), voxelised at `resolution` by `limp_tpsm`'s point
    /// import; `objects`, dicts with `id`, `label`, `center` and optional `size`, `score`,
    /// `obstacle` (default `False`: the points already carry the geometry), or the same as
    /// a dict of columns (`{"id": [...], "label": [...], "center": N x 3 array}`); numpy
    /// arrays and scalars are accepted anywhere in them;
    /// `robot_start` `[x, y, z]`. `bounds` `(min, max)` defaults to the box around the
    /// points, the objects and the start, one voxel wider (`SceneSpec::fit_bounds`).
    /// Points outside `bounds` are left out; a non-finite point raises `SceneError`
    /// naming its row. Built by `limp_scene_io::Scene::from_points`.
    #[staticmethod]
    #[pyo3(signature = (points, objects, robot_start, *, name = "scene", bounds = None,
        resolution = 0.05, robot_yaw = 0.0, robot_radius = 0.35, robot_height = 0.9,
        frame = "map", description = None))]
    #[allow(clippy::too_many_arguments, reason = "mirrors the scene spec's fields")]
    fn from_arrays(
        py: Python<'_>,
        points: PyReadonlyArray2<'_, f64>,
        objects: &Bound<'_, PyAny>,
        robot_start: [f64; 3],
        name: &str,
        bounds: Option<([f64; 3], [f64; 3])>,
        resolution: f64,
        robot_yaw: f64,
        robot_radius: f64,
        robot_height: f64,
        frame: &str,
        description: Option<&str>,
    ) -> PyResult<Self> {
        let view = points.as_array();
        if view.ncols() != 3 {
            return Err(PyValueError::new_err(format!(
                "points must be an N x 3 array, got N x {}",
                view.ncols()
            )));
        }
        let objects_json = objects_to_json(py, objects)?;
        let header = serde_json::json!({
            "name": name,
            "frame": frame,
            "description": description,
            "bounds": {"min": [0.0, 0.0, 0.0], "max": [1.0, 1.0, 1.0]},
            "resolution": resolution,
            "robot": {"start": robot_start, "yaw": robot_yaw, "radius": robot_radius,
                      "height": robot_height},
        });
        let mut spec_value = header;
        let objs: serde_json::Value = serde_json::from_str(&objects_json)
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        let objs = match objs {
            serde_json::Value::Array(items) => items
                .into_iter()
                .map(|mut o| {
                    if let serde_json::Value::Object(m) = &mut o {
                        m.entry("obstacle")
                            .or_insert(serde_json::Value::Bool(false));
                        if m.get("size").is_some_and(serde_json::Value::is_null) {
                            m.remove("size");
                        }
                        if m.get("score").is_some_and(serde_json::Value::is_null) {
                            m.remove("score");
                        }
                    }
                    o
                })
                .collect(),
            _ => return Err(PyTypeError::new_err("objects must be a list of dicts")),
        };
        spec_value["objects"] = serde_json::Value::Array(objs);
        if description.is_none()
            && let serde_json::Value::Object(m) = &mut spec_value
        {
            m.remove("description");
        }
        let mut spec = SceneSpec::from_json(&spec_value.to_string())
            .map_err(|e| errors::scene_error(py, &e))?;
        // Rows of a C-contiguous N x 3 array are read in place; other layouts are copied.
        let copied: Vec<[f64; 3]>;
        let rows: &[[f64; 3]] = match view
            .as_slice()
            .and_then(|flat| bytemuck::try_cast_slice(flat).ok())
        {
            Some(rows) => rows,
            None => {
                copied = view
                    .rows()
                    .into_iter()
                    .map(|r| [r[0], r[1], r[2]])
                    .collect();
                &copied
            }
        };
        match bounds {
            Some((lo, hi)) => {
                spec.bounds.min = lo;
                spec.bounds.max = hi;
            }
            None => spec.fit_bounds(rows),
        }
        py.detach(|| Scene::from_points(&spec, rows))
            .map(|inner| Self { inner })
            .map_err(|e| errors::scene_error(py, &e))
    }

    /// A scene read from a scene MCAP (`docs/scene-mcap.md`).
    #[staticmethod]
    fn from_mcap(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        py.detach(|| limp_scene_io::read_scene_mcap(&path))
            .map(|inner| Self { inner })
            .map_err(|e| errors::scene_error(py, &e))
    }

    /// Writes the scene as a scene MCAP (atomically).
    fn to_mcap(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        py.detach(|| limp_scene_io::write_scene_mcap(&self.inner, &path))
            .map_err(|e| errors::scene_error(py, &e))
    }

    /// The scene as a spec `dict` (box-based scenes round-trip; point-cloud geometry is
    /// not representable in a spec).
    fn to_spec<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let text = self
            .inner
            .to_spec()
            .to_json()
            .map_err(|e| errors::scene_error(py, &e))?;
        json_module(py)?.call_method1("loads", (text,))
    }

    /// Scene name.
    #[getter]
    fn name(&self) -> &str {
        self.inner.name()
    }

    /// Name of the map frame.
    #[getter]
    fn frame(&self) -> &str {
        self.inner.frame()
    }

    /// Free-text description.
    #[getter]
    fn description(&self) -> Option<&str> {
        self.inner.description()
    }

    /// Voxel edge length, metres.
    #[getter]
    fn resolution(&self) -> f64 {
        self.inner.resolution()
    }

    /// `(min, max)` corners of the scene bounds, map frame.
    #[getter]
    fn bounds(&self) -> ([f64; 3], [f64; 3]) {
        let b = self.inner.bounds();
        ([b.min.x, b.min.y, b.min.z], [b.max.x, b.max.y, b.max.z])
    }

    /// The robot's start position `[x, y, z]`.
    #[getter]
    fn robot_start(&self) -> [f64; 3] {
        let s = self.inner.robot().start;
        [s.x, s.y, s.z]
    }

    /// The robot's start heading about z, radians.
    #[getter]
    fn robot_yaw(&self) -> f64 {
        self.inner.robot().yaw
    }

    /// The robot's footprint radius, metres.
    #[getter]
    fn robot_radius(&self) -> f64 {
        self.inner.robot_radius()
    }

    /// The labelled objects as dicts (`id`, `label`, `center`, `size`, `score`,
    /// `obstacle`), in scene order.
    #[getter]
    fn objects<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        self.inner
            .objects()
            .iter()
            .map(|o| {
                let d = PyDict::new(py);
                d.set_item("id", &o.id)?;
                d.set_item("label", &o.label)?;
                d.set_item("center", [o.center.x, o.center.y, o.center.z])?;
                d.set_item("size", o.size.map(|s| [s.x, s.y, s.z]))?;
                d.set_item("score", o.score)?;
                d.set_item("obstacle", o.obstacle)?;
                let evidence = o
                    .evidence
                    .iter()
                    .map(|e| (e.frame.as_str(), e.label.as_str(), e.score, e.points));
                d.set_item("evidence", evidence_dicts(py, evidence)?)?;
                Ok(d)
            })
            .collect()
    }

    fn __repr__(&self) -> String {
        format!(
            "Scene(name={:?}, objects={}, obstacles={})",
            self.inner.name(),
            self.inner.objects().len(),
            self.inner.obstacles().len()
        )
    }
}

/// Perception evidence as dicts `frame`, `label`, `score`, `points`.
pub(crate) fn evidence_dicts<'py, 'a>(
    py: Python<'py>,
    items: impl Iterator<Item = (&'a str, &'a str, f64, usize)>,
) -> PyResult<Vec<Bound<'py, PyDict>>> {
    items
        .map(|(frame, label, score, points)| {
            let item = PyDict::new(py);
            item.set_item("frame", frame)?;
            item.set_item("label", label)?;
            item.set_item("score", score)?;
            item.set_item("points", points)?;
            Ok(item)
        })
        .collect()
}

/// The default options with the frame named `frame` (`"viewer"` or `"map"`, as
/// `--frame`) and the comparator thresholds `overrides` (name -> metres, as repeated
/// `--comparator-threshold NAME=VALUE`).
pub fn grounding_options(
    py: Python<'_>,
    frame: &str,
    overrides: Option<&Bound<'_, PyDict>>,
) -> PyResult<Options> {
    let mut options = Options::default();
    for (name, value) in thresholds_items(overrides)?.unwrap_or_default() {
        options
            .comparators
            .set(&name, value)
            .map_err(|e| errors::crd_error(py, &name, &e))?;
    }
    options.frame = frame.parse().map_err(PyValueError::new_err)?;
    Ok(options)
}

/// Sorted `(name, value)` pairs of a thresholds dict.
fn thresholds_items(d: Option<&Bound<'_, PyDict>>) -> PyResult<Option<Vec<(String, f64)>>> {
    d.map(|d| {
        d.iter()
            .map(|(k, v)| Ok((k.extract::<String>()?, v.extract::<f64>()?)))
            .collect::<PyResult<Vec<(String, f64)>>>()
    })
    .transpose()
}

/// Resolves the descriptor `crd` in `scene` with the options of `ground`; the canonical
/// descriptor and the grounding (a failure is part of it, not an error).
#[allow(clippy::too_many_arguments, reason = "the options of `ground`")]
fn run_grounding(
    py: Python<'_>,
    scene: &PyScene,
    crd: &str,
    frame: &str,
    thresholds: Option<&Bound<'_, PyDict>>,
    embedder: Option<&Bound<'_, PyAny>>,
    similarity_threshold: Option<f64>,
) -> PyResult<(String, limp_pipeline::Grounding)> {
    let referent = limp_crd::parse_referent(crd).map_err(|e| errors::parse_error(py, crd, &e))?;
    let embedder = embed::embedder_arg(embedder, &["similarity"])?;
    let options = embed::with_similarity(
        grounding_options(py, frame, thresholds)?,
        embedder.as_ref(),
        similarity_threshold,
    )?;
    let grounding = py.detach(|| limp_pipeline::ground(&scene.inner, &referent, &options));
    if let Some(embedder) = &embedder {
        embedder.raise_kept()?;
    }
    let descriptor = referent.to_string();
    let grounding = grounding.map_err(|e| errors::pipeline_error(py, &descriptor, &e))?;
    Ok((descriptor, grounding))
}

/// The ids of the instances of `scene` that the referent descriptor `crd` resolves to,
/// in scene order (`limp ground`). `frame`: `"viewer"` (the robot's start pose) or
/// `"map"`; `thresholds`: comparator threshold overrides, metres; `embedder`: an object
/// with `similarity(name, label) -> float` (`limp_py.embedding.SentenceEmbedder`) whose
/// score, when at least `similarity_threshold` (default 0.7), matches a label that no
/// rule matches (the `similar` rank). Raises `LtlSyntaxError` for a bad descriptor,
/// `UnknownLabelError` / `NoMatchError` when nothing matches, `ConfigError` for a bad
/// threshold.
#[pyfunction]
#[pyo3(signature = (scene, crd, *, frame = "viewer", thresholds = None, embedder = None,
    similarity_threshold = None))]
pub fn ground(
    py: Python<'_>,
    scene: &PyScene,
    crd: &str,
    frame: &str,
    thresholds: Option<&Bound<'_, PyDict>>,
    embedder: Option<&Bound<'_, PyAny>>,
    similarity_threshold: Option<f64>,
) -> PyResult<Vec<String>> {
    let (descriptor, grounding) = run_grounding(
        py,
        scene,
        crd,
        frame,
        thresholds,
        embedder,
        similarity_threshold,
    )?;
    match grounding.failure {
        None => Ok(grounding.resolution.ids),
        Some(e) => Err(errors::crd_error(py, &descriptor, &e)),
    }
}

/// As `ground`, with the explanation (`limp ground --json`): a dict with `crd` (the
/// canonical descriptor), `matches` (the ids), `failure` (why nothing matches, or
/// `None`) and `explanation` (every sub-descriptor's candidates, each with its
/// `label_match` rule — `exact`, `head` or `similar` with its `score` — and verdict).
/// Matching nothing is not an error here.
#[pyfunction]
#[pyo3(signature = (scene, crd, *, frame = "viewer", thresholds = None, embedder = None,
    similarity_threshold = None))]
pub fn ground_explained<'py>(
    py: Python<'py>,
    scene: &PyScene,
    crd: &str,
    frame: &str,
    thresholds: Option<&Bound<'_, PyDict>>,
    embedder: Option<&Bound<'_, PyAny>>,
    similarity_threshold: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let (descriptor, grounding) = run_grounding(
        py,
        scene,
        crd,
        frame,
        thresholds,
        embedder,
        similarity_threshold,
    )?;
    let explanation = serde_json::to_string(&grounding.resolution.explanation)
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    let report = PyDict::new(py);
    report.set_item("crd", descriptor)?;
    report.set_item("matches", grounding.resolution.ids)?;
    report.set_item("failure", grounding.failure.map(|e| e.to_string()))?;
    report.set_item(
        "explanation",
        json_module(py)?.call_method1("loads", (explanation,))?,
    )?;
    Ok(report)
}
