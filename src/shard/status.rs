//! A sharded sweep's dataset directory as a whole: which parts are complete,
//! missing or stale, the rows present, and the `_SUCCESS` manifest of a
//! complete one (what `msd-sweep status DIR` reports).
//!
//! A part is *complete* when its footer says it belongs to the dataset's
//! grid (the grid hash most parts carry), has the dataset's shard count, the
//! name of its index, the table of the directory and the rows of its shard.
//! Any other `part-*.parquet` is *stale*: cut short, of another grid or
//! shard count, or with other rows. Files whose names start with `_` or `.`
//! are not parts (readers skip them too).
//!
//! When every part is complete, `status` writes `DIR/_SUCCESS`: JSON with
//! the grid hash, the version, the shard count, the rows, and each part's
//! size and XXH64 checksum of all its bytes. Later calls verify every part
//! against it, reading all of each part (at the disk's speed): a part whose
//! bytes changed is reported as corrupt and counted missing. A `_SUCCESS` that
//! is not such a manifest (another tool's) is left as it is.

use std::collections::BTreeMap;
use std::fs::File;
use std::hash::Hasher;
use std::io::{self, Read};
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::Shard;
use super::parts::{self, PartInfo};
use crate::error::Error;
use crate::grid;

/// The state of the sharded dataset in `dir` (see [`status`]): writes its
/// `_SUCCESS` when it is complete, and verifies it on later calls.
///
/// ```
/// use msd_sweep::shard::Shard;
/// let grid = msd_sweep::Grid::from_toml_str(
///     "[parameters]\nm = 1.0\nk = 1.0\nc = [0.1, 0.5]\nwf = { start = 0.5, stop = 1.5, num = 11 }\n",
/// )?;
/// let dir = std::env::temp_dir().join(format!("msd-sweep-status-doc-{}", std::process::id()));
/// let write_shard = |spec: &str| {
///     let options = msd_sweep::WriteOptions {
///         output: Some(dir.clone()),
///         shard: Some(Shard::parse(spec).unwrap()),
///         ..Default::default()
///     };
///     msd_sweep::write(&grid, &options, |_, _| {}).unwrap();
/// };
/// write_shard("0/2");
/// let status = msd_sweep::dataset_status(&dir).unwrap();
/// assert!(!status.is_complete());
/// assert_eq!(status.missing(), vec![1]);
/// write_shard("1/2");
/// assert!(msd_sweep::dataset_status(&dir).unwrap().is_complete());
/// std::fs::remove_dir_all(&dir).unwrap();
/// # Ok::<(), msd_sweep::GridErrors>(())
/// ```
pub fn dataset_status(dir: &Path) -> Result<DatasetStatus, Error> {
    status(dir).map_err(|e| match e {
        DatasetError::Empty(dir) => Error::EmptyDataset(dir),
        DatasetError::Io { path, source } => Error::DatasetRead { path, source },
    })
}

/// The manifest's file name in a complete dataset directory.
pub const SUCCESS: &str = "_SUCCESS";
/// The manifest's `format` field.
pub const MANIFEST_FORMAT: &str = "msd-sweep dataset 1";

/// Why a dataset directory's state could not be told.
#[derive(Debug, thiserror::Error)]
pub enum DatasetError {
    /// No readable part of a sharded sweep is in the directory.
    #[error(
        "{} holds no part of a sharded sweep (part-IIIII-of-NNNNN.parquet written with --shard)",
        .0.display()
    )]
    Empty(PathBuf),
    /// A part or the manifest could not be read or written.
    #[error("{}: {source}", .path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// What failed.
        #[source]
        source: io::Error,
    },
}

/// One part as the manifest records it.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct PartEntry {
    /// Its file name.
    pub name: String,
    /// Its shard index.
    pub index: u64,
    /// Rows in it.
    pub rows: u64,
    /// Its size in bytes.
    pub bytes: u64,
    /// The XXH64 (seed 0) of all its bytes, 16 hex digits.
    pub xxh64: String,
}

/// `DIR/_SUCCESS`: what a complete dataset held when it was verified.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Manifest {
    /// [`MANIFEST_FORMAT`].
    pub format: String,
    /// The table the parts hold: `metrics` or `trajectory`.
    pub table: String,
    /// The grid hash of the parts (grid text and version).
    pub grid_hash: String,
    /// The version of msd-sweep that wrote the parts.
    pub version: String,
    /// The shard count.
    pub shards: u64,
    /// Rows in all the parts.
    pub rows: u64,
    /// Every part, by index.
    pub parts: Vec<PartEntry>,
}

/// What became of `DIR/_SUCCESS` in a status call.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Success {
    /// The dataset is not complete and has no manifest.
    Absent,
    /// The dataset is complete and the manifest was written now.
    Written,
    /// Every part matched the manifest.
    Verified,
    /// The manifest does not match: these parts' sizes or checksums differ,
    /// or they are gone (they are counted missing).
    Mismatch(Vec<String>),
    /// `_SUCCESS` is not an msd-sweep manifest (another tool's file): left as
    /// it is, and nothing verified.
    Foreign,
}

/// The state of one table's dataset directory.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct TableStatus {
    /// The table: `metrics` or `trajectory`.
    pub table: String,
    /// Its directory.
    pub dir: PathBuf,
    /// The indices of the complete parts.
    pub complete: Vec<u64>,
    /// The indices without a complete part.
    pub missing: Vec<u64>,
    /// Part files that are not complete parts of the dataset.
    pub stale: Vec<PathBuf>,
    /// Parts with a page whose CRC-32 does not match (checked where there is
    /// no `_SUCCESS` to compare them with): their shards are missing.
    pub damaged: Vec<PathBuf>,
    /// Rows in the complete parts.
    pub rows_present: u64,
    /// Rows of the whole table.
    pub rows_expected: u64,
    /// The manifest's state.
    pub success: Success,
}

/// What `msd-sweep status DIR` reports: the metrics table's directory and,
/// for a grid with a trajectory table, the trajectory's.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct DatasetStatus {
    /// The dataset's grid hash.
    pub grid_hash: String,
    /// The version that wrote its parts.
    pub version: String,
    /// The shard count.
    pub count: u64,
    /// Each table's state: the directory asked about first.
    pub tables: Vec<TableStatus>,
}

impl DatasetStatus {
    /// Whether every table has every part, matching its manifest.
    pub fn is_complete(&self) -> bool {
        self.tables.iter().all(|t| t.missing.is_empty())
    }

    /// The shard indices any table misses, ascending: the array tasks to
    /// resubmit (a shard writes all its tables).
    pub fn missing(&self) -> Vec<u64> {
        let mut all: Vec<u64> = self.tables.iter().flat_map(|t| t.missing.clone()).collect();
        all.sort_unstable();
        all.dedup();
        all
    }

    /// [`DatasetStatus::missing`] in Slurm's `--array=` syntax (`3,7-9`).
    pub fn missing_array(&self) -> String {
        array_syntax(&self.missing())
    }
}

/// Ascending indices in Slurm's `--array=` syntax: runs as `a-b`.
pub fn array_syntax(indices: &[u64]) -> String {
    let mut out: Vec<String> = Vec::new();
    let mut i = 0;
    while i < indices.len() {
        let mut j = i;
        while j + 1 < indices.len() && indices[j + 1] == indices[j] + 1 {
            j += 1;
        }
        out.push(if i == j {
            indices[i].to_string()
        } else {
            format!("{}-{}", indices[i], indices[j])
        });
        i = j + 1;
    }
    out.join(",")
}

/// The state of the dataset in `dir`, writing or verifying its `_SUCCESS`
/// (and the trajectory directory's, for a grid with a trajectory table).
pub fn status(dir: &Path) -> Result<DatasetStatus, DatasetError> {
    let found = scan(dir);
    let reference = vote(&found).ok_or_else(|| DatasetError::Empty(dir.to_owned()))?;
    let grid = grid::parse(
        &reference.grid,
        "status",
        grid::Limits { max_rows: u64::MAX },
    )
    .map_err(|_| DatasetError::Empty(dir.to_owned()))?;
    let version = reference.version.clone();
    let mut tables = vec![table_status(dir, &found, &reference, &grid)?];
    // The metrics table of a grid with a trajectory table: its directory too.
    if reference.table == parts::TABLE_METRICS
        && let Some(traj) = &grid.trajectory
    {
        let tdir = match &reference.trajectory_dir {
            Some(rel) => lexical_join(dir, Path::new(rel)),
            None => super::trajectory_dir(dir),
        };
        let tfound = scan(&tdir);
        let expected = PartInfo {
            table: parts::TABLE_TRAJECTORY.to_owned(),
            ..reference.clone()
        };
        let mut t = table_status(&tdir, &tfound, &expected, &grid)?;
        // Rows of the trajectory table: every point at every sample time.
        t.rows_expected = traj.rows;
        tables.push(t);
    }
    Ok(DatasetStatus {
        grid_hash: reference.hash.clone(),
        version,
        count: reference.count,
        tables,
    })
}

/// `dir` joined with the relative `rel`, its leading `..` taken back from
/// `dir` where it has the components (`ds` + `../ds-trajectory` is
/// `ds-trajectory`).
fn lexical_join(dir: &Path, rel: &Path) -> PathBuf {
    use std::path::Component;
    let mut out = dir.to_path_buf();
    for c in rel.components() {
        match c {
            Component::ParentDir
                if matches!(out.components().next_back(), Some(Component::Normal(_))) =>
            {
                out.pop();
            }
            c => out.push(c),
        }
    }
    if out.as_os_str().is_empty() {
        out.push(".");
    }
    out
}

/// The `part-*.parquet` files of `dir` with their footers, by name.
fn scan(dir: &Path) -> Vec<(PathBuf, Option<PartInfo>)> {
    let mut found: Vec<(PathBuf, Option<PartInfo>)> = Vec::new();
    if let Ok(entries) = std::fs::read_dir(dir) {
        for e in entries.flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            if name.starts_with("part-") && name.ends_with(".parquet") {
                let path = e.path();
                let info = parts::read_part(&path);
                found.push((path, info));
            }
        }
    }
    found.sort_by(|a, b| a.0.cmp(&b.0));
    found
}

/// The part of the grid most parts belong to (by grid hash), ties to the
/// smallest hash.
fn vote(found: &[(PathBuf, Option<PartInfo>)]) -> Option<PartInfo> {
    let mut votes: BTreeMap<&str, usize> = BTreeMap::new();
    for info in found.iter().filter_map(|p| p.1.as_ref()) {
        *votes.entry(info.hash.as_str()).or_default() += 1;
    }
    let best = votes.values().copied().max()?;
    let (hash, _) = votes.iter().find(|(_, n)| **n == best)?;
    found
        .iter()
        .filter_map(|p| p.1.as_ref())
        .find(|i| i.hash == *hash)
        .cloned()
}

/// The rows a part of shard `index` of `reference`'s table holds.
fn part_rows(grid: &grid::Grid, reference: &PartInfo, index: u64) -> u64 {
    let points = Shard {
        index,
        count: reference.count,
    }
    .range(grid.rows);
    let n = points.end - points.start;
    match (&grid.trajectory, reference.table.as_str()) {
        (Some(t), parts::TABLE_TRAJECTORY) => n * t.t.len() as u64,
        _ => n,
    }
}

fn table_status(
    dir: &Path,
    found: &[(PathBuf, Option<PartInfo>)],
    reference: &PartInfo,
    grid: &grid::Grid,
) -> Result<TableStatus, DatasetError> {
    let count = reference.count;
    let mut complete: Vec<(u64, PathBuf, u64)> = Vec::new();
    let mut stale = Vec::new();
    for (path, info) in found {
        let ok = info.as_ref().filter(|i| {
            let shard = Shard {
                index: i.index,
                count,
            };
            i.hash == reference.hash
                && i.count == count
                && i.index < count
                && i.table == reference.table
                && i.rows == part_rows(grid, reference, i.index)
                && path.file_name() == Some(std::ffi::OsStr::new(&shard.part_name()))
        });
        match ok {
            Some(i) if !complete.iter().any(|c| c.0 == i.index) => {
                complete.push((i.index, path.clone(), i.rows));
            }
            _ => stale.push(path.clone()),
        }
    }
    complete.sort_unstable_by_key(|c| c.0);
    let rows_expected = (0..count).map(|i| part_rows(grid, reference, i)).sum();
    let success_path = dir.join(SUCCESS);
    let mut manifest = read_manifest(&success_path)?;
    // A manifest of this tool for another dataset (another grid, version,
    // shard count or table, as after an --overwrite of every part) says
    // nothing of this one: it goes, and a new one is written when complete.
    if let Some(Ok(m)) = &manifest
        && (m.grid_hash != reference.hash
            || m.version != reference.version
            || m.shards != count
            || m.table != reference.table)
    {
        std::fs::remove_file(&success_path).map_err(|source| DatasetError::Io {
            path: success_path.clone(),
            source,
        })?;
        manifest = None;
    }
    let mut success = Success::Absent;
    if let Some(Err(())) = manifest {
        success = Success::Foreign;
    }
    // Without a manifest of ours to compare them with, the present parts'
    // pages are checked against their CRC-32 (`verify`): a damaged part is
    // not complete, and its shard is missing.
    let mut damaged = Vec::new();
    if !matches!(manifest, Some(Ok(_))) {
        let mut kept = Vec::new();
        for c in complete {
            match crate::verify::verify_file(&c.1) {
                Ok(r) if r.is_intact() => kept.push(c),
                Ok(_) => damaged.push(c.1),
                Err(source) => return Err(DatasetError::Io { path: c.1, source }),
            }
        }
        complete = kept;
    }
    let all_present = complete.len() as u64 == count;
    if let Some(Ok(m)) = &manifest {
        // Verify what is present against the manifest; parts that differ
        // are not complete.
        let mut bad = Vec::new();
        let by_index: BTreeMap<u64, &PartEntry> = m.parts.iter().map(|p| (p.index, p)).collect();
        let mut kept = Vec::new();
        for (index, path, rows) in complete {
            let name = file_name(&path);
            let ok = match by_index.get(&index) {
                Some(e) => e.name == name && e.rows == rows && entry(&path, index, rows)? == **e,
                None => false,
            };
            if ok {
                kept.push((index, path, rows));
            } else {
                bad.push(name);
            }
        }
        for e in &m.parts {
            if !kept.iter().any(|k| k.0 == e.index) && !bad.contains(&e.name) {
                bad.push(e.name.clone());
            }
        }
        complete = kept;
        success = if bad.is_empty() {
            Success::Verified
        } else {
            Success::Mismatch(bad)
        };
    } else if all_present && manifest.is_none() {
        let mut entries = Vec::new();
        for (index, path, rows) in &complete {
            entries.push(entry(path, *index, *rows)?);
        }
        let m = Manifest {
            format: MANIFEST_FORMAT.to_owned(),
            table: reference.table.clone(),
            grid_hash: reference.hash.clone(),
            version: reference.version.clone(),
            shards: count,
            rows: rows_expected,
            parts: entries,
        };
        write_manifest(&success_path, &m)?;
        success = Success::Written;
    }
    let missing = (0..count)
        .filter(|i| !complete.iter().any(|c| c.0 == *i))
        .collect();
    Ok(TableStatus {
        table: reference.table.clone(),
        dir: dir.to_owned(),
        rows_present: complete.iter().map(|c| c.2).sum(),
        complete: complete.iter().map(|c| c.0).collect(),
        missing,
        stale,
        damaged,
        rows_expected,
        success,
    })
}

fn file_name(path: &Path) -> String {
    path.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// The manifest entry of the part at `path`: its size and the XXH64 of all
/// its bytes.
fn entry(path: &Path, index: u64, rows: u64) -> Result<PartEntry, DatasetError> {
    let io = |source| DatasetError::Io {
        path: path.to_owned(),
        source,
    };
    let mut file = File::open(path).map_err(io)?;
    let mut hasher = twox_hash::XxHash64::with_seed(0);
    let mut buf = vec![0u8; 1 << 20];
    let mut bytes = 0u64;
    loop {
        let n = file.read(&mut buf).map_err(io)?;
        if n == 0 {
            break;
        }
        hasher.write(&buf[..n]);
        bytes += n as u64;
    }
    Ok(PartEntry {
        name: file_name(path),
        index,
        rows,
        bytes,
        xxh64: format!("{:016x}", hasher.finish()),
    })
}

/// The `_SUCCESS` manifest in `dir`, if there is one of msd-sweep's.
///
/// # Errors
///
/// When it exists but cannot be read.
pub(crate) fn read_success(dir: &Path) -> io::Result<Option<Manifest>> {
    match read_manifest(&dir.join(SUCCESS)) {
        Ok(found) => Ok(found.and_then(Result::ok)),
        Err(DatasetError::Io { source, .. }) => Err(source),
        Err(e) => Err(io::Error::other(e.to_string())),
    }
}

/// The manifest entry of the part at `path` as it is now ([`entry`]).
pub(crate) fn part_entry(path: &Path, index: u64, rows: u64) -> Result<PartEntry, DatasetError> {
    entry(path, index, rows)
}

/// `None`: no `_SUCCESS`; `Some(Err(()))`: one that is not a manifest.
fn read_manifest(path: &Path) -> Result<Option<Result<Manifest, ()>>, DatasetError> {
    match std::fs::read(path) {
        Ok(bytes) => Ok(Some(
            serde_json::from_slice::<Manifest>(&bytes)
                .ok()
                .filter(|m| m.format == MANIFEST_FORMAT)
                .ok_or(()),
        )),
        Err(e) if e.kind() == io::ErrorKind::NotFound => Ok(None),
        Err(source) => Err(DatasetError::Io {
            path: path.to_owned(),
            source,
        }),
    }
}

/// Writes the manifest beside the parts: a temporary file, fsynced, then
/// renamed, so a reader never sees half a manifest.
fn write_manifest(path: &Path, m: &Manifest) -> Result<(), DatasetError> {
    let io = |source| DatasetError::Io {
        path: path.to_owned(),
        source,
    };
    let mut text = serde_json::to_string_pretty(m).expect("a manifest serializes");
    text.push('\n');
    let temp = path.with_file_name(format!(".{SUCCESS}.{}.tmp", std::process::id()));
    let result = (|| {
        use std::io::Write;
        let mut f = File::create(&temp)?;
        f.write_all(text.as_bytes())?;
        f.sync_all()?;
        std::fs::rename(&temp, path)?;
        if let Some(dir) = path.parent() {
            File::open(dir)?.sync_all()?;
        }
        Ok(())
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&temp);
    }
    result.map_err(io)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn relative_trajectory_directories_resolve_lexically() {
        let j = |a: &str, b: &str| lexical_join(Path::new(a), Path::new(b));
        assert_eq!(j("ds", "../ds-trajectory"), Path::new("ds-trajectory"));
        assert_eq!(j("/x/ds", "../../y/t"), Path::new("/y/t"));
        assert_eq!(j("..", "../t"), Path::new("../../t"));
        assert_eq!(j("ds", ".."), Path::new("."));
    }

    #[test]
    fn array_syntax_joins_runs() {
        assert_eq!(array_syntax(&[]), "");
        assert_eq!(array_syntax(&[3]), "3");
        assert_eq!(array_syntax(&[1, 3, 7, 8, 9, 11, 12]), "1,3,7-9,11-12");
    }

    #[test]
    fn a_manifest_round_trips_and_another_file_is_not_one() {
        let tmp = tempfile::tempdir().unwrap();
        let path = tmp.path().join(SUCCESS);
        let m = Manifest {
            format: MANIFEST_FORMAT.into(),
            table: "metrics".into(),
            grid_hash: "0123456789abcdef".into(),
            version: "0.1.0".into(),
            shards: 2,
            rows: 10,
            parts: vec![PartEntry {
                name: "part-00000-of-00002.parquet".into(),
                index: 0,
                rows: 5,
                bytes: 100,
                xxh64: "ffffffffffffffff".into(),
            }],
        };
        write_manifest(&path, &m).unwrap();
        assert_eq!(read_manifest(&path).unwrap(), Some(Ok(m)));
        // Spark's empty _SUCCESS, or any other JSON, is not ours.
        std::fs::write(&path, "").unwrap();
        assert_eq!(read_manifest(&path).unwrap(), Some(Err(())));
        std::fs::write(&path, "{\"format\": \"other\"}").unwrap();
        assert_eq!(read_manifest(&path).unwrap(), Some(Err(())));
        std::fs::remove_file(&path).unwrap();
        assert_eq!(read_manifest(&path).unwrap(), None);
    }

    #[test]
    fn the_checksum_is_xxh64_of_the_bytes() {
        let tmp = tempfile::tempdir().unwrap();
        let path = tmp.path().join("part-00000-of-00001.parquet");
        // XXH64("abc", seed 0), the reference implementation's value.
        std::fs::write(&path, b"abc").unwrap();
        let e = entry(&path, 0, 1).unwrap();
        assert_eq!(e.xxh64, "44bc2cf5ad770999");
        assert_eq!(e.bytes, 3);
    }
}
