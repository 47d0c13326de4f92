//! Output folders that nobody can hijack or mix up: one safe writer for every command.
//!
//! # The policy
//! - **Validate first.** [`OutputDir::prepare`] is called before any expensive work: the target
//!   must be a folder (or be creatable under an existing folder), writable, and hold nothing but
//!   neurotrack's own files unless `force`. A folder it had to create is removed again if nothing
//!   was committed into it.
//! - **One writer per folder.** `prepare` takes an advisory exclusive lock on
//!   [`LOCK_NAME`] inside the folder and (on Unix) on the open folder itself
//!   ([`std::fs::File::try_lock`], `flock`), so that removing or replacing the lock file's name
//!   does not let a second writer in; a second writer fails at once with
//!   [`OutputError::Locked`] naming the folder. The locks are held until the [`OutputDir`] is
//!   dropped.
//! - **One command per folder.** A folder written by another command (its manifest's `command`,
//!   or without a manifest a file only that command writes) is refused with
//!   [`OutputError::OwnedByAnother`] naming the owner, unless `force`; `sweep` and `merge` write
//!   the same set and share folders.
//! - **Stale temporaries are removed by the lock holder.** Whoever holds the lock deletes every
//!   temporary of neurotrack's left in the folder (by name, no PID check: a PID means nothing on
//!   another node of a cluster), including the names older versions used.
//! - **Temporaries never follow or reuse a path.** Each file is written to a fresh temporary
//!   created in the folder with `O_CREAT | O_EXCL` ([`tempfile::Builder`]), under a random name
//!   starting with [`TMP_PREFIX`], with mode 0666 less the umask; a planted file or symbolic
//!   link is never opened. A final name is
//!   replaced by `rename`, which replaces a planted link itself, never the file it points to.
//! - **All or nothing.** Files are collected in an [`OutputSet`]; nothing appears under a final
//!   name until every file of the set is written and synced. [`OutputSet::commit`] then (1) checks
//!   that no final name is a folder, (2) moves the old manifest and the old files aside (to
//!   temporaries; the old manifest's files that the new set lacks as well, unless another
//!   command wrote them and `force` took the folder over: those are kept), (3) renames the new
//!   files into place, (4) renames the new manifest into place, (5) deletes the old files. A failure in (2)-(4) moves everything back, so the previous set
//!   stays intact. Dropping a set (an error or a cancellation) deletes its temporaries.
//! - **The invariant.** A folder whose [`MANIFEST_NAME`] lists files that exist with the listed
//!   sizes and checksums holds a complete set ([`verify`]). A crash inside the few renames of
//!   step (3) leaves no manifest at all (it was moved aside in step (2)), never one that lies.
//! - **Foreign files.** A folder is neurotrack's own when it holds only: the files of its manifest,
//!   files with the names neurotrack writes ([`is_output_name`]; in a folder without a manifest
//!   or the legacy marker such a file must also look the way neurotrack writes it: a JSON file
//!   must hold every top-level key neurotrack writes under that name), neurotrack's
//!   lock, temporaries and markers, and subfolders that are themselves neurotrack output folders.
//!   Anything else is refused with [`OutputError::Foreign`] unless `force`; with `force` foreign
//!   files are kept and only the set's own names are replaced.
//! - **Cancellation.** A [`CancelToken`] given to a set makes its streamed writes and its commit
//!   fail with [`OutputError::Cancelled`]; the set is then dropped and its temporaries removed. A
//!   CLI flips the token from a SIGINT/SIGTERM handler (its `Arc<AtomicBool>`, [`CancelToken::flag`]).
//! - **Names are never paths**: [`validate_name`].
//!
//! ```
//! use neurotrack::output::{Command, OutputDir};
//! let tmp = tempfile::tempdir().unwrap();
//! let out = tmp.path().join("run-1");
//! let dir = OutputDir::prepare(&out, Command::Run, false).unwrap(); // before simulating
//! let mut set = dir.set();
//! let mut csv = set.stream("timeseries.csv").unwrap();
//! use std::io::Write;
//! writeln!(csv, "t,x").unwrap(); // row by row while the run goes
//! set.add(csv).unwrap();
//! set.write("metrics.json", b"{}\n").unwrap();
//! let manifest = set.commit().unwrap();
//! assert_eq!(manifest.files.len(), 2);
//! neurotrack::output::verify(&out).unwrap();
//! ```

mod compat;
mod dir;
mod manifest;
mod name;
mod set;

pub use compat::{json_bytes, series_csv, write_run, write_run_into, write_series_csv, CSV_HEADER};
pub use dir::{foreign_entries, OutputDir};
pub use manifest::{verify, Manifest, ManifestEntry};
pub use name::{
    printable, printable_text, validate_name, MAX_ECHO_LINE, MAX_ECHO_LINES, MAX_NAME_LEN,
};
pub use set::{CancelToken, OutputSet, StreamedFile};

use std::path::PathBuf;

/// The manifest neurotrack writes last into every output folder.
pub const MANIFEST_NAME: &str = "neurotrack-manifest.json";
/// The lock file of an output folder (advisory, exclusive, held while writing).
pub const LOCK_NAME: &str = ".neurotrack.lock";
/// The prefix of every temporary file neurotrack creates in an output folder.
pub const TMP_PREFIX: &str = ".neurotrack-tmp-";
/// The marker file older versions wrote into `paper` and `compare` folders.
pub const LEGACY_MARKER: &str = ".neurotrack-output";

/// The files neurotrack writes under fixed names (any command).
pub const OUTPUT_FILES: &[&str] = &[
    "timeseries.csv",
    "metrics.json",
    "metrics.md",
    "runs.csv",
    "summary.json",
    "summary.md",
    "sweep.json",
    "report.html",
    "verdicts.json",
    "verdicts.md",
    "search.csv",
    "falsify.json",
    "worst.toml",
];

/// Whether `name` is a file name neurotrack writes: one of [`OUTPUT_FILES`], or a figure
/// `fig*.svg`, `fig*.png`, `compare_*.svg`, `compare_*.png`, `robot_check_*.svg`,
/// `robot_check_*.png`.
pub fn is_output_name(name: &str) -> bool {
    OUTPUT_FILES.contains(&name)
        || ((name.starts_with("fig")
            || name.starts_with("compare_")
            || name.starts_with("robot_check_")
            || name.starts_with("falsify_"))
            && (name.ends_with(".svg") || name.ends_with(".png"))
            && !name.contains(['/', '\\']))
        || (name.starts_with("worst_") && name.ends_with(".toml") && !name.contains(['/', '\\']))
}

/// Whether `name` is a temporary of neurotrack's: [`TMP_PREFIX`]`*`, or the names older versions
/// used, `.NAME.<digits>.tmp` and `.NAME.tmp-<digits>-<digits>` for an output name `NAME`.
pub fn is_temporary_name(name: &str) -> bool {
    if name.starts_with(TMP_PREFIX) {
        return true;
    }
    let Some(rest) = name.strip_prefix('.') else {
        return false;
    };
    let digits = |s: &str| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit());
    if let Some(stem) = rest.strip_suffix(".tmp") {
        if let Some((base, pid)) = stem.rsplit_once('.') {
            if digits(pid) && is_output_name(base) {
                return true;
            }
        }
    }
    if let Some((base, tail)) = rest.rsplit_once(".tmp-") {
        if let Some((a, b)) = tail.split_once('-') {
            return digits(a) && digits(b) && is_output_name(base);
        }
    }
    false
}

/// The command that writes an output folder (recorded in its manifest).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Command {
    /// `neurotrack run`.
    Run,
    /// `neurotrack paper`.
    Paper,
    /// `neurotrack compare`.
    Compare,
    /// `neurotrack sweep`.
    Sweep,
    /// `neurotrack merge`.
    Merge,
    /// `neurotrack robot-check`.
    RobotCheck,
    /// `neurotrack falsify`.
    Falsify,
}

impl Command {
    /// The subcommand's name.
    pub fn as_str(self) -> &'static str {
        match self {
            Command::Run => "run",
            Command::Paper => "paper",
            Command::Compare => "compare",
            Command::Sweep => "sweep",
            Command::Merge => "merge",
            Command::RobotCheck => "robot-check",
            Command::Falsify => "falsify",
        }
    }
}

/// The commands that write a file named `name` (empty for a name neurotrack does not write).
/// `sweep` and `merge` write the same set, so either takes over the other's folder.
pub(crate) fn writers_of(name: &str) -> &'static [Command] {
    use Command::*;
    match name {
        "timeseries.csv" => &[Run],
        "metrics.json" => &[Run, Paper, Compare],
        "metrics.md" => &[Paper, Compare],
        "report.html" => &[Paper, RobotCheck, Falsify],
        "search.csv" | "falsify.json" | "worst.toml" => &[Falsify],
        n if is_output_name(n) && (n.starts_with("falsify_") || n.starts_with("worst_")) => {
            &[Falsify]
        }
        "verdicts.json" | "verdicts.md" => &[RobotCheck],
        "runs.csv" | "summary.json" | "summary.md" | "sweep.json" => &[Sweep, Merge],
        n if is_output_name(n) && n.starts_with("compare_") => &[Compare],
        n if is_output_name(n) && n.starts_with("robot_check_") => &[RobotCheck],
        n if is_output_name(n) => &[Paper],
        _ => &[],
    }
}

impl Command {
    /// Whether `self` may write into a folder that `owner` wrote without `--force`: the same
    /// command, or `sweep` and `merge` (which write the same set).
    pub fn may_take_over(self, owner: Command) -> bool {
        use Command::*;
        self == owner || matches!((self, owner), (Sweep, Merge) | (Merge, Sweep))
    }
}

impl std::fmt::Display for Command {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Why an output folder cannot be written.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// The target (or an ancestor of it) exists and is not a folder.
    #[error("{}: exists and is not a folder", path.display())]
    NotADirectory {
        /// The offending path.
        path: PathBuf,
    },
    /// The folder holds files neurotrack did not write.
    #[error(
        "{}: holds files not written by neurotrack ({}); choose another output folder or pass --force to write into it anyway",
        dir.display(), entries.join(", ")
    )]
    Foreign {
        /// The folder.
        dir: PathBuf,
        /// The first few foreign entries (names escaped).
        entries: Vec<String>,
    },
    /// The folder holds the output of another command, which this one does not take over.
    #[error(
        "{}: holds the output of `neurotrack {owner}` ({reason}); `neurotrack {command}` does not replace another command's results: choose another output folder or pass --force to write into it anyway",
        dir.display()
    )]
    OwnedByAnother {
        /// The folder.
        dir: PathBuf,
        /// The command that wrote it.
        owner: Command,
        /// The command that was asked to write it.
        command: Command,
        /// How the owner is known (its manifest, or a file only that command writes).
        reason: String,
    },
    /// Another neurotrack process is writing into the folder.
    #[error("{}: another neurotrack process is writing into this folder (its lock {} is held); wait for it or choose another output folder", dir.display(), LOCK_NAME)]
    Locked {
        /// The folder.
        dir: PathBuf,
    },
    /// A final name of the set is a folder.
    #[error("{}: is a folder, so the file of that name cannot be written; nothing was replaced", path.display())]
    FinalIsDirectory {
        /// The path.
        path: PathBuf,
    },
    /// A file name is not acceptable (see [`validate_name`]).
    #[error("invalid configuration: `{field}` = \"{name}\": {rule}")]
    InvalidName {
        /// The configuration field (or `file name` for a set's file).
        field: String,
        /// The name, with control characters escaped.
        name: String,
        /// The rule it breaks.
        rule: String,
    },
    /// The set does not match its manifest (see [`verify`]).
    #[error("{}: incomplete output set: {reason}", dir.display())]
    Incomplete {
        /// The folder.
        dir: PathBuf,
        /// What does not match.
        reason: String,
    },
    /// The write was cancelled (e.g. SIGINT); the temporaries were removed.
    #[error("cancelled; the output folder keeps its previous files")]
    Cancelled,
    /// An I/O error on `path`.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The error.
        #[source]
        source: std::io::Error,
    },
}

impl OutputError {
    fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        OutputError::Io {
            path: path.into(),
            source,
        }
    }
}

impl From<OutputError> for crate::Error {
    fn from(e: OutputError) -> Self {
        // `Error::Io` prints `path: message`; the message is the rest of this error's text.
        let io = |path: &std::path::Path, e: &OutputError| {
            let msg = e.to_string();
            let prefix = format!("{}: ", path.display());
            let rest = msg.strip_prefix(&prefix).unwrap_or(&msg).to_string();
            crate::Error::io(path, rest)
        };
        match e {
            OutputError::InvalidName { field, name, rule } => {
                crate::Error::config(field, format!("\"{name}\": {rule}"))
            }
            OutputError::NotADirectory { ref path }
            | OutputError::FinalIsDirectory { ref path }
            | OutputError::Io { ref path, .. } => io(path, &e),
            OutputError::Foreign { ref dir, .. }
            | OutputError::Locked { ref dir }
            | OutputError::OwnedByAnother { ref dir, .. }
            | OutputError::Incomplete { ref dir, .. } => io(dir, &e),
            OutputError::Cancelled => crate::Error::Cancelled,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn output_and_temporary_names() {
        for n in OUTPUT_FILES {
            assert!(is_output_name(n));
        }
        for n in ["fig2_identification.svg", "fig5_xy.png", "compare_xy.svg"] {
            assert!(is_output_name(n), "{n}");
        }
        for n in [
            "notes.txt",
            "fig.txt",
            "figure",
            "compare.svg",
            "x/fig1.svg",
        ] {
            assert!(!is_output_name(n), "{n}");
        }
        for n in [
            ".neurotrack-tmp-abc123",
            ".metrics.json.4242.tmp",
            ".fig5_xy.svg.tmp-12-0",
        ] {
            assert!(is_temporary_name(n), "{n}");
        }
        for n in [
            ".notes.txt.12.tmp",
            ".metrics.json.x.tmp",
            "metrics.json",
            ".bashrc",
        ] {
            assert!(!is_temporary_name(n), "{n}");
        }
    }
}
