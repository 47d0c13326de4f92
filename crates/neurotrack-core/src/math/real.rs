//! The lane scalar: the operations every law, the integrator and the math functions are written
//! over, so that one source serves one lane (`f64`) and several ([`F64x`](super::F64x)).
//!
//! Every operation is lane-wise IEEE 754 arithmetic (correctly rounded `+ - * /` and `sqrt`, no
//! fused multiply-add: Rust never contracts `a * b + c`), so lane `i` of any width computes the
//! bits that the `f64` instantiation computes for the same input.

use core::fmt::Debug;
use core::ops::SubAssign;
use core::ops::{Add, AddAssign, BitAnd, BitOr, Div, DivAssign, Mul, MulAssign, Neg, Not, Sub};

/// A lane-wise boolean: `bool` for one lane, an array of them for several.
pub trait Mask: Copy + BitAnd<Output = Self> + BitOr<Output = Self> + Not<Output = Self> {
    /// The same value in every lane.
    fn splat(b: bool) -> Self;
    /// Bit `i` is lane `i`.
    fn bits(self) -> u64;
    /// Whether any lane is set.
    #[inline(always)]
    fn any(self) -> bool {
        self.bits() != 0
    }
}

impl Mask for bool {
    #[inline(always)]
    fn splat(b: bool) -> Self {
        b
    }
    #[inline(always)]
    fn bits(self) -> u64 {
        self as u64
    }
}

/// A real number with [`Real::LANES`] lanes: nalgebra's scalar requirements (so that vectors and
/// matrices of it work), lane-wise comparisons and selection, and the few operations from which
/// [`crate::math`] builds `exp`, `sin` and `cos`.
pub trait Real:
    Copy
    + PartialEq
    + Debug
    + 'static
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
    + DivAssign
    + num_traits::Zero
    + num_traits::One
{
    /// The number of lanes.
    const LANES: usize;
    /// A lane-wise boolean.
    type Mask: Mask;

    /// `x` in every lane.
    fn splat(x: f64) -> Self;
    /// Lane `i` is `f(i)`.
    fn from_fn(f: impl FnMut(usize) -> f64) -> Self;
    /// Lane `i`.
    fn lane(self, i: usize) -> f64;
    /// `self < other`, lane-wise (false where either is NaN).
    fn lt(self, other: Self) -> Self::Mask;
    /// `self <= other`, lane-wise.
    fn le(self, other: Self) -> Self::Mask;
    /// `self > other`, lane-wise.
    fn gt(self, other: Self) -> Self::Mask;
    /// `if_true` where `mask` is set, else `if_false`, lane-wise.
    fn select(mask: Self::Mask, if_true: Self, if_false: Self) -> Self;
    /// `|x|`, lane-wise (clears the sign bit).
    fn abs(self) -> Self;
    /// The correctly rounded square root, lane-wise.
    fn sqrt(self) -> Self;
    /// `2^k` for an integer-valued `k` in `[-1022, 1023]`, lane-wise (built from its bits).
    fn pow2i(self) -> Self;
    /// The biased exponent field of `x` (`0` to `2047`), as a real, lane-wise.
    fn exponent_field(self) -> Self;

    /// The lanes that are finite (NaN is not).
    #[inline(always)]
    fn finite(self) -> Self::Mask {
        self.abs().le(Self::splat(f64::MAX))
    }
    /// The finite lanes as a bit mask.
    #[inline(always)]
    fn finite_bits(self) -> u64 {
        self.finite().bits()
    }
}

/// The bits of `2^k` for an integer-valued `k` in `[-1022, 1023]`: the exponent field `k + 1023`,
/// taken from `k + 1.5 * 2^52` (whose low bits are `k` in two's complement).
#[inline(always)]
pub(crate) fn pow2i_bits(k: f64) -> u64 {
    (k + super::TOINT).to_bits().wrapping_add(1023) << 52
}

/// The biased exponent field of `x` as a real.
#[inline(always)]
pub(crate) fn exponent_field(x: f64) -> f64 {
    ((x.to_bits() >> 52) & 0x7ff) as u32 as f64
}

/// The correctly rounded square root of one `f64`: the platform's instruction with `std`, the
/// `libm` crate's (also correctly rounded, so the same bits) without.
#[inline(always)]
pub(crate) fn sqrt_f64(x: f64) -> f64 {
    #[cfg(feature = "std")]
    {
        x.sqrt()
    }
    #[cfg(not(feature = "std"))]
    {
        libm::sqrt(x)
    }
}

impl Real for f64 {
    const LANES: usize = 1;
    type Mask = bool;

    #[inline(always)]
    fn splat(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn from_fn(mut f: impl FnMut(usize) -> f64) -> Self {
        f(0)
    }
    #[inline(always)]
    fn lane(self, _i: usize) -> f64 {
        self
    }
    #[inline(always)]
    fn lt(self, other: Self) -> bool {
        self < other
    }
    #[inline(always)]
    fn le(self, other: Self) -> bool {
        self <= other
    }
    #[inline(always)]
    fn gt(self, other: Self) -> bool {
        self > other
    }
    #[inline(always)]
    fn select(mask: bool, if_true: Self, if_false: Self) -> Self {
        if mask {
            if_true
        } else {
            if_false
        }
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64::from_bits(self.to_bits() & !(1 << 63))
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        sqrt_f64(self)
    }
    #[inline(always)]
    fn pow2i(self) -> Self {
        f64::from_bits(pow2i_bits(self))
    }
    #[inline(always)]
    fn exponent_field(self) -> Self {
        exponent_field(self)
    }
}
