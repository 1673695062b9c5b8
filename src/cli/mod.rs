//! The `msd-sweep` command: a thin shell over the library.
//!
//! clap parses the command line into a `Command`; each subcommand's
//! module turns its arguments into library calls and prints what they
//! return. The exit codes come from one table (`exit`), which the help
//! texts print too, and the command's own wording (which flag to pass)
//! is added to the library's errors here, where the exit code is chosen.

mod dry_run;
mod exit;
mod out;
mod progress;
mod run;
mod sensitivity;
mod space;
mod status;
mod verify;
mod view;

use std::ffi::OsString;
use std::process::ExitCode;

use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};

use crate::error::exit as code;

/// Sweep damped oscillators over a parameter grid into Parquet.
///
/// `msd-sweep GRID.toml` is `msd-sweep run GRID.toml`.
#[derive(Parser, Debug)]
#[command(
    name = "msd-sweep",
    version,
    about,
    args_conflicts_with_subcommands = true,
    subcommand_negates_reqs = true
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    #[command(flatten)]
    run: run::RunArgs,
}

/// The subcommands.
#[derive(Subcommand, Debug)]
enum Command {
    /// Run a sweep into Parquet (the default: `msd-sweep GRID.toml`).
    Run(run::RunArgs),
    /// Draw columns of a result into an SVG or PNG figure.
    #[cfg(feature = "plot")]
    Plot(view::PlotArgs),
    /// Describe a result: rows, grid, axes, classes, column ranges.
    Inspect(view::InspectArgs),
    /// A sharded dataset's complete, missing and stale parts.
    Status(status::StatusArgs),
    /// Sobol′ or Morris sensitivity indices of a saltelli or morris sweep.
    Sensitivity(sensitivity::SensitivityArgs),
    /// Check the CRC-32 of every page of a file or a dataset directory.
    Verify(verify::VerifyArgs),
}

/// The command line's clap definition, with the help texts that list the
/// exit codes of each subcommand and the models.
fn command() -> clap::Command {
    let mut cmd = Cli::command().after_help(exit::main_help());
    for name in ["run", "plot", "inspect", "status", "sensitivity", "verify"] {
        if let Some(help) = exit::subcommand_help(name) {
            cmd = cmd.mut_subcommand(name, |s| s.after_help(help));
        }
    }
    cmd
}

/// Runs the command on the process's arguments and returns its exit code.
pub fn main() -> ExitCode {
    // Before any other thread exists, so that every thread blocks the signals
    // and only the cleanup thread receives them.
    if let Err(e) = crate::remove_temp_files_on_signals() {
        eprintln!("msd-sweep: warning: interrupting will leave temporary files: {e}");
    }
    run_with(std::env::args_os().collect())
}

/// Runs the command on `args` (the program's name first).
fn run_with(args: Vec<OsString>) -> ExitCode {
    let cli = match command()
        .try_get_matches_from(args)
        .and_then(|m| Cli::from_arg_matches(&m))
    {
        Ok(cli) => cli,
        Err(e) => return clap_exit(e),
    };
    let code = match cli.command {
        None => run::run(cli.run),
        Some(Command::Run(args)) => run::run(args),
        #[cfg(feature = "plot")]
        Some(Command::Plot(args)) => view::plot(args),
        Some(Command::Inspect(args)) => view::inspect(args),
        Some(Command::Status(args)) => status::status(args),
        Some(Command::Sensitivity(args)) => sensitivity::sensitivity(args),
        Some(Command::Verify(args)) => verify::verify(args),
    };
    ExitCode::from(code as u8)
}

/// Prints what clap has to say about the command line: `--help` and
/// `--version` exit 0, a bad command line 64.
fn clap_exit(e: clap::Error) -> ExitCode {
    let code = if e.use_stderr() {
        code::USAGE
    } else {
        code::OK
    };
    // A closed stdout (`--help | head`) ends the program quietly.
    let _ = e.print();
    ExitCode::from(code as u8)
}

/// Prints `msd-sweep: error: {msg}` and returns `code`.
fn fail(code: i32, msg: impl std::fmt::Display) -> i32 {
    eprintln!("msd-sweep: error: {msg}");
    code
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_command_line_definition_is_consistent() {
        command().debug_assert();
    }
}
