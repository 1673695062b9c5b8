//! The parts of a sharded sweep's dataset directory: the keys a part's
//! footer carries, and what an existing part is, read from its footer alone.

use std::fs::File;
use std::path::Path;

use ::parquet::file::reader::{FileReader, SerializedFileReader};

/// Key of the hash of the grid text and version a part belongs to.
pub const META_GRID_HASH: &str = "msd-sweep.grid_hash";
/// Keys of a part's shard index, shard count and point range.
pub const META_SHARD_INDEX: &str = "msd-sweep.shard_index";
/// See [`META_SHARD_INDEX`].
pub const META_SHARD_COUNT: &str = "msd-sweep.shard_count";
/// First point of the part (inclusive).
pub const META_POINT_START: &str = "msd-sweep.point_start";
/// Last point of the part (exclusive).
pub const META_POINT_END: &str = "msd-sweep.point_end";
/// Key of the table a part holds: [`TABLE_METRICS`] or [`TABLE_TRAJECTORY`].
pub const META_TABLE: &str = "msd-sweep.table";
/// [`META_TABLE`] of a metrics part (also what a part without the key holds).
pub const TABLE_METRICS: &str = "metrics";
/// [`META_TABLE`] of a trajectory part.
pub const TABLE_TRAJECTORY: &str = "trajectory";
/// Key, in a metrics part of a grid with a trajectory table, of the path of
/// the trajectory's dataset directory relative to the metrics' one.
pub const META_TRAJECTORY_DIR: &str = "msd-sweep.trajectory_dir";

/// What is at a part's path.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum PartState {
    /// Nothing.
    Absent,
    /// A complete part of this grid with the expected rows.
    Complete,
    /// A readable Parquet file of another grid (its hash, if any) or with
    /// other rows.
    Foreign(Option<String>),
    /// A file without a valid footer: a part cut short.
    Truncated,
}

/// The state of the part at `path`, for a sweep whose parts carry `hash` and
/// this one `rows` rows.
pub fn part_state(path: &Path, hash: &str, rows: u64) -> PartState {
    let Ok(file) = File::open(path) else {
        return if path.exists() {
            PartState::Truncated
        } else {
            PartState::Absent
        };
    };
    let Ok(reader) = SerializedFileReader::new(file) else {
        return PartState::Truncated;
    };
    let meta = reader.metadata().file_metadata();
    let found = meta
        .key_value_metadata()
        .and_then(|kv| kv.iter().find(|k| k.key == META_GRID_HASH))
        .and_then(|k| k.value.clone());
    match found {
        Some(h) if h == hash && meta.num_rows() as u64 == rows => PartState::Complete,
        other => PartState::Foreign(other),
    }
}

/// What a readable part's footer says.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PartInfo {
    /// Its shard index and count.
    pub index: u64,
    /// See [`PartInfo::index`].
    pub count: u64,
    /// Its grid hash.
    pub hash: String,
    /// The grid text it was computed from.
    pub grid: String,
    /// The version of msd-sweep that wrote it.
    pub version: String,
    /// Rows in the part.
    pub rows: u64,
    /// Its points, `[start, end)`.
    pub points: std::ops::Range<u64>,
    /// The table it holds ([`META_TABLE`]).
    pub table: String,
    /// [`META_TRAJECTORY_DIR`], when it has one.
    pub trajectory_dir: Option<String>,
}

/// The footer of the part at `path`, `None` when it has no valid footer or
/// no shard metadata.
pub fn read_part(path: &Path) -> Option<PartInfo> {
    let reader = SerializedFileReader::new(File::open(path).ok()?).ok()?;
    let meta = reader.metadata().file_metadata();
    let kv = meta.key_value_metadata()?;
    let get = |key: &str| {
        kv.iter()
            .find(|k| k.key == key)
            .and_then(|k| k.value.clone())
    };
    Some(PartInfo {
        index: get(META_SHARD_INDEX)?.parse().ok()?,
        count: get(META_SHARD_COUNT)?.parse().ok()?,
        hash: get(META_GRID_HASH)?,
        grid: get(crate::table::META_GRID)?,
        version: get(crate::table::META_VERSION)?,
        rows: meta.num_rows() as u64,
        points: get(META_POINT_START)?.parse().ok()?..get(META_POINT_END)?.parse().ok()?,
        table: get(META_TABLE).unwrap_or_else(|| TABLE_METRICS.to_owned()),
        trajectory_dir: get(META_TRAJECTORY_DIR),
    })
}
