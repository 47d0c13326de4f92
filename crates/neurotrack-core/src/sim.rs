//! Fixed-step simulation of the closed loop: plant (1), reference (3), controller, with classical
//! RK4 and a zero-order hold on the controller output.
//!
//! At `t_k = k dt` the controller is sampled on the measured pose; its input is held over
//! `[t_k, t_{k+1})`, and the plant, `theta_d` (integrated from `omega_d`, eq. (3)) and the
//! controller's internal states are advanced together by one RK4 step. Nothing here allocates.

use crate::controllers::{Controller, Diagnostics, Fault, Scalar};
use crate::disturbance::Disturbance;
use crate::lanes::{LaneConfig, LaneSimulator};
use crate::math::MAX_LANES;
use crate::noise::normal;
use crate::plant::{Input, Pose};
use crate::reference::{Path, RefSample};
use nalgebra::{Vector2, Vector3};

pub use crate::ode::BLOW_UP;

/// Gaussian measurement noise on `(x, y, theta)`, drawn once per control period.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeasurementNoise {
    /// Standard deviations of `(x, y, theta)` (m, m, rad).
    pub std: Vector3<f64>,
    /// Seed of the noise sequence.
    pub seed: u64,
}

impl MeasurementNoise {
    /// The noise `(n_x, n_y, n_theta)` of control period `k` (a pure function of `seed` and `k`).
    #[inline]
    pub fn at(&self, k: u64) -> Vector3<f64> {
        Vector3::new(
            self.std[0] * normal(self.seed, k, 0),
            self.std[1] * normal(self.seed, k, 1),
            self.std[2] * normal(self.seed, k, 2),
        )
    }
}

/// Whether a reference sample's time-only part `(x_d, y_d, v_d, omega_d)` is finite (`theta_d`
/// is the simulator's state, checked with it).
#[inline]
pub(crate) fn reference_finite(r: &RefSample) -> bool {
    r.x_d.is_finite() && r.y_d.is_finite() && r.v_d.is_finite() && r.omega_d.is_finite()
}

/// Everything the simulator needs besides the reference and the controller.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimConfig {
    /// Step (and control period) `dt`, s.
    pub dt: f64,
    /// Initial pose of the robot.
    pub pose0: Pose,
    /// Disturbance `d1` on `omega` (eq. (1)).
    pub d1: Disturbance,
    /// Disturbance `d2` on `v` (eq. (1)).
    pub d2: Disturbance,
    /// Optional input saturation `(v_max, omega_max)`.
    pub saturation: Option<(f64, f64)>,
    /// Optional measurement noise.
    pub noise: Option<MeasurementNoise>,
    /// The robot between the controller and the plant (control period, delay, limits); `None`:
    /// the controller sampled at every step, its command applied at once, unbounded.
    pub robot: Option<crate::robot::Robot>,
}

impl SimConfig {
    /// The paper's scenario (Sec. IV): `dt = 1 ms`, the initial pose (1.01, 0, 1.5), the
    /// disturbances `d1 = 0.5 sin 3t + 0.3`, `d2 = 0.5 cos t + 0.3`, no saturation, no noise.
    pub fn paper() -> Self {
        let [x, y, theta] = crate::paper::POSE0;
        Self {
            dt: crate::paper::DT,
            pose0: Pose::new(x, y, theta),
            d1: Disturbance::paper_d1(),
            d2: Disturbance::paper_d2(),
            saturation: None,
            noise: None,
            robot: None,
        }
    }
}

/// What a simulation step reports about the instant `t_k` and the input held after it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepRecord {
    /// `t_k`.
    pub t: f64,
    /// The true pose.
    pub pose: Pose,
    /// The reference sample.
    pub r: RefSample,
    /// The true tracking error (4).
    pub e: Vector3<f64>,
    /// The input held over `[t_k, t_k + dt)` (with a robot: the command on the wheels).
    pub input: Input,
    /// The controller's last command: `input` without a robot; with one, before the delay and
    /// the limits.
    pub commanded: Input,
    /// A limit changed `input` (the scenario's saturation or the robot's limits).
    pub saturated: bool,
    /// `(d1(t_k), d2(t_k))`.
    pub d: Vector2<f64>,
    /// Controller diagnostics at `t_k`.
    pub diag: Diagnostics,
}

/// A quantity of the closed loop that can become non-finite (named when a run stops on it).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quantity {
    /// The plant's state: the pose `(x, y, theta)` or `theta_d`.
    State,
    /// The reference sample `(x_d, y_d, v_d, omega_d)`.
    Reference,
    /// The disturbances `(d1, d2)`.
    Disturbance,
    /// The measured pose (true pose plus measurement noise).
    Measurement,
    /// The tracking error `e` (4).
    TrackingError,
    /// The input `(v, omega)` (including a controller's own non-finite-input fault).
    Input,
    /// The controller's internal state: the DNN identifier (`e_hat`, `W1`, `W2`), the ISM
    /// integral, a super-twisting integrator.
    ControllerState,
    /// The identifier's barrier value `Delta^T P Delta`.
    Barrier,
}

impl Quantity {
    /// A short name for messages (e.g. `tracking error e`).
    pub fn as_str(self) -> &'static str {
        match self {
            Quantity::State => "plant state (x, y, theta, theta_d)",
            Quantity::Reference => "reference (x_d, y_d, v_d, omega_d)",
            Quantity::Disturbance => "disturbance (d1, d2)",
            Quantity::Measurement => "measured pose",
            Quantity::TrackingError => "tracking error e",
            Quantity::Input => "input (v, omega)",
            Quantity::ControllerState => "controller state (identifier, integrators)",
            Quantity::Barrier => "barrier value Delta^T P Delta",
        }
    }
}

impl core::fmt::Display for Quantity {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Why a simulation stopped early.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StopReason {
    /// The controller reported a fault with finite values (e.g. the barrier crossed: a finite
    /// `Delta^T P Delta >= Delta^+`). A barrier fault with a non-finite value is reported as
    /// [`StopReason::NonFinite`] with [`Quantity::Barrier`], never as a violation.
    Controller(Fault),
    /// The first quantity that became non-finite.
    NonFinite(Quantity),
    /// `|e|` exceeded the divergence bound set with [`Simulator::with_divergence_bound`].
    ErrorBound {
        /// `|e|` at the stop, m.
        e_norm: f64,
        /// The bound, m.
        bound: f64,
    },
    /// A state exceeded [`BLOW_UP`] in magnitude.
    BlowUp(Quantity),
}

/// A simulation stopped at `t` (the last finite state is kept in the simulator).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimFault {
    /// Time of the stop, s: the sample time `t_k` at which a sampled quantity failed, or the
    /// start `t_k` of the step whose integration failed.
    pub t: f64,
    /// Why it stopped.
    pub reason: StopReason,
}

impl SimFault {
    /// The status word used in outputs: `barrier_violated` (a finite barrier crossing) or
    /// `diverged` (anything else: non-finite quantities, the divergence bound, blow-up).
    pub fn status(&self) -> &'static str {
        match self.reason {
            StopReason::Controller(Fault::BarrierViolated(_)) => "barrier_violated",
            StopReason::Controller(Fault::NonFinite)
            | StopReason::NonFinite(_)
            | StopReason::ErrorBound { .. }
            | StopReason::BlowUp(_) => "diverged",
        }
    }

    /// The quantity that became non-finite or too large, if that is why the run stopped.
    pub fn quantity(&self) -> Option<Quantity> {
        match self.reason {
            StopReason::NonFinite(q) | StopReason::BlowUp(q) => Some(q),
            StopReason::ErrorBound { .. } => Some(Quantity::TrackingError),
            StopReason::Controller(_) => None,
        }
    }

    /// A controller's fault at `t`, classified: a barrier fault with a non-finite value is a
    /// non-finite barrier, a controller's non-finite fault is a non-finite `during` quantity.
    pub(crate) fn from_controller(t: f64, fault: Fault, during: Quantity) -> Self {
        let reason = match fault {
            Fault::BarrierViolated(b) if !b.value.is_finite() => {
                StopReason::NonFinite(Quantity::Barrier)
            }
            Fault::NonFinite => StopReason::NonFinite(during),
            f => StopReason::Controller(f),
        };
        SimFault { t, reason }
    }
}

impl core::fmt::Display for SimFault {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let t = self.t;
        match &self.reason {
            StopReason::Controller(c) => write!(f, "stopped at t = {t:.4} s: {c}"),
            StopReason::NonFinite(q) => {
                write!(f, "diverged at t = {t:.4} s: the {q} became non-finite")
            }
            StopReason::ErrorBound { e_norm, bound } => write!(
                f,
                "diverged at t = {t:.4} s: |e| = {e_norm:.4e} m exceeded the divergence bound {bound:.4e} m"
            ),
            StopReason::BlowUp(q) => write!(
                f,
                "diverged at t = {t:.4} s: the {q} exceeded {BLOW_UP:e} in magnitude"
            ),
        }
    }
}

/// The factor of the divergence rule: a run diverges at the first step where
/// `|e| > DIVERGENCE_FACTOR * (diagonal of the reference's bounding box + |e(0)|)`.
pub const DIVERGENCE_FACTOR: f64 = 5.0;

/// The divergence bound of a run: `5 (bbox_diagonal + |e(0)|)` ([`DIVERGENCE_FACTOR`]), with
/// `bbox_diagonal` the diagonal of the reference's bounding box over the horizon (see
/// [`reference_bbox_diagonal`]) and `e0_norm = |e(0)|`.
pub fn divergence_bound(bbox_diagonal: f64, e0_norm: f64) -> f64 {
    DIVERGENCE_FACTOR * (bbox_diagonal + e0_norm)
}

/// The diagonal of the bounding box of the reference's positions `(x_d, y_d)` sampled at
/// `t = 0, step, 2 step, ..., horizon` (`ceil(horizon / step) + 1` evaluations; the caller bounds
/// the cost). `NaN` if a position is not finite.
pub fn reference_bbox_diagonal<P: Path + ?Sized>(path: &P, horizon: f64, step: f64) -> f64 {
    let n = libm::ceil(horizon / step) as u64;
    let (mut lo, mut hi) = (
        Vector2::repeat(f64::INFINITY),
        Vector2::repeat(f64::NEG_INFINITY),
    );
    for k in 0..=n {
        let p = path.eval((k as f64 * step).min(horizon)).p;
        if !p.iter().all(|x| x.is_finite()) {
            return f64::NAN;
        }
        lo = lo.inf(&p);
        hi = hi.sup(&p);
    }
    (hi - lo).norm()
}

/// The closed-loop simulator of one run: the one closed loop ([`LaneSimulator`]) with one `f64`
/// lane, running any [`Controller`] (through [`Scalar`]), with the per-sample record and the
/// first failure as an `Err`.
pub struct Simulator<P: Path, C: Controller> {
    sim: LaneSimulator<f64, P, Scalar<C>>,
    cfg: SimConfig,
    /// The held input's sample succeeded (`advance` may run).
    sampled: bool,
}

impl<P: Path, C: Controller> Simulator<P, C> {
    /// Set up the loop at `t = 0` (`theta_d(0)` is the reference's tangent angle) and initialise
    /// the controller (which may refuse, e.g. a barrier already crossed at `t = 0`).
    pub fn new(path: P, controller: C, cfg: SimConfig) -> Result<Self, SimFault> {
        let sim = LaneSimulator::new(path, Scalar(controller), LaneConfig::one(&cfg));
        match sim.stop(0) {
            Some((_, fault)) => Err(fault),
            None => Ok(Self {
                sim,
                cfg,
                sampled: false,
            }),
        }
    }

    /// Stop the run as diverged ([`StopReason::ErrorBound`]) at the first sample where the true
    /// tracking error `|e|` exceeds `bound` (see [`divergence_bound`]). Without a bound (the
    /// default) only non-finite values and [`BLOW_UP`] stop a run. A run that never exceeds the
    /// bound is bit-identical to one without it.
    pub fn with_divergence_bound(mut self, bound: f64) -> Self {
        self.set_divergence_bound(bound);
        self
    }

    /// See [`Self::with_divergence_bound`].
    pub fn set_divergence_bound(&mut self, bound: f64) {
        self.sim.set_divergence_bounds([bound; MAX_LANES]);
    }

    /// The divergence bound on `|e|` (infinite if none).
    pub fn divergence_bound(&self) -> f64 {
        self.sim.divergence_bounds()[0]
    }

    /// Current time `t_k = k dt`.
    #[inline]
    pub fn time(&self) -> f64 {
        self.sim.time()
    }

    /// Step index `k`.
    pub fn step_index(&self) -> u64 {
        self.sim.step_index()
    }

    /// The simulation's configuration.
    pub fn config(&self) -> &SimConfig {
        &self.cfg
    }

    /// The reference.
    pub fn path(&self) -> &P {
        self.sim.path()
    }

    /// The controller.
    pub fn controller(&self) -> &C {
        &self.sim.controller().0
    }

    /// The controller, to change (e.g. a gain) between steps.
    pub fn controller_mut(&mut self) -> &mut C {
        &mut self.sim.controller_mut().0
    }

    /// Current true pose.
    pub fn pose(&self) -> Pose {
        let p = self.sim.plant();
        Pose::new(p[0], p[1], p[2])
    }

    /// Current `theta_d`.
    pub fn theta_d(&self) -> f64 {
        self.sim.plant()[3]
    }

    /// The controller's internal state (`None` only once the run has stopped in a way that
    /// left none: never while [`Self::sample`] and [`Self::advance`] succeed).
    pub fn state(&self) -> Option<&C::State> {
        self.sim.controller_state().0.as_ref()
    }

    /// The controller's internal state.
    ///
    /// # Panics
    /// If the controller has no state any more (after a failed step; see [`Self::state`]).
    pub fn controller_state(&self) -> &C::State {
        self.state()
            .expect("the controller state exists until the run fails")
    }

    /// Sample the controller at `t_k` and hold its input; returns the record of `t_k`.
    ///
    /// Fails (the run stops at `t_k`) on the first non-finite quantity (reference, disturbance,
    /// measured pose, tracking error, barrier value, input), when `|e|` exceeds the divergence
    /// bound, or on a controller fault.
    #[inline]
    pub fn sample(&mut self) -> Result<StepRecord, SimFault> {
        self.sampled = false;
        let rec = self.sim.sample();
        if let Some((_, fault)) = self.sim.stop(0) {
            return Err(fault);
        }
        self.sampled = true;
        let p = rec.pose;
        Ok(StepRecord {
            t: rec.t,
            pose: Pose::new(p.x, p.y, p.theta),
            r: RefSample {
                theta_d: rec.theta_d,
                ..rec.r
            },
            e: rec.e,
            input: rec.input.into(),
            commanded: rec.commanded.into(),
            saturated: rec.saturated & 1 != 0,
            d: rec.d,
            diag: self.controller().diagnostics(),
        })
    }

    /// Advance plant, `theta_d` and controller state over `[t_k, t_k + dt]` with the held input
    /// (one RK4 step). On failure the state is left at `t_k`.
    ///
    /// # Panics
    /// If called before a successful [`Self::sample`].
    #[inline]
    pub fn advance(&mut self) -> Result<(), SimFault> {
        assert!(self.sampled, "a successful sample() must precede advance()");
        self.sampled = false;
        self.sim.advance();
        match self.sim.stop(0) {
            Some((_, fault)) => Err(fault),
            None => Ok(()),
        }
    }
}
