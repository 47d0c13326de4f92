//! The reference model, eq. (3), and reference trajectories of Sec. IV.
//!
//! A reference is a parametric curve `(x_d(t), y_d(t))` with analytic first and second
//! derivatives. From them (Sec. IV):
//! `v_d = sqrt(x_d'^2 + y_d'^2)`, `omega_d = (x_d' y_d'' - y_d' x_d'') / (x_d'^2 + y_d'^2)`,
//! and `theta_d(t) = theta_d(0) + int_0^t omega_d`, with `theta_d(0)` the tangent angle
//! `atan2(y_d'(0), x_d'(0))` (see docs/paper-notes.md, eq. (3)).

use crate::math::{atan2, cos, sin, sqrt};
use nalgebra::Vector2;

/// Position and its first two time derivatives of a reference curve at one instant.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct CurvePoint {
    /// `(x_d, y_d)`, m.
    pub p: Vector2<f64>,
    /// `(x_d', y_d')`, m/s.
    pub dp: Vector2<f64>,
    /// `(x_d'', y_d'')`, m/s^2.
    pub ddp: Vector2<f64>,
}

impl CurvePoint {
    /// `v_d = sqrt(x_d'^2 + y_d'^2)` (Sec. IV).
    #[inline]
    pub fn v_d(&self) -> f64 {
        sqrt(self.dp.norm_squared())
    }

    /// `omega_d = (x_d' y_d'' - y_d' x_d'') / (x_d'^2 + y_d'^2)` (Sec. IV).
    #[inline]
    pub fn omega_d(&self) -> f64 {
        (self.dp[0] * self.ddp[1] - self.dp[1] * self.ddp[0]) / self.dp.norm_squared()
    }

    /// Tangent angle `atan2(y_d', x_d')`, wrapped to `(-pi, pi]`.
    #[inline]
    pub fn tangent_angle(&self) -> f64 {
        atan2(self.dp[1], self.dp[0])
    }
}

/// A reference sample as the controllers see it: eq. (3)'s state and inputs at one instant.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct RefSample {
    /// Desired `x_d`, m.
    pub x_d: f64,
    /// Desired `y_d`, m.
    pub y_d: f64,
    /// Desired heading `theta_d`, rad (continuous, not wrapped).
    pub theta_d: f64,
    /// Desired linear velocity `v_d`, m/s.
    pub v_d: f64,
    /// Desired angular velocity `omega_d`, rad/s.
    pub omega_d: f64,
}

/// A reference trajectory of eq. (3): a smooth parametric curve in time.
pub trait Path {
    /// Position and derivatives at time `t`.
    fn eval(&self, t: f64) -> CurvePoint;

    /// `theta_d(0)`: the tangent angle at `t = 0`.
    fn theta_d0(&self) -> f64 {
        self.eval(0.0).tangent_angle()
    }
}

/// The paper's reference (Sec. IV) generalised: `x_d = c_x + a_x cos(w0 t)`,
/// `y_d = c_y + a_y sin(2 w0 t)` (a Lissajous figure-eight). The paper uses `a_x = a_y = 1`,
/// `c = 0`, `w0 = 0.2094`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lissajous {
    /// Base angular frequency `w0`, rad/s.
    pub w0: f64,
    /// Amplitude along x, m.
    pub a_x: f64,
    /// Amplitude along y, m.
    pub a_y: f64,
    /// Centre, m.
    pub center: Vector2<f64>,
}

impl Lissajous {
    /// The paper's lemniscate `x_d = cos(w0 t)`, `y_d = sin(2 w0 t)`, `w0 = 0.2094`.
    pub fn paper() -> Self {
        Self {
            w0: crate::paper::W0,
            a_x: 1.0,
            a_y: 1.0,
            center: Vector2::zeros(),
        }
    }
}

impl Path for Lissajous {
    #[inline]
    fn eval(&self, t: f64) -> CurvePoint {
        let (w, w2) = (self.w0, 2.0 * self.w0);
        let (s1, c1) = (sin(w * t), cos(w * t));
        let (s2, c2) = (sin(w2 * t), cos(w2 * t));
        CurvePoint {
            p: Vector2::new(
                self.center[0] + self.a_x * c1,
                self.center[1] + self.a_y * s2,
            ),
            dp: Vector2::new(-self.a_x * w * s1, self.a_y * w2 * c2),
            ddp: Vector2::new(-self.a_x * w * w * c1, -self.a_y * w2 * w2 * s2),
        }
    }
}

/// A circle `x_d = c_x + r cos(W t + phi)`, `y_d = c_y + r sin(W t + phi)`; `W > 0` runs
/// counter-clockwise.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Circle {
    /// Radius, m.
    pub radius: f64,
    /// Angular rate `W` along the circle, rad/s (non-zero).
    pub rate: f64,
    /// Initial phase, rad.
    pub phase: f64,
    /// Centre, m.
    pub center: Vector2<f64>,
}

impl Path for Circle {
    #[inline]
    fn eval(&self, t: f64) -> CurvePoint {
        let a = self.rate * t + self.phase;
        let (s, c) = (sin(a), cos(a));
        let (r, w) = (self.radius, self.rate);
        CurvePoint {
            p: Vector2::new(self.center[0] + r * c, self.center[1] + r * s),
            dp: Vector2::new(-r * w * s, r * w * c),
            ddp: Vector2::new(-r * w * w * c, -r * w * w * s),
        }
    }
}

/// A straight line at constant speed: `p_d = p_0 + v t (cos psi, sin psi)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Line {
    /// Start point, m.
    pub start: Vector2<f64>,
    /// Speed, m/s (> 0).
    pub speed: f64,
    /// Heading `psi`, rad.
    pub heading: f64,
}

impl Path for Line {
    #[inline]
    fn eval(&self, t: f64) -> CurvePoint {
        let u = Vector2::new(cos(self.heading), sin(self.heading));
        CurvePoint {
            p: self.start + u * (self.speed * t),
            dp: u * self.speed,
            ddp: Vector2::zeros(),
        }
    }
}

/// A sinusoidal path `y = A sin(k x)` travelled with `x_d = x_0 + u t`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SinePath {
    /// Amplitude `A`, m.
    pub amplitude: f64,
    /// Spatial wave number `k`, rad/m.
    pub wavenumber: f64,
    /// Forward speed along x, `u`, m/s (> 0).
    pub speed_x: f64,
    /// Start point `(x_0, y_0)`, m.
    pub start: Vector2<f64>,
}

impl Path for SinePath {
    #[inline]
    fn eval(&self, t: f64) -> CurvePoint {
        let (a, k, u) = (self.amplitude, self.wavenumber, self.speed_x);
        let x = u * t;
        let (s, c) = (sin(k * x), cos(k * x));
        CurvePoint {
            p: Vector2::new(self.start[0] + x, self.start[1] + a * s),
            dp: Vector2::new(u, a * k * u * c),
            ddp: Vector2::new(0.0, -a * k * k * u * u * s),
        }
    }
}

/// Every analytic reference of the core, for runtime selection without dynamic dispatch.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Curve {
    /// See [`Lissajous`].
    Lissajous(Lissajous),
    /// See [`Circle`].
    Circle(Circle),
    /// See [`Line`].
    Line(Line),
    /// See [`SinePath`].
    Sine(SinePath),
}

impl Path for Curve {
    #[inline]
    fn eval(&self, t: f64) -> CurvePoint {
        match self {
            Curve::Lissajous(c) => c.eval(t),
            Curve::Circle(c) => c.eval(t),
            Curve::Line(c) => c.eval(t),
            Curve::Sine(c) => c.eval(t),
        }
    }
}

impl<P: Path + ?Sized> Path for &P {
    fn eval(&self, t: f64) -> CurvePoint {
        (**self).eval(t)
    }
}

/// Scan `v_d` over `[0, horizon]` every `step` seconds and return its minimum and maximum, and
/// the maximum of `|omega_d|`: `(v_min, t_at_v_min, v_max, omega_max)`.
///
/// A velocity that reverses between two grid points (`(x_d', y_d')` at consecutive points with a
/// negative dot product) passed through or near zero: it is reported as `v_min = 0` at the first
/// of the two points, so Assumption 2 fails even when the zero falls between samples.
pub fn scan_velocities<P: Path + ?Sized>(
    path: &P,
    horizon: f64,
    step: f64,
) -> (f64, f64, f64, f64) {
    let n = libm::ceil(horizon / step) as usize;
    let (mut vmin, mut tmin, mut vmax, mut wmax) = (f64::INFINITY, 0.0, 0.0f64, 0.0f64);
    let mut prev: Option<(f64, Vector2<f64>)> = None;
    for k in 0..=n {
        let t = (k as f64 * step).min(horizon);
        let c = path.eval(t);
        let mut v = c.v_d();
        let mut tv = t;
        if let Some((t0, dp0)) = prev {
            if dp0.dot(&c.dp) < 0.0 && vmin > 0.0 {
                v = 0.0;
                tv = t0;
            }
        }
        prev = Some((t, c.dp));
        if v < vmin || v.is_nan() {
            vmin = v;
            tmin = tv;
        }
        vmax = vmax.max(v);
        if v > 0.0 {
            wmax = wmax.max(c.omega_d().abs());
        }
    }
    (vmin, tmin, vmax, wmax)
}

/// The most tangent-angle evaluations [`continuous_theta_d`] makes before it gives up.
pub const MAX_HEADING_EVALS: usize = 100_000_000;

/// `theta_d(t) = theta_d(0) + int_0^t omega_d` (eq. (3)), the continuous heading the simulator
/// integrates, evaluated without integrating: the tangent angle at `t` ([`CurvePoint::tangent_angle`])
/// on the branch reached by following it from `theta_d(0)` ([`Path::theta_d0`]).
///
/// The tangent is followed in steps of at most 0.1 s, each halved (down to 1e-9 s) until it turns
/// the tangent by less than `pi/8` and `|omega_d| h < pi/8` holds at its start, so no turn of
/// `2 pi` can hide between two samples of a smooth curve; the result is the wrapped tangent angle
/// at `t` plus a whole number of turns (exact to the rounding of `atan2`, where the integral
/// would carry the integrator's error). `t < 0` follows the curve backwards. `None` when
/// [`MAX_HEADING_EVALS`] evaluations do not reach `t` or a value is not finite (a curve whose
/// velocity vanishes, which Assumption 2 excludes).
pub fn continuous_theta_d<P: Path + ?Sized>(path: &P, t: f64) -> Option<f64> {
    const H_MAX: f64 = 0.1;
    const H_MIN: f64 = 1e-9;
    const TURN: f64 = core::f64::consts::PI / 8.0;
    if !t.is_finite() {
        return None;
    }
    let dir = if t < 0.0 { -1.0 } else { 1.0 };
    let mut s = 0.0f64;
    let start = path.eval(0.0);
    let mut angle = path.theta_d0();
    let mut omega = start.omega_d();
    // The wrapped tangent angle at the last point reached (at `t` when the loop ends).
    let mut at_s = start.tangent_angle();
    let mut h = H_MAX;
    let mut evals = 1usize;
    while dir * (t - s) > 0.0 {
        if evals >= MAX_HEADING_EVALS || !angle.is_finite() {
            return None;
        }
        let step = h.min(dir * (t - s));
        if omega.abs() * step > TURN && h > H_MIN {
            h = (h * 0.5).max(H_MIN);
            continue;
        }
        let s_next = if step == dir * (t - s) {
            t
        } else {
            s + dir * step
        };
        let c = path.eval(s_next);
        evals += 1;
        let tangent = c.tangent_angle();
        let turn = crate::math::wrap_angle(tangent - crate::math::wrap_angle(angle));
        if turn.abs() > TURN && h > H_MIN {
            h = (h * 0.5).max(H_MIN);
            continue;
        }
        angle += turn;
        omega = c.omega_d();
        at_s = tangent;
        s = s_next;
        if turn.abs() < TURN / 4.0 {
            h = (h * 2.0).min(H_MAX);
        }
    }
    // The tangent angle at `t` itself (bit for bit the wrapped one), on the branch reached.
    let k = libm::round((angle - at_s) / core::f64::consts::TAU);
    Some(at_s + k * core::f64::consts::TAU).filter(|a| a.is_finite())
}

/// Sample a reference at `t` given the integrated `theta_d` (eq. (3)).
#[inline]
pub fn sample<P: Path + ?Sized>(path: &P, t: f64, theta_d: f64) -> RefSample {
    let c = path.eval(t);
    RefSample {
        x_d: c.p[0],
        y_d: c.p[1],
        theta_d,
        v_d: c.v_d(),
        omega_d: c.omega_d(),
    }
}
