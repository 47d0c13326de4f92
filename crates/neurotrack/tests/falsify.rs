//! The falsifier: its worst case reproduced bit for bit by a plain run, its runs equal to single
//! runs at their points, a search that beats a grid of the same box, the refusals before any run
//! (a box that breaks Assumption 1 among them) and the output set.

use neurotrack::falsify::{falsify, run_search, FalsifyOptions, FalsifySpec};
use neurotrack::{run, ControllerKind, Error, RunOptions, Scenario};
use std::path::Path;

fn text(controllers: &str, requirement: &str, budget: usize, seed: u64, params: &str) -> String {
    format!(
        "name = \"fz\"\nbase = \"paper\"\ncontrollers = [{controllers}]\nduration = 12.0\n[requirements]\n{requirement}\n[falsify]\nbudget = {budget}\nseed = {seed}\n[falsify.params]\n{params}\n"
    )
}

const BOX: &str =
    "\"disturbance.d1.sines.0.amp\" = [0.0, 0.69]\n\"disturbance.d1.sines.0.freq\" = [0.1, 6.0]";

fn spec(t: &str) -> FalsifySpec {
    FalsifySpec::from_toml_str(t, Path::new(".")).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn the_worst_case_is_reproduced_bit_for_bit_and_every_run_is_a_single_run() {
    let s = spec(&text(
        "\"c30\", \"dnn-ism\"",
        "error_after = { t = 10.0, bound = 0.02 }\nv_max = 1.3",
        16,
        3,
        BOX,
    ));
    let f = run_search(&s, None).unwrap();
    assert_eq!(f.controllers.len(), 2);
    for c in &f.controllers {
        assert_eq!(c.evaluations, 16);
        assert_eq!(c.runs.len(), 16);
        assert_eq!(c.progress.len(), 2, "two generations of 8");
        let worst = c.worst.as_ref().unwrap();
        let min = c
            .runs
            .iter()
            .map(|r| r.objective())
            .fold(f64::INFINITY, f64::min);
        assert_eq!(worst.objective(), min);
        // worst.toml's text parses back to a scenario whose plain run has the same margin, bit
        // for bit (the lanes of the search against the scalar run).
        let scn = f.worst_scenario(&s, c.controller).unwrap().unwrap();
        let back = Scenario::from_toml_str(&scn.to_toml(), "worst.toml").unwrap();
        assert_eq!(back.controller, c.controller);
        let r = run(&back, back.controller, RunOptions::default()).unwrap();
        assert_eq!(
            r.requirements.min_margin().map(f64::to_bits),
            worst.min_margin.map(f64::to_bits),
            "{}",
            c.controller
        );
        // Two more runs of the search, at their points, as single runs.
        for e in c.runs.iter().skip(5).take(2) {
            let scn = s.sweep.scenario_with(&s.values(&e.x)).unwrap();
            let r = run(&scn, c.controller, RunOptions::default()).unwrap();
            assert_eq!(r.requirements, e.requirements, "run {}", e.index);
            assert_eq!(r.status, e.status);
        }
    }
    // The same seed gives the same search; another seed another.
    let again = run_search(&s, None).unwrap();
    assert_eq!(again.controllers[0].runs, f.controllers[0].runs);
    let other = spec(&text(
        "\"c30\", \"dnn-ism\"",
        "error_after = { t = 10.0, bound = 0.02 }\nv_max = 1.3",
        16,
        4,
        BOX,
    ));
    assert_ne!(
        run_search(&other, None).unwrap().controllers[0].runs[0].x,
        f.controllers[0].runs[0].x
    );
}

#[test]
fn the_search_finds_a_smaller_margin_than_a_grid_of_the_box() {
    // 48 runs of the swarm against a 4 x 4 grid of the same box (its corners included),
    // evaluated by plain runs. The margin falls with the amplitude and has two valleys in the
    // frequency (near 0.1 and 4 rad/s).
    let s = spec(&text(
        "\"c30\"",
        "error_after = { t = 10.0, bound = 0.05 }",
        48,
        1,
        BOX,
    ));
    let f = run_search(&s, None).unwrap();
    let found = f.controllers[0].worst.as_ref().unwrap().objective();
    let mut grid = f64::INFINITY;
    for i in 0..4 {
        for j in 0..4 {
            let x = [0.69 * i as f64 / 3.0, 0.1 + 5.9 * j as f64 / 3.0];
            let scn = s.sweep.scenario_with(&s.values(&x)).unwrap();
            let r = run(&scn, ControllerKind::C30, RunOptions::default()).unwrap();
            grid = grid.min(r.requirements.min_margin().unwrap());
        }
    }
    assert!(
        found < grid,
        "the swarm's {found} against the grid's {grid}"
    );
}

fn refused(t: &str) -> (String, String) {
    match FalsifySpec::from_toml_str(t, Path::new(".")) {
        Err(Error::Config { field, rule }) => (field, rule),
        Err(e) => panic!("expected a configuration error, got {e}"),
        Ok(_) => panic!("accepted:\n{t}"),
    }
}

#[test]
fn bad_searches_are_refused_before_any_run() {
    let req = "error_after = { t = 10.0, bound = 0.02 }";
    // d1 = 0.3 + amp sin(...) reaches 1.1 at the box's upper corner: Assumption 1 (d < 1).
    let (field, rule) = refused(&text(
        "\"c30\"",
        req,
        16,
        0,
        "\"disturbance.d1.sines.0.amp\" = [0.0, 0.8]",
    ));
    assert_eq!(field, "falsify.params");
    assert!(
        rule.contains("disturbance.d1.sines.0.amp = 0.8") && rule.contains("Assumption 1"),
        "{rule}"
    );
    let (field, _) = refused(&text("\"c30\"", req, 15, 0, BOX));
    assert_eq!(field, "falsify.budget", "fewer than two generations");
    let (field, _) = refused(&text(
        "\"c30\"",
        req,
        16,
        0,
        "\"disturbance.d1.sines.0.amp\" = [0.5, 0.2]",
    ));
    assert_eq!(field, "falsify.params.\"disturbance.d1.sines.0.amp\"");
    let (field, _) = refused(&text("\"c30\"", "", 16, 0, BOX));
    assert_eq!(field, "requirements", "nothing to falsify");
    let (field, _) = refused(&text("\"c30\"", req, 16, 0, ""));
    assert_eq!(field, "falsify.params");
    let many: String = (0..11)
        .map(|k| format!("\"initial_pose.x{k}\" = [0.0, 1.0]\n"))
        .collect();
    let (field, _) = refused(&text("\"c30\"", req, 16, 0, &many));
    assert_eq!(field, "falsify.params", "more than 10 parameters");
    assert!(FalsifySpec::from_toml_str(
        &text("\"c30\"", req, 16, 0, BOX).replace("seed", "sed"),
        Path::new(".")
    )
    .is_err());
}

#[test]
fn the_outputs_are_one_complete_set() {
    let s = spec(&text(
        "\"c30\", \"kanayama\"",
        "omega_max = 3.0",
        16,
        2,
        BOX,
    ));
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("fz");
    let f = falsify(&s, &out, &FalsifyOptions::default()).unwrap();
    for name in [
        "search.csv",
        "falsify.json",
        "worst.toml",
        "worst_c30.toml",
        "worst_kanayama.toml",
        "report.html",
        "falsify_progress.svg",
        "falsify_worst_xy.png",
        "falsify_worst_error.svg",
    ] {
        assert!(out.join(name).is_file(), "{name}");
    }
    let csv = std::fs::read_to_string(out.join("search.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 2 * 16);
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("falsify.json")).unwrap()).unwrap();
    assert_eq!(json["violated"], f.violated);
    assert_eq!(json["controllers"][1]["controller"], "kanayama");
    // worst.toml is the smaller of the two controllers' worst cases.
    let worst = Scenario::from_file(&out.join("worst.toml")).unwrap();
    assert_eq!(Some(worst.controller), f.worst_controller());
    // A second search into the same folder takes it over; a stranger's file is kept.
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    assert!(falsify(&s, &out, &FalsifyOptions::default()).is_err());
    let forced = FalsifyOptions {
        force: true,
        ..Default::default()
    };
    falsify(&s, &out, &forced).unwrap();
    assert_eq!(
        std::fs::read_to_string(out.join("notes.txt")).unwrap(),
        "mine"
    );
}
