//! Preparing, locking and classifying an output folder.

use super::manifest::Manifest;
use super::{
    is_output_name, is_temporary_name, printable, writers_of, Command, OutputError, LEGACY_MARKER,
    LOCK_NAME, MANIFEST_NAME, TMP_PREFIX,
};
use std::fs::File;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

/// How many foreign entries an error names.
const MAX_LISTED: usize = 5;
/// How deep subfolders are inspected for being neurotrack output folders.
const MAX_DEPTH: usize = 4;
/// How many entries of a folder are inspected before it counts as foreign.
const MAX_ENTRIES: usize = 100_000;

/// An output folder, validated and locked for one writer (see the [module docs](super)).
///
/// Made by [`OutputDir::prepare`] before any expensive work; files are written through
/// [`OutputDir::set`]. The lock is released when this value is dropped. If `prepare` created the
/// folder and no set was committed, dropping removes the folder again (and the parents it created).
#[derive(Debug)]
pub struct OutputDir {
    path: PathBuf,
    command: Command,
    lock: Option<File>,
    /// The folder itself, open and locked (`flock`): removing the lock file's name does not
    /// release this lock.
    dir_lock: Option<File>,
    /// The topmost folder `prepare` created (removed on drop if nothing was committed).
    created: Option<PathBuf>,
    stale_removed: Vec<String>,
    pub(super) committed: AtomicBool,
}

impl OutputDir {
    /// Validate `path` as the output folder of `command`, create it if needed, lock it and remove
    /// stale temporaries. Call this before simulating, so that a bad `--out` costs nothing.
    ///
    /// Errors: [`OutputError::NotADirectory`] (the path or an ancestor is a file),
    /// [`OutputError::Foreign`] (the folder holds files neurotrack did not write and `force` is
    /// false), [`OutputError::Locked`] (another writer holds the folder), [`OutputError::Io`]
    /// (cannot create, lock or write; the folder is probed with a temporary file).
    pub fn prepare(path: &Path, command: Command, force: bool) -> Result<Self, OutputError> {
        let path = if path.as_os_str().is_empty() {
            Path::new(".")
        } else {
            path
        };
        let created = match std::fs::metadata(path) {
            Ok(m) if m.is_dir() => None,
            Ok(_) => {
                return Err(OutputError::NotADirectory {
                    path: path.to_path_buf(),
                })
            }
            Err(e)
                if matches!(
                    e.kind(),
                    std::io::ErrorKind::NotFound | std::io::ErrorKind::NotADirectory
                ) =>
            {
                Some(create_missing(path)?)
            }
            Err(e) => return Err(OutputError::io(path, e)),
        };
        let refuse_foreign = |path: &Path| -> Result<(), OutputError> {
            if force {
                return Ok(());
            }
            let foreign = foreign_entries(path)?;
            if !foreign.is_empty() {
                return Err(OutputError::Foreign {
                    dir: path.to_path_buf(),
                    entries: foreign,
                });
            }
            check_owner(path, command)
        };
        // Before touching anything: a refused folder is left exactly as it was.
        if created.is_none() {
            refuse_foreign(path)?;
        }
        let mut dir = OutputDir {
            path: path.to_path_buf(),
            command,
            lock: None,
            dir_lock: None,
            created,
            stale_removed: Vec::new(),
            committed: AtomicBool::new(false),
        };
        // Writable? (Probed with a fresh temporary: the lock file may exist already.)
        tempfile::Builder::new()
            .prefix(TMP_PREFIX)
            .tempfile_in(&dir.path)
            .map_err(|e| OutputError::io(&dir.path, e))?;
        dir.lock = Some(lock(&dir.path)?);
        dir.dir_lock = lock_dir(&dir.path)?;
        dir.stale_removed = remove_stale(&dir.path)?;
        // Again under the lock (another process may have written in between).
        refuse_foreign(&dir.path)?;
        Ok(dir)
    }

    /// The folder.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The command writing it.
    pub fn command(&self) -> Command {
        self.command
    }

    /// The stale temporaries `prepare` removed (names, escaped).
    pub fn stale_removed(&self) -> &[String] {
        &self.stale_removed
    }
}

impl Drop for OutputDir {
    fn drop(&mut self) {
        let Some(top) = self.created.take() else {
            return;
        };
        if self.committed.load(Ordering::SeqCst) {
            return;
        }
        // Remove what prepare created, only where nothing else appeared (remove_dir fails on a
        // non-empty folder).
        if let Some(lock) = self.lock.take() {
            let _ = std::fs::remove_file(self.path.join(LOCK_NAME));
            drop(lock);
        }
        drop(self.dir_lock.take());
        let mut p = self.path.clone();
        loop {
            if std::fs::remove_dir(&p).is_err() || p == top {
                break;
            }
            match p.parent() {
                Some(parent) => p = parent.to_path_buf(),
                None => break,
            }
        }
    }
}

/// Create `path` and its missing parents; returns the topmost folder created. An ancestor that
/// exists and is not a folder is reported as such.
fn create_missing(path: &Path) -> Result<PathBuf, OutputError> {
    let mut top = path.to_path_buf();
    let mut p = path;
    while let Some(parent) = p.parent().filter(|q| !q.as_os_str().is_empty()) {
        match std::fs::metadata(parent) {
            Ok(m) if m.is_dir() => break,
            Ok(_) => {
                return Err(OutputError::NotADirectory {
                    path: parent.to_path_buf(),
                })
            }
            Err(_) => {
                top = parent.to_path_buf();
                p = parent;
            }
        }
    }
    std::fs::create_dir_all(path).map_err(|e| OutputError::io(path, e))?;
    Ok(top)
}

/// Take the folder's lock: create [`LOCK_NAME`] with `O_EXCL` (a planted link is removed first,
/// never followed), or open the existing regular file; `try_lock` fails at once if another
/// process holds it. The file locked is checked to still be the one at the path.
fn lock(dir: &Path) -> Result<File, OutputError> {
    let path = dir.join(LOCK_NAME);
    let io = |e| OutputError::io(&path, e);
    let file = loop {
        match std::fs::symlink_metadata(&path) {
            Ok(m) if m.is_file() => match File::open(&path) {
                Ok(f) => break f,
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => continue,
                Err(e) => return Err(io(e)),
            },
            Ok(m) if m.file_type().is_symlink() => {
                std::fs::remove_file(&path).map_err(io)?;
            }
            Ok(_) => {
                return Err(io(std::io::Error::other(
                    "the lock file is not a regular file; remove it",
                )))
            }
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                match std::fs::OpenOptions::new()
                    .write(true)
                    .create_new(true)
                    .open(&path)
                {
                    Ok(f) => break f,
                    Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
                    Err(e) => return Err(io(e)),
                }
            }
            Err(e) => return Err(io(e)),
        }
    };
    match file.try_lock() {
        Ok(()) => {}
        Err(std::fs::TryLockError::WouldBlock) => {
            return Err(OutputError::Locked {
                dir: dir.to_path_buf(),
            })
        }
        Err(std::fs::TryLockError::Error(e)) => return Err(io(e)),
    }
    if !same_file(&file, &path) {
        // The lock file was replaced between open and lock: someone else is at work here.
        return Err(OutputError::Locked {
            dir: dir.to_path_buf(),
        });
    }
    Ok(file)
}

/// Lock the folder itself: `flock` on an open descriptor of the folder, which no removal or
/// replacement of a name inside it releases (the lock file's lock alone is lost when its name is
/// removed and a second writer creates a new one). Held until the returned file is closed.
#[cfg(unix)]
fn lock_dir(dir: &Path) -> Result<Option<File>, OutputError> {
    let f = File::open(dir).map_err(|e| OutputError::io(dir, e))?;
    match f.try_lock() {
        Ok(()) => Ok(Some(f)),
        Err(std::fs::TryLockError::WouldBlock) => Err(OutputError::Locked {
            dir: dir.to_path_buf(),
        }),
        Err(std::fs::TryLockError::Error(e)) => Err(OutputError::io(dir, e)),
    }
}

/// Elsewhere a folder cannot be opened as a file: the lock file's lock is the only one.
#[cfg(not(unix))]
fn lock_dir(_dir: &Path) -> Result<Option<File>, OutputError> {
    Ok(None)
}

/// Refuse a folder that another command wrote ([`OutputError::OwnedByAnother`]): the command in
/// its manifest, or, without a manifest, a file of neurotrack's that `command` never writes
/// (e.g. `report.html` of `paper` for `run`). `sweep` and `merge` share their folders.
fn check_owner(dir: &Path, command: Command) -> Result<(), OutputError> {
    let refuse = |owner: Command, reason: String| OutputError::OwnedByAnother {
        dir: dir.to_path_buf(),
        owner,
        command,
        reason,
    };
    if let Some(m) = Manifest::read(dir).ok().flatten() {
        if !command.may_take_over(m.command) {
            return Err(refuse(m.command, format!("its {MANIFEST_NAME} says so")));
        }
        return Ok(());
    }
    for (i, entry) in std::fs::read_dir(dir)
        .map_err(|e| OutputError::io(dir, e))?
        .enumerate()
    {
        if i >= MAX_ENTRIES {
            break;
        }
        let entry = entry.map_err(|e| OutputError::io(dir, e))?;
        let name = entry.file_name();
        let Some(name) = name.to_str() else { continue };
        let writers = writers_of(name);
        if writers.is_empty() || !entry.file_type().is_ok_and(|t| t.is_file()) {
            continue;
        }
        if !writers.iter().any(|w| command.may_take_over(*w)) {
            return Err(refuse(
                writers[0],
                format!(
                    "it holds {}, which `neurotrack {command}` does not write",
                    printable(name)
                ),
            ));
        }
    }
    Ok(())
}

#[cfg(unix)]
fn same_file(file: &File, path: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (file.metadata(), std::fs::symlink_metadata(path)) {
        (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
        _ => false,
    }
}

#[cfg(not(unix))]
fn same_file(_file: &File, path: &Path) -> bool {
    std::fs::symlink_metadata(path).is_ok_and(|m| m.is_file())
}

/// Remove every temporary of neurotrack's in `dir` (the caller holds the lock). Returns the names.
fn remove_stale(dir: &Path) -> Result<Vec<String>, OutputError> {
    let mut removed = Vec::new();
    for entry in std::fs::read_dir(dir).map_err(|e| OutputError::io(dir, e))? {
        let entry = entry.map_err(|e| OutputError::io(dir, e))?;
        let name = entry.file_name();
        let Some(name) = name.to_str() else { continue };
        if !is_temporary_name(name) {
            continue;
        }
        let path = entry.path();
        // A temporary is a file (or a planted link, which is removed, never followed).
        let is_dir = std::fs::symlink_metadata(&path).is_ok_and(|m| m.is_dir());
        if !is_dir && std::fs::remove_file(&path).is_ok() {
            removed.push(printable(name));
        }
    }
    Ok(removed)
}

/// The entries of `dir` that neurotrack did not write (see the [module docs](super)), escaped;
/// at most a few are listed, followed by `...` if there are more. Empty: the folder is
/// neurotrack's own (or empty).
pub fn foreign_entries(dir: &Path) -> Result<Vec<String>, OutputError> {
    let mut foreign = Vec::new();
    classify(dir, MAX_DEPTH, &mut foreign)?;
    if foreign.len() > MAX_LISTED {
        foreign.truncate(MAX_LISTED);
        foreign.push("...".into());
    }
    Ok(foreign)
}

/// Push the foreign entries of `dir` (up to `MAX_LISTED + 1`); returns whether `dir` holds at
/// least one file of neurotrack's.
fn classify(dir: &Path, depth: usize, foreign: &mut Vec<String>) -> Result<bool, OutputError> {
    let manifest = Manifest::read(dir).ok().flatten();
    let marked = manifest.is_some() || dir.join(LEGACY_MARKER).is_file();
    let mut any_ours = marked;
    let prefix = |name: &str| {
        if depth == MAX_DEPTH {
            printable(name)
        } else {
            format!(
                "{}/{}",
                printable(&dir.file_name().unwrap_or_default().to_string_lossy()),
                printable(name)
            )
        }
    };
    for (i, entry) in std::fs::read_dir(dir)
        .map_err(|e| OutputError::io(dir, e))?
        .enumerate()
    {
        if foreign.len() > MAX_LISTED {
            break;
        }
        let entry = entry.map_err(|e| OutputError::io(dir, e))?;
        let os_name = entry.file_name();
        let Some(name) = os_name.to_str() else {
            foreign.push(printable(&os_name.to_string_lossy()));
            continue;
        };
        if i >= MAX_ENTRIES {
            foreign.push(format!("more than {MAX_ENTRIES} entries"));
            break;
        }
        let path = entry.path();
        let meta = std::fs::symlink_metadata(&path).map_err(|e| OutputError::io(&path, e))?;
        if meta.is_dir() {
            let mut inner = Vec::new();
            let ours = depth > 0 && classify(&path, depth - 1, &mut inner)?;
            if !ours || !inner.is_empty() {
                foreign.push(prefix(name) + "/");
            } else {
                any_ours = true;
            }
            continue;
        }
        // A link is never ours (neurotrack writes regular files) unless it sits at a name of
        // neurotrack's bookkeeping, where it is removed or replaced without being followed.
        let bookkeeping = name == LOCK_NAME || is_temporary_name(name);
        let own = bookkeeping
            || (meta.is_file()
                && (name == MANIFEST_NAME
                    || name == LEGACY_MARKER
                    || manifest.as_ref().is_some_and(|m| m.lists(name))
                    || (is_output_name(name) && (marked || looks_like_ours(&path, name)))));
        if own {
            any_ours |= !bookkeeping;
        } else {
            foreign.push(prefix(name));
        }
    }
    Ok(any_ours)
}

/// The largest JSON file parsed to tell whether neurotrack wrote it (its own are a few kB).
const MAX_JSON_SNIFF_BYTES: u64 = 1 << 20;

/// Whether the JSON file `name` at `path` is an object with every top-level key neurotrack
/// writes into a file of that name (a user's `{"name": "mine"}` is not, whatever its first key).
fn json_looks_like_ours(path: &Path, name: &str) -> bool {
    let shapes: &[&[&str]] = match name {
        "metrics.json" => &[
            &["preset", "controller", "duration_s", "dt", "status"],
            &["scenario", "runs"],
        ],
        "summary.json" => &[&[
            "sweep",
            "kind",
            "samples_total",
            "controllers",
            "per_controller",
        ]],
        "sweep.json" => &[&[
            "format",
            "name",
            "kind",
            "samples_total",
            "controllers",
            "shard",
            "runs",
        ]],
        _ => return false,
    };
    let Ok(bytes) = crate::limits::read_input_file(path, MAX_JSON_SNIFF_BYTES, "a JSON output")
    else {
        return false;
    };
    let Ok(serde_json::Value::Object(map)) = serde_json::from_slice::<serde_json::Value>(&bytes)
    else {
        return false;
    };
    shapes
        .iter()
        .any(|keys| keys.iter().all(|k| map.contains_key(*k)))
}

/// For a folder written before manifests existed: whether the file `name` starts the way
/// neurotrack writes that file (so a user's own `metrics.json` is not mistaken for ours).
fn looks_like_ours(path: &Path, name: &str) -> bool {
    let mut head = [0u8; 512];
    let n = match std::fs::File::open(path).and_then(|f| {
        let mut n = 0;
        let mut f = f.take(head.len() as u64);
        loop {
            match f.read(&mut head[n..])? {
                0 => break,
                k => n += k,
            }
        }
        Ok(n)
    }) {
        Ok(n) => n,
        Err(_) => return false,
    };
    let raw = &head[..n];
    let head = String::from_utf8_lossy(raw);
    let ext = name.rsplit('.').next().unwrap_or("");
    match (name, ext) {
        ("timeseries.csv", _) => head.starts_with("t,x,y,theta,x_d,y_d,theta_d,"),
        ("runs.csv", _) => head.starts_with("sample,controller,"),
        ("report.html", _) => head.starts_with("<!DOCTYPE html>") && head.contains("neurotrack"),
        (_, "md") => head.starts_with("# neurotrack") || head.starts_with("# Sweep `"),
        (_, "json") => json_looks_like_ours(path, name),
        (_, "svg") => head.starts_with("<svg") || head.starts_with("<?xml"),
        (_, "png") => raw.starts_with(b"\x89PNG\r\n\x1a\n"),
        _ => false,
    }
}
