//! The Payne-Hanek reduction of a large argument by `pi/2`, ported from fdlibm's `k_rem_pio2.c`
//! and the large-argument branch of `e_rem_pio2.c` (Sun Microsystems, 1993; as in FreeBSD's msun
//! and musl's `__rem_pio2_large.c`), for double precision (`prec = 1`, `jk = 4`): `2/pi` as
//! 24-bit chunks, only the chunks that matter modulo 8 multiplied out.

// fdlibm's constants as published: each decimal converts (correctly rounded) to the bits in
// its comment, which the accuracy test (tests/math_accuracy.rs) relies on.
#![allow(clippy::excessive_precision, clippy::approx_constant)]
// A port that keeps fdlibm's index arithmetic, so that it can be read against the original; `x - x`
// is its NaN for a non-finite argument.
#![allow(
    clippy::eq_op,
    clippy::explicit_counter_loop,
    clippy::needless_range_loop
)]

use libm::floor;

/// `2/pi` in 24-bit chunks: chunk `i` is bits `24 i` to `24 i + 23` after the binary point
/// (enough for every finite `f64`).
const IPIO2: [i32; 66] = [
    0xA2F983, 0x6E4E44, 0x1529FC, 0x2757D1, 0xF534DD, 0xC0DB62, 0x95993C, 0x439041, 0xFE5163,
    0xABDEBB, 0xC561B7, 0x246E3A, 0x424DD2, 0xE00649, 0x2EEA09, 0xD1921C, 0xFE1DEB, 0x1CB129,
    0xA73EE8, 0x8235F5, 0x2EBB44, 0x84E99C, 0x7026B4, 0x5F7E41, 0x3991D6, 0x398353, 0x39F49C,
    0x845F8B, 0xBDF928, 0x3B1FF8, 0x97FFDE, 0x05980F, 0xEF2F11, 0x8B5A0A, 0x6D1F6D, 0x367ECF,
    0x27CB09, 0xB74F46, 0x3F669E, 0x5FEA2D, 0x7527BA, 0xC7EBE5, 0xF17B3D, 0x0739F7, 0x8A5292,
    0xEA6BFB, 0x5FB11F, 0x8D5D08, 0x560330, 0x46FC7B, 0x6BABF0, 0xCFBC20, 0x9AF436, 0x1DA9E3,
    0x91615E, 0xE61B08, 0x659985, 0x5F14A0, 0x68408D, 0xFFD880, 0x4D7327, 0x310606, 0x1556CA,
    0x73A8C9, 0x60E27B, 0xC08C6B,
];

/// `pi/2` in 24-bit chunks.
const PIO2: [f64; 8] = [
    1.570_796_251_296_997_070_31e0,   // 0x3FF921FB 40000000
    7.549_789_415_861_596_353_35e-8,  // 0x3E74442D 00000000
    5.390_302_529_957_764_765_54e-15, // 0x3CF84698 80000000
    3.282_003_415_807_912_941_23e-22, // 0x3B78CC51 60000000
    1.270_655_753_080_676_073_49e-29, // 0x39F01B83 80000000
    1.229_333_089_811_113_289_32e-36, // 0x387A2520 40000000
    2.733_700_538_164_645_596_24e-44, // 0x36E38222 80000000
    2.167_416_838_778_048_194_44e-51, // 0x3569F31D 00000000
];

const TWO24: f64 = 16_777_216.0;
const TWON24: f64 = 5.960_464_477_539_062_5e-8;

/// `x 2^n`, exact unless the result over- or underflows (musl's `scalbn`).
fn scalbn(mut x: f64, mut n: i32) -> f64 {
    let p1023 = f64::from_bits(0x7fe << 52);
    let m969 = f64::from_bits(0x036 << 52); // 2^-1022 * 2^53
    if n > 1023 {
        x *= p1023;
        n -= 1023;
        if n > 1023 {
            x *= p1023;
            n = (n - 1023).min(1023);
        }
    } else if n < -1022 {
        x *= m969;
        n += 1022 - 53;
        if n < -1022 {
            x *= m969;
            n = (n + 1022 - 53).max(-1022);
        }
    }
    x * f64::from_bits(((0x3ff + n) as u64) << 52)
}

/// `x = n pi/2 + y0 + y1` for `|x| >= 2^20 pi/2`, with `|y0 + y1| <= pi/4` and `n` modulo 8 (its
/// sign that of `x`); NaN parts for a non-finite `x`.
pub(crate) fn rem_pio2_large(x: f64) -> (i32, f64, f64) {
    let bits = x.to_bits();
    let hx = (bits >> 32) as u32;
    let ix = hx & 0x7fff_ffff;
    if ix >= 0x7ff0_0000 {
        let y = x - x;
        return (0, y, y);
    }
    // z = scalbn(|x|, ilogb(x) - 23), split into three 24-bit pieces.
    let e0 = (ix >> 20) as i32 - 1046;
    let high = (ix as i32 - (e0 << 20)) as u32;
    let mut z = f64::from_bits(((high as u64) << 32) | (bits & 0xffff_ffff));
    let mut tx = [0.0; 3];
    for t in tx.iter_mut().take(2) {
        *t = (z as i32) as f64;
        z = (z - *t) * TWO24;
    }
    tx[2] = z;
    let mut nx = 3;
    while tx[nx - 1] == 0.0 {
        nx -= 1;
    }
    let (n, y0, y1) = reduce_chunks(&tx[..nx], e0);
    if (hx as i32) < 0 {
        (-n, -y0, -y1)
    } else {
        (n, y0, y1)
    }
}

/// fdlibm's `__kernel_rem_pio2` for `prec = 1`.
fn reduce_chunks(x: &[f64], e0: i32) -> (i32, f64, f64) {
    const JK: usize = 4;
    const JP: usize = JK;
    let jx = x.len() - 1;
    let jv = ((e0 - 3) / 24).max(0);
    let mut q0 = e0 - 24 * (jv + 1);
    let (mut f, mut q, mut fq) = ([0.0f64; 20], [0.0f64; 20], [0.0f64; 20]);
    let mut iq = [0i32; 20];
    let mut j = jv - jx as i32;
    for fi in f.iter_mut().take(jx + JK + 1) {
        *fi = if j < 0 { 0.0 } else { IPIO2[j as usize] as f64 };
        j += 1;
    }
    let product = |f: &[f64; 20], i: usize| (0..=jx).fold(0.0, |fw, j| fw + x[j] * f[jx + i - j]);
    for i in 0..=JK {
        q[i] = product(&f, i);
    }
    let mut jz = JK;
    loop {
        // Distill q[] into iq[], reversingly.
        let mut z = q[jz];
        let (mut i, mut j) = (0, jz);
        while j > 0 {
            let fw = ((TWON24 * z) as i32) as f64;
            iq[i] = (z - TWO24 * fw) as i32;
            z = q[j - 1] + fw;
            i += 1;
            j -= 1;
        }
        // n, modulo 8.
        z = scalbn(z, q0);
        z -= 8.0 * floor(z * 0.125);
        let mut n = z as i32;
        z -= n as f64;
        let mut ih = 0;
        if q0 > 0 {
            let i = iq[jz - 1] >> (24 - q0);
            n += i;
            iq[jz - 1] -= i << (24 - q0);
            ih = iq[jz - 1] >> (23 - q0);
        } else if q0 == 0 {
            ih = iq[jz - 1] >> 23;
        } else if z >= 0.5 {
            ih = 2;
        }
        if ih > 0 {
            // q > 0.5: take 1 - q.
            n += 1;
            let mut carry = 0;
            for v in iq.iter_mut().take(jz) {
                let j = *v;
                if carry == 0 {
                    if j != 0 {
                        carry = 1;
                        *v = 0x100_0000 - j;
                    }
                } else {
                    *v = 0xff_ffff - j;
                }
            }
            match q0 {
                1 => iq[jz - 1] &= 0x7f_ffff,
                2 => iq[jz - 1] &= 0x3f_ffff,
                _ => {}
            }
            if ih == 2 {
                z = 1.0 - z;
                if carry != 0 {
                    z -= scalbn(1.0, q0);
                }
            }
        }
        // Recompute with more chunks of 2/pi if everything cancelled.
        if z == 0.0 && (JK..jz).fold(0, |a, i| a | iq[i]) == 0 {
            let mut k = 1;
            while iq[JK - k] == 0 {
                k += 1;
            }
            for i in jz + 1..=jz + k {
                f[jx + i] = IPIO2[jv as usize + i] as f64;
                q[i] = product(&f, i);
            }
            jz += k;
            continue;
        }
        // Chop off zero terms, or split z into 24-bit chunks.
        if z == 0.0 {
            jz -= 1;
            q0 -= 24;
            while iq[jz] == 0 {
                jz -= 1;
                q0 -= 24;
            }
        } else {
            z = scalbn(z, -q0);
            if z >= TWO24 {
                let fw = ((TWON24 * z) as i32) as f64;
                iq[jz] = (z - TWO24 * fw) as i32;
                jz += 1;
                q0 += 24;
                iq[jz] = fw as i32;
            } else {
                iq[jz] = z as i32;
            }
        }
        // The chunks as reals, times pi/2.
        let mut fw = scalbn(1.0, q0);
        for i in (0..=jz).rev() {
            q[i] = fw * iq[i] as f64;
            fw *= TWON24;
        }
        for i in (0..=jz).rev() {
            let mut fw = 0.0;
            let mut k = 0;
            while k <= JP && k <= jz - i {
                fw += PIO2[k] * q[i + k];
                k += 1;
            }
            fq[jz - i] = fw;
        }
        let fw = (0..=jz).rev().fold(0.0, |a, i| a + fq[i]);
        let y0 = if ih == 0 { fw } else { -fw };
        let fw = (1..=jz).fold(fq[0] - fw, |a, i| a + fq[i]);
        let y1 = if ih == 0 { fw } else { -fw };
        return (n & 7, y0, y1);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `scalbn` is musl's: the `libm` crate's port of the same function is an independent
    /// implementation, bit for bit, over the whole exponent range (both overflow and both
    /// underflow steps, subnormal results, signs, zero, infinities and NaN).
    #[test]
    fn scalbn_is_musls_bit_for_bit() {
        let xs = [
            1.0,
            -1.5,
            3.141_592_653_589_793,
            1e300,
            -1e-300,
            f64::MAX,
            f64::MIN_POSITIVE,
            5e-324,
            -2.5e-310,
            0.0,
            -0.0,
            f64::INFINITY,
            f64::NAN,
        ];
        // And 400 doubles of every magnitude (random bit patterns, finite).
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let random = core::iter::from_fn(move || {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            Some(f64::from_bits(state))
        })
        .filter(|x| x.is_finite())
        .take(400);
        for x in xs.into_iter().chain(random) {
            for n in -2300..=2300 {
                let (a, b) = (scalbn(x, n), libm::scalbn(x, n));
                assert!(
                    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()),
                    "scalbn({x:e}, {n}) = {a:e}, musl {b:e}"
                );
            }
        }
    }
}
