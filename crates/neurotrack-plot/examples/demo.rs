//! Renders a paper-like 6-panel figure with 60 000-point series and prints timings.
//!
//! `cargo run --release -p neurotrack-plot --example demo -- [out.png]`

use std::time::Instant;

use neurotrack_plot::{colors, render_png, render_svg, Figure, LegendPos, Panel, Series};

fn main() {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "/tmp/plot-demo.png".into());
    let n = 60_000;
    let dt = 1e-3;
    let t: Vec<f64> = (0..n).map(|i| i as f64 * dt).collect();
    // Chattering signal: decaying error plus a high-frequency sign switch.
    let chatter = |a: f64, f: f64| -> Vec<f64> {
        t.iter()
            .enumerate()
            .map(|(i, &t)| {
                let s = if i % 2 == 0 { 1.0 } else { -1.0 };
                a * (-t).exp() * (3.0 * t).cos() + 0.05 * s * (1.0 + (f * t).sin())
            })
            .collect()
    };
    let mut panels = Vec::new();
    for (k, name) in ["e_x", "e_y", "e_theta"].iter().enumerate() {
        let real = chatter(1.0 + k as f64, 0.7);
        let dnn: Vec<f64> = real.iter().map(|v| v * 0.98).collect();
        panels.push(
            Panel::new(format!("DNN estimation of {name}"))
                .labels("t [s]", *name)
                .series(
                    Series::new("real", t.clone(), real)
                        .color(colors::BLUE)
                        .dotted(),
                )
                .series(Series::new("DNN", t.clone(), dnn).color(colors::RED)),
        );
    }
    let barrier: Vec<f64> = t
        .iter()
        .map(|&t| 14.3 * (-3.0 * t).exp() + 1e-3 * (1.0 + (50.0 * t).sin()))
        .collect();
    panels.push(
        Panel::new("Barrier Δᵀ P Δ (first 10 s)")
            .labels("t [s]", "ΔᵀPΔ")
            .log_y()
            .x_range(0.0, 10.0)
            .hline(15.0, "Δ⁺ = 15", colors::BLACK)
            .series(Series::new("ΔᵀPΔ", t.clone(), barrier).color(colors::RED)),
    );
    let ref_x: Vec<f64> = t.iter().map(|&t| 2.0 * (0.2 * t).cos()).collect();
    let ref_y: Vec<f64> = t.iter().map(|&t| 2.0 * (0.4 * t).sin()).collect();
    let ism_x: Vec<f64> = ref_x
        .iter()
        .zip(&t)
        .map(|(x, t)| x + 0.5 * (-t).exp())
        .collect();
    let nl_y: Vec<f64> = ref_y
        .iter()
        .zip(&t)
        .map(|(y, t)| y + 0.1 * (5.0 * t).sin())
        .collect();
    panels.push(
        Panel::new("Phase plane X-Y")
            .labels("x [m]", "y [m]")
            .equal_aspect()
            .legend(LegendPos::LowerRight)
            .series(Series::new("desired", ref_x.clone(), ref_y.clone()).color(colors::RED))
            .series(Series::new("DNN + ISMC", ism_x, ref_y.clone()).color(colors::BLUE))
            .series(
                Series::new("controller (30)", ref_x, nl_y)
                    .color(colors::BLACK)
                    .dotted(),
            ),
    );
    let e1: Vec<f64> = t.iter().map(|&t| 2.0 * (-t).exp() + 0.01).collect();
    let mut e2 = chatter(2.0, 3.0);
    e2.iter_mut().for_each(|v| *v = v.abs() + 0.05);
    e2[30_000] = f64::NAN;
    panels.push(
        Panel::new("Norm of the tracking error")
            .labels("t [s]", "‖e‖")
            .log_y()
            .series(Series::new("DNN + ISM", t.clone(), e1).color(colors::RED))
            .series(Series::new("control (30)", t.clone(), e2).color(colors::BLUE)),
    );
    let fig = panels.into_iter().fold(
        Figure::new("neurotrack demo", 1600, 1200).grid(3, 2),
        Figure::panel,
    );

    for round in 0..3 {
        let t0 = Instant::now();
        let svg = render_svg(&fig).expect("svg");
        let t1 = Instant::now();
        let png = render_png(&fig).expect("png");
        let t2 = Instant::now();
        println!(
            "round {round}: svg {:.1} ms ({} KiB), png {:.1} ms ({} KiB)",
            (t1 - t0).as_secs_f64() * 1e3,
            svg.len() / 1024,
            (t2 - t1).as_secs_f64() * 1e3,
            png.len() / 1024
        );
        if round == 0 {
            std::fs::write(&out, &png).expect("write png");
            std::fs::write(std::path::Path::new(&out).with_extension("svg"), &svg).expect("svg");
        }
    }
    println!("wrote {out}");
}
