//! Regulated Pure Pursuit as in Nav2 (`nav2_regulated_pure_pursuit_controller`): S. Macenski,
//! S. Singh, F. Martin, J. Gines, "Regulated Pure Pursuit for Robot Path Tracking", Autonomous
//! Robots, 2023 (arXiv:2305.20026), a practitioners' baseline, not in the paper.
//!
//! At each sample, on the reference's path:
//! 1. the robot's progress: the path point closest to the measured position, searched ahead of
//!    the last one (Nav2 prunes its path to the closest pose);
//! 2. the lookahead distance `L`: `lookahead_dist`, or with `velocity_scaled_lookahead`,
//!    `clamp(|v| lookahead_time, min_lookahead_dist, max_lookahead_dist)` on the last command;
//! 3. the carrot: the first path point ahead of the closest one at distance `L` from the robot
//!    (Nav2 interpolates onto the circle of radius `L`; here bisection on `|p(tau) - q| = L`), in the
//!    robot's frame `(x_l, y_l)`, and the curvature `kappa = 2 y_l / (x_l^2 + y_l^2)`;
//! 4. rotate to heading: when the carrot is more than `rotate_to_heading_min_angle` off the
//!    heading, `v = 0` and `omega = +-rotate_to_heading_angular_vel`;
//! 5. otherwise the speed, regulated: Nav2's `desired_linear_vel` is here the reference's speed
//!    plus a pull on the along-track error (`v_d + k_along e_along`, a tracking choice: Nav2
//!    follows a path at its own pace; `k_along = 0` is that), capped at `desired_linear_vel`,
//!    scaled by the curvature heuristic `R / r_min` when the carrot's radius `R = 1 / |kappa|` is
//!    below `regulated_linear_scaling_min_radius`, and at least
//!    `regulated_linear_scaling_min_speed`; and `omega = v kappa`.
//!
//! Nav2's cost (obstacle-proximity) heuristic has no costmap here, and its approach-to-goal
//! scaling no goal: the references run for the whole horizon.

use super::{Context, Controller, Fault};
use crate::math::{atan2, sin_cos, sqrt};
use crate::plant::Input;
use crate::reference::Path;

/// The parameters, with Nav2's names and defaults (but `regulated_linear_scaling_min_speed`,
/// see [`RppParams::default`]).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields, default))]
pub struct RppParams {
    /// The largest linear velocity commanded, m/s (Nav2 0.5; here none by default: the
    /// reference's speed sets the pace and a `[robot]` its limits).
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub desired_linear_vel: Option<f64>,
    /// The lookahead distance when it is not velocity-scaled, m (Nav2 0.6).
    pub lookahead_dist: f64,
    /// The smallest velocity-scaled lookahead, m (Nav2 0.3).
    pub min_lookahead_dist: f64,
    /// The largest velocity-scaled lookahead, m (Nav2 0.9).
    pub max_lookahead_dist: f64,
    /// The time the velocity-scaled lookahead projects the speed, s (Nav2 1.5).
    pub lookahead_time: f64,
    /// Scale the lookahead by the speed (Nav2 `use_velocity_scaled_lookahead_dist`, false).
    pub velocity_scaled_lookahead: bool,
    /// Below this carrot radius the speed is scaled down, m (Nav2 0.9; 0: no regulation).
    pub regulated_linear_scaling_min_radius: f64,
    /// The smallest regulated speed, m/s (Nav2 0.25; here 0, see [`RppParams::default`]).
    pub regulated_linear_scaling_min_speed: f64,
    /// Rotate in place when the carrot is more than this off the heading, rad (Nav2 0.785;
    /// `pi` or more: never).
    pub rotate_to_heading_min_angle: f64,
    /// The angular velocity of a rotation in place, rad/s (Nav2 1.8).
    pub rotate_to_heading_angular_vel: f64,
    /// The pull on the along-track error, 1/s (not Nav2's: 0 follows the path at `v_d`).
    pub k_along: f64,
}

impl Default for RppParams {
    /// Nav2's defaults, but two: `desired_linear_vel` is none (the reference sets the pace)
    /// and `regulated_linear_scaling_min_speed` is 0, since Nav2's 0.25 m/s is half its own 0.5
    /// m/s cruise and would drive a slow reference's robot faster than the reference; and
    /// `k_along = 1`.
    fn default() -> Self {
        Self {
            desired_linear_vel: None,
            lookahead_dist: 0.6,
            min_lookahead_dist: 0.3,
            max_lookahead_dist: 0.9,
            lookahead_time: 1.5,
            velocity_scaled_lookahead: false,
            regulated_linear_scaling_min_radius: 0.9,
            regulated_linear_scaling_min_speed: 0.0,
            rotate_to_heading_min_angle: 0.785,
            rotate_to_heading_angular_vel: 1.8,
            k_along: 1.0,
        }
    }
}

impl RppParams {
    /// Check the parameters: lookaheads `> 0` with `min <= max`, `lookahead_time > 0`,
    /// `desired_linear_vel > 0`, the regulation's radius and speed and `k_along` `>= 0`, the
    /// rotation's angle `> 0` and velocity `> 0`.
    pub fn validate(&self) -> Result<(), crate::param::InvalidParam> {
        if let Some(v) = self.desired_linear_vel {
            crate::param::positive(&[("desired_linear_vel", v)])?;
        }
        crate::param::positive(&[
            ("lookahead_dist", self.lookahead_dist),
            ("min_lookahead_dist", self.min_lookahead_dist),
            ("max_lookahead_dist", self.max_lookahead_dist),
            ("lookahead_time", self.lookahead_time),
            (
                "rotate_to_heading_min_angle",
                self.rotate_to_heading_min_angle,
            ),
            (
                "rotate_to_heading_angular_vel",
                self.rotate_to_heading_angular_vel,
            ),
        ])?;
        for (field, x) in [
            (
                "regulated_linear_scaling_min_radius",
                self.regulated_linear_scaling_min_radius,
            ),
            (
                "regulated_linear_scaling_min_speed",
                self.regulated_linear_scaling_min_speed,
            ),
            ("k_along", self.k_along),
        ] {
            if !(x >= 0.0 && x.is_finite()) {
                return Err(crate::param::InvalidParam {
                    field,
                    rule: "must be a finite number >= 0",
                });
            }
        }
        if !(self.min_lookahead_dist <= self.max_lookahead_dist) {
            return Err(crate::param::InvalidParam {
                field: "min_lookahead_dist",
                rule: "must be <= max_lookahead_dist",
            });
        }
        Ok(())
    }
}

/// Points of the forward scans (closest point, carrot) and bisection steps of the carrot.
const SCAN: usize = 48;
const BISECTIONS: usize = 40;
/// Gauss-Newton steps that refine the closest point.
const REFINE: usize = 3;
/// Regulated Pure Pursuit on the path `P` (the reference's own).
#[derive(Clone, Debug)]
pub struct Rpp<P> {
    /// The parameters.
    pub params: RppParams,
    path: P,
    /// The reference time of the robot's progress (closest point), s.
    progress: f64,
    /// The last command's linear velocity (for the velocity-scaled lookahead).
    last_v: f64,
}

/// What one sample of [`Rpp`] found.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RppStep {
    /// The command.
    pub input: Input,
    /// The closest point's reference time, s.
    pub progress: f64,
    /// The lookahead distance, m.
    pub lookahead: f64,
    /// The carrot in the robot's frame, m.
    pub carrot: (f64, f64),
    /// The carrot's curvature, 1/m.
    pub curvature: f64,
}

impl<P: Path> Rpp<P> {
    /// RPP on `path` with `params`.
    pub fn new(params: RppParams, path: P) -> Self {
        Self {
            params,
            path,
            progress: 0.0,
            last_v: 0.0,
        }
    }

    /// `|p(tau) - q|` and the path's speed at `tau`.
    fn distance(&self, tau: f64, q: (f64, f64)) -> (f64, f64) {
        let c = self.path.eval(tau);
        let (dx, dy) = (c.p[0] - q.0, c.p[1] - q.1);
        (sqrt(dx * dx + dy * dy), c.v_d())
    }

    /// The path's time that covers `dist` metres from `tau` at its speed there (at least one
    /// step of the scan).
    fn time_for(&self, tau: f64, dist: f64) -> f64 {
        let (_, speed) = self.distance(tau, (0.0, 0.0));
        dist / speed.max(1e-6)
    }

    /// The closest point's reference time ahead of `from` (Nav2 prunes the path behind the
    /// robot): the nearest of [`SCAN`] points over the path ahead, as far as the robot's
    /// distance to `from` plus twice the lookahead (at least 1 m), refined by Gauss-Newton on
    /// `|p(tau) - q|^2` (steps `-(p - q).p' / |p'|^2`, kept ahead of `from`).
    fn closest(&self, from: f64, q: (f64, f64), l: f64) -> f64 {
        let (d0, _) = self.distance(from, q);
        let window = self.time_for(from, d0 + (2.0 * l).max(1.0));
        let mut best = (d0, from);
        for k in 1..=SCAN {
            let tau = from + window * k as f64 / SCAN as f64;
            let (d, _) = self.distance(tau, q);
            if d < best.0 {
                best = (d, tau);
            }
        }
        let mut tau = best.1;
        for _ in 0..REFINE {
            let c = self.path.eval(tau);
            let (dx, dy) = (c.p[0] - q.0, c.p[1] - q.1);
            let speed2 = c.dp.norm_squared();
            if !(speed2 > 0.0) {
                break;
            }
            tau = (tau - (dx * c.dp[0] + dy * c.dp[1]) / speed2).max(from);
        }
        tau
    }

    /// The carrot's reference time: the first point after `from` at distance `l` from `q`
    /// (the first scan point at `l` or more, over steps of `l / 8` of path, then bisection on
    /// `|p(tau) - q| = l`); the scan's last point when none is that far.
    fn carrot_time(&self, from: f64, q: (f64, f64), l: f64) -> f64 {
        let step = self.time_for(from, l / 8.0);
        let mut lo = from;
        for k in 1..=SCAN {
            let hi = from + step * k as f64;
            if self.distance(hi, q).0 >= l {
                let mut hi = hi;
                for _ in 0..BISECTIONS {
                    let mid = 0.5 * (lo + hi);
                    if self.distance(mid, q).0 >= l {
                        hi = mid;
                    } else {
                        lo = mid;
                    }
                }
                return hi;
            }
            lo = hi;
        }
        lo
    }

    /// One sample at `ctx`, and what it found (the law; [`Controller::sample`] runs it).
    pub fn step(&mut self, ctx: &Context) -> RppStep {
        let p = &self.params;
        let q = (ctx.pose.x, ctx.pose.y);
        let lookahead = if p.velocity_scaled_lookahead {
            (self.last_v.abs() * p.lookahead_time).clamp(p.min_lookahead_dist, p.max_lookahead_dist)
        } else {
            p.lookahead_dist
        };
        let progress = self.closest(self.progress, q, lookahead);
        let c = self.path.eval(self.carrot_time(progress, q, lookahead));
        let (dx, dy) = (c.p[0] - q.0, c.p[1] - q.1);
        let (s, co) = sin_cos(ctx.pose.theta);
        let (xl, yl) = (co * dx + s * dy, co * dy - s * dx);
        let curvature = 2.0 * yl / (xl * xl + yl * yl);
        let angle = atan2(yl, xl);
        let input = if angle.abs() > p.rotate_to_heading_min_angle {
            let w = p.rotate_to_heading_angular_vel;
            Input {
                v: 0.0,
                omega: if angle > 0.0 { w } else { -w },
            }
        } else {
            // Along-track error of the robot behind the reference sample, in its frame.
            let (sd, cd) = sin_cos(ctx.r.theta_d);
            let e_along = cd * (ctx.r.x_d - q.0) + sd * (ctx.r.y_d - q.1);
            let mut v = ctx.r.v_d + p.k_along * e_along;
            if let Some(cap) = p.desired_linear_vel {
                v = v.min(cap);
            }
            let radius = 1.0 / curvature.abs();
            let r_min = p.regulated_linear_scaling_min_radius;
            if radius < r_min {
                v *= radius / r_min;
            }
            v = v.max(p.regulated_linear_scaling_min_speed);
            Input {
                v,
                omega: v * curvature,
            }
        };
        self.progress = progress;
        self.last_v = input.v;
        RppStep {
            input,
            progress,
            lookahead,
            carrot: (xl, yl),
            curvature,
        }
    }
}

impl<P: Path> Controller for Rpp<P> {
    type State = ();
    type Hold = ();

    fn init(&mut self, ctx: &Context) -> Result<(), Fault> {
        self.progress = ctx.t;
        self.last_v = ctx.r.v_d;
        Ok(())
    }

    fn sample(&mut self, ctx: &Context, _: &()) -> Result<(Input, ()), Fault> {
        let u = self.step(ctx).input;
        if u.v.is_finite() && u.omega.is_finite() {
            Ok((u, ()))
        } else {
            Err(Fault::NonFinite)
        }
    }

    fn rate(&self, _: &Context, _: &(), _: &(), _: &Input) -> Result<(), Fault> {
        Ok(())
    }
}
