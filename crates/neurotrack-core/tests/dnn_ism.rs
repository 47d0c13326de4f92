//! The paper's controller, [`DnnIsm`], on its own: the integral sliding mode (19)-(21) against
//! the matched disturbance it is designed to reject, and the switching term (20).
//!
//! # The plant of these tests
//!
//! The ISM of Sec. III-C is designed for `x' = A0 x + B (tau + f1)` plus DNN terms (eq. (17)),
//! with a matched disturbance `f1`. To test the controller alone (no unicycle, no identifier
//! error) the tests close it around exactly that plant,
//!
//! `e' = A0 e + B (tau + f(t))`, `f(t) = (a1 sin(3 t) + b1, a2 cos(t) + b2)`,
//!
//! with the identifier's weights off (`phi1 = phi2 = 0`), the working reading (`s` on the measured
//! `e`, `u0 = -K e`) and a reference sample with `v_d = omega_d = 0`, so that the virtual input
//! (6) `tau = (omega_d - omega, v_d cos e1 - v)` is constant over a control period, as the sample
//! computed it (`tau = u0 + u1`, eq. (9)). Plant and controller state are integrated together by
//! RK4 with `dt = 1e-3`.
//!
//! # The sliding variable, exactly
//!
//! With `G = B^+` (`GB = I`), eq. (21) gives `s' = G (e' - A0 e - B u0 - phi1) = tau + f - u0 =
//! u1 + f`. RK4 is linear in the vector field and the `A0 e` terms of `e'` and of the integrand of
//! (21) cancel stage by stage, so over one period, up to rounding,
//!
//! `s_{k+1} = s_k + dt u1_k + dt S_k(f)`, with `u1_k = -rho s_k / |s_k|` (20) and
//! `S_k(f) = (f(t_k) + 4 f(t_k + dt/2) + f(t_k + dt)) / 6` (Simpson's rule, RK4's quadrature).
//!
//! # The bound
//!
//! Let `F = sup |f| = |(|a1| + |b1|, |a2| + |b2|)|`, so `|S_k(f)| <= F`, and let `rho > F`.
//! Then from `s(0) = 0`, for every sample, `|s_k| <= (rho + F) dt < 2 rho dt`:
//! by induction, if `|s_k| >= rho dt` the unit step shortens `s_k` along itself,
//! `|s_k - rho dt s_k/|s_k|| = |s_k| - rho dt`, and if `|s_k| < rho dt` it overshoots to
//! `rho dt - |s_k| <= rho dt`. In both cases `|s_k + dt u1_k| <= max(rho dt, |s_k| - rho dt)`, and
//! adding `dt S_k(f)` gives `|s_{k+1}| <= max(rho dt, |s_k| - rho dt) + F dt <= (rho + F) dt`
//! whenever `|s_k| <= (rho + F) dt` (which holds at `k = 0`).
//!
//! # The tracking error
//!
//! `e' = A0 e + B (u0 + u1 + f) = (A0 - B K) e + B s'`. With `z = e - B s`,
//! `z' = Abar z + Abar B s`, `Abar = A0 - B K` (Hurwitz for the paper's `K`). So
//! `|e(t)| <= |e^{Abar t} e(0)| + M (1 + |Abar B| I)`, `M = (rho + F) dt`, `I = int_0^inf |e^{Abar t}|`:
//! the matched disturbance is rejected to O(rho dt), while without the switching term (`rho = 0`)
//! `e` keeps a forced response of order `|f| / |Abar|`.

use nalgebra::{Matrix2, Matrix3, Matrix3x2, Vector2, Vector3};
use neurotrack_core::controllers::DnnIsmState;
use neurotrack_core::controllers::{
    nominal_control, nominal_control_working, phi1, phi2, robust_control, sliding_integrand,
    sliding_variable,
};
use neurotrack_core::error::virtual_inputs;
use neurotrack_core::paper;
use neurotrack_core::prelude::*;
use neurotrack_core::{rk4_step, OdeState};
use neurotrack_core::{DenominatorMonitor, DnnState};

const DT: f64 = 1e-3;
/// `f(t) = (A1 sin 3t + B1, A2 cos t + B2)`.
const A1: f64 = 0.5;
const B1: f64 = 0.3;
const A2: f64 = 0.4;
const B2: f64 = -0.35;

fn f(t: f64) -> Vector2<f64> {
    Vector2::new(A1 * (3.0 * t).sin() + B1, A2 * t.cos() + B2)
}

/// `sup |f|`.
fn f_sup() -> f64 {
    Vector2::new(A1.abs() + B1.abs(), A2.abs() + B2.abs()).norm()
}

/// Simpson's rule over `[t, t + dt]`, divided by `dt` (the quadrature RK4 applies to `f(t)`).
fn simpson(t: f64) -> Vector2<f64> {
    (f(t) + f(t + 0.5 * DT) * 4.0 + f(t + DT)) / 6.0
}

fn reference() -> RefSample {
    RefSample {
        x_d: 0.0,
        y_d: 0.0,
        theta_d: 0.0,
        v_d: 0.0,
        omega_d: 0.0,
    }
}

/// A reference sample with `v_d, omega_d != 0`.
fn moving() -> RefSample {
    RefSample {
        v_d: 0.31,
        omega_d: -0.47,
        ..reference()
    }
}

fn ctx(t: f64, e: Vector3<f64>) -> Context {
    Context {
        t,
        pose: Pose::default(),
        r: reference(),
        e,
    }
}

fn pure_ism(rho: f64, switch: SwitchLaw) -> DnnIsm {
    let id = DnnParams {
        weights: WeightMode::Off,
        ..DnnParams::paper()
    };
    let mut opts = Reading::Working.options();
    opts.switch = switch;
    DnnIsm::builder(id, rho).options(opts).build()
}

/// One sample of a run: `(t_k, e_k, s_k, u1_k)`.
type Sample = (f64, Vector3<f64>, Vector2<f64>, Vector2<f64>);

/// One closed-loop run on `e' = A0 e + B (tau + f)`.
struct Run {
    samples: Vec<Sample>,
}

fn run(mut ctl: DnnIsm, e0: Vector3<f64>, steps: usize) -> Run {
    let a0 = paper::a0();
    let b: Matrix3x2<f64> = paper::b();
    let mut e = e0;
    let mut x = ctl.init(&ctx(0.0, e)).unwrap();
    let x0_origin = e0;
    let mut samples = Vec::with_capacity(steps + 1);
    for k in 0..=steps {
        let t = k as f64 * DT;
        let c = ctx(t, e);
        let (input, u0) = ctl.sample(&c, &x).unwrap();
        let tau = virtual_inputs(&e, &c.r, &input);
        let s = sliding_variable(&e, &x0_origin, &x.xi);
        samples.push((t, e, s, tau - u0));
        if k == steps {
            break;
        }
        let y = rk4_step(t, DT, &(e, x), |t, (e, x): &(Vector3<f64>, DnnIsmState)| {
            let tau = virtual_inputs(e, &reference(), &input);
            let de = a0 * e + b * (tau + f(t));
            let dx = ctl.rate(&ctx(t, *e), x, &u0, &input)?;
            Ok::<_, Fault>((de, dx))
        })
        .unwrap();
        (e, x) = y;
    }
    Run { samples }
}

// s_{k+1} - s_k = dt (u1_k + S_k(f)) to rounding: eq. (21)'s integral state and its rate
// (A0 e + B u0 + phi1) are exactly what makes s' = u1 + f on the plant the ISM is designed for.
#[test]
fn sliding_variable_increment_is_u1_plus_the_disturbance() {
    let r = run(
        pure_ism(2.0, SwitchLaw::Unit),
        Vector3::new(0.05, -0.03, 0.02),
        3000,
    );
    let mut worst: f64 = 0.0;
    for w in r.samples.windows(2) {
        let (t, _, s, u1) = w[0];
        let (_, _, s_next, _) = w[1];
        let predicted = s + (u1 + simpson(t)) * DT;
        worst = worst.max((s_next - predicted).norm());
    }
    assert!(worst < 1e-12, "|s+ - s - dt (u1 + S(f))| up to {worst:e}");
}

// The bound of the module doc: |s_k| <= (rho + F) dt from s(0) = 0 when rho > F; the run chatters
// (|s| comes within a factor 2 of rho dt), so the bound is not vacuous.
#[test]
fn sliding_variable_stays_within_rho_dt() {
    let big_f = f_sup();
    for rho in [1.2 * big_f, 2.0, 5.0] {
        assert!(rho > big_f);
        let r = run(
            pure_ism(rho, SwitchLaw::Unit),
            Vector3::new(0.05, -0.03, 0.02),
            20_000,
        );
        assert_eq!(r.samples[0].2, Vector2::zeros(), "s(0) = 0");
        let max_s = r.samples.iter().map(|x| x.2.norm()).fold(0.0, f64::max);
        let bound = (rho + big_f) * DT;
        // Printed for docs/paper-notes.md (`-- --nocapture`).
        println!(
            "rho {rho:.3}: max |s| / (rho dt) = {:.3}",
            max_s / (rho * DT)
        );
        assert!(
            max_s <= bound * (1.0 + 1e-9),
            "rho {rho}: max |s| {max_s:e} > {bound:e}"
        );
        assert!(
            max_s > 0.5 * rho * DT,
            "rho {rho}: max |s| {max_s:e}, no chattering?"
        );
    }
}

// Without the switching term the same plant keeps |s| growing like the integral of f; this is what
// the bound above rules out (and what a sign error in u1 would produce).
#[test]
fn without_switching_the_disturbance_accumulates_in_s() {
    let r = run(
        pure_ism(0.0, SwitchLaw::Unit),
        Vector3::new(0.05, -0.03, 0.02),
        5000,
    );
    let (t, _, s, _) = *r.samples.last().unwrap();
    // s(t) = int_0^t f exactly: (A1 (1 - cos 3t)/3 + B1 t, A2 sin t + B2 t).
    let exact = Vector2::new(
        A1 * (1.0 - (3.0 * t).cos()) / 3.0 + B1 * t,
        A2 * t.sin() + B2 * t,
    );
    assert!((s - exact).norm() < 1e-9, "{s} vs {exact}");
    assert!(s.norm() > 100.0 * 2.0 * DT);
}

/// `int_0^inf ||e^{A t}||_2 dt` by the trapezoidal rule on `[0, 20]` (the integrand decays like
/// `e^{-10 t}` here, and is smooth), times 2 for margin.
fn exp_norm_integral(a: &Matrix3<f64>) -> f64 {
    let h = 1e-3;
    let n = 20_000;
    let mut sum = 0.0;
    for k in 0..=n {
        let w = if k == 0 || k == n { 0.5 } else { 1.0 };
        sum += w * (a * (k as f64 * h)).exp().norm();
    }
    2.0 * sum * h
}

// The matched disturbance is rejected: after the transient, |e| <= M (1 + |Abar B| I) with
// M = (rho + F) dt (module doc), against a forced response 20 times larger without switching
// (measured: 2.2e-3 against 9.0e-2).
#[test]
fn the_matched_disturbance_is_rejected_to_o_rho_dt() {
    let rho = 2.0;
    let e0 = Vector3::new(0.05, -0.03, 0.02);
    // u0 = -K e: Abar = A0 - B K.
    let abar = paper::a0() - paper::b() * paper::k();
    let bound_m = (rho + f_sup()) * DT;
    let gain = 1.0 + (abar * paper::b()).norm() * exp_norm_integral(&abar);
    let tail = |r: &Run| {
        r.samples
            .iter()
            .filter(|x| x.0 >= 5.0)
            .map(|x| x.1.norm())
            .fold(0.0, f64::max)
    };
    let with = tail(&run(pure_ism(rho, SwitchLaw::Unit), e0, 10_000));
    let without = tail(&run(pure_ism(0.0, SwitchLaw::Unit), e0, 10_000));
    // Printed for docs/paper-notes.md (`-- --nocapture`).
    println!("max |e| over [5, 10] s: with switching {with:.2e}, without {without:.2e}");
    // |e^{Abar t} e(0)| < 1e-12 for t >= 5 s (eigenvalues near -10): the transient is gone.
    assert!(with <= bound_m * gain, "{with:e} > {:e}", bound_m * gain);
    assert!(
        without > 20.0 * with,
        "without switching {without:e}, with {with:e}"
    );
}

// Eq. (20): |u1 + phi2| = rho, directed against (GB)^T s = s; with the boundary layer the size
// is rho |s| / (|s| + eps). Checked through the controller's sample, with weights on (so phi2 != 0)
// and a state whose xi makes s != 0.
#[test]
fn switching_term_has_size_rho_against_s() {
    let id = DnnParams::paper();
    let w1 = Matrix3::new(0.12, 0.85, 0.43, 0.67, 0.05, 0.91, 0.38, 0.59, 0.24);
    let w2 = Matrix2::new(0.77, 0.31, 0.46, 0.92);
    let rho = 2.25;
    for (switch, size) in [
        (SwitchLaw::Unit, None),
        (SwitchLaw::BoundaryLayer { eps: 0.05 }, Some(0.05)),
    ] {
        for reading in [Reading::Working, Reading::AsPrinted] {
            let mut opts = reading.options();
            opts.switch = switch;
            let mut ctl = DnnIsm::builder(id, rho)
                .options(opts)
                .initial_weights(w1, w2)
                .build();
            let e0 = Vector3::new(0.02, -0.01, 0.005);
            let c0 = ctx(0.0, e0);
            let mut x = ctl.init(&c0).unwrap();
            x.xi = Vector3::new(0.013, -0.021, 0.4);
            x.id = DnnState {
                e_hat: Vector3::new(0.018, -0.012, 0.006),
                ..x.id
            };
            let e = Vector3::new(0.021, -0.009, 0.004);
            // A moving reference, so that eq. (6) (v_d cos e1, omega_d) enters the check.
            let c = Context {
                r: moving(),
                ..ctx(0.001, e)
            };
            let (input, u0) = ctl.sample(&c, &x).unwrap();
            // s by hand: G (x(t) - x(0) - xi), x = e (working) or e_hat (as printed).
            let (xs, xs0) = match reading {
                Reading::Working => (e, e0),
                Reading::AsPrinted => (x.id.e_hat, Vector3::zeros()),
            };
            let d = xs - xs0 - x.xi;
            let s = Vector2::new(d[0], d[1]);
            let act = id.activations(&e);
            let w1s = x.id.w1 * (act.s1 * x.id.e_hat);
            let phi2_hand = Vector2::new(w1s[0], w1s[1]) + x.id.w2 * act.s2;
            let tau = virtual_inputs(&e, &c.r, &input);
            let switching = tau - u0 + phi2_hand;
            let expect = match size {
                None => rho,
                Some(eps) => rho * s.norm() / (s.norm() + eps),
            };
            assert!(
                (switching.norm() - expect).abs() < 1e-12,
                "{switch:?} {reading:?}"
            );
            // Anti-parallel to s.
            let cos = switching.dot(&s) / (switching.norm() * s.norm());
            assert!(
                (cos + 1.0).abs() < 1e-12,
                "{switch:?} {reading:?}: cos {cos}"
            );
            // And u0 is (19) in the reading's variant.
            let u0_hand = match reading {
                Reading::Working => -(paper::k() * e),
                Reading::AsPrinted => paper::k() * x.id.e_hat,
            };
            assert!((u0 - u0_hand).norm() < 1e-15);
        }
    }
}

// The named functions of (17), (19), (20), (21) against their definitions written with the
// matrices B, B^+, B_perp (B_perp)^+ = I - B B^+.
#[test]
fn equation_functions_match_their_matrix_definitions() {
    let b = paper::b();
    let g = paper::g();
    let proj = Matrix3::identity() - b * g;
    let w1 = Matrix3::new(0.3, -1.2, 0.5, 0.7, 0.1, -0.4, 1.1, 0.9, -0.6);
    let w2 = Matrix2::new(0.2, -0.5, 0.8, 0.3);
    let s1 = Matrix3::new(0.9, 0.1, -0.3, 0.4, -0.8, 0.2, 0.6, 0.5, -0.1);
    let s2 = Vector2::new(0.35, -0.45);
    let e_hat = Vector3::new(0.2, -0.1, 0.3);
    let k = paper::k();
    assert!((phi1(&w1, &s1, &e_hat) - proj * w1 * s1 * e_hat).norm() < 1e-15);
    assert!((phi2(&w1, &w2, &s1, &s2, &e_hat) - (g * w1 * s1 * e_hat + w2 * s2)).norm() < 1e-15);
    // phi1 + B phi2 recovers the whole DNN term W1 sigma1 e_hat + B W2 sigma2 (I = B B^+ + proj).
    let whole = w1 * s1 * e_hat + b * w2 * s2;
    let split = phi1(&w1, &s1, &e_hat) + b * phi2(&w1, &w2, &s1, &s2, &e_hat);
    assert!((whole - split).norm() < 1e-15);
    assert_eq!(nominal_control(&k, &e_hat), k * e_hat);
    assert_eq!(nominal_control_working(&k, &e_hat), -(k * e_hat));
    let s = Vector2::new(0.3, -0.4);
    let p2 = Vector2::new(0.1, 0.2);
    let u1 = robust_control(&p2, &s, 2.0, SwitchLaw::Unit);
    assert!((u1 - (-p2 - s / 0.5 * 2.0)).norm() < 1e-15);
    assert_eq!(
        robust_control(&p2, &Vector2::zeros(), 2.0, SwitchLaw::Unit),
        -p2
    );
    let x = Vector3::new(0.5, 0.25, -0.125);
    let x0 = Vector3::new(0.125, -0.25, 1.0);
    let xi = Vector3::new(0.0625, 0.5, 2.0);
    assert_eq!(sliding_variable(&x, &x0, &xi), g * (x - x0) - g * xi);
    let u0 = Vector2::new(0.3, -0.7);
    let p1 = phi1(&w1, &s1, &e_hat);
    let a0 = paper::a0();
    assert!((sliding_integrand(&a0, &x, &u0, &p1) - (a0 * x + b * u0 + p1)).norm() < 1e-15);
}

/// The paper's weights `W1(0)`, `W2(0)` of the other tests (entries in [0, 1]).
fn weights() -> (Matrix3<f64>, Matrix2<f64>) {
    (
        Matrix3::new(0.12, 0.85, 0.43, 0.67, 0.05, 0.91, 0.38, 0.59, 0.24),
        Matrix2::new(0.77, 0.31, 0.46, 0.92),
    )
}

// Controller::rate is the identifier's field (13)-(14) at the virtual input of eq. (6) and, for
// the integral state of (21), `A0 x + B u0 + phi1`: both at the sample's e (the stage that reuses
// the sample's terms) and at another e (a later RK4 stage), with a moving reference.
#[test]
fn rate_is_the_identifier_field_and_the_integrand_of_21() {
    let id = DnnParams::paper();
    let (w1, w2) = weights();
    for reading in [Reading::Working, Reading::AsPrinted] {
        let mut ctl = DnnIsm::builder(id, 2.25)
            .options(reading.options())
            .initial_weights(w1, w2)
            .build();
        let e0 = Vector3::new(0.02, -0.01, 0.005);
        let c0 = Context {
            r: moving(),
            ..ctx(0.0, e0)
        };
        let mut x = ctl.init(&c0).unwrap();
        x.id.e_hat = Vector3::new(0.015, -0.004, 0.007);
        x.xi = Vector3::new(0.001, -0.002, 0.003);
        let (input, u0) = ctl.sample(&c0, &x).unwrap();
        for e in [e0, Vector3::new(0.023, -0.012, 0.004)] {
            let c = Context {
                r: moving(),
                ..ctx(0.0005, e)
            };
            let got = ctl.rate(&c, &x, &u0, &input).unwrap();
            let act = id.activations(&e);
            let tau = virtual_inputs(&e, &c.r, &input);
            let want_id = id.rate(&e, &tau, &x.id, &act).unwrap();
            let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * (1.0 + b.abs());
            assert!(
                got.id
                    .e_hat
                    .iter()
                    .zip(want_id.e_hat.iter())
                    .all(|(a, b)| close(*a, *b))
                    && got
                        .id
                        .w1
                        .iter()
                        .zip(want_id.w1.iter())
                        .all(|(a, b)| close(*a, *b))
                    && got
                        .id
                        .w2
                        .iter()
                        .zip(want_id.w2.iter())
                        .all(|(a, b)| close(*a, *b)),
                "{reading:?} at {e}: identifier rate differs"
            );
            let xs = match reading {
                Reading::Working => e,
                Reading::AsPrinted => x.id.e_hat,
            };
            let p1 =
                (Matrix3::identity() - paper::b() * paper::g()) * x.id.w1 * act.s1 * x.id.e_hat;
            let want_xi = id.a0 * xs + paper::b() * u0 + p1;
            assert!(
                (got.xi - want_xi).norm() < 1e-12,
                "{reading:?} at {e}: xi' differs"
            );
        }
    }
}

// The barrier is enforced while the weights learn (eq. (14) divides by Gamma) and only then: a start
// with Delta(0)^T P Delta(0) >= Delta^+ is refused by init with adaptive weights, accepted with
// frozen or no weights; a sample beyond the barrier is refused likewise.
#[test]
fn barrier_is_enforced_only_while_learning() {
    let (w1, w2) = weights();
    // |e|^2 = 0.01: 2800 * 0.01 = 28 > 15.
    let far = Vector3::new(0.1, 0.0, 0.0);
    let near = Vector3::new(0.01, 0.0, 0.0);
    for weights in [WeightMode::Adaptive, WeightMode::Frozen, WeightMode::Off] {
        let id = DnnParams {
            weights,
            ..DnnParams::paper()
        };
        let learning = weights == WeightMode::Adaptive;
        let mut ctl = DnnIsm::builder(id, 2.25).initial_weights(w1, w2).build();
        let r = ctl.init(&ctx(0.0, far));
        match r {
            Err(Fault::BarrierViolated(b)) => {
                assert!(learning, "{weights:?}: refused");
                assert!((b.value - 28.0).abs() < 1e-9 && b.bound == 15.0, "{b:?}");
            }
            Ok(_) => assert!(!learning, "{weights:?}: accepted"),
            Err(f) => panic!("{f}"),
        }
        let x = ctl.init(&ctx(0.0, near)).unwrap();
        let s = ctl.sample(&ctx(0.001, far), &x);
        assert_eq!(
            matches!(s, Err(Fault::BarrierViolated(_))),
            learning,
            "{weights:?}"
        );
    }
}

// The pole monitor: the smallest |denominator| over the samples, and the number of entries whose
// denominator changed sign between consecutive samples (popcount of the masks' XOR).
/// A point on a fixed ray where some sigmoid denominator has the other sign than at `e = 0`, and
/// the number of entries whose sign differs there.
fn sign_flip_point(id: &DnnParams) -> (Vector3<f64>, u64) {
    let base = id.activations(&Vector3::zeros());
    let dir = Vector3::new(-1.0, -0.5, -0.8).normalize();
    let far = (1..2000)
        .map(|k| dir * (k as f64 * 0.005))
        .find(|e| id.activations(e).negative != base.negative)
        .expect("a sign change along the ray");
    let flips = u64::from((base.negative ^ id.activations(&far).negative).count_ones());
    assert!(flips > 0);
    (far, flips)
}

/// The pole monitor after one sample per ms along `path`, with the weights off.
fn monitor_after(id: DnnParams, path: &[Vector3<f64>]) -> DenominatorMonitor {
    let off = DnnParams {
        weights: WeightMode::Off,
        ..id
    };
    let mut ctl = DnnIsm::builder(off, 1.0).build();
    let x = ctl.init(&ctx(0.0, Vector3::zeros())).unwrap();
    for (k, e) in path.iter().enumerate() {
        ctl.sample(&ctx(k as f64 * 1e-3, *e), &x).unwrap();
    }
    ctl.monitor()
}

#[test]
fn monitor_counts_denominator_sign_changes() {
    let id = DnnParams::paper();
    let (far, flips) = sign_flip_point(&id);
    let m = monitor_after(id, &[Vector3::zeros(), far, Vector3::zeros()]);
    assert_eq!(m.sign_changes, 2 * flips);
    let min_abs = |e: &Vector3<f64>| id.activations(e).min_abs_den;
    assert_eq!(m.min_abs, min_abs(&Vector3::zeros()).min(min_abs(&far)));
}

// DnnIsmState is a vector space for RK4: axpy, all_finite and max_abs act on every component.
#[test]
fn dnn_ism_state_is_componentwise() {
    let (w1, w2) = weights();
    let a = DnnIsmState {
        id: DnnState {
            e_hat: Vector3::new(1.0, -2.0, 3.0),
            w1,
            w2,
        },
        xi: Vector3::new(-4.0, 0.5, 0.25),
    };
    let b = DnnIsmState {
        id: DnnState {
            e_hat: Vector3::new(0.5, 0.5, 0.5),
            w1: w1 * 2.0,
            w2: w2 * -1.0,
        },
        xi: Vector3::new(2.0, 2.0, -8.0),
    };
    let c = a.axpy(0.5, &b);
    assert_eq!(c.xi, a.xi + b.xi * 0.5);
    assert_eq!(c.id.e_hat, a.id.e_hat + b.id.e_hat * 0.5);
    assert_eq!(c.id.w1, w1 * 2.0);
    assert_eq!(c.id.w2, w2 * 0.5);
    assert_eq!(a.max_abs(), 4.0);
    assert_eq!(b.max_abs(), 8.0);
    assert!(a.all_finite());
    let mut bad = a;
    bad.xi[1] = f64::NAN;
    assert!(!bad.all_finite());
    let mut bad = a;
    bad.id.w2[(1, 0)] = f64::INFINITY;
    assert!(!bad.all_finite());
}

// The barrier (Gamma = Delta^+ - Delta^T P Delta <= 0 is crossed) includes its boundary: with
// P = 4 I, Delta^+ = 1 and Delta = (0.5, 0, 0), Delta^T P Delta = 1 exactly in binary.
#[test]
fn barrier_at_exactly_the_bound_is_crossed() {
    let id = DnnParams {
        p: Matrix3::identity() * 4.0,
        delta_bar: 1.0,
        ..DnnParams::paper()
    };
    let on = Vector3::new(0.5, 0.0, 0.0);
    let mut ctl = DnnIsm::builder(id, 1.0).build();
    match ctl.init(&ctx(0.0, on)) {
        Err(Fault::BarrierViolated(b)) => assert_eq!((b.value, b.bound), (1.0, 1.0)),
        other => panic!("init on the boundary: {other:?}"),
    }
    let x = ctl.init(&ctx(0.0, Vector3::new(0.1, 0.0, 0.0))).unwrap();
    assert!(matches!(
        ctl.sample(&ctx(0.001, on), &x),
        Err(Fault::BarrierViolated(_))
    ));
}

// The monitor counts changes only: repeating a sample adds nothing (XOR, not OR, of the masks).
#[test]
fn monitor_does_not_count_a_repeated_sign_pattern() {
    let id = DnnParams::paper();
    let (far, flips) = sign_flip_point(&id);
    let z = Vector3::zeros();
    let m = monitor_after(id, &[z, z, far, far, far, z]);
    assert_eq!(m.sign_changes, 2 * flips);
}

// The diagnostics of a sample report that sample's state: e_hat, the barrier value
// Delta^T P Delta, the weights' Frobenius norms and the smallest |denominator|.
#[test]
fn diagnostics_report_the_sample() {
    let id = DnnParams::paper();
    let (w1, w2) = weights();
    let mut ctl = DnnIsm::builder(id, 1.0).initial_weights(w1, w2).build();
    let e = Vector3::new(0.02, -0.01, 0.015);
    let mut x = ctl.init(&ctx(0.0, e)).unwrap();
    x.id.e_hat = e + Vector3::new(0.01, -0.02, 0.03);
    ctl.sample(&ctx(0.001, e), &x).unwrap();
    let d = ctl.diagnostics();
    assert_eq!(d.e_hat, x.id.e_hat);
    assert_eq!(d.barrier, id.barrier_value(&x.id.e_hat, &e));
    assert!((d.barrier - 2800.0 * 14e-4).abs() < 1e-9, "{}", d.barrier);
    assert_eq!(d.w1_norm, w1.norm());
    assert_eq!(d.w2_norm, w2.norm());
    assert_eq!(d.min_abs_den, id.activations(&e).min_abs_den);
    assert!(d.s_norm.is_finite() && d.s_norm >= 0.0, "{}", d.s_norm);
}

// The inputs (6) of a sample are refused when either component is not finite, not only when
// both are: `omega = omega_d - tau_1` with an infinite `omega_d` and a finite `v`, and the
// reverse through `v = v_d cos e1 - tau_2`.
#[test]
fn one_non_finite_input_component_is_refused() {
    let mut ctl = pure_ism(1.0, SwitchLaw::Unit);
    let e = Vector3::new(0.02, -0.01, 0.015);
    let x = ctl.init(&ctx(0.0, e)).unwrap();
    let mut good = ctx(0.001, e);
    good.r = moving();
    assert!(ctl.sample(&good, &x).is_ok());
    for (v_d, omega_d) in [
        (0.31, f64::INFINITY),
        (f64::INFINITY, -0.47),
        (0.31, f64::NAN),
    ] {
        let mut bad = good;
        bad.r.v_d = v_d;
        bad.r.omega_d = omega_d;
        let got = ctl.sample(&bad, &x);
        assert!(
            matches!(got, Err(Fault::NonFinite)),
            "v_d = {v_d}, omega_d = {omega_d}: {got:?}"
        );
    }
}
