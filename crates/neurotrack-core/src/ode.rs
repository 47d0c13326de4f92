//! The classical fourth-order Runge-Kutta step over any state with vector-space operations.

use nalgebra::SMatrix;

/// A state that RK4 can integrate: a finite-dimensional real vector space, stored by value.
pub trait OdeState: Copy {
    /// `self + h * k`.
    fn axpy(&self, h: f64, k: &Self) -> Self;
    /// Whether every component is finite.
    fn all_finite(&self) -> bool;
    /// Largest absolute component (used to detect blow-up).
    fn max_abs(&self) -> f64;
}

/// Every fixed-size matrix (vectors included) is a state.
impl<const R: usize, const C: usize> OdeState for SMatrix<f64, R, C> {
    #[inline(always)]
    fn axpy(&self, h: f64, k: &Self) -> Self {
        self + k * h
    }
    #[inline]
    fn all_finite(&self) -> bool {
        self.iter().all(|x| x.is_finite())
    }
    #[inline]
    fn max_abs(&self) -> f64 {
        self.iter().fold(0.0, |m, x| m.max(x.abs()))
    }
}

impl OdeState for () {
    #[inline(always)]
    fn axpy(&self, _h: f64, _k: &Self) -> Self {}
    #[inline(always)]
    fn all_finite(&self) -> bool {
        true
    }
    #[inline(always)]
    fn max_abs(&self) -> f64 {
        0.0
    }
}

impl<A: OdeState, B: OdeState> OdeState for (A, B) {
    #[inline(always)]
    fn axpy(&self, h: f64, k: &Self) -> Self {
        (self.0.axpy(h, &k.0), self.1.axpy(h, &k.1))
    }
    #[inline]
    fn all_finite(&self) -> bool {
        self.0.all_finite() && self.1.all_finite()
    }
    #[inline]
    fn max_abs(&self) -> f64 {
        self.0.max_abs().max(self.1.max_abs())
    }
}

/// One classical RK4 step of `y' = f(t, y)` from `(t, y)` with step `h`:
/// `y+ = y + h/6 (k1 + 2 k2 + 2 k3 + k4)`. The first error returned by `f` aborts the step.
#[inline]
pub fn rk4_step<S, E>(
    t: f64,
    h: f64,
    y: &S,
    mut f: impl FnMut(f64, &S) -> Result<S, E>,
) -> Result<S, E>
where
    S: OdeState,
{
    rk4_step_staged(t, h, y, |_, t, y| f(t, y))
}

/// The stages of [`rk4_step_staged`]: which of the three distinct times of an RK4 step a stage
/// evaluates at.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    /// `k1`, at `t`.
    Start,
    /// `k2`, at `t + h/2`.
    Mid1,
    /// `k3`, at `t + h/2` (the same time as [`Stage::Mid1`], bit for bit).
    Mid2,
    /// `k4`, at `t + h`.
    End,
}

/// [`rk4_step`] whose vector field also receives the [`Stage`], so that time-only terms (the
/// reference, the disturbances) can be evaluated once per distinct time and `k1` can reuse what
/// was computed at `(t, y)` already. The arithmetic is exactly that of [`rk4_step`].
#[inline]
pub fn rk4_step_staged<S, E>(
    t: f64,
    h: f64,
    y: &S,
    mut f: impl FnMut(Stage, f64, &S) -> Result<S, E>,
) -> Result<S, E>
where
    S: OdeState,
{
    let k1 = f(Stage::Start, t, y)?;
    let k2 = f(Stage::Mid1, t + 0.5 * h, &y.axpy(0.5 * h, &k1))?;
    let k3 = f(Stage::Mid2, t + 0.5 * h, &y.axpy(0.5 * h, &k2))?;
    let k4 = f(Stage::End, t + h, &y.axpy(h, &k3))?;
    let h6 = h / 6.0;
    Ok(y.axpy(h6, &k1)
        .axpy(2.0 * h6, &k2)
        .axpy(2.0 * h6, &k3)
        .axpy(h6, &k4))
}
