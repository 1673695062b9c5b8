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

#![deny(missing_docs)]

pub mod columns;
pub mod engine;
pub mod error;
pub mod grid;
pub mod models;
pub mod output;
pub mod physics;

use std::path::{Path, PathBuf};

pub use engine::estimate::SizeEstimate;
pub use error::{Error, GridError};
pub use grid::Grid;

/// How to run a sweep, beyond what the grid file says.
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    /// Output path; `None` uses the grid's `output`.
    pub output: Option<PathBuf>,
    /// Replace an existing output (only once the new one is complete).
    pub overwrite: bool,
    /// Write the output through the page cache instead of with direct I/O
    /// (which is used where the file system allows it). The bytes are the same.
    pub buffered_io: bool,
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
}

/// The output path of `grid` under `options`.
pub fn output_path(grid: &Grid, options: &RunOptions) -> PathBuf {
    options
        .output
        .clone()
        .unwrap_or_else(|| grid.output.clone())
}

/// The trajectory table's path, when the grid has one: its own `output`, or
/// the metrics output's name followed by `-trajectory`.
pub fn trajectory_path(grid: &Grid, options: &RunOptions) -> Option<PathBuf> {
    let t = grid.trajectory.as_ref()?;
    Some(
        t.output
            .clone()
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

/// Runs the whole sweep of `grid` into its Parquet file, calling `progress`
/// with the phase and the number of its rows written so far (the metrics
/// table's, then, from 0, the trajectory table's). Uses the current rayon pool.
pub fn run(
    grid: &Grid,
    options: &RunOptions,
    mut progress: impl FnMut(Phase, u64) + Send,
) -> Result<Summary, Error> {
    let path = output_path(grid, options);
    let traj_path = trajectory_path(grid, options);
    if let Some(tp) = &traj_path
        && same_file_name(&path, tp)
    {
        return Err(Error::OutputClash(path));
    }
    for p in std::iter::once(&path).chain(&traj_path) {
        if !options.overwrite && p.exists() {
            return Err(Error::OutputExists(p.clone()));
        }
    }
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
    let path = sink.finish().map_err(|e| sink_error(&path, e))?;
    let trajectory = match (&grid.trajectory, traj_path) {
        (Some(t), Some(tp)) => {
            let written = write_trajectory(grid, t, &tp, |done| progress(Phase::Trajectory, done))
                .map_err(|e| sink_error(&tp, e))?;
            Some((written, t.rows))
        }
        _ => None,
    };
    Ok(Summary {
        path,
        rows: grid.rows,
        trajectory,
    })
}

/// Computes the trajectory table of `grid` batch by batch and writes it to
/// `path`, calling `progress` with the rows written so far (0 first).
fn write_trajectory(
    grid: &Grid,
    traj: &grid::Trajectory,
    path: &Path,
    mut progress: impl FnMut(u64),
) -> Result<PathBuf, output::SinkError> {
    let layout = engine::layout::trajectory(grid);
    let mut writer = output::trajectory::TrajectoryWriter::create(path, &layout)?;
    let (mut done, nt) = (0, traj.t.len() as u64);
    progress(done);
    for points in engine::trajectory::batches(grid, traj) {
        done += (points.end - points.start) * nt;
        writer.write(engine::trajectory::evaluate(grid, traj, points))?;
        progress(done);
    }
    writer.finish()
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
        output::SinkError::Write(message) => Error::Write {
            path: path.to_owned(),
            message,
        },
    }
}

/// The estimated sizes of `grid`'s output files: exact for small tables,
/// otherwise scaled from a sample of rows written by the real writers in
/// memory (see [`engine::estimate`]). Nothing is written to disk.
pub fn estimated_size(grid: &Grid) -> SizeEstimate {
    engine::estimate::estimate(grid)
}
