//! The `msd-sweep` command: parse arguments, run the pipeline, map errors to
//! the exit codes of SPEC §4.

use std::fmt;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Duration;

use clap::Parser;
use indicatif::{ProgressBar, ProgressState, ProgressStyle};
use msd_sweep::columns::ColumnInfo;
use msd_sweep::error::exit;
use msd_sweep::grid::{self, Compression, Limits};
use msd_sweep::shard::Shard;
use msd_sweep::{Grid, Phase, WriteOptions};

/// What `--help` shows after the options: the exit codes (as in the
/// README's table) and where the grid format is described.
const AFTER_HELP: &str = "\
Exit codes:
  0   success
  64  bad command line
  65  invalid grid file (the message names the key, the value, its line and column)
  66  grid file not found or unreadable
  73  output exists (without --overwrite) or cannot be created
  74  I/O error while writing (nothing is left under the output name)

Other commands:
  msd-sweep status DIR [--json]     a sharded dataset's complete and missing parts
  msd-sweep plot FILE|DIR ...       draw columns into SVG or PNG (plot --help)
  msd-sweep inspect FILE|DIR        rows, grid, axes, classes, column ranges

Grid files (TOML): the format, every key and the ranges are described in the
\"Grid files\" section of the README; sweeps/ holds examples, from
sweeps/seed-resonance.toml to sweeps/throughput.toml.";

/// Sweep damped oscillators over a parameter grid into Parquet.
#[derive(Parser, Debug)]
#[command(version, about, after_help = AFTER_HELP)]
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
    /// Refuse grids with more combinations than this (with --shard: more
    /// rows in the shard).
    #[arg(long, default_value_t = grid::DEFAULT_MAX_ROWS, value_parser = max_rows)]
    max_rows: u64,
    /// Evaluate only shard I of N (I/N, 0 <= I < N) into
    /// DIR/part-IIIII-of-NNNNN.parquet, DIR being -o or the grid's output
    /// name without .parquet; `auto` takes I and N from Slurm's array
    /// variables, or I from JOB_COMPLETION_INDEX (Kubernetes) or
    /// AWS_BATCH_JOB_ARRAY_INDEX (AWS Batch) with --shards N.
    #[arg(long, value_name = "I/N|auto")]
    shard: Option<String>,
    /// The per-row float columns' encoding, over the grid's [output]
    /// float_encoding: byte_stream_split (smaller; the default) or plain
    /// (for readers without BYTE_STREAM_SPLIT, such as fastparquet).
    #[arg(long, value_name = "ENC", value_parser = ["byte_stream_split", "plain"])]
    float_encoding: Option<String>,
    /// The shard count, for --shard auto where the scheduler does not
    /// export it.
    #[arg(long, value_name = "N", requires = "shard")]
    shards: Option<u64>,
}

/// Draw columns of a result (a Parquet file or a dataset directory) into
/// an SVG or PNG figure.
#[derive(Parser, Debug)]
#[command(name = "msd-sweep plot", version, after_help = PLOT_HELP)]
struct PlotCli {
    /// The Parquet file or dataset directory.
    input: PathBuf,
    /// The x column.
    #[arg(long, value_name = "COL")]
    x: String,
    /// A y column (repeat for several); with --heat, the heat map's y.
    #[arg(long = "y", value_name = "COL")]
    y: Vec<String>,
    /// One curve per value of this column, with a legend.
    #[arg(long, value_name = "COL")]
    by: Option<String>,
    /// Keep only these rows: "c=0.5,k=1" (a number picks the column's
    /// nearest value; a category its name).
    #[arg(long = "where", value_name = "COL=V,...")]
    where_: Option<String>,
    /// A heat map of this column over (--x, --y).
    #[arg(long, value_name = "COL")]
    heat: Option<String>,
    /// Logarithmic x axis.
    #[arg(long)]
    logx: bool,
    /// Logarithmic y axis.
    #[arg(long)]
    logy: bool,
    /// The figure's title.
    #[arg(long)]
    title: Option<String>,
    /// The figure: .svg or .png.
    #[arg(short, long, value_name = "FIG")]
    output: PathBuf,
    /// Width x height in pixels.
    #[arg(long, default_value = "800x500", value_parser = size)]
    size: (u32, u32),
    /// Also write the points drawn as CSV (curve,x,y or x,y,value).
    #[arg(long, value_name = "CSV")]
    points: Option<PathBuf>,
    /// Replace an existing figure (or points file).
    #[arg(long)]
    overwrite: bool,
}

/// Describe a result from its footers: rows, the grid that made it, its
/// axes, the damping classes, and each column's range and bytes.
#[derive(Parser, Debug)]
#[command(name = "msd-sweep inspect", version)]
struct InspectCli {
    /// The Parquet file or dataset directory.
    input: PathBuf,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
}

const PLOT_HELP: &str = "\
Examples:
  msd-sweep plot seed-resonance.parquet --x wf --y amplitude --by c -o resonance.png
  msd-sweep plot bench16m.parquet --x wf --y amplitude --where m=1,k=1,c=0.5 -o one.svg
  msd-sweep plot out.parquet --heat peak_amplitude --x c --y k -o map.png
  msd-sweep plot seed-damping-cases-trajectory.parquet --x t --y y --by c -o cases.png

Exit codes: 0 drawn; 64 bad command line (an unknown column lists the
columns; a --where that matches nothing lists the values there are);
66 input not found or unreadable; 73 figure exists (without --overwrite);
74 the figure could not be written.";

enum View {
    Plot(PlotCli),
    Inspect(InspectCli),
}

fn size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("{s}: give WIDTHxHEIGHT in pixels, as 800x500"))?;
    let px = |v: &str| -> Result<u32, String> {
        match v.trim().parse::<u32>() {
            Ok(n) if (64..=8192).contains(&n) => Ok(n),
            _ => Err(format!("{s}: each side must be 64 to 8192 pixels")),
        }
    };
    Ok((px(w)?, px(h)?))
}

fn view_exit(e: &msd_sweep::view::table::ViewError) -> u8 {
    use msd_sweep::view::table::ViewError as V;
    (match e {
        V::UnknownColumn { .. } | V::NoMatch { .. } | V::Usage(_) => exit::USAGE,
        V::Open { .. } | V::Read { .. } => exit::NO_INPUT,
        V::Draw(_) => exit::IO_ERR,
    }) as u8
}

/// Writes `bytes`-producing `write` into `path` through a hidden temporary
/// file renamed into place, refusing to replace an existing file unless
/// `overwrite`.
fn write_new(
    path: &std::path::Path,
    overwrite: bool,
    write: impl FnOnce(&std::path::Path) -> Result<(), (u8, String)>,
) -> Result<(), (u8, String)> {
    if path.exists() && !overwrite {
        return Err((
            exit::CANT_CREATE as u8,
            format!("{} exists; give --overwrite to replace it", path.display()),
        ));
    }
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().into_owned())
        .unwrap_or_default();
    let temp = path.with_file_name(format!(".{name}.{}.tmp.{ext}", std::process::id()));
    let result = write(&temp).and_then(|()| {
        std::fs::rename(&temp, path)
            .map_err(|e| (exit::IO_ERR as u8, format!("{}: {e}", path.display())))
    });
    if result.is_err() {
        let _ = std::fs::remove_file(&temp);
    }
    result
}

/// Prints what clap has to say about the command line: `--help` and
/// `--version` exit 0, a bad command line 64.
fn clap_exit(e: clap::Error) -> ExitCode {
    let code = if e.use_stderr() {
        exit::USAGE
    } else {
        exit::OK
    };
    let _ = e.print();
    ExitCode::from(code as u8)
}

fn view_command(cli: Result<View, clap::Error>) -> ExitCode {
    use msd_sweep::view;
    let cli = match cli {
        Ok(c) => c,
        Err(e) => return clap_exit(e),
    };
    let fail = |code: u8, msg: String| {
        eprintln!("msd-sweep: error: {msg}");
        ExitCode::from(code)
    };
    match cli {
        View::Inspect(c) => {
            let report =
                match view::table::Table::open(&c.input).and_then(|t| view::inspect::inspect(&t)) {
                    Ok(r) => r,
                    Err(e) => return fail(view_exit(&e), e.to_string()),
                };
            if c.json {
                println!(
                    "{}",
                    serde_json::to_string_pretty(&report).expect("a report serializes")
                );
            } else {
                print!("{}", report.text());
            }
            ExitCode::SUCCESS
        }
        View::Plot(c) => {
            let conds = match c
                .where_
                .as_deref()
                .map(view::table::parse_where)
                .transpose()
            {
                Ok(w) => w.unwrap_or_default(),
                Err(e) => return fail(view_exit(&e), e.to_string()),
            };
            let (ys, heat_y) = if c.heat.is_some() {
                if c.y.len() != 1 {
                    return fail(
                        exit::USAGE as u8,
                        "--heat COL needs --x COL and one --y COL".into(),
                    );
                }
                (Vec::new(), c.y.first().cloned())
            } else {
                (c.y.clone(), None)
            };
            let req = view::PlotRequest {
                x: c.x.clone(),
                ys,
                by: c.by.clone(),
                heat: c.heat.clone(),
                heat_y,
                conds,
                frame: view::plot::Frame {
                    title: c.title.clone(),
                    x_label: String::new(),
                    y_label: String::new(),
                    logx: c.logx,
                    logy: c.logy,
                    width: c.size.0,
                    height: c.size.1,
                },
            };
            let mut drawn = None;
            let result = write_new(&c.output, c.overwrite, |temp| {
                match view::plot(&c.input, &req, temp) {
                    Ok(d) => {
                        drawn = Some(d);
                        Ok(())
                    }
                    Err(e) => Err((view_exit(&e), e.to_string())),
                }
            });
            if let Err((code, msg)) = result {
                return fail(code, msg);
            }
            let (drawn, resolved) = drawn.expect("drawn when written");
            if !resolved.is_empty() {
                let r: Vec<String> = resolved
                    .iter()
                    .map(|c| format!("{}={}", c.column, c.value))
                    .collect();
                eprintln!("msd-sweep: where {}", r.join(","));
            }
            if let Some(p) = &c.points {
                let csv = view::points_csv(&drawn);
                if let Err((code, msg)) = write_new(p, c.overwrite, |temp| {
                    std::fs::write(temp, &csv)
                        .map_err(|e| (exit::IO_ERR as u8, format!("{}: {e}", p.display())))
                }) {
                    return fail(code, msg);
                }
            }
            eprintln!("msd-sweep: drew {}", c.output.display());
            ExitCode::SUCCESS
        }
    }
}

fn main() -> ExitCode {
    // Before any other thread exists, so that every thread blocks the signals
    // and only the cleanup thread receives them.
    if let Err(e) = msd_sweep::remove_temp_files_on_signals() {
        eprintln!("msd-sweep: warning: interrupting will leave temporary files: {e}");
    }
    // `msd-sweep status DIR`: the state of a sharded dataset.
    let args: Vec<std::ffi::OsString> = std::env::args_os().collect();
    if args.get(1).is_some_and(|a| a == "status") {
        return status(&args[2..]);
    }
    // `msd-sweep plot` and `msd-sweep inspect`: a look at a result.
    if args.get(1).is_some_and(|a| a == "plot") {
        return view_command(PlotCli::try_parse_from(&args[1..]).map(View::Plot));
    }
    if args.get(1).is_some_and(|a| a == "inspect") {
        return view_command(InspectCli::try_parse_from(&args[1..]).map(View::Inspect));
    }
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => return clap_exit(e),
    };
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("msd-sweep: error: {e}");
            ExitCode::from(e.exit_code() as u8)
        }
    }
}

/// `msd-sweep status DIR [--json]`: the complete, missing and stale shards
/// of a dataset directory (and of its trajectory's) and the rows present;
/// writes or verifies `DIR/_SUCCESS`; exit 0 only when the dataset is
/// complete (1 when shards are missing or differ from `_SUCCESS`).
fn status(args: &[std::ffi::OsString]) -> ExitCode {
    const USAGE: &str = "usage: msd-sweep status DIR [--json]";
    let json = args.iter().any(|a| a == "--json");
    let rest: Vec<&std::ffi::OsString> = args.iter().filter(|a| *a != "--json").collect();
    let [dir] = rest.as_slice() else {
        eprintln!("{USAGE}");
        return ExitCode::from(exit::USAGE as u8);
    };
    if dir.to_string_lossy().starts_with('-') {
        eprintln!(
            "msd-sweep status: unknown option {}\n{USAGE}",
            dir.to_string_lossy()
        );
        return ExitCode::from(exit::USAGE as u8);
    }
    let dir = std::path::Path::new(dir);
    let s = match msd_sweep::dataset_status(dir) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("msd-sweep: error: {e}");
            return ExitCode::from(e.exit_code() as u8);
        }
    };
    let missing = s.missing();
    let shell: Vec<String> = missing.iter().map(u64::to_string).collect();
    if json {
        let report = serde_json::json!({
            "dir": dir,
            "complete": s.is_complete(),
            "grid_hash": s.grid_hash,
            "version": s.version,
            "shards": s.count,
            "missing": missing,
            "missing_array": s.missing_array(),
            "missing_shell": shell.join(" "),
            "tables": s.tables,
        });
        println!(
            "{}",
            serde_json::to_string_pretty(&report).expect("a status serializes")
        );
    } else {
        for t in &s.tables {
            println!(
                "{}: {}: {} of {} shards complete, {} missing, {} stale; {} of {} rows",
                t.dir.display(),
                t.table,
                t.complete.len(),
                s.count,
                t.missing.len(),
                t.stale.len(),
                t.rows_present,
                t.rows_expected
            );
            for p in &t.stale {
                println!("stale: {}", p.display());
            }
            use msd_sweep::shard::status::Success;
            match &t.success {
                Success::Absent => {}
                Success::Written => println!("wrote {}", t.dir.join("_SUCCESS").display()),
                Success::Verified => println!(
                    "verified every part against {}",
                    t.dir.join("_SUCCESS").display()
                ),
                Success::Mismatch(names) => println!(
                    "differs from {} (corrupt or gone; delete such a part and rerun its shard): {}",
                    t.dir.join("_SUCCESS").display(),
                    names.join(" ")
                ),
                Success::Foreign => println!(
                    "{} is not an msd-sweep manifest: left as it is, nothing verified",
                    t.dir.join("_SUCCESS").display()
                ),
            }
        }
        if !s.is_complete() {
            println!("missing: --array={}", s.missing_array());
            println!("missing (shell): {}", shell.join(" "));
        }
    }
    if s.is_complete() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    }
}

fn run(cli: Cli) -> Result<(), msd_sweep::Error> {
    let shard = match cli.shard.as_deref() {
        None => None,
        Some("auto") => Some(
            Shard::from_env(|name| std::env::var(name).ok(), cli.shards)
                .map_err(msd_sweep::Error::Shard)?,
        ),
        Some(spec) if cli.shards.is_some() => {
            return Err(msd_sweep::Error::Shard(format!(
                "--shards goes with --shard auto; --shard {spec} names its count itself"
            )));
        }
        Some(spec) => Some(Shard::parse(spec).map_err(msd_sweep::Error::Shard)?),
    };
    // --max-rows applies to a shard's rows; the whole grid only to u64.
    let limits = Limits {
        max_rows: if shard.is_some() {
            u64::MAX
        } else {
            cli.max_rows
        },
    };
    let mut grid = grid::load(&cli.grid, limits)?;
    match cli.float_encoding.as_deref() {
        Some("plain") => grid.float_encoding = msd_sweep::table::FloatEncoding::Plain,
        Some(_) => grid.float_encoding = msd_sweep::table::FloatEncoding::ByteStreamSplit,
        None => {}
    }
    if let Some(s) = shard {
        let r = s.range(grid.rows);
        if r.end - r.start > cli.max_rows {
            return Err(msd_sweep::Error::Shard(format!(
                "shard {}/{} has {} rows, more than --max-rows {}: use more shards or raise --max-rows",
                s.index,
                s.count,
                r.end - r.start,
                cli.max_rows
            )));
        }
    }
    let options = WriteOptions {
        output: cli.output.clone(),
        trajectory_output: cli.trajectory_output.clone(),
        grid_path: Some(cli.grid.clone()),
        overwrite: cli.overwrite,
        buffered_io: cli.buffered_io,
        shard,
    };
    msd_sweep::write::check_options(&grid, &options)?;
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
    let mut progress = progress_bar(&grid, shard);
    let summary = msd_sweep::write(&grid, &options, |phase, done| progress.update(phase, done))?;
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

/// The progress of a run on stderr when it is a terminal (hidden
/// otherwise): one line, `metrics` and then `trajectory`, each phase with its
/// own count, rate and time left.
struct Progress {
    bar: ProgressBar,
    phase: Phase,
    /// Rows of the trajectory table (0 without one).
    trajectory_rows: u64,
}

impl Progress {
    /// Shows `done` rows of `phase`; the first report of the trajectory
    /// phase restarts the line for the trajectory table's rows.
    fn update(&mut self, phase: Phase, done: u64) {
        if phase != self.phase {
            self.phase = phase;
            self.bar.set_prefix(phase_name(phase));
            self.bar.set_length(self.trajectory_rows);
            self.bar.reset();
        }
        self.bar.set_position(done);
    }
}

fn phase_name(phase: Phase) -> &'static str {
    match phase {
        Phase::Metrics => "metrics",
        Phase::Trajectory => "trajectory",
    }
}

/// The progress line of a run of `grid`.
fn progress_bar(grid: &Grid, shard: Option<Shard>) -> Progress {
    // A shard's rows, of both tables.
    let points = shard.map_or(grid.rows, |s| {
        let r = s.range(grid.rows);
        r.end - r.start
    });
    let bar = if std::io::stderr().is_terminal() {
        let bar = ProgressBar::new(points).with_style(progress_style());
        bar.enable_steady_tick(Duration::from_millis(200));
        bar
    } else {
        ProgressBar::hidden()
    };
    bar.set_prefix(phase_name(Phase::Metrics));
    Progress {
        bar,
        phase: Phase::Metrics,
        trajectory_rows: grid
            .trajectory
            .as_ref()
            .map_or(0, |t| points * t.t.len() as u64),
    }
}

/// `trajectory ━━━━━━━━━━━━━━━━━━     5.2 M/16.0 M rows 22.2 M rows/s eta 1s`:
/// the bar takes what the terminal's width leaves (at most 52 columns are
/// text, so the line fits 60 columns), counts and rate in SI units.
fn progress_style() -> ProgressStyle {
    ProgressStyle::with_template("{prefix:10} {wide_bar} {count} {rate} eta {eta}")
        .expect("valid template")
        .with_key("count", |s: &ProgressState, w: &mut dyn fmt::Write| {
            let len = s.len().unwrap_or(s.pos());
            let _ = write!(w, "{}/{} rows", si(s.pos() as f64), si(len as f64));
        })
        .with_key("rate", |s: &ProgressState, w: &mut dyn fmt::Write| {
            let _ = write!(w, "{}", rate(s.per_sec()));
        })
}

/// A count in SI units, three significant digits at most: `950`, `9.5 k`,
/// `22.2 M`, `123 M`.
fn si(x: f64) -> String {
    let (number, prefix) = si_parts(x);
    if prefix.is_empty() {
        number
    } else {
        format!("{number} {prefix}")
    }
}

/// A rate of rows per second: `950 rows/s`, `22.2 M rows/s`.
fn rate(per_sec: f64) -> String {
    format!("{} rows/s", si(per_sec))
}

/// A size in bytes with SI prefixes: `950 B`, `7.4 kB`, `138 MB`.
fn bytes(n: u64) -> String {
    let (number, prefix) = si_parts(n as f64);
    format!("{number} {prefix}B")
}

/// `x` scaled to below 1000 with its SI prefix: whole below 1000 and from
/// 100 on, one decimal between (after rounding, so 999.96 is `1.0 k`).
/// Negative and non-finite values (a rate before any progress) count as 0.
fn si_parts(x: f64) -> (String, &'static str) {
    const PREFIXES: [&str; 7] = ["", "k", "M", "G", "T", "P", "E"];
    let mut v = if x.is_finite() { x.max(0.0) } else { 0.0 };
    for (i, prefix) in PREFIXES.iter().enumerate() {
        let number = if i == 0 || v >= 99.95 {
            format!("{v:.0}")
        } else {
            format!("{v:.1}")
        };
        if number.parse::<f64>().is_ok_and(|n| n < 1000.0) || i == PREFIXES.len() - 1 {
            return (number, prefix);
        }
        v /= 1000.0;
    }
    unreachable!("the last prefix returns")
}

fn codec_name(codec: Compression) -> &'static str {
    match codec {
        Compression::Zstd => "zstd",
        Compression::Snappy => "snappy",
        Compression::Lz4 => "lz4",
        Compression::None => "none",
    }
}

/// What happens to `path` if it exists: without `--overwrite` the run stops
/// with 73 before writing anything; with it, the file is replaced once the
/// new one is complete.
fn existing_output_note(path: &Path, overwrite: bool) -> Option<String> {
    if !path.exists() {
        return None;
    }
    Some(if overwrite {
        "  exists: --overwrite replaces it once the new file is complete".to_owned()
    } else {
        format!(
            "  exists: the run would fail with exit code {} (--overwrite replaces it)",
            exit::CANT_CREATE
        )
    })
}

/// Prints `columns` as `name type unit` in aligned columns as wide as the
/// longest name and type.
fn print_columns(title: &str, columns: &[ColumnInfo], name_width: usize, type_width: usize) {
    println!("{title}:");
    for c in columns {
        let unit = if c.unit.is_empty() { "-" } else { c.unit };
        println!(
            "  {:<name_width$}  {:<type_width$}  {unit}",
            c.name, c.type_name
        );
    }
}

fn print_dry_run(grid: &Grid, options: &WriteOptions) {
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
    println!("row groups: {} rows each", grid.row_group_rows);
    if let Some(note) = existing_output_note(&path, options.overwrite) {
        println!("{note}");
    }
    if let (Some(t), Some(tp)) = (&grid.trajectory, msd_sweep::trajectory_path(grid, options)) {
        println!(
            "trajectory: {} rows ({} times each) to {}",
            t.rows,
            t.t.len(),
            tp.display()
        );
        if let Some(note) = existing_output_note(&tp, options.overwrite) {
            println!("{note}");
        }
    }
    let size = msd_sweep::estimated_size(grid);
    let how = if size.exact { "exact" } else { "sampled" };
    let codec = codec_name(grid.compression);
    match size.trajectory {
        Some(t) => println!(
            "estimated size ({codec}, {how}): metrics {}, trajectory {}, total {}",
            bytes(size.metrics),
            bytes(t),
            bytes(size.total())
        ),
        None => println!("estimated size ({codec}, {how}): {}", bytes(size.metrics)),
    }
    let columns = grid.output_columns();
    let trajectory = if grid.trajectory.is_some() {
        grid.trajectory_columns()
    } else {
        Vec::new()
    };
    let all = || columns.iter().chain(&trajectory);
    let name_width = all().map(|c| c.name.chars().count()).max().unwrap_or(0);
    let type_width = all()
        .map(|c| c.type_name.chars().count())
        .max()
        .unwrap_or(0);
    print_columns("columns", &columns, name_width, type_width);
    if !trajectory.is_empty() {
        print_columns("trajectory columns", &trajectory, name_width, type_width);
    }
}

/// The program's allocator: mimalloc, whose arenas are backed by
/// transparent huge pages (2 MiB) where the kernel offers them.
///
/// A sweep streams its pages through buffers of a few hundred KiB, and the
/// process touches its peak memory once: with glibc's allocator and 4 KiB
/// pages that is a page fault per 4 KiB, 38 000 of them for bench16m, and
/// on the CI machines' virtual machines a fault costs far more than its
/// system time shows (each stalls the thread that touches the page). With
/// mimalloc the run takes about 1 000. One hyperfine run, 8 runs each
/// (2026-12-17): bench16m 1.52 → 0.94 s, the eight-mass chain8 1.43 → 1.21
/// s, bench16m as 16 shards 2.36 → 1.44 s; without huge pages
/// (`MIMALLOC_ALLOW_THP=0`) bench16m is back at 1.46 s, so the pages, not the
/// allocator's speed, make the difference. Peak RSS rises (bench16m 160 →
/// 250 MB: whole 2 MiB pages are resident), still bounded by the pipeline.
/// The library and its tests and benches keep the system allocator.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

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

#[cfg(test)]
mod tests {
    use std::io;
    use std::sync::{Arc, Mutex};

    use indicatif::{ProgressDrawTarget, TermLike};

    use super::*;

    #[test]
    fn rates_are_whole_or_three_digits_with_si_prefixes() {
        assert_eq!(rate(22_172_437.914_7), "22.2 M rows/s");
        assert_eq!(rate(950.4), "950 rows/s");
        assert_eq!(rate(999.6), "1.0 k rows/s");
        assert_eq!(rate(9_500.0), "9.5 k rows/s");
        assert_eq!(rate(123_456_789.0), "123 M rows/s");
        assert_eq!(rate(99_960.0), "100 k rows/s");
        assert_eq!(rate(1.5e9), "1.5 G rows/s");
        assert_eq!(rate(0.0), "0 rows/s");
        assert_eq!(rate(f64::NAN), "0 rows/s");
        assert_eq!(rate(f64::INFINITY), "0 rows/s");
        assert_eq!(si(3_707_600.0), "3.7 M");
        assert_eq!(bytes(7405), "7.4 kB");
        assert_eq!(bytes(478_525_307), "479 MB");
        assert_eq!(bytes(950), "950 B");
    }

    /// A terminal of a fixed width that keeps the lines drawn on it.
    #[derive(Debug, Clone)]
    struct Narrow {
        width: u16,
        lines: Arc<Mutex<Vec<String>>>,
    }

    impl TermLike for Narrow {
        fn width(&self) -> u16 {
            self.width
        }
        fn move_cursor_up(&self, _: usize) -> io::Result<()> {
            Ok(())
        }
        fn move_cursor_down(&self, _: usize) -> io::Result<()> {
            Ok(())
        }
        fn move_cursor_right(&self, _: usize) -> io::Result<()> {
            Ok(())
        }
        fn move_cursor_left(&self, _: usize) -> io::Result<()> {
            Ok(())
        }
        fn write_line(&self, s: &str) -> io::Result<()> {
            self.lines.lock().unwrap().push(s.to_owned());
            Ok(())
        }
        fn write_str(&self, s: &str) -> io::Result<()> {
            self.write_line(s)
        }
        fn clear_line(&self) -> io::Result<()> {
            Ok(())
        }
        fn flush(&self) -> io::Result<()> {
            Ok(())
        }
    }

    #[test]
    fn the_progress_line_fits_a_terminal_of_60_columns() {
        let term = Narrow {
            width: 60,
            lines: Arc::default(),
        };
        let bar = ProgressBar::with_draw_target(
            Some(16_000_000),
            ProgressDrawTarget::term_like(Box::new(term.clone())),
        )
        .with_style(progress_style())
        .with_prefix("trajectory");
        bar.set_position(5_234_567);
        bar.tick();
        let lines = term.lines.lock().unwrap().clone();
        let line = lines.iter().rev().find(|l| !l.trim().is_empty()).unwrap();
        let width = line.chars().count();
        assert!(width <= 60, "{width} columns: {line:?}");
        // The bar takes the rest of the line: 60 columns, not a fixed 40.
        assert!(width >= 59, "{width} columns: {line:?}");
        assert!(line.starts_with("trajectory "), "{line:?}");
        assert!(line.contains(" 5.2 M/16.0 M rows "), "{line:?}");
        assert!(line.contains(" rows/s eta "), "{line:?}");
    }

    #[test]
    fn help_lists_every_exit_code() {
        for code in [
            exit::OK,
            exit::USAGE,
            exit::DATA_ERR,
            exit::NO_INPUT,
            exit::CANT_CREATE,
            exit::IO_ERR,
        ] {
            assert!(
                AFTER_HELP.contains(&format!("\n  {code:<2}  ")),
                "exit code {code} missing"
            );
        }
    }
}
