//! `n` paper runs through [`neurotrack::run`] with the series kept in memory, as
//! criterion's `run/<controller>/series` does, for instruction counts (callgrind) against the
//! Python package's `neurotrack.run` (docs/performance.md, "The Python package").
//!
//! `cargo run --release -p neurotrack --example run_series -- <controller> <n>`: the per-run
//! count is the difference of two counts (`n` = 2 and 1, say) so that start-up and the first
//! run's reference scan (memoised afterwards, as in criterion) cancel out.

use std::hint::black_box;

use neurotrack::{run, RunOptions};
use neurotrack::{ControllerKind, RunStatus, Scenario};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let usage = "usage: run_series <controller> <n>";
    let kind: ControllerKind = args.next().ok_or(usage)?.parse()?;
    let n: usize = args.next().ok_or(usage)?.parse()?;
    let scn = Scenario::preset("paper")?;
    for _ in 0..n {
        let r = run(black_box(&scn), kind, RunOptions::default())?;
        if r.status != RunStatus::Ok {
            return Err(format!("the run stopped: {:?}", r.status).into());
        }
        black_box(r.series.len());
    }
    Ok(())
}
