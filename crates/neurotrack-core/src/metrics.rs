//! Tracking metrics of a run, computed online (no stored series), one definition everywhere.
//!
//! The details are in [`Metrics`]'s documentation.

/// The number of metrics of a run (the length of [`Metrics::NAMES`]).
pub const N_METRICS: usize = 15;

/// The metrics of one run, computed online (no stored series), one definition everywhere.
///
/// With `|e|` sampled at every step `t_k` (the true tracking error (4)):
/// - `rms_e = sqrt(mean |e_k|^2)` and `max_e = max |e_k|` over the samples with `t_k` in the window
///   `[t_w, T]`;
/// - `iae = int_0^T |e| dt`, `ise = int_0^T |e|^2 dt`, `itae = int_0^T t |e| dt` (trapezoidal);
/// - `effort = int_0^T (v^2 + omega^2) dt` on the applied (zero-order-held) inputs, exact;
/// - `tv_omega_per_s = sum_k |omega_{k+1} - omega_k| / T` (total variation: chattering);
/// - `final_e = |e(T)|`;
/// - the errors of the field, in the reference's frame (see
///   [`path_errors_lanes`](crate::error::path_errors_lanes)): the lateral (cross-track) error
///   `e_lat = c(theta_d)(y - y_d) - s(theta_d)(x - x_d)` and the heading error
///   `e_theta = theta - theta_d` wrapped to `[-pi, pi]`, with `rms_lateral`, `max_lateral`
///   (of `|e_lat|`), `rms_heading`, `max_heading` (of `|e_theta|`) over the window as `rms_e`;
/// - `saturation_fraction`: the fraction of `[0, T]` in which a limit (the scenario's
///   saturation or the robot's limits) changed the input on the plant (0 without limits);
/// - `isj_v = sum_j ((v_{j+1} - 2 v_j + v_{j-1}) / h^2)^2 h` and likewise `isj_omega`: the
///   integrated squared jerk of the applied inputs, sampled at the control period `h` (`dt`
///   without a robot), m^2/s^5 and rad^2/s^5.
///
/// A metric that has no sample to be computed from is `NaN` ("not available", written as `null`
/// by the application), never `0.0`: a run with no samples at all has every metric `NaN`
/// ([`Metrics::NONE`], also the [`Default`]); the window's metrics are `NaN` when no sample fell
/// in the window; `tv_omega_per_s` is `NaN` when the samples span no time, the jerks when fewer
/// than three inputs were sampled.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Metrics {
    /// RMS of `|e|` over the window.
    pub rms_e: f64,
    /// Max of `|e|` over the window.
    pub max_e: f64,
    /// Integral of `|e|`.
    pub iae: f64,
    /// Integral of `|e|^2`.
    pub ise: f64,
    /// Integral of `t |e|`.
    pub itae: f64,
    /// Integral of `v^2 + omega^2`.
    pub effort: f64,
    /// Total variation of `omega` per second.
    pub tv_omega_per_s: f64,
    /// `|e|` at the last sample.
    pub final_e: f64,
    /// RMS of the lateral error over the window, m.
    pub rms_lateral: f64,
    /// Max of `|lateral error|` over the window, m.
    pub max_lateral: f64,
    /// RMS of the heading error over the window, rad.
    pub rms_heading: f64,
    /// Max of `|heading error|` over the window, rad.
    pub max_heading: f64,
    /// Fraction of the run with a limit acting on the input, in `[0, 1]`.
    pub saturation_fraction: f64,
    /// Integrated squared jerk of `v`, m^2/s^5.
    pub isj_v: f64,
    /// Integrated squared jerk of `omega`, rad^2/s^5.
    pub isj_omega: f64,
}

impl Metrics {
    /// The metrics' names, the JSON keys and the columns of a sweep's `runs.csv`, in the order
    /// of [`Metrics::available`].
    pub const NAMES: [&'static str; N_METRICS] = [
        "rms_e",
        "max_e",
        "iae",
        "ise",
        "itae",
        "effort",
        "tv_omega_per_s",
        "final_e",
        "rms_lateral",
        "max_lateral",
        "rms_heading",
        "max_heading",
        "saturation_fraction",
        "isj_v",
        "isj_omega",
    ];

    /// No metric available (a run without samples): every field `NaN`.
    pub const NONE: Metrics = Metrics::from_values([f64::NAN; N_METRICS]);

    /// The values in [`Metrics::NAMES`] order.
    pub const fn values(&self) -> [f64; N_METRICS] {
        [
            self.rms_e,
            self.max_e,
            self.iae,
            self.ise,
            self.itae,
            self.effort,
            self.tv_omega_per_s,
            self.final_e,
            self.rms_lateral,
            self.max_lateral,
            self.rms_heading,
            self.max_heading,
            self.saturation_fraction,
            self.isj_v,
            self.isj_omega,
        ]
    }

    /// The metrics from their values in [`Metrics::NAMES`] order.
    pub const fn from_values(v: [f64; N_METRICS]) -> Self {
        Metrics {
            rms_e: v[0],
            max_e: v[1],
            iae: v[2],
            ise: v[3],
            itae: v[4],
            effort: v[5],
            tv_omega_per_s: v[6],
            final_e: v[7],
            rms_lateral: v[8],
            max_lateral: v[9],
            rms_heading: v[10],
            max_heading: v[11],
            saturation_fraction: v[12],
            isj_v: v[13],
            isj_omega: v[14],
        }
    }

    /// The metrics as `(name, value)` pairs, `None` where not available (non-finite). The names
    /// are the JSON keys.
    pub fn available(&self) -> [(&'static str, Option<f64>); N_METRICS] {
        let v = self.values();
        core::array::from_fn(|k| (Self::NAMES[k], v[k].is_finite().then_some(v[k])))
    }
}

impl Default for Metrics {
    /// [`Metrics::NONE`]: a run that produced nothing has no metrics (not zeros).
    fn default() -> Self {
        Metrics::NONE
    }
}

/// Sum of squares and max of `|x|` over a window's samples.
#[derive(Clone, Copy, Debug, PartialEq)]
struct WindowStat {
    sum_sq: f64,
    max: f64,
}

impl WindowStat {
    const EMPTY: Self = Self {
        sum_sq: 0.0,
        max: 0.0,
    };

    #[inline(always)]
    fn push(&mut self, x: f64) {
        self.sum_sq += x * x;
        self.max = self.max.max(x.abs());
    }

    /// `(rms, max)` over `n` samples (`NaN` without samples, or when a sample was `NaN`: not
    /// given).
    fn finish(&self, n: u64) -> (f64, f64) {
        if n > 0 && !self.sum_sq.is_nan() {
            (crate::math::sqrt(self.sum_sq / n as f64), self.max)
        } else {
            (f64::NAN, f64::NAN)
        }
    }
}

/// Online accumulator of [`Metrics`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MetricsAccumulator {
    window_start: f64,
    n_window: u64,
    e_window: WindowStat,
    lateral_window: WindowStat,
    heading_window: WindowStat,
    iae: f64,
    ise: f64,
    itae: f64,
    effort: f64,
    tv_omega: f64,
    last_sample: Option<(f64, f64)>,
    last_omega: Option<f64>,
    t_first: f64,
    input_time: f64,
    saturated_time: f64,
    /// The control period in inputs, the inputs pushed, and the last two sampled inputs.
    period: u32,
    n_inputs: u64,
    jerk_samples: [(f64, f64); 2],
    n_jerk_samples: u64,
    isj: (f64, f64),
    dt: f64,
}

impl MetricsAccumulator {
    /// An accumulator whose window starts at `window_start` (`t_w`), with the inputs sampled
    /// for the jerks at every input (a control period of one step).
    pub fn new(window_start: f64) -> Self {
        Self {
            window_start,
            n_window: 0,
            e_window: WindowStat::EMPTY,
            lateral_window: WindowStat::EMPTY,
            heading_window: WindowStat::EMPTY,
            iae: 0.0,
            ise: 0.0,
            itae: 0.0,
            effort: 0.0,
            tv_omega: 0.0,
            last_sample: None,
            last_omega: None,
            t_first: f64::NAN,
            input_time: 0.0,
            saturated_time: 0.0,
            period: 1,
            n_inputs: 0,
            jerk_samples: [(0.0, 0.0); 2],
            n_jerk_samples: 0,
            isj: (0.0, 0.0),
            dt: f64::NAN,
        }
    }

    /// The same accumulator with the jerks' inputs sampled every `period` inputs (the control
    /// period in steps; 0 is taken as 1).
    pub fn with_control_period(mut self, period: u32) -> Self {
        self.period = period.max(1);
        self
    }

    /// Add the error norm `|e(t)|` sampled at `t` (samples in increasing time), without the
    /// lateral and heading errors (their metrics are then `NaN`).
    #[inline]
    pub fn push_error(&mut self, t: f64, e_norm: f64) {
        self.push_errors(t, e_norm, f64::NAN, f64::NAN);
    }

    /// Add the error norm `|e(t)|`, the lateral and the heading error sampled at `t` (samples in
    /// increasing time; see [`path_errors_lanes`](crate::error::path_errors_lanes)).
    #[inline]
    pub fn push_errors(&mut self, t: f64, e_norm: f64, lateral: f64, heading: f64) {
        if t >= self.window_start - 1e-12 {
            self.n_window += 1;
            self.e_window.push(e_norm);
            self.lateral_window.push(lateral);
            self.heading_window.push(heading);
        }
        match self.last_sample {
            Some((t0, e0)) => {
                let h = t - t0;
                self.iae += 0.5 * h * (e0 + e_norm);
                self.ise += 0.5 * h * (e0 * e0 + e_norm * e_norm);
                self.itae += 0.5 * h * (t0 * e0 + t * e_norm);
            }
            None => self.t_first = t,
        }
        self.last_sample = Some((t, e_norm));
    }

    /// Add an input `(v, omega)` held for `dt` seconds.
    #[inline]
    pub fn push_input(&mut self, v: f64, omega: f64, dt: f64) {
        self.push_applied(v, omega, dt, false);
    }

    /// Add an input `(v, omega)` held for `dt` seconds (the same `dt` every time), `saturated`
    /// when a limit changed it.
    #[inline]
    pub fn push_applied(&mut self, v: f64, omega: f64, dt: f64, saturated: bool) {
        self.effort += (v * v + omega * omega) * dt;
        if let Some(w0) = self.last_omega {
            self.tv_omega += (omega - w0).abs();
        }
        self.last_omega = Some(omega);
        self.input_time += dt;
        if saturated {
            self.saturated_time += dt;
        }
        if self.n_inputs.is_multiple_of(u64::from(self.period)) {
            self.dt = dt;
            self.push_jerk_sample(v, omega);
        }
        self.n_inputs += 1;
    }

    #[inline(always)]
    fn push_jerk_sample(&mut self, v: f64, omega: f64) {
        let [(v2, w2), (v1, w1)] = self.jerk_samples;
        if self.n_jerk_samples >= 2 {
            let h = f64::from(self.period) * self.dt;
            let jv = (v - 2.0 * v1 + v2) / (h * h);
            let jw = (omega - 2.0 * w1 + w2) / (h * h);
            self.isj.0 += jv * jv * h;
            self.isj.1 += jw * jw * h;
        }
        self.jerk_samples = [(v1, w1), (v, omega)];
        self.n_jerk_samples += 1;
    }

    /// The metrics so far (`NaN` where not available: see [`Metrics`]).
    pub fn finish(&self) -> Metrics {
        let Some((t_end, final_e)) = self.last_sample else {
            return Metrics::NONE;
        };
        let span = t_end - self.t_first;
        let n = self.n_window;
        let (rms_e, max_e) = self.e_window.finish(n);
        let (rms_lateral, max_lateral) = self.lateral_window.finish(n);
        let (rms_heading, max_heading) = self.heading_window.finish(n);
        let (isj_v, isj_omega) = if self.n_jerk_samples >= 3 {
            self.isj
        } else {
            (f64::NAN, f64::NAN)
        };
        Metrics {
            rms_e,
            max_e,
            iae: self.iae,
            ise: self.ise,
            itae: self.itae,
            effort: self.effort,
            tv_omega_per_s: if span > 0.0 {
                self.tv_omega / span
            } else {
                f64::NAN
            },
            final_e,
            rms_lateral,
            max_lateral,
            rms_heading,
            max_heading,
            saturation_fraction: if self.input_time > 0.0 {
                self.saturated_time / self.input_time
            } else {
                f64::NAN
            },
            isj_v,
            isj_omega,
        }
    }
}
