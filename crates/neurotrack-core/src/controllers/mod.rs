//! Tracking controllers behind one [`Controller`] trait.
//!
//! A controller is *sampled* once per control period (its output is then held: zero-order hold)
//! and may carry a continuous internal state (DNN weights, identifier, ISM integral, super-twisting
//! integrator) whose vector field [`Controller::rate`] is integrated together with the plant.

//! Stateless laws (a function of the [`Context`] alone: [`Maghenem`], [`Kanayama`], [`Fosm`],
//! [`ApproxLin`]) implement [`StatelessLaw`] and get their [`Controller`] impl from it.

mod approx_lin;
mod c30;
mod dnn_ism;
mod fosm;
mod kanayama;
mod lane;
mod rpp;
mod super_twisting;

pub use approx_lin::{ApproxLin, ApproxLinGains, LaneApproxLin};
pub use c30::{LaneMaghenem, Maghenem};
pub use dnn_ism::{
    nominal_control, nominal_control_working, phi1, phi1_given, phi2, phi2_given, robust_control,
    robust_control_lanes, sliding_integrand, sliding_variable, switch_direction, DnnIsm,
    DnnIsmBuilder, DnnIsmOptions, DnnIsmState, LaneDnnIsm, NominalSign, Reading, SwitchLaw,
};
pub use fosm::{sat, sat_lanes, Fosm, LaneFosm};
pub use kanayama::{Kanayama, LaneKanayama};
pub use lane::{
    LaneContext, LaneControl, LaneController, LaneFaults, LaneState, LaneStateless, Scalar,
};
pub use rpp::{Rpp, RppParams, RppStep};
pub use super_twisting::{LaneSuperTwisting, SuperTwisting};

use crate::identifier::BarrierCrossed;
use crate::plant::{Input, Pose};
use crate::reference::RefSample;
use nalgebra::Vector3;

/// What a controller sees at one instant.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Context {
    /// Time, s.
    pub t: f64,
    /// The (measured) pose.
    pub pose: Pose,
    /// The reference sample.
    pub r: RefSample,
    /// The tracking error (4) computed from the measured pose.
    pub e: Vector3<f64>,
}

impl Context {
    /// Build a context, computing `e` by eq. (4).
    #[inline]
    pub fn new(t: f64, pose: Pose, r: RefSample) -> Self {
        Self {
            t,
            pose,
            r,
            e: crate::error::tracking_error(&pose, &r),
        }
    }
}

/// Why a controller cannot go on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Fault {
    /// The identifier's barrier was reached (eq. (14): `Gamma <= 0`).
    BarrierViolated(BarrierCrossed),
    /// A non-finite number appeared in the controller.
    NonFinite,
}

impl core::fmt::Display for Fault {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Fault::BarrierViolated(b) => write!(
                f,
                "barrier reached: Delta^T P Delta = {:.6} >= Delta^+ = {}",
                b.value, b.bound
            ),
            Fault::NonFinite => write!(f, "non-finite value in the controller"),
        }
    }
}

impl core::error::Error for Fault {}

/// Per-sample diagnostics a controller may report (all `NaN` when not applicable).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Diagnostics {
    /// Identifier estimate `e_hat`.
    pub e_hat: Vector3<f64>,
    /// `Delta^T P Delta`.
    pub barrier: f64,
    /// Sliding variable norm `|s|`.
    pub s_norm: f64,
    /// `||W1||_F`.
    pub w1_norm: f64,
    /// `||W2||_F`.
    pub w2_norm: f64,
    /// Smallest `|denominator|` of the sigmoids at this sample.
    pub min_abs_den: f64,
}

impl Default for Diagnostics {
    fn default() -> Self {
        Self {
            e_hat: Vector3::repeat(f64::NAN),
            barrier: f64::NAN,
            s_norm: f64::NAN,
            w1_norm: f64::NAN,
            w2_norm: f64::NAN,
            min_abs_den: f64::NAN,
        }
    }
}

/// A trajectory-tracking controller for the unicycle.
pub trait Controller {
    /// Continuous internal state, integrated by the simulator (use `()` for none).
    type State: crate::ode::OdeState;
    /// What the controller holds between samples besides the input (use `()` for nothing).
    type Hold: Copy;

    /// The initial internal state, given the context at `t = 0`.
    fn init(&mut self, ctx: &Context) -> Result<Self::State, Fault>;

    /// Sample the controller at `ctx.t`: the input to hold over the coming period.
    fn sample(&mut self, ctx: &Context, x: &Self::State) -> Result<(Input, Self::Hold), Fault>;

    /// The internal state's rate at `ctx` while `input` (and `hold`) are held.
    fn rate(
        &self,
        ctx: &Context,
        x: &Self::State,
        hold: &Self::Hold,
        input: &Input,
    ) -> Result<Self::State, Fault>;

    /// Diagnostics of the last sample.
    fn diagnostics(&self) -> Diagnostics {
        Diagnostics::default()
    }
}

/// A controller without internal state: the input is a function of the [`Context`] alone.
///
/// Every `StatelessLaw` is a [`Controller`] with `State = Hold = ()`: `init` and `rate` do
/// nothing and `sample` evaluates [`StatelessLaw::law`].
pub trait StatelessLaw {
    /// The control law at one instant.
    fn law(&self, ctx: &Context) -> Input;
}

impl<L: StatelessLaw> Controller for L {
    type State = ();
    type Hold = ();

    #[inline]
    fn init(&mut self, _ctx: &Context) -> Result<(), Fault> {
        Ok(())
    }

    #[inline]
    fn sample(&mut self, ctx: &Context, _x: &()) -> Result<(Input, ()), Fault> {
        Ok((self.law(ctx), ()))
    }

    #[inline]
    fn rate(&self, _: &Context, _: &(), _: &(), _: &Input) -> Result<(), Fault> {
        Ok(())
    }
}
