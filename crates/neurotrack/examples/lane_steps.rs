//! Run `N` closed-loop steps of one batch of lanes of one controller on the paper's scenario
//! (initial poses 0.5 mm apart, so that all eight start inside the barrier), on the kernel that sweeps use by default (the widest this CPU
//! runs) or on the one named: the lanes' counterpart of the `steps` example, for instruction
//! counting. It prints `lanes=N` (the runs of the batch) on stdout.
//!
//! ```sh
//! cargo build --profile profiling -p neurotrack --example lane_steps
//! valgrind --tool=callgrind target/profiling/examples/lane_steps dnn-ism 15000
//! valgrind --tool=callgrind target/profiling/examples/lane_steps dnn-ism 0   # setup only
//! valgrind --tool=callgrind target/profiling/examples/lane_steps c30 15000 x86-64-v3
//! ```
//! Instructions per run-step = (I(15000) - I(0)) / (lanes x 15000) (docs/performance.md).
//! The kernels: `x86-64` (baseline, 4 lanes), `x86-64-v3` (AVX2, 4), `x86-64-v4` (AVX-512, 8).

use neurotrack::sweep::LaneKernel;
use neurotrack::{ControllerKind, Scenario};
use neurotrack_core::lanes::kernel::{run_batch, BatchControllers, BatchEnd};
use neurotrack_core::lanes::LaneRunner;
use neurotrack_core::prelude::*;

/// The paper's configuration with `n` initial poses 2 mm apart.
fn configs(scn: &Scenario, n: usize) -> Vec<SimConfig> {
    let c = scn.sim_config().unwrap();
    (0..n)
        .map(|i| SimConfig {
            pose0: Pose::new(c.pose0.x + 0.0005 * i as f64, c.pose0.y, c.pose0.theta),
            ..c
        })
        .collect()
}

fn main() {
    let mut args = std::env::args().skip(1);
    let kind: ControllerKind = match args.next() {
        Some(name) => name.parse().unwrap_or_else(|e| panic!("{e}")),
        None => ControllerKind::DnnIsm,
    };
    let n: u64 = args
        .next()
        .map_or(15_000, |s| s.parse().expect("a step count"));
    let kernel = match args.next() {
        Some(name) => LaneKernel::from_name(&name, "kernel").unwrap_or_else(|e| panic!("{e}")),
        None => LaneKernel::detect(),
    };
    let w = kernel.lanes();
    let scn = Scenario::preset("paper").unwrap();
    let checked = scn.check().unwrap();
    let c = &scn.controllers;
    let dnn_family = matches!(
        kind,
        ControllerKind::DnnIsm | ControllerKind::DnnIsmBl | ControllerKind::Ism
    );
    let dnn = dnn_family.then(|| vec![scn.dnn_ism(kind, &checked).unwrap().0; w]);
    let (c30, kan, st) = (
        vec![c.c30; w],
        vec![c.kanayama; w],
        vec![c.super_twisting; w],
    );
    let (fosm, lin) = (
        vec![neurotrack::controllers::fosm(&scn).unwrap(); w],
        vec![neurotrack::controllers::approx_lin(&scn, &checked).unwrap(); w],
    );
    let ctls = match kind {
        ControllerKind::C30 => BatchControllers::C30(&c30),
        ControllerKind::Kanayama => BatchControllers::Kanayama(&kan),
        ControllerKind::SuperTwisting => BatchControllers::SuperTwisting(&st),
        ControllerKind::Fosm => BatchControllers::Fosm(&fosm),
        ControllerKind::ApproxLin => BatchControllers::ApproxLin(&lin),
        ControllerKind::DnnIsm | ControllerKind::DnnIsmBl | ControllerKind::Ism => {
            BatchControllers::DnnIsm(dnn.as_deref().expect("a DNN controller"))
        }
        ControllerKind::Rpp | ControllerKind::Mpc => {
            eprintln!("{kind} has no lane form: sweeps run it one run at a time (examples/steps)");
            std::process::exit(2);
        }
    };
    let cfgs = configs(&scn, w);
    let path = scn.path().unwrap();
    let runner = LaneRunner {
        n_steps: n,
        window_start: 0.0,
        bbox_diagonal: f64::NAN,
        requirements: Default::default(),
    };
    let done = match run_batch(kernel.isa(), ctls, &cfgs, &path, runner, |_| true) {
        BatchEnd::Done(o) => o[..w].iter().filter(|o| o.fault.is_none()).count(),
        other => panic!("{other:?}"),
    };
    println!("lanes={w}");
    eprintln!(
        "{kind}: {n} steps of {w} lanes on {}, {done} ran to the end",
        kernel.name()
    );
}
