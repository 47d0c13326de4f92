//! Tracking by approximate linearisation of the error dynamics about `e = 0`, the textbook
//! controller (Siciliano, Sciavicco, Villani and Oriolo, *Robotics: Modelling, Planning and
//! Control*, Ch. 11, trajectory tracking; the comparison baseline of the MATLAB project
//! `fosm_control_pertubed_unicycle`, which uses constant gains).
//!
//! In this crate's error coordinates (4) (`e1` heading, `e2` longitudinal, `e3` lateral):
//!
//! `v = v_d cos(e1) + k_x e2`, `omega = omega_d + k_y e3 + k_theta e1`.
//!
//! Linearising eq. (5) (with `d = 0`) about `e = 0` gives, in the order `(e2, e3, e1)`,
//! `e' = A e` with `A = [[-k_x, omega_d, 0], [-omega_d, 0, v_d], [0, -k_y, -k_theta]]`, whose
//! characteristic polynomial is `(l + k_x)(l^2 + k_theta l + v_d k_y) + omega_d^2 (l + k_theta)`.
//! The gain schedule ([`ApproxLinGains::Scheduled`])
//!
//! `k_x = k_theta = 2 zeta a`, `k_y = (a^2 - omega_d^2) / v_d`,
//!
//! turns it into `(l + 2 zeta a)(l^2 + 2 zeta a l + a^2)`: frozen-time poles at `-2 zeta a` and
//! `-zeta a +- i a sqrt(1 - zeta^2)`, for `0 < zeta < 1` and `a > max |omega_d|` (so `k_y > 0`).

use super::{Context, StatelessLaw};
use crate::math::cos;
use crate::param::{positive, InvalidParam};
use crate::plant::Input;
use crate::reference::RefSample;

/// How the gains of [`ApproxLin`] are chosen (in a configuration file: a table `scheduled` or
/// `constant`).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(rename_all = "snake_case", deny_unknown_fields)
)]
pub enum ApproxLinGains {
    /// The textbook schedule `k_x = k_theta = 2 zeta a`, `k_y = (a^2 - omega_d^2) / v_d`,
    /// re-evaluated at every sample.
    Scheduled {
        /// Damping `0 < zeta < 1` of the complex pole pair.
        zeta: f64,
        /// Natural frequency `a > max |omega_d|`, rad/s.
        a: f64,
    },
    /// Constant gains.
    Constant {
        /// `k_x > 0`, 1/s.
        kx: f64,
        /// `k_y > 0`, 1/(m s).
        ky: f64,
        /// `k_theta > 0`, 1/s.
        ktheta: f64,
    },
}

/// The approximate-linearisation tracking controller.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct ApproxLin {
    /// The gains.
    pub gains: ApproxLinGains,
}

impl Default for ApproxLin {
    /// The schedule with `zeta = 0.7` and `a = 4` rad/s (above the paper reference's
    /// `max |omega_d| = 1.2211` rad/s; on it `k_y <= a^2 / v_min = 110`, the size of the
    /// MATLAB project's constant `k_y = 100`). With `a = 2` the paper's disturbances leave
    /// max |e| = 0.24 m over [10, 60] s, with `a = 4` 0.16 m (docs/paper-notes.md).
    fn default() -> Self {
        Self {
            gains: ApproxLinGains::Scheduled { zeta: 0.7, a: 4.0 },
        }
    }
}

impl ApproxLin {
    /// The gains `(k_x, k_y, k_theta)` at the reference sample `r` (the schedule needs
    /// `v_d > 0`, Assumption 2).
    #[inline]
    pub fn gains_at(&self, r: &RefSample) -> (f64, f64, f64) {
        match self.gains {
            ApproxLinGains::Scheduled { zeta, a } => {
                let k = 2.0 * zeta * a;
                (k, (a * a - r.omega_d * r.omega_d) / r.v_d, k)
            }
            ApproxLinGains::Constant { kx, ky, ktheta } => (kx, ky, ktheta),
        }
    }

    /// Check the parameters on their own: for the schedule `0 < zeta < 1` and `a > 0`, for
    /// constant gains `k_x, k_y, k_theta > 0`. The schedule also needs `a > max |omega_d|`:
    /// see [`Self::validate_for_reference`].
    pub fn validate(&self) -> Result<(), InvalidParam> {
        match self.gains {
            ApproxLinGains::Scheduled { zeta, a } => {
                if !(zeta > 0.0 && zeta < 1.0) {
                    return Err(InvalidParam {
                        field: "zeta",
                        rule: "must be in (0, 1)",
                    });
                }
                positive_finite(&[("a", a)])
            }
            ApproxLinGains::Constant { kx, ky, ktheta } => {
                positive_finite(&[("kx", kx), ("ky", ky), ("ktheta", ktheta)])
            }
        }
    }

    /// [`Self::validate`], and for the schedule `a > omega_max`, where `omega_max` bounds
    /// `|omega_d|` over the horizon (so that `k_y > 0` throughout).
    pub fn validate_for_reference(&self, omega_max: f64) -> Result<(), InvalidParam> {
        self.validate()?;
        match self.gains {
            ApproxLinGains::Scheduled { a, .. } if !(a > omega_max) => Err(InvalidParam {
                field: "a",
                rule: "must be > max |omega_d| of the reference (so that k_y > 0)",
            }),
            _ => Ok(()),
        }
    }
}

/// Every value `> 0` and finite, else the first offender.
fn positive_finite(values: &[(&'static str, f64)]) -> Result<(), InvalidParam> {
    positive(values)?;
    match values.iter().find(|(_, v)| !v.is_finite()) {
        Some((field, _)) => Err(InvalidParam {
            field,
            rule: "must be finite",
        }),
        None => Ok(()),
    }
}

impl StatelessLaw for ApproxLin {
    /// The control law at one instant: `v = v_d cos(e1) + k_x e2`,
    /// `omega = omega_d + k_y e3 + k_theta e1`.
    #[inline]
    fn law(&self, ctx: &Context) -> Input {
        let (e, r) = (&ctx.e, &ctx.r);
        let (kx, ky, ktheta) = self.gains_at(r);
        Input::new(
            r.v_d * cos(e[0]) + kx * e[1],
            r.omega_d + ky * e[2] + ktheta * e[0],
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_rule_names_its_field() {
        assert_eq!(ApproxLin::default().validate_for_reference(1.2211), Ok(()));
        let s = |zeta, a| ApproxLin {
            gains: ApproxLinGains::Scheduled { zeta, a },
        };
        let c = |kx, ky, ktheta| ApproxLin {
            gains: ApproxLinGains::Constant { kx, ky, ktheta },
        };
        assert_eq!(s(1.0, 2.0).validate().unwrap_err().field, "zeta");
        assert_eq!(s(0.0, 2.0).validate().unwrap_err().field, "zeta");
        assert_eq!(s(0.5, 0.0).validate().unwrap_err().field, "a");
        assert_eq!(s(0.5, f64::INFINITY).validate().unwrap_err().field, "a");
        assert_eq!(
            s(0.5, 1.0).validate_for_reference(1.2).unwrap_err().field,
            "a"
        );
        assert_eq!(
            s(0.5, 1.2).validate_for_reference(1.2).unwrap_err().field,
            "a"
        );
        assert!(s(0.5, 1.3).validate_for_reference(1.2).is_ok());
        assert_eq!(c(0.0, 1.0, 1.0).validate().unwrap_err().field, "kx");
        assert_eq!(c(1.0, -1.0, 1.0).validate().unwrap_err().field, "ky");
        assert_eq!(
            c(1.0, 1.0, f64::NAN).validate().unwrap_err().field,
            "ktheta"
        );
        assert_eq!(
            c(1.0, f64::INFINITY, 1.0).validate().unwrap_err().field,
            "ky"
        );
        // Constant gains do not depend on the reference.
        assert!(c(10.0, 100.0, 10.0).validate_for_reference(50.0).is_ok());
    }
}
