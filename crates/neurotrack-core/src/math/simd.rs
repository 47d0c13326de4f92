//! [`F64x`]: `N` lanes of `f64` as a plain array, every operation a loop over the lanes.
//!
//! The loops have no dependencies between lanes, so the compiler turns each into one vector
//! instruction of the widest kind the function it is inlined into may use (SSE2 on the x86-64
//! baseline; AVX2 or AVX-512 inside the `#[target_feature]` kernels of
//! [`crate::lanes::kernel`]). The arithmetic is lane-wise IEEE 754 whatever the instructions, so
//! every lane equals the `f64` computation bit for bit.

use super::real::{exponent_field, pow2i_bits, sqrt_f64, Mask, Real};
use core::ops::SubAssign;
use core::ops::{Add, AddAssign, BitAnd, BitOr, Div, DivAssign, Mul, MulAssign, Neg, Not, Sub};

/// `N` lanes of `f64`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct F64x<const N: usize>(pub [f64; N]);

/// `N` lane-wise booleans, the [`Mask`] of [`F64x`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MaskX<const N: usize>(pub [bool; N]);

macro_rules! lanewise {
    ($n:ident, |$i:ident| $e:expr) => {{
        let mut out = [Default::default(); $n];
        let mut $i = 0;
        while $i < $n {
            out[$i] = $e;
            $i += 1;
        }
        out
    }};
}

macro_rules! binary {
    ($($tr:ident $f:ident $atr:ident $af:ident $op:tt),*) => {$(
        impl<const N: usize> $tr for F64x<N> {
            type Output = Self;
            #[inline(always)]
            fn $f(self, o: Self) -> Self {
                F64x(lanewise!(N, |i| self.0[i] $op o.0[i]))
            }
        }
        impl<const N: usize> $atr for F64x<N> {
            #[inline(always)]
            fn $af(&mut self, o: Self) {
                *self = *self $op o;
            }
        }
    )*};
}

binary!(Add add AddAssign add_assign +, Sub sub SubAssign sub_assign -,
        Mul mul MulAssign mul_assign *, Div div DivAssign div_assign /);

impl<const N: usize> Neg for F64x<N> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        F64x(lanewise!(N, |i| -self.0[i]))
    }
}

impl<const N: usize> num_traits::Zero for F64x<N> {
    #[inline(always)]
    fn zero() -> Self {
        F64x([0.0; N])
    }
    #[inline(always)]
    fn is_zero(&self) -> bool {
        self.0.iter().all(|x| *x == 0.0)
    }
}

impl<const N: usize> num_traits::One for F64x<N> {
    #[inline(always)]
    fn one() -> Self {
        F64x([1.0; N])
    }
}

macro_rules! mask_op {
    ($($tr:ident $f:ident $op:tt),*) => {$(
        impl<const N: usize> $tr for MaskX<N> {
            type Output = Self;
            #[inline(always)]
            fn $f(self, o: Self) -> Self {
                MaskX(lanewise!(N, |i| self.0[i] $op o.0[i]))
            }
        }
    )*};
}

mask_op!(BitAnd bitand &, BitOr bitor |);

impl<const N: usize> Not for MaskX<N> {
    type Output = Self;
    #[inline(always)]
    fn not(self) -> Self {
        MaskX(lanewise!(N, |i| !self.0[i]))
    }
}

impl<const N: usize> Mask for MaskX<N> {
    #[inline(always)]
    fn splat(b: bool) -> Self {
        MaskX([b; N])
    }
    #[inline(always)]
    fn bits(self) -> u64 {
        let mut b = 0;
        for (i, m) in self.0.iter().enumerate() {
            b |= (*m as u64) << i;
        }
        b
    }
}

impl<const N: usize> Real for F64x<N> {
    const LANES: usize = N;
    type Mask = MaskX<N>;

    #[inline(always)]
    fn splat(x: f64) -> Self {
        F64x([x; N])
    }
    #[inline(always)]
    fn from_fn(f: impl FnMut(usize) -> f64) -> Self {
        F64x(core::array::from_fn(f))
    }
    #[inline(always)]
    fn lane(self, i: usize) -> f64 {
        self.0[i]
    }
    #[inline(always)]
    fn lt(self, o: Self) -> MaskX<N> {
        MaskX(lanewise!(N, |i| self.0[i] < o.0[i]))
    }
    #[inline(always)]
    fn le(self, o: Self) -> MaskX<N> {
        MaskX(lanewise!(N, |i| self.0[i] <= o.0[i]))
    }
    #[inline(always)]
    fn gt(self, o: Self) -> MaskX<N> {
        MaskX(lanewise!(N, |i| self.0[i] > o.0[i]))
    }
    #[inline(always)]
    fn select(m: MaskX<N>, t: Self, f: Self) -> Self {
        F64x(lanewise!(N, |i| if m.0[i] { t.0[i] } else { f.0[i] }))
    }
    #[inline(always)]
    fn abs(self) -> Self {
        F64x(lanewise!(N, |i| f64::from_bits(
            self.0[i].to_bits() & !(1 << 63)
        )))
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        F64x(lanewise!(N, |i| sqrt_f64(self.0[i])))
    }
    #[inline(always)]
    fn pow2i(self) -> Self {
        F64x(lanewise!(N, |i| f64::from_bits(pow2i_bits(self.0[i]))))
    }
    #[inline(always)]
    fn exponent_field(self) -> Self {
        F64x(lanewise!(N, |i| exponent_field(self.0[i])))
    }
}
