//! The controllers neurotrack runs, by their public names.
//!
//! [`ControllerKind`] is the only place a controller's name is spelled. Adding a controller:
//! 1. its law as one file in `neurotrack-core/src/controllers/` (with serde derives behind the
//!    core's `serde` feature and a `validate()`),
//! 2. one variant here, with its arms in [`ControllerKind::as_str`],
//!    [`ControllerKind::description`], [`ControllerKind::section`] and [`build`],
//! 3. its parameters as a field of [`crate::scenario::ControllersCfg`] (the core type itself, or
//!    one application config type in a file of this folder when the TOML shape differs, as for
//!    [`dnn_ism::DnnIsmCfg`]), and an empty [`Reporting`] impl or a real one.

pub(crate) mod dnn_ism;
pub(crate) mod kind;
mod mpc;
pub(crate) mod reporting;
mod user;

pub(crate) use kind::edit_distance;
pub use kind::{unknown_controller, ControllerKind, Section};
pub use reporting::{MpcReport, Reporting, SigmoidReport};

pub use mpc::{Mpc, MpcLimits, MpcParams, MAX_HORIZON};
pub use user::{ControllerId, UserController, UserLaw, MAX_LABEL_BYTES};

use crate::error::{Error, Result};
use crate::scenario::{Checked, Scenario};
use neurotrack_core::controllers::{
    ApproxLin, ApproxLinGains, Controller, DnnIsm, Fosm, Kanayama, Maghenem, Rpp, SuperTwisting,
};
use neurotrack_core::InvalidParam;

/// Receives a built controller of a concrete type (static dispatch: the simulation loop is
/// monomorphised per controller type).
pub trait WithController {
    /// What the visitor returns.
    type Output;
    /// Use the controller.
    fn with<C: Controller + Reporting + Clone>(self, kind: ControllerKind, ctl: C) -> Self::Output;
}

/// Validate the parameters of `kind` in `scn` and build it: returns the visitor's output and the
/// validation warnings.
pub fn build<V: WithController>(
    kind: ControllerKind,
    scn: &Scenario,
    checked: &Checked,
    v: V,
) -> Result<(V::Output, Vec<crate::error::Warning>)> {
    let c = &scn.controllers;
    Ok(match kind {
        ControllerKind::DnnIsm | ControllerKind::DnnIsmBl | ControllerKind::Ism => {
            let (ctl, warnings) = scn.dnn_ism(kind, checked)?;
            (v.with(kind, ctl), warnings)
        }
        ControllerKind::C30 => (v.with(kind, c.c30), Vec::new()),
        ControllerKind::Kanayama => (v.with(kind, c.kanayama), Vec::new()),
        ControllerKind::SuperTwisting => (v.with(kind, c.super_twisting), Vec::new()),
        ControllerKind::Fosm => (v.with(kind, fosm(scn)?), Vec::new()),
        ControllerKind::ApproxLin => (v.with(kind, approx_lin(scn, checked)?), Vec::new()),
        ControllerKind::Rpp => (v.with(kind, rpp(scn)?), Vec::new()),
        ControllerKind::Mpc => (v.with(kind, mpc(scn)?), Vec::new()),
    })
}

/// The FOSM controller of `scn`, validated (its gains, and the discrete stability of the held
/// input at `scn.dt`).
pub fn fosm(scn: &Scenario) -> Result<Fosm> {
    let table = Section::Fosm;
    let f = scn.controllers.fosm;
    f.validate(scn.dt).map_err(|e| param_error(table, e))?;
    check_gains(table, &[("k1", f.k1), ("k2", f.k2), ("beta", f.beta)])?;
    check_gains(table, &[("eps", f.eps)])?;
    Ok(f)
}

/// The Regulated Pure Pursuit controller of `scn` on its reference's path, validated.
pub fn rpp(scn: &Scenario) -> Result<Rpp<crate::RefPath>> {
    let p = scn.controllers.rpp;
    p.validate().map_err(|e| param_error(Section::Rpp, e))?;
    Ok(Rpp::new(p, scn.path()?))
}

/// The MPC controller of `scn` on its reference's path, with its robot's limits as
/// constraints, validated.
pub fn mpc(scn: &Scenario) -> Result<Mpc<crate::RefPath>> {
    let p = scn.controllers.mpc;
    p.validate().map_err(|e| param_error(Section::Mpc, e))?;
    let limits = match scn.robot_cfg()? {
        None => MpcLimits::NONE,
        Some(r) => {
            let inf = |x: Option<f64>| x.unwrap_or(f64::INFINITY);
            MpcLimits {
                v_max: inf(r.v_max),
                omega_max: inf(r.omega_max),
                a_max: inf(r.a_max),
                alpha_max: inf(r.alpha_max),
                wheels: match (r.wheel_radius, r.track_width, r.wheel_speed_max) {
                    (Some(rad), Some(b), Some(w)) => Some((rad * w, 0.5 * b)),
                    _ => None,
                },
            }
        }
    };
    Ok(Mpc::new(p, limits, scn.path()?))
}

/// The approximate-linearisation controller of `scn`, validated (its gains, and `a > max
/// |omega_d|` of the reference for the schedule).
pub fn approx_lin(scn: &Scenario, checked: &Checked) -> Result<ApproxLin> {
    let p = scn.controllers.approx_lin;
    let table = match p.gains {
        ApproxLinGains::Scheduled { .. } => "approx_lin.gains.scheduled",
        ApproxLinGains::Constant { .. } => "approx_lin.gains.constant",
    };
    p.validate().map_err(|e| param_error(table, e))?;
    match p.gains {
        ApproxLinGains::Scheduled { zeta, a } => check_gains(table, &[("zeta", zeta), ("a", a)])?,
        ApproxLinGains::Constant { kx, ky, ktheta } => {
            check_gains(table, &[("kx", kx), ("ky", ky), ("ktheta", ktheta)])?
        }
    }
    let (_, _, omega_max) = checked.ref_bounds();
    p.validate_for_reference(omega_max).map_err(|e| {
        let rule = format!("{}; here max |omega_d| = {omega_max:.4} rad/s", e.rule);
        Error::config(format!("controllers.{table}.{}", e.field), rule)
    })?;
    Ok(p)
}

/// The smallest gain of the baseline laws accepted (every gain of `c30`, `kanayama`,
/// `super_twisting` (but `k_lin`, which may be 0), `fosm` and `approx_lin`, and the schedule's
/// `zeta`, the FOSM's `beta` and `eps`): a gain of `1e-3` acting on an error of 1 gives a rate
/// of `1e-3` per second, so below it the law does not act within any horizon the scenarios
/// run (1e-308 is refused, not run as a controller that does nothing).
pub const MIN_GAIN: f64 = 1e-3;

/// The largest gain of the baseline laws accepted
/// ([`MAX_PARAMETER_MAGNITUDE`](crate::limits::MAX_PARAMETER_MAGNITUDE)): above it the first
/// steps overflow or the discrete loop is unstable at any `dt` the step cap allows.
pub const MAX_GAIN: f64 = crate::limits::MAX_PARAMETER_MAGNITUDE;

/// `Err` naming `controllers.<table>.<field>` unless every gain is in
/// `[MIN_GAIN, MAX_GAIN]` ([`MIN_GAIN`], [`MAX_GAIN`]).
pub(crate) fn check_gains(table: impl std::fmt::Display, gains: &[(&str, f64)]) -> Result<()> {
    for (field, g) in gains {
        if !(MIN_GAIN..=MAX_GAIN).contains(g) {
            return Err(Error::config(
                format!("controllers.{table}.{field}"),
                format!("must be in [{MIN_GAIN:e}, {MAX_GAIN:e}] (a meaningful gain; got {g:e})"),
            ));
        }
    }
    Ok(())
}

/// The meaningful range of the gains of section `section` when its law's rules depend on nothing
/// else: `c30`, `kanayama`, `super_twisting` ([`check_gains`]; `k_lin` is 0 or in the range);
/// `Ok` for the other sections (checked when their controller is built).
pub(crate) fn check_gain_range(
    c: &crate::scenario::ControllersCfg,
    section: Section,
) -> Result<()> {
    match section {
        Section::C30 => {
            let m = &c.c30;
            check_gains(section, &[("kx", m.kx), ("ky", m.ky), ("ktheta", m.ktheta)])
        }
        Section::Kanayama => {
            let k = &c.kanayama;
            check_gains(section, &[("kx", k.kx), ("ky", k.ky), ("ktheta", k.ktheta)])
        }
        Section::SuperTwisting => {
            let s = &c.super_twisting;
            check_gains(section, &[("k1", s.k1), ("k2", s.k2), ("k3", s.k3)])?;
            if s.k_lin != 0.0 {
                check_gains(section, &[("k_lin", s.k_lin)])?;
            }
            Ok(())
        }
        // Checked when built (fosm, approx_lin: their rules depend on dt and the reference), or
        // no gain in the range's sense (dnn_ism's K is designed; rpp, mpc validate their own).
        Section::DnnIsm | Section::Fosm | Section::ApproxLin | Section::Rpp | Section::Mpc => {
            Ok(())
        }
    }
}

/// A core parameter error as a scenario error naming `controllers.<table>.<field>` and the rule.
pub(crate) fn param_error(table: impl std::fmt::Display, e: InvalidParam) -> Error {
    Error::config(format!("controllers.{table}.{}", e.field), e.rule)
}

impl Reporting for DnnIsm {
    fn sigmoid_report(&self) -> Option<SigmoidReport> {
        let m = self.monitor();
        Some(SigmoidReport {
            min_abs_denominator: m.min_abs,
            sign_changes: m.sign_changes,
        })
    }
    fn rho(&self) -> Option<f64> {
        Some(self.rho)
    }
    fn barrier_bound(&self) -> Option<f64> {
        Some(self.id.delta_bar)
    }
}
impl Reporting for Maghenem {}
impl Reporting for Kanayama {}
impl Reporting for SuperTwisting {}
impl Reporting for Fosm {}
impl Reporting for ApproxLin {}
impl<P> Reporting for Rpp<P> {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_through_serde_and_from_str() {
        for k in ControllerKind::ALL {
            assert_eq!(k.as_str().parse::<ControllerKind>().unwrap(), k);
            let json = serde_json::to_string(&k).unwrap();
            assert_eq!(json, format!("\"{}\"", k.as_str()));
        }
    }

    #[test]
    fn misspellings_get_a_suggestion() {
        for (typo, want) in [
            ("c3O", ControllerKind::C30),
            ("supertwisting", ControllerKind::SuperTwisting),
            ("dnn_ism", ControllerKind::DnnIsm),
            ("kanayma", ControllerKind::Kanayama),
            ("dnn-ism-BL", ControllerKind::DnnIsmBl),
            ("approxlin", ControllerKind::ApproxLin),
            ("approx_lin", ControllerKind::ApproxLin),
        ] {
            assert_eq!(kind::suggestion(typo), Some(want), "{typo}");
            let msg = unknown_controller(typo).to_string();
            assert!(msg.contains(&format!("did you mean `{want}`")), "{msg}");
        }
        assert_eq!(kind::suggestion("nope"), None);
        assert_eq!(kind::suggestion("lqr"), None);
    }
}
