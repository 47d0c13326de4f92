//! Batched lanes: several closed loops of the same structure stepped in lockstep, one per SIMD
//! lane (feature `lanes`).
//!
//! A sweep's runs share the time grid, the reference and the controller's structure; they differ
//! in numbers (gains, disturbance amplitudes, initial poses). [`LaneSimulator`] steps `T::LANES`
//! such runs at once: every per-run quantity is a lane of a [`Real`] (`f64` for one lane,
//! simba's [`WideF64x4`] for four), the time-only quantities (the reference at the three RK4
//! times) are computed once per step for all lanes, and branches are per-lane masks. A lane that
//! stops (a fault, the divergence bound, blow-up) is retired with exactly the [`SimFault`](crate::SimFault) the
//! scalar [`Simulator`](crate::Simulator) would report; the others go on.
//!
//! The equations are those of the scalar core, written once over `T: Real` with the same
//! nalgebra operations in the same order. The arithmetic of [`WideF64x4`] is lane-wise IEEE
//! (correctly rounded, no fused operations) and `exp`, `sin`, `cos` are the scalar core's own,
//! applied lane by lane, so every lane is the scalar run **bit for bit**, for every controller,
//! the chattering ones included (tested against [`Simulator`](crate::Simulator) with one `f64`
//! lane and with four lanes). The feature `lanes-wide-math` swaps in the `wide` crate's
//! vectorised `exp` and `sin_cos` (about 1 ulp off libm); on an x86-64 baseline build they are
//! slower than libm (docs/performance.md, "Lanes").
//!
//! Supported controllers ([`LaneControl`]): [`Maghenem`](crate::controllers::Maghenem) (30),
//! [`Kanayama`](crate::controllers::Kanayama), [`SuperTwisting`](crate::controllers::SuperTwisting)
//! and [`DnnIsm`](crate::controllers::DnnIsm) (every reading, switching law and weight mode).
//! The lanes keep what a sweep keeps of a run: its metrics and how it stopped (no series, no
//! diagnostics, no pole monitor).

mod controllers;
pub mod kernel;
mod kinematics;
mod sim;

pub use crate::math::{F64x, Real, MAX_LANES};
pub use controllers::{
    LaneControl, LaneController, LaneDnnIsm, LaneDnnState, LaneFaults, LaneKanayama, LaneMaghenem,
    LaneState, LaneStateless, LaneSuperTwisting,
};
pub use kinematics::{LaneContext, LaneInput, LanePose};
pub use sim::{LaneConfig, LaneOutcome, LaneRecord, LaneRunner, LaneSimulator};
