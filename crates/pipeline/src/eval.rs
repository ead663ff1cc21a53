//! The plan check of a translator evaluation: each translated instruction is planned in
//! its fixture scene with the default [`Options`], and a success is a plan that was
//! found, verified, and whose trace also satisfies the gold formula.

use std::cell::RefCell;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use limp_ltl::{Atom, Formula};
use limp_planner::PlanOutcome;
use limp_scene_io::Scene;
use limp_translate::eval::{LabelledInstruction, PlanCheck, PlanVerdict};

use crate::error::{Error, Result};
use crate::options::Options;

/// The fixture scenes of a folder, each read once, and the coverage table
/// (`coverage.json`) saying which scene each instruction belongs to.
#[derive(Debug)]
pub struct FixturePlans {
    dir: PathBuf,
    /// Instruction id (normalised, `NLMD-1`) -> scene stem.
    scene_of: BTreeMap<String, String>,
    scenes: RefCell<BTreeMap<String, Scene>>,
    options: Options,
    /// The first scene that failed to read (bad input, for after the evaluation).
    failure: RefCell<Option<Error>>,
}

/// `NLMD-01` and `NLMD-1` are the same instruction.
fn normalise_id(id: &str) -> String {
    match id.rsplit_once('-') {
        Some((category, number)) => match number.parse::<u32>() {
            Ok(n) => format!("{category}-{n}"),
            Err(_) => id.to_owned(),
        },
        None => id.to_owned(),
    }
}

impl FixturePlans {
    /// The scenes of `dir` (`NAME.json` scene specs) with `dir/coverage.json` when it
    /// exists (without it only instructions that name their scene are planned).
    ///
    /// # Errors
    /// [`Error::Coverage`] when `dir` is not a folder or its coverage table is malformed.
    pub fn open(dir: &Path) -> Result<Self> {
        let bad = |path: &Path, reason: String| Error::Coverage {
            path: path.to_owned(),
            reason,
        };
        if !dir.is_dir() {
            return Err(bad(dir, "not a folder".to_owned()));
        }
        let coverage = dir.join("coverage.json");
        let mut scene_of = BTreeMap::new();
        if coverage.is_file() {
            let text =
                std::fs::read_to_string(&coverage).map_err(|e| bad(&coverage, e.to_string()))?;
            let value: serde_json::Value = serde_json::from_str(&text)
                .map_err(|e| bad(&coverage, format!("not JSON: {e}")))?;
            let entries = value
                .get("instructions")
                .and_then(serde_json::Value::as_array)
                .ok_or_else(|| bad(&coverage, "no `instructions` array".to_owned()))?;
            for (k, entry) in entries.iter().enumerate() {
                let field = |name: &str| {
                    entry
                        .get(name)
                        .and_then(serde_json::Value::as_str)
                        .ok_or_else(|| {
                            bad(
                                &coverage,
                                format!("instructions[{k}] has no string `{name}`"),
                            )
                        })
                };
                scene_of.insert(normalise_id(field("id")?), field("scene")?.to_owned());
            }
        }
        Ok(Self {
            dir: dir.to_path_buf(),
            scene_of,
            scenes: RefCell::new(BTreeMap::new()),
            options: Options::default(),
            failure: RefCell::new(None),
        })
    }

    /// The first scene that could not be read during the evaluation, if any (taken, so
    /// it is reported once).
    pub fn take_failure(&self) -> Option<Error> {
        self.failure.borrow_mut().take()
    }

    fn scene_name(&self, instruction: &LabelledInstruction) -> Option<String> {
        instruction
            .scene
            .clone()
            .or_else(|| self.scene_of.get(&normalise_id(&instruction.id)).cloned())
    }

    /// Plans `formula` in `scene` and checks the plan against `gold`.
    fn check_in(
        &self,
        scene: &Scene,
        instruction: &LabelledInstruction,
        formula: &Formula<Atom>,
        gold: &Formula<Atom>,
    ) -> PlanVerdict {
        let run = crate::plan(scene, formula, Some(&instruction.text), &self.options);
        let plan = match run.map(|r| r.outcome) {
            Err(e) => {
                let reason = match &e {
                    Error::Plan(source) => source.to_string(),
                    other => other.to_string(),
                };
                return PlanVerdict::Error { reason };
            }
            Ok(PlanOutcome::Infeasible(why)) => {
                return PlanVerdict::NoPlan {
                    reason: why.to_string(),
                };
            }
            Ok(PlanOutcome::Planned(plan)) => plan,
        };
        if !plan.verified {
            return PlanVerdict::Rejected {
                reason: plan
                    .verification_error
                    .unwrap_or_else(|| "no reason given".to_owned()),
            };
        }
        let steps = plan.steps.len();
        if formula != gold {
            let mut against_gold = plan;
            against_gold.formula = gold.to_string();
            let reason = match crate::verify(&against_gold, scene, &self.options) {
                Ok(Ok(())) => None,
                Ok(Err(violation)) => Some(violation.to_string()),
                Err(Error::Verify(source)) => Some(source.to_string()),
                Err(other) => Some(other.to_string()),
            };
            if let Some(reason) = reason {
                return PlanVerdict::ViolatesGold { reason };
            }
        }
        PlanVerdict::Success { steps }
    }
}

impl PlanCheck for FixturePlans {
    fn check(
        &self,
        instruction: &LabelledInstruction,
        formula: &Formula<Atom>,
        gold: &Formula<Atom>,
    ) -> Option<PlanVerdict> {
        let name = self.scene_name(instruction)?;
        let mut scenes = self.scenes.borrow_mut();
        if !scenes.contains_key(&name) {
            let path = self.dir.join(format!("{name}.json"));
            match Scene::from_spec_file(&path) {
                Ok(scene) => {
                    scenes.insert(name.clone(), scene);
                }
                Err(source) => {
                    self.failure
                        .borrow_mut()
                        .get_or_insert(Error::FixtureScene {
                            path,
                            instruction: instruction.id.clone(),
                            source,
                        });
                    return None;
                }
            }
        }
        let scene = scenes.get(&name)?;
        Some(self.check_in(scene, instruction, formula, gold))
    }
}

#[cfg(test)]
mod tests {
    use super::normalise_id;

    #[test]
    fn ids_compare_without_leading_zeros() {
        assert_eq!(normalise_id("NLMD-01"), "NLMD-1");
        assert_eq!(normalise_id("CST-12"), "CST-12");
        assert_eq!(normalise_id("free-form"), "free-form");
        assert_eq!(normalise_id("plain"), "plain");
    }
}
