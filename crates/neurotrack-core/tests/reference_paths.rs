//! The reference curves of eq. (3) against their formulas (`crate::reference` docs), their first
//! and second derivatives against central finite differences of the position and the velocity,
//! `Curve` and `&P` as the curve they wrap, and the derived quantities of Sec. IV (`v_d`,
//! `omega_d`, the tangent angle, `theta_d(0)`, `sample`).
//!
//! Tolerances are set for any correctly rounded or faithful sin/cos/atan2/sqrt (a few ulp), not
//! for the last bits of today's implementation.

use core::f64::consts::{FRAC_PI_2, PI};
use nalgebra::Vector2;
use neurotrack_core::reference::{
    sample, Circle, Curve, CurvePoint, Line, Lissajous, Path, SinePath,
};

/// Times at which every curve is checked (0, a fraction of a period and several periods).
const TIMES: [f64; 6] = [0.0, 0.37, 1.9, 4.3, 11.7, 29.3];

/// `|a - b| <= tol (1 + |a| + |b|)`.
fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + a.abs() + b.abs())
}

fn assert_vec_close(what: &str, t: f64, got: Vector2<f64>, want: Vector2<f64>, tol: f64) {
    for i in 0..2 {
        assert!(
            close(got[i], want[i], tol),
            "{what}[{i}] at t = {t}: got {}, want {}",
            got[i],
            want[i]
        );
    }
}

/// `a - b` reduced to `(-pi, pi]`, for comparing angles.
fn angle_diff(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(2.0 * PI);
    if d > PI {
        d - 2.0 * PI
    } else {
        d
    }
}

/// The first and second derivatives of `path` against central differences (step `h`) of its
/// position and of its first derivative. Truncation error `h^2 |p'''| / 6`, rounding
/// `eps |p| / h`: both far below `1e-6` for the curves here.
fn check_derivatives(name: &str, path: &impl Path) {
    let h = 1e-4;
    for t in TIMES {
        let (c, lo, hi) = (path.eval(t), path.eval(t - h), path.eval(t + h));
        let fd_dp = (hi.p - lo.p) / (2.0 * h);
        let fd_ddp = (hi.dp - lo.dp) / (2.0 * h);
        assert_vec_close(&format!("{name} dp"), t, c.dp, fd_dp, 1e-6);
        assert_vec_close(&format!("{name} ddp"), t, c.ddp, fd_ddp, 1e-6);
    }
}

/// Position formula tolerance: a few ulp of sin/cos at arguments up to ~30 rad.
const POS_TOL: f64 = 1e-12;

fn lissajous() -> Lissajous {
    Lissajous {
        w0: 0.37,
        a_x: 1.3,
        a_y: 0.8,
        center: Vector2::new(0.4, -0.7),
    }
}

fn circle(rate: f64) -> Circle {
    Circle {
        radius: 1.6,
        rate,
        phase: 0.8,
        center: Vector2::new(0.5, -0.3),
    }
}

fn line() -> Line {
    Line {
        start: Vector2::new(0.3, -1.1),
        speed: 1.7,
        heading: 2.2,
    }
}

fn sine() -> SinePath {
    SinePath {
        amplitude: 0.7,
        wavenumber: 1.3,
        speed_x: 0.9,
        start: Vector2::new(0.4, -0.25),
    }
}

/// Every variant of `Curve`, with its name.
fn curves() -> [(&'static str, Curve); 5] {
    [
        ("lissajous", Curve::Lissajous(lissajous())),
        ("circle ccw", Curve::Circle(circle(0.45))),
        ("circle cw", Curve::Circle(circle(-0.45))),
        ("line", Curve::Line(line())),
        ("sine", Curve::Sine(sine())),
    ]
}

#[test]
fn lissajous_is_its_formula() {
    let l = lissajous();
    for t in TIMES {
        let want = Vector2::new(
            0.4 + 1.3 * (0.37 * t).cos(),
            -0.7 + 0.8 * (2.0 * 0.37 * t).sin(),
        );
        assert_vec_close("lissajous p", t, l.eval(t).p, want, POS_TOL);
    }
    check_derivatives("lissajous", &l);
}

#[test]
fn paper_lissajous_is_the_lemniscate_of_sec_iv() {
    let l = Lissajous::paper();
    assert_eq!(l.w0, neurotrack_core::paper::W0);
    assert_eq!((l.a_x, l.a_y), (1.0, 1.0));
    assert_eq!(l.center, Vector2::zeros());
    for t in TIMES {
        let w = neurotrack_core::paper::W0;
        let want = Vector2::new((w * t).cos(), (2.0 * w * t).sin());
        assert_vec_close("paper p", t, l.eval(t).p, want, POS_TOL);
    }
}

#[test]
fn circle_is_its_formula_in_both_directions() {
    for rate in [0.45, -0.45, 2.3] {
        let c = circle(rate);
        for t in TIMES {
            let a = rate * t + 0.8;
            let want = Vector2::new(0.5 + 1.6 * a.cos(), -0.3 + 1.6 * a.sin());
            assert_vec_close("circle p", t, c.eval(t).p, want, POS_TOL);
        }
        check_derivatives("circle", &c);
    }
}

#[test]
fn line_is_its_formula() {
    let l = line();
    for t in TIMES {
        let want = Vector2::new(0.3 + 1.7 * t * 2.2f64.cos(), -1.1 + 1.7 * t * 2.2f64.sin());
        assert_vec_close("line p", t, l.eval(t).p, want, POS_TOL);
        assert_eq!(
            l.eval(t).ddp,
            Vector2::zeros(),
            "constant speed: no acceleration"
        );
    }
    check_derivatives("line", &l);
}

#[test]
fn sine_path_is_its_formula() {
    let s = sine();
    for t in TIMES {
        let x = 0.9 * t;
        let want = Vector2::new(0.4 + x, -0.25 + 0.7 * (1.3 * x).sin());
        assert_vec_close("sine p", t, s.eval(t).p, want, POS_TOL);
    }
    check_derivatives("sine", &s);
}

#[test]
fn sine_path_derivatives_are_the_chain_rule() {
    // y = A sin(k x), x = x0 + u t: y' = A k u cos(k u t), y'' = -A k^2 u^2 sin(k u t), x' = u.
    let s = sine();
    let (a, k, u) = (0.7, 1.3, 0.9);
    for t in TIMES {
        let c = s.eval(t);
        let kx = k * u * t;
        assert_vec_close(
            "sine dp",
            t,
            c.dp,
            Vector2::new(u, a * k * u * kx.cos()),
            POS_TOL,
        );
        assert_vec_close(
            "sine ddp",
            t,
            c.ddp,
            Vector2::new(0.0, -a * k * k * u * u * kx.sin()),
            POS_TOL,
        );
    }
}

#[test]
fn curve_is_the_curve_it_wraps() {
    let inner: [(&str, &dyn Path); 5] = [
        ("lissajous", &lissajous()),
        ("circle ccw", &circle(0.45)),
        ("circle cw", &circle(-0.45)),
        ("line", &line()),
        ("sine", &sine()),
    ];
    for ((name, curve), (_, path)) in curves().into_iter().zip(inner) {
        for t in TIMES {
            // The same function on the same input: equal, whatever sin/cos are.
            assert_eq!(curve.eval(t), path.eval(t), "{name} at t = {t}");
        }
        assert_eq!(curve.theta_d0(), path.theta_d0(), "{name}");
        check_derivatives(name, &curve);
    }
}

/// Evaluates any `Path` by value, so that `&Curve` goes through `impl Path for &P`.
fn eval_by_value<P: Path>(p: P, t: f64) -> CurvePoint {
    p.eval(t)
}

#[test]
fn a_reference_to_a_path_is_the_path() {
    for (name, c) in curves() {
        for t in TIMES {
            assert_eq!(
                eval_by_value::<&Curve>(&c, t),
                c.eval(t),
                "{name} at t = {t}"
            );
        }
    }
}

#[test]
fn speed_and_turn_rate_of_sec_iv() {
    // dp = (3, 4): v_d = 5; omega_d = (3 * 2.5 - 4 * (-1.5)) / 25 = 13.5 / 25.
    let c = CurvePoint {
        p: Vector2::new(-2.0, 7.0),
        dp: Vector2::new(3.0, 4.0),
        ddp: Vector2::new(-1.5, 2.5),
    };
    assert!(close(c.v_d(), 5.0, 1e-15));
    assert!(close(c.omega_d(), 0.54, 1e-15), "{}", c.omega_d());
    assert!(close(c.tangent_angle(), 4.0f64.atan2(3.0), 1e-15));
    let back = CurvePoint {
        dp: Vector2::new(-3.0, -4.0),
        ..c
    };
    assert!(close(back.tangent_angle(), (-4.0f64).atan2(-3.0), 1e-15));

    // On a circle: v_d = r |W|, omega_d = W, tangent = W t + phase +- pi/2.
    for rate in [0.45, -0.45, 2.3] {
        let circ = circle(rate);
        for t in TIMES {
            let c = circ.eval(t);
            assert!(close(c.v_d(), 1.6 * rate.abs(), 1e-12), "v_d at {t}");
            assert!(close(c.omega_d(), rate, 1e-12), "omega_d at {t}");
            let want = rate * t + 0.8 + FRAC_PI_2 * rate.signum();
            assert!(
                angle_diff(c.tangent_angle(), want).abs() < 1e-10,
                "tangent at {t}"
            );
            assert!(c.tangent_angle() > -PI && c.tangent_angle() <= PI);
        }
    }
}

#[test]
fn theta_d0_is_the_initial_tangent() {
    let want = [
        // Lissajous: dp(0) = (0, 2 a_y w0), straight up.
        ("lissajous", FRAC_PI_2),
        ("circle ccw", 0.8 + FRAC_PI_2),
        ("circle cw", 0.8 - FRAC_PI_2),
        ("line", 2.2),
        // Sine: dp(0) = (u, A k u).
        ("sine", (0.7f64 * 1.3).atan()),
    ];
    for ((name, c), (_, th)) in curves().into_iter().zip(want) {
        assert!(
            close(c.theta_d0(), th, 1e-12),
            "{name}: {} vs {th}",
            c.theta_d0()
        );
    }
}

#[test]
fn sample_is_eq_3_at_t() {
    for (name, c) in curves() {
        for t in TIMES {
            let th = 0.3 * t - 1.0;
            let r = sample(&c, t, th);
            let p = c.eval(t);
            assert_eq!((r.x_d, r.y_d), (p.p[0], p.p[1]), "{name} at {t}");
            assert_eq!(r.theta_d, th);
            assert_eq!((r.v_d, r.omega_d), (p.v_d(), p.omega_d()), "{name} at {t}");
        }
    }
    // Against the circle's analytic values.
    let r = sample(&circle(-0.45), 2.0, 0.1);
    let a = -0.45 * 2.0 + 0.8;
    assert!(close(r.x_d, 0.5 + 1.6 * f64::cos(a), 1e-12));
    assert!(close(r.y_d, -0.3 + 1.6 * f64::sin(a), 1e-12));
    assert!(close(r.v_d, 1.6 * 0.45, 1e-12) && close(r.omega_d, -0.45, 1e-12));
}
