//! # neurotrack
//!
//! Scenarios (TOML), simulation runs, metrics, comparisons, sweeps and the paper's report on top
//! of [`neurotrack_core`] (the equations) and [`neurotrack_design`] (the LMIs).
//!
//! - A [`Scenario`] is a TOML file or an embedded preset ([`scenario::PRESETS`]); a controller is a
//!   [`ControllerKind`]; [`run`] simulates one and returns a [`RunResult`] whose
//!   [`RunStatus`] says how it ended.
//! - Errors are one [`Error`] enum that keeps its sources; configuration errors name the field
//!   and the rule.
//! - Long work reports to a [`Progress`] (the CLI draws a bar) and stops with
//!   [`Error::Cancelled`] when it asks to.
//!
//! ## Run a preset
//!
//! ```
//! use neurotrack::{ControllerKind, RunStatus, Scenario};
//!
//! let mut scn = Scenario::preset("paper")?;
//! scn.duration = 1.0;
//! let run = neurotrack::run(&scn, ControllerKind::C30, Default::default())?;
//! assert_eq!(run.status, RunStatus::Ok);
//! assert!(run.metrics.final_e.unwrap() < 0.2);
//! # Ok::<(), neurotrack::Error>(())
//! ```
//!
//! ## Design the gains (LMIs (15) and Theorem 2)
//!
//! ```
//! let scn = neurotrack::Scenario::preset("paper")?;
//! let d = neurotrack::design::design(&scn)?;
//! assert!(d.failure.is_none(), "{:?}", d.failure);
//! let k = d.k.expect("Theorem 2 solved");
//! assert!(k.iter().all(|x| x.is_finite()));
//! # Ok::<(), neurotrack::Error>(())
//! ```
//!
//! ## Sweep
//!
//! ```
//! use neurotrack::sweep::{run_sweep, SweepOptions, SweepSpec};
//!
//! let spec = SweepSpec::from_toml_str(
//!     r#"
//! name = "kx"
//! base = "paper"
//! controllers = ["c30"]
//! duration = 1.0
//! [grid]
//! "controllers.c30.kx" = [2.0, 4.0]
//! "#,
//!     std::path::Path::new("."),
//! )?;
//! let outcome = run_sweep(&spec, &SweepOptions::default())?;
//! assert_eq!(outcome.rows.len(), 2);
//! assert_eq!(outcome.summaries[0].ok, 2);
//! # Ok::<(), neurotrack::Error>(())
//! ```
//!
//! ## Control loop (a controller from a scenario, stepped by your own code)
//!
//! ```
//! use neurotrack::{ControllerKind, Scenario};
//! use neurotrack_core::prelude::*;
//! use neurotrack_core::reference::sample;
//!
//! let scn = Scenario::preset("paper")?;
//! let checked = scn.check()?;
//! let (ctl, _warnings) = scn.dnn_ism(ControllerKind::DnnIsm, &checked)?;
//! let mut lp = ControlLoop::new(ctl, LoopConfig::new(scn.dt)).expect("valid period");
//! let path = scn.path()?;
//! let pose = Pose::new(scn.initial_pose.x, scn.initial_pose.y, scn.initial_pose.theta);
//! let r = sample(&path, 0.0, path.theta_d0());
//! let u = lp.update(0.0, pose, r).expect("first update");
//! assert!(u.v.is_finite() && u.omega.is_finite());
//! # Ok::<(), neurotrack::Error>(())
//! ```
#![warn(missing_docs)]
#![allow(clippy::neg_cmp_op_on_partial_ord)]

// The file layout is not the API: the modules below are private and the crate root re-exports
// what a program calling the library needs (rapier's curated `pub use` list). Seven modules stay
// public because each is one cohesive group a caller browses as a whole: the scenario schema
// (`scenario`), the controller registry (`controllers`), the LMI design of a scenario
// (`design`), sweeps (`sweep`), output directories and files (`output`), the resource
// limits (`limits`) and controllers from shared libraries (`plugin`). Each of them has private submodules or a curated list of its own.
mod compare;
pub mod controllers;
pub mod design;
mod error;
pub mod falsify;
mod figures;
pub mod golden;
pub mod limits;
pub mod output;
mod paper;
pub mod plugin;
mod progress;
mod report;
mod requirements;
mod robot_check;
mod runner;
pub mod scenario;
mod scenario_loop;
mod spline;
mod status;
pub mod sweep;

pub use compare::{compare, compare_all, compare_with, default_controllers, CompareEntry};
pub use controllers::{ControllerId, ControllerKind, UserController};
pub use error::{BoxError, Error, Result, Warning};
pub use paper::{
    reproduce, EnsembleRow, LabelledRun, PaperOptions, PaperOutcome, Spread, ENSEMBLE_SEEDS,
    PAPER_RUNS,
};
pub use progress::{NoProgress, Progress};
pub use report::{design_html, metrics_markdown};
pub use requirements::{MarginJson, RequirementSummary, RequirementsJson};
pub use robot_check::{
    fit_time_scale, robot_check, verdicts_markdown, RobotCheck, RobotCheckOptions, TimeScale,
    Timing, Verdict, HEADROOM, PERIODS_S,
};
pub use runner::{
    check_steps, run, run_checked, run_into, run_user, simulate, BarrierReport,
    IdentificationReport, MetricsJson, Row, RunOptions, RunResult, SeriesSink, SigmoidReport,
    MAX_SERIES_ROWS, MAX_STEPS_PER_RUN,
};
pub use scenario::Scenario;
pub use scenario_loop::{
    check_loop_config, loop_config, reference_sample, scenario_loop, ScenarioLoop,
    MAX_SUBSTEPS_PER_UPDATE,
};
pub use spline::{RefPath, WaypointSpline};
pub use status::RunStatus;
