//! The comparison controller, eq. (30), of Maghenem, Loria and Panteley (ref. \[16\] of the paper).
//!
//! Standard law (used by default):
//! `v = v_d cos(e1) + K_x e2`, `omega = omega_d + K_theta e1 + v_d K_y e3 sc(e1)`,
//! with `sc(e1) = sin(e1)/e1`.
//!
//! As printed in the paper (option [`Maghenem::as_printed`]):
//! `omega = omega_d + K_theta e1 + v_d K_y e2 phi(e1)`, `phi(e1) = sin(e1)/4 e1`, read as
//! `phi(e1) = sin(e1) e1 / 4`. See docs/paper-notes.md, eq. (30), for why this is a typo.

use super::{Context, StatelessLaw};
use crate::math::{cos, sin, sinc};
use crate::plant::Input;

/// Controller (30).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct Maghenem {
    /// `K_x`.
    pub kx: f64,
    /// `K_y`.
    pub ky: f64,
    /// `K_theta`.
    pub ktheta: f64,
    /// Use the law exactly as printed (with `e2` and `sin(e1) e1 / 4`).
    #[cfg_attr(feature = "serde", serde(default))]
    pub as_printed: bool,
}

impl Maghenem {
    /// The paper's gains `K_x = K_y = K_theta = 4`, standard law.
    pub fn paper() -> Self {
        Self {
            kx: crate::paper::C30_GAIN,
            ky: crate::paper::C30_GAIN,
            ktheta: crate::paper::C30_GAIN,
            as_printed: false,
        }
    }

    /// Check the gains: `K_x, K_y, K_theta > 0`.
    pub fn validate(&self) -> Result<(), crate::param::InvalidParam> {
        crate::param::positive(&[("kx", self.kx), ("ky", self.ky), ("ktheta", self.ktheta)])
    }
}

impl StatelessLaw for Maghenem {
    /// The control law (30) at one instant.
    #[inline]
    fn law(&self, ctx: &Context) -> Input {
        let (e, r) = (&ctx.e, &ctx.r);
        let v = r.v_d * cos(e[0]) + self.kx * e[1];
        let lateral = if self.as_printed {
            e[1] * sin(e[0]) * e[0] / 4.0
        } else {
            e[2] * sinc(e[0])
        };
        let omega = r.omega_d + self.ktheta * e[0] + r.v_d * self.ky * lateral;
        Input::new(v, omega)
    }
}
