//! Scoring a translator on a labelled instruction set (`fixtures/instructions/*.json`).
//!
//! An answer is *correct* when its formula is language-equivalent to the gold formula
//! ([`limp_automaton::equivalent`]), *refused* when the translator declined (with a span),
//! and *wrong* otherwise. With a [`PlanCheck`] (the CLI's, which plans in the fixture
//! scenes with `limp_planner`), every translated formula is also planned in the
//! instruction's scene: a *plan success* is a plan that was found, passed the verifier,
//! and whose trace also satisfies the **gold** formula (so a wrong formula whose plan
//! happens to exist is still a failure). The gold formula is planned too, as the ceiling
//! of that column (some instructions are contradictory by design and have no plan).

use crate::{TranslateError, Translator};
use limp_ltl::{Atom, Formula};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// One labelled instruction.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct LabelledInstruction {
    /// Stable id (`CST-24`).
    pub id: String,
    /// Category: NLMD, NLMC, OKRB, CT or CST (seed Listings 8–12).
    pub category: String,
    /// The instruction as given.
    pub text: String,
    /// The hand-written gold CRD-LTL formula.
    pub gold: String,
    /// Whether choosing the right objects needs commonsense (a refusal is the expected
    /// offline answer).
    pub commonsense: bool,
    /// Why the gold formula is what it is, where that is not obvious.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub note: String,
    /// The fixture scene the instruction is planned in (a `fixtures/scenes/*.json` stem),
    /// when the set says so; otherwise a [`PlanCheck`] looks the id up itself.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scene: Option<String>,
}

/// A labelled instruction file.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct LabelledSet {
    /// What the set is and where it comes from.
    pub description: String,
    /// The instructions.
    pub instructions: Vec<LabelledInstruction>,
}

/// Errors of loading or scoring a labelled set.
#[derive(Debug, thiserror::Error)]
pub enum EvalError {
    /// The file could not be read.
    #[error("cannot read {path}")]
    Read {
        /// The file.
        path: String,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// The file is not a labelled set.
    #[error("{path} is not a labelled instruction set")]
    Format {
        /// The file.
        path: String,
        /// Why.
        #[source]
        source: serde_json::Error,
    },
    /// A gold formula does not parse.
    #[error("gold formula of {id} does not parse: {source}")]
    Gold {
        /// The instruction id.
        id: String,
        /// The parse error.
        #[source]
        source: limp_ltl::ParseError,
    },
}

/// Reads a labelled set.
pub fn load(path: &Path) -> Result<LabelledSet, EvalError> {
    let shown = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| EvalError::Read {
        path: shown.clone(),
        source,
    })?;
    serde_json::from_str(&text).map_err(|source| EvalError::Format {
        path: shown,
        source,
    })
}

/// What planning one formula in the instruction's fixture scene gave.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
#[serde(tag = "verdict", rename_all = "snake_case")]
pub enum PlanVerdict {
    /// A plan was found, verified, and its trace satisfies the gold formula too.
    Success {
        /// Plan steps.
        steps: usize,
    },
    /// The planner found no plan (its reason names the failing subgoal).
    NoPlan {
        /// Why.
        reason: String,
    },
    /// A plan was found but the verifier rejected it.
    Rejected {
        /// The verifier's reason.
        reason: String,
    },
    /// The plan satisfies the translated formula but not the gold one.
    ViolatesGold {
        /// The verifier's reason against the gold formula.
        reason: String,
    },
    /// Planning could not start (a referent grounds to nothing, the formula is not a
    /// task, ...).
    Error {
        /// Why.
        reason: String,
    },
}

impl PlanVerdict {
    /// Whether this counts as a plan success.
    pub fn is_success(&self) -> bool {
        matches!(self, Self::Success { .. })
    }
}

/// Plans formulas in an instruction's fixture scene (implemented by the CLI on top of
/// `limp_planner`, which this crate does not depend on).
pub trait PlanCheck {
    /// Plans `formula` for `instruction` in its scene and checks the plan against the
    /// verifier and against `gold`; `None` when no scene is known for the instruction.
    fn check(
        &self,
        instruction: &LabelledInstruction,
        formula: &Formula<Atom>,
        gold: &Formula<Atom>,
    ) -> Option<PlanVerdict>;
}

/// What happened to one instruction.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
#[serde(tag = "outcome", rename_all = "snake_case")]
pub enum Outcome {
    /// Equivalent to the gold formula.
    Correct {
        /// The formula produced.
        formula: String,
    },
    /// A formula that is not equivalent to the gold one.
    Wrong {
        /// The formula produced.
        formula: String,
        /// A lasso word on which the two differ.
        witness: String,
    },
    /// The translator declined.
    Refused {
        /// Its message (quoting the span).
        reason: String,
        /// Whether the refusal quotes a span of the instruction.
        quoted: bool,
    },
}

/// The outcome of one instruction.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct Row {
    /// Instruction id.
    pub id: String,
    /// Category.
    pub category: String,
    /// Marked as needing commonsense.
    pub commonsense: bool,
    /// Outcome.
    #[serde(flatten)]
    pub outcome: Outcome,
    /// The translated formula planned in the fixture scene, when a [`PlanCheck`] was
    /// given and knows the scene (`None` for refusals: nothing to plan).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub plan: Option<PlanVerdict>,
    /// The gold formula planned in the same scene (the ceiling of the plan column).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gold_plan: Option<PlanVerdict>,
}

/// Per-category totals.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize)]
pub struct Score {
    /// Instructions.
    pub total: usize,
    /// Equivalent to gold.
    pub correct: usize,
    /// Refused with a quoted span.
    pub refused: usize,
    /// Wrong formulas.
    pub wrong: usize,
    /// Instructions with a fixture scene, when plans were checked.
    pub plan_checked: usize,
    /// Translated formulas whose plan succeeded (found, verified, satisfies gold).
    pub plan_ok: usize,
    /// Gold formulas whose plan succeeded.
    pub gold_plan_ok: usize,
}

impl Score {
    /// Correct answers as a percentage of all instructions.
    pub fn accuracy(&self) -> f64 {
        if self.total == 0 {
            0.0
        } else {
            100.0 * self.correct as f64 / self.total as f64
        }
    }

    /// Plan successes as a percentage of the instructions with a scene.
    pub fn plan_rate(&self) -> f64 {
        if self.plan_checked == 0 {
            0.0
        } else {
            100.0 * self.plan_ok as f64 / self.plan_checked as f64
        }
    }

    fn add(&mut self, other: &Score) {
        self.total += other.total;
        self.correct += other.correct;
        self.refused += other.refused;
        self.wrong += other.wrong;
        self.plan_checked += other.plan_checked;
        self.plan_ok += other.plan_ok;
        self.gold_plan_ok += other.gold_plan_ok;
    }
}

/// The evaluation of a labelled set.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Report {
    /// The translator's name.
    pub translator: String,
    /// Per instruction.
    pub rows: Vec<Row>,
    /// Per category, in the seed's order, then any other category.
    pub categories: BTreeMap<String, Score>,
    /// Whether plans were checked (a [`PlanCheck`] was given).
    pub plans_checked: bool,
}

/// Translates every instruction and compares with the gold formula by language
/// equivalence; with `plan`, also plans the translated and the gold formula.
pub fn evaluate(
    translator: &dyn Translator,
    set: &LabelledSet,
    plan: Option<&dyn PlanCheck>,
) -> Result<Report, EvalError> {
    let mut rows = Vec::new();
    let mut categories: BTreeMap<String, Score> = BTreeMap::new();
    for item in &set.instructions {
        let gold = limp_ltl::parse(&item.gold).map_err(|source| EvalError::Gold {
            id: item.id.clone(),
            source,
        })?;
        let score = categories.entry(item.category.clone()).or_default();
        score.total += 1;
        let gold_plan = plan.and_then(|p| p.check(item, &gold, &gold));
        let (outcome, planned) = match translator.translate(&item.text) {
            Ok(t) => {
                let formula = t.formula.to_string();
                let planned = plan.and_then(|p| {
                    if t.formula == gold {
                        gold_plan.clone()
                    } else {
                        p.check(item, &t.formula, &gold)
                    }
                });
                (judge(&t.formula, &gold, formula, score), planned)
            }
            Err(e) => {
                let quoted = matches!(e, TranslateError::NotUnderstood { .. });
                if quoted {
                    score.refused += 1;
                } else {
                    score.wrong += 1;
                }
                let outcome = Outcome::Refused {
                    reason: e.to_string(),
                    quoted,
                };
                (outcome, None)
            }
        };
        if gold_plan.is_some() {
            score.plan_checked += 1;
        }
        if planned.as_ref().is_some_and(PlanVerdict::is_success) {
            score.plan_ok += 1;
        }
        if gold_plan.as_ref().is_some_and(PlanVerdict::is_success) {
            score.gold_plan_ok += 1;
        }
        rows.push(Row {
            id: item.id.clone(),
            category: item.category.clone(),
            commonsense: item.commonsense,
            outcome,
            plan: planned,
            gold_plan,
        });
    }
    Ok(Report {
        translator: translator.name().to_owned(),
        rows,
        categories,
        plans_checked: plan.is_some(),
    })
}

/// Correct or wrong, by the canonical form first and then by automaton equivalence.
fn judge(
    answer: &Formula<Atom>,
    gold: &Formula<Atom>,
    formula: String,
    score: &mut Score,
) -> Outcome {
    let verdict = if canonical(answer) == canonical(gold) {
        limp_automaton::Equivalence::Equal
    } else {
        limp_automaton::equivalent(answer, gold)
    };
    match verdict {
        limp_automaton::Equivalence::Equal => {
            score.correct += 1;
            Outcome::Correct { formula }
        }
        limp_automaton::Equivalence::Differ { word, .. } => {
            score.wrong += 1;
            let atoms = limp_automaton::shared_atoms(answer, gold);
            let witness = limp_automaton::format_word(&word, &atoms);
            Outcome::Wrong { formula, witness }
        }
    }
}

/// A canonical form up to associativity, commutativity and idempotence of `&` and `|`:
/// formulas equal here are equivalent, so the (exponential) automaton check is skipped.
pub fn canonical(f: &Formula<Atom>) -> Formula<Atom> {
    use limp_ltl::BinaryOp;
    fn flatten(op: BinaryOp, f: &Formula<Atom>, out: &mut Vec<Formula<Atom>>) {
        match f {
            Formula::Binary(o, a, b) if *o == op => {
                flatten(op, a, out);
                flatten(op, b, out);
            }
            _ => out.push(canonical(f)),
        }
    }
    match f {
        Formula::Binary(op @ (BinaryOp::And | BinaryOp::Or), ..) => {
            let mut parts = Vec::new();
            flatten(*op, f, &mut parts);
            parts.sort();
            parts.dedup();
            let mut iter = parts.into_iter();
            let first = iter.next().unwrap_or(Formula::Bool(*op == BinaryOp::And));
            iter.fold(first, |acc, p| {
                Formula::Binary(*op, Box::new(acc), Box::new(p))
            })
        }
        Formula::Binary(op, a, b) => {
            Formula::Binary(*op, Box::new(canonical(a)), Box::new(canonical(b)))
        }
        Formula::Unary(op, a) => Formula::Unary(*op, Box::new(canonical(a))),
        _ => f.clone(),
    }
}

impl Report {
    /// Categories in the seed's order (NLMD, NLMC, OKRB, CT, CST), then the others.
    pub fn ordered(&self) -> Vec<(&str, &Score)> {
        let seed = ["NLMD", "NLMC", "OKRB", "CT", "CST"];
        let mut out: Vec<(&str, &Score)> = seed
            .iter()
            .filter_map(|c| {
                self.categories
                    .get_key_value(*c)
                    .map(|(k, v)| (k.as_str(), v))
            })
            .collect();
        for (k, v) in &self.categories {
            if !seed.contains(&k.as_str()) {
                out.push((k, v));
            }
        }
        out
    }

    /// The per-category table as markdown (with the plan columns when plans were
    /// checked).
    pub fn to_markdown(&self) -> String {
        let mut s = String::from(
            "| category | instructions | equivalent | refused (span quoted) | wrong | accuracy |",
        );
        if self.plans_checked {
            s.push_str(" plan success | gold plans |\n");
            s.push_str("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n");
        } else {
            s.push_str("\n| --- | ---: | ---: | ---: | ---: | ---: |\n");
        }
        let mut total = Score::default();
        let mut line = |name: &str, sc: &Score| {
            s.push_str(&format!(
                "| {name} | {} | {} | {} | {} | {:.1}% |",
                sc.total,
                sc.correct,
                sc.refused,
                sc.wrong,
                sc.accuracy()
            ));
            if self.plans_checked {
                s.push_str(&format!(
                    " {}/{} ({:.1}%) | {}/{} |",
                    sc.plan_ok,
                    sc.plan_checked,
                    sc.plan_rate(),
                    sc.gold_plan_ok,
                    sc.plan_checked
                ));
            }
            s.push('\n');
        };
        for (name, sc) in self.ordered() {
            line(name, sc);
            total.add(sc);
        }
        line("all", &total);
        s
    }
}
