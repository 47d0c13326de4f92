//! neurotrack-core's lane kernel ([`neurotrack_core::lanes::kernel::run_batch`]) behind two
//! unmangled entry points, for a second compilation of the kernel with another instruction set.
//!
//! `neurotrack`'s build script (crates/neurotrack/build.rs) compiles this crate as a static
//! library for x86-64-v3 (AVX2, FMA, so `wide`'s four-lane `f64x4` is one AVX register) with
//! `wide`'s vectorised `exp`, `sin`, `cos` (feature `neurotrack-core/lanes-wide-math`), makes
//! every symbol but these two local, and links it into `neurotrack`, which calls it at run time
//! on CPUs that have AVX2 and FMA (`neurotrack::sweep::LaneMath::Vector`). In the workspace's own
//! builds it is an ordinary library, so that lints, docs and tests see it.

use core::mem::MaybeUninit;
use neurotrack_core::lanes::kernel::{
    abi_layout, run_batch, BatchEnd, BatchRequest, ABI_LAYOUT_LEN,
};

/// Write this copy's [`abi_layout`] to `out`.
///
/// # Safety
/// `out` must be valid for a write of `[u64; ABI_LAYOUT_LEN]`.
#[no_mangle]
pub unsafe extern "C" fn neurotrack_lanes_v3_layout(out: *mut [u64; ABI_LAYOUT_LEN]) {
    // SAFETY: the caller's contract.
    unsafe { out.write(abi_layout()) };
}

/// Run the batch `req` with [`run_batch`] and write its end to `out`; `false` if it panicked
/// (then `out` is not written; the panic message went to this copy's panic hook, stderr).
///
/// # Safety
/// `req` must point to a live [`BatchRequest`] made by a copy of neurotrack-core whose
/// [`abi_layout`] equals this one's, and `out` must be valid for a write of a [`BatchEnd`].
#[no_mangle]
pub unsafe extern "C" fn neurotrack_lanes_v3_run(
    req: *const BatchRequest<'_>,
    out: *mut MaybeUninit<BatchEnd>,
) -> bool {
    // SAFETY: the caller's contract.
    let req = unsafe { &*req };
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| run_batch(req))) {
        Ok(end) => {
            // SAFETY: the caller's contract.
            unsafe { (*out).write(end) };
            true
        }
        Err(_) => false,
    }
}
