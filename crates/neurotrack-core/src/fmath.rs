//! Scalar math that works with and without `std`.
//!
//! With the `std` feature the platform implementations are used (they are the fastest); without
//! it the pure-Rust `libm` crate provides the same functions, so the core builds for `no_std`
//! targets such as a robot's micro-controller. The feature `pure-libm` uses the `libm` crate
//! with `std` too (an experiment: another valid libm).

macro_rules! unary {
    ($($name:ident => $libm:ident),*) => {$(
        #[doc = concat!("`", stringify!($name), "(x)` for `f64`, with or without `std`.")]
        #[inline(always)]
        pub fn $name(x: f64) -> f64 {
            #[cfg(all(feature = "std", not(feature = "pure-libm")))]
            { x.$name() }
            #[cfg(any(not(feature = "std"), feature = "pure-libm"))]
            { libm::$libm(x) }
        }
    )*};
}

unary!(sin => sin, cos => cos, exp => exp, sqrt => sqrt, ln => log, asin => asin);

/// `atan2(y, x)` for `f64`, with or without `std`.
#[inline(always)]
pub fn atan2(y: f64, x: f64) -> f64 {
    #[cfg(all(feature = "std", not(feature = "pure-libm")))]
    {
        y.atan2(x)
    }
    #[cfg(any(not(feature = "std"), feature = "pure-libm"))]
    {
        libm::atan2(y, x)
    }
}

/// `sin(x)/x` with its limit 1 at 0 (the paper's `sc`, Notation and eq. (8)).
#[inline(always)]
pub fn sinc(x: f64) -> f64 {
    if x.abs() < 1e-6 {
        1.0 - x * x / 6.0
    } else {
        sin(x) / x
    }
}

/// Wrap an angle to `(-pi, pi]`.
#[inline]
pub fn wrap_angle(a: f64) -> f64 {
    let two_pi = 2.0 * core::f64::consts::PI;
    let mut r = a - two_pi * libm::floor((a + core::f64::consts::PI) / two_pi);
    if r <= -core::f64::consts::PI {
        r += two_pi;
    }
    r
}
