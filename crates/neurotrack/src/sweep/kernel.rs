//! Which kernel of the lane loop a batch runs on, chosen at run time from the CPU.

use crate::error::{Error, Result};
use neurotrack_core::lanes::kernel::LaneIsa;
use serde::{Deserialize, Serialize};

/// The `--lane-math` choice. Both names give the same bits: the lanes use the project's own
/// vectorised math ([`neurotrack_core::math`]), which is also the scalar runs' math, so there is
/// nothing left to choose. Kept so that existing command lines and Python calls keep working.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LaneMath {
    /// The default.
    #[default]
    Exact,
    /// The same as [`LaneMath::Exact`].
    Vector,
}

impl LaneMath {
    /// Every name, in the order of the documentation.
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
                        "must be `exact` or `vector` (the same bits: the option has no effect), \
                         not `{name}`"
                    ),
                )
            })
    }
}

/// A kernel of the lane loop ([`neurotrack_core::lanes::kernel`]): one compilation, the
/// instruction set chosen at run time. Every kernel gives every lane the scalar run's bits.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum LaneKernel {
    /// The x86-64 baseline (SSE2), four lanes a batch.
    #[serde(rename = "x86-64")]
    Baseline,
    /// AVX2 (x86-64-v3), four lanes a batch.
    #[serde(rename = "x86-64-v3")]
    X86_64V3,
    /// AVX-512F (x86-64-v4), eight lanes a batch.
    #[serde(rename = "x86-64-v4")]
    X86_64V4,
}

impl LaneKernel {
    /// Every kernel, narrowest first.
    pub const ALL: [LaneKernel; 3] = [
        LaneKernel::Baseline,
        LaneKernel::X86_64V3,
        LaneKernel::X86_64V4,
    ];

    /// The widest kernel this CPU runs ([`LaneIsa::detect`]).
    pub fn detect() -> Self {
        let isa = LaneIsa::detect();
        Self::ALL
            .into_iter()
            .find(|k| k.isa() == isa)
            .unwrap_or(LaneKernel::Baseline)
    }

    /// Whether this CPU runs it.
    pub fn available(self) -> bool {
        self.isa().available()
    }

    /// The core's instruction set of this kernel.
    pub const fn isa(self) -> LaneIsa {
        match self {
            LaneKernel::Baseline => LaneIsa::Baseline,
            LaneKernel::X86_64V3 => LaneIsa::Avx2,
            LaneKernel::X86_64V4 => LaneIsa::Avx512,
        }
    }

    /// The runs of one batch (4 or 8).
    pub const fn lanes(self) -> usize {
        self.isa().lanes()
    }

    /// Its name: `x86-64`, `x86-64-v3` or `x86-64-v4`.
    pub const fn name(self) -> &'static str {
        match self {
            LaneKernel::Baseline => "x86-64",
            LaneKernel::X86_64V3 => "x86-64-v3",
            LaneKernel::X86_64V4 => "x86-64-v4",
        }
    }

    /// The kernel named `name`, if this CPU runs it, else a configuration error naming `field`.
    pub fn from_name(name: &str, field: &str) -> Result<Self> {
        let k = Self::ALL
            .into_iter()
            .find(|k| k.name() == name)
            .ok_or_else(|| {
                Error::config(
                    field,
                    format!("must be `x86-64`, `x86-64-v3` or `x86-64-v4`, not `{name}`"),
                )
            })?;
        if !k.available() {
            return Err(Error::config(
                field,
                format!("the `{name}` kernel needs a CPU that has it, and this one does not"),
            ));
        }
        Ok(k)
    }
}
