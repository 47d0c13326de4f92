//! The functions the loop calls on one `f64` only (the reference's tangent angle, the measurement
//! noise, the FOSM law): `ln`, `atan2` and `asin`, ported from fdlibm (Sun Microsystems, 1993;
//! `e_log.c`, `s_atan.c`, `e_atan2.c`, `e_asin.c`, as in FreeBSD's msun and musl), with their
//! branches, each within 1 ulp.

// fdlibm's constants as published: each decimal converts (correctly rounded) to the bits in
// its comment, which the accuracy test (tests/math_accuracy.rs) relies on.
#![allow(clippy::excessive_precision, clippy::approx_constant)]

use super::real::sqrt_f64;

const LN2_HI: f64 = 6.931_471_803_691_238_164_90e-1; // 0x3fe62e42 fee00000
const LN2_LO: f64 = 1.908_214_929_270_587_700_02e-10; // 0x3dea39ef 35793c76
const TWO54: f64 = 1.801_439_850_948_198_4e16;
const LG1: f64 = 6.666_666_666_666_735_130e-1; // 3FE55555 55555593
const LG2: f64 = 3.999_999_999_940_941_908e-1; // 3FD99999 9997FA04
const LG3: f64 = 2.857_142_874_366_239_149e-1; // 3FD24924 94229359
const LG4: f64 = 2.222_219_843_214_978_396e-1; // 3FCC71C5 1D8E78AF
const LG5: f64 = 1.818_357_216_161_805_012e-1; // 3FC74664 96CB03DE
const LG6: f64 = 1.531_383_769_920_937_332e-1; // 3FC39A09 D078C69F
const LG7: f64 = 1.479_819_860_511_658_591e-1; // 3FC2F112 DF3E5244

#[inline(always)]
fn high_word(x: f64) -> i32 {
    (x.to_bits() >> 32) as i32
}

#[inline(always)]
fn with_high_word(x: f64, hi: i32) -> f64 {
    f64::from_bits(((hi as u32 as u64) << 32) | (x.to_bits() & 0xffff_ffff))
}

/// The natural logarithm (fdlibm's `e_log.c`): `x = 2^k (1 + f)` with `sqrt(2)/2 < 1 + f <
/// sqrt(2)`, `ln(1 + f) = 2s + s R(s^2)` with `s = f / (2 + f)` and a degree-14 Remez polynomial.
pub fn ln(x: f64) -> f64 {
    let mut x = x;
    let mut hx = high_word(x);
    let lx = x.to_bits() as u32;
    let mut k: i32 = 0;
    if hx < 0x0010_0000 {
        if ((hx & 0x7fff_ffff) as u32 | lx) == 0 {
            return f64::NEG_INFINITY;
        }
        if hx < 0 {
            return f64::NAN;
        }
        // Subnormal: scale up.
        k -= 54;
        x *= TWO54;
        hx = high_word(x);
    }
    if hx >= 0x7ff0_0000 {
        return x + x;
    }
    k += (hx >> 20) - 1023;
    hx &= 0x000f_ffff;
    let i = (hx + 0x95f64) & 0x10_0000;
    x = with_high_word(x, hx | (i ^ 0x3ff0_0000));
    k += i >> 20;
    let f = x - 1.0;
    let dk = k as f64;
    if (0x000f_ffff & (2 + hx)) < 3 {
        // |f| < 2^-20
        if f == 0.0 {
            return if k == 0 {
                0.0
            } else {
                dk * LN2_HI + dk * LN2_LO
            };
        }
        let r = f * f * (0.5 - 0.333_333_333_333_333_33 * f);
        return if k == 0 {
            f - r
        } else {
            dk * LN2_HI - ((r - dk * LN2_LO) - f)
        };
    }
    let s = f / (2.0 + f);
    let z = s * s;
    let w = z * z;
    let i = (hx - 0x6147a) | (0x6b851 - hx);
    let t1 = w * (LG2 + w * (LG4 + w * LG6));
    let t2 = z * (LG1 + w * (LG3 + w * (LG5 + w * LG7)));
    let r = t2 + t1;
    if i > 0 {
        let hfsq = 0.5 * f * f;
        if k == 0 {
            f - (hfsq - s * (hfsq + r))
        } else {
            dk * LN2_HI - ((hfsq - (s * (hfsq + r) + dk * LN2_LO)) - f)
        }
    } else if k == 0 {
        f - s * (f - r)
    } else {
        dk * LN2_HI - ((s * (f - r) - dk * LN2_LO) - f)
    }
}

const ATAN_HI: [f64; 4] = [
    4.636_476_090_008_060_935_15e-1, // atan(0.5) hi
    7.853_981_633_974_482_789_99e-1, // atan(1.0) hi
    9.827_937_232_473_290_540_82e-1, // atan(1.5) hi
    1.570_796_326_794_896_558_00e0,  // atan(inf) hi
];
const ATAN_LO: [f64; 4] = [
    2.269_877_745_296_168_709_24e-17,
    3.061_616_997_868_383_017_93e-17,
    1.390_331_103_123_099_845_16e-17,
    6.123_233_995_736_766_035_87e-17,
];
const AT: [f64; 11] = [
    3.333_333_333_333_293_180_27e-1,
    -1.999_999_999_987_648_324_76e-1,
    1.428_571_427_250_346_637_11e-1,
    -1.111_111_040_546_235_578_80e-1,
    9.090_887_133_436_506_561_96e-2,
    -7.691_876_205_044_829_994_95e-2,
    6.661_073_137_387_531_206_69e-2,
    -5.833_570_133_790_573_486_45e-2,
    4.976_877_994_615_932_360_17e-2,
    -3.653_157_274_421_691_552_70e-2,
    1.628_582_011_536_578_236_23e-2,
];

/// The arc tangent (fdlibm's `s_atan.c`): reduced to `[0, 7/16]` by `atan(1/2)`, `atan(1)`,
/// `atan(3/2)` or `atan(inf)` and a degree-22 odd polynomial.
pub fn atan(x: f64) -> f64 {
    let hx = high_word(x);
    let ix = hx & 0x7fff_ffff;
    if ix >= 0x4410_0000 {
        // |x| >= 2^66
        if x.is_nan() {
            return x + x;
        }
        let z = ATAN_HI[3] + ATAN_LO[3];
        return if hx > 0 { z } else { -z };
    }
    let (x, id) = if ix < 0x3fdc_0000 {
        // |x| < 7/16
        if ix < 0x3e40_0000 {
            return x;
        }
        (x, None)
    } else {
        let x = f64::from_bits(x.to_bits() & !(1 << 63));
        if ix < 0x3ff3_0000 {
            if ix < 0x3fe6_0000 {
                ((2.0 * x - 1.0) / (2.0 + x), Some(0))
            } else {
                ((x - 1.0) / (x + 1.0), Some(1))
            }
        } else if ix < 0x4003_8000 {
            ((x - 1.5) / (1.0 + 1.5 * x), Some(2))
        } else {
            (-1.0 / x, Some(3))
        }
    };
    let z = x * x;
    let w = z * z;
    let s1 = z * (AT[0] + w * (AT[2] + w * (AT[4] + w * (AT[6] + w * (AT[8] + w * AT[10])))));
    let s2 = w * (AT[1] + w * (AT[3] + w * (AT[5] + w * (AT[7] + w * AT[9]))));
    match id {
        None => x - x * (s1 + s2),
        Some(id) => {
            let z = ATAN_HI[id] - ((x * (s1 + s2) - ATAN_LO[id]) - x);
            if hx < 0 {
                -z
            } else {
                z
            }
        }
    }
}

const PI: f64 = 3.141_592_653_589_793_116_0e0;
const PI_LO: f64 = 1.224_646_799_147_353_177_2e-16;
const PI_O_2: f64 = 1.570_796_326_794_896_558_0e0;
const PI_O_4: f64 = 7.853_981_633_974_482_790_0e-1;

/// `atan2(y, x)` in `[-pi, pi]` (fdlibm's `e_atan2.c`).
pub fn atan2(y: f64, x: f64) -> f64 {
    if x.is_nan() || y.is_nan() {
        return x + y;
    }
    let (hx, lx) = (high_word(x), x.to_bits() as u32);
    let (hy, ly) = (high_word(y), y.to_bits() as u32);
    let (ix, iy) = (hx & 0x7fff_ffff, hy & 0x7fff_ffff);
    if ((hx.wrapping_sub(0x3ff0_0000)) as u32 | lx) == 0 {
        return atan(y); // x = 1
    }
    let m = ((hy >> 31) & 1) | ((hx >> 30) & 2); // 2 sign(x) + sign(y)
    if (iy as u32 | ly) == 0 {
        return match m {
            0 | 1 => y,
            2 => PI,
            _ => -PI,
        };
    }
    if (ix as u32 | lx) == 0 {
        return if hy < 0 { -PI_O_2 } else { PI_O_2 };
    }
    if ix == 0x7ff0_0000 {
        return if iy == 0x7ff0_0000 {
            [PI_O_4, -PI_O_4, 3.0 * PI_O_4, -3.0 * PI_O_4][m as usize]
        } else {
            [0.0, -0.0, PI, -PI][m as usize]
        };
    }
    if iy == 0x7ff0_0000 {
        return if hy < 0 { -PI_O_2 } else { PI_O_2 };
    }
    let k = (iy - ix) >> 20;
    let (z, m) = if k > 60 {
        (PI_O_2 + 0.5 * PI_LO, m & 1)
    } else if hx < 0 && k < -60 {
        (0.0, m)
    } else {
        (atan(f64::from_bits((y / x).to_bits() & !(1 << 63))), m)
    };
    match m {
        0 => z,
        1 => -z,
        2 => PI - (z - PI_LO),
        _ => (z - PI_LO) - PI,
    }
}

const PIO2_HI: f64 = 1.570_796_326_794_896_558_00e0;
const PIO2_LO: f64 = 6.123_233_995_736_766_035_87e-17;
const PIO4_HI: f64 = 7.853_981_633_974_482_789_99e-1;
const PS0: f64 = 1.666_666_666_666_666_574_15e-1;
const PS1: f64 = -3.255_658_186_224_009_154_05e-1;
const PS2: f64 = 2.012_125_321_348_629_258_81e-1;
const PS3: f64 = -4.005_553_450_067_941_140_27e-2;
const PS4: f64 = 7.915_349_942_898_145_321_76e-4;
const PS5: f64 = 3.479_331_075_960_211_675_70e-5;
const QS1: f64 = -2.403_394_911_734_414_218_78e0;
const QS2: f64 = 2.020_945_760_233_505_694_71e0;
const QS3: f64 = -6.882_839_716_054_532_930_30e-1;
const QS4: f64 = 7.703_815_055_590_193_527_91e-2;

/// `R(t) = p(t) / q(t)`, the rational approximation of `(asin(x) - x) / x^3` at `t = x^2`.
#[inline(always)]
fn asin_r(t: f64) -> f64 {
    let p = t * (PS0 + t * (PS1 + t * (PS2 + t * (PS3 + t * (PS4 + t * PS5)))));
    let q = 1.0 + t * (QS1 + t * (QS2 + t * (QS3 + t * QS4)));
    p / q
}

/// The arc sine in `[-pi/2, pi/2]`, NaN outside `[-1, 1]` (fdlibm's `e_asin.c`).
pub fn asin(x: f64) -> f64 {
    let hx = high_word(x);
    let ix = hx & 0x7fff_ffff;
    if ix >= 0x3ff0_0000 {
        // |x| >= 1
        if ((ix - 0x3ff0_0000) as u32 | x.to_bits() as u32) == 0 {
            return x * PIO2_HI + x * PIO2_LO;
        }
        return f64::NAN;
    }
    if ix < 0x3fe0_0000 {
        // |x| < 0.5
        if ix < 0x3e40_0000 {
            return x;
        }
        return x + x * asin_r(x * x);
    }
    let w = 1.0 - f64::from_bits(x.to_bits() & !(1 << 63));
    let t = w * 0.5;
    let r = asin_r(t);
    let s = sqrt_f64(t);
    let t = if ix >= 0x3fef_3333 {
        // |x| > 0.975
        PIO2_HI - (2.0 * (s + s * r) - PIO2_LO)
    } else {
        let f = f64::from_bits(s.to_bits() & 0xffff_ffff_0000_0000);
        let c = (t - f * f) / (s + f);
        let p = 2.0 * s * r - (PIO2_LO - 2.0 * c);
        let q = PIO4_HI - 2.0 * f;
        PIO4_HI - (p - q)
    };
    if hx > 0 {
        t
    } else {
        -t
    }
}
