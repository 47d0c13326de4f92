//! Run `N` closed-loop steps (`Simulator::sample` + `advance`) of one controller on the paper's
//! scenario and print the final pose: a fixed workload for instruction counting.
//!
//! ```sh
//! cargo build --release -p neurotrack --example steps
//! valgrind --tool=callgrind target/release/examples/steps dnn-ism 60000
//! valgrind --tool=callgrind target/release/examples/steps dnn-ism 0   # setup only
//! ```
//! Per-step instructions = (I(60000) - I(0)) / 60000 (docs/performance.md).

use neurotrack::Scenario;
use neurotrack_core::prelude::*;

fn steps<C: Controller>(scn: &Scenario, ctl: C, n: u64) -> Pose {
    let mut sim = Simulator::new(scn.path().unwrap(), ctl, scn.sim_config().unwrap()).unwrap();
    for _ in 0..n {
        std::hint::black_box(sim.sample().unwrap());
        sim.advance().unwrap();
    }
    sim.pose()
}

fn main() {
    let mut args = std::env::args().skip(1);
    let name = args.next().unwrap_or_else(|| "dnn-ism".into());
    let n: u64 = args
        .next()
        .map_or(60_000, |s| s.parse().expect("a step count"));
    let scn = Scenario::preset("paper").unwrap();
    let checked = scn.check().unwrap();
    let c = &scn.controllers;
    let pose = match name.as_str() {
        "dnn-ism" => steps(&scn, scn.dnn_ism("dnn-ism", &checked).unwrap().0, n),
        "c30" => steps(
            &scn,
            Maghenem {
                kx: c.c30.kx,
                ky: c.c30.ky,
                ktheta: c.c30.ktheta,
                as_printed: c.c30.as_printed,
            },
            n,
        ),
        "kanayama" => steps(
            &scn,
            Kanayama {
                kx: c.kanayama.kx,
                ky: c.kanayama.ky,
                ktheta: c.kanayama.ktheta,
            },
            n,
        ),
        "super-twisting" => steps(
            &scn,
            SuperTwisting {
                k1: c.super_twisting.k1,
                k2: c.super_twisting.k2,
                k_lin: c.super_twisting.k_lin,
                k3: c.super_twisting.k3,
            },
            n,
        ),
        other => panic!("unknown controller {other}"),
    };
    println!("{name}: {n} steps, final pose {pose:?}");
}
