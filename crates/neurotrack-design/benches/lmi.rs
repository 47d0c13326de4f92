//! Criterion benchmarks of the two designs on the paper's data (Section IV):
//! A0 of IV.A, alpha = 1, r = 0.001, q = 0.5; B of (8), Qe = 0.1 I, Q_Phi = I, mu = 1.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::Matrix3;
use neurotrack_design::{design_riccati, design_theorem2, paper, RiccatiSpec, Theorem2Spec};

fn bench(c: &mut Criterion) {
    let ric = RiccatiSpec::new(paper::a0(), 1.0, 0.001, 0.5);
    c.bench_function("riccati_15_design", |b| {
        b.iter(|| design_riccati(black_box(&ric)).expect("feasible"))
    });
    let t2 = Theorem2Spec::new(
        paper::a0(),
        paper::b(),
        Matrix3::identity() * 0.1,
        Matrix3::identity(),
        1.0,
    );
    c.bench_function("theorem2_design", |b| {
        b.iter(|| design_theorem2(black_box(&t2)).expect("feasible"))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
