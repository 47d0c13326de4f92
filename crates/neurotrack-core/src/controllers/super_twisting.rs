//! A super-twisting (second-order sliding-mode) tracking controller for the perturbed unicycle.
//!
//! In the spirit of Rochel, Rios, Mera and Dzul, "Trajectory tracking for uncertain unicycle
//! mobile robots: a super-twisting approach", Control Eng. Practice 122 (2022) (ref. \[6\] of the
//! paper); the sliding variables and the nominal terms are this crate's own choice:
//!
//! `s1 = e2`, `s2 = e1 + k3 e3`. On `s = 0`, `e3' = v_d sin(-k3 e3)` (eq. (5) with `e2 = 0`), which
//! is exponentially stable for `v_d > 0`, `k3 > 0`. The virtual inputs (6) are
//! `tau2 = -omega_d e3 + u_st(s1, z1)`, `tau1 = k3 (omega_d e2 - v_d sin e1) + u_st(s2, z2)`, which
//! cancel the nominal (`d = 0`, `omega = omega_d`) part of `s'`, with the super-twisting term
//! `u_st(s, z) = -k1 |s|^{1/2} sign(s) - k_lin s + z`, `z' = -k2 sign(s)`.
//! The sign of `s` is sampled and held over the control period (a discrete-time implementation).

use super::{Context, Controller, Fault};
use crate::error::inputs_from_virtual;
use crate::math::{sin, sqrt};
use crate::plant::Input;
use nalgebra::Vector2;

/// The super-twisting controller.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct SuperTwisting {
    /// Gain `k1` of the square-root term.
    pub k1: f64,
    /// Gain `k2` of the integral term.
    pub k2: f64,
    /// Linear gain `k_lin` (0 gives the pure super-twisting algorithm).
    pub k_lin: f64,
    /// Weight `k3 > 0` of the lateral error in `s2`.
    pub k3: f64,
}

impl Default for SuperTwisting {
    /// `k1 = 1.5 sqrt(L)`, `k2 = 1.1 L` for a perturbation-derivative bound `L = 2`, plus a
    /// linear term `k_lin = 2` and `k3 = 2`.
    fn default() -> Self {
        Self {
            k1: 1.5 * sqrt(2.0),
            k2: 2.2,
            k_lin: 2.0,
            k3: 2.0,
        }
    }
}

#[inline]
fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

impl SuperTwisting {
    /// The sliding variables `(s1, s2) = (e2, e1 + k3 e3)`.
    #[inline]
    pub fn surface(&self, ctx: &Context) -> Vector2<f64> {
        Vector2::new(ctx.e[1], ctx.e[0] + self.k3 * ctx.e[2])
    }
}

impl Controller for SuperTwisting {
    /// The integrators `z = (z1, z2)`.
    type State = Vector2<f64>;
    /// `sign(s)` sampled at the start of the period.
    type Hold = Vector2<f64>;

    fn init(&mut self, _ctx: &Context) -> Result<Vector2<f64>, Fault> {
        Ok(Vector2::zeros())
    }

    #[inline]
    fn sample(&mut self, ctx: &Context, z: &Vector2<f64>) -> Result<(Input, Vector2<f64>), Fault> {
        let (e, r) = (&ctx.e, &ctx.r);
        let s = self.surface(ctx);
        let sg = Vector2::new(sign(s[0]), sign(s[1]));
        let ust = |i: usize| -self.k1 * sqrt(s[i].abs()) * sg[i] - self.k_lin * s[i] + z[i];
        let tau2 = -r.omega_d * e[2] + ust(0);
        let tau1 = self.k3 * (r.omega_d * e[1] - r.v_d * sin(e[0])) + ust(1);
        Ok((inputs_from_virtual(e, r, &Vector2::new(tau1, tau2)), sg))
    }

    #[inline]
    fn rate(
        &self,
        _: &Context,
        _: &Vector2<f64>,
        sg: &Vector2<f64>,
        _: &Input,
    ) -> Result<Vector2<f64>, Fault> {
        Ok(-sg * self.k2)
    }
}

impl SuperTwisting {
    /// Check the gains: `k1, k2, k3 > 0`, `k_lin >= 0`.
    pub fn validate(&self) -> Result<(), crate::param::InvalidParam> {
        crate::param::positive(&[("k1", self.k1), ("k2", self.k2), ("k3", self.k3)])?;
        if !(self.k_lin >= 0.0) {
            return Err(crate::param::InvalidParam {
                field: "k_lin",
                rule: "must be >= 0",
            });
        }
        Ok(())
    }
}
