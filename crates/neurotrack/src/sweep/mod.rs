//! Parameter sweeps: a grid or Monte-Carlo draws over a base scenario, run in parallel, sharded
//! for clusters and merged back.
//!
//! # Sweep files
//!
//! ```toml
//! name = "paper-mc"
//! base = "paper"            # a preset; OR: scenario = "path/to/scenario.toml" (relative to this file)
//! controllers = ["dnn-ism", "c30"]
//! duration = 20.0           # optional override of the scenario's duration
//! # EITHER a grid (cartesian product of the lists) ...
//! [grid]
//! "disturbance.d1.sines.0.amp" = [0.1, 0.3, 0.5]
//! # ... OR Monte-Carlo draws
//! # [monte_carlo]
//! # samples = 1000
//! # seed = 7
//! # [monte_carlo.params]
//! # "initial_pose.x" = { normal = [1.01, 0.05] }
//! # "initial_pose.theta" = { uniform = [1.2, 1.8] }
//! # "controllers.dnn_ism.dnn.w_init_seed" = { choice = [1, 2, 3] }
//! ```
//!
//! A parameter path is a dotted path into the scenario's resolved TOML table (`base` merged in);
//! numeric components index arrays (`disturbance.d1.sines.0.amp`). Setting a value replaces it;
//! missing table keys are created, array indices out of range are an error. Every path is tried
//! on the base scenario when the sweep file is loaded, so a misspelt path is a configuration
//! error, not a thousand failed runs. A path has at most [`MAX_PATH_COMPONENTS`] components and
//! [`MAX_PATH_BYTES`] bytes; a longer one is refused before the base scenario is read.
//!
//! Every value a sample can take is finite, as a configured value must be: a grid or `choice`
//! lists finite numbers, `uniform = [lo, hi]` needs a finite width `hi - lo` and
//! `normal = [mean, std]` a finite `|mean| + NORMAL_Z_MAX std` ([`NORMAL_Z_MAX`] bounds the
//! normal draws), so that no draw overflows to inf.
//!
//! # Samples
//!
//! Samples are numbered `0..n`. A grid's samples run through the cartesian product of the lists,
//! paths in sorted order, the last path varying fastest. A Monte-Carlo sample `i` draws its values
//! from its own ChaCha8 stream: seed `seed`, stream `i` ([`rand_chacha::ChaCha8Rng::set_stream`]),
//! one draw per parameter in sorted path order; so results depend neither on the thread count nor
//! on the shard split. Sample `i` runs every controller of the sweep; a sample whose scenario is
//! invalid (e.g. a drawn disturbance breaks Assumption 1) is recorded with status `invalid` and the
//! message, like `barrier_violated` or `diverged` runs; it never aborts the sweep. A rule broken
//! inside one controller's section (e.g. the DNN's initial barrier condition for a drawn initial
//! pose, or a gain of `controllers.c30`) makes only the runs of the controllers using it `invalid`;
//! the others run the sample.
//!
//! # Lanes
//!
//! The samples run in chunks of one batch ([`SweepOptions::lanes`], [`LaneWidth::Four`] by
//! default; `--lanes` on the command line): four samples, or eight on the AVX-512 kernel. In a
//! chunk, each controller (every built-in one has a lane form) runs its valid samples as one
//! batch of [`neurotrack_core::lanes`], padded with copies of the last; runs that cannot share a
//! batch (different references, steps or controller structure) run one at a time. Every lane is the scalar run bit for
//! bit, so the rows do not depend on the lane width, the batches, the kernel or the shard split.
//!
//! A batch runs on the widest kernel this CPU has ([`LaneKernel::detect`]: the x86-64 baseline,
//! AVX2 or AVX-512, one compilation with the instruction set chosen at run time), or on
//! [`SweepOptions::kernel`]. `--lane-math` ([`LaneMath`]) is accepted and has no effect.
//!
//! # Outputs
//!
//! * `runs.csv`: one row per run, sorted by (sample, controller order of the sweep file), columns
//!   `sample, controller, <one column per parameter path, sorted>, status,
//!   rms_e, max_e, iae, ise, itae, effort, tv_omega_per_s, final_e, message`. A missing metric (or
//!   message) is an empty cell. Numbers are printed with Rust's shortest round-trip formatting
//!   (`{:?}`: the digits of `{}`, but floats keep a `.` or an exponent), so the CSV reads back
//!   exactly and integers stay distinguishable from floats.
//! * `summary.json` and `summary.md`: per controller, see [`Summary`].
//! * `sweep.json`: the sweep definition, the resolved base scenario and the shard, see
//!   [`SweepMeta`]; [`merge`] uses it to check that shards belong together.
//!
//! The summary is computed from the rows alone ([`summarize`]), so a sharded sweep merged with
//! [`merge`] gives byte-identical `runs.csv`, `summary.json` and `summary.md` to an unsharded run.

mod kernel;
mod lanes;
mod merge;
mod meta;
mod outcome;
mod params;
mod run;
mod runs;
mod shard;
mod spec;
mod summary;

pub use crate::scenario::{MAX_PATH_BYTES, MAX_PATH_COMPONENTS};
pub use kernel::{LaneKernel, LaneMath};
pub use lanes::LaneWidth;
pub use merge::{merge, merge_into, write_outputs, write_outputs_into};
pub use meta::{LaneRecord, ShardInfo, SweepJson, SweepMeta, SWEEP_JSON_FORMAT};
pub use params::{Distribution, ParamValue, DISTRIBUTIONS, NORMAL_Z_MAX};
pub(crate) use run::{check_point, evaluate_points};
pub use run::{run_sweep, sweep_threads, SweepOptions, SweepUser, UserFactory};
pub use runs::{RunRow, METRICS};
pub use shard::{parse_shard, shard_from_env};
pub use spec::{MonteCarloFile, SweepDesign, SweepFile, SweepSpec};
pub use summary::{summarize, Stats, Summary, SweepOutcome, WorstCase};

use crate::error::Error;

fn cfg_err(field: impl Into<String>, rule: impl Into<String>) -> Error {
    Error::config(field, rule)
}
