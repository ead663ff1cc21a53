//! Perturbation events (`limp-sim-events/1`, documented in `docs/sim-events.md`): what
//! changes in the world while the robot carries out a plan, and when. Reading the JSON
//! file, and validating the events against a scene with errors that name the field.

use std::path::Path;

use limp_scene_io::{Aabb, Scene};
use nalgebra::{Point2, Point3};
use serde::Deserialize;

use crate::error::{Error, Result};

/// The `format` value of an events file.
pub const EVENTS_FORMAT: &str = "limp-sim-events/1";

/// When an event fires. Each event fires at most once, at the end of the first tick (or
/// release) after which its condition holds.
#[derive(Debug, Clone, PartialEq)]
pub enum Trigger {
    /// Once the simulated time is at least this many seconds.
    At(f64),
    /// Once the robot's planar distance to the object's current centre is at most
    /// `distance` metres.
    NearObject {
        /// Metres.
        distance: f64,
        /// Scene object id.
        object: String,
    },
    /// Once the robot's planar distance to `point` is at most `distance` metres.
    NearPoint {
        /// Metres.
        distance: f64,
        /// Map-frame point.
        point: Point2<f64>,
    },
}

/// What an event does.
#[derive(Debug, Clone, PartialEq)]
pub enum Action {
    /// The object is moved: its box centre is set to `to`, and it settles by physics.
    MoveObject {
        /// Scene object id.
        id: String,
        /// New box centre.
        to: Point3<f64>,
    },
    /// A static box appears (a closed door, a box in a corridor).
    AddObstacle(Aabb),
    /// The next `times` picks of the object fail.
    FailGrasp {
        /// Scene object id.
        id: String,
        /// How many picks fail.
        times: u32,
    },
    /// From now on the reported pose has Gaussian noise of `sigma` metres on x and y
    /// (seeded by the sim's seed); the true pose is unchanged.
    LocalisationNoise {
        /// Standard deviation, metres.
        sigma: f64,
    },
}

impl Action {
    /// The action's name as written in the file (`move_object`, …).
    #[must_use]
    pub fn name(&self) -> &'static str {
        match self {
            Self::MoveObject { .. } => "move_object",
            Self::AddObstacle(_) => "add_obstacle",
            Self::FailGrasp { .. } => "fail_grasp",
            Self::LocalisationNoise { .. } => "localisation_noise",
        }
    }
}

/// One event: a trigger and an action.
#[derive(Debug, Clone, PartialEq)]
pub struct Event {
    /// When it fires.
    pub trigger: Trigger,
    /// What it does.
    pub action: Action,
}

/// A list of events, in file order. [`crate::Sim::new`] validates them against its scene
/// ([`Events::validate`]), however they were made.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Events {
    /// The events.
    pub events: Vec<Event>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileSpec {
    format: String,
    #[serde(default)]
    events: Vec<EventSpec>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct EventSpec {
    at: Option<f64>,
    when_within: Option<WithinSpec>,
    move_object: Option<MoveSpec>,
    add_obstacle: Option<BoxSpec>,
    fail_grasp: Option<FailSpec>,
    localisation_noise: Option<NoiseSpec>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct WithinSpec {
    distance: f64,
    object: Option<String>,
    point: Option<[f64; 2]>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct MoveSpec {
    id: String,
    to: [f64; 3],
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct BoxSpec {
    min: [f64; 3],
    max: [f64; 3],
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FailSpec {
    id: String,
    times: u32,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct NoiseSpec {
    sigma: f64,
}

fn invalid(field: impl Into<String>, message: impl Into<String>) -> Error {
    Error::Invalid {
        field: field.into(),
        message: message.into(),
    }
}

impl Events {
    /// No events.
    #[must_use]
    pub fn none() -> Self {
        Self::default()
    }

    /// Reads and validates an events file against `scene`.
    ///
    /// # Errors
    /// [`Error::Io`] when the file cannot be read, [`Error::Parse`] (with line and
    /// column) when it is not an events file, [`Error::Invalid`] naming the field of the
    /// first bad value.
    pub fn read(path: &Path, scene: &Scene) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
            path: path.to_owned(),
            source,
        })?;
        Self::parse(&text, &path.display().to_string(), scene)
    }

    /// Parses and validates events JSON against `scene`; `file` names the text in
    /// parse errors.
    ///
    /// # Errors
    /// As [`Events::read`], less the I/O.
    pub fn parse(text: &str, file: &str, scene: &Scene) -> Result<Self> {
        let text = limp_scene_io::text::refuse_bom(text).map_err(|bom| Error::Parse {
            file: file.to_string(),
            line: 1,
            column: 1,
            field: ".".to_owned(),
            message: bom.to_string(),
        })?;
        let de = &mut serde_json::Deserializer::from_str(text);
        let spec: FileSpec = serde_path_to_error::deserialize(de).map_err(|e| {
            let field = e.path().to_string();
            let inner = e.into_inner();
            Error::Parse {
                file: file.to_string(),
                line: inner.line(),
                column: inner.column(),
                field,
                message: strip_position(&inner.to_string()),
            }
        })?;
        if spec.format != EVENTS_FORMAT {
            return Err(invalid(
                "format",
                format!("expected \"{EVENTS_FORMAT}\", got \"{}\"", spec.format),
            ));
        }
        let mut events = Vec::with_capacity(spec.events.len());
        for (i, e) in spec.events.into_iter().enumerate() {
            events.push(from_spec(e, &format!("events[{i}]"))?);
        }
        let events = Self { events };
        events.validate(scene)?;
        Ok(events)
    }

    /// Checks every event against `scene`: finite numbers, non-negative times, positive
    /// distances, known object ids, boxes and points inside the scene bounds.
    ///
    /// # Errors
    /// [`Error::Invalid`] naming the first bad field (`events[2].move_object.id`).
    pub fn validate(&self, scene: &Scene) -> Result<()> {
        let bounds = scene.bounds();
        let known = |id: &str| scene.objects().iter().any(|o| o.id == id);
        let inside = |p: &Point3<f64>| {
            (0..3).all(|a| p[a] >= bounds.min[a] - 1e-9 && p[a] <= bounds.max[a] + 1e-9)
        };
        for (i, e) in self.events.iter().enumerate() {
            let at = format!("events[{i}]");
            match &e.trigger {
                Trigger::At(t) => {
                    if !t.is_finite() || *t < 0.0 {
                        return Err(invalid(
                            format!("{at}.at"),
                            format!("must be a finite, non-negative time, got {t}"),
                        ));
                    }
                }
                Trigger::NearObject { distance, object } => {
                    check_distance(*distance, &at)?;
                    if !known(object) {
                        return Err(invalid(
                            format!("{at}.when_within.object"),
                            format!("unknown object \"{object}\""),
                        ));
                    }
                }
                Trigger::NearPoint { distance, point } => {
                    check_distance(*distance, &at)?;
                    let f = format!("{at}.when_within.point");
                    check_finite(point.coords.as_slice(), &f)?;
                }
            }
            match &e.action {
                Action::MoveObject { id, to } => {
                    if !known(id) {
                        return Err(invalid(
                            format!("{at}.move_object.id"),
                            format!("unknown object \"{id}\""),
                        ));
                    }
                    let f = format!("{at}.move_object.to");
                    check_finite(to.coords.as_slice(), &f)?;
                    if !inside(to) {
                        return Err(invalid(
                            f,
                            format!(
                                "{} lies outside the scene bounds {}",
                                fmt3(to),
                                fmt_box(&bounds)
                            ),
                        ));
                    }
                }
                Action::AddObstacle(b) => {
                    let f = format!("{at}.add_obstacle");
                    check_finite(b.min.coords.as_slice(), &format!("{f}.min"))?;
                    check_finite(b.max.coords.as_slice(), &format!("{f}.max"))?;
                    if (0..3).any(|a| b.min[a] >= b.max[a]) {
                        return Err(invalid(
                            format!("{f}.max"),
                            format!(
                                "must exceed min on every axis: min {}, max {}",
                                fmt3(&b.min),
                                fmt3(&b.max)
                            ),
                        ));
                    }
                    if !inside(&b.min) || !inside(&b.max) {
                        return Err(invalid(
                            f,
                            format!(
                                "the box {} lies outside the scene bounds {}",
                                fmt_box(b),
                                fmt_box(&bounds)
                            ),
                        ));
                    }
                }
                Action::FailGrasp { id, times } => {
                    if !known(id) {
                        return Err(invalid(
                            format!("{at}.fail_grasp.id"),
                            format!("unknown object \"{id}\""),
                        ));
                    }
                    if *times == 0 {
                        return Err(invalid(
                            format!("{at}.fail_grasp.times"),
                            "must be at least 1",
                        ));
                    }
                }
                Action::LocalisationNoise { sigma } => {
                    if !sigma.is_finite() || *sigma < 0.0 || *sigma > 10.0 {
                        return Err(invalid(
                            format!("{at}.localisation_noise.sigma"),
                            format!("must be a finite number in [0, 10] metres, got {sigma}"),
                        ));
                    }
                }
            }
        }
        Ok(())
    }
}

/// serde_json appends " at line L column C"; the error carries them as fields.
fn strip_position(message: &str) -> String {
    match message.rfind(" at line ") {
        Some(i) => message[..i].to_string(),
        None => message.to_string(),
    }
}

fn check_distance(d: f64, at: &str) -> Result<()> {
    if d.is_finite() && d > 0.0 {
        Ok(())
    } else {
        Err(invalid(
            format!("{at}.when_within.distance"),
            format!("must be a positive, finite distance, got {d}"),
        ))
    }
}

fn check_finite(values: &[f64], field: &str) -> Result<()> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(k) => Err(invalid(
            format!("{field}[{k}]"),
            format!("must be finite, got {}", values[k]),
        )),
        None => Ok(()),
    }
}

fn fmt3(p: &Point3<f64>) -> String {
    format!("[{}, {}, {}]", p.x, p.y, p.z)
}

fn fmt_box(b: &Aabb) -> String {
    format!("{}–{}", fmt3(&b.min), fmt3(&b.max))
}

fn from_spec(e: EventSpec, at: &str) -> Result<Event> {
    let trigger = match (e.at, e.when_within) {
        (Some(t), None) => Trigger::At(t),
        (None, Some(w)) => match (w.object, w.point) {
            (Some(object), None) => Trigger::NearObject {
                distance: w.distance,
                object,
            },
            (None, Some(p)) => Trigger::NearPoint {
                distance: w.distance,
                point: Point2::new(p[0], p[1]),
            },
            _ => {
                return Err(invalid(
                    format!("{at}.when_within"),
                    "needs exactly one of `object` and `point`",
                ));
            }
        },
        _ => {
            return Err(invalid(
                at,
                "needs exactly one trigger: `at` or `when_within`",
            ));
        }
    };
    let mut actions = Vec::new();
    if let Some(m) = e.move_object {
        actions.push(Action::MoveObject {
            id: m.id,
            to: Point3::from(m.to),
        });
    }
    if let Some(b) = e.add_obstacle {
        actions.push(Action::AddObstacle(Aabb {
            min: Point3::from(b.min),
            max: Point3::from(b.max),
        }));
    }
    if let Some(f) = e.fail_grasp {
        actions.push(Action::FailGrasp {
            id: f.id,
            times: f.times,
        });
    }
    if let Some(n) = e.localisation_noise {
        actions.push(Action::LocalisationNoise { sigma: n.sigma });
    }
    if actions.len() != 1 {
        return Err(invalid(
            at,
            format!(
                "needs exactly one action (`move_object`, `add_obstacle`, `fail_grasp`, `localisation_noise`), got {}",
                actions.len()
            ),
        ));
    }
    let action = actions.remove(0);
    Ok(Event { trigger, action })
}
