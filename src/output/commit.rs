//! The commit protocol: a table is written under a hidden temporary name
//! (`.NAME.PID.tmp`) beside its target, fsynced, renamed over the target and
//! the directory fsynced. A failed or interrupted write never leaves a file
//! that looks complete: the temporary file is removed when dropped unrenamed.

use std::fs::File;
use std::path::{Path, PathBuf};

use super::SinkError;
use super::direct::OutputFile;

/// A hidden temporary file beside its target, removed when dropped unless
/// [`TempFile::commit`] renamed it into place.
#[derive(Debug)]
pub struct TempFile {
    path: PathBuf,
    target: PathBuf,
    armed: bool,
}

impl TempFile {
    /// Creates `.name.pid.tmp` beside `target`.
    pub fn create(target: &Path) -> Result<(TempFile, File), SinkError> {
        Self::create_with(target, |p| File::create(p))
    }

    /// Creates `.name.pid.tmp` beside `target` as an [`OutputFile`], with
    /// `direct` I/O where the file system allows it.
    pub fn create_output(target: &Path, direct: bool) -> Result<(TempFile, OutputFile), SinkError> {
        Self::create_with(target, |p| OutputFile::with_mode(p, direct))
    }

    fn create_with<F>(
        target: &Path,
        open: impl FnOnce(&Path) -> std::io::Result<F>,
    ) -> Result<(TempFile, F), SinkError> {
        let path = temp_path(target);
        let file = open(&path).map_err(SinkError::Create)?;
        let temp = TempFile {
            path,
            target: target.to_owned(),
            armed: true,
        };
        Ok((temp, file))
    }

    /// Fsyncs `file` (this temporary file), renames it over the target and
    /// fsyncs the directory, so the target is either the old file or the new
    /// complete one, before and after a crash.
    pub fn commit(mut self, file: File) -> Result<PathBuf, SinkError> {
        file.sync_all()?;
        drop(file);
        std::fs::rename(&self.path, &self.target)?;
        self.armed = false;
        let dir = match self.target.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_owned(),
            _ => PathBuf::from("."),
        };
        File::open(&dir).and_then(|d| d.sync_all())?;
        Ok(self.target.clone())
    }
}

impl Drop for TempFile {
    fn drop(&mut self) {
        if self.armed {
            let _ = std::fs::remove_file(&self.path);
        }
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
