//! The lane scalar: `f64` (one lane) or simba's `WideF64x4` (four).

use simba::simd::{SimdBool, SimdRealField, WideF64x4};

/// The most lanes of any [`LaneReal`] (the size of the per-lane bookkeeping arrays).
pub const MAX_LANES: usize = 8;

/// A real number with `LANES` lanes, as the lane simulator needs it: nalgebra's
/// [`SimdRealField`] plus the transcendental functions of the models and lane access.
pub trait LaneReal: SimdRealField<Element = f64> + Copy {
    /// `(sin x, cos x)` per lane.
    fn lane_sin_cos(self) -> (Self, Self);
    /// `exp x` per lane.
    fn lane_exp(self) -> Self;
    /// A value whose lane `i` is `f(i)`.
    fn from_fn(f: impl FnMut(usize) -> f64) -> Self;

    /// Lane `i`.
    #[inline(always)]
    fn at(self, i: usize) -> f64 {
        self.extract(i)
    }

    /// The lanes that are finite, as a bit mask (bit `i` for lane `i`; NaN is not finite).
    #[inline(always)]
    fn finite_bits(self) -> u64 {
        self.simd_abs().simd_le(Self::splat(f64::MAX)).bitmask()
    }
}

/// One lane: the scalar core's own functions (the platform's libm with `std`, the `libm` crate
/// without), so a one-lane run is the scalar run bit for bit.
impl LaneReal for f64 {
    #[inline(always)]
    fn lane_sin_cos(self) -> (f64, f64) {
        (crate::math::sin(self), crate::math::cos(self))
    }
    #[inline(always)]
    fn lane_exp(self) -> f64 {
        crate::math::exp(self)
    }
    #[inline(always)]
    fn from_fn(mut f: impl FnMut(usize) -> f64) -> f64 {
        f(0)
    }
}

/// Four lanes. The arithmetic is lane-wise IEEE (correctly rounded, as the scalar path's), and by
/// default `exp`, `sin`, `cos` are the scalar core's own functions applied lane by lane, so each
/// lane is the scalar run bit for bit, for every controller (switching ones included). With the
/// feature `lanes-wide-math` they are the `wide` crate's vectorised polynomials instead (about
/// 1 ulp off libm): slower than the platform's libm on an x86-64 baseline build (SSE2), faster
/// only where `wide` is compiled for AVX2 (docs/performance.md, "Lanes").
impl LaneReal for WideF64x4 {
    #[inline(always)]
    fn lane_sin_cos(self) -> (Self, Self) {
        #[cfg(feature = "lanes-wide-math")]
        {
            let (s, c) = self.0.sin_cos();
            (WideF64x4(s), WideF64x4(c))
        }
        #[cfg(not(feature = "lanes-wide-math"))]
        {
            let a = self.0.to_array();
            (
                Self::from_fn(|i| crate::math::sin(a[i])),
                Self::from_fn(|i| crate::math::cos(a[i])),
            )
        }
    }
    #[inline(always)]
    fn lane_exp(self) -> Self {
        #[cfg(feature = "lanes-wide-math")]
        {
            WideF64x4(self.0.exp())
        }
        #[cfg(not(feature = "lanes-wide-math"))]
        {
            let a = self.0.to_array();
            Self::from_fn(|i| crate::math::exp(a[i]))
        }
    }
    #[inline(always)]
    fn from_fn(f: impl FnMut(usize) -> f64) -> Self {
        WideF64x4(wide::f64x4::from(core::array::from_fn::<f64, 4, _>(f)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(feature = "lanes-wide-math")]
    use simba::simd::SimdValue;

    #[test]
    #[cfg(not(feature = "lanes-wide-math"))]
    fn lane_transcendentals_are_the_scalar_ones() {
        for k in 0..4000 {
            let x = -60.0 + 0.03 * k as f64 + 1e-3;
            let v = WideF64x4::from_fn(|i| x + 0.0071 * i as f64);
            let (s, c) = v.lane_sin_cos();
            let ex = v.lane_exp();
            for i in 0..4 {
                let xi = v.at(i);
                assert_eq!(s.at(i).to_bits(), xi.lane_sin_cos().0.to_bits());
                assert_eq!(c.at(i).to_bits(), xi.lane_sin_cos().1.to_bits());
                assert_eq!(ex.at(i).to_bits(), xi.lane_exp().to_bits());
            }
        }
    }

    #[test]
    #[cfg(feature = "lanes-wide-math")]
    fn wide_transcendentals_agree_with_libm_to_a_few_ulp() {
        // sin, cos on the range the models see (headings of tens of rad), exp on the sigmoid
        // exponents (|c^T e| up to ~50 in the paper's configuration).
        let mut worst: f64 = 0.0;
        for k in 0..4000 {
            let x = -60.0 + 0.03 * k as f64 + 1e-3;
            let v = WideF64x4::from_fn(|i| x + 0.0071 * i as f64);
            let (s, c) = v.lane_sin_cos();
            let ex = (v * WideF64x4::splat(0.5)).lane_exp();
            for i in 0..4 {
                let xi = v.at(i);
                let rel = |a: f64, b: f64| (a - b).abs() / b.abs().max(1e-300);
                // sin and cos near their zeros: compare absolutely against 1.
                worst = worst
                    .max((s.at(i) - xi.sin()).abs())
                    .max((c.at(i) - xi.cos()).abs())
                    .max(rel(ex.at(i), (0.5 * xi).exp()));
            }
        }
        assert!(worst < 1e-14, "worst deviation {worst:e}");
    }

    #[test]
    fn finite_bits_flag_nan_and_infinities() {
        let v = WideF64x4::from_fn(|i| [1.0, f64::NAN, f64::INFINITY, -3.0][i]);
        assert_eq!(v.finite_bits(), 0b1001);
        assert_eq!(f64::NEG_INFINITY.finite_bits(), 0);
        assert_eq!(2.0f64.finite_bits(), 1);
    }
}
