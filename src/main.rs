//! The `msd-sweep` command: parse arguments, run the pipeline, map errors to
//! the exit codes of SPEC §4.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

use clap::Parser;
use indicatif::{ProgressBar, ProgressStyle};
use msd_sweep::error::exit;
use msd_sweep::grid::{self, Limits};
use msd_sweep::{Grid, RunOptions};

/// Sweep damped oscillators over a parameter grid into Parquet.
#[derive(Parser, Debug)]
#[command(version, about)]
struct Cli {
    /// The grid file (TOML).
    grid: PathBuf,
    /// Output path (default: the grid's `output`, or <grid stem>.parquet).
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
    /// Refuse grids with more combinations than this.
    #[arg(long, default_value_t = grid::DEFAULT_MAX_ROWS, value_parser = max_rows)]
    max_rows: u64,
}

fn main() -> ExitCode {
    keep_freed_memory();
    // Before any other thread exists, so that every thread blocks the signals
    // and only the cleanup thread receives them.
    if let Err(e) = msd_sweep::remove_temp_files_on_signals() {
        eprintln!("msd-sweep: warning: interrupting will leave temporary files: {e}");
    }
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let code = if e.use_stderr() {
                exit::USAGE
            } else {
                exit::OK
            };
            let _ = e.print();
            return ExitCode::from(code as u8);
        }
    };
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("msd-sweep: error: {e}");
            ExitCode::from(e.exit_code() as u8)
        }
    }
}

fn run(cli: Cli) -> Result<(), msd_sweep::Error> {
    let grid = grid::load(
        &cli.grid,
        Limits {
            max_rows: cli.max_rows,
        },
    )?;
    let options = RunOptions {
        output: cli.output.clone(),
        trajectory_output: cli.trajectory_output.clone(),
        grid_path: Some(cli.grid.clone()),
        overwrite: cli.overwrite,
        buffered_io: cli.buffered_io,
    };
    if let Some(tp) = &options.trajectory_output
        && grid.trajectory.is_none()
    {
        return Err(msd_sweep::Error::TrajectoryOutputWithoutTable(tp.clone()));
    }
    if cli.dry_run {
        print_dry_run(&grid, &options);
        return Ok(());
    }
    // The global pool, so that the sweep's consumer runs on this thread and
    // never holds one of the workers while it waits for the disk.
    rayon::ThreadPoolBuilder::new()
        .num_threads(cli.threads.unwrap_or(0))
        .build_global()
        .expect("the thread pool is built once");
    let bar = progress_bar(grid.rows);
    let summary = msd_sweep::run(&grid, &options, |done| bar.set_position(done))?;
    bar.finish_and_clear();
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

/// A progress bar on stderr when it is a terminal, hidden otherwise.
fn progress_bar(rows: u64) -> ProgressBar {
    if !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(rows);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {human_pos}/{human_len} rows  {per_sec}  eta {eta}")
            .expect("valid template"),
    );
    bar.enable_steady_tick(Duration::from_millis(200));
    bar
}

fn print_dry_run(grid: &Grid, options: &RunOptions) {
    let path = msd_sweep::output_path(grid, options);
    println!("grid: valid ({} model)", grid.model.name());
    println!("rows: {}", grid.rows);
    let sizes: Vec<String> = grid
        .parameters()
        .iter()
        .zip(&grid.axes)
        .map(|(p, a)| format!("{}={}", p.name, a.len()))
        .collect();
    println!("axes: {}", sizes.join(" "));
    println!("output: {}", path.display());
    if let (Some(t), Some(tp)) = (&grid.trajectory, msd_sweep::trajectory_path(grid, options)) {
        println!(
            "trajectory: {} rows ({} times each) to {}",
            t.rows,
            t.t.len(),
            tp.display()
        );
    }
    println!(
        "estimated size: {:.1} MB",
        msd_sweep::estimated_size(grid) as f64 / 1e6
    );
    println!("columns:");
    for c in grid.output_columns() {
        let unit = if c.unit.is_empty() { "-" } else { c.unit };
        println!("  {:<24} {:<24} {unit}", c.name, c.type_name);
    }
}

/// Tells glibc's allocator to keep freed memory for reuse. A sweep allocates
/// and frees page buffers of a few hundred KiB at a steady rate, on worker
/// threads and the file thread; by default glibc maps the larger ones afresh
/// and hands freed memory back to the kernel, so the same bytes are faulted
/// in and zeroed again and again (a quarter of the page faults, and a tenth
/// of the time on one core). The heap stays bounded by what the pipeline
/// holds at once.
fn keep_freed_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: `mallopt` only sets allocator parameters; it is called before
    // any other thread exists.
    unsafe {
        // 32 MiB is the largest threshold every glibc accepts; setting the
        // trim threshold too would stop glibc adapting the mmap threshold by
        // itself, so only after the first setting took.
        if libc::mallopt(libc::M_MMAP_THRESHOLD, 32 << 20) == 1 {
            libc::mallopt(libc::M_TRIM_THRESHOLD, 512 << 20);
        }
    }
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
    match s.parse::<u64>() {
        Ok(0) => Err(format!(
            "must be 1 or more (the default is {})",
            grid::DEFAULT_MAX_ROWS
        )),
        Ok(n) => Ok(n),
        Err(e) => Err(format!("{e}; give a whole number of rows")),
    }
}
