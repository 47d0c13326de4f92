//! `exp`, ported from fdlibm's `e_exp.c` (Sun Microsystems, 1993/2004; as in FreeBSD's msun and
//! musl's `src/math/e_exp.c`): the reduction `x = k ln2 + r` with `ln2` in two parts, the
//! degree-5 Remez polynomial `R(r^2)` of `r (e^r + 1) / (e^r - 1)` (error below `2^-59`) and
//! `e^r = 1 + r + r c / (2 - c)`, scaled by `2^k`.
//!
//! Written once for every lane width, without branches: fdlibm's special ranges are the general
//! formula here (for `|x| <= ln2/2` the rounding gives `k = 0` and the same expression; tiny `x`
//! give `1 + x`), `2^k` is applied in two exact powers of two so that subnormal results are
//! rounded once, and the argument is clamped to `[-750, 710]`, beyond which the result is `0` or
//! `+inf` anyway (NaN stays NaN).

// fdlibm's constants as published: each decimal converts (correctly rounded) to the bits in
// its comment, which the accuracy test (tests/math_accuracy.rs) relies on.
#![allow(clippy::excessive_precision, clippy::approx_constant)]

use super::{Real, TOINT};

const LN2_HI: f64 = 6.931_471_803_691_238_164_90e-1; // 0x3fe62e42 fee00000
const LN2_LO: f64 = 1.908_214_929_270_587_700_02e-10; // 0x3dea39ef 35793c76
const INV_LN2: f64 = 1.442_695_040_888_963_387_00e0; // 0x3ff71547 652b82fe
const P1: f64 = 1.666_666_666_666_660_190_37e-1; // 0x3FC55555 5555553E
const P2: f64 = -2.777_777_777_701_559_338_42e-3; // 0xBF66C16C 16BEBD93
const P3: f64 = 6.613_756_321_437_934_361_17e-5; // 0x3F11566A AF25DE2C
const P4: f64 = -1.653_390_220_546_525_153_90e-6; // 0xBEBBBD41 C5D26BF1
const P5: f64 = 4.138_136_797_057_238_460_39e-8; // 0x3E663769 72BEA4D0

/// `e^x`, lane-wise, within 1 ulp (measured: docs/performance.md, "Math").
#[inline]
pub fn exp<T: Real>(x: T) -> T {
    let s = T::splat;
    let x = T::select(x.gt(s(710.0)), s(710.0), x);
    let x = T::select(x.lt(s(-750.0)), s(-750.0), x);
    // k = round(x / ln2), exact: |k| <= 1082.
    let k = (x * s(INV_LN2) + s(TOINT)) - s(TOINT);
    let hi = x - k * s(LN2_HI); // k * LN2_HI is exact (32 + 11 bits), and so is the difference
    let lo = k * s(LN2_LO);
    let r = hi - lo;
    let t = r * r;
    let c = r - t * (s(P1) + t * (s(P2) + t * (s(P3) + t * (s(P4) + t * s(P5)))));
    let y = s(1.0) - ((lo - (r * c) / (s(2.0) - c)) - hi);
    // 2^k = 2^k1 2^k2 with both in [-541, 512]: y 2^k1 is exact, the second product rounds once.
    let k1 = (k * s(0.5) + s(TOINT)) - s(TOINT);
    let k2 = k - k1;
    (y * k1.pow2i()) * k2.pow2i()
}
