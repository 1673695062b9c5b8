//! `msd-sweep [run] GRID.toml`: a sweep into Parquet.

use std::path::PathBuf;

use clap::{Args, ValueEnum};

use super::exit::report;
use super::{dry_run, fail, out, progress::Progress, space};
use crate::error::exit;
use crate::grid::{self, Limits};
use crate::shard::Shard;
use crate::{Error, WriteOptions};

/// The per-row float columns' encoding (`--float-encoding`).
#[derive(ValueEnum, Clone, Copy, Debug)]
pub(super) enum FloatEncodingArg {
    /// Each float's bytes split into eight streams (smaller; the default).
    #[value(name = "byte_stream_split", alias = "byte-stream-split")]
    ByteStreamSplit,
    /// Plain little-endian floats, for readers without BYTE_STREAM_SPLIT
    /// (such as fastparquet).
    Plain,
}

/// The arguments of a run.
#[derive(Args, Debug)]
pub(super) struct RunArgs {
    /// The grid file (TOML).
    #[arg(required = true)]
    grid: Option<PathBuf>,
    /// Output path (default: the grid's `output`, or `<grid stem>.parquet`).
    /// Must be a regular file or not exist.
    #[arg(short, long)]
    output: Option<PathBuf>,
    /// The trajectory table's path, for a grid with a [trajectory] table
    /// (default: its `output`, or the output's name + `-trajectory`:
    /// out.parquet -> out-trajectory.parquet, out -> out-trajectory.parquet).
    #[arg(long, value_name = "PATH")]
    trajectory_output: Option<PathBuf>,
    /// Worker threads (default: one per core).
    #[arg(long, value_parser = threads)]
    threads: Option<usize>,
    /// Replace an existing output, once the new one is complete.
    #[arg(long)]
    overwrite: bool,
    /// Validate and describe the sweep without writing anything.
    #[arg(long)]
    dry_run: bool,
    /// Write through the page cache (default: direct I/O where the file
    /// system allows it; the bytes are the same).
    #[arg(long)]
    buffered_io: bool,
    /// Refuse grids with more combinations than this (with --shard: more
    /// rows in the shard); 1e9 and 10_000 are accepted as in grid files.
    #[arg(long, default_value_t = grid::DEFAULT_MAX_ROWS, value_parser = max_rows)]
    max_rows: u64,
    /// Write even when the estimated size exceeds the free space of the
    /// output's file system.
    #[arg(long)]
    no_space_check: bool,
    /// Evaluate only shard I of N (I/N, 0 <= I < N) into
    /// DIR/part-IIIII-of-NNNNN.parquet, DIR being -o or the grid's output
    /// name without .parquet; `auto` takes I and N from Slurm's array
    /// variables, or I from JOB_COMPLETION_INDEX (Kubernetes) or
    /// AWS_BATCH_JOB_ARRAY_INDEX (AWS Batch) with --shards N.
    #[arg(long, value_name = "I/N|auto")]
    shard: Option<String>,
    /// The shard count, for --shard auto where the scheduler does not
    /// export it.
    #[arg(long, value_name = "N", requires = "shard")]
    shards: Option<u64>,
    /// The per-row float columns' encoding, over the grid's [output]
    /// float_encoding.
    #[arg(long, value_name = "ENC")]
    float_encoding: Option<FloatEncodingArg>,
}

/// Runs the sweep `args` describe; returns the exit code.
pub(super) fn run(args: RunArgs) -> i32 {
    match sweep(args) {
        Ok(()) => exit::OK,
        Err(Failure::Library(e)) => report(&e),
        Err(Failure::Command(code, msg)) => fail(code, msg),
    }
}

/// Why a run stopped: the library's error, or the command's own check.
enum Failure {
    Library(Error),
    Command(i32, String),
}

impl From<Error> for Failure {
    fn from(e: Error) -> Self {
        Failure::Library(e)
    }
}

/// The shard `--shard` and `--shards` name, if any.
fn shard_of(args: &RunArgs) -> Result<Option<Shard>, Error> {
    Ok(match args.shard.as_deref() {
        None => None,
        Some("auto") => Some(
            Shard::from_env(|name| std::env::var(name).ok(), args.shards)
                .map_err(|e| Error::Shard(format!("--shard auto: {e}")))?,
        ),
        Some(spec) if args.shards.is_some() => {
            return Err(Error::Shard(format!(
                "--shards goes with --shard auto; --shard {spec} names its count itself"
            )));
        }
        Some(spec) => Some(
            Shard::parse(spec)
                .map_err(|e| Error::Shard(format!("--shard {e}; or --shard auto")))?,
        ),
    })
}

fn sweep(args: RunArgs) -> Result<(), Failure> {
    let grid_path = args.grid.clone().expect("clap requires the grid");
    let shard = shard_of(&args)?;
    // --max-rows applies to a shard's rows; the whole grid only to u64.
    let limits = Limits {
        max_rows: if shard.is_some() {
            u64::MAX
        } else {
            args.max_rows
        },
    };
    let mut grid = grid::load(&grid_path, limits).map_err(Error::from)?;
    for w in grid.design.iter().flat_map(|d| &d.warnings) {
        eprintln!("msd-sweep: warning: {w}");
    }
    match args.float_encoding {
        Some(FloatEncodingArg::Plain) => grid.float_encoding = crate::table::FloatEncoding::Plain,
        Some(FloatEncodingArg::ByteStreamSplit) => {
            grid.float_encoding = crate::table::FloatEncoding::ByteStreamSplit
        }
        None => {}
    }
    if let Some(s) = shard {
        let r = s.range(grid.rows);
        if r.end - r.start > args.max_rows {
            return Err(Error::Shard(format!(
                "shard {}/{} has {} rows, more than --max-rows {}: use more shards or raise --max-rows",
                s.index,
                s.count,
                r.end - r.start,
                args.max_rows
            ))
            .into());
        }
    }
    let options = WriteOptions {
        output: args.output.clone(),
        trajectory_output: args.trajectory_output.clone(),
        grid_path: Some(grid_path),
        overwrite: args.overwrite,
        buffered_io: args.buffered_io,
        shard,
        stop: None,
    };
    if args.dry_run {
        crate::check_options(&grid, &options)?;
        let space = space::Space::of(&grid, &options, shard);
        out::print(&dry_run::report(&grid, &options, &space));
        return Ok(());
    }
    // The global pool, so that the sweep's consumer runs on this thread and
    // never holds one of the workers while it waits for the disk.
    rayon::ThreadPoolBuilder::new()
        .num_threads(args.threads.unwrap_or(0))
        .build_global()
        .expect("the thread pool is built once");
    // After the pool: the check may estimate the size, which runs on it.
    if !args.no_space_check {
        space::check(&grid, &options, shard).map_err(|(code, msg)| Failure::Command(code, msg))?;
    }
    let mut progress = Progress::new(&grid, shard);
    let summary = crate::write(&grid, &options, |phase, done| progress.update(phase, done))?;
    progress.bar.finish_and_clear();
    if summary.skipped {
        eprintln!(
            "msd-sweep: {} is already complete for this grid ({} rows): skipped",
            summary.path.display(),
            summary.rows
        );
        return Ok(());
    }
    eprintln!(
        "msd-sweep: wrote {} rows to {}",
        summary.rows,
        summary.path.display()
    );
    if let Some((path, rows)) = &summary.trajectory {
        eprintln!(
            "msd-sweep: wrote {rows} trajectory rows to {}",
            path.display()
        );
    }
    Ok(())
}

/// `--threads`: 0 workers could not run the sweep, so it is a usage error
/// (64) before anything starts.
fn threads(s: &str) -> Result<usize, String> {
    match s.parse::<usize>() {
        Ok(0) => Err("must be 1 or more; leave --threads out for one worker per core".into()),
        Ok(n) => Ok(n),
        Err(e) => Err(format!("{e}; give a whole number of threads")),
    }
}

/// `--max-rows`: a limit of 0 would refuse every grid, so it is a usage
/// error (64), not an invalid grid.
fn max_rows(s: &str) -> Result<u64, String> {
    match grid::parse_count(s) {
        Ok(0) => Err(format!(
            "must be 1 or more (the default is {})",
            grid::DEFAULT_MAX_ROWS
        )),
        Ok(n) => Ok(n),
        Err(e) => Err(format!("{e}; give a whole number of rows")),
    }
}
