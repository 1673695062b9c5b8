//! msd-sweep: parameter sweeps of the mass-spring-damper oscillator into Parquet.
//!
//! The data flows one way:
//!
//! ```text
//! grid.toml ─► grid     parse (unknown keys refused) → validate → Grid
//!           ─► sweep    [0, rows) in chunks, evaluated in parallel, delivered in order
//!           ─► kernel   chunk of points → one Vec per column (system metrics hoisted)
//!           ─► physics  pure closed forms
//!           ─► pages    on the same worker: per-row columns → compressed Parquet pages
//!           ─► sink     row groups: run columns encoded directly, pages collected
//!                       → file thread → direct   aligned buffers, O_DIRECT writer thread
//!                       → hidden temp file → fsync → rename
//! ```
//!
//! [`run`] reads top-down as that pipeline.
//!
//! The library's API: [`Grid`] and its parsing ([`grid`]), [`run`] with
//! [`RunOptions`] and [`Summary`], [`Error`], the column registry
//! ([`columns`], [`models`]), the closed forms ([`physics`]) and the engine's
//! in-memory evaluation ([`engine`]). The Parquet writer is internal:
//! [`output`] shows only a table's layout, the codecs and the write error.

#![deny(missing_docs)]

pub mod columns;
pub mod engine;
pub mod error;
pub mod grid;
pub mod models;
pub mod output;
pub mod physics;
pub mod shard;

use std::path::{Path, PathBuf};

pub use engine::cube::{Axis, Cube, CubeError, evaluate, evaluate_with_limit};
pub use engine::estimate::SizeEstimate;
pub use error::{Error, GridError, GridErrors};
pub use grid::Grid;
pub use output::commit::remove_temp_files_on_signals;
pub use physics::sdof::DampingClass;

/// How to run a sweep, beyond what the grid file says.
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    /// Output path; `None` uses the grid's `output`.
    pub output: Option<PathBuf>,
    /// The trajectory table's path; `None` uses the grid's `[trajectory]
    /// output`, else the default beside the output
    /// (`output::trajectory::default_path`). Only for a grid with a
    /// trajectory table.
    pub trajectory_output: Option<PathBuf>,
    /// The grid file the grid was read from, when there is one: no output
    /// may replace it.
    pub grid_path: Option<PathBuf>,
    /// Replace an existing output (only once the new one is complete).
    pub overwrite: bool,
    /// Write the output through the page cache instead of with direct I/O
    /// (which is used where the file system allows it). The bytes are the same.
    pub buffered_io: bool,
    /// Evaluate only this shard, into its part of the dataset directory
    /// ([`dataset_dir`]).
    pub shard: Option<shard::Shard>,
}

/// What a finished sweep wrote.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Summary {
    /// The output file.
    pub path: PathBuf,
    /// Rows written.
    pub rows: u64,
    /// The trajectory table and its rows, when the grid has one.
    pub trajectory: Option<(PathBuf, u64)>,
    /// Whether a shard's part was already complete, and left as it was.
    pub skipped: bool,
}

/// What `msd-sweep status DIR` reports of a dataset directory.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DatasetStatus {
    /// The shard count of the dataset's grid.
    pub count: u64,
    /// The indices of the complete parts.
    pub complete: Vec<u64>,
    /// The indices without a complete part.
    pub missing: Vec<u64>,
    /// Part files that are not complete parts of the dataset's grid: cut
    /// short, of another grid or shard count, or with other rows.
    pub stale: Vec<PathBuf>,
    /// Rows in the complete parts, and in the whole grid.
    pub rows_present: u64,
    /// See [`DatasetStatus::rows_present`].
    pub rows_expected: u64,
}

impl DatasetStatus {
    /// Whether every shard has its complete part.
    pub fn is_complete(&self) -> bool {
        self.missing.is_empty()
    }

    /// The missing indices in Slurm's `--array=` syntax (`3,7-9`).
    pub fn missing_array(&self) -> String {
        let mut out: Vec<String> = Vec::new();
        let mut i = 0;
        while i < self.missing.len() {
            let mut j = i;
            while j + 1 < self.missing.len() && self.missing[j + 1] == self.missing[j] + 1 {
                j += 1;
            }
            out.push(if i == j {
                self.missing[i].to_string()
            } else {
                format!("{}-{}", self.missing[i], self.missing[j])
            });
            i = j + 1;
        }
        out.join(",")
    }
}

/// The state of the sharded dataset in `dir`: the dataset's grid is the one
/// most parts belong to (by grid hash); a part is complete when it belongs to
/// it, has its shard count and the rows of its shard.
pub fn dataset_status(dir: &Path) -> Result<DatasetStatus, Error> {
    let mut parts: Vec<(PathBuf, Option<output::dataset::PartInfo>)> = Vec::new();
    if let Ok(entries) = std::fs::read_dir(dir) {
        for e in entries.flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            if name.starts_with("part-") && name.ends_with(".parquet") {
                let path = e.path();
                let info = output::dataset::read_part(&path);
                parts.push((path, info));
            }
        }
    }
    parts.sort_by(|a, b| a.0.cmp(&b.0));
    // The grid most parts belong to.
    let mut votes: std::collections::BTreeMap<&str, usize> = Default::default();
    for info in parts.iter().filter_map(|p| p.1.as_ref()) {
        *votes.entry(info.hash.as_str()).or_default() += 1;
    }
    let Some((hash, _)) = votes.iter().max_by_key(|(_, n)| **n) else {
        return Err(Error::EmptyDataset(dir.to_owned()));
    };
    let reference = parts
        .iter()
        .filter_map(|p| p.1.as_ref())
        .find(|i| i.hash == *hash)
        .expect("a part of the voted grid")
        .clone();
    let grid = grid::parse(
        &reference.grid,
        "status",
        grid::Limits { max_rows: u64::MAX },
    )
    .map_err(|_| Error::EmptyDataset(dir.to_owned()))?;
    let count = reference.count;
    let mut complete = Vec::new();
    let mut stale = Vec::new();
    let mut rows_present = 0;
    for (path, info) in &parts {
        let ok = info.as_ref().filter(|i| {
            i.hash == reference.hash
                && i.count == count
                && i.index < count
                && {
                    let r = shard::Shard {
                        index: i.index,
                        count,
                    }
                    .range(grid.rows);
                    r.end - r.start == i.rows
                }
                && path.file_name()
                    == Some(std::ffi::OsStr::new(
                        &shard::Shard {
                            index: i.index,
                            count,
                        }
                        .part_name(),
                    ))
        });
        match ok {
            Some(i) if !complete.contains(&i.index) => {
                complete.push(i.index);
                rows_present += i.rows;
            }
            _ => stale.push(path.clone()),
        }
    }
    complete.sort_unstable();
    let missing = (0..count)
        .filter(|i| complete.binary_search(i).is_err())
        .collect();
    Ok(DatasetStatus {
        count,
        complete,
        missing,
        stale,
        rows_present,
        rows_expected: grid.rows,
    })
}

/// The dataset directory of a sharded run: `-o`, or the grid's output name
/// without `.parquet`.
pub fn dataset_dir(grid: &Grid, options: &RunOptions) -> PathBuf {
    options.output.clone().unwrap_or_else(|| {
        if grid.output.extension().is_some_and(|e| e == "parquet") {
            grid.output.with_extension("")
        } else {
            grid.output.clone()
        }
    })
}

/// The output path of `grid` under `options`.
pub fn output_path(grid: &Grid, options: &RunOptions) -> PathBuf {
    options
        .output
        .clone()
        .unwrap_or_else(|| grid.output.clone())
}

/// The trajectory table's path, when the grid has one: the option's
/// `trajectory_output`, else its own `output`, else the metrics output's name
/// followed by `-trajectory` (`output::trajectory::default_path`).
pub fn trajectory_path(grid: &Grid, options: &RunOptions) -> Option<PathBuf> {
    let t = grid.trajectory.as_ref()?;
    Some(
        options
            .trajectory_output
            .clone()
            .or_else(|| t.output.clone())
            .unwrap_or_else(|| output::trajectory::default_path(&output_path(grid, options))),
    )
}

/// The phase of a run a progress report is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    /// The metrics table, of [`Grid::rows`] rows.
    Metrics,
    /// The trajectory table, of [`grid::Trajectory::rows`] rows, written
    /// after the metrics table.
    Trajectory,
}

/// Checks, before anything is written, that the outputs of `grid` under
/// `options` can be written: a trajectory path only for a grid with a
/// trajectory table, the two tables on different files, and each output
/// either absent or a regular file that is not the grid file (replaced only
/// with `overwrite`). [`run`] calls it first.
pub fn check_outputs(grid: &Grid, options: &RunOptions) -> Result<(), Error> {
    if let Some(tp) = &options.trajectory_output
        && grid.trajectory.is_none()
    {
        return Err(Error::TrajectoryOutputWithoutTable(tp.clone()));
    }
    let path = output_path(grid, options);
    let traj_path = trajectory_path(grid, options);
    if let Some(tp) = &traj_path
        && same_file_name(&path, tp)
    {
        return Err(Error::OutputClash(path));
    }
    let targets =
        std::iter::once(("output", path)).chain(traj_path.map(|t| ("trajectory output", t)));
    for (role, p) in targets {
        let exists =
            output::target::check_target(&p, options.grid_path.as_deref()).map_err(|reason| {
                Error::Unwritable {
                    role,
                    path: p.clone(),
                    reason,
                }
            })?;
        if exists && !options.overwrite {
            return Err(Error::OutputExists(p));
        }
    }
    Ok(())
}

/// Runs the whole sweep of `grid` into its Parquet file, calling `progress`
/// with the phase and the number of its rows written so far (the metrics
/// table's, then, from 0, the trajectory table's). Uses the current rayon pool.
pub fn run(
    grid: &Grid,
    options: &RunOptions,
    mut progress: impl FnMut(Phase, u64) + Send,
) -> Result<Summary, Error> {
    if let Some(shard) = options.shard {
        return run_shard(grid, options, shard, |done| progress(Phase::Metrics, done));
    }
    check_outputs(grid, options)?;
    let path = output_path(grid, options);
    let traj_path = trajectory_path(grid, options);
    let layout = engine::layout::metrics(grid);
    let mut sink = output::sink::ParquetSink::create(&path, &layout, !options.buffered_io)
        .map_err(|e| sink_error(&path, e))?;
    let mut done = 0;
    let pages = sink.page_encoder();
    engine::sweep::run_staged(
        grid,
        |chunk, p| pages.encode(chunk, p),
        |chunk, p| {
            sink.write(chunk, p)?;
            done += chunk.len() as u64;
            progress(Phase::Metrics, done);
            Ok(())
        },
    )
    .map_err(|e| sink_error(&path, e))?;
    // Both tables are renamed into place together once both are complete:
    // a failure or a signal in the trajectory phase leaves neither.
    let mut sealed = vec![sink.seal().map_err(|e| sink_error(&path, e))?];
    let trajectory = match (&grid.trajectory, traj_path) {
        (Some(t), Some(tp)) => {
            let sealed_trajectory =
                write_trajectory(grid, t, &tp, |done| progress(Phase::Trajectory, done))
                    .map_err(|e| sink_error(&tp, e))?;
            sealed.push(sealed_trajectory);
            Some((tp, t.rows))
        }
        _ => None,
    };
    output::commit::commit_all(sealed).map_err(|e| sink_error(&path, e))?;
    Ok(Summary {
        path,
        rows: grid.rows,
        trajectory,
        skipped: false,
    })
}

/// One shard of `grid` into its part of the dataset directory: skipped when
/// the part is already complete for this grid, refused when it belongs to
/// another (unless `overwrite`), replaced when it was cut short. Written
/// with the same temporary file, fsync and rename as a whole run.
fn run_shard(
    grid: &Grid,
    options: &RunOptions,
    shard: shard::Shard,
    mut progress: impl FnMut(u64) + Send,
) -> Result<Summary, Error> {
    use output::dataset::{self, PartState};
    if grid.trajectory.is_some() {
        return Err(Error::ShardedTrajectory);
    }
    let dir = dataset_dir(grid, options);
    if dir.exists() && !dir.is_dir() {
        return Err(Error::DatasetNotDirectory(dir));
    }
    std::fs::create_dir_all(&dir).map_err(|source| Error::CannotCreate {
        path: dir.clone(),
        source,
    })?;
    let points = shard.range(grid.rows);
    let rows = points.end - points.start;
    let path = dir.join(shard.part_name());
    let version = env!("CARGO_PKG_VERSION");
    let hash = shard::grid_hash(&grid.source, version);
    match dataset::part_state(&path, &hash, rows) {
        PartState::Complete if !options.overwrite => {
            return Ok(Summary {
                path,
                rows,
                trajectory: None,
                skipped: true,
            });
        }
        PartState::Foreign(found) if !options.overwrite => {
            return Err(Error::ForeignPart { path, found, hash });
        }
        _ => {}
    }
    let mut grid = grid.clone();
    grid.row_group_rows = shard::row_group_rows(grid.row_group_rows, rows);
    let grid = &grid;
    let mut layout = engine::layout::metrics(grid);
    layout.metadata.extend([
        (dataset::META_GRID_HASH.to_owned(), hash),
        (
            dataset::META_SHARD_INDEX.to_owned(),
            shard.index.to_string(),
        ),
        (
            dataset::META_SHARD_COUNT.to_owned(),
            shard.count.to_string(),
        ),
        (
            dataset::META_POINT_START.to_owned(),
            points.start.to_string(),
        ),
        (dataset::META_POINT_END.to_owned(), points.end.to_string()),
    ]);
    let mut sink = output::sink::ParquetSink::create(&path, &layout, !options.buffered_io)
        .map_err(|e| sink_error(&path, e))?;
    let mut done = 0;
    let pages = sink.page_encoder();
    engine::sweep::run_staged_range(
        grid,
        points,
        |chunk, p| pages.encode(chunk, p),
        |chunk, p| {
            sink.write(chunk, p)?;
            done += chunk.len() as u64;
            progress(done);
            Ok(())
        },
    )
    .map_err(|e| sink_error(&path, e))?;
    let sealed = sink.seal().map_err(|e| sink_error(&path, e))?;
    output::commit::commit_all(vec![sealed]).map_err(|e| sink_error(&path, e))?;
    Ok(Summary {
        path,
        rows,
        trajectory: None,
        skipped: false,
    })
}

/// Computes the trajectory table of `grid` batch by batch and writes it
/// beside `path`, sealed for the commit, calling `progress` with the rows
/// written so far (0 first).
fn write_trajectory(
    grid: &Grid,
    traj: &grid::Trajectory,
    path: &Path,
    mut progress: impl FnMut(u64),
) -> Result<output::commit::Sealed, output::SinkError> {
    let layout = engine::layout::trajectory(grid);
    let mut writer = output::trajectory::TrajectoryWriter::create(path, &layout)?;
    let (mut done, nt) = (0, traj.t.len() as u64);
    progress(done);
    for points in engine::trajectory::batches(grid, traj) {
        done += (points.end - points.start) * nt;
        writer.write(engine::trajectory::evaluate(grid, traj, points))?;
        progress(done);
    }
    writer.seal()
}

/// Whether two output paths name the same file (compared after resolving
/// them against the working directory, without requiring them to exist).
fn same_file_name(a: &Path, b: &Path) -> bool {
    let resolve = |p: &Path| {
        let abs = std::path::absolute(p).unwrap_or_else(|_| p.to_owned());
        match (
            abs.parent().and_then(|d| d.canonicalize().ok()),
            abs.file_name(),
        ) {
            (Some(dir), Some(name)) => dir.join(name),
            _ => abs,
        }
    };
    resolve(a) == resolve(b)
}

fn sink_error(path: &Path, e: output::SinkError) -> Error {
    match e {
        output::SinkError::Create(source) => Error::CannotCreate {
            path: path.to_owned(),
            source,
        },
        source => Error::Write {
            path: path.to_owned(),
            source,
        },
    }
}

/// The estimated sizes of `grid`'s output files: exact for small tables,
/// otherwise scaled from a sample of rows written by the real writers in
/// memory (see [`engine::estimate`]). Nothing is written to disk.
pub fn estimated_size(grid: &Grid) -> SizeEstimate {
    engine::estimate::estimate(grid)
}
