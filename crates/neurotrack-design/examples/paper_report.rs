//! Prints, as JSON, the designs and checks on the paper's data (Section IV):
//! `cargo run -p neurotrack-design --example paper_report`.

use nalgebra::Matrix3;
use neurotrack_design::{
    check_gain, check_riccati, design_riccati, design_theorem2, max_mu, paper, DesignError,
    RiccatiSpec, Theorem2Spec,
};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let ric = RiccatiSpec::new(paper::a0(), 1.0, 0.001, 0.5);
    let t2 = Theorem2Spec::new(
        paper::a0(),
        paper::b(),
        Matrix3::identity() * 0.1,
        Matrix3::identity(),
        1.0,
    );
    let report = serde_json::json!({
        "riccati_spec": ric,
        "riccati_design": design_riccati(&ric)?,
        "check_P_280I": check_riccati(&ric, &paper::p())?,
        "check_P_2800I": check_riccati(&ric, &(paper::p() * 10.0))?,
        "theorem2_spec": t2,
        "theorem2_design": design_theorem2(&t2)?,
        "theorem2_max_mu": max_mu(&t2, 100.0, 1e-3)?,
        "check_paper_K": check_gain(&t2, &paper::k())?,
        "check_minus_paper_K": check_gain(&t2, &(-paper::k()))?,
    });
    println!("{}", serde_json::to_string_pretty(&report)?);
    let infeasible: DesignError = design_riccati(&RiccatiSpec::new(paper::a0(), 30.0, 1.0, 0.5))
        .expect_err("alpha = 30, r = 1 is infeasible");
    eprintln!("example error: {infeasible}");
    Ok(())
}
