//! The C ABI from Rust, as C calls it: every error is a code with a message for the thread,
//! NULLs and oversized text are refused, names are bounded, an update does not allocate, and
//! the loop gives the same commands as the library's `ScenarioLoop`.

use neurotrack_capi::*;
use std::alloc::{GlobalAlloc, Layout, System};
use std::ffi::{c_char, CStr};
use std::ptr::null_mut;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// Counts the allocations of the thread that set `COUNTING` (tests run in threads).
struct Counting;
static ALLOCS: AtomicUsize = AtomicUsize::new(0);
static COUNTING: AtomicBool = AtomicBool::new(false);
thread_local! { static MINE: std::cell::Cell<bool> = const { std::cell::Cell::new(false) }; }

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        if COUNTING.load(Ordering::Relaxed) && MINE.with(|m| m.get()) {
            ALLOCS.fetch_add(1, Ordering::Relaxed);
        }
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
}

#[global_allocator]
static A: Counting = Counting;

fn last_error() -> String {
    let mut buf = [0 as c_char; 512];
    let n = unsafe { nt_last_error(buf.as_mut_ptr(), buf.len()) };
    let s = unsafe { CStr::from_ptr(buf.as_ptr()) }
        .to_str()
        .unwrap()
        .to_string();
    assert_eq!(s.len(), n.min(buf.len() - 1));
    s
}

fn preset(name: &str) -> *mut NtScenario {
    let c = std::ffi::CString::new(name).unwrap();
    let mut scn = null_mut();
    assert_eq!(
        unsafe { nt_scenario_preset(c.as_ptr(), &mut scn) },
        NtStatus::Ok
    );
    scn
}

fn new_loop(scn: *const NtScenario, controller: &str) -> *mut NtControlLoop {
    let c = std::ffi::CString::new(controller).unwrap();
    let mut lp = null_mut();
    let s = unsafe { nt_control_loop_new(scn, c.as_ptr(), 1e-3, &mut lp) };
    assert_eq!(s, NtStatus::Ok, "{}", last_error());
    lp
}

fn reference(scn: *const NtScenario, t: f64) -> NtReference {
    let mut r = NtReference {
        x_d: 0.0,
        y_d: 0.0,
        theta_d: 0.0,
        v_d: 0.0,
        omega_d: 0.0,
    };
    assert_eq!(
        unsafe { nt_scenario_reference(scn, t, f64::NAN, &mut r) },
        NtStatus::Ok
    );
    r
}

#[test]
fn errors_are_codes_with_a_message_and_nothing_is_written() {
    let mut scn = null_mut();
    assert_eq!(
        unsafe { nt_scenario_preset(std::ptr::null(), &mut scn) },
        NtStatus::Null
    );
    let bad = c"no-such-preset";
    assert_eq!(
        unsafe { nt_scenario_preset(bad.as_ptr(), &mut scn) },
        NtStatus::Config
    );
    assert!(last_error().contains("paper"), "{}", last_error());
    assert!(scn.is_null());
    // TOML: a parse error, a rule broken (naming the field), and text above the cap, refused
    // before it is read.
    let text = b"duration = [";
    let s = unsafe { nt_scenario_from_toml(text.as_ptr().cast(), text.len(), &mut scn) };
    assert_eq!(s, NtStatus::Parse);
    let text = b"base = \"paper\"\nduration = -1.0\n";
    let s = unsafe { nt_scenario_from_toml(text.as_ptr().cast(), text.len(), &mut scn) };
    assert_eq!(s, NtStatus::Config);
    assert!(last_error().contains("duration"), "{}", last_error());
    let s = unsafe { nt_scenario_from_toml(text.as_ptr().cast(), 1 << 40, &mut scn) };
    assert_eq!(s, NtStatus::TooLarge);
    assert!(scn.is_null());
    // A name without a NUL within the cap is refused without reading past it.
    let long = vec![b'a' as c_char; NT_MAX_NAME_BYTES + 1];
    assert_eq!(
        unsafe { nt_scenario_preset(long.as_ptr(), &mut scn) },
        NtStatus::Text
    );
    // Unknown controller; a loop update out of order leaves the loop as it was.
    let scn = preset("paper");
    let mut lp = null_mut();
    let s = unsafe { nt_control_loop_new(scn, c"lqr".as_ptr(), 1e-3, &mut lp) };
    assert_eq!(s, NtStatus::Config);
    assert!(last_error().contains("c30"));
    let lp = new_loop(scn, "c30");
    let pose = NtPose {
        x: 1.0,
        y: 0.0,
        theta: 1.5,
    };
    let mut u = NtCommand { v: 0.0, omega: 0.0 };
    assert_eq!(
        unsafe { nt_control_loop_update(lp, 0.0, pose, reference(scn, 0.0), &mut u) },
        NtStatus::Ok
    );
    let before = u;
    let s = unsafe { nt_control_loop_update(lp, 0.0, pose, reference(scn, 0.0), &mut u) };
    assert_eq!(s, NtStatus::Loop);
    assert_eq!(u, before);
    assert_eq!(
        unsafe { nt_control_loop_update(null_mut(), 0.1, pose, reference(scn, 0.1), &mut u) },
        NtStatus::Null
    );
    unsafe {
        nt_control_loop_free(lp);
        nt_scenario_free(scn);
        nt_scenario_free(null_mut());
    }
    assert!(unsafe { nt_last_error(null_mut(), 0) } > 0);
}

#[test]
fn the_controller_names_are_the_librarys() {
    let names: Vec<String> = (0..nt_controller_count())
        .map(|i| {
            unsafe { CStr::from_ptr(nt_controller_name(i)) }
                .to_str()
                .unwrap()
                .to_string()
        })
        .collect();
    let want: Vec<String> = neurotrack::ControllerKind::ALL
        .iter()
        .map(|k| k.to_string())
        .collect();
    assert_eq!(names, want);
    assert!(nt_controller_name(nt_controller_count()).is_null());
    let v = unsafe { CStr::from_ptr(nt_version()) }.to_str().unwrap();
    assert_eq!(v, env!("CARGO_PKG_VERSION"));
}

#[test]
fn an_update_does_not_allocate_and_equals_the_librarys_loop() {
    for controller in ["c30", "dnn-ism", "kanayama", "super-twisting", "rpp"] {
        let scn = preset("paper");
        let lp = new_loop(scn, controller);
        let lib = neurotrack::Scenario::preset("paper").unwrap();
        let kind: neurotrack::ControllerKind = controller.parse().unwrap();
        let (mut want, _) =
            neurotrack::scenario_loop(&lib, kind, 1e-3, neurotrack::loop_config(&lib, 1e-3))
                .unwrap();
        let refs: Vec<NtReference> = (0..2000).map(|k| reference(scn, k as f64 * 1e-3)).collect();
        let mut pose = NtPose {
            x: 1.01,
            y: 0.0,
            theta: 1.5,
        };
        let mut u = NtCommand { v: 0.0, omega: 0.0 };
        let mut cmds = Vec::with_capacity(2000);
        MINE.with(|m| m.set(true));
        ALLOCS.store(0, Ordering::Relaxed);
        COUNTING.store(true, Ordering::Relaxed);
        for (k, r) in refs.iter().enumerate() {
            let s = unsafe { nt_control_loop_update(lp, k as f64 * 1e-3, pose, *r, &mut u) };
            assert_eq!(s, NtStatus::Ok);
            cmds.push(u);
            pose.x += 1e-3 * u.v * pose.theta.cos();
            pose.y += 1e-3 * u.v * pose.theta.sin();
            pose.theta += 1e-3 * u.omega;
        }
        COUNTING.store(false, Ordering::Relaxed);
        MINE.with(|m| m.set(false));
        assert_eq!(
            ALLOCS.load(Ordering::Relaxed),
            0,
            "{controller}: allocations in 2000 updates"
        );
        // The same commands as the library's loop fed the same samples.
        let mut pose = NtPose {
            x: 1.01,
            y: 0.0,
            theta: 1.5,
        };
        for (k, (r, c)) in refs.iter().zip(&cmds).enumerate() {
            let rs = neurotrack_core::reference::RefSample {
                x_d: r.x_d,
                y_d: r.y_d,
                theta_d: r.theta_d,
                v_d: r.v_d,
                omega_d: r.omega_d,
            };
            let got = want
                .update(
                    k as f64 * 1e-3,
                    neurotrack_core::Pose::new(pose.x, pose.y, pose.theta),
                    rs,
                )
                .unwrap();
            assert_eq!(
                (got.v.to_bits(), got.omega.to_bits()),
                (c.v.to_bits(), c.omega.to_bits())
            );
            pose.x += 1e-3 * c.v * pose.theta.cos();
            pose.y += 1e-3 * c.v * pose.theta.sin();
            pose.theta += 1e-3 * c.omega;
        }
        unsafe {
            nt_control_loop_free(lp);
            nt_scenario_free(scn);
        }
    }
}
