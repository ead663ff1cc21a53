//! # limp-planner: the progressive motion planner and the plan verifier
//!
//! Turns a CRD-LTL formula and a scene into a plan that provably satisfies it:
//!
//! 1. [`world`]: the formula's atoms grounded in the referent semantic map (which
//!    instances each `near`/`pick`/`release` is about; objects move when carried).
//! 2. [`progressive`]: seed Alg. 1 — walk the task automaton subgoal by subgoal; each
//!    navigation subgoal gets a Task Progression Semantic Map (`limp_tpsm`, seed Alg. 2)
//!    and an FMT* path (`limp_fmt_star`); skills check their preconditions; failures
//!    backtrack over goal regions and automaton successors.
//!    [`navigation`] holds what FMT* sees of one navigation subgoal: the TPSM as a
//!    validity checker, its goal cells as a goal region.
//! 3. [`trace`]: the one definition of a plan's trace and its run through the automaton.
//! 4. [`verify`]: re-reads any plan densely (collisions, preconditions, the automaton).
//! 5. [`plan`]: the plan JSON of `docs/plan-json.md`.
//!
//! ```
//! use limp_crd::{Frame, Grounder, Instance, SemanticMap};
//! use limp_planner::{Environment, PlanOutcome, PlannerConfig, plan};
//! use limp_tpsm::{NavGrid, nalgebra::{Point2, Point3}};
//!
//! // An empty 6 m x 4 m room with a sofa and a lamp.
//! let grid = NavGrid::from_occupancy(Point2::origin(), 0.05, [120, 80], &vec![false; 9600]).unwrap();
//! let map = SemanticMap::new(vec![
//!     Instance::new("sofa_1", "red sofa", Point3::new(5.0, 3.0, 0.4)),
//!     Instance::new("lamp_1", "lamp", Point3::new(3.0, 1.0, 1.0)),
//! ]);
//! let env = Environment { grid: &grid, start: Point2::new(0.5, 0.5), z: 0.0, radius: 0.3 };
//! let formula = limp_ltl::parse("F near[red_sofa] & G !near[lamp]").unwrap();
//! let grounder = Grounder::new(&map, Frame::Map);
//! let PlanOutcome::Planned(p) = plan(&formula, None, "room", &env, &grounder, &PlannerConfig::default()).unwrap()
//! else { panic!("no plan") };
//! assert!(p.verified);
//! assert_eq!(p.steps[0].target_id.as_deref(), Some("sofa_1"));
//! ```
#![warn(missing_docs)]

pub mod error;
mod navigation;
pub mod plan;
pub mod progressive;
pub mod trace;
pub mod verify;
pub mod world;

pub use error::{Error, Result};
pub use plan::{
    Ambiguity, AutomatonReport, Plan, ReferentReport, ResolvedInstance, Step, StepSkill,
};
pub use progressive::{
    Environment, Infeasibility, MAX_SAMPLES, PlanOutcome, PlannerConfig, Resume, StepMap, plan,
    plan_from, plan_with_maps,
};
pub use verify::{Violation, verify, verify_from, verify_plan};
pub use world::{Carry, GroundedAtom, World};
