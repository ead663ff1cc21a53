//! # limp-pipeline: the pipeline façade
//!
//! The one place where limp's pipeline is composed. The `limp` CLI and the Python
//! bindings are thin shells over it: they parse arguments and render results, and every
//! decision in between — how a scene file is read, which frame the comparators use, how
//! many FMT* samples a subgoal may grow to, how the grounder, the planning environment
//! and the verifier are built — is made here, once.
//!
//! ```text
//! load_scene(path) ──▶ Scene ─────────────────────────┐
//! translate(instruction, Translator, Dialog) ──▶ formula ─┼─▶ plan ──▶ PlanRun (plan + TPSMs)
//!                                 Options (θ, samples, frame, thresholds) ─┘        │
//!                               verify(plan, scene, Options) ◀──────────────────────┤
//!                    execute(plan, scene, Executor, Options) ◀───────────────────────┘
//! ```
//!
//! `execute` carries a plan out on any [`Executor`] (the simulator, a Python executor,
//! the Spot driver) under the runtime monitor, which replans with the same options.
//!
//! [`Options`] carries every setting a shell can change; its defaults are the CLI's
//! defaults. Equal inputs give equal plans, whichever shell asked.
//!
//! ```
//! use limp_pipeline::{Options, PlanOutcome, Translator};
//! use limp_scene_io::SceneSpec;
//!
//! let spec = SceneSpec::from_json(r#"{"name": "room", "frame": "map",
//!   "bounds": {"min": [0, 0, 0], "max": [6, 4, 2]}, "resolution": 0.05,
//!   "robot": {"start": [0.5, 0.5, 0], "yaw": 0, "radius": 0.3, "height": 0.9},
//!   "objects": [{"id": "sofa_1", "label": "red sofa", "center": [5, 3, 0.4], "size": [1.5, 0.8, 0.8]}]}"#).unwrap();
//! let scene = limp_scene_io::Scene::from_spec(&spec, None).unwrap();
//! let options = Options::default();
//! let formula = limp_pipeline::translate("go to the red sofa", &Translator::Offline, None)
//!     .unwrap()
//!     .formula;
//! let run = limp_pipeline::plan(&scene, &formula, Some("go to the red sofa"), &options).unwrap();
//! let PlanOutcome::Planned(plan) = run.outcome else { panic!("no plan") };
//! assert!(plan.verified);
//! assert_eq!(limp_pipeline::verify(&plan, &scene, &options).unwrap(), Ok(()));
//! ```
#![warn(missing_docs)]

mod error;
pub mod eval;
mod execute;
mod ground;
mod layers;
mod options;
mod plan;
mod scene;
mod translate;

pub use error::{Error, Result};
pub use execute::{execute, execute_options};
pub use ground::{Grounding, ground};
pub use layers::{plan_layers, step_label};
pub use limp_crd::LabelSimilarity;
pub use limp_execute::{Execution, Executor, Outcome};
pub use limp_planner::{Infeasibility, Plan, PlanOutcome, StepMap, Violation};
pub use limp_translate::llm::baselines::Baseline;
pub use limp_translate::llm::retrieval::Embedder;
pub use options::{
    DEFAULT_SIMILARITY_THRESHOLD, FrameChoice, MAX_FMT_SAMPLES, Options, SAMPLE_GROWTH,
    SimilarityHook,
};
pub use plan::{PlanRun, plan, verify};
pub use scene::load_scene;
pub use translate::{
    Dialog, SharedEmbedder, Translated, TranslationRecord, Translator, llm_config_from_env,
    translate,
};
