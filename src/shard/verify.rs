//! `msd-sweep verify DIR`: every part of a dataset directory (and of its
//! trajectory's) page by page ([`verify_file`]), and the parts against
//! the `_SUCCESS` manifest, where there is one: their sizes and XXH64.

use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::verify::{FileReport, verify_file};

/// The outcome of [`verify_path`]: each file's report and, for a dataset
/// directory with a `_SUCCESS` manifest, the parts whose size or XXH64
/// differ from it.
#[derive(Clone, Debug, Default, Serialize)]
pub struct Verified {
    /// Every file read.
    pub files: Vec<FileReport>,
    /// Parts that differ from `_SUCCESS`, with what differs.
    pub manifest_mismatches: Vec<String>,
    /// Parts `_SUCCESS` lists that are not there.
    pub manifest_missing: Vec<String>,
    /// Whether a `_SUCCESS` manifest was found and compared.
    pub manifest: bool,
    /// `_SUCCESS` manifests of another dataset (another grid, version, shard
    /// count or table than the parts'), not compared: `status` replaces
    /// them.
    pub other_manifests: Vec<PathBuf>,
}

impl Verified {
    /// Whether everything read is intact.
    pub fn is_intact(&self) -> bool {
        self.files.iter().all(FileReport::is_intact)
            && self.manifest_mismatches.is_empty()
            && self.manifest_missing.is_empty()
    }
}

/// Verifies a file, or every Parquet file of a dataset directory and of its
/// trajectory directory, and the parts against `_SUCCESS` where there is one.
///
/// # Errors
///
/// When the path does not exist or a file cannot be read (I/O, not damage).
pub fn verify_path(path: &Path) -> std::io::Result<Verified> {
    let mut out = Verified::default();
    if !path.is_dir() {
        out.files.push(verify_file(path)?);
        return Ok(out);
    }
    let mut dirs = vec![path.to_owned()];
    let trajectory = super::trajectory_dir(path);
    if trajectory.is_dir() {
        dirs.push(trajectory);
    }
    for dir in dirs {
        let mut parts: Vec<PathBuf> = std::fs::read_dir(&dir)?
            .flatten()
            .map(|e| e.path())
            .filter(|p| {
                let n = p.file_name().unwrap_or_default().to_string_lossy();
                p.is_file() && n.ends_with(".parquet") && !n.starts_with('.') && !n.starts_with('_')
            })
            .collect();
        parts.sort();
        for part in &parts {
            out.files.push(verify_file(part)?);
        }
        // A manifest of ours for another dataset (another grid, version,
        // shard count or table: the parts were rewritten with --overwrite
        // and `status` has not run since) says nothing of these parts.
        let manifest = super::status::read_success(&dir)?.filter(|m| {
            let theirs = parts.iter().find_map(|p| super::parts::read_part(p));
            let same = theirs.is_none_or(|p| {
                p.hash == m.grid_hash
                    && p.version == m.version
                    && p.count == m.shards
                    && p.table == m.table
            });
            if !same {
                out.other_manifests.push(dir.join(super::status::SUCCESS));
            }
            same
        });
        if let Some(manifest) = manifest {
            out.manifest = true;
            for entry in manifest.parts {
                let p = dir.join(&entry.name);
                if !p.is_file() {
                    out.manifest_missing.push(p.display().to_string());
                    continue;
                }
                let actual = super::status::part_entry(&p, entry.index, entry.rows)
                    .map_err(|e| std::io::Error::other(e.to_string()))?;
                if actual.bytes != entry.bytes || actual.xxh64 != entry.xxh64 {
                    out.manifest_mismatches.push(format!(
                        "{}: {} bytes, XXH64 {}; _SUCCESS says {} bytes, XXH64 {}",
                        p.display(),
                        actual.bytes,
                        actual.xxh64,
                        entry.bytes,
                        entry.xxh64
                    ));
                }
            }
        }
    }
    Ok(out)
}
