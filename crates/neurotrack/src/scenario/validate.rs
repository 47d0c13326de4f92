//! Validation of a scenario against the paper's assumptions and the simulator's rules.

use super::rules::{err, Checked};
use crate::error::Result;
use crate::scenario::{ReferenceCfg, Scenario};
use crate::spline::RefPath;
use neurotrack_core::reference::scan_velocities;
use std::collections::HashMap;
use std::sync::Mutex;

/// The longest horizon accepted, s (about 11.6 days of robot time).
pub const MAX_DURATION: f64 = 1e6;

/// The shortest horizon over which the reference's `v_max` and `omega_max` are scanned for the
/// derived `rho` and the LMI design, s.
pub const BOUNDS_HORIZON: f64 = 120.0;

type ScanKey = (String, u64, u64);
type Scan = (f64, f64, f64, f64);

/// Memoised reference scans, keyed by (reference, T, dt); owned by whoever checks many scenarios
/// (a sweep). At most 4096 entries are kept.
#[derive(Debug, Default)]
pub(crate) struct ScanCache {
    map: Mutex<HashMap<ScanKey, Scan>>,
}

impl Scenario {
    /// Validate against the paper's assumptions and the simulator's rules; every violation names
    /// its field and rule. The DNN + ISM parameters are validated when that controller is built
    /// ([`Self::dnn_ism`]), so that a run of another controller does not depend on them.
    pub fn check(&self) -> Result<Checked> {
        self.check_with(&ScanCache::default())
    }

    /// [`Self::check`] with the reference scans memoised in `cache` (sweeps check thousands of
    /// scenarios sharing a reference).
    pub(crate) fn check_with(&self, cache: &ScanCache) -> Result<Checked> {
        if !(self.duration > 0.0) {
            return Err(err("duration", "must be > 0"));
        }
        if !(self.dt > 0.0) {
            return Err(err("dt", "must be > 0"));
        }
        if self.duration > MAX_DURATION {
            return Err(err(
                "duration",
                format!("must be <= {MAX_DURATION} s (the reference is checked on a 10 ms grid)"),
            ));
        }
        if self.dt > self.duration {
            return Err(err(
                "dt",
                format!("must be <= duration ({})", self.duration),
            ));
        }
        if self.duration / self.dt > 1e9 {
            return Err(err(
                "dt",
                "more than 1e9 steps: increase dt or shorten duration",
            ));
        }
        if !(self.window_start >= 0.0) {
            return Err(err("window_start", "must be >= 0"));
        }
        let cfg = self.sim_config()?;
        let mut d_bounds = [(0.0, 0.0); 2];
        for (i, (d, field)) in [(&cfg.d1, "disturbance.d1"), (&cfg.d2, "disturbance.d2")]
            .into_iter()
            .enumerate()
        {
            let (_, hi) = d.bounds();
            let d_max = match self.disturbance.d_max {
                Some(m) => m,
                None if hi < 1.0 => hi,
                None => {
                    return Err(err(
                        field,
                        format!("it can reach {hi:.4} but Assumption 1 (eq. (2)) requires d(t) <= d_max < 1"),
                    ))
                }
            };
            d_bounds[i] = d
                .check_assumption1(d_max)
                .map_err(|v| err(field, format!("{v} (Assumption 1, eq. (2))")))?;
        }
        // Assumption 2: 0 < v_min <= v_d(t) over the horizon.
        let path = self.path()?;
        if let RefPath::Spline(sp) = &path {
            if sp.end_time() < self.duration {
                return Err(err(
                    "reference.points",
                    format!(
                        "the waypoint path ends at t = {:.3} s (length {:.3} m at {} m/s), before duration = {} s",
                        sp.end_time(),
                        sp.length(),
                        self.reference_speed(),
                        self.duration
                    ),
                ));
            }
        }
        let scale = self.reference.time_scale();
        if !(scale > 0.0 && scale <= 1000.0) {
            return Err(err(
                "reference.time_scale",
                format!("must be in (0, 1000] (it is {scale})"),
            ));
        }
        let (vmin, tmin, vmax, wmax) = self.reference_scan(&path, cache);
        if !(vmin > 1e-9) {
            return Err(err(
                "reference",
                format!(
                    "v_d(t) = {vmin:.3e} at t = {tmin:.3} s but Assumption 2 requires 0 < v_min <= v_d(t) (the reference stops or reverses)"
                ),
            ));
        }
        if let Some(s) = self.saturation {
            if !(s.v_max > 0.0) {
                return Err(err("saturation.v_max", "must be > 0"));
            }
            if !(s.omega_max > 0.0) {
                return Err(err("saturation.omega_max", "must be > 0"));
            }
            // The robot moves at (1 + d2) |v| <= (1 + max d2) v_max: below the reference's
            // slowest speed it falls behind everywhere, and no controller can track.
            let top = (1.0 + d_bounds[1].1) * s.v_max;
            if !(top >= vmin) {
                return Err(err(
                    "saturation.v_max",
                    format!("the robot's top speed (1 + max d2) v_max = {top:.4e} m/s is below the reference's slowest speed v_min = {vmin:.4} m/s: it falls behind everywhere and no controller can track"),
                ));
            }
        }
        if let Some(n) = self.noise {
            if n.std.iter().any(|s| !(*s >= 0.0)) {
                return Err(err("noise.std", "standard deviations must be >= 0"));
            }
        }
        if let Some(r) = self.robot_cfg()? {
            self.check_robot(&r)?;
        }
        self.check_requirements()?;
        self.controllers.validate()?;
        Ok(Checked {
            d_bounds,
            ref_bounds: (vmin, vmax, wmax),
        })
    }

    /// The rules of `[requirements]`: bounds > 0 and finite, windows that start inside
    /// `[0, duration]`.
    fn check_requirements(&self) -> Result<()> {
        let r = &self.requirements;
        for (name, a) in [
            ("requirements.error_after", r.error_after),
            ("requirements.lateral_after", r.lateral_after),
        ] {
            let Some(a) = a else { continue };
            if !(a.bound > 0.0) {
                return Err(err(&format!("{name}.bound"), "must be > 0, m"));
            }
            if !(a.t >= 0.0 && a.t <= self.duration) {
                return Err(err(
                    &format!("{name}.t"),
                    format!(
                        "must be in [0, duration = {}] s (the window [t, T] must hold samples)",
                        self.duration
                    ),
                ));
            }
        }
        for (name, v) in [
            ("requirements.v_max", r.v_max),
            ("requirements.omega_max", r.omega_max),
        ] {
            if matches!(v, Some(x) if !(x > 0.0)) {
                return Err(err(name, "must be > 0"));
            }
        }
        Ok(())
    }

    /// The rules of `[robot]`: the period and the delay whole multiples of `dt` (the period at
    /// most 1 s, at most `MAX_IN_FLIGHT - 1` periods of delay), every limit > 0, the wheel
    /// geometry given together and before its limits, the quanta finite and >= 0.
    fn check_robot(&self, r: &super::RobotCfg) -> Result<()> {
        let dt = self.dt;
        let multiple = |field: &str, s: f64, min: f64, max: f64| -> Result<u64> {
            if !(s.is_finite() && s >= min && s <= max) {
                return Err(err(
                    field,
                    format!("must be in [{min}, {max}] s (it is {s})"),
                ));
            }
            let n = (s / dt).round();
            if (n * dt - s).abs() > 1e-9 * s.max(dt) {
                return Err(err(
                    field,
                    format!(
                        "must be a whole multiple of dt = {dt} s (it is {s} s = {:.6} dt)",
                        s / dt
                    ),
                ));
            }
            Ok(n as u64)
        };
        let period = multiple(
            "robot.control_period",
            r.control_period.unwrap_or(dt),
            dt,
            1.0,
        )?;
        multiple("robot.delay", r.delay.unwrap_or(0.0), 0.0, 10.0)?;
        // The core's count of the commands in flight, of the layer this table builds.
        let in_flight = self.robot_layer(r).in_flight();
        if in_flight > neurotrack_core::MAX_IN_FLIGHT {
            return Err(err(
                "robot.delay",
                format!(
                    "must be at most {} control periods (it is {} periods of {} s)",
                    neurotrack_core::MAX_IN_FLIGHT - 1,
                    in_flight - 1,
                    period as f64 * dt
                ),
            ));
        }
        let limits = [
            ("robot.v_max", r.v_max),
            ("robot.omega_max", r.omega_max),
            ("robot.a_max", r.a_max),
            ("robot.alpha_max", r.alpha_max),
            ("robot.wheel_radius", r.wheel_radius),
            ("robot.track_width", r.track_width),
            ("robot.wheel_speed_max", r.wheel_speed_max),
            ("robot.wheel_accel_max", r.wheel_accel_max),
        ];
        for (field, v) in limits {
            if let Some(v) = v {
                if !(v > 0.0 && v <= 1e6) {
                    return Err(err(
                        field,
                        format!("must be > 0 and at most 1e6 (it is {v})"),
                    ));
                }
            }
        }
        if r.wheel_radius.is_some() != r.track_width.is_some() {
            let missing = if r.wheel_radius.is_none() {
                "robot.wheel_radius"
            } else {
                "robot.track_width"
            };
            return Err(err(
                missing,
                "wheel_radius and track_width are given together (the wheel geometry)",
            ));
        }
        if r.wheel_radius.is_none() {
            for (field, v) in [
                ("robot.wheel_speed_max", r.wheel_speed_max),
                ("robot.wheel_accel_max", r.wheel_accel_max),
            ] {
                if v.is_some() {
                    return Err(err(
                        field,
                        "needs the wheel geometry: wheel_radius and track_width",
                    ));
                }
            }
        }
        if let Some(q) = r.pose_quantum {
            if q.iter().any(|x| !(*x >= 0.0 && *x <= 1.0)) {
                return Err(err(
                    "robot.pose_quantum",
                    format!("each quantum (x, y, theta) must be in [0, 1] m or rad (it is {q:?})"),
                ));
            }
        }
        Ok(())
    }

    /// `(v_min, t_at_v_min)` over `[0, T]` (Assumption 2) and `(v_max, omega_max)` over
    /// `[0, max(T, BOUNDS_HORIZON)]` (for rho and the design, so they do not depend on the run
    /// length). The scans cost up to ~10^5 reference evaluations; sweeps check thousands of
    /// scenarios that share a reference, so results are memoised by (reference, T, dt).
    fn reference_scan(&self, path: &RefPath, cache: &ScanCache) -> Scan {
        let key = (
            format!("{:?}", self.reference),
            self.duration.to_bits(),
            self.dt.to_bits(),
        );
        if let Some(v) = cache.map.lock().ok().and_then(|c| c.get(&key).copied()) {
            return v;
        }
        let scan_step = self.dt.min(0.01);
        let (vmin, tmin, _, _) = scan_velocities(path, self.duration, scan_step);
        let (_, _, vmax, wmax) = if matches!(path, RefPath::Spline(_)) {
            scan_velocities(path, self.duration, scan_step)
        } else {
            scan_velocities(path, self.duration.max(BOUNDS_HORIZON), scan_step.max(1e-3))
        };
        let v = (vmin, tmin, vmax, wmax);
        if let Ok(mut c) = cache.map.lock() {
            if c.len() > 4096 {
                c.clear();
            }
            c.insert(key, v);
        }
        v
    }

    fn reference_speed(&self) -> f64 {
        match &self.reference {
            ReferenceCfg::Waypoints { speed, .. } => *speed,
            _ => f64::NAN,
        }
    }
}
