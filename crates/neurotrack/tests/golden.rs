//! The golden traces (`neurotrack::golden`, tests/golden/traces.json) through the Rust API: the
//! library computes the committed file bit for bit, and for the stateless laws the loop's
//! command is the run's input at every step (the same law on the same pose and reference).

use neurotrack::golden::{
    golden_file, golden_scenario, loop_commands, GoldenFile, GOLDEN_CASES, GOLDEN_STEPS,
};
use neurotrack::{run, ControllerKind, RunOptions};

fn committed() -> GoldenFile {
    let p = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/golden/traces.json");
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

#[test]
fn the_rust_api_reproduces_the_golden_traces() {
    let want = committed();
    assert_eq!(want.traces.len(), GOLDEN_CASES.len());
    let got = golden_file().unwrap();
    for (g, w) in got.traces.iter().zip(&want.traces) {
        let what = format!("{} / {}", w.scenario, w.controller);
        assert_eq!(g.series_digest, w.series_digest, "{what}: the run");
        assert_eq!(g.loop_digest, w.loop_digest, "{what}: the loop");
        assert_eq!(g, w, "{what}: the samples");
    }
    assert_eq!(got, want);
}

#[test]
fn a_stateless_laws_loop_command_is_the_runs_input_at_every_step() {
    for kind in [ControllerKind::C30, ControllerKind::Kanayama] {
        let scn = golden_scenario("paper").unwrap();
        let r = run(&scn, kind, RunOptions::default()).unwrap();
        assert_eq!(r.series.len(), GOLDEN_STEPS + 1);
        let u = loop_commands(&scn, kind, &r).unwrap();
        for (row, u) in r.series.iter().zip(&u) {
            assert_eq!(
                [row.v.to_bits(), row.omega.to_bits()],
                [u[0].to_bits(), u[1].to_bits()],
                "{kind} at t = {}",
                row.t
            );
        }
    }
}
