//! Free space against the size of a run's outputs: a run whose estimate
//! exceeds the free space of its file system stops before it writes (73),
//! and the dry run shows both figures.

use std::path::{Path, PathBuf};

use super::progress::bytes;
use crate::error::exit;
use crate::shard::Shard;
use crate::{Grid, SizeEstimate, WriteOptions};

/// A run's estimated size and the free space where it writes.
pub(super) struct Space {
    /// The estimate of the whole grid's tables.
    pub(super) estimate: SizeEstimate,
    /// The bytes this run writes (a shard's share of the estimate).
    need: u64,
    /// The nearest existing directory of the outputs and its free bytes,
    /// when the file system says.
    free: Option<(PathBuf, u64)>,
}

impl Space {
    /// Estimates `grid`'s outputs (of `shard` only, for one) and reads the
    /// free space of the file system they go to.
    pub(super) fn of(grid: &Grid, options: &WriteOptions, shard: Option<Shard>) -> Space {
        Space::with_free(grid, shard, free_space(&target_dir(grid, options)))
    }

    /// Estimates `grid`'s outputs against `free`, read already.
    fn with_free(grid: &Grid, shard: Option<Shard>, free: Option<(PathBuf, u64)>) -> Space {
        let estimate = crate::estimated_size(grid);
        let need = share(estimate.total(), grid, shard);
        Space {
            estimate,
            need,
            free,
        }
    }

    fn short(&self) -> bool {
        self.free
            .as_ref()
            .is_some_and(|(_, free)| self.need > *free)
    }

    /// The dry run's line on the free space.
    pub(super) fn note(&self) -> Option<String> {
        let (dir, free) = self.free.as_ref()?;
        Some(if self.short() {
            format!(
                "free space: {} on {}, less than the {} to write: the run would fail with exit code {} (--no-space-check writes anyway)",
                bytes(*free),
                dir.display(),
                bytes(self.need),
                exit::CANT_CREATE
            )
        } else {
            format!("free space: {} on {}", bytes(*free), dir.display())
        })
    }

    fn error(&self) -> (i32, String) {
        let (dir, free) = self.free.as_ref().expect("short only with a figure");
        (
            exit::CANT_CREATE,
            format!(
                "the outputs need about {} (estimated), but {} has {} free; nothing was written\n  help: free some space, write elsewhere with -o, or give --no-space-check to write anyway",
                bytes(self.need),
                dir.display(),
                bytes(*free)
            ),
        )
    }
}

/// Refuses a run whose outputs would not fit: cheap when the free space
/// exceeds a bound of 8 bytes a value (no value is wider), and only then
/// estimated by the writers ([`crate::estimated_size`]).
pub(super) fn check(
    grid: &Grid,
    options: &WriteOptions,
    shard: Option<Shard>,
) -> Result<(), (i32, String)> {
    let Some(free) = free_space(&target_dir(grid, options)) else {
        return Ok(());
    };
    if share(upper_bound(grid), grid, shard) <= free.1 {
        return Ok(());
    }
    let space = Space::with_free(grid, shard, Some(free));
    if space.short() {
        Err(space.error())
    } else {
        Ok(())
    }
}

/// More bytes than the tables of `grid` can take in any codec: every value
/// at most 8 bytes, 2 % and 16 MiB for headers and footers.
fn upper_bound(grid: &Grid) -> u64 {
    let metrics = grid.rows as f64 * 8.0 * grid.output_columns().len() as f64;
    let trajectory = grid.trajectory.as_ref().map_or(0.0, |t| {
        t.rows as f64 * 8.0 * grid.trajectory_columns().len() as f64
    });
    ((metrics + trajectory) * 1.02 + 16.0 * 1024.0 * 1024.0).min(u64::MAX as f64) as u64
}

/// A shard's share of `total` bytes of the whole grid.
fn share(total: u64, grid: &Grid, shard: Option<Shard>) -> u64 {
    match shard {
        None => total,
        Some(s) => {
            let r = s.range(grid.rows);
            ((total as f64) * (r.end - r.start) as f64 / grid.rows.max(1) as f64).ceil() as u64
        }
    }
}

/// The directory the outputs go into: the output file's, or a sharded
/// run's dataset directory.
fn target_dir(grid: &Grid, options: &WriteOptions) -> PathBuf {
    if options.shard.is_some() {
        crate::shard::dataset_dir(grid, options.output.as_deref())
    } else {
        crate::output::commit::parent_dir(&crate::output_path(grid, options))
    }
}

/// The nearest existing ancestor of `dir` (itself included) and the bytes
/// an unprivileged writer may still use there; `None` when the file
/// system does not say.
fn free_space(dir: &Path) -> Option<(PathBuf, u64)> {
    let existing = std::iter::successors(Some(dir), |d| d.parent())
        .map(|d| {
            if d.as_os_str().is_empty() {
                Path::new(".")
            } else {
                d
            }
        })
        .find(|d| d.is_dir())?;
    let c = std::ffi::CString::new(existing.as_os_str().as_encoded_bytes()).ok()?;
    let mut st = std::mem::MaybeUninit::<libc::statvfs>::zeroed();
    // SAFETY: `c` is a NUL-terminated path and `st` points to writable
    // memory of the struct's size, which statvfs fills on success.
    let rc = unsafe { libc::statvfs(c.as_ptr(), st.as_mut_ptr()) };
    if rc != 0 {
        return None;
    }
    // SAFETY: statvfs returned 0, so it initialised the struct.
    let st = unsafe { st.assume_init() };
    Some((existing.to_owned(), st.f_bavail.saturating_mul(st.f_frsize)))
}
