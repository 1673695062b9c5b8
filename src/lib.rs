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
pub mod dataset;
pub mod engine;
pub mod error;
pub mod grid;
pub mod models;
pub mod output;
pub mod physics;
pub mod shard;
pub mod table;
pub mod view;
pub mod write;

use std::path::{Path, PathBuf};

pub use dataset::DatasetStatus;
pub use engine::cube::{Axis, Cube, CubeError, evaluate, evaluate_with_limit};
pub use error::{Error, GridError, GridErrors};
pub use grid::Grid;
pub use output::commit::remove_temp_files_on_signals;
pub use physics::sdof::DampingClass;
pub use write::estimate::SizeEstimate;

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

/// The state of the sharded dataset in `dir` (see [`dataset`]): writes its
/// `_SUCCESS` when it is complete, and verifies it on later calls.
pub fn dataset_status(dir: &Path) -> Result<DatasetStatus, Error> {
    dataset::status(dir).map_err(|e| match e {
        dataset::DatasetError::Empty(dir) => Error::EmptyDataset(dir),
        dataset::DatasetError::Io { path, source } => Error::DatasetRead { path, source },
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
        return run_shard(grid, options, shard, progress);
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
            let sealed_trajectory = write_trajectory(
                grid,
                t,
                &engine::layout::trajectory(grid),
                0..grid.rows,
                &tp,
                |done| progress(Phase::Trajectory, done),
            )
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

/// One shard of `grid` into its part of the dataset directory, and for a
/// grid with a trajectory table, its part of the trajectory's directory:
/// skipped when the parts are already complete for this grid, refused when
/// one belongs to another (unless `overwrite`), replaced when cut short.
/// Written with the same temporary files, fsync and rename as a whole run,
/// both parts renamed into place together.
fn run_shard(
    grid: &Grid,
    options: &RunOptions,
    shard: shard::Shard,
    mut progress: impl FnMut(Phase, u64) + Send,
) -> Result<Summary, Error> {
    use output::dataset::{self, PartState};
    if let Some(tp) = &options.trajectory_output
        && grid.trajectory.is_none()
    {
        return Err(Error::TrajectoryOutputWithoutTable(tp.clone()));
    }
    let dir = dataset_dir(grid, options);
    let traj_dir = trajectory_dataset_dir(grid, options, &dir);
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
        .map(|(t, d)| (t, d.join(shard.part_name()), rows * t.t.len() as u64));
    // The float encoding can come from the command line: a part of the
    // other encoding (other bytes, the same values) is another sweep's.
    let version = match grid.float_encoding {
        table::FloatEncoding::ByteStreamSplit => env!("CARGO_PKG_VERSION").to_owned(),
        table::FloatEncoding::Plain => format!("{}+plain", env!("CARGO_PKG_VERSION")),
    };
    let hash = shard::grid_hash(&grid.source, &version);
    let mut complete = true;
    for (p, r) in std::iter::once((&path, rows)).chain(traj_part.iter().map(|t| (&t.1, t.2))) {
        match dataset::part_state(p, &hash, r) {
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
    let trajectory = traj_part.as_ref().map(|t| (t.1.clone(), t.2));
    if complete && !options.overwrite {
        return Ok(Summary {
            path,
            rows,
            trajectory,
            skipped: true,
        });
    }
    for d in std::iter::once(&dir).chain(&traj_dir) {
        std::fs::create_dir_all(d).map_err(|source| Error::CannotCreate {
            path: d.clone(),
            source,
        })?;
    }
    let mut grid = grid.clone();
    grid.row_group_rows = shard::row_group_rows(grid.row_group_rows, rows);
    let grid = &grid;
    let part_metadata = |table: &str| {
        [
            (dataset::META_GRID_HASH, hash.clone()),
            (dataset::META_SHARD_INDEX, shard.index.to_string()),
            (dataset::META_SHARD_COUNT, shard.count.to_string()),
            (dataset::META_POINT_START, points.start.to_string()),
            (dataset::META_POINT_END, points.end.to_string()),
            (dataset::META_TABLE, table.to_owned()),
        ]
        .map(|(k, v)| (k.to_owned(), v))
    };
    let mut layout = engine::layout::metrics(grid);
    layout
        .metadata
        .extend(part_metadata(dataset::TABLE_METRICS));
    if let Some(td) = &traj_dir {
        layout.metadata.push((
            dataset::META_TRAJECTORY_DIR.to_owned(),
            shard::relative_path(&dir, td)
                .to_string_lossy()
                .into_owned(),
        ));
    }
    let mut sink = output::sink::ParquetSink::create(&path, &layout, !options.buffered_io)
        .map_err(|e| sink_error(&path, e))?;
    let mut done = 0;
    let pages = sink.page_encoder();
    engine::sweep::run_staged_range(
        grid,
        points.clone(),
        |chunk, p| pages.encode(chunk, p),
        |chunk, p| {
            sink.write(chunk, p)?;
            done += chunk.len() as u64;
            progress(Phase::Metrics, done);
            Ok(())
        },
    )
    .map_err(|e| sink_error(&path, e))?;
    let mut sealed = vec![sink.seal().map_err(|e| sink_error(&path, e))?];
    if let Some((t, tp, _)) = &traj_part {
        let mut layout = engine::layout::trajectory(grid);
        layout
            .metadata
            .extend(part_metadata(dataset::TABLE_TRAJECTORY));
        sealed.push(
            write_trajectory(grid, t, &layout, points, tp, |done| {
                progress(Phase::Trajectory, done)
            })
            .map_err(|e| sink_error(tp, e))?,
        );
    }
    output::commit::commit_all(sealed).map_err(|e| sink_error(&path, e))?;
    Ok(Summary {
        path,
        rows,
        trajectory,
        skipped: false,
    })
}

/// The trajectory's dataset directory of a sharded run of a grid with a
/// trajectory table: `--trajectory-output`, else the grid's `[trajectory]
/// output` without `.parquet`, else the metrics' directory followed by
/// `-trajectory` ([`shard::trajectory_dir`]).
pub fn trajectory_dataset_dir(grid: &Grid, options: &RunOptions, dir: &Path) -> Option<PathBuf> {
    let t = grid.trajectory.as_ref()?;
    Some(
        options
            .trajectory_output
            .clone()
            .or_else(|| {
                t.output.as_ref().map(|o| {
                    if o.extension().is_some_and(|e| e == "parquet") {
                        o.with_extension("")
                    } else {
                        o.clone()
                    }
                })
            })
            .unwrap_or_else(|| shard::trajectory_dir(dir)),
    )
}

/// Computes the trajectory table of `grid` at `points` batch by batch, in
/// `layout`, and writes it
/// beside `path`, sealed for the commit, calling `progress` with the rows
/// written so far (0 first).
fn write_trajectory(
    grid: &Grid,
    traj: &grid::Trajectory,
    layout: &table::Layout,
    points: std::ops::Range<u64>,
    path: &Path,
    mut progress: impl FnMut(u64),
) -> Result<output::commit::Sealed, output::SinkError> {
    let mut writer = output::trajectory::TrajectoryWriter::create(path, layout)?;
    let (mut done, nt) = (0, traj.t.len() as u64);
    progress(done);
    for points in engine::trajectory::batches(traj, points) {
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
/// memory (see [`write::estimate`]). Nothing is written to disk.
pub fn estimated_size(grid: &Grid) -> SizeEstimate {
    write::estimate::estimate(grid)
}
