//! Fixed-step simulation of the closed loop: plant (1), reference (3), controller, with classical
//! RK4 and a zero-order hold on the controller output.
//!
//! At `t_k = k dt` the controller is sampled on the measured pose; its input is held over
//! `[t_k, t_{k+1})`, and the plant, `theta_d` (integrated from `omega_d`, eq. (3)) and the
//! controller's internal states are advanced together by one RK4 step. Nothing here allocates.

use crate::controllers::{Context, Controller, Diagnostics, Fault};
use crate::disturbance::Disturbance;
use crate::noise::normal;
use crate::ode::{rk4_step_staged, OdeState, Stage};
use crate::plant::{unicycle_rate, Input, Pose};
use crate::reference::{sample, Path, RefSample};
use nalgebra::{Vector2, Vector3, Vector4};

/// Gaussian measurement noise on `(x, y, theta)`, drawn once per control period.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeasurementNoise {
    /// Standard deviations of `(x, y, theta)` (m, m, rad).
    pub std: Vector3<f64>,
    /// Seed of the noise sequence.
    pub seed: u64,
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
    /// The input held over `[t_k, t_k + dt)`.
    pub input: Input,
    /// `(d1(t_k), d2(t_k))`.
    pub d: Vector2<f64>,
    /// Controller diagnostics at `t_k`.
    pub diag: Diagnostics,
}

/// Why a simulation stopped early.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StopReason {
    /// The controller reported a fault (e.g. barrier crossed).
    Controller(Fault),
    /// The state became non-finite or exceeded `1e9` in magnitude.
    Diverged,
}

/// A simulation stopped at `t` (the last finite state is kept in the simulator).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimFault {
    /// Time of the last finite state, s.
    pub t: f64,
    /// Why it stopped.
    pub reason: StopReason,
}

impl SimFault {
    /// The status word used in outputs: `barrier_violated`, `diverged` or `controller_fault`.
    pub fn status(&self) -> &'static str {
        match self.reason {
            StopReason::Controller(Fault::BarrierViolated(_)) => "barrier_violated",
            StopReason::Controller(Fault::NonFinite) | StopReason::Diverged => "diverged",
        }
    }
}

impl core::fmt::Display for SimFault {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match &self.reason {
            StopReason::Controller(c) => write!(f, "stopped at t = {:.4} s: {c}", self.t),
            StopReason::Diverged => write!(
                f,
                "stopped at t = {:.4} s: the state became non-finite or unbounded",
                self.t
            ),
        }
    }
}

/// The closed-loop simulator.
pub struct Simulator<P: Path, C: Controller> {
    /// The reference.
    pub path: P,
    /// The controller.
    pub controller: C,
    cfg: SimConfig,
    k: u64,
    /// `(x, y, theta, theta_d)`.
    plant: Vector4<f64>,
    ctrl: C::State,
    held: Option<Held<C::Hold>>,
}

/// What [`Simulator::sample`] leaves for [`Simulator::advance`]: the held input, and what was
/// computed at `(t_k, state_k)`, which is exactly where RK4's first stage evaluates.
#[derive(Clone, Copy)]
struct Held<H> {
    input: Input,
    hold: H,
    noise: Option<Vector3<f64>>,
    /// The controller's context at `t_k` (the same one RK4's `k1` would build).
    ctx: Context,
    /// `(d1(t_k), d2(t_k))`.
    d: Vector2<f64>,
}

/// Largest magnitude of any state before the run counts as diverged.
pub const BLOW_UP: f64 = 1e9;

impl<P: Path, C: Controller> Simulator<P, C> {
    /// Set up the loop at `t = 0` (`theta_d(0)` is the reference's tangent angle) and initialise
    /// the controller (which may refuse, e.g. a barrier already crossed at `t = 0`).
    pub fn new(path: P, mut controller: C, cfg: SimConfig) -> Result<Self, SimFault> {
        let p = cfg.pose0;
        let plant = Vector4::new(p.x, p.y, p.theta, path.theta_d0());
        let noise = Self::noise_at(&cfg, 0);
        let ctx = Self::context(&path, 0.0, &plant, &noise);
        let ctrl = controller.init(&ctx).map_err(|f| SimFault {
            t: 0.0,
            reason: StopReason::Controller(f),
        })?;
        Ok(Self {
            path,
            controller,
            cfg,
            k: 0,
            plant,
            ctrl,
            held: None,
        })
    }

    /// Current time `t_k = k dt`.
    #[inline]
    pub fn time(&self) -> f64 {
        self.k as f64 * self.cfg.dt
    }

    /// Step index `k`.
    pub fn step_index(&self) -> u64 {
        self.k
    }

    /// The simulation's configuration.
    pub fn config(&self) -> &SimConfig {
        &self.cfg
    }

    /// Current true pose.
    pub fn pose(&self) -> Pose {
        Pose::new(self.plant[0], self.plant[1], self.plant[2])
    }

    /// Current `theta_d`.
    pub fn theta_d(&self) -> f64 {
        self.plant[3]
    }

    /// The controller's internal state.
    pub fn controller_state(&self) -> &C::State {
        &self.ctrl
    }

    #[inline]
    fn noise_at(cfg: &SimConfig, k: u64) -> Option<Vector3<f64>> {
        cfg.noise.as_ref().map(|n| {
            Vector3::new(
                n.std[0] * normal(n.seed, k, 0),
                n.std[1] * normal(n.seed, k, 1),
                n.std[2] * normal(n.seed, k, 2),
            )
        })
    }

    /// The measured pose: the true pose plus the noise, if any.
    #[inline(always)]
    fn measured(plant: &Vector4<f64>, noise: &Option<Vector3<f64>>) -> Pose {
        match noise {
            Some(n) => Pose::new(plant[0] + n[0], plant[1] + n[1], plant[2] + n[2]),
            None => Pose::new(plant[0], plant[1], plant[2]),
        }
    }

    #[inline]
    fn context(path: &P, t: f64, plant: &Vector4<f64>, noise: &Option<Vector3<f64>>) -> Context {
        let r = sample(path, t, plant[3]);
        Context::new(t, Self::measured(plant, noise), r)
    }

    /// The time-only part of a reference sample (`theta_d` comes from the state).
    #[inline(always)]
    fn reference_at(path: &P, t: f64) -> RefSample {
        sample(path, t, 0.0)
    }

    #[inline(always)]
    fn disturbance_at(cfg: &SimConfig, t: f64) -> Vector2<f64> {
        Vector2::new(cfg.d1.value(t), cfg.d2.value(t))
    }

    /// Sample the controller at `t_k` and hold its input; returns the record of `t_k`.
    #[inline]
    pub fn sample(&mut self) -> Result<StepRecord, SimFault> {
        let t = self.time();
        let noise = Self::noise_at(&self.cfg, self.k);
        let ctx = Self::context(&self.path, t, &self.plant, &noise);
        let fault = |f| SimFault {
            t,
            reason: StopReason::Controller(f),
        };
        let (mut input, hold) = self.controller.sample(&ctx, &self.ctrl).map_err(fault)?;
        if let Some((vm, wm)) = self.cfg.saturation {
            input = input.saturate(vm, wm);
        }
        if !(input.v.is_finite() && input.omega.is_finite()) {
            return Err(SimFault {
                t,
                reason: StopReason::Diverged,
            });
        }
        let pose = self.pose();
        let r = ctx.r;
        let d = Self::disturbance_at(&self.cfg, t);
        // Without noise the measured pose is the true pose, and so is the error.
        let e = match noise {
            Some(_) => crate::error::tracking_error(&pose, &r),
            None => ctx.e,
        };
        self.held = Some(Held {
            input,
            hold,
            noise,
            ctx,
            d,
        });
        Ok(StepRecord {
            t,
            pose,
            r,
            e,
            input,
            d,
            diag: self.controller.diagnostics(),
        })
    }

    /// Advance plant, `theta_d` and controller state over `[t_k, t_k + dt]` with the held input
    /// (one RK4 step). On failure the state is left at `t_k`.
    ///
    /// # Panics
    /// If called before [`Self::sample`].
    #[inline]
    pub fn advance(&mut self) -> Result<(), SimFault> {
        let held = self.held.expect("sample() must precede advance()");
        let (input, hold, noise) = (held.input, held.hold, held.noise);
        let t0 = self.time();
        let dt = self.cfg.dt;
        let (path, ctrl, cfg) = (&self.path, &self.controller, &self.cfg);
        let y0 = (self.plant, self.ctrl);
        // The time-only terms at RK4's three distinct times: t0 (from the sample), t0 + dt/2
        // (stages 2 and 3) and t0 + dt, computed with the same expressions as `rk4_step_staged`.
        let (t_mid, t_end) = (t0 + 0.5 * dt, t0 + dt);
        let r_mid = Self::reference_at(path, t_mid);
        let r_end = Self::reference_at(path, t_end);
        let d_mid = Self::disturbance_at(cfg, t_mid);
        let d_end = Self::disturbance_at(cfg, t_end);
        // `$measured` maps the true pose to the measured one. The vector field is expanded once
        // per case so that without noise the compiler sees one pose and computes sin/cos(theta)
        // once for eq. (1) and eq. (4).
        macro_rules! stages {
            ($measured:expr) => {
                |stage: Stage,
                 t: f64,
                 y: &(Vector4<f64>, C::State)|
                 -> Result<(Vector4<f64>, C::State), Fault> {
                    let pl = &y.0;
                    let pose = Pose::new(pl[0], pl[1], pl[2]);
                    let (ctx, d) = match stage {
                        // k1 evaluates at (t_k, state_k): the sample's context, bit for bit.
                        Stage::Start => (held.ctx, held.d),
                        Stage::Mid1 | Stage::Mid2 | Stage::End => {
                            let (mut r, d) = if stage == Stage::End {
                                (r_end, d_end)
                            } else {
                                (r_mid, d_mid)
                            };
                            r.theta_d = pl[3];
                            (Context::new(t, $measured(&pose), r), d)
                        }
                    };
                    let rate = unicycle_rate(&pose, &input, &d);
                    let xc = ctrl.rate(&ctx, &y.1, &hold, &input)?;
                    Ok((Vector4::new(rate[0], rate[1], rate[2], ctx.r.omega_d), xc))
                }
            };
        }
        let y1 = match noise {
            None => rk4_step_staged(t0, dt, &y0, stages!(|p: &Pose| *p)),
            Some(n) => rk4_step_staged(
                t0,
                dt,
                &y0,
                stages!(|p: &Pose| Pose::new(p.x + n[0], p.y + n[1], p.theta + n[2])),
            ),
        }
        .map_err(|fault| SimFault {
            t: t0,
            reason: StopReason::Controller(fault),
        })?;
        if !y1.all_finite() || y1.max_abs() > BLOW_UP {
            return Err(SimFault {
                t: t0,
                reason: StopReason::Diverged,
            });
        }
        self.plant = y1.0;
        self.ctrl = y1.1;
        self.k += 1;
        Ok(())
    }
}
