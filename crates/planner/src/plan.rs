//! The plan: what the planner produces and the verifier checks, serialised as the plan
//! JSON of `docs/plan-json.md`. Positions are map-frame metres.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

/// A complete task-and-motion plan.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Plan {
    /// The instruction the plan follows, when it came from one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub instruction: Option<String>,
    /// The CRD-LTL formula, canonical form.
    pub formula: String,
    /// The scene's name.
    #[serde(default)]
    pub scene: String,
    /// θ, the near threshold in metres.
    pub near_threshold: f64,
    /// Every referent of the formula with the instances it resolved to.
    pub referents: Vec<ReferentReport>,
    /// The task automaton and the states the plan passes through.
    pub automaton: AutomatonReport,
    /// The steps, in order.
    pub steps: Vec<Step>,
    /// Sum of the navigation steps' lengths, metres.
    pub total_length_m: f64,
    /// The verifier's verdict on the whole plan.
    pub verified: bool,
    /// Why the verifier rejected the plan, when it did.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub verification_error: Option<String>,
    /// Referents pinned to one instance (canonical descriptor → instance id), as the
    /// person chose in the interactive dialog; grounding keeps only that instance.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub pins: BTreeMap<String, String>,
}

/// One referent and its instances.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReferentReport {
    /// The descriptor, canonical form.
    pub crd: String,
    /// The matching instances.
    pub resolved: Vec<ResolvedInstance>,
    /// Set when a singular referent the plan acts on ("the table") matched several
    /// instances: which the plan used, and why.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ambiguity: Option<Ambiguity>,
    /// The instances taken as the nearest match of a relation that held for none (graded
    /// relations, `docs/semantics.md`), each with the measurement it is over by:
    /// `"bag_1: isnextto(seat_1): gap 0.70 m, over the 0.50 m threshold"`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub nearest_matches: Vec<String>,
}

/// A singular referent that resolved to several instances, and the plan's choice.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Ambiguity {
    /// The instances the plan's steps went to, picked or released at.
    pub chosen: Vec<String>,
    /// Why those.
    pub why: String,
}

/// One instance a referent resolved to.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ResolvedInstance {
    /// Instance id.
    pub id: String,
    /// Its label.
    #[serde(default)]
    pub label: String,
    /// Its centre, map frame.
    pub position: [f64; 3],
}

/// The task automaton's size and the plan's run through it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AutomatonReport {
    /// Number of states.
    pub states: usize,
    /// The states entered, initial state first.
    pub path: Vec<usize>,
}

/// A robot skill in a plan step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum StepSkill {
    /// Navigate along `path` to a pose near `target_id`.
    Near,
    /// Pick `target_id` at the current pose.
    Pick,
    /// Release the held object at `target_id` (the receptacle).
    Release,
    /// Navigate along `path` where the subgoal names no referent to be near (e.g. to
    /// leave a region).
    Move,
}

/// One step of a plan.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Step {
    /// The skill.
    pub skill: StepSkill,
    /// The skill's referent arguments (canonical descriptors).
    pub args: Vec<String>,
    /// The instance the step targets: where navigation ends near, what is picked, where
    /// the held object is released.
    #[serde(default)]
    pub target_id: Option<String>,
    /// Navigation waypoints `[x, y, z]`, map frame, metres (navigation steps only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub path: Option<Vec<[f64; 3]>>,
    /// Path length, metres (navigation steps only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub length_m: Option<f64>,
    /// The subgoal in English (Listing 4 style).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub subgoal: Option<String>,
}

impl Plan {
    /// The plan as pretty JSON.
    ///
    /// # Errors
    /// Never for plans built by this crate (serde_json fails only on non-string keys).
    pub fn to_json(&self) -> serde_json::Result<String> {
        serde_json::to_string_pretty(self)
    }

    /// A plan from JSON.
    ///
    /// # Errors
    /// The JSON does not follow the schema (the error names the line, column and field).
    pub fn from_json(text: &str) -> serde_json::Result<Self> {
        serde_json::from_str(text)
    }
}
