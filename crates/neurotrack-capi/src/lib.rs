//! The C ABI of neurotrack: a scenario (TOML text or a preset), its reference, and the control
//! loop of any built-in controller of it ([`neurotrack::ScenarioLoop`], Python's
//! `ControlLoop`), for C and C++ robot code. The header `include/neurotrack.h` is generated from
//! this file by cbindgen (`scripts/capi.sh`, checked for staleness in CI).
//!
//! Rules every entry point keeps:
//! - handles are opaque and owned by the caller (`*_free`); there is no global registry;
//! - every entry point catches panics: none crosses into C (the call returns
//!   `NT_STATUS_PANIC`, and a loop that panicked refuses further updates);
//! - errors are [`NtStatus`] codes, with a message for the calling thread in
//!   [`nt_last_error`];
//! - every count and size is bounded: TOML text at most `neurotrack::limits::MAX_CONFIG_BYTES`,
//!   names at most [`NT_MAX_NAME_BYTES`];
//! - [`nt_control_loop_update`] does not allocate (tested with a counting allocator), but for
//!   `mpc`, whose QP solver allocates.
//!
//! Threads: a handle may move between threads but must not be used by two at once (no internal
//! lock); different handles are independent; the last error is per thread.

use neurotrack::{ControllerKind, Error, Scenario, ScenarioLoop};
use neurotrack_core::reference::RefSample;
use neurotrack_core::{Input, LoopError, Pose};
use std::cell::RefCell;
use std::ffi::c_char;
use std::panic::{catch_unwind, AssertUnwindSafe};

/// The longest name (preset, controller) read from C, bytes, its NUL excluded.
pub const NT_MAX_NAME_BYTES: usize = 256;

/// What a call returned.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NtStatus {
    /// Done.
    Ok = 0,
    /// A pointer argument was NULL.
    Null = 1,
    /// A text argument was not UTF-8, or a name had no NUL within `NT_MAX_NAME_BYTES`.
    Text = 2,
    /// A text argument is larger than its cap.
    TooLarge = 3,
    /// The TOML did not parse.
    Parse = 4,
    /// A field broke a rule (the message names the field and the rule), or a name is unknown.
    Config = 5,
    /// The control loop refused an update (time not increasing, step too large, non-finite
    /// input, the controller's fault); the loop's state is unchanged.
    Loop = 6,
    /// A bug: the call panicked (caught). A loop that panicked refuses further updates.
    Panic = 7,
    /// Any other error of the library.
    Other = 8,
}

thread_local! {
    static LAST_ERROR: RefCell<String> = const { RefCell::new(String::new()) };
}

fn set_error(msg: impl Into<String>) {
    let msg = msg.into();
    LAST_ERROR.with(|e| *e.borrow_mut() = msg);
}

fn status_of(e: &Error) -> NtStatus {
    set_error(e.to_string());
    match e {
        Error::Parse { .. } => NtStatus::Parse,
        Error::Config { .. } => NtStatus::Config,
        _ => NtStatus::Other,
    }
}

/// Run `f`, turning a panic into [`NtStatus::Panic`] with its message.
fn guarded(f: impl FnOnce() -> NtStatus) -> NtStatus {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(s) => s,
        Err(panic) => {
            let what = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "a panic".into());
            set_error(format!("neurotrack panicked (a bug): {what}"));
            NtStatus::Panic
        }
    }
}

/// A NUL-terminated name of at most [`NT_MAX_NAME_BYTES`], as UTF-8.
///
/// # Safety
/// `p` is NULL or points to readable memory up to its NUL or `NT_MAX_NAME_BYTES + 1` bytes.
unsafe fn name<'a>(p: *const c_char, what: &str) -> Result<&'a str, NtStatus> {
    if p.is_null() {
        set_error(format!("{what}: NULL"));
        return Err(NtStatus::Null);
    }
    // Look for the NUL within the cap only (never read past it).
    let bytes = p.cast::<u8>();
    let len = (0..=NT_MAX_NAME_BYTES).find(|&i| unsafe { *bytes.add(i) } == 0);
    let Some(len) = len else {
        set_error(format!("{what}: no NUL within {NT_MAX_NAME_BYTES} bytes"));
        return Err(NtStatus::Text);
    };
    let s = unsafe { std::slice::from_raw_parts(bytes, len) };
    std::str::from_utf8(s).map_err(|_| {
        set_error(format!("{what}: not UTF-8"));
        NtStatus::Text
    })
}

/// A pose: `x`, `y` in m, `theta` in rad.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NtPose {
    /// m.
    pub x: f64,
    /// m.
    pub y: f64,
    /// rad.
    pub theta: f64,
}

/// A reference sample (the reference system (3)): position, heading, speeds.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NtReference {
    /// m.
    pub x_d: f64,
    /// m.
    pub y_d: f64,
    /// rad.
    pub theta_d: f64,
    /// m/s.
    pub v_d: f64,
    /// rad/s.
    pub omega_d: f64,
}

/// A command: the linear and angular velocity (`v`, `omega`), what diff_drive_controller's
/// `cmd_vel` carries.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NtCommand {
    /// m/s.
    pub v: f64,
    /// rad/s.
    pub omega: f64,
}

/// A validated scenario (opaque).
pub struct NtScenario {
    inner: Scenario,
}

/// The control loop of one controller of a scenario (opaque).
pub struct NtControlLoop {
    inner: ScenarioLoop,
    poisoned: bool,
}

/// The library's version, a static NUL-terminated string (never freed). Thread-safe.
#[no_mangle]
pub extern "C" fn nt_version() -> *const c_char {
    concat!(env!("CARGO_PKG_VERSION"), "\0").as_ptr().cast()
}

/// Copy the calling thread's last error message into `buf` (at most `len` bytes, NUL
/// included, truncated when longer) and return its full length without the NUL (as
/// `snprintf`); `buf` may be NULL when `len` is 0. Thread-safe (per thread).
///
/// # Safety
/// `buf` points to `len` writable bytes.
#[no_mangle]
pub unsafe extern "C" fn nt_last_error(buf: *mut c_char, len: usize) -> usize {
    let r = catch_unwind(|| {
        LAST_ERROR.with(|e| {
            let e = e.borrow();
            if !buf.is_null() && len > 0 {
                let n = e.len().min(len - 1);
                unsafe {
                    std::ptr::copy_nonoverlapping(e.as_ptr(), buf.cast::<u8>(), n);
                    *buf.add(n) = 0;
                }
            }
            e.len()
        })
    });
    r.unwrap_or(0)
}

fn finish_scenario(scn: Result<Scenario, Error>, out: *mut *mut NtScenario) -> NtStatus {
    let scn = match scn.and_then(|s| {
        neurotrack::check_steps(&s)?;
        s.check()?;
        Ok(s)
    }) {
        Ok(s) => s,
        Err(e) => return status_of(&e),
    };
    unsafe { *out = Box::into_raw(Box::new(NtScenario { inner: scn })) };
    NtStatus::Ok
}

/// A scenario from TOML text of `len` bytes (not NUL-terminated; at most the CLI's cap on a
/// configuration file, 1 MiB), validated as `neurotrack run --config` validates it; `*out`
/// receives the handle (free it with [`nt_scenario_free`]). Thread-safe.
///
/// # Safety
/// `text` points to `len` readable bytes; `out` to a writable pointer.
#[no_mangle]
pub unsafe extern "C" fn nt_scenario_from_toml(
    text: *const c_char,
    len: usize,
    out: *mut *mut NtScenario,
) -> NtStatus {
    guarded(|| {
        if text.is_null() || out.is_null() {
            set_error("nt_scenario_from_toml: NULL text or out");
            return NtStatus::Null;
        }
        let cap = neurotrack::limits::MAX_CONFIG_BYTES as usize;
        if len > cap {
            set_error(format!(
                "the scenario text has {len} bytes, more than the {cap} allowed"
            ));
            return NtStatus::TooLarge;
        }
        let bytes = unsafe { std::slice::from_raw_parts(text.cast::<u8>(), len) };
        let Ok(text) = std::str::from_utf8(bytes) else {
            set_error("the scenario text is not UTF-8");
            return NtStatus::Text;
        };
        finish_scenario(Scenario::from_toml_str(text, "scenario"), out)
    })
}

/// An embedded preset by name (`paper`, `circle`, ...); `*out` receives the handle.
/// Thread-safe.
///
/// # Safety
/// `name` is a NUL-terminated string; `out` points to a writable pointer.
#[no_mangle]
pub unsafe extern "C" fn nt_scenario_preset(
    name: *const c_char,
    out: *mut *mut NtScenario,
) -> NtStatus {
    guarded(|| {
        if out.is_null() {
            set_error("nt_scenario_preset: NULL out");
            return NtStatus::Null;
        }
        match unsafe { self::name(name, "preset") } {
            Ok(n) => finish_scenario(Scenario::preset(n), out),
            Err(s) => s,
        }
    })
}

/// Free a scenario (NULL is ignored). Not to be called while another thread uses it.
///
/// # Safety
/// `scn` is NULL or a handle from `nt_scenario_*` not yet freed.
#[no_mangle]
pub unsafe extern "C" fn nt_scenario_free(scn: *mut NtScenario) {
    if !scn.is_null() {
        let _ = catch_unwind(AssertUnwindSafe(|| drop(unsafe { Box::from_raw(scn) })));
    }
}

/// The reference sample of `scn` at `t` (s), with heading `theta_d`, or, when `theta_d` is NaN,
/// the continuous heading of eq. (3) that the simulator integrates (the tangent angle at `t`
/// followed from `t = 0`, not wrapped). Thread-safe for concurrent readers.
///
/// # Safety
/// `scn` is a live handle; `out` points to a writable `NtReference`.
#[no_mangle]
pub unsafe extern "C" fn nt_scenario_reference(
    scn: *const NtScenario,
    t: f64,
    theta_d: f64,
    out: *mut NtReference,
) -> NtStatus {
    guarded(|| {
        if scn.is_null() || out.is_null() {
            set_error("nt_scenario_reference: NULL scn or out");
            return NtStatus::Null;
        }
        let scn = unsafe { &(*scn).inner };
        let th = (!theta_d.is_nan()).then_some(theta_d);
        match neurotrack::reference_sample(scn, t, th) {
            Ok(r) => {
                unsafe {
                    *out = NtReference {
                        x_d: r.x_d,
                        y_d: r.y_d,
                        theta_d: r.theta_d,
                        v_d: r.v_d,
                        omega_d: r.omega_d,
                    }
                };
                NtStatus::Ok
            }
            Err(e) => status_of(&e),
        }
    })
}

/// The scenario's initial pose (its `initial_pose`). Thread-safe for concurrent readers.
///
/// # Safety
/// `scn` is a live handle; `out` points to a writable `NtPose`.
#[no_mangle]
pub unsafe extern "C" fn nt_scenario_initial_pose(
    scn: *const NtScenario,
    out: *mut NtPose,
) -> NtStatus {
    guarded(|| {
        if scn.is_null() || out.is_null() {
            set_error("nt_scenario_initial_pose: NULL scn or out");
            return NtStatus::Null;
        }
        let p = unsafe { &(*scn).inner.initial_pose };
        unsafe {
            *out = NtPose {
                x: p.x,
                y: p.y,
                theta: p.theta,
            }
        };
        NtStatus::Ok
    })
}

/// The longest controller name, its NUL included.
const NAME_BYTES: usize = 32;
const N_CONTROLLERS: usize = ControllerKind::ALL.len();

/// Every controller's name, NUL-terminated, from [`ControllerKind::as_str`] at compile time (a
/// static: the pointers [`nt_controller_name`] returns stay valid).
static CONTROLLER_NAMES: [[u8; NAME_BYTES]; N_CONTROLLERS] = {
    let mut all = [[0u8; NAME_BYTES]; N_CONTROLLERS];
    let mut i = 0;
    while i < N_CONTROLLERS {
        let b = ControllerKind::ALL[i].as_str().as_bytes();
        assert!(b.len() < NAME_BYTES);
        let mut k = 0;
        while k < b.len() {
            all[i][k] = b[k];
            k += 1;
        }
        i += 1;
    }
    all
};

/// The number of built-in controllers (the names of [`nt_controller_name`]). Thread-safe.
#[no_mangle]
pub extern "C" fn nt_controller_count() -> usize {
    ControllerKind::ALL.len()
}

/// The name of built-in controller `i` (`dnn-ism`, `c30`, ...), a static NUL-terminated
/// string, or NULL when `i >= nt_controller_count()`. Thread-safe.
#[no_mangle]
pub extern "C" fn nt_controller_name(i: usize) -> *const c_char {
    CONTROLLER_NAMES
        .get(i)
        .map_or(std::ptr::null(), |s| s.as_ptr().cast())
}

/// The control loop of `controller` (a name of [`nt_controller_name`], or NULL for the
/// scenario's own) of `scn`, sampled every `dt` seconds (the library's default loop
/// configuration: updates at most 5 dt apart, RK4 sub-steps of at most dt, the scenario's
/// saturation), validated as `neurotrack run` validates the controller (FOSM's period rule at
/// this `dt`); `*out` receives the handle (free it with [`nt_control_loop_free`]). The loop
/// keeps no reference to `scn`. Thread-safe.
///
/// # Safety
/// `scn` is a live handle; `controller` is NULL or NUL-terminated; `out` is writable.
#[no_mangle]
pub unsafe extern "C" fn nt_control_loop_new(
    scn: *const NtScenario,
    controller: *const c_char,
    dt: f64,
    out: *mut *mut NtControlLoop,
) -> NtStatus {
    guarded(|| {
        if scn.is_null() || out.is_null() {
            set_error("nt_control_loop_new: NULL scn or out");
            return NtStatus::Null;
        }
        let scn = unsafe { &(*scn).inner };
        let kind = if controller.is_null() {
            scn.controller
        } else {
            match unsafe { name(controller, "controller") }.map(str::parse::<ControllerKind>) {
                Ok(Ok(k)) => k,
                Ok(Err(e)) => return status_of(&e),
                Err(s) => return s,
            }
        };
        let cfg = neurotrack::loop_config(scn, dt);
        match neurotrack::scenario_loop(scn, kind, dt, cfg) {
            Ok((inner, _warnings)) => {
                let lp = NtControlLoop {
                    inner,
                    poisoned: false,
                };
                unsafe { *out = Box::into_raw(Box::new(lp)) };
                NtStatus::Ok
            }
            Err(e) => status_of(&e),
        }
    })
}

/// One update at time `t` (s, strictly increasing) with the measured `pose` and the reference
/// sample `r` (from [`nt_scenario_reference`] or the robot's own planner): integrates the
/// controller's states over `[t_prev, t]` holding the previous command, then samples it;
/// `*out` receives the command. On `NT_STATUS_LOOP` the loop's state is unchanged and `*out`
/// is not written. Does not allocate (but for `mpc`). Not thread-safe on one handle.
///
/// # Safety
/// `lp` is a live handle; `out` points to a writable `NtCommand`.
#[no_mangle]
pub unsafe extern "C" fn nt_control_loop_update(
    lp: *mut NtControlLoop,
    t: f64,
    pose: NtPose,
    r: NtReference,
    out: *mut NtCommand,
) -> NtStatus {
    guarded(|| {
        if lp.is_null() || out.is_null() {
            set_error("nt_control_loop_update: NULL loop or out");
            return NtStatus::Null;
        }
        let lp = unsafe { &mut *lp };
        if lp.poisoned {
            set_error("this control loop panicked earlier and refuses updates: free it");
            return NtStatus::Panic;
        }
        let pose = Pose::new(pose.x, pose.y, pose.theta);
        let r = RefSample {
            x_d: r.x_d,
            y_d: r.y_d,
            theta_d: r.theta_d,
            v_d: r.v_d,
            omega_d: r.omega_d,
        };
        lp.poisoned = true;
        let res = lp.inner.update(t, pose, r);
        lp.poisoned = false;
        match res {
            Ok(Input { v, omega }) => {
                unsafe { *out = NtCommand { v, omega } };
                NtStatus::Ok
            }
            Err(e) => loop_error(e),
        }
    })
}

#[cold]
fn loop_error(e: LoopError) -> NtStatus {
    set_error(e.to_string());
    NtStatus::Loop
}

/// Back to the state before the first update (the controller re-initialised at the next one).
/// Not thread-safe on one handle.
///
/// # Safety
/// `lp` is a live handle.
#[no_mangle]
pub unsafe extern "C" fn nt_control_loop_reset(lp: *mut NtControlLoop) -> NtStatus {
    guarded(|| {
        if lp.is_null() {
            set_error("nt_control_loop_reset: NULL loop");
            return NtStatus::Null;
        }
        let lp = unsafe { &mut *lp };
        lp.inner.reset();
        lp.poisoned = false;
        NtStatus::Ok
    })
}

/// Free a control loop (NULL is ignored).
///
/// # Safety
/// `lp` is NULL or a handle from [`nt_control_loop_new`] not yet freed.
#[no_mangle]
pub unsafe extern "C" fn nt_control_loop_free(lp: *mut NtControlLoop) {
    if !lp.is_null() {
        let _ = catch_unwind(AssertUnwindSafe(|| drop(unsafe { Box::from_raw(lp) })));
    }
}
