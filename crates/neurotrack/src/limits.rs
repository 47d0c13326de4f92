//! Bounded resources: checked arithmetic for counts, the cap on the runs one process holds, the
//! whole-number-of-steps rule, and size caps on input files read before parsing.
//!
//! Every function here is pure (or reads only the file it is given) and returns a
//! [`LimitError`] naming the field, the values and the rule, so a command can refuse an
//! impossible request before any expensive work.

use std::io::Read;
use std::path::{Path, PathBuf};

/// The most runs one process (one shard) holds; above it a study must be sharded.
pub const MAX_RUNS_PER_PROCESS: u64 = 10_000_000;
/// Above this many runs a process warns with its memory estimate.
pub const WARN_RUNS_PER_PROCESS: u64 = 1_000_000;
/// Approximate memory one run of a sweep holds (its row and summary share), bytes (measured for
/// issue 12: ~550 B per run).
pub const BYTES_PER_RUN: u64 = 550;
/// The largest configuration file read (scenario or sweep TOML, design JSON): 1 MiB.
pub const MAX_CONFIG_BYTES: u64 = 1 << 20;
/// The largest result table read back (`runs.csv` of one shard): 8 GiB. At most
/// [`MAX_RUNS_PER_PROCESS`] rows of a few hundred bytes fit well inside it.
pub const MAX_TABLE_BYTES: u64 = 8 << 30;
/// The longest record (row) of a `runs.csv` read back: 1 MiB (a row written by neurotrack has a
/// few hundred bytes; its longest cell is a run's message).
pub const MAX_RUNS_CSV_RECORD_BYTES: u64 = 1 << 20;
/// The most worker threads a sweep starts per available CPU: more only contend for the same
/// cores.
pub const MAX_JOBS_PER_CPU: usize = 4;
/// The stack of a sweep's worker thread: 16 MiB of address space, committed only as used. A
/// batch of eight DNN lanes in an unoptimised (debug) build needs more than the 2 MiB default.
pub const WORKER_STACK_BYTES: usize = 16 << 20;
/// The largest `sweep.json` read back: 16 MiB.
pub const MAX_SWEEP_JSON_BYTES: u64 = 16 << 20;
/// The relative tolerance of the whole-number-of-steps rule: `duration / dt` must be within
/// `1e-9 * n` of an integer `n`.
pub const STEP_TOLERANCE: f64 = 1e-9;

/// The largest magnitude of a frequency (rad/s) or phase (rad) of a disturbance sinusoid, and of
/// an entry of the identifier's gains `k1`, `k2`, `p`: larger values overflow `freq * t` or the
/// first steps of the identifier into inf/NaN, so they are refused up front.
pub const MAX_PARAMETER_MAGNITUDE: f64 = 1e6;
/// The largest magnitude of an initial weight (`dnn.w_init_range`): `||W(0)||` stays finite and
/// the first steps of the identifier cannot overflow.
pub const MAX_INITIAL_WEIGHT: f64 = 1e3;

/// The most series rows one process holds at once over the runs kept in parallel (`compare`):
/// as many as one run may keep, about 3.4 GB at [`BYTES_PER_SERIES_ROW`].
pub const MAX_SERIES_ROWS_TOTAL: u64 = 20_000_000;
/// The memory of one kept series row (21 `f64` columns of timeseries.csv), bytes.
pub const BYTES_PER_SERIES_ROW: u64 = 168;

/// Refuse `runs` series of `rows` rows each held at once when their total exceeds
/// [`MAX_SERIES_ROWS_TOTAL`] (checked arithmetic; the message gives the total, the estimate and
/// the ways out).
pub fn check_series_total(runs: u64, rows: u64) -> Result<(), LimitError> {
    let total = checked_product("duration", &[runs, rows])?;
    if total <= MAX_SERIES_ROWS_TOTAL {
        return Ok(());
    }
    let gb = |r: u64| r as f64 * BYTES_PER_SERIES_ROW as f64 / 1e9;
    Err(LimitError::Steps {
        field: "duration".into(),
        rule: format!(
            "{runs} series of {rows} rows held at once ({total} rows, about {:.1} GB) exceed the cap of {MAX_SERIES_ROWS_TOTAL} rows (about {:.1} GB); shorten the duration, raise dt, or compare fewer controllers",
            gb(total),
            gb(MAX_SERIES_ROWS_TOTAL)
        ),
    })
}

/// The worker threads of a sweep, after [`worker_threads`] bounded the request.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct WorkerThreads {
    /// The threads started.
    pub threads: usize,
    /// The threads asked for (`jobs`; the available parallelism when not given).
    pub requested: usize,
    /// The runs to do.
    pub runs: u64,
    /// The available parallelism (CPUs).
    pub cpus: usize,
}

impl WorkerThreads {
    /// Whether fewer threads start than were asked for.
    pub fn lowered(&self) -> bool {
        self.threads < self.requested
    }
}

impl std::fmt::Display for WorkerThreads {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} worker threads asked for, {} started: at most one per run ({} runs) and at most {MAX_JOBS_PER_CPU} per CPU ({} CPUs)",
            self.requested, self.threads, self.runs, self.cpus
        )
    }
}

/// The worker threads for `runs` runs when `requested` are asked for (`None`: one per CPU) on a
/// machine with `cpus` CPUs: at most one per run and at most [`MAX_JOBS_PER_CPU`] per CPU, at
/// least one. (A request of 0 is the caller's to refuse.)
pub fn worker_threads(requested: Option<usize>, runs: u64, cpus: usize) -> WorkerThreads {
    let cpus = cpus.max(1);
    let requested = requested.unwrap_or(cpus).max(1);
    let per_run = usize::try_from(runs).unwrap_or(usize::MAX).max(1);
    let threads = requested
        .min(per_run)
        .min(cpus.saturating_mul(MAX_JOBS_PER_CPU));
    WorkerThreads {
        threads,
        requested,
        runs,
        cpus,
    }
}

/// A request that would exceed a bound.
#[derive(Debug, thiserror::Error)]
pub enum LimitError {
    /// A count overflowed (64-bit).
    #[error("invalid configuration: `{field}`: {detail} overflows a 64-bit count")]
    Overflow {
        /// The field (or the product) being counted.
        field: String,
        /// The factors, in words.
        detail: String,
    },
    /// Too many runs for one process.
    #[error(
        "invalid configuration: `{field}`: {runs} runs in one process exceed the cap of {cap} (they would take about {:.1} GB at ~{} B per run); split the study into at least {shards} shards with --shard I/{shards} (or --shards {shards}) and merge them",
        *estimate_bytes as f64 / 1e9, BYTES_PER_RUN
    )]
    TooManyRuns {
        /// The field the count comes from (e.g. `monte_carlo.samples`).
        field: String,
        /// The runs requested.
        runs: u64,
        /// The cap ([`MAX_RUNS_PER_PROCESS`]).
        cap: u64,
        /// The memory estimate, bytes.
        estimate_bytes: u64,
        /// The fewest shards that stay under the cap.
        shards: u64,
    },
    /// `duration / dt` is not a whole number of steps.
    #[error("invalid configuration: `dt`: duration = {duration} s is not a whole number of steps of dt = {dt} s (duration / dt = {ratio}, not within 1e-9 of an integer); choose dt = duration / n")]
    NotWholeSteps {
        /// The duration, s.
        duration: f64,
        /// The step, s.
        dt: f64,
        /// `duration / dt`.
        ratio: f64,
    },
    /// A step count breaks a rule (non-positive or non-finite values, zero steps, too many steps).
    #[error("invalid configuration: `{field}`: {rule}")]
    Steps {
        /// The field.
        field: String,
        /// The rule.
        rule: String,
    },
    /// An input file is larger than its cap.
    #[error("{}: the file has {bytes} bytes, more than the {limit} bytes allowed for {what}", path.display())]
    FileTooLarge {
        /// The file.
        path: PathBuf,
        /// Its size (or a lower bound of it, for a stream).
        bytes: u64,
        /// The cap.
        limit: u64,
        /// What kind of file it is.
        what: String,
    },
    /// An input file cannot be read.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The error.
        #[source]
        source: std::io::Error,
    },
}

impl From<LimitError> for crate::Error {
    fn from(e: LimitError) -> Self {
        let msg = e.to_string();
        let rule = |m: &str| {
            m.split_once("`: ")
                .map_or(m.to_string(), |(_, r)| r.to_string())
        };
        match e {
            LimitError::Overflow { field, .. }
            | LimitError::TooManyRuns { field, .. }
            | LimitError::Steps { field, .. } => crate::Error::config(field, rule(&msg)),
            LimitError::NotWholeSteps { .. } => crate::Error::config("dt", rule(&msg)),
            LimitError::FileTooLarge { path, .. } | LimitError::Io { path, .. } => {
                let prefix = format!("{}: ", path.display());
                let rest = msg.strip_prefix(&prefix).unwrap_or(&msg).to_string();
                crate::Error::io(path, rest)
            }
        }
    }
}

/// The product of `factors` (e.g. the sizes of a grid's axes), or [`LimitError::Overflow`]
/// naming `field` and the factors.
pub fn checked_product(field: &str, factors: &[u64]) -> Result<u64, LimitError> {
    factors
        .iter()
        .try_fold(1u64, |acc, &f| acc.checked_mul(f))
        .ok_or_else(|| LimitError::Overflow {
            field: field.to_string(),
            detail: format!(
                "the product {}",
                factors
                    .iter()
                    .map(u64::to_string)
                    .collect::<Vec<_>>()
                    .join(" x ")
            ),
        })
}

/// The runs of a study: `samples x controllers`, checked.
pub fn run_count(field: &str, samples: u64, controllers: u64) -> Result<u64, LimitError> {
    samples
        .checked_mul(controllers)
        .ok_or_else(|| LimitError::Overflow {
            field: field.to_string(),
            detail: format!("{samples} samples x {controllers} controllers"),
        })
}

/// The approximate memory `runs` runs take in one process, bytes (saturating).
pub fn memory_estimate(runs: u64) -> u64 {
    runs.saturating_mul(BYTES_PER_RUN)
}

/// The fewest shards that keep every shard at or under [`MAX_RUNS_PER_PROCESS`] runs.
pub fn shards_needed(runs: u64) -> u64 {
    runs.div_ceil(MAX_RUNS_PER_PROCESS).max(1)
}

/// A warning that a process will hold many runs (above [`WARN_RUNS_PER_PROCESS`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ManyRuns {
    /// The runs in this process.
    pub runs: u64,
    /// Their memory estimate, bytes.
    pub estimate_bytes: u64,
}

impl std::fmt::Display for ManyRuns {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} runs in one process will take about {:.1} GB (~{BYTES_PER_RUN} B per run); consider --shard I/N",
            self.runs,
            self.estimate_bytes as f64 / 1e9
        )
    }
}

/// Check the runs one process (one shard) will hold against [`MAX_RUNS_PER_PROCESS`]: refused
/// above it (with the memory estimate and the number of shards that would fit), `Ok(Some(_))`
/// with a warning above [`WARN_RUNS_PER_PROCESS`], `Ok(None)` otherwise. `field` names where the
/// count comes from.
pub fn check_runs_per_process(field: &str, runs: u64) -> Result<Option<ManyRuns>, LimitError> {
    let estimate_bytes = memory_estimate(runs);
    if runs > MAX_RUNS_PER_PROCESS {
        return Err(LimitError::TooManyRuns {
            field: field.to_string(),
            runs,
            cap: MAX_RUNS_PER_PROCESS,
            estimate_bytes,
            shards: shards_needed(runs),
        });
    }
    Ok((runs > WARN_RUNS_PER_PROCESS).then_some(ManyRuns {
        runs,
        estimate_bytes,
    }))
}

/// The number of steps `n = duration / dt`, refusing a `dt` for which `duration / dt` is not
/// within [`STEP_TOLERANCE`] (relative) of an integer, zero steps, and more than `max_steps`
/// steps. Both values must be finite and positive. Costs O(1), whatever the values.
pub fn steps(duration: f64, dt: f64, max_steps: u64) -> Result<u64, LimitError> {
    let bad = |field: &str, rule: String| LimitError::Steps {
        field: field.to_string(),
        rule,
    };
    if !(duration.is_finite() && duration > 0.0) {
        return Err(bad(
            "duration",
            format!("must be finite and positive (it is {duration})"),
        ));
    }
    if !(dt.is_finite() && dt > 0.0) {
        return Err(bad(
            "dt",
            format!("must be finite and positive (it is {dt})"),
        ));
    }
    let ratio = duration / dt;
    if !(ratio <= max_steps as f64 * (1.0 + STEP_TOLERANCE) + 0.5) {
        return Err(bad(
            "duration",
            format!(
                "duration = {duration} s with dt = {dt} s is {ratio:.3e} steps, more than the {max_steps} allowed: shorten duration or increase dt"
            ),
        ));
    }
    let n = ratio.round();
    if !((ratio - n).abs() <= STEP_TOLERANCE * n) {
        return Err(LimitError::NotWholeSteps {
            duration,
            dt,
            ratio,
        });
    }
    if n < 1.0 {
        return Err(bad(
            "duration",
            format!("duration = {duration} s is shorter than one step dt = {dt} s"),
        ));
    }
    let n = n as u64;
    if n > max_steps {
        return Err(bad(
            "duration",
            format!(
                "duration = {duration} s with dt = {dt} s is {n} steps, more than the {max_steps} allowed: shorten duration or increase dt"
            ),
        ));
    }
    Ok(n)
}

/// How many items to reserve for a count `claimed` by a file: never more than the file can hold
/// (`file_bytes / min_item_bytes`) nor than `cap`. Use it instead of allocating from a count read
/// from a file before checking it against the file's contents.
pub fn bounded_capacity(claimed: u64, file_bytes: u64, min_item_bytes: u64, cap: u64) -> usize {
    let fits = file_bytes / min_item_bytes.max(1);
    let n = claimed.min(fits).min(cap);
    usize::try_from(n).unwrap_or(usize::MAX)
}

/// Read the whole file `path`, refusing it before parsing if it is larger than `max_bytes`
/// ([`LimitError::FileTooLarge`] naming the limit and `what` the file is, e.g. "a scenario
/// file"). The size is checked from the metadata first and enforced while reading (a pipe or a
/// growing file cannot exceed it either).
pub fn read_input_file(path: &Path, max_bytes: u64, what: &str) -> Result<Vec<u8>, LimitError> {
    let io = |e| LimitError::Io {
        path: path.to_path_buf(),
        source: e,
    };
    let too_large = |bytes| LimitError::FileTooLarge {
        path: path.to_path_buf(),
        bytes,
        limit: max_bytes,
        what: what.to_string(),
    };
    let file = std::fs::File::open(path).map_err(io)?;
    let len = file.metadata().map_err(io)?.len();
    if len > max_bytes {
        return Err(too_large(len));
    }
    let mut buf = Vec::with_capacity(usize::try_from(len).unwrap_or(0));
    file.take(max_bytes.saturating_add(1))
        .read_to_end(&mut buf)
        .map_err(io)?;
    if buf.len() as u64 > max_bytes {
        return Err(too_large(buf.len() as u64));
    }
    Ok(buf)
}

/// [`read_input_file`] for a text file: also refuses a file that is not UTF-8.
pub fn read_input_text(path: &Path, max_bytes: u64, what: &str) -> Result<String, LimitError> {
    let bytes = read_input_file(path, max_bytes, what)?;
    String::from_utf8(bytes).map_err(|e| LimitError::Io {
        path: path.to_path_buf(),
        source: std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!("not UTF-8 text (byte {})", e.utf8_error().valid_up_to()),
        ),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn products_are_checked() {
        assert_eq!(checked_product("grid", &[3, 4, 5]).unwrap(), 60);
        assert_eq!(checked_product("grid", &[]).unwrap(), 1);
        // 1620^3 passes u32::MAX checks of each axis but not a 32-bit product; 2^32 x 2^32 overflows u64.
        assert_eq!(
            checked_product("grid", &[1620, 1620, 1620]).unwrap(),
            4_251_528_000
        );
        let e = checked_product("grid", &[1 << 32, 1 << 32]).unwrap_err();
        let m = e.to_string();
        assert!(
            m.contains("`grid`") && m.contains("4294967296 x 4294967296"),
            "{m}"
        );
        assert!(run_count("monte_carlo.samples", u64::MAX / 2 + 1, 2).is_err());
        assert_eq!(run_count("monte_carlo.samples", 7, 3).unwrap(), 21);
    }

    #[test]
    fn runs_cap_and_warning() {
        assert_eq!(check_runs_per_process("s", 1_000).unwrap(), None);
        assert_eq!(
            check_runs_per_process("s", WARN_RUNS_PER_PROCESS).unwrap(),
            None
        );
        let w = check_runs_per_process("s", 2_000_000).unwrap().unwrap();
        assert_eq!(w.estimate_bytes, 2_000_000 * BYTES_PER_RUN);
        assert!(w.to_string().contains("1.1 GB"), "{w}");
        assert!(check_runs_per_process("s", MAX_RUNS_PER_PROCESS).is_ok());
        let e = check_runs_per_process("monte_carlo.samples", 100_000_000).unwrap_err();
        let m = e.to_string();
        for part in ["10000000", "55.0 GB", "--shard I/10", "monte_carlo.samples"] {
            assert!(m.contains(part), "{part}: {m}");
        }
        // The estimate saturates instead of wrapping.
        assert_eq!(memory_estimate(u64::MAX), u64::MAX);
        assert_eq!(shards_needed(MAX_RUNS_PER_PROCESS + 1), 2);
        assert_eq!(shards_needed(0), 1);
        let cfg: crate::Error = e.into();
        assert!(
            matches!(cfg, crate::Error::Config { ref field, .. } if field == "monte_carlo.samples")
        );
    }

    #[test]
    fn whole_number_of_steps() {
        assert_eq!(steps(60.0, 1e-3, u64::MAX).unwrap(), 60_000);
        assert_eq!(steps(1.0, 0.1, 100).unwrap(), 10);
        assert_eq!(steps(0.3, 0.1, 100).unwrap(), 3); // 2.9999999999999996
        let e = steps(1.0, 0.6, 100).unwrap_err();
        let m = e.to_string();
        assert!(
            m.contains("duration = 1 s") && m.contains("dt = 0.6 s"),
            "{m}"
        );
        assert!(matches!(e, LimitError::NotWholeSteps { .. }));
        assert!(steps(1.0, 1.0 / 3.0, 100).is_ok());
        // Relative tolerance: off by 1e-5 of a step in 1e3 steps is refused, 1e-9 is accepted.
        assert!(steps(1000.0 + 1e-5, 1.0, 10_000).is_err());
        assert!(steps(1000.0 * (1.0 + 1e-12), 1.0, 10_000).is_ok());
        // Impossible requests are refused in O(1), whatever their size.
        let m = steps(1e6, 1e-3, 20_000_000).unwrap_err().to_string();
        assert!(m.contains("more than the 20000000"), "{m}");
        assert!(steps(1e300, 1e-300, u64::MAX).is_err());
        for (d, dt) in [
            (0.0, 1e-3),
            (-1.0, 1e-3),
            (f64::NAN, 1e-3),
            (1.0, 0.0),
            (1.0, f64::INFINITY),
        ] {
            assert!(steps(d, dt, 100).is_err(), "{d} {dt}");
        }
        assert!(steps(1e-4, 1e-3, 100).is_err());
    }

    #[test]
    fn worker_threads_are_bounded_by_the_runs_and_the_cpus() {
        // The case: 20000 threads asked for a 3-run sweep.
        let w = worker_threads(Some(20_000), 3, 2);
        assert_eq!((w.threads, w.requested), (3, 20_000));
        assert!(w.lowered());
        let m = w.to_string();
        assert!(
            m.contains("20000 worker threads asked for, 3 started") && m.contains("3 runs"),
            "{m}"
        );
        // Many runs: at most MAX_JOBS_PER_CPU per CPU.
        assert_eq!(
            worker_threads(Some(20_000), 1_000, 2).threads,
            2 * MAX_JOBS_PER_CPU
        );
        // Saturating, never overflowing.
        assert_eq!(
            worker_threads(Some(usize::MAX), u64::MAX, usize::MAX).threads,
            usize::MAX
        );
        // Within the bounds the request stands; none given is one per CPU.
        let w = worker_threads(Some(3), 1_000, 2);
        assert_eq!(w.threads, 3);
        assert!(!w.lowered());
        assert_eq!(worker_threads(None, 1_000, 2).threads, 2);
        assert_eq!(worker_threads(None, 0, 0).threads, 1);
    }

    #[test]
    fn capacity_from_a_claimed_count_is_bounded() {
        assert_eq!(bounded_capacity(10, 1_000, 10, 1_000), 10);
        assert_eq!(
            bounded_capacity(1_000_000_000_000_000_000, 1_000, 10, u64::MAX),
            100
        );
        assert_eq!(bounded_capacity(u64::MAX, u64::MAX, 0, 5), 5);
    }

    #[test]
    fn input_files_are_capped_before_parsing() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("big.toml");
        std::fs::write(&p, vec![b'a'; 2048]).unwrap();
        assert_eq!(
            read_input_file(&p, 2048, "a scenario file").unwrap().len(),
            2048
        );
        let e = read_input_file(&p, 1024, "a scenario file").unwrap_err();
        let m = e.to_string();
        assert!(
            m.contains("2048 bytes") && m.contains("1024 bytes allowed for a scenario file"),
            "{m}"
        );
        std::fs::write(&p, [0xff, 0xfe]).unwrap();
        assert!(read_input_text(&p, 1024, "x")
            .unwrap_err()
            .to_string()
            .contains("UTF-8"));
        assert!(read_input_file(&dir.path().join("missing"), 10, "x").is_err());
    }

    #[cfg(target_os = "linux")]
    #[test]
    fn a_stream_without_a_size_is_capped_while_reading() {
        // /dev/zero reports length 0 and never ends: the cap must stop the read.
        let e = read_input_file(Path::new("/dev/zero"), 4096, "x").unwrap_err();
        assert!(
            matches!(e, LimitError::FileTooLarge { bytes: 4097, .. }),
            "{e:?}"
        );
    }
}
