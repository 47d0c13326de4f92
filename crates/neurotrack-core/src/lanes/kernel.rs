//! One batch of four lanes behind a call whose arguments are plain pointers, so that a second
//! copy of the lane kernel, compiled for another instruction set, can run it.
//!
//! `wide` (and simba over it) choose their instructions by `cfg(target_feature)` when they are
//! compiled, so the only way to run the lanes with AVX2 from a binary that must run on any x86-64
//! is a second compilation of this crate for x86-64-v3. The application's build script makes one
//! (the crate `neurotrack-lanes-v3`, a thin wrapper around [`run_batch`]) and links it in with
//! every symbol but its entry points made local; at run time the application calls it through a
//! [`BatchRequest`] where the CPU has AVX2 and FMA and [`abi_layout`] agrees, and calls
//! [`run_batch`] of its own copy elsewhere.
//!
//! What crosses between the two copies: the scalar parameter types (controllers, [`SimConfig`],
//! [`LaneRunner`], [`LaneOutcome`]), never a lane type; the reference and the cancellation poll as
//! function pointers into the caller's copy. Both copies are compiled from the same source by the
//! same compiler, so those types have one layout; [`abi_layout`] checks their sizes and
//! alignments before any call.

use super::{LaneConfig, LaneControl, LaneOutcome, LaneRunner, LaneSimulator, MAX_LANES};
use crate::controllers::{DnnIsm, Kanayama, Maghenem, SuperTwisting};
use crate::reference::{CurvePoint, Path};
use crate::sim::{SimConfig, SimFault};
use crate::Metrics;
use core::ffi::c_void;
use core::marker::PhantomData;
use core::mem::{align_of, size_of};
use simba::simd::WideF64x4;

/// The controllers of one batch: exactly four of one kind (one per lane).
#[derive(Clone, Copy, Debug)]
pub enum BatchControllers<'a> {
    /// Controller (30) of Maghenem et al. (`c30`).
    C30(&'a [Maghenem]),
    /// Kanayama's controller (`kanayama`).
    Kanayama(&'a [Kanayama]),
    /// The super-twisting controller (`super-twisting`).
    SuperTwisting(&'a [SuperTwisting]),
    /// The paper's DNN + ISM controller in any of its forms (`dnn-ism`, `dnn-ism-bl`, `ism`).
    DnnIsm(&'a [DnnIsm]),
}

/// A reference path as a function pointer into the caller's copy of the code.
#[derive(Clone, Copy, Debug)]
#[repr(C)]
struct PathFn {
    ctx: *const c_void,
    eval: unsafe extern "C" fn(*const c_void, f64, *mut CurvePoint),
}

impl Path for PathFn {
    #[inline]
    fn eval(&self, t: f64) -> CurvePoint {
        let mut p = CurvePoint::default();
        // SAFETY: `ctx` and `eval` come from `BatchRequest::new`, whose lifetime keeps the path
        // alive, and `eval` writes a whole `CurvePoint` into `p`.
        unsafe { (self.eval)(self.ctx, t, &mut p) };
        p
    }
}

/// `P::eval` behind a C-ABI function pointer.
unsafe extern "C" fn eval_thunk<P: Path>(ctx: *const c_void, t: f64, out: *mut CurvePoint) {
    // SAFETY: `ctx` is the `&P` given to `BatchRequest::new`, alive for the request's lifetime;
    // `out` points to a live `CurvePoint`.
    unsafe { *out = (*ctx.cast::<P>()).eval(t) };
}

/// `poll(steps)` behind a C-ABI function pointer.
unsafe extern "C" fn poll_thunk<F: FnMut(u64) -> bool>(ctx: *mut c_void, steps: u64) -> bool {
    // SAFETY: `ctx` is the `&mut F` given to `BatchRequest::new`, alive and not otherwise
    // borrowed for the request's lifetime.
    unsafe { (*ctx.cast::<F>())(steps) }
}

/// One batch: four lanes' controllers and configurations, the shared reference, the run loop's
/// settings and the cancellation poll, with the lifetime of what it borrows.
#[derive(Debug)]
#[repr(C)]
pub struct BatchRequest<'a> {
    controllers: BatchControllers<'a>,
    cfgs: &'a [SimConfig],
    path: PathFn,
    poll_ctx: *mut c_void,
    poll: unsafe extern "C" fn(*mut c_void, u64) -> bool,
    runner: LaneRunner,
    _borrows: PhantomData<&'a mut ()>,
}

impl<'a> BatchRequest<'a> {
    /// A batch of `controllers` and `cfgs` (four of each) on `path`, run by `runner`; `poll` is
    /// called as [`LaneRunner::run`] calls it (returning `false` cancels the batch).
    pub fn new<P: Path, F: FnMut(u64) -> bool>(
        controllers: BatchControllers<'a>,
        cfgs: &'a [SimConfig],
        path: &'a P,
        runner: LaneRunner,
        poll: &'a mut F,
    ) -> Self {
        Self {
            controllers,
            cfgs,
            path: PathFn {
                ctx: (path as *const P).cast(),
                eval: eval_thunk::<P>,
            },
            poll_ctx: (poll as *mut F).cast(),
            poll: poll_thunk::<F>,
            runner,
            _borrows: PhantomData,
        }
    }
}

/// How a batch ended.
// Not boxed: it is written in place by the other copy, which has its own allocator.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum BatchEnd {
    /// Every lane ran to its horizon or its stop (the first four entries are the lanes).
    Done([LaneOutcome; MAX_LANES]),
    /// The controllers or configurations cannot share lanes (their structure, number or step
    /// differ): run them one at a time.
    Incompatible,
    /// The poll returned `false`.
    Cancelled,
}

/// Run one batch in four [`WideF64x4`] lanes: [`LaneControl::gather`], [`LaneConfig::gather`],
/// [`LaneSimulator::new`] and [`LaneRunner::run`].
pub fn run_batch(req: &BatchRequest<'_>) -> BatchEnd {
    match req.controllers {
        BatchControllers::C30(c) => run_with(c, req),
        BatchControllers::Kanayama(c) => run_with(c, req),
        BatchControllers::SuperTwisting(c) => run_with(c, req),
        BatchControllers::DnnIsm(c) => run_with(c, req),
    }
}

fn run_with<C: LaneControl>(ctls: &[C], req: &BatchRequest<'_>) -> BatchEnd {
    let (Some(ctl), Some(cfg)) = (
        C::gather::<WideF64x4>(ctls),
        LaneConfig::<WideF64x4>::gather(req.cfgs),
    ) else {
        return BatchEnd::Incompatible;
    };
    let mut sim = LaneSimulator::new(req.path, ctl, cfg);
    // SAFETY: `poll_ctx` and `poll` come from `BatchRequest::new` (see `poll_thunk`).
    let poll = |steps| unsafe { (req.poll)(req.poll_ctx, steps) };
    match req.runner.run(&mut sim, poll) {
        Some(o) => BatchEnd::Done(o),
        None => BatchEnd::Cancelled,
    }
}

/// Bumped whenever the meaning of [`BatchRequest`] or [`BatchEnd`] changes.
const ABI_VERSION: u64 = 1;

/// The length of [`abi_layout`].
pub const ABI_LAYOUT_LEN: usize = 29;

/// The layout of everything a [`BatchRequest`] carries and a [`BatchEnd`] returns (the size and
/// alignment of each type) after an ABI version: two copies of this crate can exchange batches
/// only if theirs are equal.
pub fn abi_layout() -> [u64; ABI_LAYOUT_LEN] {
    fn sa<T>() -> [u64; 2] {
        [size_of::<T>() as u64, align_of::<T>() as u64]
    }
    let parts = [
        sa::<BatchRequest<'_>>(),
        sa::<BatchControllers<'_>>(),
        sa::<BatchEnd>(),
        sa::<Maghenem>(),
        sa::<Kanayama>(),
        sa::<SuperTwisting>(),
        sa::<DnnIsm>(),
        sa::<SimConfig>(),
        sa::<LaneRunner>(),
        sa::<LaneOutcome>(),
        sa::<Metrics>(),
        sa::<SimFault>(),
        sa::<Option<SimFault>>(),
        sa::<CurvePoint>(),
    ];
    let mut out = [ABI_VERSION; ABI_LAYOUT_LEN];
    for (o, n) in out[1..].iter_mut().zip(parts.iter().flatten()) {
        *o = *n;
    }
    out
}
