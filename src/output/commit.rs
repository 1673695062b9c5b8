//! The commit protocol: a table is written under a hidden temporary name
//! (`.NAME.PID.tmp`) beside its target, fsynced, renamed over the target and
//! the directory fsynced. A failed or interrupted write never leaves a file
//! that looks complete: the temporary file is removed when dropped unrenamed,
//! and by [`remove_temp_files_on_signals`]'s thread on SIGINT, SIGTERM or
//! SIGHUP. What a `kill -9` leaves behind, the next run into the same
//! directory removes ([`TempFile::create`]).
//!
//! Every live temporary file is in a registry. Creating, renaming and
//! removing one happen under the registry's lock, and the signal thread keeps
//! the lock from the moment it removes the files until the process exits: no
//! temporary file is created or committed after it looked.

use std::ffi::OsStr;
use std::fs::File;
use std::io::IsTerminal;
use std::os::fd::AsRawFd;
use std::os::unix::ffi::OsStrExt;
use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard, PoisonError};

use super::SinkError;
use super::direct::OutputFile;

/// The temporary files of this process not yet renamed or removed.
static LIVE: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// The registry, also after a panic elsewhere (the list stays valid: every
/// change to it is a single push or retain).
fn live() -> MutexGuard<'static, Vec<PathBuf>> {
    LIVE.lock().unwrap_or_else(PoisonError::into_inner)
}

/// A hidden temporary file beside its target, removed when dropped unless
/// [`commit_all`] renamed it into place.
#[derive(Debug)]
pub struct TempFile {
    path: PathBuf,
    target: PathBuf,
    armed: bool,
    /// A second descriptor holding an advisory lock on the file while it is
    /// written, so that a run on another machine sharing the directory (whose
    /// PID means nothing here) does not take it for a stale one.
    _lock: Option<File>,
}

impl TempFile {
    /// Creates `.name.pid.tmp` beside `target`, after removing the stale
    /// temporary files of `target` left by runs that are gone.
    pub fn create(target: &Path) -> Result<(TempFile, File), SinkError> {
        Self::create_with(target, |p| File::create(p))
    }

    /// Creates `.name.pid.tmp` beside `target` as an [`OutputFile`], with
    /// `direct` I/O where the file system allows it (stale files removed as
    /// by [`TempFile::create`]).
    pub fn create_output(target: &Path, direct: bool) -> Result<(TempFile, OutputFile), SinkError> {
        Self::create_with(target, |p| OutputFile::with_mode(p, direct))
    }

    fn create_with<F>(
        target: &Path,
        open: impl FnOnce(&Path) -> std::io::Result<F>,
    ) -> Result<(TempFile, F), SinkError> {
        remove_stale(target);
        let path = temp_path(target);
        let mut live = live();
        let file = open(&path).map_err(SinkError::Create)?;
        live.push(path.clone());
        let lock = File::open(&path).ok().filter(try_lock);
        drop(live);
        let temp = TempFile {
            path,
            target: target.to_owned(),
            armed: true,
            _lock: lock,
        };
        Ok((temp, file))
    }

    /// Fsyncs `file` (this temporary file), renames it over the target and
    /// fsyncs the directory, so the target is either the old file or the new
    /// complete one, before and after a crash.
    #[cfg(test)]
    pub fn commit(self, file: File) -> Result<PathBuf, SinkError> {
        let mut paths = commit_all(vec![self.seal(file)?])?;
        Ok(paths.remove(0))
    }

    /// Fsyncs and closes `file` (this temporary file): complete on disk, not
    /// yet under the target name. Commit it with [`commit_all`].
    pub fn seal(self, file: File) -> Result<Sealed, SinkError> {
        file.sync_all()?;
        drop(file);
        Ok(Sealed(self))
    }
}

impl Drop for TempFile {
    fn drop(&mut self) {
        if self.armed {
            let mut live = live();
            let _ = std::fs::remove_file(&self.path);
            live.retain(|p| p != &self.path);
        }
    }
}

/// A complete, fsynced temporary file waiting for its rename; removed when
/// dropped uncommitted.
#[derive(Debug)]
pub struct Sealed(TempFile);

impl Sealed {
    /// The name it will have once committed.
    #[cfg(test)]
    pub fn target(&self) -> &Path {
        &self.0.target
    }
}

/// Renames each sealed file over its target, one after the other under the
/// registry's lock (so that a signal finds either all of them still
/// temporary or all of them committed), then fsyncs their directories.
/// Returns the targets, in order.
pub fn commit_all(mut files: Vec<Sealed>) -> Result<Vec<PathBuf>, SinkError> {
    let mut targets = Vec::with_capacity(files.len());
    let mut failed = None;
    let mut live = live();
    for sealed in &mut files {
        let temp = &mut sealed.0;
        if let Err(e) = std::fs::rename(&temp.path, &temp.target) {
            failed = Some(SinkError::Io(e));
            break;
        }
        temp.armed = false;
        live.retain(|p| p != &temp.path);
        targets.push(temp.target.clone());
    }
    drop(live);
    // Only now, without the lock (which dropping takes): the files not
    // renamed are removed.
    drop(files);
    if let Some(e) = failed {
        return Err(e);
    }
    for target in &targets {
        File::open(parent_dir(target)).and_then(|d| d.sync_all())?;
    }
    Ok(targets)
}

#[cfg(feature = "cli")]
/// Why [`write_through`] failed: the file system refused the file (or the
/// target exists), or the writer did.
#[derive(Debug)]
pub(crate) enum WriteThroughError<E> {
    /// Creating, syncing or renaming the file failed; `AlreadyExists` when
    /// the target exists and may not be replaced.
    Io(std::io::Error),
    /// The writer's own error.
    Write(E),
}

#[cfg(feature = "cli")]
/// Makes `target` with `write`, which writes a hidden temporary file beside
/// it (`.name.pid.tmp.ext`, keeping the extension for writers that go by
/// it): once `write` succeeds the file is fsynced and renamed into place, so
/// `target` is never seen half written; on failure, or a signal, it is
/// removed. An existing `target` is refused unless `overwrite`.
pub(crate) fn write_through<E>(
    target: &Path,
    overwrite: bool,
    write: impl FnOnce(&Path) -> Result<(), E>,
) -> Result<(), WriteThroughError<E>> {
    use WriteThroughError::{Io, Write};
    if !overwrite && std::fs::symlink_metadata(target).is_ok() {
        return Err(Io(std::io::ErrorKind::AlreadyExists.into()));
    }
    let mut path = temp_path(target).into_os_string();
    if let Some(ext) = target.extension() {
        path.push(".");
        path.push(ext);
    }
    let path = PathBuf::from(path);
    let mut registry = live();
    // Created here, so that a directory that is missing or not writable is
    // told by the file system in its own words before the writer runs.
    File::create(&path).map_err(Io)?;
    registry.push(path.clone());
    drop(registry);
    let temp = TempFile {
        path: path.clone(),
        target: target.to_owned(),
        armed: true,
        _lock: None,
    };
    write(&path).map_err(Write)?;
    let file = File::open(&path).map_err(Io)?;
    let sealed = temp.seal(file).map_err(|e| Io(plain(e)))?;
    commit_all(vec![sealed]).map_err(|e| Io(plain(e)))?;
    Ok(())
}

#[cfg(feature = "cli")]
/// The I/O error inside `e` (the others as `Other`).
fn plain(e: SinkError) -> std::io::Error {
    match e {
        SinkError::Create(e) | SinkError::Io(e) => e,
        other => std::io::Error::other(other.to_string()),
    }
}

/// The directory of `path` (`.` for a bare file name).
pub(crate) fn parent_dir(path: &Path) -> PathBuf {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_owned(),
        _ => PathBuf::from("."),
    }
}

/// The hidden temporary name for `target`: `.name.pid.tmp` in the same directory,
/// so the rename is atomic and dataset readers skip it.
pub fn temp_path(target: &Path) -> PathBuf {
    let name = target
        .file_name()
        .map_or_else(|| "out".into(), |n| n.to_string_lossy().into_owned());
    target.with_file_name(format!(".{name}.{}.tmp", std::process::id()))
}

/// The PID in `file`, when it is a temporary name of `target_name` by
/// [`temp_path`]: `.` + the name + `.` + decimal digits + `.tmp`.
fn temp_pid(file: &OsStr, target_name: &OsStr) -> Option<libc::pid_t> {
    let digits = file
        .as_bytes()
        .strip_prefix(b".")?
        .strip_prefix(target_name.as_bytes())?
        .strip_prefix(b".")?
        .strip_suffix(b".tmp")?;
    if digits.is_empty() || !digits.iter().all(u8::is_ascii_digit) {
        return None;
    }
    std::str::from_utf8(digits)
        .ok()?
        .parse::<libc::pid_t>()
        .ok()
        .filter(|&pid| pid > 0)
}

/// Whether a process `pid` exists (or may: only "no such process" says not).
fn alive(pid: libc::pid_t) -> bool {
    // SAFETY: signal 0 only checks that `pid` exists and may be signalled;
    // nothing is sent.
    let rc = unsafe { libc::kill(pid, 0) };
    rc == 0 || std::io::Error::last_os_error().raw_os_error() != Some(libc::ESRCH)
}

/// Takes a non-blocking exclusive advisory lock on `file`; false when it is
/// held elsewhere or the file system cannot lock.
fn try_lock(file: &File) -> bool {
    // SAFETY: `flock` on a descriptor `file` owns, for the life of the call.
    unsafe { libc::flock(file.as_raw_fd(), libc::LOCK_EX | libc::LOCK_NB) == 0 }
}

/// Removes the temporary files of `target` (same directory, same name) left
/// by runs that are gone: their PID names no live process and no one holds
/// the file's lock. Files of live PIDs, of other names, or that are not
/// regular files are never touched. Best effort: what cannot be read or
/// removed is left.
fn remove_stale(target: &Path) {
    let Some(name) = target.file_name() else {
        return;
    };
    let dir = parent_dir(target);
    let Ok(entries) = std::fs::read_dir(&dir) else {
        return;
    };
    let own = std::process::id();
    for entry in entries.flatten() {
        let file = entry.file_name();
        let Some(pid) = temp_pid(&file, name) else {
            continue;
        };
        if pid as u32 == own || alive(pid) {
            continue;
        }
        let path = dir.join(&file);
        let regular = std::fs::symlink_metadata(&path).is_ok_and(|m| m.file_type().is_file());
        // The lock is held until the file is removed, so no run elsewhere can
        // have taken it in between.
        if regular
            && let Ok(file) = File::open(&path)
            && try_lock(&file)
        {
            let _ = std::fs::remove_file(&path);
        }
    }
}

/// The signals that stop a sweep and the exit code of each (128 + number).
const SIGNALS: [libc::c_int; 3] = [libc::SIGINT, libc::SIGTERM, libc::SIGHUP];

/// Makes SIGINT, SIGTERM and SIGHUP remove this process's temporary files
/// and exit with 128 + the signal's number (130, 143, 129), writing a line
/// on stderr.
///
/// The signals are blocked in the calling thread, and so in every thread it
/// creates afterwards, and a dedicated thread waits for them with `sigwait`:
/// the cleanup runs as ordinary code, not in a signal handler. Call it from
/// `main` before any other thread is created; a thread that exists already
/// keeps the default action, which kills the process without cleanup when
/// the signal lands on it. The library never calls it by itself.
pub fn remove_temp_files_on_signals() -> std::io::Result<()> {
    // SAFETY: `sigset_t` is a plain bit set, and all zeroes is a valid value
    // for `sigemptyset` to initialize.
    let mut set: libc::sigset_t = unsafe { std::mem::zeroed() };
    // SAFETY: `set` is a valid, exclusively borrowed `sigset_t`, and the
    // signal numbers are valid.
    unsafe {
        libc::sigemptyset(&mut set);
        for s in SIGNALS {
            libc::sigaddset(&mut set, s);
        }
    }
    // SAFETY: `set` is initialized; the old mask is not asked for.
    let rc = unsafe { libc::pthread_sigmask(libc::SIG_BLOCK, &set, std::ptr::null_mut()) };
    if rc != 0 {
        return Err(std::io::Error::from_raw_os_error(rc));
    }
    std::thread::Builder::new()
        .name("signals".into())
        .spawn(move || {
            loop {
                let mut signal = 0;
                // SAFETY: `set` is initialized and blocked in every thread
                // created after this function blocked it; `signal` is a
                // valid place for the number.
                if unsafe { libc::sigwait(&set, &mut signal) } == 0 {
                    stop(signal);
                }
            }
        })?;
    Ok(())
}

/// Removes every live temporary file and exits with 128 + `signal`, holding
/// the registry's lock so that nothing is created or committed meanwhile.
fn stop(signal: libc::c_int) -> ! {
    let live = live();
    let mut removed = Vec::new();
    for path in live.iter() {
        if std::fs::remove_file(path).is_ok() {
            removed.push(path.display().to_string());
        }
    }
    let name = match signal {
        libc::SIGINT => "SIGINT",
        libc::SIGTERM => "SIGTERM",
        libc::SIGHUP => "SIGHUP",
        _ => "a signal",
    };
    // Clear the progress bar's line first.
    let clear = if std::io::stderr().is_terminal() {
        "\r\x1b[2K"
    } else {
        ""
    };
    if removed.is_empty() {
        eprintln!("{clear}msd-sweep: stopped by {name}");
    } else {
        eprintln!(
            "{clear}msd-sweep: stopped by {name}; removed the unfinished {}",
            removed.join(", ")
        );
    }
    // SAFETY: `_exit` ends the process at once, without running exit
    // handlers or destructors while the other threads are mid-write: the
    // files they write are already unlinked.
    unsafe { libc::_exit(128 + signal) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn temporary_names_are_recognised_exactly() {
        let name = OsStr::new("out.parquet");
        let pid = |f: &str| temp_pid(OsStr::new(f), name);
        assert_eq!(pid(".out.parquet.123.tmp"), Some(123));
        assert_eq!(pid(".out.parquet..tmp"), None);
        assert_eq!(pid(".out.parquet.12a.tmp"), None);
        assert_eq!(pid(".out.parquet.+12.tmp"), None);
        assert_eq!(pid(".out.parquet.0.tmp"), None);
        assert_eq!(pid(".out.parquet.99999999999.tmp"), None);
        assert_eq!(pid("out.parquet.123.tmp"), None);
        assert_eq!(pid(".other.parquet.123.tmp"), None);
        assert_eq!(pid(".out.parquet.123.tmp.bak"), None);
        assert_eq!(pid(".xout.parquet.123.tmp"), None);
    }

    #[test]
    fn live_temporary_files_are_registered_until_committed_or_dropped() {
        let dir = tempfile::tempdir().unwrap();
        let registered = |p: &Path| live().iter().any(|q| q == p);
        let (a, file) = TempFile::create(&dir.path().join("a.parquet")).unwrap();
        let a_path = a.path.clone();
        assert!(registered(&a_path));
        let committed = a.commit(file).unwrap();
        assert!(!registered(&a_path));
        assert!(committed.is_file() && !a_path.exists());

        let (b, _file) = TempFile::create(&dir.path().join("b.parquet")).unwrap();
        let b_path = b.path.clone();
        assert!(registered(&b_path) && b_path.is_file());
        drop(b);
        assert!(!registered(&b_path) && !b_path.exists());
    }

    #[test]
    fn sealed_files_appear_only_when_committed_together() {
        let dir = tempfile::tempdir().unwrap();
        let (x, y) = (dir.path().join("x.parquet"), dir.path().join("y.parquet"));
        let (tx, fx) = TempFile::create(&x).unwrap();
        let (ty, fy) = TempFile::create(&y).unwrap();
        let (sx, sy) = (tx.seal(fx).unwrap(), ty.seal(fy).unwrap());
        assert!(!x.exists() && !y.exists());
        assert_eq!(sx.target(), x);
        assert_eq!(commit_all(vec![sx, sy]).unwrap(), [x.clone(), y.clone()]);
        assert!(x.is_file() && y.is_file());
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 2);

        // A rename that fails leaves the files not renamed removed (and
        // returns: no lock is taken twice).
        let (u, v) = (dir.path().join("u.parquet"), dir.path().join("v"));
        std::fs::create_dir(&v).unwrap();
        std::fs::write(v.join("keep"), "x").unwrap();
        let (tu, fu) = TempFile::create(&u).unwrap();
        let (tv, fv) = TempFile::create(&v).unwrap();
        let w = dir.path().join("w.parquet");
        let (tw, fw) = TempFile::create(&w).unwrap();
        let sealed = vec![
            tu.seal(fu).unwrap(),
            tv.seal(fv).unwrap(),
            tw.seal(fw).unwrap(),
        ];
        assert!(commit_all(sealed).is_err());
        assert!(u.is_file() && v.join("keep").is_file() && !w.exists());
        std::fs::remove_file(&u).unwrap();
        std::fs::remove_dir_all(&v).unwrap();
        assert!(live().iter().all(|p| !p.starts_with(dir.path())));

        // Dropped uncommitted: nothing is left.
        let z = dir.path().join("z.parquet");
        let (tz, fz) = TempFile::create(&z).unwrap();
        drop(tz.seal(fz).unwrap());
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 2);
    }
}
