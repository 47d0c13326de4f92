//! Requirements on a run and their robustness margins: the quantitative semantics of signal
//! temporal logic (Donzé & Maler 2010, as in S-TaLiRo and Breach) for a small set of
//! "always" formulas, computed online (no stored series).
//!
//! Every requirement is `G_[t0, T] (s(t) <= b)` for a signal `s` and a bound `b`; its margin is
//! the signed distance to violation minimised over the window,
//! `rho = min_{t_k in [t0, T]} (b - s(t_k))`, in the signal's units, with the time `t_worst` of
//! the minimum. `rho >= 0` holds the requirement, `rho < 0` breaks it (for the strict barrier
//! `rho > 0` holds it). The requirements and their signals:
//!
//! | requirement | signal `s` | bound `b` | window | unit |
//! |---|---|---|---|---|
//! | `error_after` | `\|e\|` (4) | `bound` | `[t, T]` | m |
//! | `lateral_after` | `\|e_lat\|` | `bound` | `[t, T]` | m |
//! | `v_max` | `\|v\|` commanded | `v_max` | `[0, T)` | m/s |
//! | `omega_max` | `\|omega\|` commanded | `omega_max` | `[0, T)` | rad/s |
//! | `barrier` | `Delta^T P Delta` (DNN runs) | `Delta^+` (strict) | `[0, T]` | the barrier's |
//! | `no_divergence` | `\|e\|` | the divergence bound | `[0, T]` | m |
//!
//! A run that stops before `T` has no signal after its stop: a requirement whose window reaches
//! past the stop gets the margin up to the stop capped at 0, `min(rho_[t0, t_s], 0)`, and is
//! marked `stopped` and not satisfied (a stopped run has not shown that it holds). The stop's
//! own sample counts: a barrier crossing gives the barrier `Delta^+ - Delta^T P Delta <= 0` at
//! the stop, a divergence gives `no_divergence` `bound - |e| < 0`.

use crate::sim::{SimFault, StopReason};

/// `G_[t, T] (signal <= bound)`: a bound that holds from `t` on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoundAfter {
    /// The window's start, s.
    pub t: f64,
    /// The bound, in the signal's unit.
    pub bound: f64,
}

/// The requirements of a scenario (each optional; none by default).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Requirements {
    /// `|e| <= bound` for every `t >= t0`, m.
    pub error_after: Option<BoundAfter>,
    /// `|e_lat| <= bound` for every `t >= t0`, m.
    pub lateral_after: Option<BoundAfter>,
    /// `|v| <= v_max` for the commanded `v`, m/s.
    pub v_max: Option<f64>,
    /// `|omega| <= omega_max` for the commanded `omega`, rad/s.
    pub omega_max: Option<f64>,
    /// `Delta^T P Delta < Delta^+` throughout (runs with a barrier: the DNN controllers).
    pub barrier: bool,
    /// `|e|` stays within the divergence bound throughout.
    pub no_divergence: bool,
}

/// One requirement of [`Requirements`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Requirement {
    /// [`Requirements::error_after`].
    ErrorAfter,
    /// [`Requirements::lateral_after`].
    LateralAfter,
    /// [`Requirements::v_max`].
    VMax,
    /// [`Requirements::omega_max`].
    OmegaMax,
    /// [`Requirements::barrier`].
    Barrier,
    /// [`Requirements::no_divergence`].
    NoDivergence,
}

/// The number of requirements ([`Requirement::ALL`]).
pub const N_REQUIREMENTS: usize = 6;

impl Requirement {
    /// Every requirement, in the order of the outputs.
    pub const ALL: [Requirement; N_REQUIREMENTS] = [
        Requirement::ErrorAfter,
        Requirement::LateralAfter,
        Requirement::VMax,
        Requirement::OmegaMax,
        Requirement::Barrier,
        Requirement::NoDivergence,
    ];

    /// Its key in `[requirements]` and in the outputs.
    pub const fn name(self) -> &'static str {
        match self {
            Requirement::ErrorAfter => "error_after",
            Requirement::LateralAfter => "lateral_after",
            Requirement::VMax => "v_max",
            Requirement::OmegaMax => "omega_max",
            Requirement::Barrier => "barrier",
            Requirement::NoDivergence => "no_divergence",
        }
    }

    /// The unit of its margin.
    pub const fn unit(self) -> &'static str {
        match self {
            Requirement::ErrorAfter | Requirement::LateralAfter | Requirement::NoDivergence => "m",
            Requirement::VMax => "m/s",
            Requirement::OmegaMax => "rad/s",
            Requirement::Barrier => "barrier units",
        }
    }

    const fn index(self) -> usize {
        self as usize
    }
}

impl Requirements {
    /// The requirements set, in [`Requirement::ALL`] order.
    pub fn active(&self) -> impl Iterator<Item = Requirement> + '_ {
        Requirement::ALL.into_iter().filter(|r| self.has(*r))
    }

    /// Whether `r` is set.
    pub const fn has(&self, r: Requirement) -> bool {
        match r {
            Requirement::ErrorAfter => self.error_after.is_some(),
            Requirement::LateralAfter => self.lateral_after.is_some(),
            Requirement::VMax => self.v_max.is_some(),
            Requirement::OmegaMax => self.omega_max.is_some(),
            Requirement::Barrier => self.barrier,
            Requirement::NoDivergence => self.no_divergence,
        }
    }

    /// Whether none is set.
    pub fn is_empty(&self) -> bool {
        self.active().next().is_none()
    }
}

/// A requirement's margin in one run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Margin {
    /// The requirement.
    pub requirement: Requirement,
    /// `rho`: the smallest signed distance to violation over the window, in
    /// [`Requirement::unit`]; capped at 0 when the run stopped inside the window.
    pub margin: f64,
    /// The time of the smallest distance, s.
    pub t_worst: f64,
    /// The run stopped before the window's end: the margin is the margin up to the stop,
    /// capped at 0.
    pub stopped: bool,
}

impl Margin {
    /// Whether the run holds the requirement: `margin >= 0` (`> 0` for the strict barrier), and
    /// not stopped.
    pub fn satisfied(&self) -> bool {
        !self.stopped
            && if self.requirement == Requirement::Barrier {
                self.margin > 0.0
            } else {
                self.margin >= 0.0
            }
    }
}

/// The margins of a run, one per active requirement.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RequirementsOutcome {
    margins: [Option<Margin>; N_REQUIREMENTS],
}

impl RequirementsOutcome {
    /// No requirement.
    pub const NONE: Self = Self {
        margins: [None; N_REQUIREMENTS],
    };

    /// The margins, in [`Requirement::ALL`] order.
    pub fn iter(&self) -> impl Iterator<Item = Margin> + '_ {
        self.margins.iter().flatten().copied()
    }

    /// The margin of `r`, if it applies to the run.
    pub fn get(&self, r: Requirement) -> Option<Margin> {
        self.margins[r.index()]
    }

    /// The smallest margin over the requirements (the falsifier's objective); `None` without
    /// requirements. Margins of different units are compared as numbers.
    pub fn min_margin(&self) -> Option<f64> {
        self.iter().map(|m| m.margin).reduce(f64::min)
    }

    /// Whether every requirement holds.
    pub fn all_satisfied(&self) -> bool {
        self.iter().all(|m| m.satisfied())
    }
}

impl Default for RequirementsOutcome {
    fn default() -> Self {
        Self::NONE
    }
}

/// The running minimum of one margin.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Worst {
    margin: f64,
    t: f64,
}

impl Worst {
    const NONE: Self = Self {
        margin: f64::INFINITY,
        t: f64::NAN,
    };

    #[inline(always)]
    fn push(&mut self, t: f64, margin: f64) {
        // A NaN signal is a violation (`!(m >= self)`), never skipped.
        if !(margin >= self.margin) {
            self.margin = if margin.is_nan() {
                f64::NEG_INFINITY
            } else {
                margin
            };
            self.t = t;
        }
    }
}

/// Online accumulator of a run's [`RequirementsOutcome`], fed at every sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RequirementsAccumulator {
    req: Requirements,
    /// Whether the run has a barrier (`barrier` applies only then).
    has_barrier: bool,
    worst: [Worst; N_REQUIREMENTS],
    t_last: f64,
}

impl RequirementsAccumulator {
    /// An accumulator of `req` for a run that has a barrier (`has_barrier`) or not.
    pub fn new(req: Requirements, has_barrier: bool) -> Self {
        Self {
            req,
            has_barrier,
            worst: [Worst::NONE; N_REQUIREMENTS],
            t_last: f64::NAN,
        }
    }

    /// Whether anything is required (else every push is a no-op).
    #[inline(always)]
    pub fn is_active(&self) -> bool {
        !self.req.is_empty()
    }

    #[inline(always)]
    fn push(&mut self, r: Requirement, t: f64, margin: f64) {
        self.worst[r.index()].push(t, margin);
    }

    /// Add the sample at `t`: `|e|`, `|e_lat|` and the divergence bound (infinite: none).
    #[inline]
    pub fn push_errors(&mut self, t: f64, e_norm: f64, lateral: f64, divergence_bound: f64) {
        self.t_last = t;
        if let Some(a) = self.req.error_after {
            if t >= a.t - 1e-12 {
                self.push(Requirement::ErrorAfter, t, a.bound - e_norm);
            }
        }
        if let Some(a) = self.req.lateral_after {
            if t >= a.t - 1e-12 {
                self.push(Requirement::LateralAfter, t, a.bound - lateral.abs());
            }
        }
        if self.req.no_divergence && divergence_bound.is_finite() {
            self.push(Requirement::NoDivergence, t, divergence_bound - e_norm);
        }
    }

    /// Add the command `(v, omega)` sampled at `t` (the controller's, before any limit).
    #[inline]
    pub fn push_command(&mut self, t: f64, v: f64, omega: f64) {
        if let Some(vm) = self.req.v_max {
            self.push(Requirement::VMax, t, vm - v.abs());
        }
        if let Some(wm) = self.req.omega_max {
            self.push(Requirement::OmegaMax, t, wm - omega.abs());
        }
    }

    /// Add the barrier `Delta^T P Delta` at `t` against its bound `Delta^+` (a non-finite value
    /// is skipped: the run stops on it and the stop is counted by [`finish`](Self::finish)).
    #[inline]
    pub fn push_barrier(&mut self, t: f64, value: f64, bound: f64) {
        if self.req.barrier && self.has_barrier && value.is_finite() {
            self.push(Requirement::Barrier, t, bound - value);
        }
    }

    /// The margins of the run, which ended at `t_end` (the horizon `T`) or stopped on `fault`.
    pub fn finish(&self, fault: Option<&SimFault>) -> RequirementsOutcome {
        let mut worst = self.worst;
        if let Some(f) = fault {
            // The stop's own sample, which the caller does not push (the run retired it).
            match f.reason {
                StopReason::Controller(crate::controllers::Fault::BarrierViolated(b))
                    if self.req.barrier && self.has_barrier =>
                {
                    worst[Requirement::Barrier.index()].push(f.t, b.bound - b.value);
                }
                StopReason::ErrorBound { e_norm, bound } if self.req.no_divergence => {
                    worst[Requirement::NoDivergence.index()].push(f.t, bound - e_norm);
                }
                _ => {}
            }
        }
        let mut out = RequirementsOutcome::NONE;
        for r in self.req.active() {
            if r == Requirement::Barrier && !self.has_barrier {
                continue;
            }
            let w = worst[r.index()];
            let (margin, t_worst) = if fault.is_some() {
                // No signal after the stop: the margin up to it, capped at 0.
                let t_stop = fault.map_or(self.t_last, |f| f.t);
                if w.margin <= 0.0 {
                    (w.margin, w.t)
                } else {
                    (0.0, t_stop)
                }
            } else if w.t.is_nan() {
                // No sample in the window (a window that starts after the horizon is refused by
                // the application): nothing violated it.
                (f64::INFINITY, f64::NAN)
            } else {
                (w.margin, w.t)
            };
            out.margins[r.index()] = Some(Margin {
                requirement: r,
                margin,
                t_worst,
                stopped: fault.is_some(),
            });
        }
        out
    }
}
