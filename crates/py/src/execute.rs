//! `execute` and `SimExecutor`: a plan carried out under the runtime monitor, on the Rust
//! simulator (the GIL released) or on any Python object with the executor protocol of
//! `limp_py.executor` (the Spot driver, a test robot), whose methods the monitor calls
//! tick by tick.

use limp_execute::{
    Event, Executor, Fault, Observation, Outcome, Pose2, Progress, Sighting, SkillResult,
};
use limp_scene_io::Aabb;
use limp_sim::{Events, Sim, SimConfig};
use nalgebra::{Point2, Point3};
use numpy::PyArray2;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors;
use crate::plan::PyPlan;
use crate::scene::{PyScene, grounding_options};

/// The physics simulator (`limp-sim`) as an executor: `SimExecutor(scene, events=None,
/// seed=0)`, `events` an events JSON text (`docs/sim-events.md`). After a run, `trace()`
/// is its executed trace (true poses, skills, events) and `object_position(id)` where an
/// object really is.
#[pyclass(module = "limp_py._native", name = "SimExecutor")]
pub struct PySimExecutor {
    sim: Sim,
}

#[pymethods]
impl PySimExecutor {
    #[new]
    #[pyo3(signature = (scene, events = None, *, seed = 0))]
    fn new(scene: &PyScene, events: Option<&str>, seed: u64) -> PyResult<Self> {
        let events = match events {
            Some(text) => Events::parse(text, "events", &scene.inner),
            None => Ok(Events::none()),
        }
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
        let config = SimConfig {
            seed,
            ..SimConfig::default()
        };
        let sim = Sim::new(&scene.inner, config, events)
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        Ok(Self { sim })
    }

    /// The executed trace as a dict (`limp-trace/1`).
    fn trace<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let text = self
            .sim
            .trace()
            .to_json()
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        py.import("json")?.call_method1("loads", (text,))
    }

    /// Where the object `id` really is, `(x, y, z)`, or `None` for an unknown id.
    fn object_position(&self, id: &str) -> Option<(f64, f64, f64)> {
        self.sim.object_position(id).map(|c| (c.x, c.y, c.z))
    }
}

/// A Python executor driven by the monitor. Python exceptions other than
/// `ExecutionFault` stop the run and are raised again when it returns.
struct PyExecutor<'py> {
    obj: Bound<'py, PyAny>,
    error: Option<PyErr>,
}

impl<'py> PyExecutor<'py> {
    fn fault(&mut self, operation: &str, e: PyErr) -> Fault {
        let py = self.obj.py();
        let is_fault = py
            .import("limp_py.executor")
            .and_then(|m| m.getattr("ExecutionFault"))
            .is_ok_and(|class| e.is_instance(py, &class));
        let message = format!("{operation}: {e}");
        if !is_fault {
            self.error.get_or_insert(e);
        }
        Fault(message)
    }

    fn call<A: pyo3::call::PyCallArgs<'py>>(
        &mut self,
        operation: &str,
        args: A,
    ) -> Result<Bound<'py, PyAny>, Fault> {
        match self.obj.call_method1(operation, args) {
            Ok(v) => Ok(v),
            Err(e) => Err(self.fault(operation, e)),
        }
    }

    /// `"moving"`/`"arrived"`/`"done"`, or an object with a `reason` (Blocked, Failed).
    fn outcome(value: &Bound<'_, PyAny>) -> PyResult<Result<String, String>> {
        if let Ok(text) = value.extract::<String>() {
            return Ok(Ok(text));
        }
        Ok(Err(value.getattr("reason")?.extract::<String>()?))
    }

    fn observation(value: &Bound<'_, PyAny>) -> PyResult<Observation> {
        let (x, y, yaw): (f64, f64, f64) = value.getattr("pose")?.extract()?;
        let objects = value
            .getattr("objects")?
            .try_iter()?
            .map(|s| {
                let s = s?;
                let (cx, cy, cz): (f64, f64, f64) = s.getattr("center")?.extract()?;
                Ok(Sighting {
                    id: s.getattr("id")?.extract()?,
                    center: Point3::new(cx, cy, cz),
                })
            })
            .collect::<PyResult<Vec<_>>>()?;
        let obstacles = value
            .getattr("obstacles")?
            .try_iter()?
            .map(|b| {
                let (lo, hi): ((f64, f64, f64), (f64, f64, f64)) = b?.extract()?;
                Ok(Aabb {
                    min: Point3::new(lo.0, lo.1, lo.2),
                    max: Point3::new(hi.0, hi.1, hi.2),
                })
            })
            .collect::<PyResult<Vec<_>>>()?;
        Ok(Observation {
            time: value.getattr("time")?.extract()?,
            pose: Pose2 { x, y, yaw },
            held: value.getattr("held")?.extract()?,
            objects,
            obstacles,
        })
    }
}

impl Executor for PyExecutor<'_> {
    fn observe(&mut self) -> Result<Observation, Fault> {
        let value = self.call("observe", ())?.unbind();
        let py = self.obj.py();
        Self::observation(value.bind(py)).map_err(|e| self.fault("observe", e))
    }

    fn start_path(&mut self, path: &[Point2<f64>]) -> Result<(), Fault> {
        let py = self.obj.py();
        let rows: Vec<Vec<f64>> = path.iter().map(|p| vec![p.x, p.y]).collect();
        let array =
            PyArray2::from_vec2(py, &rows).map_err(|e| Fault(format!("start_path: {e}")))?;
        self.call("start_path", (array,)).map(|_| ())
    }

    fn next_pose(&mut self) -> Result<Option<Pose2>, Fault> {
        let value = self.call("next_pose", ())?.unbind();
        let py = self.obj.py();
        value
            .bind(py)
            .extract::<Option<(f64, f64, f64)>>()
            .map(|p| p.map(|(x, y, yaw)| Pose2 { x, y, yaw }))
            .map_err(|e| self.fault("next_pose", e))
    }

    fn tick(&mut self) -> Result<Progress, Fault> {
        let value = self.call("tick", ())?.unbind();
        let py = self.obj.py();
        match Self::outcome(value.bind(py)) {
            Ok(Ok(s)) if s == "moving" => Ok(Progress::Moving),
            Ok(Ok(s)) if s == "arrived" => Ok(Progress::Arrived),
            Ok(Ok(s)) => Err(Fault(format!("tick: unknown progress {s:?}"))),
            Ok(Err(reason)) => Ok(Progress::Blocked(reason)),
            Err(e) => Err(self.fault("tick", e)),
        }
    }

    fn stop(&mut self) -> Result<(), Fault> {
        self.call("stop", ()).map(|_| ())
    }

    fn pick(&mut self, object: &str) -> Result<SkillResult, Fault> {
        let value = self.call("pick", (object,))?.unbind();
        self.skill("pick", &value)
    }

    fn release(&mut self, object: &str, place: &str) -> Result<SkillResult, Fault> {
        let value = self.call("release", (object, place))?.unbind();
        self.skill("release", &value)
    }
}

impl PyExecutor<'_> {
    fn skill(&mut self, operation: &str, value: &Py<PyAny>) -> Result<SkillResult, Fault> {
        let py = self.obj.py();
        match Self::outcome(value.bind(py)) {
            Ok(Ok(s)) if s == "done" => Ok(SkillResult::Done),
            Ok(Ok(s)) => Err(Fault(format!("{operation}: unknown result {s:?}"))),
            Ok(Err(reason)) => Ok(SkillResult::Failed(reason)),
            Err(e) => Err(self.fault(operation, e)),
        }
    }
}

/// The result of `execute`.
#[pyclass(module = "limp_py._native", name = "Execution", frozen)]
pub struct PyExecution {
    /// `"completed"`, `"infeasible"`, `"gave_up"` or `"fault"`.
    #[pyo3(get)]
    outcome: String,
    /// Why it did not complete (`None` when it did).
    #[pyo3(get)]
    reason: Option<String>,
    /// Whether the verifier accepts the executed trace.
    #[pyo3(get)]
    verified: bool,
    /// The verifier's objection to the executed trace, if any.
    #[pyo3(get)]
    violation: Option<String>,
    /// How many times the monitor replanned.
    #[pyo3(get)]
    replans: usize,
    events_json: String,
    /// The observed poses `(time, x, y, yaw)`.
    #[pyo3(get)]
    poses: Vec<(f64, f64, f64, f64)>,
}

#[pymethods]
impl PyExecution {
    /// What happened, in order, as dicts (`kind`: step, skill, observed, stopped,
    /// replanned; `time`; the details).
    #[getter]
    fn events<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        py.import("json")?
            .call_method1("loads", (self.events_json.as_str(),))
    }

    fn __repr__(&self) -> String {
        format!(
            "Execution(outcome={:?}, verified={}, replans={})",
            self.outcome, self.verified, self.replans
        )
    }
}

fn to_py(run: &limp_execute::Execution) -> PyResult<PyExecution> {
    let (outcome, reason) = match &run.outcome {
        Outcome::Completed => ("completed", None),
        Outcome::Infeasible(why) => ("infeasible", Some(why.to_string())),
        Outcome::GaveUp(why) => ("gave_up", Some(why.clone())),
        Outcome::Fault(why) => ("fault", Some(why.clone())),
    };
    let events: &[Event] = &run.events;
    Ok(PyExecution {
        outcome: outcome.to_string(),
        reason,
        verified: run.verdict.is_ok(),
        violation: run.verdict.as_ref().err().map(ToString::to_string),
        replans: run.replans,
        events_json: serde_json::to_string(events)
            .map_err(|e| PyValueError::new_err(e.to_string()))?,
        poses: run
            .trace
            .poses
            .iter()
            .map(|p| (p.time, p.pose.x, p.pose.y, p.pose.yaw))
            .collect(),
    })
}

/// Carries `plan` out in `scene` on `executor` under the runtime monitor, as `limp
/// execute` does: a `SimExecutor` (the GIL released) or any object with the executor
/// protocol of `limp_py.executor`. `monitor=False` runs the plan open loop (the first
/// failure ends it). Options as for `plan` (used when replanning). Raises `PlanError`
/// when the plan cannot run in this scene; exceptions from a Python executor other than
/// `ExecutionFault` propagate.
#[pyfunction]
#[pyo3(signature = (plan, scene, executor, *, monitor = true, seed = 0, fmt_samples = 2000,
    frame = "viewer", thresholds = None))]
#[allow(clippy::too_many_arguments, reason = "mirrors the CLI's flags")]
pub fn execute(
    py: Python<'_>,
    plan: &PyPlan,
    scene: &PyScene,
    executor: &Bound<'_, PyAny>,
    monitor: bool,
    seed: u64,
    fmt_samples: usize,
    frame: &str,
    thresholds: Option<&Bound<'_, PyDict>>,
) -> PyResult<PyExecution> {
    let options = limp_pipeline::Options {
        seed,
        fmt_samples,
        ..grounding_options(py, frame, thresholds)?
    };
    options
        .check()
        .map_err(|e| errors::pipeline_error(py, "", &e))?;
    let mut execute_options = limp_pipeline::execute_options(&scene.inner, &options);
    execute_options.monitor = monitor;
    let plan = &plan.inner;
    let failed = |e: limp_execute::Error| {
        errors::PlanError::new_err(format!("cannot execute the plan: {e}"))
    };
    if let Ok(sim) = executor.cast::<PySimExecutor>() {
        let mut sim = sim.borrow_mut();
        let sim = &mut sim.sim;
        let run = py
            .detach(|| limp_execute::execute(plan, &scene.inner, sim, &execute_options))
            .map_err(failed)?;
        return to_py(&run);
    }
    let mut adapter = PyExecutor {
        obj: executor.clone(),
        error: None,
    };
    let run = limp_execute::execute(plan, &scene.inner, &mut adapter, &execute_options)
        .map_err(failed)?;
    if let Some(e) = adapter.error {
        return Err(e);
    }
    to_py(&run)
}
