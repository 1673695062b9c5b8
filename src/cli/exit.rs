//! The exit codes (SPEC §4, after BSD `sysexits.h`), in one table that the
//! help texts print, and the command's wording added to the library's
//! errors.

use crate::error::{Error, TargetError, exit};

/// One exit code: its number, what it means, and the subcommands that
/// return it.
struct Code {
    code: i32,
    meaning: &'static str,
    commands: &'static [&'static str],
}

const RUN: &str = "run";
const PLOT: &str = "plot";
const INSPECT: &str = "inspect";
const STATUS: &str = "status";
const SENSITIVITY: &str = "sensitivity";
const VERIFY: &str = "verify";
const ALL: &[&str] = &[RUN, PLOT, INSPECT, STATUS, SENSITIVITY, VERIFY];

/// Every exit code of the command.
const CODES: &[Code] = &[
    Code {
        code: exit::OK,
        meaning: "success (status: the dataset is complete; verify: nothing is damaged)",
        commands: ALL,
    },
    Code {
        code: 1,
        meaning: "status: shards are missing, or parts differ from _SUCCESS; verify: damage found (a page whose CRC-32 does not match, a part that differs from _SUCCESS, an unreadable footer)",
        commands: &[STATUS, VERIFY],
    },
    Code {
        code: exit::USAGE,
        meaning: "bad command line",
        commands: ALL,
    },
    Code {
        code: exit::DATA_ERR,
        meaning: "invalid grid file (the message names the key, the value, its line and column); sensitivity: a table it cannot analyse (not a saltelli or morris design, nulls in a column, rows missing); plot, inspect, sensitivity: a damaged file (a page whose CRC-32 does not match: `msd-sweep verify` says where)",
        commands: &[RUN, PLOT, INSPECT, SENSITIVITY],
    },
    Code {
        code: exit::NO_INPUT,
        meaning: "input not found or unreadable (the grid file; for plot, inspect, status, sensitivity and verify the file or directory)",
        commands: ALL,
    },
    Code {
        code: exit::CANT_CREATE,
        meaning: "output exists (without --overwrite) or cannot be created, or the estimate exceeds the free space",
        commands: &[RUN, PLOT, SENSITIVITY],
    },
    Code {
        code: exit::IO_ERR,
        meaning: "I/O error while writing (nothing is left under the output name)",
        commands: &[RUN, PLOT, STATUS, SENSITIVITY],
    },
    Code {
        code: 129,
        meaning: "hung up (SIGHUP); temporary files removed",
        commands: &[RUN],
    },
    Code {
        code: 130,
        meaning: "interrupted (SIGINT, Ctrl-C); temporary files removed",
        commands: &[RUN],
    },
    Code {
        code: 143,
        meaning: "terminated (SIGTERM); temporary files removed",
        commands: &[RUN],
    },
];

/// The exit-code lines of `command`'s help (all of them for `None`).
fn table(command: Option<&str>) -> String {
    let mut s = String::from("Exit codes:\n");
    for c in CODES {
        if command.is_none_or(|name| c.commands.contains(&name)) {
            s.push_str(&format!("  {:<3} {}\n", c.code, c.meaning));
        }
    }
    s
}

/// What `msd-sweep --help` shows after the options.
pub(super) fn main_help() -> String {
    let models: Vec<&str> = crate::models::Model::ALL.iter().map(|m| m.name()).collect();
    format!(
        "{}
Models (the grid's `model`): {}.

Commands:
  msd-sweep GRID.toml               run a sweep (the same as `msd-sweep run GRID.toml`)
  msd-sweep status DIR [--json]     a sharded dataset's complete and missing parts
  msd-sweep plot FILE|DIR ...       draw columns into SVG or PNG (plot --help)
  msd-sweep inspect FILE|DIR        rows, grid, axes, classes, column ranges
  msd-sweep sensitivity FILE|DIR    Sobol′ or Morris indices of a saltelli or morris sweep

Grid files (TOML): docs/grid.md describes every key, and sweeps/ holds examples,
from sweeps/seed-resonance.toml to sweeps/throughput.toml.",
        table(None),
        models.join(", ")
    )
}

/// What `msd-sweep NAME --help` shows after the options.
pub(super) fn subcommand_help(name: &str) -> Option<String> {
    let examples = match name {
        RUN => "Example:\n  msd-sweep run sweeps/seed-resonance.toml -o resonance.parquet\n",
        PLOT => {
            "Examples:
  msd-sweep plot seed-resonance.parquet --x wf --y amplitude --by c -o resonance.png
  msd-sweep plot seed-resonance.parquet --x wf --y amplitude --where c=0.5 -o one.svg
  msd-sweep plot absorber-tuning-map.parquet --heat peak_primary_amplification --x tuning --y zeta_a -o map.png
  msd-sweep plot seed-damping-cases-trajectory.parquet --x t --y y --by c -o cases.png
(seed-resonance.parquet is written by `msd-sweep sweeps/seed-resonance.toml`.)
"
        }
        INSPECT => "Example:\n  msd-sweep inspect seed-resonance.parquet --json\n",
        STATUS => "Example:\n  msd-sweep status big-sweep/ --json\n",
        VERIFY => "Examples:\n  msd-sweep verify seed-resonance.parquet\n  msd-sweep verify big-sweep/ --json\n",
        SENSITIVITY => {
            "Examples:
  msd-sweep sensitivity absorber-sensitivity.parquet --y peak_primary_amplification
  msd-sweep sensitivity absorber-sensitivity.parquet --y primary_amplitude -o indices.parquet
  msd-sweep plot indices.parquet --x wf --y S1 --by parameter -o s1.png
(absorber-sensitivity.parquet is written by `msd-sweep sweeps/absorber-sensitivity.toml`.)
"
        }
        _ => return None,
    };
    Some(format!("{examples}\n{}", table(Some(name))))
}

/// The command's advice for `e`: which flag to pass. The library's
/// messages say what is wrong; this says what to type instead.
pub(super) fn hint(e: &Error) -> Option<String> {
    let flag = |role: &str| {
        if role == "output" {
            "-o"
        } else {
            "--trajectory-output"
        }
    };
    Some(match e {
        Error::OutputExists(_) => "pass --overwrite to replace it, or -o to write elsewhere".into(),
        Error::OutputClash(_) => "set [trajectory] output or --trajectory-output to another file, or leave both out for the default <name>-trajectory".into(),
        Error::Unwritable { role, path, reason } => match reason {
            TargetError::NotRegular("directory") => format!(
                "give a file name inside it, as {} {}",
                flag(role),
                path.join("NAME.parquet").display()
            ),
            TargetError::NotRegular(_) => format!(
                "msd-sweep writes only regular files: choose one with {} (or use --dry-run to check the grid without writing)",
                flag(role)
            ),
            TargetError::GridFile(_) => {
                format!("write the table to another file with {}", flag(role))
            }
            TargetError::Symlink(_) => format!(
                "msd-sweep does not replace a symbolic link: give the path of the file itself with {}, or remove the link",
                flag(role)
            ),
        },
        Error::TrajectoryOutputWithoutTable(_) => "add a [trajectory] table with its sample times `t`, or leave out --trajectory-output".into(),
        Error::DatasetNotDirectory(_) => "give a directory (or a path that does not exist) with -o".into(),
        Error::ForeignPart { .. } => "write this grid's shards to another directory with -o, or replace the part with --overwrite".into(),
        Error::EmptyDataset(_) => "give the directory the shards were written to (-o DIR of --shard)".into(),
        Error::Shard(msg) if msg.contains("the shard count: give it") => {
            "pass --shards N".into()
        }
        Error::Shard(msg) if msg.contains("disagrees with the Slurm array") => {
            "leave out --shards: the array gives the count".into()
        }
        Error::Grid { errors, .. }
            if errors.errors().iter().any(|g| g.hint.ends_with("raise the row limit")) =>
        {
            "--max-rows N raises the row limit".into()
        }
        _ => return None,
    })
}

/// Prints `e` with the command's advice and returns its exit code.
pub(super) fn report(e: &Error) -> i32 {
    match hint(e) {
        Some(h) => eprintln!("msd-sweep: error: {e}\n  help: {h}"),
        None => eprintln!("msd-sweep: error: {e}"),
    }
    e.exit_code()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_code_is_listed_once_and_every_subcommand_lists_its_own() {
        let main = table(None);
        for code in [0, 1, 64, 65, 66, 73, 74, 129, 130, 143] {
            let line = format!("\n  {code:<3} ");
            assert_eq!(main.matches(&line).count(), 1, "{code} in {main}");
        }
        let plot = table(Some(PLOT));
        assert!(
            plot.contains("\n  73  ") && plot.contains("\n  65  ") && !plot.contains("\n  1   "),
            "{plot}"
        );
        let status = table(Some(STATUS));
        assert!(
            status.contains("\n  1   ") && !status.contains("\n  73  "),
            "{status}"
        );
    }

    #[test]
    fn every_library_error_code_is_in_the_table() {
        let codes: Vec<i32> = CODES.iter().map(|c| c.code).collect();
        let errors = [
            Error::OutputExists("x".into()),
            Error::OutputClash("x".into()),
            Error::Shard("x".into()),
            Error::EmptyDataset("x".into()),
            Error::DatasetNotDirectory("x".into()),
        ];
        for e in &errors {
            assert!(codes.contains(&e.exit_code()), "{e}");
        }
    }
}
