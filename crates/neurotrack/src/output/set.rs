//! A set of files written together: temporaries first, then one commit.

use super::dir::OutputDir;
use super::manifest::{hex, Manifest, ManifestEntry, MANIFEST_FORMAT};
use super::{validate_name, OutputError, LEGACY_MARKER, LOCK_NAME, MANIFEST_NAME, TMP_PREFIX};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use tempfile::{NamedTempFile, TempPath};

/// A shared cancellation flag: a CLI flips it from a signal handler (SIGINT/SIGTERM) and the
/// library checks it. Cloning shares the flag.
#[derive(Clone, Debug, Default)]
pub struct CancelToken(Arc<AtomicBool>);

impl CancelToken {
    /// A token that is not cancelled.
    pub fn new() -> Self {
        Self::default()
    }

    /// A token over an existing flag (e.g. one registered with `signal_hook::flag::register`).
    pub fn from_flag(flag: Arc<AtomicBool>) -> Self {
        Self(flag)
    }

    /// The flag itself, for a signal handler to set.
    pub fn flag(&self) -> Arc<AtomicBool> {
        Arc::clone(&self.0)
    }

    /// Request cancellation.
    pub fn cancel(&self) {
        self.0.store(true, Ordering::SeqCst);
    }

    /// Whether cancellation was requested.
    pub fn is_cancelled(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }
}

/// The error a [`StreamedFile`] returns from `write` once its token is cancelled.
#[derive(Debug)]
struct CancelledIo;

impl std::fmt::Display for CancelledIo {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("cancelled")
    }
}

impl std::error::Error for CancelledIo {}

/// Whether `e` is (or wraps, e.g. inside a `csv::Error`) the cancellation of a [`StreamedFile`].
fn is_cancel(e: &std::io::Error) -> bool {
    match e.get_ref() {
        Some(inner) if inner.is::<CancelledIo>() => true,
        Some(inner) => inner
            .downcast_ref::<csv::Error>()
            .is_some_and(|c| matches!(c.kind(), csv::ErrorKind::Io(io) if is_cancel(io))),
        None => false,
    }
}

/// A fresh temporary in `dir` (`O_CREAT | O_EXCL`, random name after [`TMP_PREFIX`]) created with
/// mode 0666 less the process's umask, as other tools create their files (tempfile's own default
/// is 0600 whatever the umask).
pub(super) fn temporary_in(dir: &Path) -> std::io::Result<NamedTempFile> {
    let mut b = tempfile::Builder::new();
    b.prefix(TMP_PREFIX);
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        b.permissions(std::fs::Permissions::from_mode(0o666));
    }
    b.tempfile_in(dir)
}

/// A temporary file that counts and checksums what goes through it.
struct Hashing {
    file: NamedTempFile,
    crc: crc32fast::Hasher,
    bytes: u64,
}

impl Write for Hashing {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let n = self.file.write(buf)?;
        self.crc.update(&buf[..n]);
        self.bytes += n as u64;
        Ok(n)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.file.flush()
    }
}

/// One file of a set being written (streamed) to its temporary, e.g. `timeseries.csv` row by row
/// while a run goes. Nothing appears under its final name until the set commits; dropping it
/// deletes the temporary. Hand it back with [`OutputSet::add`].
pub struct StreamedFile {
    name: String,
    dir: PathBuf,
    w: BufWriter<Hashing>,
    cancel: Option<CancelToken>,
}

impl std::fmt::Debug for StreamedFile {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("StreamedFile")
            .field("name", &self.name)
            .field("temporary", &self.w.get_ref().file.path())
            .finish()
    }
}

impl StreamedFile {
    /// The final name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Bytes written so far (including what is still buffered).
    pub fn bytes_written(&self) -> u64 {
        self.w.get_ref().bytes + self.w.buffer().len() as u64
    }

    fn check(&self) -> std::io::Result<()> {
        match &self.cancel {
            Some(c) if c.is_cancelled() => Err(std::io::Error::other(CancelledIo)),
            _ => Ok(()),
        }
    }

    /// Flush, sync and close the temporary.
    fn finish(self) -> Result<Staged, OutputError> {
        let path = self.dir.join(&self.name);
        let err = |e: std::io::Error| {
            if is_cancel(&e) {
                OutputError::Cancelled
            } else {
                OutputError::io(&path, e)
            }
        };
        self.check().map_err(err)?;
        let h = self.w.into_inner().map_err(|e| err(e.into_error()))?;
        h.file.as_file().sync_all().map_err(err)?;
        Ok(Staged {
            name: self.name,
            bytes: h.bytes,
            crc32: h.crc.finalize(),
            temp: h.file.into_temp_path(),
        })
    }
}

impl Write for StreamedFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.check()?;
        self.w.write(buf)
    }
    fn write_all(&mut self, buf: &[u8]) -> std::io::Result<()> {
        self.check()?;
        self.w.write_all(buf)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.w.flush()
    }
}

/// A file written and synced to its temporary, waiting for the commit.
struct Staged {
    name: String,
    bytes: u64,
    crc32: u32,
    temp: TempPath,
}

impl OutputDir {
    /// A new, empty set of files to be written into this folder together.
    pub fn set(&self) -> OutputSet<'_> {
        OutputSet::new(self)
    }
}

/// Files to appear together in an [`OutputDir`] (see the [module docs](super) for the order of
/// the commit and the invariant). Dropping an uncommitted set deletes its temporaries and leaves
/// the folder as it was.
pub struct OutputSet<'d> {
    dir: &'d OutputDir,
    staged: Vec<Staged>,
    cancel: Option<CancelToken>,
    #[cfg(test)]
    pub(super) fail_after_renames: Option<usize>,
}

impl std::fmt::Debug for OutputSet<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let names: Vec<&str> = self.staged.iter().map(|s| s.name.as_str()).collect();
        f.debug_struct("OutputSet")
            .field("dir", &self.dir.path())
            .field("files", &names)
            .finish()
    }
}

impl<'d> OutputSet<'d> {
    pub(super) fn new(dir: &'d OutputDir) -> Self {
        Self {
            dir,
            staged: Vec::new(),
            cancel: None,
            #[cfg(test)]
            fail_after_renames: None,
        }
    }

    /// Make streamed writes and the commit fail with [`OutputError::Cancelled`] once `token` is
    /// cancelled (streams opened after this call).
    pub fn cancel_on(&mut self, token: CancelToken) -> &mut Self {
        self.cancel = Some(token);
        self
    }

    fn check_name(&self, name: &str) -> Result<(), OutputError> {
        validate_name("file name", name)?;
        let reserved = [MANIFEST_NAME, LOCK_NAME, LEGACY_MARKER];
        let rule = if reserved.contains(&name) || name.starts_with(TMP_PREFIX) {
            Some("is reserved for neurotrack's own bookkeeping")
        } else if self.staged.iter().any(|s| s.name == name) {
            Some("is already part of this set")
        } else {
            None
        };
        match rule {
            Some(rule) => Err(OutputError::InvalidName {
                field: "file name".into(),
                name: name.into(),
                rule: rule.into(),
            }),
            None => Ok(()),
        }
    }

    /// Open the file `name` of the set for streaming: a fresh temporary in the folder (created
    /// with `O_EXCL` under a random name; never an existing path or link).
    pub fn stream(&self, name: &str) -> Result<StreamedFile, OutputError> {
        self.check_name(name)?;
        self.open(name)
    }

    /// A fresh temporary for the final `name` (no name checks).
    fn open(&self, name: &str) -> Result<StreamedFile, OutputError> {
        let file =
            temporary_in(self.dir.path()).map_err(|e| OutputError::io(self.dir.path(), e))?;
        Ok(StreamedFile {
            name: name.to_string(),
            dir: self.dir.path().to_path_buf(),
            w: BufWriter::with_capacity(
                1 << 16,
                Hashing {
                    file,
                    crc: crc32fast::Hasher::new(),
                    bytes: 0,
                },
            ),
            cancel: self.cancel.clone(),
        })
    }

    /// Add a streamed file to the set: flushed and synced; an error (or a cancellation) drops it
    /// and its temporary.
    pub fn add(&mut self, file: StreamedFile) -> Result<(), OutputError> {
        if self.staged.iter().any(|s| s.name == file.name) {
            return self.check_name(&file.name);
        }
        let staged = file.finish()?;
        self.staged.push(staged);
        Ok(())
    }

    /// Write the file `name` of the set through `fill` (into its temporary).
    pub fn write_with(
        &mut self,
        name: &str,
        fill: impl FnOnce(&mut StreamedFile) -> std::io::Result<()>,
    ) -> Result<(), OutputError> {
        let mut f = self.stream(name)?;
        if let Err(e) = fill(&mut f) {
            let cancelled = self.cancel.as_ref().is_some_and(CancelToken::is_cancelled);
            return Err(if cancelled || is_cancel(&e) {
                OutputError::Cancelled
            } else {
                OutputError::io(self.dir.path().join(name), e)
            });
        }
        self.add(f)
    }

    /// Write the file `name` of the set with contents `bytes` (into its temporary).
    pub fn write(&mut self, name: &str, bytes: &[u8]) -> Result<(), OutputError> {
        self.write_with(name, |w| w.write_all(bytes))
    }

    /// The names of the files in the set so far.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.staged.iter().map(|s| s.name.as_str())
    }

    /// Put the set in place, manifest last, and return the manifest. On an error nothing under a
    /// final name has changed (the previous set, manifest included, is moved back) and the
    /// temporaries are deleted.
    pub fn commit(mut self) -> Result<Manifest, OutputError> {
        if self.cancel.as_ref().is_some_and(CancelToken::is_cancelled) {
            return Err(OutputError::Cancelled);
        }
        let dir = self.dir.path().to_path_buf();
        // (1) No final name may be a folder (a rename over it would fail half-way).
        for s in &self.staged {
            let path = dir.join(&s.name);
            if std::fs::symlink_metadata(&path).is_ok_and(|m| m.is_dir()) {
                return Err(OutputError::FinalIsDirectory { path });
            }
        }
        let manifest = Manifest {
            format: MANIFEST_FORMAT,
            command: self.dir.command(),
            version: env!("CARGO_PKG_VERSION").to_string(),
            files: self
                .staged
                .iter()
                .map(|s| ManifestEntry {
                    name: s.name.clone(),
                    bytes: s.bytes,
                    crc32: hex(s.crc32),
                })
                .collect(),
        };
        let mut manifest_bytes = serde_json::to_vec_pretty(&manifest).expect("serialisable");
        manifest_bytes.push(b'\n');
        let staged_manifest = {
            let mut f = self.open(MANIFEST_NAME)?;
            f.write_all(&manifest_bytes)
                .map_err(|e| OutputError::io(dir.join(MANIFEST_NAME), e))?;
            f.finish()?
        };
        let mut swap = Swap::new(&dir);
        #[cfg(test)]
        {
            swap.fail_after = self.fail_after_renames;
        }
        // (2) The old manifest goes first: from here on no manifest claims the old set. The old
        // set's files that the new one does not have go too (they would be stale).
        // (Another command's set, taken over with `force`, is not stale: its files are kept.)
        let old = Manifest::read(&dir)
            .ok()
            .flatten()
            .filter(|m| self.dir.command().may_take_over(m.command));
        swap.set_aside(MANIFEST_NAME)?;
        for f in old.iter().flat_map(|m| &m.files) {
            if !self.staged.iter().any(|s| s.name == f.name) {
                swap.set_aside(&f.name)?;
            }
        }
        // (3) Each new file replaces the old one (moved aside, not deleted).
        for s in std::mem::take(&mut self.staged) {
            swap.set_aside(&s.name)?;
            swap.put(s.temp, &s.name)?;
        }
        // (4) The manifest last.
        swap.put(staged_manifest.temp, MANIFEST_NAME)?;
        sync_dir(&dir).map_err(|e| OutputError::io(&dir, e))?;
        swap.done();
        self.dir.committed.store(true, Ordering::SeqCst);
        Ok(manifest)
    }
}

/// The renames of a commit, undone on drop unless [`Swap::done`].
struct Swap<'p> {
    dir: &'p Path,
    /// Old files moved aside: (final name, where it is now).
    aside: Vec<(String, TempPath)>,
    /// New files put in place (final names).
    placed: Vec<String>,
    finished: bool,
    renames: usize,
    #[cfg(test)]
    fail_after: Option<usize>,
}

impl<'p> Swap<'p> {
    fn new(dir: &'p Path) -> Self {
        Self {
            dir,
            aside: Vec::new(),
            placed: Vec::new(),
            finished: false,
            renames: 0,
            #[cfg(test)]
            fail_after: None,
        }
    }

    fn rename(&mut self, from: &Path, to: &Path) -> std::io::Result<()> {
        #[cfg(test)]
        {
            if self.fail_after.is_some_and(|n| self.renames >= n) {
                return Err(std::io::Error::other("injected rename failure"));
            }
        }
        self.renames += 1;
        std::fs::rename(from, to)
    }

    /// Move the current file `name` (if any) to a fresh temporary.
    fn set_aside(&mut self, name: &str) -> Result<(), OutputError> {
        let path = self.dir.join(name);
        match std::fs::symlink_metadata(&path) {
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
            Err(e) => return Err(OutputError::io(path, e)),
            Ok(_) => {}
        }
        let slot = tempfile::Builder::new()
            .prefix(TMP_PREFIX)
            .tempfile_in(self.dir)
            .map_err(|e| OutputError::io(self.dir, e))?
            .into_temp_path();
        self.rename(&path, &slot)
            .map_err(|e| OutputError::io(&path, e))?;
        self.aside.push((name.to_string(), slot));
        Ok(())
    }

    /// Rename the temporary `temp` to the final `name`.
    fn put(&mut self, temp: TempPath, name: &str) -> Result<(), OutputError> {
        let path = self.dir.join(name);
        self.rename(&temp, &path)
            .map_err(|e| OutputError::io(&path, e))?;
        // The temporary's path no longer exists; forget it without deleting anything.
        let _ = temp.keep();
        self.placed.push(name.to_string());
        Ok(())
    }

    fn done(mut self) {
        self.finished = true;
    }
}

impl Drop for Swap<'_> {
    fn drop(&mut self) {
        if self.finished {
            // The old files are deleted with their TempPaths.
            return;
        }
        for name in self.placed.drain(..).rev() {
            let _ = std::fs::remove_file(self.dir.join(name));
        }
        for (name, slot) in self.aside.drain(..).rev() {
            if std::fs::rename(&slot, self.dir.join(&name)).is_ok() {
                let _ = slot.keep();
            }
        }
        let _ = sync_dir(self.dir);
    }
}

fn sync_dir(dir: &Path) -> std::io::Result<()> {
    #[cfg(unix)]
    {
        std::fs::File::open(dir)?.sync_all()
    }
    #[cfg(not(unix))]
    {
        let _ = dir;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::super::{verify, Command, OutputDir, LOCK_NAME};
    use std::path::Path;

    fn listing(dir: &Path) -> Vec<(String, Vec<u8>)> {
        let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| {
                let e = e.unwrap();
                let n = e.file_name().to_string_lossy().into_owned();
                (n, std::fs::read(e.path()).unwrap())
            })
            .filter(|(n, _)| n != LOCK_NAME)
            .collect();
        v.sort();
        v
    }

    // A rename failing at any point of the commit moves everything back: the previous set, its
    // manifest included, is exactly as it was, and no temporary is left.
    #[test]
    fn a_failure_at_any_rename_rolls_back() {
        let root = tempfile::tempdir().unwrap();
        let out = root.path().join("out");
        {
            let dir = OutputDir::prepare(&out, Command::Sweep, false).unwrap();
            let mut set = dir.set();
            set.write("runs.csv", b"old runs\n").unwrap();
            set.write("sweep.json", b"{\"old\": 1}\n").unwrap();
            set.commit().unwrap();
        }
        let before = listing(&out);
        // Renames: manifest aside, (aside, put) per file, manifest put: 2 + 2 * 3 here.
        for fail_after in 0..7 {
            let dir = OutputDir::prepare(&out, Command::Sweep, false).unwrap();
            let mut set = dir.set();
            set.write("runs.csv", b"new runs\n").unwrap();
            set.write("sweep.json", b"{\"new\": 1}\n").unwrap();
            set.write("summary.md", b"# Sweep `new`\n").unwrap();
            set.fail_after_renames = Some(fail_after);
            assert!(set.commit().is_err(), "fail after {fail_after}");
            drop(dir);
            assert_eq!(listing(&out), before, "fail after {fail_after}");
            verify(&out).unwrap();
        }
        // Without a failure the new set replaces the old one; the old set's files that the new
        // one lacks are removed with it.
        let dir = OutputDir::prepare(&out, Command::Sweep, false).unwrap();
        let mut set = dir.set();
        set.write("runs.csv", b"new runs\n").unwrap();
        set.commit().unwrap();
        drop(dir);
        let after = listing(&out);
        let names: Vec<&str> = after.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(names, ["neurotrack-manifest.json", "runs.csv"]);
        assert_eq!(verify(&out).unwrap().files.len(), 1);
    }
}
