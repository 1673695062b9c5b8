//! The write pipeline: a grid's sweep into its files.
//!
//! [`write()`] checks the outputs, then runs one pipeline for a whole sweep and
//! for a shard alike: the metrics table through the sink (the sweep's chunks
//! encoded on the workers, row groups to the file thread), then the
//! trajectory table batch by batch, then both renamed into place together
//! ([`crate::output`]'s commit). A shard differs only in what it plans: its
//! point range, its part paths in the dataset directories, the parts'
//! footer keys, and whether a complete part is left as it is.
//!
//! [`estimate`]: the files' sizes without writing them, from samples written
//! by the real writers into a byte counter.

pub mod estimate;

#[cfg(test)]
mod tests;

use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use crate::engine;
use crate::error::Error;
use crate::grid::{self, Grid};
use crate::output;
use crate::shard::{self, Shard, parts};
use crate::table::{FloatEncoding, Layout};
use estimate::SizeEstimate;

/// How to write a sweep, beyond what the grid file says.
#[derive(Clone, Debug, Default)]
pub struct WriteOptions {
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
    /// ([`shard::dataset_dir`]).
    pub shard: Option<Shard>,
    /// A stop request, checked between chunks: once it is true the run
    /// ends with [`Error::Interrupted`], its temporary files removed and
    /// nothing under the output's name (for a caller that handles its own
    /// signals, as the Python package does with Ctrl-C).
    pub stop: Option<Arc<AtomicBool>>,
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

/// The table of a write a progress report is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    /// The metrics table, of [`Grid::rows`] rows.
    Metrics,
    /// The trajectory table, of [`grid::Trajectory::rows`] rows, written
    /// after the metrics table.
    Trajectory,
}

/// The output path of `grid` under `options`.
pub fn output_path(grid: &Grid, options: &WriteOptions) -> PathBuf {
    options
        .output
        .clone()
        .unwrap_or_else(|| grid.output.clone())
}

/// The trajectory table's path, when the grid has one: the option's
/// `trajectory_output`, else its own `output`, else the metrics output's name
/// followed by `-trajectory` (`output::trajectory::default_path`).
pub fn trajectory_path(grid: &Grid, options: &WriteOptions) -> Option<PathBuf> {
    let t = grid.trajectory.as_ref()?;
    Some(
        options
            .trajectory_output
            .clone()
            .or_else(|| t.output.clone())
            .unwrap_or_else(|| output::trajectory::default_path(&output_path(grid, options))),
    )
}

/// Checks that `options` fit `grid`, before anything is read or written: a
/// trajectory path only for a grid with a trajectory table. [`write()`] calls
/// it first; a dry run calls it alone.
pub fn check_options(grid: &Grid, options: &WriteOptions) -> Result<(), Error> {
    match &options.trajectory_output {
        Some(tp) if grid.trajectory.is_none() => {
            Err(Error::TrajectoryOutputWithoutTable(tp.clone()))
        }
        _ => Ok(()),
    }
}

/// Checks, before anything is written, that the outputs of a whole sweep of
/// `grid` under `options` can be written: the options fit the grid
/// ([`check_options`]), the two tables are on different files, and each
/// output is either absent or a regular file that is not the grid file
/// (replaced only with `overwrite`). [`write()`] calls it first.
pub fn check_outputs(grid: &Grid, options: &WriteOptions) -> Result<(), Error> {
    check_options(grid, options)?;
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

/// Writes the sweep of `grid` into its Parquet files (or, with
/// [`WriteOptions::shard`], one shard into its parts), calling `progress`
/// with the phase and the number of its rows written so far (the metrics
/// table's, then, from 0, the trajectory table's). Uses the current rayon
/// pool.
///
/// ```
/// let grid = msd_sweep::Grid::from_toml_str(
///     "[parameters]\nm = 1.0\nk = 1.0\nc = [0.1, 0.5]\nwf = { start = 0.5, stop = 1.5, num = 11 }\n",
/// )?;
/// let dir = std::env::temp_dir().join(format!("msd-sweep-doc-{}", std::process::id()));
/// std::fs::create_dir_all(&dir).unwrap();
/// let options = msd_sweep::WriteOptions {
///     output: Some(dir.join("curves.parquet")),
///     ..Default::default()
/// };
/// let summary = msd_sweep::write(&grid, &options, |_phase, _rows| {}).unwrap();
/// assert_eq!(summary.rows, 22);
/// assert!(summary.path.exists());
/// std::fs::remove_dir_all(&dir).unwrap();
/// # Ok::<(), msd_sweep::GridErrors>(())
/// ```
pub fn write(
    grid: &Grid,
    options: &WriteOptions,
    progress: impl FnMut(Phase, u64) + Send,
) -> Result<Summary, Error> {
    match options.shard {
        None => {
            check_outputs(grid, options)?;
            let tables = whole_tables(grid, options);
            pipeline(grid, &tables, options, progress)?;
            Ok(tables.summary)
        }
        Some(shard) => {
            check_options(grid, options)?;
            match shard_tables(grid, options, shard)? {
                ShardPlan::Complete(summary) => Ok(summary),
                ShardPlan::Write(grid, tables) => {
                    pipeline(&grid, &tables, options, progress)?;
                    Ok(tables.summary)
                }
            }
        }
    }
}

/// What one run of the pipeline writes: the points, each table's path and
/// layout, and the summary to report once they are committed.
struct Tables {
    points: Range<u64>,
    metrics: (PathBuf, Layout),
    /// The trajectory table's path and layout, for a grid with one.
    trajectory: Option<(PathBuf, Layout)>,
    summary: Summary,
}

/// The tables of a whole sweep.
fn whole_tables(grid: &Grid, options: &WriteOptions) -> Tables {
    let path = output_path(grid, options);
    let trajectory = grid.trajectory.as_ref().zip(trajectory_path(grid, options));
    Tables {
        points: 0..grid.rows,
        metrics: (path.clone(), engine::layout::metrics(grid)),
        trajectory: trajectory
            .as_ref()
            .map(|(_, tp)| (tp.clone(), engine::layout::trajectory(grid))),
        summary: Summary {
            path,
            rows: grid.rows,
            trajectory: trajectory.map(|(t, tp)| (tp, t.rows)),
            skipped: false,
        },
    }
}

/// What a shard's run does: nothing, as its parts are complete, or write
/// these tables of this grid (the grid with the shard's row groups).
enum ShardPlan {
    Complete(Summary),
    Write(Box<Grid>, Tables),
}

/// One shard of `grid` into its part of the dataset directory, and for a
/// grid with a trajectory table, its part of the trajectory's directory:
/// skipped when the parts are already complete for this grid, refused when
/// one belongs to another (unless `overwrite`), replaced when cut short.
/// Written with the same temporary files, fsync and rename as a whole run,
/// both parts renamed into place together.
fn shard_tables(grid: &Grid, options: &WriteOptions, shard: Shard) -> Result<ShardPlan, Error> {
    use parts::PartState;
    let dir = shard::dataset_dir(grid, options.output.as_deref());
    let traj_dir = shard::trajectory_dataset_dir(grid, options.trajectory_output.as_deref(), &dir);
    if let Some(td) = &traj_dir
        && same_file_name(&dir, td)
    {
        return Err(Error::OutputClash(dir));
    }
    for d in std::iter::once(&dir).chain(&traj_dir) {
        if d.exists() && !d.is_dir() {
            return Err(Error::DatasetNotDirectory(d.clone()));
        }
    }
    let points = shard.range(grid.rows);
    let rows = points.end - points.start;
    let path = dir.join(shard.part_name());
    let traj_part = grid
        .trajectory
        .as_ref()
        .zip(traj_dir.as_ref())
        .map(|(t, d)| (d.join(shard.part_name()), rows * t.t.len() as u64));
    // The float encoding can come from the command line: a part of the
    // other encoding (other bytes, the same values) is another sweep's.
    let version = match grid.float_encoding {
        FloatEncoding::ByteStreamSplit => env!("CARGO_PKG_VERSION").to_owned(),
        FloatEncoding::Plain => format!("{}+plain", env!("CARGO_PKG_VERSION")),
    };
    let hash = shard::grid_hash(&grid.source, &version);
    let mut complete = true;
    for (p, r) in std::iter::once((&path, rows)).chain(traj_part.iter().map(|t| (&t.0, t.1))) {
        match parts::part_state(p, &hash, r) {
            PartState::Complete => {}
            PartState::Foreign(found) if !options.overwrite => {
                return Err(Error::ForeignPart {
                    path: p.clone(),
                    found,
                    hash,
                });
            }
            _ => complete = false,
        }
    }
    let summary = Summary {
        path: path.clone(),
        rows,
        trajectory: traj_part.clone(),
        skipped: false,
    };
    if complete && !options.overwrite {
        return Ok(ShardPlan::Complete(Summary {
            skipped: true,
            ..summary
        }));
    }
    for d in std::iter::once(&dir).chain(&traj_dir) {
        std::fs::create_dir_all(d).map_err(|source| Error::CannotCreate {
            path: d.clone(),
            source,
        })?;
    }
    let mut grid = grid.clone();
    grid.row_group_rows = shard::row_group_rows(grid.row_group_rows, rows);
    let part_metadata = |table: &str| {
        [
            (parts::META_GRID_HASH, hash.clone()),
            (parts::META_SHARD_INDEX, shard.index.to_string()),
            (parts::META_SHARD_COUNT, shard.count.to_string()),
            (parts::META_POINT_START, points.start.to_string()),
            (parts::META_POINT_END, points.end.to_string()),
            (parts::META_TABLE, table.to_owned()),
        ]
        .map(|(k, v)| (k.to_owned(), v))
    };
    let mut layout = engine::layout::metrics(&grid);
    layout.metadata.extend(part_metadata(parts::TABLE_METRICS));
    if let Some(td) = &traj_dir {
        layout.metadata.push((
            parts::META_TRAJECTORY_DIR.to_owned(),
            shard::relative_path(&dir, td)
                .to_string_lossy()
                .into_owned(),
        ));
    }
    let trajectory = traj_part.map(|(tp, _)| {
        let mut layout = engine::layout::trajectory(&grid);
        layout
            .metadata
            .extend(part_metadata(parts::TABLE_TRAJECTORY));
        (tp, layout)
    });
    let tables = Tables {
        points: points.clone(),
        metrics: (path, layout),
        trajectory,
        summary,
    };
    Ok(ShardPlan::Write(Box::new(grid), tables))
}

/// The pipeline: the metrics table of `tables.points` through the sink,
/// then the trajectory table of the same points, then both renamed into
/// place together once both are complete, so that a failure or a signal in
/// the trajectory phase leaves neither.
fn pipeline(
    grid: &Grid,
    tables: &Tables,
    options: &WriteOptions,
    mut progress: impl FnMut(Phase, u64) + Send,
) -> Result<(), Error> {
    let stopped = || {
        options
            .stop
            .as_ref()
            .is_some_and(|s| s.load(Ordering::Relaxed))
    };
    let (path, layout) = &tables.metrics;
    let mut sink = output::sink::ParquetSink::create(path, layout, !options.buffered_io)
        .map_err(|e| sink_error(path, e))?;
    let mut done = 0;
    let pages = sink.page_encoder();
    engine::sweep::for_each_chunk_staged(
        grid,
        tables.points.clone(),
        |chunk, p| pages.encode(chunk, p),
        |chunk, p| {
            if stopped() {
                return Err(output::SinkError::Stopped);
            }
            sink.write(chunk, p)?;
            done += chunk.len() as u64;
            progress(Phase::Metrics, done);
            Ok(())
        },
    )
    .map_err(|e| sink_error(path, e))?;
    let mut sealed = vec![sink.seal().map_err(|e| sink_error(path, e))?];
    if let (Some(t), Some((tp, layout))) = (&grid.trajectory, &tables.trajectory) {
        let points = tables.points.clone();
        let progress = |done| progress(Phase::Trajectory, done);
        sealed.push(
            write_trajectory(grid, t, layout, points, tp, progress, &stopped)
                .map_err(|e| sink_error(tp, e))?,
        );
    }
    output::commit::commit_all(sealed).map_err(|e| sink_error(path, e))?;
    Ok(())
}

/// Computes the trajectory table of `grid` at `points` batch by batch, in
/// `layout`, and writes it beside `path`, sealed for the commit, calling
/// `progress` with the rows written so far (0 first).
fn write_trajectory(
    grid: &Grid,
    traj: &grid::Trajectory,
    layout: &Layout,
    points: Range<u64>,
    path: &Path,
    mut progress: impl FnMut(u64),
    stopped: &dyn Fn() -> bool,
) -> Result<output::commit::Sealed, output::SinkError> {
    let mut writer = output::trajectory::TrajectoryWriter::create(path, layout)?;
    let (mut done, nt) = (0, traj.t.len() as u64);
    progress(done);
    for points in engine::trajectory::batches(traj, points) {
        if stopped() {
            return Err(output::SinkError::Stopped);
        }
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
        output::SinkError::Stopped => Error::Interrupted,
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
/// memory (see the `estimate` module). Nothing is written to disk.
pub fn estimated_size(grid: &Grid) -> SizeEstimate {
    estimate::estimate(grid)
}
