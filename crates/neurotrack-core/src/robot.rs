//! The robot between the controller and the plant: a control period, a command delay, actuator
//! limits (stated as ros2_controllers' `diff_drive_controller` states them) and a quantised pose.
//!
//! Without a [`Robot`] the controller is sampled at every integration step `dt`, its command is
//! applied at once and unbounded, and its internal states are integrated with the plant on the
//! measured pose at every RK4 stage: the paper's continuous-time setting. With a [`Robot`]:
//!
//! - the controller samples the (quantised) measured pose every `period` steps and its command is
//!   held in between; its internal states are integrated with the plant on the measurement at
//!   every integration stage, as without a robot (a fast estimator behind a slow command), or,
//!   with `held_measurement`, on the measurement of its last sample (everything at the control
//!   rate). A robot that sets nothing (period 1, no delay, no limit) is no robot, bit for bit;
//! - the command computed at `t_k` reaches the wheels at `t_k + delay`; before the first command
//!   arrives the robot stands still (`v = omega = 0`);
//! - a command is limited when it reaches the wheels, in this order: `|v| <= v_max`,
//!   `|omega| <= omega_max`; then the change from the command on the wheels,
//!   `|dv| <= a_max T` and `|d omega| <= alpha_max T` with `T` the time since that command was
//!   applied; then the wheel speeds `w = (v +- omega b / 2) / r` (`b` the track width, `r` the
//!   wheel radius): when `max |w|` exceeds `wheel_speed_max`, both `v` and `omega` are scaled by
//!   the same factor, which keeps the turning radius `v / omega`, and likewise when the largest
//!   change of a wheel speed exceeds `wheel_accel_max T`, the change of both is scaled;
//! - the internal states of the laws that have them (the ISM integral, the identifier,
//!   super-twisting's integrators) are driven by the command on the wheels ([`StatesInput::Applied`],
//!   the default, as anti-windup does) or by the command the controller computed
//!   ([`StatesInput::Computed`]).

use crate::math::{Real, TOINT};
use crate::plant::{LaneInput, LanePose};

/// The largest number of commands in flight between the controller and the wheels: a delay of at
/// most `MAX_IN_FLIGHT - 1` control periods.
pub const MAX_IN_FLIGHT: usize = 64;

/// Which command drives the controller's internal states.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum StatesInput {
    /// The command on the wheels, after the delay and the limits (anti-windup).
    #[default]
    Applied,
    /// The command the controller computed, before the delay and the limits.
    Computed,
}

/// Wheel geometry and limits of a differential-drive robot.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Wheels {
    /// Wheel radius `r`, m.
    pub radius: f64,
    /// Track width `b` (distance between the wheels), m.
    pub track: f64,
    /// Largest wheel speed, rad/s (infinite: none).
    pub speed_max: f64,
    /// Largest wheel acceleration, rad/s^2 (infinite: none).
    pub accel_max: f64,
}

/// The robot layer of a simulation (see the module's documentation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Robot {
    /// The controller's period, in integration steps (at least 1).
    pub period: u32,
    /// The command delay, in integration steps.
    pub delay: u32,
    /// `|v| <= v_max`, m/s (infinite: none).
    pub v_max: f64,
    /// `|omega| <= omega_max`, rad/s (infinite: none).
    pub omega_max: f64,
    /// `|dv/dt| <= a_max` between applied commands, m/s^2 (infinite: none).
    pub a_max: f64,
    /// `|d omega/dt| <= alpha_max` between applied commands, rad/s^2 (infinite: none).
    pub alpha_max: f64,
    /// Wheel geometry and limits, if given.
    pub wheels: Option<Wheels>,
    /// The measured pose is rounded to multiples of `(x, y, theta)` quanta (0: not rounded).
    pub pose_quantum: [f64; 3],
    /// Which command drives the controller's internal states.
    pub states: StatesInput,
    /// The controller's internal states are integrated on the measurement of its last sample
    /// (held), instead of the measurement at every integration stage (the default).
    pub held_measurement: bool,
}

impl Robot {
    /// A robot with a period of `period` steps and nothing else: no delay, no limit, no
    /// quantisation.
    pub fn with_period(period: u32) -> Self {
        Self {
            period: period.max(1),
            delay: 0,
            v_max: f64::INFINITY,
            omega_max: f64::INFINITY,
            a_max: f64::INFINITY,
            alpha_max: f64::INFINITY,
            wheels: None,
            pose_quantum: [0.0; 3],
            states: StatesInput::Applied,
            held_measurement: false,
        }
    }

    /// The commands in flight at most: `ceil(delay / period) + 1`.
    pub fn in_flight(&self) -> usize {
        let p = self.period.max(1) as usize;
        (self.delay as usize).div_ceil(p) + 1
    }
}

/// `x` rounded to the nearest multiple of `q` per lane (`q = 0`: `x`); `|x / q| < 2^51`.
#[inline(always)]
pub fn quantise<T: Real>(x: T, q: f64) -> T {
    if q > 0.0 {
        let n = (x / T::splat(q) + T::splat(TOINT)) - T::splat(TOINT);
        n * T::splat(q)
    } else {
        x
    }
}

/// The measured pose as the controller sees it: each coordinate rounded to its quantum.
#[inline(always)]
pub fn quantise_pose<T: Real>(p: &LanePose<T>, q: &[f64; 3]) -> LanePose<T> {
    LanePose {
        x: quantise(p.x, q[0]),
        y: quantise(p.y, q[1]),
        theta: quantise(p.theta, q[2]),
    }
}

/// `x` clamped to `[-m, m]` per lane (NaN stays NaN).
#[inline(always)]
fn clamp<T: Real>(x: T, m: T) -> T {
    let lo = -m;
    let x = T::select(x.lt(lo), lo, x);
    T::select(x.gt(m), m, x)
}

/// The factor `min(1, limit / peak)` that brings `peak >= 0` within `limit` (1 for a NaN peak).
#[inline(always)]
fn scale_to<T: Real>(peak: T, limit: f64) -> T {
    let l = T::splat(limit);
    T::select(peak.gt(l), l / peak, T::one())
}

/// The command that reaches the wheels: `u` limited as the module's documentation says, given
/// the command on the wheels `prev` and the time `dt_s` since it was applied.
#[inline(always)]
pub fn limit_command<T: Real>(
    robot: &Robot,
    u: LaneInput<T>,
    prev: LaneInput<T>,
    dt_s: f64,
) -> LaneInput<T> {
    let v = clamp(u.v, T::splat(robot.v_max));
    let omega = clamp(u.omega, T::splat(robot.omega_max));
    // A change within its limit is kept as it is (`prev + (v - prev)` may differ from `v`).
    let v = rate_limit(v, prev.v, robot.a_max * dt_s);
    let omega = rate_limit(omega, prev.omega, robot.alpha_max * dt_s);
    let Some(w) = robot.wheels else {
        return LaneInput { v, omega };
    };
    let half = T::splat(0.5 * w.track);
    let r = T::splat(w.radius);
    let wheel = |v: T, omega: T| ((v + omega * half) / r, (v - omega * half) / r);
    let peak = |a: T, b: T| {
        let (a, b) = (a.abs(), b.abs());
        T::select(a.gt(b), a, b)
    };
    // Wheel speeds: scale (v, omega) together, which keeps the turning radius.
    let (right, left) = wheel(v, omega);
    let k = scale_to(peak(right, left), w.speed_max);
    let (v, omega) = (v * k, omega * k);
    // Wheel accelerations: scale the change of (v, omega) together.
    let (right, left) = wheel(v - prev.v, omega - prev.omega);
    let peak_change = peak(right, left);
    let over = peak_change.gt(T::splat(w.accel_max * dt_s));
    let k = scale_to(peak_change, w.accel_max * dt_s);
    LaneInput {
        v: T::select(over, prev.v + (v - prev.v) * k, v),
        omega: T::select(over, prev.omega + (omega - prev.omega) * k, omega),
    }
}

/// `x` moved towards `prev` so that `|x - prev| <= max` (kept as it is when within).
#[inline(always)]
fn rate_limit<T: Real>(x: T, prev: T, max: f64) -> T {
    let m = T::splat(max);
    let dx = x - prev;
    T::select(dx.abs().gt(m), prev + clamp(dx, m), x)
}

/// The commands on their way from the controller to the wheels, shared timing for every lane.
#[derive(Clone, Copy, Debug)]
pub(crate) struct InFlight<T> {
    /// `(step at which it reaches the wheels, command, the lanes that a saturation before the
    /// robot layer limited)`, oldest first, from `head`.
    queue: [(u64, LaneInput<T>, u64); MAX_IN_FLIGHT],
    head: usize,
    len: usize,
}

impl<T: Real> InFlight<T> {
    pub(crate) fn new() -> Self {
        Self {
            queue: [(
                0,
                LaneInput {
                    v: T::zero(),
                    omega: T::zero(),
                },
                0,
            ); MAX_IN_FLIGHT],
            head: 0,
            len: 0,
        }
    }

    /// Send `u` (saturated before the robot layer in the lanes of `saturated`) to reach the
    /// wheels at step `at` (the oldest is dropped when full, which a validated delay never
    /// causes).
    #[inline(always)]
    pub(crate) fn send(&mut self, at: u64, u: LaneInput<T>, saturated: u64) {
        if self.len == MAX_IN_FLIGHT {
            self.head = (self.head + 1) % MAX_IN_FLIGHT;
            self.len -= 1;
        }
        self.queue[(self.head + self.len) % MAX_IN_FLIGHT] = (at, u, saturated);
        self.len += 1;
    }

    /// The newest command due at step `k` or before (with its saturated lanes), removing it and
    /// the older ones.
    #[inline(always)]
    pub(crate) fn arrived(&mut self, k: u64) -> Option<(LaneInput<T>, u64)> {
        let mut last = None;
        while self.len > 0 && self.queue[self.head].0 <= k {
            let (_, u, saturated) = self.queue[self.head];
            last = Some((u, saturated));
            self.head = (self.head + 1) % MAX_IN_FLIGHT;
            self.len -= 1;
        }
        last
    }
}
