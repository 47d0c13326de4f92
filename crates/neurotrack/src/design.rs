//! `neurotrack design`: the LMI design of a scenario, P from inequality (15) and K from Theorem 2,
//! certified by `neurotrack-design`, and the check of the paper's printed P and K.

use crate::controllers::ControllerKind;
use crate::error::{Error, Result};
use crate::scenario::rules::ScalarOrMatrix;
use crate::scenario::{Checked, DesignModel, Scenario};
use nalgebra::{Matrix2x3, Matrix3};
use neurotrack_design::linalg::rows;
use neurotrack_design::riccati::{check_riccati, design_riccati, RiccatiSpec};
use neurotrack_design::theorem2::{check_gain, design_theorem2, max_mu, Theorem2Spec};
use neurotrack_design::DesignError;
use serde_json::{json, Value};

/// A design stage that failed, with the design crate's error.
#[derive(Clone, Debug, PartialEq)]
pub struct DesignFailure {
    /// `inequality (15)` or `Theorem 2`.
    pub stage: &'static str,
    /// The design crate's error.
    pub error: DesignError,
}

impl DesignFailure {
    /// `true` when the stage's LMIs are infeasible.
    pub fn is_infeasible(&self) -> bool {
        self.error.is_infeasible()
    }

    /// As a library error ([`Error::DesignInfeasible`] or [`Error::Design`]).
    pub fn to_error(&self) -> Error {
        Error::design(self.stage, self.error.clone())
    }
}

impl std::fmt::Display for DesignFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.stage, self.error)
    }
}

/// The LMI design of a scenario.
#[derive(Clone, Debug)]
pub struct ScenarioDesign {
    /// The JSON report (keys `status`, `riccati`, `theorem2`, and more).
    pub json: Value,
    /// The designed gain `K` for `u0 = K e` (Theorem 2), when solved.
    pub k: Option<Matrix2x3<f64>>,
    /// The designed `P` of (15), when solved.
    pub p: Option<Matrix3<f64>>,
    /// Notes (e.g. why the sigmoid bounds were not computed).
    pub notes: Vec<String>,
    /// The first infeasibility or failure, if any.
    pub failure: Option<DesignFailure>,
}

fn b() -> nalgebra::Matrix3x2<f64> {
    neurotrack_core::error::b_matrix()
}

/// The largest real part of `eig(A + B K)` over the vertices of the scenario's design model
/// (`[design] model`): whether the nominal feedback `u0 = K e` stabilises Theorem 2's model.
pub(crate) fn nominal_closed_loop_max_re(
    scn: &Scenario,
    checked: &Checked,
    k: &Matrix2x3<f64>,
) -> f64 {
    let a0 = &scn.controllers.dnn_ism.dnn.a0;
    let vertices = match scn.design.model {
        DesignModel::Sliding => sliding_vertices(scn, checked),
        DesignModel::A0 => vec![Matrix3::from_fn(|i, j| a0[i][j])],
    };
    vertices
        .iter()
        .map(|a| neurotrack_design::linalg::spectral_abscissa(&(a + b() * k)))
        .fold(f64::NEG_INFINITY, f64::max)
}

/// The vertices of the sliding-surface dynamics (working reading) over the reference:
/// `[[-10, 0, 0], [0, -10, 0], [v, -w, 0]]` with `v` in `[v_min, v_max]` and `w` in
/// `[-(1 + d_max) omega_max, (1 + d_max) omega_max]` (rows 1-2 are `G A0`, row 3 is eq. (5)).
pub fn sliding_vertices(scn: &Scenario, checked: &Checked) -> Vec<Matrix3<f64>> {
    let a0 = &scn.controllers.dnn_ism.dnn.a0;
    let (vmin, vmax, wmax) = checked.ref_bounds();
    let dmax = checked.d_bounds()[0].1.max(0.0);
    let w = (1.0 + dmax) * wmax;
    let mut out = Vec::new();
    for v in [vmin, vmax] {
        for wv in [-w, w] {
            out.push(Matrix3::new(
                a0[0][0], a0[0][1], a0[0][2], a0[1][0], a0[1][1], a0[1][2], v, -wv, 0.0,
            ));
        }
    }
    out
}

fn err_json(e: &DesignError) -> Value {
    json!({ "status": if e.is_infeasible() { "infeasible" } else { "failed" }, "message": e.to_string() })
}

/// The largest magnitude accepted for a `[design]` input (`w1_bound`, `w2_bound`, `q`, `qe`,
/// `q_phi`, `mu`, `k_max`): the LMIs are solved in floating point, and larger entries overflow or
/// lose every digit, so such an input is a configuration error, never "infeasible".
pub const MAX_DESIGN_INPUT: f64 = 1e6;

/// Validate the `[design]` inputs as configuration (exit 2), each error naming the field and its
/// rule: `w1_bound`, `w2_bound`, `mu` in `[0, MAX]`; `q`, `qe`, `q_phi`, `k_max` in `(0, MAX]`,
/// with `MAX` = [`MAX_DESIGN_INPUT`].
fn check_design_inputs(cfg: &crate::scenario::DesignCfg) -> Result<()> {
    let max = MAX_DESIGN_INPUT;
    let closed = [
        ("w1_bound", Some(cfg.w1_bound)),
        ("w2_bound", Some(cfg.w2_bound)),
        ("mu", Some(cfg.mu)),
    ];
    let open = [
        ("q", cfg.q),
        ("qe", Some(cfg.qe)),
        ("q_phi", Some(cfg.q_phi)),
        ("k_max", cfg.k_max),
    ];
    for (zero_ok, list) in [(true, &closed[..]), (false, &open[..])] {
        for (f, v) in list {
            let Some(v) = *v else { continue };
            let low_ok = if zero_ok { v >= 0.0 } else { v > 0.0 };
            if !(low_ok && v <= max) {
                let range = if zero_ok { "[0, " } else { "(0, " };
                return Err(Error::config(
                    format!("design.{f}"),
                    format!("must be in {range}{max:e}] (got {v:e})"),
                ));
            }
        }
    }
    Ok(())
}

/// Run the design of a scenario.
pub fn design(scn: &Scenario) -> Result<ScenarioDesign> {
    let checked = scn.check()?;
    // The identifier's parameters (A0 Hurwitz, alpha > 0, P > 0, ...) are validated as for a run.
    scn.dnn_ism(ControllerKind::DnnIsm, &checked)?;
    let d = &scn.controllers.dnn_ism.dnn;
    let cfg = &scn.design;
    check_design_inputs(cfg)?;
    if !(d.alpha > 0.0) {
        return Err(Error::config(
            "controllers.dnn_ism.dnn.alpha",
            "must be > 0 (eq. (15))",
        ));
    }
    let mut notes = Vec::new();
    let (s1, s2) = scn.sigmoids()?;
    let (sup1, lip2) = (s1.sup_norm_sq(), s2.lipschitz_sq());
    let computed_q = match (sup1, lip2) {
        (Some(a), Some(b)) => Some(a + b),
        _ => None,
    };
    // Which of the two terms of q does not exist (a sigmoid with a pole), for the messages.
    let missing = match (sup1, lip2) {
        (None, None) => {
            "sigma1 and sigma2 have poles, so sigma1^+ and L_sigma2 (eq. (12)) do not exist"
                .to_string()
        }
        (None, Some(b)) => {
            format!("sigma1 has poles, so sigma1^+ (eq. (12)) does not exist (L_sigma2 = {b:.3e})")
        }
        (Some(a), None) => {
            format!("sigma2 has poles, so L_sigma2 (eq. (12)) does not exist (sigma1^+ = {a:.3e})")
        }
        (Some(_), Some(_)) => String::new(),
    };
    let q = match (cfg.q, computed_q) {
        (Some(q), Some(c)) => {
            notes.push(format!(
                "q = {q} from [design] (the sigmoids give sigma1^+ + L_sigma2 = {c:.4e})"
            ));
            q
        }
        (Some(q), None) => {
            notes.push(format!("{missing}; q = {q} is taken from [design] q"));
            q
        }
        (None, Some(c)) => c,
        (None, None) => {
            return Err(Error::config(
                "design.q",
                format!("{missing}: give q explicitly or use pole-free sigmoids"),
            ))
        }
    };
    let a0 = Matrix3::from_fn(|i, j| d.a0[i][j]);
    let r = cfg.w1_bound + cfg.w2_bound;
    let rspec = RiccatiSpec::new(a0, d.alpha, r, q);
    let mut failure = None;
    let (riccati, p) = match design_riccati(&rspec) {
        Ok(des) => (
            json!({
                "status": "solved",
                "P": rows(&des.p),
                "min_eig_P": des.min_eig_p,
                "max_eig_residual": des.max_eig_residual,
                "solve_ms": des.solve_ms,
                "r": r, "q": q, "alpha": d.alpha,
            }),
            Some(des.p),
        ),
        Err(e) => {
            failure.get_or_insert(DesignFailure {
                stage: "inequality (15)",
                error: e.clone(),
            });
            (err_json(&e), None)
        }
    };
    // The configured P and the paper's printed 280 I, checked against (15).
    let mut p_checks = serde_json::Map::new();
    let configured_p = match &d.p {
        ScalarOrMatrix::Scalar(c) => Matrix3::identity() * *c,
        ScalarOrMatrix::Rows(r) => Matrix3::from_fn(|i, j| r[i][j]),
    };
    for (name, pm) in [
        ("configured", configured_p),
        ("printed_280I", Matrix3::identity() * 280.0),
    ] {
        let v = match check_riccati(&rspec, &pm) {
            Ok(c) => json!({
                "feasible": c.feasible,
                "max_eig_residual": c.max_eig_residual,
                "max_weight_bound": c.max_weight_bound,
            }),
            Err(e) => err_json(&e),
        };
        p_checks.insert(name.to_string(), v);
    }

    let vertices = match cfg.model {
        DesignModel::Sliding => sliding_vertices(scn, &checked),
        DesignModel::A0 => vec![a0],
    };
    let mut tspec = Theorem2Spec::new(
        a0,
        b(),
        Matrix3::identity() * cfg.qe,
        Matrix3::identity() * cfg.q_phi,
        cfg.mu,
    );
    tspec.a_vertices = vertices;
    tspec.k_max = cfg.k_max;
    let (theorem2, k) = match design_theorem2(&tspec) {
        Ok(des) => (
            json!({
                "status": "solved",
                "K": rows(&des.k),
                "P2": rows(&des.p2),
                "mu": des.mu,
                "max_eig_residual": des.max_eig_residual,
                "closed_loop_max_re": des.closed_loop_max_re,
                "k_norm": des.k_norm,
                "k_max": cfg.k_max,
                "solve_ms": des.solve_ms,
                "model": match cfg.model { DesignModel::Sliding => "sliding", DesignModel::A0 => "a0" },
                "vertices": tspec.a_vertices.len(),
            }),
            Some(des.k),
        ),
        Err(e) => {
            failure.get_or_insert(DesignFailure {
                stage: "Theorem 2",
                error: e.clone(),
            });
            (err_json(&e), None)
        }
    };
    let mu_max = match max_mu(&tspec, 50.0, 1e-3) {
        Ok(m) => json!(m),
        Err(e) => err_json(&e),
    };
    // The paper's K, with both signs of the nominal feedback (u0 = +K e as printed, -K e working).
    let paper_k = Matrix2x3::from_fn(|i, j| scn.controllers.dnn_ism.k[i][j]);
    let mut k_checks = serde_json::Map::new();
    for (name, kk) in [("u0_plus_K", paper_k), ("u0_minus_K", -paper_k)] {
        let v = match check_gain(&tspec, &kk) {
            Ok(g) => json!({
                "admissible": g.admissible,
                "max_mu": g.max_mu,
                "closed_loop_max_re": g.closed_loop_max_re,
            }),
            Err(e) => err_json(&e),
        };
        k_checks.insert(name.to_string(), v);
    }
    let status = match &failure {
        Some(f) if f.is_infeasible() => "infeasible",
        Some(_) => "failed",
        None => "solved",
    };
    let json = json!({
        "status": status,
        "scenario": scn.name,
        "riccati": riccati,
        "riccati_check": p_checks,
        "theorem2": theorem2,
        "theorem2_max_mu": mu_max,
        "paper_k_check": k_checks,
        "notes": notes,
    });
    Ok(ScenarioDesign {
        json,
        k,
        p,
        notes,
        failure,
    })
}

/// Read a design JSON file (as written by `neurotrack design --json`) and return its `K`.
pub fn k_from_json(text: &str, what: &str) -> Result<Matrix2x3<f64>> {
    let v: Value = serde_json::from_str(text).map_err(|e| Error::Json {
        what: what.into(),
        source: e,
    })?;
    let k = v
        .pointer("/theorem2/K")
        .and_then(Value::as_array)
        .ok_or_else(|| Error::config("theorem2.K", "missing in the design file"))?;
    let mut m = Matrix2x3::zeros();
    if k.len() != 2 {
        return Err(Error::config("theorem2.K", "must have 2 rows"));
    }
    for (i, row) in k.iter().enumerate() {
        let row = row
            .as_array()
            .filter(|r| r.len() == 3)
            .ok_or_else(|| Error::config("theorem2.K", "rows must have 3 numbers"))?;
        for (j, x) in row.iter().enumerate() {
            m[(i, j)] = x
                .as_f64()
                .filter(|x| x.is_finite())
                .ok_or_else(|| Error::config("theorem2.K", "entries must be finite numbers"))?;
        }
    }
    Ok(m)
}

/// Where `run --design` takes the nominal gain `K` from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum GainSource {
    /// Design it now from the scenario ([`design`]).
    Auto,
    /// A design JSON file written by `neurotrack design --json`.
    File(std::path::PathBuf),
}

impl GainSource {
    /// `auto`, or a file path.
    pub fn parse(s: &str) -> Self {
        if s == "auto" {
            GainSource::Auto
        } else {
            GainSource::File(s.into())
        }
    }
}

/// The error for a `--design` value that is neither `auto` nor an existing file.
fn not_a_gain_source(path: &std::path::Path) -> Error {
    let name = path.display().to_string();
    let hint = if crate::controllers::edit_distance(&name, "auto") <= 2 {
        " (did you mean `auto`?)"
    } else {
        ""
    };
    Error::config(
        "design",
        format!("`{name}` is neither `auto` nor an existing design JSON file{hint}"),
    )
}

/// The designed `K` of a scenario: an error ([`Error::DesignInfeasible`] or [`Error::Design`])
/// when Theorem 2 (or inequality (15)) has no solution.
pub fn designed_k(scn: &Scenario) -> Result<Matrix2x3<f64>> {
    let d = design(scn)?;
    match (d.k, &d.failure) {
        (Some(k), _) => Ok(k),
        (None, Some(f)) => Err(f.to_error()),
        (None, None) => Err(Error::config("design", "the design produced no K")),
    }
}

/// Take `K` from `source` and use it in the scenario's DNN + ISM controller ([`apply_k`]);
/// returns the `K` used.
pub fn apply_gain_source(scn: &mut Scenario, source: &GainSource) -> Result<Matrix2x3<f64>> {
    let k = match source {
        GainSource::Auto => designed_k(scn)?,
        GainSource::File(path) => {
            if matches!(std::fs::metadata(path), Err(e) if e.kind() == std::io::ErrorKind::NotFound)
            {
                return Err(not_a_gain_source(path));
            }
            let text = crate::limits::read_input_text(
                path,
                crate::limits::MAX_CONFIG_BYTES,
                "a design file",
            )?;
            k_from_json(&text, &path.display().to_string())?
        }
    };
    apply_k(scn, &k);
    Ok(k)
}

/// `neurotrack paper`: the LMI design of the `paper` preset, then the reproduction
/// ([`crate::paper::reproduce`]) with the design in the report.
pub fn paper_with_design(
    dir: &std::path::Path,
    opts: &crate::paper::PaperOptions,
) -> Result<crate::paper::PaperOutcome> {
    let d = design(&Scenario::preset("paper")?)?;
    crate::paper::reproduce(dir, opts, Some(html(&d)))
}

/// Use a designed `K` in the DNN + ISM controller: `u0 = K e` (nominal sign +1).
pub fn apply_k(scn: &mut Scenario, k: &Matrix2x3<f64>) {
    let c = &mut scn.controllers.dnn_ism;
    c.k = [
        [k[(0, 0)], k[(0, 1)], k[(0, 2)]],
        [k[(1, 0)], k[(1, 1)], k[(1, 2)]],
    ];
    c.nominal_sign = Some(1.0);
}

/// An HTML fragment with the design, for the paper report.
pub fn html(d: &ScenarioDesign) -> String {
    crate::report::design_html(&d.json, &d.notes)
}

/// `x` with 4 significant digits (fixed notation for magnitudes in `[1e-3, 1e4)`, else
/// scientific).
pub(crate) fn sig4(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    // The exponent of the value rounded to 4 digits (99.9996 is 100.0, not 99.100).
    let rounded: f64 = format!("{x:.3e}").parse().unwrap_or(x);
    let exp = rounded.abs().log10().floor() as i32;
    if (-3..4).contains(&exp) {
        let decimals = (3 - exp).max(0) as usize;
        format!("{x:.decimals$}")
    } else {
        format!("{x:.3e}")
    }
}

/// A matrix of a design JSON (an array of rows) with 4 significant digits, one row per line; an
/// entry below [`crate::report::NOISE`] times the largest magnitude is shown as `0`.
fn matrix_text(v: Option<&Value>, indent: &str) -> String {
    let Some(rows) = v.and_then(Value::as_array) else {
        return format!("{indent}-\n");
    };
    let nums = |r: &Value| -> Vec<Option<f64>> {
        r.as_array()
            .map(|r| r.iter().map(Value::as_f64).collect())
            .unwrap_or_default()
    };
    let scale = rows
        .iter()
        .flat_map(nums)
        .flatten()
        .fold(0.0f64, |a, x| a.max(x.abs()));
    let cells: Vec<Vec<String>> = rows
        .iter()
        .map(|r| {
            nums(r)
                .into_iter()
                .map(|x| match x {
                    Some(x) if x.abs() < crate::report::NOISE * scale => "0".into(),
                    Some(x) => sig4(x),
                    None => "-".into(),
                })
                .collect()
        })
        .collect();
    let width = cells.iter().flatten().map(String::len).max().unwrap_or(1);
    let mut s = String::new();
    for row in &cells {
        let row: Vec<String> = row.iter().map(|c| format!("{c:>width$}")).collect();
        s += &format!("{indent}[{}]\n", row.join("  "));
    }
    s
}

/// A number of a design JSON with 4 significant digits (`-` when absent or null).
fn num_text(v: Option<&Value>) -> String {
    v.and_then(Value::as_f64).map_or("-".into(), sig4)
}

/// The design as text for a reader: what is feasible, `P` and `K` with 4 significant digits,
/// the verdict on the configured / printed `P` and the paper's `K`, residuals and solve times.
/// The notes are not included (they are [`ScenarioDesign::notes`]).
pub fn text(d: &ScenarioDesign) -> String {
    let j = &d.json;
    let get = |p: &str| j.pointer(p);
    let status = |p: &str| get(p).and_then(Value::as_str).unwrap_or("-").to_string();
    let mut s = format!(
        "LMI design of `{}`: {}\n\n",
        get("/scenario").and_then(Value::as_str).unwrap_or("-"),
        status("/status")
    );
    s += &format!("Inequality (15), P: {}", status("/riccati/status"));
    if let Some(m) = get("/riccati/message").and_then(Value::as_str) {
        s += &format!(" ({m})\n");
    } else {
        s += &format!(
            " in {} ms (r = {}, q = {}, alpha = {})\n",
            num_text(get("/riccati/solve_ms")),
            num_text(get("/riccati/r")),
            num_text(get("/riccati/q")),
            num_text(get("/riccati/alpha")),
        );
        s += "  P =\n";
        s += &matrix_text(get("/riccati/P"), "    ");
        s += &format!(
            "  min eig P = {}, max eig of the LMI residual = {} (< 0: strictly feasible)\n",
            num_text(get("/riccati/min_eig_P")),
            num_text(get("/riccati/max_eig_residual")),
        );
    }
    for (key, label) in [
        ("configured", "the configured P"),
        ("printed_280I", "the paper's P = 280 I"),
    ] {
        let base = format!("/riccati_check/{key}");
        let verdict = match get(&format!("{base}/feasible")).and_then(Value::as_bool) {
            Some(true) => "satisfies (15)".to_string(),
            Some(false) => "does NOT satisfy (15)".to_string(),
            None => status(&format!("{base}/message")),
        };
        s += &format!(
            "  {label}: {verdict} (max eig residual {}, largest admissible weight bound {})\n",
            num_text(get(&format!("{base}/max_eig_residual"))),
            num_text(get(&format!("{base}/max_weight_bound"))),
        );
    }
    s += &format!("\nTheorem 2, K: {}", status("/theorem2/status"));
    if let Some(m) = get("/theorem2/message").and_then(Value::as_str) {
        s += &format!(" ({m})\n");
    } else {
        s += &format!(
            " in {} ms (model {}, {} vertices)\n",
            num_text(get("/theorem2/solve_ms")),
            status("/theorem2/model"),
            get("/theorem2/vertices")
                .and_then(Value::as_u64)
                .unwrap_or(0),
        );
        s += "  K (u0 = K e) =\n";
        s += &matrix_text(get("/theorem2/K"), "    ");
        let cap = crate::report::on_cap(
            get("/theorem2/k_norm").and_then(Value::as_f64),
            get("/theorem2/k_max").and_then(Value::as_f64),
        );
        s += &format!(
            "  mu = {}, ||K||_2 = {}{}, closed-loop max Re = {}, max eig of the LMI residual = {}\n",
            num_text(get("/theorem2/mu")),
            num_text(get("/theorem2/k_norm")),
            cap.map_or(String::new(), |c| format!(
                " (on its cap k_max = {}: limited by the cap, not by the LMIs)",
                sig4(c)
            )),
            num_text(get("/theorem2/closed_loop_max_re")),
            num_text(get("/theorem2/max_eig_residual")),
        );
    }
    match get("/theorem2_max_mu") {
        Some(Value::Number(n)) => {
            s += &format!(
                "  largest feasible mu = {}\n",
                n.as_f64().map_or("-".into(), sig4)
            )
        }
        Some(v) => {
            s += &format!(
                "  largest feasible mu: {}\n",
                v.pointer("/message").and_then(Value::as_str).unwrap_or("-")
            )
        }
        None => {}
    }
    for (key, label) in [
        ("u0_plus_K", "the paper's K with u0 = +K e (as printed)"),
        ("u0_minus_K", "the paper's K with u0 = -K e"),
    ] {
        let base = format!("/paper_k_check/{key}");
        let verdict = match get(&format!("{base}/admissible")).and_then(Value::as_bool) {
            Some(true) => format!(
                "admissible (largest mu {})",
                num_text(get(&format!("{base}/max_mu")))
            ),
            Some(false) => "NOT admissible".to_string(),
            None => status(&format!("{base}/message")),
        };
        s += &format!(
            "  {label}: {verdict}, closed-loop max Re = {}\n",
            num_text(get(&format!("{base}/closed_loop_max_re"))),
        );
    }
    s
}

#[cfg(test)]
mod text_tests {
    use super::*;

    // sig4 keeps four significant digits: the printed value parses back within half a unit of
    // the fourth digit.
    #[test]
    fn sig4_has_four_significant_digits() {
        for x in [
            -1.9609919090760464,
            -99.97503140654442,
            -99.99999657958745,
            9999.6,
            0.001122176125803893,
            1.0840672486698502e-5,
            7.499873862517032e-25,
            12345.678,
            101867313.26130001,
            -0.04244411354308449,
        ] {
            let s = sig4(x);
            let back: f64 = s.parse().unwrap();
            // Half a unit of the fourth digit (of the rounded value, which may be a decade up).
            let unit = 10f64.powi(back.abs().log10().floor() as i32 - 3);
            assert!((back - x).abs() <= 0.5 * unit * (1.0 + 1e-9), "{x} -> {s}");
            let digits = s
                .split(['e', 'E'])
                .next()
                .unwrap()
                .chars()
                .filter(char::is_ascii_digit)
                .collect::<String>();
            assert_eq!(digits.trim_start_matches('0').len(), 4, "{x} -> {s}");
        }
    }
}
