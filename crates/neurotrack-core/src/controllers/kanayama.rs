//! Kanayama, Kimura, Miyazaki and Noguchi, "A stable tracking control method for an autonomous
//! mobile robot", ICRA 1990.
//!
//! In this crate's error coordinates (4) (`e1` heading, `e2` longitudinal, `e3` lateral error):
//! `v = v_d cos(e1) + K_x e2`, `omega = omega_d + v_d (K_y e3 + K_theta sin(e1))`.

use super::{Context, StatelessLaw};
use crate::math::{cos, sin};
use crate::plant::Input;

/// Kanayama's 1990 tracking law.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct Kanayama {
    /// `K_x`, 1/s.
    pub kx: f64,
    /// `K_y`, 1/m^2.
    pub ky: f64,
    /// `K_theta`, 1/m.
    pub ktheta: f64,
}

impl Default for Kanayama {
    /// Gains giving a critically damped lateral loop (`K_theta = 2 sqrt(K_y)`).
    fn default() -> Self {
        Self {
            kx: 4.0,
            ky: 16.0,
            ktheta: 8.0,
        }
    }
}

impl StatelessLaw for Kanayama {
    /// `v = v_d cos(e1) + K_x e2`, `omega = omega_d + v_d (K_y e3 + K_theta sin(e1))`.
    #[inline]
    fn law(&self, ctx: &Context) -> Input {
        let (e, r) = (&ctx.e, &ctx.r);
        let v = r.v_d * cos(e[0]) + self.kx * e[1];
        let omega = r.omega_d + r.v_d * (self.ky * e[2] + self.ktheta * sin(e[0]));
        Input::new(v, omega)
    }
}

impl Kanayama {
    /// Check the gains: `K_x, K_y, K_theta > 0`.
    pub fn validate(&self) -> Result<(), crate::param::InvalidParam> {
        crate::param::positive(&[("kx", self.kx), ("ky", self.ky), ("ktheta", self.ktheta)])
    }
}
