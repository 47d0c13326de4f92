//! Measures the implementation's reading choices against their alternatives, for the choices
//! table of docs/paper-notes.md (`bash docs/rederive.sh choices` and `... design` run it).
//!
//! `cargo run --release -p neurotrack --example choices -- readings` runs the paper's scenario
//! with the working and the as-printed reading of DNN + ISM, each with
//!
//! - `tau` recomputed at every RK4 stage from the held `(v, omega)` (the implementation) or held
//!   at its sampled value over the step (the alternative), and
//! - `phi1`, `phi2` of (17) built on `e_hat` (as printed) or on the measured `e`.
//!
//! The alternatives are wrappers around the library's controller, so the core stays as it is:
//! the tau-held wrapper feeds the identifier an input whose eq. (6) gives the sampled `tau` at
//! every stage; the phi-on-e wrapper evaluates the controller's matched/unmatched terms on a copy
//! of the state whose `e_hat` is `e` (and keeps the identifier's own `e_hat` and barrier).
//!
//! `... -- design` prints the largest decay rate `mu` of Theorem 2 for the gain `K = 0`.

use nalgebra::{Matrix2x3, Matrix3};
use neurotrack::controllers::Reporting;
use neurotrack::{simulate, RunOptions, RunResult, SigmoidReport};
use neurotrack::{ControllerKind, Scenario};
use neurotrack_core::controllers::{Context, Controller, Diagnostics, Fault};
use neurotrack_core::controllers::{DnnIsm, DnnIsmState};
use neurotrack_core::error::virtual_inputs;
use neurotrack_core::Input;
use std::cell::Cell;

/// The DNN + ISM controller with the reading alternatives switched on or off.
struct Alt {
    inner: DnnIsm,
    /// Hold the sampled `tau` over the step in the identifier (13).
    tau_held: bool,
    /// Build `phi1`, `phi2` of (17) on the measured `e`.
    phi_on_e: bool,
    tau_s: Cell<nalgebra::Vector2<f64>>,
    diag: Diagnostics,
}

impl Alt {
    fn new(inner: DnnIsm, tau_held: bool, phi_on_e: bool) -> Self {
        Self {
            inner,
            tau_held,
            phi_on_e,
            tau_s: Cell::new(nalgebra::Vector2::zeros()),
            diag: Diagnostics::default(),
        }
    }

    fn on_e(x: &DnnIsmState, ctx: &Context) -> DnnIsmState {
        let mut y = *x;
        y.id.e_hat = ctx.e;
        y
    }
}

impl Controller for Alt {
    type State = DnnIsmState;
    type Hold = <DnnIsm as Controller>::Hold;

    fn init(&mut self, ctx: &Context) -> Result<DnnIsmState, Fault> {
        self.inner.init(ctx)
    }

    fn sample(&mut self, ctx: &Context, x: &DnnIsmState) -> Result<(Input, Self::Hold), Fault> {
        let out = if self.phi_on_e {
            // The barrier on the identifier's own e_hat, then the control with e_hat := e.
            let value = self.inner.id.barrier_value(&x.id.e_hat, &ctx.e);
            if value.partial_cmp(&self.inner.id.delta_bar) != Some(std::cmp::Ordering::Less) {
                return Err(Fault::BarrierViolated(neurotrack_core::BarrierCrossed {
                    value,
                    bound: self.inner.id.delta_bar,
                }));
            }
            let out = self.inner.sample(ctx, &Self::on_e(x, ctx))?;
            self.diag = self.inner.diagnostics();
            self.diag.e_hat = x.id.e_hat;
            self.diag.barrier = value;
            out
        } else {
            let out = self.inner.sample(ctx, x)?;
            self.diag = self.inner.diagnostics();
            out
        };
        self.tau_s.set(virtual_inputs(&ctx.e, &ctx.r, &out.0));
        Ok(out)
    }

    fn rate(
        &self,
        ctx: &Context,
        x: &DnnIsmState,
        hold: &Self::Hold,
        input: &Input,
    ) -> Result<DnnIsmState, Fault> {
        let input = if self.tau_held {
            // The input whose eq. (6) at this stage gives the sampled tau.
            let tau = self.tau_s.get();
            let held = virtual_inputs(&ctx.e, &ctx.r, input);
            Input::new(input.v + held[1] - tau[1], input.omega + held[0] - tau[0])
        } else {
            *input
        };
        let mut r = self.inner.rate(ctx, x, hold, &input)?;
        if self.phi_on_e {
            // The integral of (21) with phi1 on e; the identifier keeps its own e_hat.
            r.xi = self.inner.rate(ctx, &Self::on_e(x, ctx), hold, &input)?.xi;
        }
        Ok(r)
    }

    fn diagnostics(&self) -> Diagnostics {
        self.diag
    }
}

impl Reporting for Alt {
    fn sigmoid_report(&self) -> Option<SigmoidReport> {
        self.inner.sigmoid_report()
    }
    fn rho(&self) -> Option<f64> {
        Some(self.inner.rho)
    }
    fn barrier_bound(&self) -> Option<f64> {
        Some(self.inner.id.delta_bar)
    }
}

fn run(preset: &str, duration: f64, tau_held: bool, phi_on_e: bool) -> RunResult {
    let mut scn = Scenario::preset(preset).expect("preset");
    scn.duration = duration;
    let checked = scn.check().expect("valid preset");
    let (ctl, _) = scn
        .dnn_ism(ControllerKind::DnnIsm, &checked)
        .expect("controller");
    let opts = RunOptions {
        keep_series: false,
        ..RunOptions::default()
    };
    simulate(
        &scn,
        ControllerKind::DnnIsm,
        Alt::new(ctl, tau_held, phi_on_e),
        opts,
    )
    .expect("run")
}

fn fmt(x: Option<f64>) -> String {
    x.map_or("-".into(), |v| format!("{v:.4e}"))
}

fn readings() {
    for (preset, duration) in [("paper", 60.0), ("paper-as-printed", 5.0)] {
        for (tau_held, phi_on_e) in [(false, false), (true, false), (false, true), (true, true)] {
            let r = run(preset, duration, tau_held, phi_on_e);
            let label = format!(
                "{preset}: tau {}, phi on {}",
                if tau_held { "held" } else { "per stage" },
                if phi_on_e { "e" } else { "e_hat" }
            );
            let stop = match r.barrier.and_then(|b| b.violated_at) {
                Some(t) => format!("barrier crossed at {t:.4} s"),
                None => format!("{} to {} s", r.status, r.simulated_s),
            };
            println!(
                "  {label:58} = rms_e {}, tv_omega_per_s {:.4}, {stop}",
                fmt(r.metrics.rms_e),
                r.metrics.tv_omega_per_s.unwrap_or(f64::NAN)
            );
        }
    }
}

fn design() {
    use neurotrack_design::theorem2::{check_gain, Theorem2Spec};
    let scn = Scenario::preset("paper").expect("preset");
    let checked = scn.check().expect("valid");
    let a0 = Matrix3::from_fn(|i, j| scn.controllers.dnn_ism.dnn.a0[i][j]);
    let cfg = &scn.design;
    for (model, vertices) in [
        ("a0", vec![a0]),
        (
            "sliding",
            neurotrack::design::sliding_vertices(&scn, &checked),
        ),
    ] {
        let mut spec = Theorem2Spec::new(
            a0,
            neurotrack_core::error::b_matrix(),
            Matrix3::identity() * cfg.qe,
            Matrix3::identity() * cfg.q_phi,
            cfg.mu,
        );
        spec.a_vertices = vertices;
        spec.k_max = cfg.k_max;
        match check_gain(&spec, &Matrix2x3::zeros()) {
            Ok(g) => println!(
                "  {:58} = {}",
                format!("K = 0, model {model} (Qe = {} I): max mu", cfg.qe),
                g.max_mu.map_or("none".into(), |m| format!("{m:.4}"))
            ),
            Err(e) => println!("  K = 0, model {model}: {e}"),
        }
    }
}

fn main() {
    match std::env::args().nth(1).as_deref() {
        Some("readings") => readings(),
        Some("design") => design(),
        _ => eprintln!("usage: choices readings|design"),
    }
}
