//! The golden traces through the C ABI: each case's poses (from the run, whose digest is checked
//! first) fed to `nt_scenario_reference` and `nt_control_loop_update` give the committed loop
//! digest, bit for bit.

use neurotrack::golden::{digest_rows, golden_scenario, series_row, GoldenFile};
use neurotrack_capi::*;
use std::ptr::null_mut;

#[test]
fn the_c_abi_reproduces_the_golden_loops() {
    let p = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../neurotrack/tests/golden/traces.json"
    );
    let want: GoldenFile = serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap();
    for t in &want.traces {
        let what = format!("{} / {}", t.scenario, t.controller);
        let scn = golden_scenario(&t.scenario).unwrap();
        let r = neurotrack::run(&scn, t.controller, Default::default()).unwrap();
        let rows: Vec<[f64; 7]> = r.series.iter().map(series_row).collect();
        assert_eq!(digest_rows(&rows).0, t.series_digest, "{what}: the run");
        let name = std::ffi::CString::new(t.scenario.as_str()).unwrap();
        let mut cs = null_mut();
        assert_eq!(
            unsafe { nt_scenario_preset(name.as_ptr(), &mut cs) },
            NtStatus::Ok
        );
        let ctl = std::ffi::CString::new(t.controller.as_str()).unwrap();
        let mut lp = null_mut();
        assert_eq!(
            unsafe { nt_control_loop_new(cs, ctl.as_ptr(), t.dt, &mut lp) },
            NtStatus::Ok,
            "{what}"
        );
        let mut cmds = Vec::with_capacity(rows.len());
        for row in &r.series {
            let mut rf = NtReference {
                x_d: 0.0,
                y_d: 0.0,
                theta_d: 0.0,
                v_d: 0.0,
                omega_d: 0.0,
            };
            assert_eq!(
                unsafe { nt_scenario_reference(cs, row.t, row.theta_d, &mut rf) },
                NtStatus::Ok
            );
            let pose = NtPose {
                x: row.x,
                y: row.y,
                theta: row.theta,
            };
            let mut u = NtCommand { v: 0.0, omega: 0.0 };
            assert_eq!(
                unsafe { nt_control_loop_update(lp, row.t, pose, rf, &mut u) },
                NtStatus::Ok,
                "{what} at t = {}",
                row.t
            );
            cmds.push([u.v, u.omega]);
        }
        unsafe {
            nt_control_loop_free(lp);
            nt_scenario_free(cs);
        }
        let (digest, samples) = digest_rows(&cmds);
        assert_eq!(samples, t.loop_samples, "{what}: the loop's samples");
        assert_eq!(digest, t.loop_digest, "{what}: the loop");
    }
}
