//! Convergence order of the classical RK4 step.

use nalgebra::{Vector1, Vector2};
use neurotrack_core::rk4_step;
use std::convert::Infallible;

/// Integrate `y' = f(t, y)` from 0 to `t_end` with `n` RK4 steps.
fn integrate<S: neurotrack_core::OdeState>(
    y0: S,
    t_end: f64,
    n: usize,
    f: impl Fn(f64, &S) -> S,
) -> S {
    let h = t_end / n as f64;
    let mut y = y0;
    for k in 0..n {
        y = rk4_step::<S, Infallible>(k as f64 * h, h, &y, |t, y| Ok(f(t, y))).unwrap();
    }
    y
}

// Non-autonomous y' = -y + sin t, exact y = (y0 + 1/2) e^-t + (sin t - cos t)/2: global error O(h^4),
// so halving h divides the error by 2^4 = 16 (needs the stage times t + h/2, t + h to be right).
#[test]
fn rk4_fourth_order_nonautonomous() {
    let y0 = 0.7;
    let t_end: f64 = 2.0;
    let exact = (y0 + 0.5) * (-t_end).exp() + (t_end.sin() - t_end.cos()) / 2.0;
    let err = |n: usize| {
        let y = integrate(Vector1::new(y0), t_end, n, |t, y: &Vector1<f64>| {
            Vector1::new(-y[0] + t.sin())
        });
        (y[0] - exact).abs()
    };
    let (e1, e2, e3) = (err(20), err(40), err(80));
    for (a, b) in [(e1, e2), (e2, e3)] {
        let ratio = a / b;
        assert!(
            (13.0..19.0).contains(&ratio),
            "error ratio {ratio} (errors {a:e}, {b:e})"
        );
    }
}

// Harmonic oscillator x'' = -x: exact (cos t, -sin t); RK4 error ratio 16 when h halves.
#[test]
fn rk4_fourth_order_harmonic_oscillator() {
    let t_end: f64 = 5.0;
    let exact = Vector2::new(t_end.cos(), -t_end.sin());
    let err = |n: usize| {
        let y = integrate(Vector2::new(1.0, 0.0), t_end, n, |_t, y: &Vector2<f64>| {
            Vector2::new(y[1], -y[0])
        });
        (y - exact).norm()
    };
    let (e1, e2, e3) = (err(25), err(50), err(100));
    for (a, b) in [(e1, e2), (e2, e3)] {
        let ratio = a / b;
        assert!(
            (13.0..19.0).contains(&ratio),
            "error ratio {ratio} (errors {a:e}, {b:e})"
        );
    }
}

// RK4 integrates polynomials in t of degree <= 3 exactly (Simpson-weighted quadrature): y' = t^3.
#[test]
fn rk4_exact_for_cubic_quadrature() {
    let y = integrate(Vector1::new(0.0), 3.0, 7, |t, _y: &Vector1<f64>| {
        Vector1::new(t * t * t)
    });
    assert!((y[0] - 3.0f64.powi(4) / 4.0).abs() < 1e-12, "{}", y[0]);
}

// The first error of the vector field aborts the step and is returned unchanged.
#[test]
fn rk4_propagates_errors() {
    let mut calls = 0;
    let r = rk4_step(0.0, 0.1, &Vector1::new(1.0), |t, y: &Vector1<f64>| {
        calls += 1;
        if t > 0.0 {
            Err("stage failed")
        } else {
            Ok(-y)
        }
    });
    assert_eq!(r, Err("stage failed"));
    assert_eq!(calls, 2);
}
