//! Batched lanes: several closed loops of the same structure stepped in lockstep, one per SIMD
//! lane (feature `lanes`).
//!
//! A sweep's runs share the time grid, the reference and the controller's structure; they differ
//! in numbers (gains, disturbance amplitudes, initial poses). [`LaneSimulator`] steps `T::LANES`
//! such runs at once: every per-run quantity is a lane of a [`LaneReal`] (`f64` for one lane,
//! simba's [`WideF64x4`] for four), the time-only quantities (the reference at the three RK4
//! times) are computed once per step for all lanes, and branches are per-lane masks. A lane that
//! stops (a fault, the divergence bound, blow-up) is retired with exactly the [`SimFault`] the
//! scalar [`Simulator`](crate::Simulator) would report; the others go on.
//!
//! The equations are those of the scalar core, written once over `T: LaneReal` with the same
//! nalgebra operations in the same order: with `T = f64` a lane is the scalar run bit for bit
//! (tested against [`Simulator`](crate::Simulator) for every supported controller). With
//! [`WideF64x4`] only `exp`, `sin` and `cos` differ: they are the `wide` crate's vectorised
//! polynomials (about 1 ulp) instead of the platform's libm.
//!
//! Supported controllers ([`LaneControl`]): [`Maghenem`](crate::controllers::Maghenem) (30),
//! [`Kanayama`](crate::controllers::Kanayama), [`SuperTwisting`](crate::controllers::SuperTwisting)
//! and [`DnnIsm`](crate::controllers::DnnIsm) (every reading, switching law and weight mode).
//! The lanes keep what a sweep keeps of a run: its metrics and how it stopped (no series, no
//! diagnostics, no pole monitor).

mod controllers;
mod kinematics;
mod real;
mod sim;

pub use controllers::{
    LaneControl, LaneController, LaneDnnIsm, LaneDnnState, LaneFaults, LaneKanayama, LaneMaghenem,
    LaneState, LaneStateless, LaneSuperTwisting,
};
pub use kinematics::{LaneContext, LaneInput, LanePose};
pub use real::{LaneReal, MAX_LANES};
pub use sim::{LaneConfig, LaneOutcome, LaneRecord, LaneRunner, LaneSimulator};
pub use simba::simd::WideF64x4;
