//! Your controller beside the paper's: a user law (a saturated proportional tracker written
//! here, 20 lines) compared with c30 and dnn-ism on the paper preset, with the same metrics,
//! figures and report as the built-in controllers.
//!
//! ```sh
//! cargo run --release -p neurotrack --example user_controller -- out/user-controller
//! ```

use neurotrack::{compare_all, CompareEntry, ControllerKind, Scenario, UserController};
use neurotrack_core::reference::RefSample;
use neurotrack_core::{Input, Pose};

/// `v = v_d cos(e1) + k_x e2`, `omega = omega_d + k_y v_d e3 + k_theta sin(e1)` in the paper's
/// error coordinates (4), `omega` saturated at `omega_max`; it counts its saturated samples.
struct SaturatedTracker {
    k: (f64, f64, f64),
    omega_max: f64,
    saturated: u64,
    samples: u64,
}

impl UserController for SaturatedTracker {
    fn reset(&mut self, _: &Scenario) -> Result<(), neurotrack::BoxError> {
        (self.saturated, self.samples) = (0, 0);
        Ok(())
    }

    fn update(&mut self, _t: f64, pose: Pose, r: &RefSample) -> Input {
        let e = neurotrack_core::error::tracking_error(&pose, r);
        let (kx, ky, kt) = self.k;
        let v = r.v_d * e[0].cos() + kx * e[1];
        let omega = r.omega_d + ky * r.v_d * e[2] + kt * e[0].sin();
        self.samples += 1;
        if omega.abs() > self.omega_max {
            self.saturated += 1;
        }
        Input {
            v,
            omega: omega.clamp(-self.omega_max, self.omega_max),
        }
    }

    fn report(&self) -> Option<serde_json::Value> {
        Some(serde_json::json!({ "saturated_samples": self.saturated, "samples": self.samples }))
    }
}

fn main() -> Result<(), neurotrack::Error> {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "out/user-controller".into());
    let scn = Scenario::preset("paper")?;
    let mine = SaturatedTracker {
        k: (3.0, 8.0, 3.0),
        omega_max: 2.0,
        saturated: 0,
        samples: 0,
    };
    let runs = compare_all(
        &scn,
        vec![
            CompareEntry::Builtin(ControllerKind::C30),
            CompareEntry::Builtin(ControllerKind::DnnIsm),
            CompareEntry::User("saturated-tracker".into(), Box::new(mine)),
        ],
        std::path::Path::new(&out),
        false,
        None,
    )?;
    for r in &runs {
        println!(
            "{:<18} {:<12} rms_e {:.3e}  tv_omega_per_s {:.3e}",
            r.controller.to_string(),
            r.status.to_string(),
            r.metrics.rms_e.unwrap_or(f64::NAN),
            r.metrics.tv_omega_per_s.unwrap_or(f64::NAN)
        );
    }
    println!("wrote {out}/metrics.json, metrics.md and compare_*.svg/png");
    Ok(())
}
