//! `neurotrack paper` on a short horizon: every file is written; SVGs are well-formed XML naming
//! their series; PNGs decode at the figure's size; the HTML report is self-contained; a folder
//! holding someone else's files is refused unless forced.

use neurotrack::{reproduce, PaperOptions};
use std::path::Path;

fn opts(force: bool) -> PaperOptions {
    PaperOptions {
        duration: Some(2.0),
        force,
        robot: None,
        cancel: None,
    }
}

fn svg_texts(path: &Path) -> String {
    let text = std::fs::read_to_string(path).unwrap();
    let mut reader = quick_xml::Reader::from_str(&text);
    let mut out = String::new();
    loop {
        match reader.read_event() {
            Ok(quick_xml::events::Event::Eof) => break,
            Ok(quick_xml::events::Event::Text(t)) => {
                out += &t[..];
                out.push('\n');
            }
            Ok(_) => {}
            Err(e) => panic!("{}: not well-formed XML: {e}", path.display()),
        }
    }
    out
}

// All files of the issue exist, figures parse and decode, the report references nothing outside.
#[test]
fn paper_writes_every_file_whole() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("paper-out");
    let outcome = reproduce(&out, &opts(false), Some("<p>design</p>".into())).unwrap();
    assert!(outcome
        .runs
        .iter()
        .any(|r| r.label == "dnn-ism" && r.run.status.is_ok()));
    let expect: &[(&str, &[&str], (u32, u32))] = &[
        (
            "fig2_identification",
            &["e₁ (real)", "ê₁ (DNN)", "ê₃ (DNN)", "e₁, ê₁ [rad]"],
            (1200, 900),
        ),
        (
            "fig3_barrier",
            &["|Δ|", "ΔᵀPΔ", "Δ⁺ = 15", "|Δ| [m, rad]"],
            (1200, 800),
        ),
        (
            "fig4_states",
            &[
                "x_d (reference)",
                "x, DNN + ISMC",
                "θ, controller (30)",
                "θ − θ_d [rad]",
            ],
            (1400, 1000),
        ),
        (
            "fig5_xy",
            &["desired", "DNN + ISMC", "controller (30)"],
            (1200, 1080),
        ),
        (
            "fig6_error_norm",
            &["DNN + ISMC", "controller (30)", "|e| [m, rad]"],
            (1200, 900),
        ),
        (
            "fig7_inputs",
            &["Fig. 7", "DNN + ISMC", "controller (30)", "ω [rad/s]"],
            (1200, 900),
        ),
        (
            "fig2c_identifier_side_by_side",
            &["paper: e1", "paper-identifier: e3"],
            (1600, 1050),
        ),
        (
            "fig2b_identification_as_printed",
            &["barrier crossed at t = "],
            (1200, 900),
        ),
    ];
    for (stem, names, (w, h)) in expect {
        let texts = svg_texts(&out.join(format!("{stem}.svg")));
        for n in *names {
            assert!(texts.contains(n), "{stem}.svg lacks the series `{n}`");
        }
        let img = image::open(out.join(format!("{stem}.png"))).unwrap();
        assert_eq!((img.width(), img.height()), (*w, *h), "{stem}.png");
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("metrics.json")).unwrap()).unwrap();
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.contains("<svg"), "figures are inline");
    // XML namespace names are identifiers, not references; anything else with http is.
    let stripped = html
        .replace("http://www.w3.org/2000/svg", "")
        .replace("http://www.w3.org/1999/xlink", "");
    assert!(
        !stripped.contains("http:") && !stripped.contains("https:"),
        "no external reference"
    );
    for piece in html.split("src=").skip(1) {
        let target = piece.trim_start_matches(['"', '\'']);
        assert!(
            target.starts_with("data:"),
            "src= points outside the file: {}",
            &target[..20.min(target.len())]
        );
    }
    for piece in html.split("<script").skip(1) {
        assert!(piece.starts_with('>'), "only inline scripts");
    }
    assert!(
        html.contains("id=\"figure-check\""),
        "the page checks its figures"
    );
    assert!(html.contains("<nav>"), "a table of contents");
    for stem in [
        "fig2_identification",
        "fig3_barrier",
        "fig4_states",
        "fig5_xy",
        "fig6_error_norm",
        "fig7_inputs",
    ] {
        assert!(
            html.contains(&format!("href=\"#{stem}\"")),
            "contents link {stem}"
        );
    }
    // The figures come in the paper's order.
    let pos = |stem: &str| html.find(&format!("<figure id=\"{stem}\"")).unwrap();
    assert!(pos("fig2_identification") < pos("fig3_barrier"));
    assert!(pos("fig3_barrier") < pos("fig4_states"));
    assert!(pos("fig4_states") < pos("fig5_xy"));
    assert!(pos("fig5_xy") < pos("fig6_error_norm"));
    // The scenario TOML is behind a <details>.
    let toml_at = html.find("as TOML").unwrap();
    assert!(html[..toml_at].rfind("<details>").is_some());
    assert!(json["ensemble"][0]["rms_e"]["median"].is_number());
    assert_eq!(json["ensemble"][0]["status"].as_array().unwrap().len(), 10);
    assert!(json["runs"]["ism-bl"]["rms_e"].is_number());
    for label in ["dnn-ism", "c30", "dnn-ism-as-printed", "ism"] {
        let run = &json["runs"][label];
        for key in [
            "preset",
            "controller",
            "duration_s",
            "dt",
            "window",
            "status",
            "rms_e",
            "tv_omega_per_s",
        ] {
            assert!(run.get(key).is_some(), "runs.{label}.{key}");
        }
    }
    let md = std::fs::read_to_string(out.join("metrics.md")).unwrap();
    assert!(md.contains("| dnn-ism-as-printed |"));
    let leftovers: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty());
}

// A folder with files not written by neurotrack is refused without --force (which keeps them);
// ours is reusable.
#[test]
fn paper_refuses_foreign_folder() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("thesis.tex"), "precious").unwrap();
    let Err(e) = reproduce(dir.path(), &opts(false), None) else {
        panic!("a foreign folder was accepted");
    };
    assert!(e.to_string().contains("--force"), "{e}");
    assert_eq!(
        std::fs::read_to_string(dir.path().join("thesis.tex")).unwrap(),
        "precious"
    );
    reproduce(dir.path(), &opts(true), None).unwrap();
    // --force keeps the foreign file, so the folder still holds it: refused again without it.
    assert_eq!(
        std::fs::read_to_string(dir.path().join("thesis.tex")).unwrap(),
        "precious"
    );
    assert!(reproduce(dir.path(), &opts(false), None).is_err());
    // Only neurotrack's own files left: a second run needs no --force.
    std::fs::remove_file(dir.path().join("thesis.tex")).unwrap();
    reproduce(dir.path(), &opts(false), None).unwrap();
}

// The LMI design section is tables and sentences with 4 significant digits, the JSON in a
// <details>.
#[test]
fn design_section_is_tables_with_json_behind_details() {
    let scn = neurotrack::Scenario::preset("paper").unwrap();
    let d = neurotrack::design::design(&scn).unwrap();
    let html = neurotrack::design_html(&d.json, &d.notes);
    let details = html.find("<details>").expect("JSON behind <details>");
    let visible = &html[..details];
    assert!(visible.contains("<table"), "tables");
    assert!(visible.contains("solved in"), "solve times");
    assert!(visible.contains("u0 = −K e (working reading)"));
    // No 17-digit numbers outside the <details>.
    let long = visible
        .split(|c: char| !(c.is_ascii_digit() || c == '.'))
        .map(|w| w.trim_start_matches(['0', '.']))
        .filter(|w| w.chars().filter(char::is_ascii_digit).count() > 4)
        .collect::<Vec<_>>();
    assert!(
        long.is_empty(),
        "numbers with more than 4 significant digits: {long:?}"
    );
}
