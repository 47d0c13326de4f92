//! A control loop for a robot program that calls the controller at its own rate.
//!
//! The details are in [`ControlLoop`]'s documentation.

use crate::controllers::{Context, Controller, Fault};
use crate::ode::{rk4_step_staged, OdeState, Stage};
use crate::plant::{Input, Pose};
use crate::reference::RefSample;
use crate::sim::BLOW_UP;

/// What the controller's states see of the measurement between two updates.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum MeasurementHold {
    /// The previous measurement and reference sample, held over the interval (zero-order hold):
    /// first-order accurate in the period. Too coarse for the paper's configuration, whose
    /// barrier starts at 95 % of its bound (14.31 of 15) with a learning gain `P / Gamma ~ 4000`:
    /// there the barrier is crossed after 2 ms at 1 kHz.
    Previous,
    /// Linear interpolation between the previous and the current measurement and reference
    /// (second-order accurate; the default). On the paper's scenario at 1 kHz it reproduces the
    /// simulator's commands to about 1e-6.
    #[default]
    Linear,
}

/// Configuration of a [`ControlLoop`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LoopConfig {
    /// Longest accepted interval between two updates, s; longer is [`LoopError::StepTooLarge`].
    pub max_dt: f64,
    /// Longest RK4 step of the controller state, s (longer intervals are sub-stepped).
    pub max_substep: f64,
    /// Optional command saturation `(v_max, omega_max)`.
    pub saturation: Option<(f64, f64)>,
    /// See [`MeasurementHold`].
    pub hold: MeasurementHold,
}

impl LoopConfig {
    /// For a loop meant to run every `dt` seconds: RK4 sub-steps of at most `dt`, intervals up
    /// to `5 dt` accepted (four missed samples in a row), no saturation, measurements interpolated
    /// linearly ([`MeasurementHold::Linear`]).
    pub fn new(dt: f64) -> Self {
        Self {
            max_dt: 5.0 * dt,
            max_substep: dt,
            saturation: None,
            hold: MeasurementHold::Linear,
        }
    }

    /// Largest number of RK4 sub-steps one update can take.
    pub fn max_substeps(&self) -> u64 {
        libm::ceil(self.max_dt / self.max_substep) as u64
    }
}

/// Why [`ControlLoop::update`] (or [`ControlLoop::new`]) refused. The loop's state is unchanged.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LoopError {
    /// The configuration is unusable: `max_substep` and `max_dt` must be finite and > 0.
    InvalidConfig,
    /// `t` is not after the previous update's time (or is not finite).
    NonMonotonic {
        /// The time given.
        t: f64,
        /// The previous update's time.
        t_prev: f64,
    },
    /// The interval since the previous update exceeds [`LoopConfig::max_dt`].
    StepTooLarge {
        /// The time given.
        t: f64,
        /// The previous update's time.
        t_prev: f64,
        /// The configured bound.
        max_dt: f64,
    },
    /// The measured pose or the reference sample has a non-finite component.
    NonFinite {
        /// The time given.
        t: f64,
    },
    /// The controller reported a fault (e.g. the barrier of eq. (14) reached).
    Controller {
        /// The time given.
        t: f64,
        /// The fault.
        fault: Fault,
    },
    /// The controller's state or command became non-finite or larger than
    /// [`crate::sim::BLOW_UP`].
    Diverged {
        /// The time given.
        t: f64,
    },
}

impl core::fmt::Display for LoopError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::InvalidConfig => write!(f, "max_substep and max_dt must be finite and > 0"),
            Self::NonMonotonic { t, t_prev } => write!(
                f,
                "update at t = {t} s is not after the previous one at {t_prev} s; state unchanged"
            ),
            Self::StepTooLarge { t, t_prev, max_dt } => write!(
                f,
                "update at t = {t} s comes {} s after the previous one, more than max_dt = {max_dt} s; state unchanged",
                t - t_prev
            ),
            Self::NonFinite { t } => write!(
                f,
                "non-finite measurement or reference at t = {t} s; state unchanged"
            ),
            Self::Controller { t, fault } => write!(f, "at t = {t} s: {fault}; state unchanged"),
            Self::Diverged { t } => write!(
                f,
                "at t = {t} s the controller's state or command diverged; state unchanged"
            ),
        }
    }
}

impl core::error::Error for LoopError {}

/// What the previous update left: its time, context and the command being applied.
struct Last<H> {
    ctx: Context,
    input: Input,
    hold: H,
}

/// The representative of the angle `theta` modulo `2 pi` nearest `prev`: `theta` itself, bit for
/// bit, when it is within `pi` of `prev` (a continuous heading), else `theta - 2 pi k` with
/// `k = round((theta - prev) / 2 pi)` (a heading wrapped to `(-pi, pi]`).
pub fn unwrap_near(theta: f64, prev: f64) -> f64 {
    let k = libm::round((theta - prev) / core::f64::consts::TAU);
    if k == 0.0 || !k.is_finite() {
        theta
    } else {
        theta - k * core::f64::consts::TAU
    }
}

/// A control loop for a robot program that calls the controller at its own rate.
///
/// [`Simulator`](crate::sim::Simulator) owns the plant. On a robot the plant is the real robot:
/// the program measures the pose, evaluates its reference and asks for the next command.
/// [`ControlLoop`] wraps any [`Controller`] for that use:
///
/// ```
/// use neurotrack_core::{ControlLoop, LoopConfig};
/// use neurotrack_core::prelude::*;
/// use neurotrack_core::reference::sample;
///
/// let path = Lissajous::paper();
/// let mut ctl = ControlLoop::new(Maghenem::paper(), LoopConfig::new(1e-3)).unwrap();
/// let pose = Pose::new(1.01, 0.0, 1.5); // measured
/// let r = sample(&path, 0.0, path.theta_d0()); // reference at t = 0
/// let u: Input = ctl.update(0.0, pose, r).unwrap(); // command to apply until the next update
/// # assert!(u.v.is_finite());
/// ```
///
/// # Contract
///
/// - **Units.** `t` in s (any origin, strictly increasing between calls); the pose in m, m, rad;
///   the [`RefSample`] in m, m, rad, m/s, rad/s. `theta` and `theta_d` are continuous (not
///   wrapped) angles on the same branch: the heading error is `e1 = theta_d - theta` (eq. (4)).
/// - **Rate.** Any rate, fixed or not. Each call advances the controller's internal states
///   (identifier, weights, integrals) over `[t_prev, t]` with classical RK4, holding the input
///   returned by the previous call (zero-order hold, as the robot applied it). What the states
///   see of the measurement and reference within the interval is either the linear interpolation
///   between the previous and the current ones ([`MeasurementHold::Linear`], the default) or the
///   previous ones held ([`MeasurementHold::Previous`]; too coarse for the paper's
///   configuration, see there). An interval longer
///   than [`LoopConfig::max_substep`] is split into equal RK4 sub-steps no longer than it. Then
///   the controller is sampled at `t` on the new measurement, and the command is returned
///   (saturated if [`LoopConfig::saturation`] is set; the saturated value is what is held).
/// - **The first call** initialises the controller's state at `t` (e.g. the DNN's initial weights,
///   the sliding surface's origin) and samples it; nothing is integrated.
/// - **A missed sample** (a call that comes late) is not an error: the previous command was applied
///   for the whole, longer interval, and that is what is integrated, as long as the interval is at
///   most [`LoopConfig::max_dt`].
/// - **Errors leave the state unchanged** (the controller's continuous state, the previous time,
///   input and measurement), so the caller can retry with a valid call:
///   - `t <= t_prev` (or `t` not finite): [`LoopError::NonMonotonic`];
///   - `t - t_prev > max_dt`: [`LoopError::StepTooLarge`]. Integrating the held command over a
///     long gap would be meaningless; stop the robot, then either call [`ControlLoop::reset`]
///     (the next update re-initialises the controller) or [`ControlLoop::resume_at`] (keep the
///     controller's state and continue from the new time without integrating the gap);
///   - a non-finite pose or reference: [`LoopError::NonFinite`];
///   - a controller fault during the integration or the sample (e.g. the barrier of eq. (14)
///     reached): [`LoopError::Controller`]; a diverging state or command:
///     [`LoopError::Diverged`]. The controller's diagnostic memory (e.g. the sigmoid pole monitor
///     of [`DnnIsm`](crate::controllers::DnnIsm)) may have recorded the failed sample.
/// - **Real time.** [`ControlLoop::update`] does not allocate, does not block, and costs a bounded
///   amount of work: at most `ceil(max_dt / max_substep)` RK4 steps of the controller state.
///
/// With a fixed rate `dt`, stateless controllers ([`Maghenem`](crate::controllers::Maghenem),
/// [`Kanayama`](crate::controllers::Kanayama)) give exactly the commands of the
/// [`Simulator`](crate::sim::Simulator) on the same measurements; controllers with states differ
/// from it by how the measurement is known within the period (the simulator integrates them on
/// the exact plant trajectory, the loop on the interpolated or held measurements).
pub struct ControlLoop<C: Controller> {
    controller: C,
    cfg: LoopConfig,
    state: Option<C::State>,
    last: Option<Last<C::Hold>>,
}

impl<C: Controller> ControlLoop<C> {
    /// Wrap `controller`; it is initialised by the first [`Self::update`].
    pub fn new(controller: C, cfg: LoopConfig) -> Result<Self, LoopError> {
        let ok = |x: f64| x.is_finite() && x > 0.0;
        if !(ok(cfg.max_dt) && ok(cfg.max_substep)) {
            return Err(LoopError::InvalidConfig);
        }
        Ok(Self {
            controller,
            cfg,
            state: None,
            last: None,
        })
    }

    /// The controller (e.g. for its [`Controller::diagnostics`]).
    pub fn controller(&self) -> &C {
        &self.controller
    }

    /// The configuration.
    pub fn config(&self) -> &LoopConfig {
        &self.cfg
    }

    /// The controller's continuous state (`None` before the first update).
    pub fn state(&self) -> Option<&C::State> {
        self.state.as_ref()
    }

    /// Time of the last successful update.
    pub fn last_time(&self) -> Option<f64> {
        self.last.as_ref().map(|l| l.ctx.t)
    }

    /// The command returned by the last successful update (being applied now).
    pub fn last_input(&self) -> Option<Input> {
        self.last.as_ref().map(|l| l.input)
    }

    /// Forget everything: the next update initialises the controller again.
    pub fn reset(&mut self) {
        self.state = None;
        self.last = None;
    }

    /// Keep the controller's state but move the previous update's time to `t`, so that the next
    /// update integrates from `t` only (use after a gap reported as [`LoopError::StepTooLarge`],
    /// once the robot was stopped). Does nothing before the first update.
    pub fn resume_at(&mut self, t: f64) {
        if let Some(l) = &mut self.last {
            l.ctx.t = t;
        }
    }

    /// Advance the controller's states to `t` and sample it on the measured `pose` and the
    /// reference sample `r`: the command to apply until the next update. See the
    /// [`ControlLoop`] for the contract; on error nothing changes.
    ///
    /// `r.theta_d` is an angle: the loop uses its representative modulo `2 pi` nearest the
    /// previous update's (the first update's as given, see [`unwrap_near`]), so a reference
    /// heading wrapped to `(-pi, pi]` and a continuous one give the same commands (to round-off:
    /// a wrapped heading is shifted back by `2 pi k`, one rounding).
    pub fn update(&mut self, t: f64, pose: Pose, mut r: RefSample) -> Result<Input, LoopError> {
        if let Some(last) = &self.last {
            r.theta_d = unwrap_near(r.theta_d, last.ctx.r.theta_d);
        }
        let finite = [
            pose.x, pose.y, pose.theta, r.x_d, r.y_d, r.theta_d, r.v_d, r.omega_d,
        ]
        .iter()
        .all(|x| x.is_finite());
        if let Some(last) = &self.last {
            let t_prev = last.ctx.t;
            if !(t > t_prev) || !t.is_finite() {
                return Err(LoopError::NonMonotonic { t, t_prev });
            }
            if !(t - t_prev <= self.cfg.max_dt) {
                return Err(LoopError::StepTooLarge {
                    t,
                    t_prev,
                    max_dt: self.cfg.max_dt,
                });
            }
        } else if !t.is_finite() {
            return Err(LoopError::NonMonotonic {
                t,
                t_prev: f64::NAN,
            });
        }
        if !finite {
            return Err(LoopError::NonFinite { t });
        }
        let ctx = Context::new(t, pose, r);
        let fault = |fault| LoopError::Controller { t, fault };
        let x = match (&self.last, &self.state) {
            (Some(last), Some(x)) => self.integrate(last, x, &ctx).map_err(|e| match e {
                Some(f) => fault(f),
                None => LoopError::Diverged { t },
            })?,
            _ => self.controller.init(&ctx).map_err(fault)?,
        };
        let (mut input, hold) = self.controller.sample(&ctx, &x).map_err(fault)?;
        if let Some((vm, wm)) = self.cfg.saturation {
            input = input.saturate(vm, wm);
        }
        if !(input.v.is_finite() && input.omega.is_finite()) {
            return Err(LoopError::Diverged { t });
        }
        self.state = Some(x);
        self.last = Some(Last { ctx, input, hold });
        Ok(input)
    }

    /// The controller state at `now.t`, from `x` at `last.ctx.t`, with the held command.
    /// `Err(None)` means divergence.
    fn integrate(
        &self,
        last: &Last<C::Hold>,
        x: &C::State,
        now: &Context,
    ) -> Result<C::State, Option<Fault>> {
        let (t0, span) = (last.ctx.t, now.t - last.ctx.t);
        let n = libm::ceil(span / self.cfg.max_substep).max(1.0);
        let h = span / n;
        let (ctrl, held, hold) = (&self.controller, &last.ctx, self.cfg.hold);
        let (input, hold_data) = (&last.input, &last.hold);
        let at = |t: f64| -> Context {
            match hold {
                MeasurementHold::Previous => Context { t, ..*held },
                MeasurementHold::Linear => {
                    let a = (t - t0) / span;
                    let lerp = |p: f64, q: f64| p + a * (q - p);
                    let pose = Pose::new(
                        lerp(held.pose.x, now.pose.x),
                        lerp(held.pose.y, now.pose.y),
                        lerp(held.pose.theta, now.pose.theta),
                    );
                    let r = RefSample {
                        x_d: lerp(held.r.x_d, now.r.x_d),
                        y_d: lerp(held.r.y_d, now.r.y_d),
                        theta_d: lerp(held.r.theta_d, now.r.theta_d),
                        v_d: lerp(held.r.v_d, now.r.v_d),
                        omega_d: lerp(held.r.omega_d, now.r.omega_d),
                    };
                    Context::new(t, pose, r)
                }
            }
        };
        let mut y = *x;
        let mut i = 0.0;
        while i < n {
            let ts = t0 + i * h;
            // The first stage of the first sub-step is exactly the previous sample's context.
            y = rk4_step_staged(ts, h, &y, |stage, t, y| {
                let ctx = if stage == Stage::Start && i == 0.0 {
                    *held
                } else {
                    at(t)
                };
                ctrl.rate(&ctx, y, hold_data, input)
            })
            .map_err(Some)?;
            if !y.all_finite() || y.max_abs() > BLOW_UP {
                return Err(None);
            }
            i += 1.0;
        }
        Ok(y)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controllers::{DnnIsm, Kanayama, Maghenem, Reading, SuperTwisting};
    use crate::disturbance::Disturbance;
    use crate::identifier::DnnParams;
    use crate::ode::rk4_step;
    use crate::plant::unicycle_rate;
    use crate::reference::{sample, Lissajous, Path};
    use crate::sim::{SimConfig, Simulator};
    use nalgebra::{Matrix2, Matrix3, Vector2, Vector4};

    const DT: f64 = 1e-3;

    /// The paper's DNN + ISM in the working reading (Sec. IV, presets/paper.toml), with fixed
    /// initial weights in [0, 1].
    fn paper_dnn_ism() -> DnnIsm {
        dnn_ism_with_p(2800.0)
    }

    fn dnn_ism_with_p(p: f64) -> DnnIsm {
        let id = DnnParams {
            p: Matrix3::identity() * p,
            ..DnnParams::paper()
        };
        let w1 = Matrix3::new(0.12, 0.85, 0.43, 0.67, 0.05, 0.91, 0.38, 0.59, 0.24);
        let w2 = Matrix2::new(0.77, 0.31, 0.46, 0.92);
        DnnIsm::new(
            id,
            DnnIsm::paper_k(),
            2.245271214040702,
            Reading::Working.options(),
            w1,
            w2,
        )
    }

    fn cfg() -> SimConfig {
        SimConfig {
            dt: DT,
            pose0: Pose::new(1.01, 0.0, 1.5),
            d1: Disturbance::paper_d1(),
            d2: Disturbance::paper_d2(),
            saturation: None,
            noise: None,
            robot: None,
        }
    }

    /// The plant (x, y, theta, theta_d) simulated on its own, driven by the loop at rate DT;
    /// returns the true poses at every step and the per-step |e| of loop and simulator.
    fn compare<C: Controller + Clone>(
        ctl: C,
        steps: usize,
        hold: MeasurementHold,
    ) -> Result<(f64, f64, f64), LoopError> {
        let path = Lissajous::paper();
        let c = cfg();
        let mut sim = Simulator::new(path, ctl.clone(), c).unwrap();
        let mut lp = ControlLoop::new(
            ctl,
            LoopConfig {
                hold,
                ..LoopConfig::new(DT)
            },
        )
        .unwrap();
        let mut plant = Vector4::new(1.01, 0.0, 1.5, path.theta_d0());
        let (mut max_dpose, mut sum_sim, mut sum_loop) = (0.0f64, 0.0, 0.0);
        for k in 0..steps {
            let t = k as f64 * DT;
            let rec = sim.sample().unwrap();
            sim.advance().unwrap();
            let pose = Pose::new(plant[0], plant[1], plant[2]);
            let r = sample(&path, t, plant[3]);
            let u = lp.update(t, pose, r)?;
            let e = crate::error::tracking_error(&pose, &r);
            sum_sim += rec.e.norm_squared();
            sum_loop += e.norm_squared();
            max_dpose = max_dpose
                .max((rec.pose.x - pose.x).abs())
                .max((rec.pose.y - pose.y).abs())
                .max((rec.pose.theta - pose.theta).abs());
            plant = rk4_step(t, DT, &plant, |t, pl: &Vector4<f64>| {
                let d = Vector2::new(c.d1.value(t), c.d2.value(t));
                let rate = unicycle_rate(&Pose::new(pl[0], pl[1], pl[2]), &u, &d);
                let od = sample(&path, t, pl[3]).omega_d;
                Ok::<_, ()>(Vector4::new(rate[0], rate[1], rate[2], od))
            })
            .unwrap();
        }
        let n = steps as f64;
        Ok((max_dpose, (sum_sim / n).sqrt(), (sum_loop / n).sqrt()))
    }

    #[test]
    fn stateless_controllers_match_the_simulator_exactly() {
        for hold in [MeasurementHold::Previous, MeasurementHold::Linear] {
            let (d, _, _) = compare(Maghenem::paper(), 5000, hold).unwrap();
            assert_eq!(d, 0.0);
            let (d, _, _) = compare(Kanayama::default(), 5000, hold).unwrap();
            assert_eq!(d, 0.0);
        }
    }

    #[test]
    fn super_twisting_matches_the_simulator() {
        // Its state's rate depends on the held sign only: the same up to rounding of the step.
        let (d, a, b) = compare(SuperTwisting::default(), 5000, MeasurementHold::Linear).unwrap();
        assert!(d < 1e-9, "max pose difference {d}");
        assert!((a - b).abs() < 1e-9 * a);
    }

    #[test]
    fn dnn_ism_tracks_like_the_simulator() {
        // The paper's configuration (barrier at 95 % of its bound at t = 0), 10 s at 1 kHz. The
        // commands agree to ~1e-6 at first; the chattering switch (|v| up to ~2.6 m/s) then makes
        // single steps differ in sign, each moving the pose by a few mm for one period, so the
        // poses agree to a few mm and the tracking error to a fraction of a percent.
        let (d, a, b) = compare(paper_dnn_ism(), 10_000, MeasurementHold::Linear).unwrap();
        assert!(d < 2e-2, "max pose difference {d}");
        assert!((a - b).abs() < 0.01 * a, "rms |e| {a} vs {b}");
        let (d, _, _) = compare(paper_dnn_ism(), 100, MeasurementHold::Linear).unwrap();
        assert!(d < 1e-6, "max pose difference over 0.1 s {d}");
    }

    #[test]
    fn held_measurement_is_too_coarse_for_the_paper_barrier() {
        // With the measurement held over the period the stiff learning law (P / Gamma ~ 4000)
        // crosses the barrier within milliseconds; with P = 280 I (barrier ratio 0.1) it tracks.
        let err = compare(paper_dnn_ism(), 1000, MeasurementHold::Previous).unwrap_err();
        assert!(matches!(
            err,
            LoopError::Controller {
                fault: Fault::BarrierViolated(_),
                ..
            }
        ));
        let (d, a, b) = compare(dnn_ism_with_p(280.0), 10_000, MeasurementHold::Previous).unwrap();
        assert!(d < 1e-2, "max pose difference {d}");
        assert!((a - b).abs() < 0.05 * a, "rms |e| {a} vs {b}");
    }

    /// A loop after 10 updates on a robot that sits 1 cm off the reference.
    fn started() -> (ControlLoop<DnnIsm>, Lissajous) {
        let path = Lissajous::paper();
        let mut lp = ControlLoop::new(paper_dnn_ism(), LoopConfig::new(DT)).unwrap();
        for k in 0..10 {
            let t = k as f64 * DT;
            let r = sample(&path, t, path.theta_d0());
            lp.update(t, Pose::new(r.x_d + 0.01, r.y_d, r.theta_d), r)
                .unwrap();
        }
        (lp, path)
    }

    #[test]
    fn refused_updates_leave_the_state_unchanged() {
        let (mut lp, path) = started();
        let (x0, t0, u0) = (
            *lp.state().unwrap(),
            lp.last_time().unwrap(),
            lp.last_input(),
        );
        let r = sample(&path, t0, path.theta_d0());
        let pose = Pose::new(r.x_d + 0.01, r.y_d, r.theta_d);
        for (t, want) in [
            (t0, "NonMonotonic"),
            (t0 - DT, "NonMonotonic"),
            (f64::NAN, "NonMonotonic"),
            (t0 + 5.0 * DT + 1e-9, "StepTooLarge"),
            (t0 + 1.0, "StepTooLarge"),
        ] {
            let err = lp.update(t, pose, r).unwrap_err();
            assert!(format!("{err:?}").starts_with(want), "{t}: {err:?}");
            assert_eq!(*lp.state().unwrap(), x0);
            assert_eq!(lp.last_time(), Some(t0));
            assert_eq!(lp.last_input(), u0);
        }
        let bad = Pose::new(f64::NAN, 0.0, 1.5);
        assert!(matches!(
            lp.update(t0 + DT, bad, r),
            Err(LoopError::NonFinite { .. })
        ));
        assert_eq!(*lp.state().unwrap(), x0);
        // A late (missed-sample) update within max_dt is accepted and sub-stepped.
        lp.update(t0 + 3.5 * DT, pose, r).unwrap();
        assert_ne!(*lp.state().unwrap(), x0);
        // After a gap: resume without integrating it.
        let t1 = lp.last_time().unwrap();
        assert!(lp.update(t1 + 1.0, pose, r).is_err());
        lp.resume_at(t1 + 1.0 - DT);
        lp.update(t1 + 1.0, pose, r).unwrap();
    }

    #[test]
    fn barrier_fault_leaves_the_state_unchanged() {
        let (mut lp, path) = started();
        let (x0, t0) = (*lp.state().unwrap(), lp.last_time().unwrap());
        // A measurement far off the reference: Delta^T P Delta exceeds Delta^+ = 15.
        let far = Pose::new(3.0, 0.0, 1.5);
        let r = sample(&path, t0 + DT, path.theta_d0());
        let err = lp.update(t0 + DT, far, r).unwrap_err();
        assert!(matches!(
            err,
            LoopError::Controller {
                fault: Fault::BarrierViolated(_),
                ..
            }
        ));
        assert_eq!(*lp.state().unwrap(), x0);
        assert_eq!(lp.last_time(), Some(t0));
    }

    #[test]
    fn substeps_are_bounded_and_config_is_checked() {
        let c = LoopConfig::new(DT);
        assert_eq!(c.max_substeps(), 5);
        let bad = LoopConfig {
            max_substep: 0.0,
            ..c
        };
        assert_eq!(
            ControlLoop::new(Maghenem::paper(), bad).err(),
            Some(LoopError::InvalidConfig)
        );
    }
}
