//! A control loop for a real robot: the [`ControlLoop`] of any built-in controller of a
//! scenario, chosen at run time, validated as `run` validates it. Python's `ControlLoop` and the
//! C ABI's `nt_control_loop` are this type.

use crate::controllers::{ControllerKind, Reporting, WithController};
use crate::error::{Error, Result, Warning};
use crate::scenario::Scenario;
use neurotrack_core::controllers::{
    ApproxLin, Controller, Diagnostics, DnnIsm, Fosm, Kanayama, Maghenem, Rpp, SuperTwisting,
};
use neurotrack_core::reference::{sample, RefSample};
use neurotrack_core::{ControlLoop, Input, LoopConfig, LoopError, Pose};

/// The most RK4 sub-steps one update may take, `ceil(max_dt / max_substep)` (the default
/// configuration takes 5): a caller that holds a lock (Python's GIL) or a real-time budget
/// gets bounded work.
pub const MAX_SUBSTEPS_PER_UPDATE: f64 = 10_000.0;

/// A visitor that only lets the controller be built (its parameters validated).
struct Validate;

impl WithController for Validate {
    type Output = ();
    fn with<C: Controller + Reporting + Clone>(self, _: ControllerKind, _: C) {}
}

/// The [`ControlLoop`] of any built-in controller of a scenario (Python's `ControlLoop`, the C
/// ABI's `nt_control_loop`): one variant per controller type, dispatched by a `match`.
pub enum ScenarioLoop {
    /// DNN + ISM family.
    DnnIsm(Box<ControlLoop<DnnIsm>>),
    /// (30).
    C30(ControlLoop<Maghenem>),
    /// Kanayama.
    Kanayama(ControlLoop<Kanayama>),
    /// Super-twisting.
    SuperTwisting(ControlLoop<SuperTwisting>),
    /// First-order sliding mode (FOSM).
    Fosm(ControlLoop<Fosm>),
    /// Approximate linearisation.
    ApproxLin(ControlLoop<ApproxLin>),
    /// Regulated Pure Pursuit on the scenario's reference.
    Rpp(Box<ControlLoop<Rpp<crate::RefPath>>>),
    /// MPC on the scenario's reference.
    Mpc(Box<ControlLoop<crate::controllers::Mpc<crate::RefPath>>>),
}

macro_rules! each_loop {
    ($self:expr, $l:ident => $e:expr) => {
        match $self {
            ScenarioLoop::DnnIsm($l) => $e,
            ScenarioLoop::C30($l) => $e,
            ScenarioLoop::Kanayama($l) => $e,
            ScenarioLoop::SuperTwisting($l) => $e,
            ScenarioLoop::Fosm($l) => $e,
            ScenarioLoop::ApproxLin($l) => $e,
            ScenarioLoop::Rpp($l) => $e,
            ScenarioLoop::Mpc($l) => $e,
        }
    };
}

/// The control loop of controller `kind` of `scn`, run every `dt` seconds, with the validation
/// warnings of the controller's build. The controller is validated first by the library's `controllers::build`, as `run`
/// does (the same fields and rules), with the loop's period `dt` in place of the scenario's
/// (FOSM's `(k / beta) dt < 2` is a rule on the control period).
pub fn scenario_loop(
    scn: &Scenario,
    kind: ControllerKind,
    dt: f64,
    cfg: LoopConfig,
) -> Result<(ScenarioLoop, Vec<Warning>)> {
    check_loop_config(dt, &cfg)?;
    let checked = scn.check()?;
    let at_dt = Scenario { dt, ..scn.clone() };
    let ((), warnings) = crate::controllers::build(kind, &at_dt, &checked, Validate)?;
    let bad = |e: LoopError| {
        Error::config(
            "control_loop",
            format!(
                "{e} (max_dt = {}, max_substep = {})",
                cfg.max_dt, cfg.max_substep
            ),
        )
    };
    fn make<C: Controller>(
        c: C,
        cfg: LoopConfig,
        bad: impl Fn(LoopError) -> Error,
    ) -> Result<ControlLoop<C>> {
        ControlLoop::new(c, cfg).map_err(bad)
    }
    let c = &scn.controllers;
    // The same parameters as `crate::controllers::build` gives the simulator; exhaustive,
    // so a kind added to the library does not compile without its arm here.
    let lp = match kind {
        ControllerKind::DnnIsm | ControllerKind::DnnIsmBl | ControllerKind::Ism => {
            let (ctl, _) = scn.dnn_ism(kind, &checked)?;
            ScenarioLoop::DnnIsm(Box::new(make(ctl, cfg, bad)?))
        }
        ControllerKind::C30 => ScenarioLoop::C30(make(c.c30, cfg, bad)?),
        ControllerKind::Kanayama => ScenarioLoop::Kanayama(make(c.kanayama, cfg, bad)?),
        ControllerKind::SuperTwisting => {
            ScenarioLoop::SuperTwisting(make(c.super_twisting, cfg, bad)?)
        }
        ControllerKind::Fosm => ScenarioLoop::Fosm(make(c.fosm, cfg, bad)?),
        ControllerKind::ApproxLin => ScenarioLoop::ApproxLin(make(c.approx_lin, cfg, bad)?),
        ControllerKind::Rpp => {
            ScenarioLoop::Rpp(Box::new(make(crate::controllers::rpp(scn)?, cfg, bad)?))
        }
        ControllerKind::Mpc => {
            ScenarioLoop::Mpc(Box::new(make(crate::controllers::mpc(scn)?, cfg, bad)?))
        }
    };
    Ok((lp, warnings))
}

/// The rules of a control loop's configuration, before it is built: `dt`, `max_dt` and
/// `max_substep` finite and > 0, at most [`MAX_SUBSTEPS_PER_UPDATE`] sub-steps per update, and
/// a saturation of two finite limits > 0.
pub fn check_loop_config(dt: f64, cfg: &LoopConfig) -> Result<()> {
    let positive = |field: &str, x: f64| {
        if x.is_finite() && x > 0.0 {
            Ok(())
        } else {
            Err(Error::config(
                field,
                format!("must be finite and > 0 (it is {x})"),
            ))
        }
    };
    positive("dt", dt)?;
    positive("max_dt", cfg.max_dt)?;
    positive("max_substep", cfg.max_substep)?;
    let substeps = (cfg.max_dt / cfg.max_substep).ceil();
    // Not NaN: both are finite and > 0 (the ratio may be inf, which is refused).
    if substeps > MAX_SUBSTEPS_PER_UPDATE {
        return Err(Error::config(
            "max_substep",
            format!(
                "max_dt / max_substep = {:e} / {:e} = {substeps:e} sub-steps per update, more than the {MAX_SUBSTEPS_PER_UPDATE} allowed: raise max_substep or lower max_dt",
                cfg.max_dt, cfg.max_substep
            ),
        ));
    }
    if let Some((v_max, omega_max)) = cfg.saturation {
        for (name, x) in [("v_max", v_max), ("omega_max", omega_max)] {
            if !(x.is_finite() && x > 0.0) {
                return Err(Error::config(
                    "saturation",
                    format!("{name} must be finite and > 0 (it is {x}); saturation is (v_max, omega_max)"),
                ));
            }
        }
    }
    Ok(())
}

impl ScenarioLoop {
    /// [`ControlLoop::update`].
    pub fn update(
        &mut self,
        t: f64,
        pose: Pose,
        r: RefSample,
    ) -> std::result::Result<Input, LoopError> {
        each_loop!(self, l => l.update(t, pose, r))
    }
    /// [`ControlLoop::reset`].
    pub fn reset(&mut self) {
        each_loop!(self, l => l.reset())
    }
    /// [`ControlLoop::resume_at`].
    pub fn resume_at(&mut self, t: f64) {
        each_loop!(self, l => l.resume_at(t))
    }
    /// [`ControlLoop::last_time`].
    pub fn last_time(&self) -> Option<f64> {
        each_loop!(self, l => l.last_time())
    }
    /// [`ControlLoop::last_input`].
    pub fn last_input(&self) -> Option<Input> {
        each_loop!(self, l => l.last_input())
    }
    /// [`ControlLoop::config`].
    pub fn config(&self) -> LoopConfig {
        each_loop!(self, l => *l.config())
    }
    /// The controller's diagnostics of its last sample.
    pub fn diagnostics(&self) -> Diagnostics {
        each_loop!(self, l => l.controller().diagnostics())
    }
}

/// The default loop configuration for period `dt` ([`LoopConfig::new`]), with the scenario's
/// saturation.
pub fn loop_config(scn: &Scenario, dt: f64) -> LoopConfig {
    LoopConfig {
        saturation: scn.saturation.map(|s| (s.v_max, s.omega_max)),
        ..LoopConfig::new(dt)
    }
}

/// The reference sample of a scenario at `t` with the given `theta_d` (default: the continuous
/// heading of eq. (3) that the simulator integrates,
/// [`neurotrack_core::reference::continuous_theta_d`]).
pub fn reference_sample(scn: &Scenario, t: f64, theta_d: Option<f64>) -> Result<RefSample> {
    let path = scn.path()?;
    let th = match theta_d {
        Some(th) => th,
        None => neurotrack_core::reference::continuous_theta_d(&path, t).ok_or_else(|| {
            Error::config(
                "t",
                format!("the reference heading cannot be followed to t = {t} (t must be finite and the reference's velocity must not vanish)"),
            )
        })?,
    };
    Ok(sample(&path, t, th))
}
