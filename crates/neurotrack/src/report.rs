//! Figures and tables of the reports. The files go into an output folder through an
//! [`OutputSet`] (see [`crate::output`]: marking, locking, all-or-nothing sets).

use crate::error::{Error, Result};
use crate::output::OutputSet;
use crate::runner::RunResult;

/// A figure rendered in memory: its SVG text and PNG bytes.
#[derive(Clone, Debug)]
pub struct RenderedFigure {
    /// The file stem (`fig5_xy`).
    pub stem: String,
    /// The SVG text.
    pub svg: String,
    /// The PNG bytes.
    pub png: Vec<u8>,
}

/// Render a figure to SVG and PNG in memory (no file is touched; safe to call in parallel).
pub fn render_figure(stem: &str, fig: &neurotrack_plot::Figure) -> Result<RenderedFigure> {
    let svg = neurotrack_plot::render_svg(fig).map_err(|e| Error::io(stem, e))?;
    let png = neurotrack_plot::render_png(fig).map_err(|e| Error::io(stem, e))?;
    Ok(RenderedFigure {
        stem: stem.to_string(),
        svg,
        png,
    })
}

/// Add a rendered figure to `set` as `stem.svg` and `stem.png`.
pub fn write_figure(set: &mut OutputSet<'_>, fig: &RenderedFigure) -> Result<()> {
    set.write(&format!("{}.svg", fig.stem), fig.svg.as_bytes())?;
    set.write(&format!("{}.png", fig.stem), &fig.png)?;
    Ok(())
}

fn fmt(x: Option<f64>) -> String {
    match x {
        Some(v) if v.is_finite() => format!("{v:.4e}"),
        _ => "-".into(),
    }
}

/// The metrics table (Markdown) of labelled runs.
pub fn metrics_markdown(runs: &[(String, &RunResult)]) -> String {
    let mut s = String::from(
        "| run | controller | status | rms_e | max_e | iae | ise | itae | effort | tv_omega_per_s | barrier max |\n|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for (label, r) in runs {
        let m = &r.metrics;
        let status = if r.status.is_ok() {
            r.status.to_string()
        } else {
            format!("{} at t = {:.3} s", r.status, r.simulated_s)
        };
        s += &format!(
            "| {label} | {} | {status} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
            r.controller,
            fmt(m.rms_e),
            fmt(m.max_e),
            fmt(m.iae),
            fmt(m.ise),
            fmt(m.itae),
            fmt(m.effort),
            fmt(m.tv_omega_per_s),
            fmt(r.barrier.map(|b| b.max)),
        );
    }
    s
}

/// Escape text for HTML.
pub fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// A minimal Markdown-table-to-HTML conversion (for the metrics table).
pub fn markdown_table_to_html(md: &str) -> String {
    let mut out = String::from("<table>\n");
    for (i, line) in md.lines().enumerate() {
        if i == 1 {
            continue;
        }
        let cells: Vec<_> = line
            .trim()
            .trim_matches('|')
            .split('|')
            .map(str::trim)
            .collect();
        let tag = if i == 0 { "th" } else { "td" };
        out += "<tr>";
        for c in cells {
            out += &format!("<{tag}>{}</{tag}>", html_escape(c));
        }
        out += "</tr>\n";
    }
    out + "</table>\n"
}

/// `v` with 4 significant digits (`-` if not a number).
pub(crate) fn sig4(v: &serde_json::Value) -> String {
    match v.as_f64() {
        Some(0.0) => "0".into(),
        Some(x) if x.is_finite() && (1e-3..1e5).contains(&x.abs()) => {
            let digits = (3 - x.abs().log10().floor() as i32).clamp(0, 6) as usize;
            let s = format!("{x:.digits$}");
            // Rounding may carry into a new leading digit (99.99999 -> 100.00): one decimal less.
            let sig = s.trim_start_matches('-').replace('.', "");
            if digits > 0 && sig.trim_start_matches('0').len() > 4 {
                let d = digits - 1;
                format!("{x:.d$}")
            } else {
                s
            }
        }
        Some(x) if x.is_finite() => format!("{x:.3e}"),
        _ => v.as_str().map_or("-".into(), html_escape),
    }
}

/// The relative size below which an entry of a designed matrix is solver noise: shown as `0` in
/// the text and HTML reports (the JSON keeps the solver's value).
pub(crate) const NOISE: f64 = 1e-9;

/// A matrix (JSON rows) as an HTML table with 4 significant digits; an entry below [`NOISE`]
/// times the largest magnitude is solver noise and shown as `0`.
fn matrix_html(m: &serde_json::Value) -> String {
    let Some(rows) = m.as_array() else {
        return "-".into();
    };
    let cells = |r: &serde_json::Value| r.as_array().cloned().unwrap_or_default();
    let scale = rows
        .iter()
        .flat_map(cells)
        .filter_map(|v| v.as_f64())
        .fold(0.0f64, |a, x| a.max(x.abs()));
    let mut s = String::from("<table class=\"matrix\">");
    for r in rows {
        s += "<tr>";
        for v in cells(r) {
            let noise = v.as_f64().is_some_and(|x| x.abs() < NOISE * scale);
            let shown = if noise { "0".to_string() } else { sig4(&v) };
            s += &format!("<td>{shown}</td>");
        }
        s += "</tr>";
    }
    s + "</table>"
}

/// `", on its cap k_max = ..."` when the designed `||K||_2` sits on the configured cap (to a
/// relative 1e-6), else nothing.
pub(crate) fn on_cap(k_norm: Option<f64>, k_max: Option<f64>) -> Option<f64> {
    match (k_norm, k_max) {
        (Some(n), Some(c)) if (n - c).abs() <= 1e-6 * c.abs() => Some(c),
        _ => None,
    }
}

fn verdict(ok: Option<bool>) -> &'static str {
    match ok {
        Some(true) => "yes",
        Some(false) => "no",
        None => "-",
    }
}

/// The LMI design (`neurotrack design --json`'s document) as sentences and tables, with the JSON
/// itself behind a `<details>`. Every number has 4 significant digits; solve times are the
/// wall-clock times of this run (the benchmark medians are in docs/performance.md).
pub fn design_html(json: &serde_json::Value, notes: &[String]) -> String {
    let g = |path: &[&str]| -> &serde_json::Value {
        path.iter()
            .fold(json, |v, k| v.get(*k).unwrap_or(&serde_json::Value::Null))
    };
    let mut s = String::new();
    let ric = g(&["riccati"]);
    let th = g(&["theorem2"]);
    s += &format!(
        "<p>Overall status: <b>{}</b>. Inequality (15) (P of the identifier): <b>{}</b>; Theorem 2 (K of u0, model <code>{}</code>, {} vertices): <b>{}</b>.</p>\n",
        html_escape(g(&["status"]).as_str().unwrap_or("-")),
        html_escape(ric["status"].as_str().unwrap_or("-")),
        html_escape(th["model"].as_str().unwrap_or("-")),
        th["vertices"].as_u64().map_or("-".into(), |n| n.to_string()),
        html_escape(th["status"].as_str().unwrap_or("-")),
    );
    s += "<h3>Inequality (15): P</h3>\n";
    if ric["status"] == "solved" {
        s += &format!(
            "<p>With r = W1⁺ + W2⁺ = {}, q = {} and α = {}, the minimal-trace P is</p>{}<p>smallest eigenvalue {}, largest eigenvalue of the LMI residual {} (&lt; 0: strictly feasible), solved in {} ms.</p>\n",
            sig4(&ric["r"]), sig4(&ric["q"]), sig4(&ric["alpha"]),
            matrix_html(&ric["P"]),
            sig4(&ric["min_eig_P"]), sig4(&ric["max_eig_residual"]), sig4(&ric["solve_ms"]),
        );
    } else {
        s += &format!(
            "<p>{}</p>\n",
            html_escape(ric["message"].as_str().unwrap_or("not solved"))
        );
    }
    s += "<table><tr><th>P checked against (15)</th><th>feasible</th><th>largest residual eigenvalue</th><th>largest weight bound r it certifies</th></tr>\n";
    for (name, label) in [
        ("configured", "the preset's P (2800 I)"),
        ("printed_280I", "the printed P = 280 I"),
    ] {
        let c = g(&["riccati_check", name]);
        s += &format!(
            "<tr><td>{label}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
            verdict(c["feasible"].as_bool()),
            sig4(&c["max_eig_residual"]),
            sig4(&c["max_weight_bound"]),
        );
    }
    s += "</table>\n<h3>Theorem 2: K</h3>\n";
    if th["status"] == "solved" {
        s += &format!(
            "<p>The designed gain (u0 = K e) is</p>{}<p>with ‖K‖₂ = {}{}, decay rate μ = {}, largest eigenvalue of Ω {} (&lt; 0: strictly feasible), largest real part of the closed loop {}, solved in {} ms. The largest μ for which Ω &lt; 0 is feasible: {}.</p>\n",
            matrix_html(&th["K"]),
            sig4(&th["k_norm"]),
            on_cap(th["k_norm"].as_f64(), th["k_max"].as_f64()).map_or(String::new(), |c| format!(
                " (on its cap k_max = {}: the design is limited by the cap, not by the LMIs)",
                sig4(&serde_json::json!(c))
            )),
            sig4(&th["mu"]), sig4(&th["max_eig_residual"]),
            sig4(&th["closed_loop_max_re"]), sig4(&th["solve_ms"]),
            sig4(g(&["theorem2_max_mu"])),
        );
    } else {
        s += &format!(
            "<p>{}</p>\n",
            html_escape(th["message"].as_str().unwrap_or("not solved"))
        );
    }
    s += "<table><tr><th>the paper's K checked against Ω &lt; 0</th><th>admissible</th><th>largest μ</th><th>largest real part of the closed loop</th></tr>\n";
    for (name, label) in [
        ("u0_plus_K", "u0 = +K e (as printed)"),
        ("u0_minus_K", "u0 = −K e (working reading)"),
    ] {
        let c = g(&["paper_k_check", name]);
        s += &format!(
            "<tr><td>{label}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
            verdict(c["admissible"].as_bool()),
            sig4(&c["max_mu"]),
            sig4(&c["closed_loop_max_re"]),
        );
    }
    s += "</table>\n";
    if !notes.is_empty() {
        s += "<p>Notes:</p><ul>";
        for n in notes {
            s += &format!("<li>{}</li>", html_escape(n));
        }
        s += "</ul>\n";
    }
    s += "<details><summary>The design as JSON (<code>neurotrack design --preset paper --json</code>)</summary><pre>";
    s += &html_escape(&serde_json::to_string_pretty(json).unwrap_or_default());
    s += "</pre></details>\n";
    s
}

/// The style sheet of the HTML reports (`paper`, `robot-check`).
pub(crate) const REPORT_STYLE: &str = "body{font-family:sans-serif;max-width:1250px;margin:auto;padding:1em;color:#222}table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #bbb;padding:3px 7px;font-size:13px}th{background:#eee}figure{margin:1.5em 0}figcaption{font-style:italic;margin-top:.3em}svg{max-width:100%;height:auto}pre{background:#f6f6f6;padding:.6em;overflow:auto;font-size:12px}details{margin:.8em 0}summary{cursor:pointer}";

/// A page script that checks that every figure rendered (an inline `<svg>` with a non-empty
/// bounding box in every `<figure>`) and writes its verdict into `#figure-check` (read by
/// `.ci/browser.sh` from a headless browser's DOM dump).
pub(crate) const FIGURE_CHECK_SCRIPT: &str = "<p id=\"figure-check\" data-verdict=\"pending\">figure check: pending (needs JavaScript)</p>\n<script>(function(){var f=document.querySelectorAll('figure'),ok=0,bad=[];for(var i=0;i<f.length;i++){var s=f[i].querySelector('svg');var b=s&&s.getBoundingClientRect();if(s&&b.width>50&&b.height>50&&s.querySelectorAll('polyline,path,text').length>10){ok++;}else{bad.push(f[i].id);}}var p=document.getElementById('figure-check');var v=(f.length>0&&bad.length==0)?'ok':'failed';p.setAttribute('data-verdict',v);p.textContent='figure check: '+v+', '+ok+' of '+f.length+' figures rendered'+(bad.length?' (missing: '+bad.join(', ')+')':'');})();</script>\n";

#[cfg(test)]
mod tests {
    use super::*;

    // Four significant digits: fixed notation for magnitudes in [1e-3, 1e5), else scientific.
    #[test]
    fn sig4_keeps_four_significant_digits() {
        assert_eq!(sig4(&serde_json::json!(1.23456789e-3)), "0.001235");
        assert_eq!(sig4(&serde_json::json!(-99.98123)), "-99.98");
        assert_eq!(sig4(&serde_json::json!(2.5e-9)), "2.500e-9");
    }
}
