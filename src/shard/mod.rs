//! Shards of a sweep: `--shard I/N` evaluates shard I's contiguous range of
//! points, [⌊I·rows/N⌋, ⌊(I+1)·rows/N⌋), into `part-IIIII-of-NNNNN.parquet`
//! of a dataset directory; `--shard auto` takes I and N from the
//! scheduler's environment (Slurm job arrays, Kubernetes Indexed Jobs, AWS
//! Batch array jobs).
//!
//! This module holds the shard specs, part names, point ranges and the grid
//! hash, and the dataset directories of a sharded run; [`parts`] reads what
//! an existing part is from its footer, and [`status`] tells the state of a
//! dataset directory as a whole (`msd-sweep status DIR`, `_SUCCESS`).

pub mod parts;
pub mod status;
pub mod verify;

use std::ops::Range;
use std::path::{Path, PathBuf};

use crate::grid::Grid;

/// The dataset directory of a sharded run of `grid`: `output` (`-o`), or the
/// grid's output name without `.parquet`.
pub fn dataset_dir(grid: &Grid, output: Option<&Path>) -> PathBuf {
    output.map_or_else(|| without_parquet(&grid.output), Path::to_owned)
}

/// The trajectory's dataset directory of a sharded run of a grid with a
/// trajectory table, beside the metrics' directory `dir`:
/// `trajectory_output` (`--trajectory-output`), else the grid's
/// `[trajectory] output` without `.parquet`, else `dir` followed by
/// `-trajectory` ([`trajectory_dir`]).
pub fn trajectory_dataset_dir(
    grid: &Grid,
    trajectory_output: Option<&Path>,
    dir: &Path,
) -> Option<PathBuf> {
    let t = grid.trajectory.as_ref()?;
    Some(match (trajectory_output, &t.output) {
        (Some(o), _) => o.to_owned(),
        (None, Some(o)) => without_parquet(o),
        (None, None) => trajectory_dir(dir),
    })
}

/// `path` without a `.parquet` extension.
fn without_parquet(path: &Path) -> PathBuf {
    if path.extension().is_some_and(|e| e == "parquet") {
        path.with_extension("")
    } else {
        path.to_owned()
    }
}

/// One shard of N.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// Its index, 0..count.
    pub index: u64,
    /// How many shards the sweep has.
    pub count: u64,
}

/// The most shards (the part names have five digits).
pub const MAX_SHARDS: u64 = 99_999;

impl Shard {
    /// Parses `I/N` (0 ≤ I < N ≤ [`MAX_SHARDS`]).
    pub fn parse(spec: &str) -> Result<Shard, String> {
        let usage = || format!("{spec:?} is not a shard: give I/N with 0 <= I < N, as 3/16");
        let (i, n) = spec.split_once('/').ok_or_else(usage)?;
        let (index, count) = match (i.trim().parse::<u64>(), n.trim().parse::<u64>()) {
            (Ok(i), Ok(n)) => (i, n),
            _ => return Err(usage()),
        };
        Shard::new(index, count).map_err(|e| format!("{spec}: {e}"))
    }

    /// Shard `index` of `count`, checked.
    pub fn new(index: u64, count: u64) -> Result<Shard, String> {
        if count == 0 || count > MAX_SHARDS {
            return Err(format!(
                "the shard count must be 1 to {MAX_SHARDS}, not {count}"
            ));
        }
        if index >= count {
            return Err(format!(
                "shard index {index} is not below the count {count} (shards are numbered 0 to {})",
                count - 1
            ));
        }
        Ok(Shard { index, count })
    }

    /// The shard the scheduler's environment names (`var` reads a
    /// variable): Slurm's `SLURM_ARRAY_TASK_ID` counted from
    /// `SLURM_ARRAY_TASK_MIN` with `SLURM_ARRAY_TASK_COUNT` shards (an array
    /// with a step or gaps is refused, with the `--array=` line to use);
    /// Kubernetes' `JOB_COMPLETION_INDEX` or AWS Batch's
    /// `AWS_BATCH_JOB_ARRAY_INDEX`, with `shards` (`--shards N`), since
    /// neither exports the count.
    pub fn from_env(
        var: impl Fn(&str) -> Option<String>,
        shards: Option<u64>,
    ) -> Result<Shard, String> {
        let number = |name: &str| -> Result<Option<u64>, String> {
            match var(name) {
                None => Ok(None),
                Some(v) => v
                    .trim()
                    .parse::<u64>()
                    .map(Some)
                    .map_err(|_| format!("{name}={v:?} is not a whole number")),
            }
        };
        if let Some(id) = number("SLURM_ARRAY_TASK_ID")? {
            let min = number("SLURM_ARRAY_TASK_MIN")?;
            let max = number("SLURM_ARRAY_TASK_MAX")?;
            let count = number("SLURM_ARRAY_TASK_COUNT")?;
            let (Some(min), Some(max), Some(count)) = (min, max, count) else {
                return Err("SLURM_ARRAY_TASK_ID is set but not SLURM_ARRAY_TASK_MIN, \
                            SLURM_ARRAY_TASK_MAX and SLURM_ARRAY_TASK_COUNT: run inside an \
                            sbatch --array job"
                    .into());
            };
            if max < min || max - min + 1 != count {
                return Err(format!(
                    "the Slurm array runs tasks {min} to {max} with a step or gaps \
                     (SLURM_ARRAY_TASK_COUNT = {count}): every shard needs its task; submit \
                     with --array={min}-{} (or --array=0-{})",
                    min + count.max(1) - 1,
                    count.max(1) - 1
                ));
            }
            if let Some(n) = shards.filter(|&n| n != count) {
                return Err(format!(
                    "the shard count {n} disagrees with the Slurm array's SLURM_ARRAY_TASK_COUNT = {count}"
                ));
            }
            return Shard::new(id - min.min(id), count);
        }
        for name in ["JOB_COMPLETION_INDEX", "AWS_BATCH_JOB_ARRAY_INDEX"] {
            if let Some(index) = number(name)? {
                let Some(count) = shards else {
                    return Err(format!(
                        "{name} is set but its scheduler does not export the shard count: \
                         give it (the job's completions or array size)"
                    ));
                };
                return Shard::new(index, count).map_err(|e| format!("{name}={index}: {e}"));
            }
        }
        Err(
            "no scheduler variable names the shard (read SLURM_ARRAY_TASK_ID, \
             JOB_COMPLETION_INDEX, AWS_BATCH_JOB_ARRAY_INDEX): give the shard as I/N"
                .into(),
        )
    }

    /// The points of this shard of a sweep of `rows` rows.
    pub fn range(&self, rows: u64) -> Range<u64> {
        let at = |i: u64| (u128::from(i) * u128::from(rows) / u128::from(self.count)) as u64;
        at(self.index)..at(self.index + 1)
    }

    /// The part's file name in the dataset directory.
    pub fn part_name(&self) -> String {
        format!("part-{:05}-of-{:05}.parquet", self.index, self.count)
    }
}

/// The default dataset directory of a sharded grid's trajectory table:
/// the metrics' directory name followed by `-trajectory` (`out` ->
/// `out-trajectory`).
pub fn trajectory_dir(metrics_dir: &std::path::Path) -> std::path::PathBuf {
    let mut name = metrics_dir
        .file_name()
        .map(|n| n.to_os_string())
        .unwrap_or_else(|| "dataset".into());
    name.push("-trajectory");
    metrics_dir.with_file_name(name)
}

/// `to` as a path relative to the directory `from` (both made absolute
/// against the working directory first): what a metrics part records of
/// where the trajectory's parts are, so the pair can move together.
pub fn relative_path(from: &std::path::Path, to: &std::path::Path) -> std::path::PathBuf {
    use std::path::{Component, PathBuf};
    let abs = |p: &std::path::Path| {
        let a = std::path::absolute(p).unwrap_or_else(|_| p.to_owned());
        // Lexically: `.` dropped, `..` taken back.
        let mut out = PathBuf::new();
        for c in a.components() {
            match c {
                Component::CurDir => {}
                Component::ParentDir => {
                    out.pop();
                }
                c => out.push(c),
            }
        }
        out
    };
    let (from, to) = (abs(from), abs(to));
    let (f, t): (Vec<_>, Vec<_>) = (from.components().collect(), to.components().collect());
    let common = f.iter().zip(&t).take_while(|(a, b)| a == b).count();
    let mut rel = PathBuf::new();
    for _ in common..f.len() {
        rel.push("..");
    }
    for c in &t[common..] {
        rel.push(c);
    }
    rel
}

/// Row groups per shard a part is cut into at least, when its rows allow.
pub const MIN_ROW_GROUPS: u64 = 4;
/// The smallest row group a part is cut into to reach [`MIN_ROW_GROUPS`].
pub const MIN_ROW_GROUP_ROWS: u64 = 1 << 16;

/// The row-group size of a part of `shard_rows` rows of a grid whose row
/// groups are `configured` rows: at most `configured`, and small enough for
/// [`MIN_ROW_GROUPS`] row groups, but not below [`MIN_ROW_GROUP_ROWS`].
///
/// A part is written while it is computed only from its second row group on
/// (a row group's column chunks are complete only when its last row is), so
/// a shard of one row group would compute first and write after, and hold
/// the whole group's pages in memory. With four, the writes overlap three
/// quarters of the computation and a quarter of the pages is held.
pub fn row_group_rows(configured: usize, shard_rows: u64) -> usize {
    let quarter = shard_rows
        .div_ceil(MIN_ROW_GROUPS)
        .next_multiple_of(1 << 15)
        .max(MIN_ROW_GROUP_ROWS);
    configured.min(usize::try_from(quarter).unwrap_or(usize::MAX))
}

/// A stable 64-bit hash (FNV-1a) of a grid's text and the program's
/// version, in hex: what a part records of the sweep it belongs to.
pub fn grid_hash(grid_text: &str, version: &str) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in version.bytes().chain([0]).chain(grid_text.bytes()) {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    format!("{h:016x}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_cover_the_rows_exactly_once() {
        for (rows, n) in [
            (0, 1),
            (10, 3),
            (7, 7),
            (5, 9),
            (u64::MAX, 7),
            (1_000_003, 16),
        ] {
            let mut next = 0;
            for i in 0..n {
                let r = Shard::new(i, n).unwrap().range(rows);
                assert_eq!(r.start, next, "rows {rows} n {n} shard {i}");
                next = r.end;
            }
            assert_eq!(next, rows);
        }
    }

    #[test]
    fn specs_and_environments() {
        assert_eq!(
            Shard::parse("3/16"),
            Ok(Shard {
                index: 3,
                count: 16
            })
        );
        for bad in ["16/16", "0/0", "a/3", "3", "-1/4", "1/100000"] {
            assert!(Shard::parse(bad).is_err(), "{bad}");
        }
        let env = |pairs: &'static [(&'static str, &'static str)]| {
            move |name: &str| {
                pairs
                    .iter()
                    .find(|(k, _)| *k == name)
                    .map(|(_, v)| v.to_string())
            }
        };
        let slurm = env(&[
            ("SLURM_ARRAY_TASK_ID", "5"),
            ("SLURM_ARRAY_TASK_MIN", "1"),
            ("SLURM_ARRAY_TASK_MAX", "8"),
            ("SLURM_ARRAY_TASK_COUNT", "8"),
        ]);
        assert_eq!(
            Shard::from_env(slurm, None),
            Ok(Shard { index: 4, count: 8 })
        );
        let stepped = env(&[
            ("SLURM_ARRAY_TASK_ID", "4"),
            ("SLURM_ARRAY_TASK_MIN", "0"),
            ("SLURM_ARRAY_TASK_MAX", "14"),
            ("SLURM_ARRAY_TASK_COUNT", "8"),
        ]);
        let e = Shard::from_env(stepped, None).unwrap_err();
        assert!(e.contains("--array=0-7"), "{e}");
        let k8s = env(&[("JOB_COMPLETION_INDEX", "2")]);
        assert_eq!(
            Shard::from_env(k8s, Some(4)),
            Ok(Shard { index: 2, count: 4 })
        );
        assert!(
            Shard::from_env(k8s, None)
                .unwrap_err()
                .contains("the shard count: give it")
        );
        let aws = env(&[("AWS_BATCH_JOB_ARRAY_INDEX", "9")]);
        assert!(Shard::from_env(aws, Some(4)).is_err());
        let none = env(&[]);
        let e = Shard::from_env(none, Some(4)).unwrap_err();
        assert!(
            e.contains("SLURM_ARRAY_TASK_ID") && e.contains("JOB_COMPLETION_INDEX"),
            "{e}"
        );
    }

    #[test]
    fn a_part_has_four_row_groups_when_its_rows_allow() {
        let m = 1 << 20;
        // bench16m in 16 shards: 1 M rows each, in 4 groups of 256 Ki.
        assert_eq!(row_group_rows(m, 1_000_000), 262_144);
        assert_eq!(1_000_000u64.div_ceil(262_144), 4);
        // Big shards keep the grid's own size; small ones the floor.
        assert_eq!(row_group_rows(m, 1 << 30), m);
        assert_eq!(row_group_rows(m, 1000), 1 << 16);
        // Never above the grid's.
        assert_eq!(row_group_rows(15_000, 1_000_000), 15_000);
    }

    #[test]
    fn relative_paths_between_dataset_directories() {
        use std::path::Path;
        let rel = |a: &str, b: &str| relative_path(Path::new(a), Path::new(b));
        assert_eq!(
            rel("/d/out", "/d/out-trajectory"),
            Path::new("../out-trajectory")
        );
        assert_eq!(rel("/d/out", "/e/t"), Path::new("../../e/t"));
        assert_eq!(rel("/d/./x/../out", "/d/out/t"), Path::new("t"));
        assert_eq!(
            Path::new("/d/out").join(rel("/d/out", "/d/out-trajectory")),
            Path::new("/d/out/../out-trajectory")
        );
        assert_eq!(
            trajectory_dir(Path::new("runs/out")),
            Path::new("runs/out-trajectory")
        );
    }

    #[test]
    fn the_hash_is_stable_and_tells_grids_apart() {
        assert_eq!(grid_hash("", ""), "af63bd4c8601b7df");
        assert_ne!(grid_hash("m = 1", "0.1.0"), grid_hash("m = 2", "0.1.0"));
        assert_ne!(grid_hash("m = 1", "0.1.0"), grid_hash("m = 1", "0.2.0"));
    }
}
