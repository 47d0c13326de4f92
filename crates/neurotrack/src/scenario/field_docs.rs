//! One line of documentation per scenario field, unit and rule, keyed by dotted path, and the
//! rendering of a scenario's TOML with these lines as comments (`neurotrack presets --show`).
//!
//! A path segment `*` matches any one segment (the two disturbance channels, the two sigmoids).
//! The rules are the ones the validation enforces (`scenario/validate.rs` and the controllers'
//! own checks); the comments are for the reader, the TOML parses the same with or without them.

/// `(dotted path, unit and rule)`, for tables and fields.
pub const FIELD_DOCS: &[(&str, &str)] = &[
    ("name", "scenario name, reported in every output"),
    ("description", "one-line description"),
    ("duration", "horizon T, s; > 0 and <= 1e6 (MAX_DURATION)"),
    (
        "dt",
        "integration step and control period, s; > 0, <= duration, at most 1e9 steps",
    ),
    (
        "window_start",
        "start t_w of the metrics window [t_w, T], s; >= 0",
    ),
    (
        "controller",
        "the controller run when none is named (see `neurotrack presets`)",
    ),
    ("initial_pose", "initial pose of the robot"),
    ("initial_pose.x", "x(0), m"),
    ("initial_pose.y", "y(0), m"),
    ("initial_pose.theta", "theta(0), rad"),
    ("reference", "the reference trajectory, eq. (3)"),
    (
        "reference.kind",
        "lissajous, circle, line, waypoints or sine",
    ),
    ("reference.w0", "angular frequency w0, rad/s; > 0"),
    (
        "reference.time_scale",
        "slows the reference down: it takes time_scale times as long (v_d, omega_d divided by it, the same path); in (0, 1000], default 1",
    ),
    ("reference.a_x", "amplitude a_x, m"),
    ("reference.a_y", "amplitude a_y, m"),
    ("reference.center", "centre [x, y], m"),
    ("reference.radius", "radius, m; > 0"),
    (
        "reference.rate",
        "angular rate along the circle, rad/s; != 0",
    ),
    ("reference.phase", "initial phase, rad"),
    ("reference.start", "start point [x, y], m"),
    ("reference.speed", "speed, m/s; > 0"),
    ("reference.heading", "heading, rad"),
    ("reference.points", "waypoints [x, y], m; at least 3"),
    ("reference.amplitude", "amplitude A, m"),
    ("reference.wavenumber", "wave number k, rad/m"),
    ("reference.speed_x", "forward speed x', m/s; > 0"),
    (
        "disturbance",
        "the disturbances d1 (on omega) and d2 (on v) of eq. (1)",
    ),
    (
        "disturbance.d_max",
        "d_max of Assumption 1 (eq. (2)): -1 < d <= d_max < 1",
    ),
    (
        "disturbance.d1",
        "d1, multiplies omega: -1 < d1(t) <= d_max < 1 (Assumption 1)",
    ),
    (
        "disturbance.d2",
        "d2, multiplies v: -1 < d2(t) <= d_max < 1 (Assumption 1)",
    ),
    (
        "disturbance.*.offset",
        "constant offset, dimensionless; -1 < d <= d_max < 1 overall",
    ),
    (
        "disturbance.*.sines",
        "sinusoids amp sin(freq t + phase); at most 8 per channel",
    ),
    (
        "disturbance.*.sines.amp",
        "amplitude, dimensionless; the channel stays in (-1, d_max]",
    ),
    ("disturbance.*.sines.freq", "angular frequency, rad/s"),
    ("disturbance.*.sines.phase", "phase, rad"),
    (
        "disturbance.*.noise",
        "bounded random piecewise-constant component",
    ),
    (
        "disturbance.*.noise.lo",
        "lower bound, dimensionless; <= hi",
    ),
    ("disturbance.*.noise.hi", "upper bound, dimensionless"),
    ("disturbance.*.noise.hold", "hold interval, s; > 0"),
    ("disturbance.*.noise.seed", "random seed"),
    (
        "disturbance.*.bursts",
        "slip bursts: loss of effectiveness during periodic bursts",
    ),
    ("disturbance.*.bursts.start", "first burst start, s; >= 0"),
    ("disturbance.*.bursts.period", "period, s; > 0"),
    (
        "disturbance.*.bursts.duration",
        "duration of each burst, s; >= 0 and <= period",
    ),
    (
        "disturbance.*.bursts.depth",
        "loss of effectiveness during a burst, dimensionless; < 1",
    ),
    (
        "disturbance.*.band_limited",
        "band-limited noise: n random sinusoids of amplitude amplitude/n",
    ),
    (
        "disturbance.*.band_limited.amplitude",
        "bound of the noise, dimensionless; >= 0",
    ),
    (
        "disturbance.*.band_limited.max_freq",
        "highest angular frequency, rad/s; > 0",
    ),
    (
        "disturbance.*.band_limited.n",
        "number of sinusoids; with `sines`, at most 8",
    ),
    ("disturbance.*.band_limited.seed", "random seed"),
    (
        "saturation",
        "input saturation |v| <= v_max, |omega| <= omega_max",
    ),
    ("saturation.v_max", "m/s; > 0"),
    ("saturation.omega_max", "rad/s; > 0"),
    (
        "requirements",
        "what a run must hold, each with a robustness margin (signed distance to violation)",
    ),
    (
        "requirements.error_after",
        "|e| <= bound for every t >= t: { t = s in [0, duration], bound = m > 0 }",
    ),
    (
        "requirements.lateral_after",
        "|lateral error| <= bound for every t >= t: { t = s, bound = m > 0 }",
    ),
    ("requirements.error_after.t", "start of the window, s; in [0, duration]"),
    ("requirements.error_after.bound", "m; > 0"),
    ("requirements.lateral_after.t", "start of the window, s; in [0, duration]"),
    ("requirements.lateral_after.bound", "m; > 0"),
    ("requirements.v_max", "the commanded |v| <= v_max, m/s; > 0"),
    ("requirements.omega_max", "the commanded |omega| <= omega_max, rad/s; > 0"),
    (
        "requirements.barrier",
        "Delta^T P Delta < Delta^+ throughout (DNN controllers; others have no barrier)",
    ),
    (
        "requirements.no_divergence",
        "|e| stays within the divergence bound throughout",
    ),
    (
        "robot",
        "the robot between the controller and the plant: control period, delay, limits",
    ),
    (
        "robot.preset",
        "a robot preset to start from: turtlebot3-burger, turtlebot3-waffle-pi, clearpath-jackal",
    ),
    (
        "robot.control_period",
        "the controller's period, s; a whole multiple of dt, in [dt, 1] (default dt)",
    ),
    (
        "robot.delay",
        "the command reaches the wheels this much later, s; a whole multiple of dt, >= 0 (default 0)",
    ),
    ("robot.v_max", "|v| <= v_max on the wheels, m/s; > 0 (absent: none)"),
    ("robot.omega_max", "|omega| <= omega_max, rad/s; > 0 (absent: none)"),
    ("robot.a_max", "|dv/dt| <= a_max between commands, m/s^2; > 0"),
    ("robot.alpha_max", "|d omega/dt| <= alpha_max, rad/s^2; > 0"),
    ("robot.wheel_radius", "wheel radius, m; > 0, with track_width"),
    ("robot.track_width", "distance between the wheels, m; > 0, with wheel_radius"),
    (
        "robot.wheel_speed_max",
        "largest wheel speed, rad/s; > 0 (v and omega scaled together, keeping the turning radius)",
    ),
    ("robot.wheel_accel_max", "largest wheel acceleration, rad/s^2; > 0"),
    (
        "robot.pose_quantum",
        "quanta (x, y, theta) of the pose the controller sees, [m, m, rad]; in [0, 1] (0: none)",
    ),
    (
        "robot.held_measurement",
        "true: the controller's states run on the measurement of its last sample; false (default): on the measurement at every integration stage",
    ),
    (
        "robot.states",
        "what drives the controller's internal states: `applied` (on the wheels) or `computed`",
    ),
    ("noise", "Gaussian measurement noise on the pose"),
    (
        "noise.std",
        "standard deviations of (x, y, theta), [m, m, rad]; >= 0",
    ),
    ("noise.seed", "random seed"),
    ("controllers", "parameters of every controller"),
    ("controllers.c30", "controller (30)"),
    ("controllers.c30.kx", "gain K_x; > 0"),
    ("controllers.c30.ky", "gain K_y; > 0"),
    ("controllers.c30.ktheta", "gain K_theta; > 0"),
    (
        "controllers.c30.as_printed",
        "true: the law exactly as printed (with e2 and sin(e1) e1 / 4)",
    ),
    ("controllers.kanayama", "Kanayama's law"),
    ("controllers.kanayama.kx", "gain K_x, 1/s; > 0"),
    ("controllers.kanayama.ky", "gain K_y, 1/m^2; > 0"),
    ("controllers.kanayama.ktheta", "gain K_theta, 1/m; > 0"),
    ("controllers.super_twisting", "super-twisting sliding mode"),
    (
        "controllers.super_twisting.k1",
        "gain k1 of the square-root term; > 0",
    ),
    (
        "controllers.super_twisting.k2",
        "gain k2 of the integral term; > 0",
    ),
    (
        "controllers.super_twisting.k_lin",
        "linear gain k_lin, 1/s; >= 0 (0: pure super-twisting)",
    ),
    (
        "controllers.super_twisting.k3",
        "weight k3 of the lateral error in s2; > 0",
    ),
    (
        "controllers.fosm",
        "first-order sliding mode (extension): v = v_d cos(e1) + k1 sat(e2), omega = omega_d + k2 sat(e1 + arcsin(eps sat(e3))), sat(z) = z/(|z| + beta)",
    ),
    (
        "controllers.fosm.k1",
        "gain k1 of the longitudinal channel, m/s; > 0 and (k1 / beta) * dt < 2",
    ),
    (
        "controllers.fosm.k2",
        "gain k2 of the heading channel, rad/s; > 0 and (k2 / beta) * dt < 2",
    ),
    ("controllers.fosm.beta", "width beta of sat(z); > 0"),
    (
        "controllers.fosm.eps",
        "weight eps of e3 inside the arcsine; in (0, 1)",
    ),
    (
        "controllers.approx_lin",
        "approximate linearisation (extension): v = v_d cos(e1) + k_x e2, omega = omega_d + k_y e3 + k_theta e1",
    ),
    (
        "controllers.approx_lin.gains",
        "the gains: a table `scheduled` (zeta, a) or `constant` (kx, ky, ktheta)",
    ),
    (
        "controllers.approx_lin.gains.scheduled",
        "k_x = k_theta = 2 zeta a, k_y = (a^2 - omega_d^2) / v_d at every sample",
    ),
    (
        "controllers.approx_lin.gains.scheduled.zeta",
        "damping zeta of the complex poles; in (0, 1)",
    ),
    (
        "controllers.approx_lin.gains.scheduled.a",
        "natural frequency a, rad/s; > max |omega_d| of the reference (so that k_y > 0)",
    ),
    ("controllers.approx_lin.gains.constant", "constant gains"),
    ("controllers.approx_lin.gains.constant.kx", "gain k_x, 1/s; > 0"),
    (
        "controllers.approx_lin.gains.constant.ky",
        "gain k_y, 1/(m s); > 0",
    ),
    (
        "controllers.approx_lin.gains.constant.ktheta",
        "gain k_theta, 1/s; > 0",
    ),
    (
        "controllers.rpp",
        "Regulated Pure Pursuit as in Nav2 (baseline): carrot at the lookahead on the path, omega = v kappa, v regulated by curvature",
    ),
    ("controllers.rpp.desired_linear_vel", "the largest v commanded, m/s; > 0 (default: none, the reference sets the pace)"),
    ("controllers.rpp.lookahead_dist", "lookahead distance when not velocity-scaled, m; > 0 (Nav2 0.6)"),
    ("controllers.rpp.min_lookahead_dist", "smallest velocity-scaled lookahead, m; > 0, <= max_lookahead_dist (Nav2 0.3)"),
    ("controllers.rpp.max_lookahead_dist", "largest velocity-scaled lookahead, m; > 0 (Nav2 0.9)"),
    ("controllers.rpp.lookahead_time", "time that projects the speed to the velocity-scaled lookahead, s; > 0 (Nav2 1.5)"),
    ("controllers.rpp.velocity_scaled_lookahead", "scale the lookahead by |v| lookahead_time (Nav2 use_velocity_scaled_lookahead_dist; default false)"),
    ("controllers.rpp.regulated_linear_scaling_min_radius", "below this carrot radius v is scaled by R / r_min, m; >= 0 (Nav2 0.9)"),
    ("controllers.rpp.regulated_linear_scaling_min_speed", "the smallest regulated v, m/s; >= 0 (Nav2 0.25; default 0)"),
    ("controllers.rpp.rotate_to_heading_min_angle", "rotate in place when the carrot is further off the heading, rad; > 0 (Nav2 0.785)"),
    ("controllers.rpp.rotate_to_heading_angular_vel", "omega of a rotation in place, rad/s; > 0 (Nav2 1.8)"),
    ("controllers.rpp.k_along", "pull on the along-track error, 1/s; >= 0 (not Nav2's; 0 follows the path at v_d; default 1)"),
    (
        "controllers.mpc",
        "LTV MPC on the tracking-error model (baseline): a QP (Clarabel) every period over the horizon, the robot's limits as constraints",
    ),
    ("controllers.mpc.horizon", "steps N of the horizon; an integer in [1, 200] (default 25)"),
    ("controllers.mpc.period", "prediction step and shortest time between solves, s; > 0 (default 0.02)"),
    ("controllers.mpc.q", "diagonal of Q, the weights of e1, e2, e3; each >= 0 (default [1, 10, 10])"),
    ("controllers.mpc.r", "diagonal of R, the weights of tau1, tau2; each > 0 (default [0.1, 0.1])"),
    (
        "controllers.dnn_ism",
        "the DNN + ISM controller (and its variants ism, dnn-ism-bl)",
    ),
    (
        "controllers.dnn_ism.reading",
        "reading of eqs. (19)-(21): working or as-printed",
    ),
    (
        "controllers.dnn_ism.surface_on_measured",
        "override: sliding variable on the measured e",
    ),
    (
        "controllers.dnn_ism.nominal_on_measured",
        "override: nominal feedback on the measured e",
    ),
    (
        "controllers.dnn_ism.nominal_sign",
        "override: sign of the nominal feedback; 1 or -1",
    ),
    (
        "controllers.dnn_ism.k",
        "nominal gain K of eq. (19), 2x3 rows",
    ),
    (
        "controllers.dnn_ism.gamma",
        "gamma of Theorem 2 (rho = bound + gamma), m/s; > 0",
    ),
    (
        "controllers.dnn_ism.rho",
        "switching gain rho of eq. (20); > 0; derived when absent",
    ),
    (
        "controllers.dnn_ism.switch",
        "switching law: unit-vector, sign or boundary-layer",
    ),
    ("controllers.dnn_ism.eps", "boundary-layer width; > 0"),
    (
        "controllers.dnn_ism.weights",
        "weight ablation: adaptive, frozen or zero",
    ),
    (
        "controllers.dnn_ism.dnn",
        "the DNN identifier, eqs. (7)-(14)",
    ),
    ("controllers.dnn_ism.dnn.a0", "A0, 3x3 rows, 1/s; Hurwitz"),
    (
        "controllers.dnn_ism.dnn.k1",
        "learning gain K1 (scalar or 3x3); symmetric positive definite",
    ),
    (
        "controllers.dnn_ism.dnn.k2",
        "learning gain K2 (scalar or 2x2); symmetric positive definite",
    ),
    (
        "controllers.dnn_ism.dnn.p",
        "P of eq. (14) (scalar or 3x3); symmetric positive definite",
    ),
    (
        "controllers.dnn_ism.dnn.alpha",
        "leakage alpha, 1/s; > 0 (eqs. (14)-(15))",
    ),
    (
        "controllers.dnn_ism.dnn.delta_bar",
        "barrier bound Delta^+ of eq. (14); > 0 and > Delta(0)^T P Delta(0)",
    ),
    (
        "controllers.dnn_ism.dnn.w_init_range",
        "range [lo, hi] of the uniform initial weights; lo <= hi",
    ),
    (
        "controllers.dnn_ism.dnn.w_init_seed",
        "seed of the initial weights W(0)",
    ),
    (
        "controllers.dnn_ism.dnn.e_hat0",
        "e_hat(0): a vector [m, m, rad], or \"measured\" for e(0)",
    ),
    (
        "controllers.dnn_ism.dnn.allow_sigmoid_poles",
        "true: sigmoids with poles are a warning, not an error",
    ),
    (
        "controllers.dnn_ism.dnn.injection",
        "output-injection gain, 1/s (extension; 0 = the paper); >= 0",
    ),
    (
        "controllers.dnn_ism.dnn.*",
        "sigmoid of eq. (11): a / (1 + b exp(-c^T e)), a and b of the same sign, a != 0",
    ),
    ("controllers.dnn_ism.dnn.*.a_scale", "scale of a"),
    (
        "controllers.dnn_ism.dnn.*.a",
        "a~ (9 entries for sigma1, 2 for sigma2)",
    ),
    ("controllers.dnn_ism.dnn.*.b_scale", "scale of b"),
    (
        "controllers.dnn_ism.dnn.*.b",
        "b~ (9 entries for sigma1, 2 for sigma2)",
    ),
    ("controllers.dnn_ism.dnn.*.c_scale", "scale of c"),
    (
        "controllers.dnn_ism.dnn.*.c",
        "rows of c (3 for sigma1, 2 for sigma2), 1/m or 1/rad per entry",
    ),
    (
        "controllers.dnn_ism.dnn.*.c_mapping",
        "how sigma1's 9 entries take the 3 rows of c (sigma1 only)",
    ),
    (
        "design",
        "LMI design (`neurotrack design`): inequality (15) and Theorem 2",
    ),
    ("design.w1_bound", "W1^+, bound of ||W1*||_F^2; >= 0"),
    ("design.w2_bound", "W2^+, bound of ||W2*||_F^2; >= 0"),
    (
        "design.q",
        "q = sigma1^+ + L_sigma2 of (15); > 0; computed from the sigmoids when absent",
    ),
    ("design.qe", "Q_e = qe I of Theorem 2; > 0"),
    ("design.q_phi", "Q_Phi = q_phi I of Theorem 2; > 0"),
    ("design.mu", "decay rate mu of Theorem 2, 1/s; >= 0"),
    ("design.k_max", "bound on ||K||_2; > 0"),
    (
        "design.model",
        "dynamics of Theorem 2: sliding (working reading) or a0 (as printed)",
    ),
];

/// The documentation line (unit and rule) of a dotted path (`disturbance.d1.sines.freq`; the
/// numeric components that index arrays, as in `disturbance.d1.sines.0.freq`, are skipped), if
/// any. Exact entries win over entries with `*` segments.
pub fn field_doc(path: &str) -> Option<&'static str> {
    let segs: Vec<&str> = path
        .split('.')
        .filter(|s| s.parse::<usize>().is_err())
        .collect();
    let path = segs.join(".");
    let path = path.as_str();
    let matches = |pattern: &str| {
        let p: Vec<&str> = pattern.split('.').collect();
        p.len() == segs.len() && p.iter().zip(&segs).all(|(a, b)| *a == "*" || a == b)
    };
    FIELD_DOCS
        .iter()
        .find(|(p, _)| *p == path)
        .or_else(|| FIELD_DOCS.iter().find(|(p, _)| matches(p)))
        .map(|(_, d)| *d)
}

/// The bracket depth change of a TOML value text (brackets inside strings do not count).
fn bracket_delta(s: &str) -> i32 {
    let mut depth = 0;
    let mut quote: Option<char> = None;
    let mut escaped = false;
    for c in s.chars() {
        match quote {
            Some(q) => {
                if escaped {
                    escaped = false;
                } else if c == '\\' && q == '"' {
                    escaped = true;
                } else if c == q {
                    quote = None;
                }
            }
            None => match c {
                '"' | '\'' => quote = Some(c),
                '[' => depth += 1,
                ']' => depth -= 1,
                '#' => break,
                _ => {}
            },
        }
    }
    depth
}

/// `toml` (as written by [`super::Scenario::to_toml`]) with a `# path: unit; rule` comment line
/// before every table header and key that [`field_doc`] documents. Comments only: the text parses
/// to the same value.
pub fn annotate(toml: &str) -> String {
    let mut out = String::with_capacity(toml.len() * 2);
    let mut table = String::new();
    let mut depth = 0i32;
    for line in toml.lines() {
        if depth == 0 {
            let trimmed = line.trim();
            let path = if trimmed.starts_with('[') {
                table = trimmed.trim_matches(['[', ']']).trim().to_string();
                Some(table.clone())
            } else {
                trimmed
                    .split_once(" = ")
                    .map(|(k, _)| k.trim().trim_matches('"'))
                    .filter(|k| !k.is_empty() && !k.starts_with('#'))
                    .map(|k| {
                        if table.is_empty() {
                            k.to_string()
                        } else {
                            format!("{table}.{k}")
                        }
                    })
            };
            if let Some(doc) = path.as_deref().and_then(field_doc) {
                let key = path.as_deref().unwrap_or_default();
                let key = if trimmed.starts_with('[') {
                    key
                } else {
                    key.rsplit('.').next().unwrap_or(key)
                };
                out += &format!("# {key}: {doc}\n");
            }
            if !trimmed.starts_with('[') {
                if let Some((_, value)) = trimmed.split_once(" = ") {
                    depth += bracket_delta(value);
                }
            }
        } else {
            depth += bracket_delta(line);
        }
        out += line;
        out.push('\n');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::{Scenario, PRESETS};

    // The annotated TOML of every preset parses back to the same scenario, and every key the
    // scenario writes has its comment line.
    #[test]
    fn annotated_presets_round_trip_and_every_field_is_documented() {
        for (name, _) in PRESETS {
            let scn = Scenario::preset(name).unwrap();
            let text = scn.to_toml_documented();
            let back =
                Scenario::from_toml_str(&text, name).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_eq!(back, scn, "{name}");
            let lines: Vec<&str> = text.lines().collect();
            for (i, l) in lines.iter().enumerate() {
                let starts_key =
                    !l.starts_with([' ', '#', ']']) && (l.contains(" = ") || l.starts_with('['));
                if starts_key && !l.is_empty() {
                    assert!(
                        i > 0 && lines[i - 1].starts_with("# "),
                        "{name}: no comment before `{l}`"
                    );
                }
            }
        }
    }

    #[test]
    fn docs_name_units_and_rules() {
        assert!(field_doc("disturbance.d2.sines.freq")
            .unwrap()
            .contains("rad/s"));
        assert!(field_doc("dt").unwrap().contains("> 0"));
        let max = format!("{:e}", crate::scenario::MAX_DURATION);
        assert!(field_doc("duration").unwrap().contains(&max), "{max}");
        assert!(field_doc("disturbance.d1")
            .unwrap()
            .contains("-1 < d1(t) <= d_max < 1"));
        assert!(field_doc("controllers.dnn_ism.dnn.sigma2.c").is_some());
        assert!(field_doc("no.such.field").is_none());
    }
}
