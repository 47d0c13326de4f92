//! The accuracy of neurotrack's own math (`neurotrack_core::math`) against a 256-bit reference
//! (the `astro-float` crate, an independent arbitrary-precision implementation), in ulps of the
//! exact result, over the argument ranges the closed loop sees and beyond; and the lanes of every
//! width equal the scalar function bit for bit.
//!
//! `cargo test -p neurotrack-core --release --test math_accuracy -- --nocapture` prints the
//! worst error of each function and range (the table in docs/performance.md, "Math").

use astro_float::{BigFloat, Consts, Radix, RoundingMode};
use neurotrack_core::math::{asin, atan, atan2, exp, ln, sin_cos, F64x, Real};

const P: usize = 256;
const RM: RoundingMode = RoundingMode::ToEven;

/// A deterministic stream of uniform numbers in [0, 1) (SplitMix64).
struct Stream(u64);

impl Stream {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

struct Reference {
    cc: Consts,
}

impl Reference {
    fn new() -> Self {
        Self {
            cc: Consts::new().expect("constants cache"),
        }
    }

    /// `x` exactly (a subnormal is scaled into the normal range first: the reference's own
    /// conversion of subnormals is not relied on).
    fn big(x: f64) -> BigFloat {
        if x != 0.0 && x.abs() < 1e-300 {
            let s = 2f64.powi(200);
            BigFloat::from_f64(x * s, P).div(&BigFloat::from_f64(s, P), P, RM)
        } else {
            BigFloat::from_f64(x, P)
        }
    }

    fn nearest_f64(&mut self, b: &BigFloat) -> f64 {
        b.format(Radix::Dec, RM, &mut self.cc)
            .expect("format")
            .parse()
            .expect("a decimal number")
    }

    /// `|computed - exact|` in units of the last place of `exact` (as an `f64`: the spacing of
    /// doubles at `exact`, subnormal spacing below 2^-1022).
    fn ulps(&mut self, computed: f64, exact: &BigFloat) -> f64 {
        let e = self.nearest_f64(exact);
        assert!(e.is_finite() && computed.is_finite(), "{computed} vs {e}");
        let a = e.abs();
        // The exponent of |exact|: that of its nearest double, one lower if that double is a
        // power of two above |exact|.
        let mut k = ((a.to_bits() >> 52) as i32 - 1023).max(-1022);
        if a.to_bits() & ((1 << 52) - 1) == 0 && a != 0.0 {
            let below = Self::big(a).sub(&exact.abs(), P, RM);
            if below.is_positive() && !below.is_zero() {
                k -= 1;
            }
        }
        // 2^(k - 52), built from normal doubles (a subnormal's conversion is not relied on).
        let e = k.max(-1022) - 52;
        let pow2 = |e: i32| BigFloat::from_f64(f64::from_bits(((e + 1023) as u64) << 52), P);
        let shift = if e < 0 { 200 } else { -200 };
        let ulp = pow2(e + shift).div(&pow2(shift), P, RM);
        let diff = Self::big(computed).sub(exact, P, RM).abs();
        let ratio = diff.div(&ulp, P, RM);
        self.nearest_f64(&ratio)
    }
}

/// The worst error of `f` against `exact` over `xs`, printed and returned.
fn worst(
    name: &str,
    xs: impl Iterator<Item = f64>,
    mut f: impl FnMut(f64) -> f64,
    mut exact: impl FnMut(&mut Reference, f64) -> BigFloat,
) -> f64 {
    let mut r = Reference::new();
    let (mut w, mut at, mut n) = (0.0f64, f64::NAN, 0);
    for x in xs {
        let e = exact(&mut r, x);
        let u = r.ulps(f(x), &e);
        if u > w {
            (w, at) = (u, x);
        }
        n += 1;
    }
    println!("{name:<34} {n:>6} points  worst {w:.3} ulp  (at x = {at:e})");
    w
}

fn grid(lo: f64, hi: f64, n: usize, seed: u64) -> impl Iterator<Item = f64> {
    let mut s = Stream(seed);
    (0..n).map(move |_| s.uniform(lo, hi))
}

/// Points a relative 2^-18 ... 2^-46 from multiples of pi/2: the reduction's first round
/// cancels more than 16 bits there and its second round is taken, but not its third (which
/// [`near_multiples_of_pio2`]'s points, a few ulps away, always take).
fn between_multiples_of_pio2(n: usize) -> impl Iterator<Item = f64> {
    (1..=n).flat_map(|k| {
        let m = k as f64 * core::f64::consts::FRAC_PI_2;
        [18, 25, 32, 39, 46].into_iter().flat_map(move |e| {
            let d = 2f64.powi(-e);
            [m * (1.0 + d), m * (1.0 - d), -m * (1.0 + d)]
        })
    })
}

/// Points within a few ulps of multiples of pi/2, where the reduction cancels most.
fn near_multiples_of_pio2(n: usize) -> impl Iterator<Item = f64> {
    (1..=n).flat_map(|k| {
        let m = k as f64 * core::f64::consts::FRAC_PI_2;
        let b = m.to_bits();
        [m, f64::from_bits(b + 1), f64::from_bits(b - 1), -m]
    })
}

#[test]
fn sin_and_cos_are_within_one_ulp() {
    let pio2 = |r: &mut Reference, x: f64| -> (BigFloat, BigFloat) {
        let b = Reference::big(x);
        (b.sin(P, RM, &mut r.cc), b.cos(P, RM, &mut r.cc))
    };
    let ranges: Vec<(&str, Vec<f64>)> = vec![
        ("[-pi/4, pi/4]", grid(-0.785, 0.785, 4000, 1).collect()),
        (
            "[-100, 100] (headings, e1)",
            grid(-100.0, 100.0, 6000, 2).collect(),
        ),
        (
            "[-2e5, 2e5] (disturbance phases)",
            grid(-2e5, 2e5, 3000, 3).collect(),
        ),
        (
            "near multiples of pi/2",
            near_multiples_of_pio2(500).collect(),
        ),
        (
            "2^-18 to 2^-46 from multiples of pi/2",
            between_multiples_of_pio2(200).collect(),
        ),
        (
            "[1.6e6, 1e9] (Payne-Hanek)",
            grid(1.6e6, 1e9, 1000, 4).collect(),
        ),
        (
            "|x| up to 1e300 (Payne-Hanek)",
            grid(0.0, 300.0, 500, 5).map(|e| 10f64.powf(e)).collect(),
        ),
        ("tiny |x| < 1e-8", grid(-1e-8, 1e-8, 500, 6).collect()),
    ];
    for (name, xs) in ranges {
        let ws = worst(
            &format!("sin {name}"),
            xs.iter().copied(),
            |x| sin_cos(x).0,
            |r, x| pio2(r, x).0,
        );
        let wc = worst(
            &format!("cos {name}"),
            xs.iter().copied(),
            |x| sin_cos(x).1,
            |r, x| pio2(r, x).1,
        );
        assert!(ws <= 1.0 && wc <= 1.0, "{name}: sin {ws} ulp, cos {wc} ulp");
    }
}

#[test]
fn exp_is_within_one_ulp() {
    let ranges = [
        ("[-1, 1]", -1.0, 1.0),
        ("[-60, 60] (sigmoid exponents)", -60.0, 60.0),
        ("[-708, 709] (normal results)", -708.0, 709.7),
        ("[-745, -708] (subnormal results)", -745.0, -708.5),
    ];
    for (i, (name, lo, hi)) in ranges.into_iter().enumerate() {
        let w = worst(
            &format!("exp {name}"),
            grid(lo, hi, 6000, 10 + i as u64),
            exp,
            |r, x| Reference::big(x).exp(P, RM, &mut r.cc),
        );
        // Subnormal results have fewer bits: fdlibm rounds them once, within 1 ulp of their
        // (coarser) spacing.
        assert!(w <= 1.0, "exp {name}: {w} ulp");
    }
}

#[test]
fn ln_atan2_and_asin_are_within_one_ulp() {
    let w = worst(
        "ln (0, 1] (Box-Muller)",
        grid(0.0, 1.0, 6000, 20).map(|u| 1.0 - u),
        ln,
        |r, x| Reference::big(x).ln(P, RM, &mut r.cc),
    );
    assert!(w <= 1.0, "ln: {w}");
    let w = worst(
        "ln [1e-300, 1e300]",
        grid(-300.0, 300.0, 3000, 21).map(|e| 10f64.powf(e)),
        ln,
        |r, x| Reference::big(x).ln(P, RM, &mut r.cc),
    );
    assert!(w <= 1.0, "ln: {w}");
    let w = worst(
        "atan [-1e3, 1e3]",
        grid(-1e3, 1e3, 6000, 24),
        atan,
        |r, x| Reference::big(x).atan(P, RM, &mut r.cc),
    );
    assert!(w <= 1.0, "atan: {w}");
    let w = worst("asin [-1, 1]", grid(-1.0, 1.0, 6000, 22), asin, |r, x| {
        Reference::big(x).asin(P, RM, &mut r.cc)
    });
    assert!(w <= 1.0, "asin: {w}");
    // atan2 on points all around the circle and at all scales: atan(y/x) moved to the quadrant.
    let mut s = Stream(23);
    let pts: Vec<(f64, f64)> = (0..6000)
        .map(|_| {
            let a = s.uniform(-3.2, 3.2);
            let m = 10f64.powf(s.uniform(-5.0, 5.0));
            (m * a.sin(), m * s.uniform(0.2, 5.0) * a.cos())
        })
        .collect();
    let mut r = Reference::new();
    let (mut w, mut at) = (0.0f64, (0.0, 0.0));
    for &(y, x) in &pts {
        let by = Reference::big(y);
        let bx = Reference::big(x);
        let pi = r.cc.pi(P, RM);
        let base = by.div(&bx, P, RM).atan(P, RM, &mut r.cc);
        let exact = if x > 0.0 {
            base
        } else if y >= 0.0 {
            base.add(&pi, P, RM)
        } else {
            base.sub(&pi, P, RM)
        };
        let u = r.ulps(atan2(y, x), &exact);
        if u > w {
            (w, at) = (u, (y, x));
        }
    }
    println!(
        "{:<34} {:>6} points  worst {w:.3} ulp  (at (y, x) = {at:?})",
        "atan2 (all quadrants)",
        pts.len()
    );
    // fdlibm's atan2 rounds `pi - atan(|y/x|)` once more in the left half-plane, so its bound
    // there is about 1.5 ulp, not 1 (it runs once per run, for theta_d(0), not in the loop).
    assert!(w <= 1.5, "atan2: {w}");
}

#[test]
fn special_values_are_those_of_ieee_754() {
    let (s, c) = sin_cos(0.0f64);
    assert_eq!((s.to_bits(), c), (0.0f64.to_bits(), 1.0));
    assert_eq!(sin_cos(-0.0f64).0.to_bits(), (-0.0f64).to_bits());
    for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let (s, c) = sin_cos(x);
        assert!(s.is_nan() && c.is_nan(), "sin_cos({x})");
    }
    assert_eq!(exp(0.0f64), 1.0);
    assert_eq!(exp(f64::INFINITY), f64::INFINITY);
    assert_eq!(exp(f64::NEG_INFINITY), 0.0);
    assert_eq!(exp(710.0f64), f64::INFINITY);
    assert_eq!(exp(-800.0f64), 0.0);
    assert!(exp(f64::NAN).is_nan());
    assert_eq!(exp(-745.0f64), 5e-324);
    assert_eq!(ln(1.0), 0.0);
    assert_eq!(ln(0.0), f64::NEG_INFINITY);
    assert!(ln(-1.0).is_nan() && ln(f64::NAN).is_nan());
    assert_eq!(asin(1.0), core::f64::consts::FRAC_PI_2);
    assert!(asin(1.5).is_nan());
    assert_eq!(atan2(0.0, -1.0), core::f64::consts::PI);
    assert_eq!(atan2(1.0, 0.0), core::f64::consts::FRAC_PI_2);
    assert_eq!(atan2(-1.0, -1.0), -3.0 * core::f64::consts::FRAC_PI_4);
}

/// Inputs of every kind: ordinary, near multiples of pi/2, huge, tiny, signed zeros, NaN and
/// infinities, subnormal, beyond exp's limits.
fn mixed_inputs() -> Vec<f64> {
    let mut s = Stream(99);
    let mut v: Vec<f64> = (0..2000).map(|_| s.uniform(-50.0, 50.0)).collect();
    v.extend((0..200).map(|_| s.uniform(-1e7, 1e7)));
    v.extend((0..100).map(|_| 10f64.powf(s.uniform(-320.0, 308.0))));
    v.extend(near_multiples_of_pio2(50));
    v.extend([
        0.0,
        -0.0,
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        5e-324,
        f64::MAX,
        -f64::MAX,
        709.8,
        -745.2,
        1e300,
        -1e-300,
    ]);
    v
}

fn lanes_equal_scalar<const N: usize>() {
    let xs = mixed_inputs();
    for chunk in xs.chunks(N) {
        let x = F64x::<N>::from_fn(|i| chunk[i % chunk.len()]);
        let (s, c) = sin_cos(x);
        let e = exp(x);
        for i in 0..N {
            let xi = x.lane(i);
            let (si, ci) = sin_cos(xi);
            assert_eq!(
                s.lane(i).to_bits(),
                si.to_bits(),
                "sin lane {i} of {N}, x = {xi:e}"
            );
            assert_eq!(
                c.lane(i).to_bits(),
                ci.to_bits(),
                "cos lane {i} of {N}, x = {xi:e}"
            );
            assert_eq!(
                e.lane(i).to_bits(),
                exp(xi).to_bits(),
                "exp lane {i} of {N}, x = {xi:e}"
            );
        }
    }
}

#[test]
fn every_lane_of_every_width_is_the_scalar_function_bit_for_bit() {
    lanes_equal_scalar::<2>();
    lanes_equal_scalar::<4>();
    lanes_equal_scalar::<8>();
}

#[test]
fn the_platform_libm_agrees_to_about_an_ulp() {
    // Not a reference (glibc's own error is up to about 1 ulp): a check that nothing is grossly
    // wrong on the inputs that matter most, with the platform's functions as an independent
    // implementation.
    for x in grid(-30.0, 30.0, 20_000, 7) {
        let (s, c) = sin_cos(x);
        assert!((s - x.sin()).abs() <= 2.0 * f64::EPSILON, "sin {x}");
        assert!((c - x.cos()).abs() <= 2.0 * f64::EPSILON, "cos {x}");
        let e = exp(x);
        assert!(
            ((e - x.exp()) / x.exp()).abs() <= 2.0 * f64::EPSILON,
            "exp {x}"
        );
    }
}

#[test]
fn sin_cos_are_fdlibms_bits_as_the_libm_crate_computes_them() {
    // The `libm` crate is a port of musl's fdlibm: the same reduction (`__rem_pio2`: rounds of
    // 33 + 33 + 33 bits of pi/2, each taken only where the previous one cancelled) and the same
    // kernels, with no fused multiply-add. So it is an independent implementation of the very
    // algorithm `sin_cos` ports, and the two agree bit for bit; a change to the reduction's
    // rounds (even one that is more accurate) shows here. One difference by design: for
    // |x| <= pi/4 (no reduction, tail y = 0) musl's `__sin` takes the shorter `iy = 0` form
    // `x + v (S1 + z r)`, while `sin_cos` always evaluates the form with the tail, so `sin` is
    // compared where a reduction happens.
    let xs = grid(-1e5, 1e5, 200_000, 11)
        .chain(grid(-40.0, 40.0, 100_000, 12))
        // Every multiple of pi/2 of the medium range (|x| < 2^20 pi/2) with its neighbours:
        // among them are the doubles closest to a multiple, where the second round cancels
        // more than 49 bits and the third round is needed.
        .chain(near_multiples_of_pio2(1 << 20))
        .chain(between_multiples_of_pio2(2_000));
    let mut differ = 0;
    let mut first = None;
    for x in xs {
        let (s, c) = sin_cos(x);
        let reduced = x.abs() > core::f64::consts::FRAC_PI_4;
        if (reduced && s.to_bits() != libm::sin(x).to_bits())
            || c.to_bits() != libm::cos(x).to_bits()
        {
            differ += 1;
            first.get_or_insert(x);
        }
    }
    assert_eq!(
        differ, 0,
        "{differ} points differ from libm's bits, the first at x = {first:?}"
    );
}
