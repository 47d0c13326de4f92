//! Which compiled copy of the lane kernel a batch runs on, chosen at run time from the CPU.

use crate::error::{Error, Result};
use neurotrack_core::lanes::kernel::{run_batch, BatchEnd, BatchRequest};
use serde::{Deserialize, Serialize};

/// The `exp`, `sin` and `cos` of the lanes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LaneMath {
    /// The platform's libm, lane by lane: every lane is the scalar run bit for bit, on every
    /// x86-64 (on [`LaneKernel::X86_64V3`] where the CPU has x86-64-v3, else on
    /// [`LaneKernel::Baseline`]), so rows are reproducible by `neurotrack run` and across a
    /// cluster's nodes (the default).
    #[default]
    Exact,
    /// The `wide` crate's vectorised `exp` and `sin_cos` (about 1 ulp off libm) in the lane
    /// kernel compiled for x86-64-v3 (AVX2, FMA), where the CPU has it
    /// ([`LaneKernel::X86_64V3Vector`]); elsewhere as [`LaneMath::Exact`]. Faster; rows are no
    /// longer the scalar runs bit for bit, and near the barrier a few dnn-ism runs change status
    /// (the measured differences: docs/performance.md, "Lanes").
    Vector,
}

impl LaneMath {
    /// Every math, in the order of the documentation.
    pub const ALL: [LaneMath; 2] = [LaneMath::Exact, LaneMath::Vector];

    /// Its name: `exact` or `vector`.
    pub const fn name(self) -> &'static str {
        match self {
            LaneMath::Exact => "exact",
            LaneMath::Vector => "vector",
        }
    }

    /// The math named `name` (`exact` or `vector`), else a configuration error naming `field`.
    pub fn from_name(name: &str, field: &str) -> Result<Self> {
        Self::ALL
            .into_iter()
            .find(|m| m.name() == name)
            .ok_or_else(|| {
                Error::config(
                    field,
                    format!(
                    "must be `exact` (libm lane by lane) or `vector` (vectorised), not `{name}`"
                ),
                )
            })
    }
}

/// A compiled copy of the lane kernel (`neurotrack_core::lanes::kernel`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum LaneKernel {
    /// This binary's own copy: the x86-64 baseline (SSE2, two lanes per instruction), libm lane
    /// by lane.
    #[serde(rename = "x86-64")]
    Baseline,
    /// The copy compiled for x86-64-v3 (AVX2, four lanes per instruction), libm lane by lane:
    /// every lane is the scalar run bit for bit, as on [`LaneKernel::Baseline`] (no fused
    /// operation is ever formed: Rust does not contract `a * b + c`).
    #[serde(rename = "x86-64-v3")]
    X86_64V3,
    /// The copy compiled for x86-64-v3 with `wide`'s vectorised `exp`/`sin`/`cos` (with FMA).
    #[serde(rename = "x86-64-v3-vector")]
    X86_64V3Vector,
}

impl LaneKernel {
    /// Every kernel.
    pub const ALL: [LaneKernel; 3] = [
        LaneKernel::Baseline,
        LaneKernel::X86_64V3,
        LaneKernel::X86_64V3Vector,
    ];

    /// The kernel `math` runs on here: an x86-64-v3 copy where this binary has them (linked in
    /// by crates/neurotrack/build.rs) and the CPU has every x86-64-v3 feature, else
    /// [`LaneKernel::Baseline`] (so [`LaneMath::Vector`] is then exact).
    pub fn for_math(math: LaneMath) -> Self {
        match (v3::available(), math) {
            (false, _) => LaneKernel::Baseline,
            (true, LaneMath::Exact) => LaneKernel::X86_64V3,
            (true, LaneMath::Vector) => LaneKernel::X86_64V3Vector,
        }
    }

    /// Whether this binary has the x86-64-v3 copies and this CPU can run them.
    pub fn x86_64_v3_available() -> bool {
        v3::available()
    }

    /// The math of this copy.
    pub const fn math(self) -> LaneMath {
        match self {
            LaneKernel::Baseline | LaneKernel::X86_64V3 => LaneMath::Exact,
            LaneKernel::X86_64V3Vector => LaneMath::Vector,
        }
    }

    /// Its name: `x86-64`, `x86-64-v3` or `x86-64-v3-vector`.
    pub const fn name(self) -> &'static str {
        match self {
            LaneKernel::Baseline => "x86-64",
            LaneKernel::X86_64V3 => "x86-64-v3",
            LaneKernel::X86_64V3Vector => "x86-64-v3-vector",
        }
    }

    /// Run the batch `req` on this kernel. A panic inside an x86-64-v3 copy is caught there and
    /// raised again here (as a panic of this copy), so the caller sees one kind of panic.
    ///
    /// # Panics
    /// On an x86-64-v3 copy where [`LaneKernel::x86_64_v3_available`] is `false`, and when the
    /// kernel panics.
    pub fn run_batch(self, req: &BatchRequest<'_>) -> BatchEnd {
        let vector = match self {
            LaneKernel::Baseline => return run_batch(req),
            LaneKernel::X86_64V3 => false,
            LaneKernel::X86_64V3Vector => true,
        };
        v3::run(vector, req)
            .unwrap_or_else(|| panic!("the {} lane kernel panicked (message above)", self.name()))
    }
}

/// The x86-64-v3 copies, linked in by the build script (`cfg(neurotrack_lanes_v3)`).
#[cfg(neurotrack_lanes_v3)]
mod v3 {
    use core::ffi::c_void;
    use core::mem::MaybeUninit;
    use neurotrack_core::lanes::kernel::{abi_layout, BatchEnd, BatchRequest, ABI_LAYOUT_LEN};

    // The copies' `BatchRequest` and `BatchEnd` are this copy's types (Rust layout, checked by
    // `available()`), opaque to the C ABI: passed by pointer only.
    extern "C" {
        fn neurotrack_lanes_v3_exact_layout(out: *mut [u64; ABI_LAYOUT_LEN]);
        fn neurotrack_lanes_v3_exact_run(req: *const c_void, out: *mut c_void) -> bool;
        fn neurotrack_lanes_v3_vector_layout(out: *mut [u64; ABI_LAYOUT_LEN]);
        fn neurotrack_lanes_v3_vector_run(req: *const c_void, out: *mut c_void) -> bool;
    }

    /// Every feature of x86-64-v3 (v2's and v3's), which `-C target-cpu=x86-64-v3` may use.
    fn cpu_has_v3() -> bool {
        use std::arch::is_x86_feature_detected as has;
        has!("cmpxchg16b")
            && has!("popcnt")
            && has!("sse3")
            && has!("ssse3")
            && has!("sse4.1")
            && has!("sse4.2")
            && has!("avx")
            && has!("avx2")
            && has!("bmi1")
            && has!("bmi2")
            && has!("f16c")
            && has!("fma")
            && has!("lzcnt")
            && has!("movbe")
            && has!("xsave")
    }

    /// The CPU runs x86-64-v3 code and both copies lay out the batch types as this one.
    pub(super) fn available() -> bool {
        if !cpu_has_v3() {
            return false;
        }
        let (mut exact, mut vector) = ([0; ABI_LAYOUT_LEN], [0; ABI_LAYOUT_LEN]);
        // SAFETY: each copy writes one `[u64; ABI_LAYOUT_LEN]`; the CPU runs their code.
        unsafe {
            neurotrack_lanes_v3_exact_layout(&mut exact);
            neurotrack_lanes_v3_vector_layout(&mut vector);
        }
        let ours = abi_layout();
        exact == ours && vector == ours
    }

    /// Run `req` on the vector or the exact copy; `None` if it panicked.
    pub(super) fn run(vector: bool, req: &BatchRequest<'_>) -> Option<BatchEnd> {
        assert!(
            available(),
            "the x86-64-v3 lane kernels are not usable here"
        );
        let mut out = MaybeUninit::<BatchEnd>::uninit();
        let (req, ptr) = (
            (req as *const BatchRequest<'_>).cast(),
            out.as_mut_ptr().cast(),
        );
        // SAFETY: `available()` checked the CPU and that the copies lay out the batch types as
        // this one; `req` is live for the call and `out` is writable.
        let ok = unsafe {
            match vector {
                true => neurotrack_lanes_v3_vector_run(req, ptr),
                false => neurotrack_lanes_v3_exact_run(req, ptr),
            }
        };
        // SAFETY: on `true` the copy wrote a `BatchEnd` into `out`.
        ok.then(|| unsafe { out.assume_init() })
    }
}

/// Without the x86-64-v3 copies (not x86_64 Linux, or built with `NEUROTRACK_LANES_V3=off`).
#[cfg(not(neurotrack_lanes_v3))]
mod v3 {
    use neurotrack_core::lanes::kernel::{BatchEnd, BatchRequest};

    pub(super) fn available() -> bool {
        false
    }

    pub(super) fn run(_: bool, _: &BatchRequest<'_>) -> Option<BatchEnd> {
        unreachable!("LaneKernel::for_math never chooses a kernel this binary does not have")
    }
}
