//! The per-step path (plant model, reference, error, controller sample and update) performs no
//! heap allocation: a counting global allocator sees zero allocations while 10 000 steps of each
//! controller run, through `Simulator::sample` + `Simulator::advance` and through
//! `ControlLoop::update`. Setup may allocate; only the loops are counted.
//!
//! The count is per thread (the test harness runs tests on several threads and allocates for its
//! own bookkeeping), so each loop counts exactly its own allocations.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use nalgebra::{Matrix2, Matrix3, Vector2, Vector3, Vector4};
use neurotrack_core::controllers::Controller;
use neurotrack_core::prelude::*;
use neurotrack_core::reference::sample;
use neurotrack_core::rk4_step;
use neurotrack_core::unicycle_rate;
use neurotrack_core::DnnParams;
use neurotrack_core::MeasurementNoise;

struct Counting;

thread_local! {
    static ALLOCS: Cell<u64> = const { Cell::new(0) };
}

fn bump() {
    let _ = ALLOCS.try_with(|c| c.set(c.get() + 1));
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        bump();
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        bump();
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        bump();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations made on this thread while `f` runs.
fn allocations(f: impl FnOnce()) -> u64 {
    let before = ALLOCS.with(|c| c.get());
    f();
    ALLOCS.with(|c| c.get()) - before
}

const STEPS: usize = 10_000;

fn config(noise: bool) -> SimConfig {
    SimConfig {
        dt: 1e-3,
        pose0: Pose::new(1.01, 0.0, 1.5),
        d1: Disturbance::paper_d1(),
        d2: Disturbance::paper_d2(),
        saturation: Some((2.0, 10.0)),
        noise: noise.then_some(MeasurementNoise {
            std: Vector3::new(1e-4, 1e-4, 1e-4),
            seed: 7,
        }),
        robot: None,
    }
}

/// The paper's DNN + ISM in the working reading (Sec. IV), initial weights fixed in [0, 1].
fn paper_dnn_ism() -> DnnIsm {
    let id = DnnParams::paper();
    let w1 = Matrix3::new(0.12, 0.85, 0.43, 0.67, 0.05, 0.91, 0.38, 0.59, 0.24);
    let w2 = Matrix2::new(0.77, 0.31, 0.46, 0.92);
    DnnIsm::builder(id, 2.245271214040702)
        .options(Reading::Working.options())
        .initial_weights(w1, w2)
        .build()
}

fn simulator_steps<C: Controller>(ctl: C, noise: bool) -> u64 {
    let mut sim = Simulator::new(Lissajous::paper(), ctl, config(noise)).unwrap();
    let n = allocations(|| {
        for _ in 0..STEPS {
            std::hint::black_box(sim.sample().unwrap());
            sim.advance().unwrap();
        }
    });
    assert!((sim.time() - STEPS as f64 * 1e-3).abs() < 1e-9);
    n
}

/// The control loop closed around the plant (eq. (1), RK4, the paper's disturbances), both
/// inside the counted loop, with the reference evaluated and `theta_d` integrated there too.
fn loop_updates<C: Controller>(ctl: C) -> u64 {
    let path = Lissajous::paper();
    let c = config(false);
    let dt = c.dt;
    let mut lp = ControlLoop::new(ctl, LoopConfig::new(dt)).unwrap();
    let mut plant = Vector4::new(1.01, 0.0, 1.5, path.theta_d0());
    let n = allocations(|| {
        for k in 0..STEPS {
            let t = k as f64 * dt;
            let r = sample(&path, t, plant[3]);
            let pose = Pose::new(plant[0], plant[1], plant[2]);
            let u = lp.update(t, pose, r).unwrap();
            plant = rk4_step(t, dt, &plant, |t, pl: &Vector4<f64>| {
                let d = Vector2::new(c.d1.value(t), c.d2.value(t));
                let rate = unicycle_rate(&Pose::new(pl[0], pl[1], pl[2]), &u, &d);
                Ok::<_, ()>(Vector4::new(
                    rate[0],
                    rate[1],
                    rate[2],
                    sample(&path, t, 0.0).omega_d,
                ))
            })
            .unwrap();
        }
    });
    assert_eq!(lp.last_time(), Some((STEPS - 1) as f64 * dt));
    n
}

#[test]
fn the_counter_counts() {
    assert!(allocations(|| drop(std::hint::black_box(vec![1u8; 16]))) >= 1);
}

#[test]
fn simulator_steps_do_not_allocate() {
    for noise in [false, true] {
        assert_eq!(simulator_steps(Maghenem::paper(), noise), 0, "c30");
        assert_eq!(simulator_steps(paper_dnn_ism(), noise), 0, "dnn-ism");
        assert_eq!(simulator_steps(Kanayama::default(), noise), 0, "kanayama");
        assert_eq!(
            simulator_steps(SuperTwisting::default(), noise),
            0,
            "super-twisting"
        );
        assert_eq!(simulator_steps(Fosm::default(), noise), 0, "fosm");
        assert_eq!(
            simulator_steps(ApproxLin::default(), noise),
            0,
            "approx-lin"
        );
    }
}

#[test]
fn control_loop_updates_do_not_allocate() {
    assert_eq!(loop_updates(Maghenem::paper()), 0, "c30");
    assert_eq!(loop_updates(paper_dnn_ism()), 0, "dnn-ism");
    assert_eq!(loop_updates(Kanayama::default()), 0, "kanayama");
    assert_eq!(loop_updates(SuperTwisting::default()), 0, "super-twisting");
    assert_eq!(loop_updates(Fosm::default()), 0, "fosm");
    assert_eq!(loop_updates(ApproxLin::default()), 0, "approx-lin");
}
