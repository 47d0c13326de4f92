//! # neurotrack-core
//!
//! The allocation-free, `no_std`-capable core of neurotrack: the perturbed unicycle (eq. (1)),
//! reference trajectories (eq. (3)), the tracking error and its dynamics (eqs. (4)-(8)), the DNN
//! identifier with barrier learning laws (eqs. (10)-(14)), the integral sliding-mode controller
//! (eqs. (17)-(21)), comparison controllers, an RK4 simulator and online metrics.
//!
//! Equation numbers refer to "Constrained Neuro-Identifier for Controlling the Unicycle Mobile
//! Robot"; `docs/paper-notes.md` in the repository maps each equation to its code.
//!
//! ```
//! use neurotrack_core::prelude::*;
//!
//! let cfg = SimConfig::paper(); // dt = 1 ms, pose (1.01, 0, 1.5), the paper's d1, d2
//! assert_eq!(cfg.pose0, Pose::new(1.01, 0.0, 1.5));
//! let mut sim = Simulator::new(Lissajous::paper(), Maghenem::paper(), cfg).unwrap();
//! for _ in 0..1000 {
//!     sim.sample().unwrap();
//!     sim.advance().unwrap();
//! }
//! assert!((sim.time() - 1.0).abs() < 1e-12);
//! ```
#![cfg_attr(not(feature = "std"), no_std)]
#![warn(missing_docs)]
// `!(x < bound)` is used on purpose: it is true for NaN, which must fail the check too.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

// The file layout is not the API: the modules are private and the crate root re-exports the
// types and functions (rapier's curated `pub use` list). Four modules stay public because each
// is one cohesive group read as a whole: the controllers behind one trait (`controllers`), the
// error coordinates and their dynamics, eqs. (4)-(8) (`error`), the paper's constants
// (`paper`) and the reference trajectories with their sampling, eq. (3) (`reference`).
mod control_loop;
pub mod controllers;
mod disturbance;
pub mod error;
mod identifier;
pub mod lanes;
pub mod math;
mod metrics;
mod noise;
mod ode;
pub mod paper;
mod param;
mod plant;
pub mod reference;
mod requirements;
mod robot;
mod sigmoid;
mod sim;

pub use control_loop::{unwrap_near, ControlLoop, LoopConfig, LoopError, MeasurementHold};
pub use disturbance::{
    sine_sum, AssumptionViolation, Disturbance, PiecewiseNoise, Sine, SlipBursts, MAX_SINES,
};
pub use identifier::{
    b_pinv_apply, barrier_value_lanes, identifier_rate_lanes, unmatched_projector, Activations,
    BarrierCrossed, DnnParams, DnnState, IdentifierGains, WeightMode,
};
pub use math::{sinc, wrap_angle};
pub use metrics::{Metrics, MetricsAccumulator, N_METRICS};
pub use ode::{rk4_step, rk4_step_lanes, rk4_step_staged, LaneState, OdeState, ScalarState, Stage};
pub use param::{positive, InvalidParam};
pub use plant::{unicycle_rate, unicycle_rate_lanes, Input, LaneInput, LanePose, Pose};
pub use requirements::{
    BoundAfter, Margin, Requirement, Requirements, RequirementsAccumulator, RequirementsOutcome,
    N_REQUIREMENTS,
};
pub use robot::{
    limit_command, quantise, quantise_pose, Robot, StatesInput, Wheels, MAX_IN_FLIGHT,
};
pub use sigmoid::{
    sigmoid_den, CMapping, DenominatorMonitor, LaneSigmoids, Sigmoid1, Sigmoid2, SigmoidEntry,
    Singularity,
};
pub use sim::{
    divergence_bound, reference_bbox_diagonal, MeasurementNoise, Quantity, SimConfig, SimFault,
    Simulator, StepRecord, StopReason, BLOW_UP, DIVERGENCE_FACTOR,
};

/// The most used items.
pub mod prelude {
    pub use crate::control_loop::{ControlLoop, LoopConfig, LoopError, MeasurementHold};
    pub use crate::controllers::{
        ApproxLin, ApproxLinGains, Context, Controller, Diagnostics, DnnIsm, DnnIsmBuilder,
        DnnIsmOptions, Fault, Fosm, Kanayama, Maghenem, NominalSign, Reading, StatelessLaw,
        SuperTwisting, SwitchLaw,
    };
    pub use crate::disturbance::Disturbance;
    pub use crate::identifier::{DnnParams, WeightMode};
    pub use crate::metrics::{Metrics, MetricsAccumulator};
    pub use crate::plant::{Input, Pose};
    pub use crate::reference::{Circle, Curve, Line, Lissajous, Path, RefSample, SinePath};
    pub use crate::sigmoid::{CMapping, Sigmoid1, Sigmoid2};
    pub use crate::sim::{SimConfig, SimFault, Simulator, StepRecord};
}
