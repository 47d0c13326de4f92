//! Tracking metrics of a run, computed online (no stored series), one definition everywhere.
//!
//! The details are in [`Metrics`]'s documentation.

/// The metrics of one run, computed online (no stored series), one definition everywhere.
///
/// With `|e|` sampled at every step `t_k` (the true tracking error (4)):
/// - `rms_e = sqrt(mean |e_k|^2)` and `max_e = max |e_k|` over the samples with `t_k` in the window
///   `[t_w, T]`;
/// - `iae = int_0^T |e| dt`, `ise = int_0^T |e|^2 dt`, `itae = int_0^T t |e| dt` (trapezoidal);
/// - `effort = int_0^T (v^2 + omega^2) dt` on the applied (zero-order-held) inputs, exact;
/// - `tv_omega_per_s = sum_k |omega_{k+1} - omega_k| / T` (total variation: chattering);
/// - `final_e = |e(T)|`.
///
/// A metric that has no sample to be computed from is `NaN` ("not available", written as `null`
/// by the application), never `0.0`: a run with no samples at all has every metric `NaN`
/// ([`Metrics::NONE`], also the [`Default`]); `rms_e` and `max_e` are `NaN` when no sample fell in
/// the window; `tv_omega_per_s` is `NaN` when the samples span no time.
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
}

impl Metrics {
    /// No metric available (a run without samples): every field `NaN`.
    pub const NONE: Metrics = Metrics {
        rms_e: f64::NAN,
        max_e: f64::NAN,
        iae: f64::NAN,
        ise: f64::NAN,
        itae: f64::NAN,
        effort: f64::NAN,
        tv_omega_per_s: f64::NAN,
        final_e: f64::NAN,
    };

    /// The metrics as `(name, value)` pairs, `None` where not available (non-finite). The names
    /// are the JSON keys.
    pub fn available(&self) -> [(&'static str, Option<f64>); 8] {
        let f = |x: f64| x.is_finite().then_some(x);
        [
            ("rms_e", f(self.rms_e)),
            ("max_e", f(self.max_e)),
            ("iae", f(self.iae)),
            ("ise", f(self.ise)),
            ("itae", f(self.itae)),
            ("effort", f(self.effort)),
            ("tv_omega_per_s", f(self.tv_omega_per_s)),
            ("final_e", f(self.final_e)),
        ]
    }
}

impl Default for Metrics {
    /// [`Metrics::NONE`]: a run that produced nothing has no metrics (not zeros).
    fn default() -> Self {
        Metrics::NONE
    }
}

/// Online accumulator of [`Metrics`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MetricsAccumulator {
    window_start: f64,
    n_window: u64,
    sum_sq_window: f64,
    max_window: f64,
    iae: f64,
    ise: f64,
    itae: f64,
    effort: f64,
    tv_omega: f64,
    last_sample: Option<(f64, f64)>,
    last_omega: Option<f64>,
    t_first: f64,
}

impl MetricsAccumulator {
    /// An accumulator whose window starts at `window_start` (`t_w`).
    pub fn new(window_start: f64) -> Self {
        Self {
            window_start,
            n_window: 0,
            sum_sq_window: 0.0,
            max_window: 0.0,
            iae: 0.0,
            ise: 0.0,
            itae: 0.0,
            effort: 0.0,
            tv_omega: 0.0,
            last_sample: None,
            last_omega: None,
            t_first: f64::NAN,
        }
    }

    /// Add the error norm `|e(t)|` sampled at `t` (samples in increasing time).
    #[inline]
    pub fn push_error(&mut self, t: f64, e_norm: f64) {
        if t >= self.window_start - 1e-12 {
            self.n_window += 1;
            self.sum_sq_window += e_norm * e_norm;
            self.max_window = self.max_window.max(e_norm);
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
        self.effort += (v * v + omega * omega) * dt;
        if let Some(w0) = self.last_omega {
            self.tv_omega += (omega - w0).abs();
        }
        self.last_omega = Some(omega);
    }

    /// The metrics so far (`NaN` where not available: see [`Metrics`]).
    pub fn finish(&self) -> Metrics {
        let Some((t_end, final_e)) = self.last_sample else {
            return Metrics::NONE;
        };
        let span = t_end - self.t_first;
        let (rms_e, max_e) = if self.n_window > 0 {
            (
                crate::math::sqrt(self.sum_sq_window / self.n_window as f64),
                self.max_window,
            )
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
        }
    }
}
