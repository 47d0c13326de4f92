//! The falsifier against random sampling: on three preset/controller pairs, with the same box,
//! requirement and budget, 10 seeds each, the smallest margin that `neurotrack falsify` finds and
//! the smallest margin of a Monte-Carlo sweep (uniform over the box, the same number of runs),
//! as a markdown table (docs/falsify.md).
//!
//! `cargo run --release --example falsify_vs_random` (about a minute on 2 cores).

use neurotrack::falsify::{random_baseline, run_search, FalsifySpec};
use std::path::Path;

/// A pair: its label, controller, requirement and box (TOML).
const PAIRS: [(&str, &str, &str, &str); 3] = [
    (
        "paper / c30",
        "c30",
        "error_after = { t = 10.0, bound = 0.05 }",
        "\"disturbance.d1.sines.0.amp\" = [0.0, 0.69]\n\"disturbance.d1.sines.0.freq\" = [0.1, 6.0]",
    ),
    (
        "paper / dnn-ism",
        "dnn-ism",
        "error_after = { t = 10.0, bound = 0.0098 }",
        "\"disturbance.d1.sines.0.amp\" = [0.0, 0.69]\n\"disturbance.d1.sines.0.freq\" = [0.1, 6.0]",
    ),
    (
        "paper / kanayama",
        "kanayama",
        "omega_max = 3.0",
        "\"disturbance.d2.sines.0.amp\" = [0.0, 0.69]\n\"disturbance.d2.sines.0.freq\" = [0.1, 6.0]\n\"initial_pose.theta\" = [0.5, 2.5]",
    ),
];
const BUDGET: usize = 48;
const SEEDS: u64 = 10;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

fn main() -> neurotrack::Result<()> {
    println!(
        "| pair | requirement | box | median smallest margin, falsifier | median, random | falsifier lower | violation found: falsifier | random |"
    );
    println!("|---|---|---|---:|---:|---:|---:|---:|");
    for (label, controller, requirement, params) in PAIRS {
        let (mut fz, mut mc) = (Vec::new(), Vec::new());
        let (mut fz_found, mut mc_found, mut lower) = (0, 0, 0);
        for seed in 0..SEEDS {
            let text = format!(
                "name = \"vs\"\nbase = \"paper\"\ncontrollers = [\"{controller}\"]\nduration = 20.0\n[requirements]\n{requirement}\n[falsify]\nbudget = {BUDGET}\nseed = {seed}\n[falsify.params]\n{params}\n"
            );
            let spec = FalsifySpec::from_toml_str(&text, Path::new("."))?;
            let f = run_search(&spec, None)?;
            let s = &f.controllers[0];
            let m_fz = s.worst.as_ref().map_or(f64::INFINITY, |w| w.objective());
            let (_, m_mc, v_mc) = random_baseline(&spec)?[0];
            let m_mc = m_mc.unwrap_or(f64::INFINITY);
            fz_found += usize::from(s.violated);
            mc_found += usize::from(v_mc);
            lower += usize::from(m_fz < m_mc);
            fz.push(m_fz);
            mc.push(m_mc);
        }
        let boxed = params
            .lines()
            .map(|l| l.replace('"', "`"))
            .collect::<Vec<_>>()
            .join("; ");
        println!(
            "| {label} | `{requirement}` | {boxed} | {:.4e} | {:.4e} | {lower}/{SEEDS} | {fz_found}/{SEEDS} | {mc_found}/{SEEDS} |",
            median(fz),
            median(mc)
        );
    }
    println!(
        "\n{BUDGET} runs of 20 s per seed and method; seeds 0-{}.",
        SEEDS - 1
    );
    Ok(())
}
