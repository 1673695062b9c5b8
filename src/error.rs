//! Errors a user can act on, and the exit codes of SPEC §4.

use std::path::PathBuf;

pub use crate::grid::{GridError, GridErrors, LoadError};
pub use crate::output::target::TargetError;
use crate::output::{SinkError, plain_io};

/// Exit codes of the command (SPEC §4, after BSD `sysexits.h`).
pub mod exit {
    /// Success.
    pub const OK: i32 = 0;
    /// Bad command line.
    pub const USAGE: i32 = 64;
    /// The grid file is invalid.
    pub const DATA_ERR: i32 = 65;
    /// The grid file does not exist or cannot be read.
    pub const NO_INPUT: i32 = 66;
    /// The output exists (without `--overwrite`), cannot be created, or is
    /// not a regular file.
    pub const CANT_CREATE: i32 = 73;
    /// An I/O error while writing.
    pub const IO_ERR: i32 = 74;
    /// Interrupted (SIGINT, or a stop request) before the output was complete.
    pub const INTERRUPTED: i32 = 130;
}

/// Every failure of a sweep, each mapping to one exit code.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The grid file could not be read.
    #[error("cannot read grid file {path}: {source}")]
    GridNotFound {
        /// The path given.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The grid file is invalid.
    #[error("invalid grid file {}:\n{errors}", .path.display())]
    Grid {
        /// The grid file.
        path: PathBuf,
        /// Where and what, every problem found.
        errors: GridErrors,
    },
    /// The output file exists and `--overwrite` was not given.
    #[error("output {} already exists", .0.display())]
    OutputExists(PathBuf),
    /// The metrics and trajectory tables would be written to the same file.
    #[error(
        "the metrics table and the trajectory table would both be written to {}",
        .0.display()
    )]
    OutputClash(PathBuf),
    /// An output path names something other than a regular file (or
    /// nothing), or the grid file itself; refused before anything is written.
    #[error("{role} {} {reason}", .path.display())]
    Unwritable {
        /// `output` or `trajectory output`.
        role: &'static str,
        /// The path as given.
        path: PathBuf,
        /// What it is.
        reason: TargetError,
    },
    /// `--trajectory-output` was given for a grid without a trajectory table.
    #[error(
        "a trajectory output {} was given, but the grid has no [trajectory] table, so there is no trajectory to write",
        .0.display()
    )]
    TrajectoryOutputWithoutTable(PathBuf),
    /// The output file cannot be created.
    #[error("cannot create output {}: {}", .path.display(), cannot_create(.path, .source))]
    CannotCreate {
        /// The output path.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// A shard spec that cannot be used (`--shard`, `--shards`, the
    /// scheduler's variables).
    #[error("{0}")]
    Shard(String),
    /// The dataset directory's path is something else than a directory.
    #[error("dataset directory {} exists and is not a directory", .0.display())]
    DatasetNotDirectory(PathBuf),
    /// A part of another grid (or with other rows) is in the dataset.
    #[error(
        "{} is a part of another sweep (grid hash {}, this grid's is {}), so it is not replaced",
        .path.display(), .found.as_deref().unwrap_or("none"), .hash
    )]
    ForeignPart {
        /// The part.
        path: PathBuf,
        /// Its grid hash, if it has one.
        found: Option<String>,
        /// This grid's.
        hash: String,
    },
    /// `msd-sweep status` found no readable part.
    #[error(
        "{} holds no readable part of a sharded sweep (part-IIIII-of-NNNNN.parquet)",
        .0.display()
    )]
    EmptyDataset(PathBuf),
    /// A part or the `_SUCCESS` manifest of a dataset could not be read or
    /// written by `status`.
    #[error("cannot check the dataset: {}: {source}", .path.display())]
    DatasetRead {
        /// The file.
        path: PathBuf,
        /// What failed.
        #[source]
        source: std::io::Error,
    },
    /// The run was stopped on request ([`crate::WriteOptions::stop`]) before
    /// it finished: its temporary files are removed, nothing was written.
    #[error("the sweep was stopped before it finished; nothing was written")]
    Interrupted,
    /// Writing failed part-way; nothing was left under the final name.
    #[error("error while writing {}: {source}", .path.display())]
    Write {
        /// The output path.
        path: PathBuf,
        /// What failed.
        #[source]
        source: SinkError,
    },
}

impl From<LoadError> for Error {
    fn from(e: LoadError) -> Self {
        match e {
            LoadError::NotFound { path, source } => Error::GridNotFound { path, source },
            LoadError::Invalid { path, errors } => Error::Grid { path, errors },
        }
    }
}

/// Why `path` could not be created: a missing directory is named, as the
/// file system's "no such file or directory" does not say which.
fn cannot_create(path: &std::path::Path, source: &std::io::Error) -> String {
    let parent = path.parent().filter(|p| !p.as_os_str().is_empty());
    match parent {
        Some(dir) if source.kind() == std::io::ErrorKind::NotFound && !dir.is_dir() => {
            format!("the directory {} does not exist", dir.display())
        }
        _ => plain_io(source),
    }
}

impl Error {
    /// The exit code of SPEC §4 for this error.
    pub fn exit_code(&self) -> i32 {
        match self {
            Error::GridNotFound { .. } | Error::EmptyDataset(_) => exit::NO_INPUT,
            Error::Grid { .. } | Error::OutputClash(_) => exit::DATA_ERR,
            Error::OutputExists(_) | Error::CannotCreate { .. } | Error::Unwritable { .. } => {
                exit::CANT_CREATE
            }
            Error::TrajectoryOutputWithoutTable(_) | Error::Shard(_) => exit::USAGE,
            Error::DatasetNotDirectory(_) | Error::ForeignPart { .. } => exit::CANT_CREATE,
            Error::Write { .. } | Error::DatasetRead { .. } => exit::IO_ERR,
            Error::Interrupted => exit::INTERRUPTED,
        }
    }
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use arrow_schema::{DataType, Field, Schema};
    use parquet::file::properties::WriterProperties;

    use super::*;
    use crate::output::parquet::file::ChunkFileWriter;

    /// The first `io::Error` in `e`'s chain of sources.
    fn io_source<'a>(e: &'a (dyn std::error::Error + 'static)) -> Option<&'a std::io::Error> {
        let mut next = e.source();
        while let Some(s) = next {
            if let Some(io) = s.downcast_ref::<std::io::Error>() {
                return Some(io);
            }
            next = s.source();
        }
        None
    }

    #[test]
    fn a_full_disk_says_so_plainly_and_keeps_the_io_error_as_source() {
        // /dev/full fails every write with ENOSPC; the parquet crate returns
        // it as `ParquetError::External`.
        let Ok(mut full) = std::fs::File::options().write(true).open("/dev/full") else {
            return;
        };
        let schema = Arc::new(Schema::new(vec![Field::new("x", DataType::Float64, false)]));
        let writer = ChunkFileWriter::new(&mut full, &schema, WriterProperties::default()).unwrap();
        let failed = writer.finish().expect_err("/dev/full is full");
        let e = Error::Write {
            path: PathBuf::from("out/sweep.parquet"),
            source: SinkError::from(failed),
        };
        assert_eq!(
            e.to_string(),
            "error while writing out/sweep.parquet: no space left on device"
        );
        assert_eq!(e.exit_code(), exit::IO_ERR);
        let io = io_source(&e).expect("an io::Error in the chain of sources");
        assert_eq!(io.kind(), std::io::ErrorKind::StorageFull);
        assert_eq!(io.raw_os_error(), Some(libc::ENOSPC));
    }

    #[test]
    fn a_read_only_file_system_says_so_plainly() {
        let e = Error::CannotCreate {
            path: PathBuf::from("out/sweep.parquet"),
            source: std::io::Error::from_raw_os_error(libc::EROFS),
        };
        assert_eq!(
            e.to_string(),
            "cannot create output out/sweep.parquet: read-only file system"
        );
        assert!(io_source(&e).is_some());
    }

    #[test]
    fn sizes_read_in_three_digits_with_si_prefixes() {
        let cases = [
            (0, "0 B"),
            (950, "950 B"),
            (999, "999 B"),
            (1000, "1.00 kB"),
            (7_405, "7.41 kB"),
            (99_949, "99.9 kB"),
            (99_950, "100 kB"),
            (999_499, "999 kB"),
            (999_500, "1.00 MB"),
            (478_525_307, "479 MB"),
            (1 << 30, "1.07 GB"),
            (1_290_000_000_000, "1.29 TB"),
            (u64::MAX, "18.4 EB"),
        ];
        for (n, text) in cases {
            assert_eq!(crate::columns::si_bytes(n), text, "{n}");
        }
    }
}
