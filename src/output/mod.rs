//! The output layer: writes what the engine hands it and computes nothing.
//!
//! A table is described by a [`Layout`](crate::table::Layout) (columns,
//! where each one's values come from, codec, metadata), which the engine
//! builds from a grid, and its rows come as [`crate::table`]'s chunks and
//! batches; nothing here knows grids, models or physics. The writer itself is
//! internal to the crate; its modules are:
//!
//! - `layout`: a layout's Parquet writer properties;
//! - `row_groups`: chunks → encoded column chunks of a row group;
//! - `sink`: the metrics table, streamed through a file thread;
//! - `trajectory`: the trajectory table (`TableBatch`es), through the stock
//!   Arrow writer;
//! - `commit`: temporary file → fsync → rename, and the cleanup of temporary
//!   files on signals and after a crash;
//! - [`target`]: what an output path may be (nothing, or a regular file);
//! - `measure`: tables written to a byte counter, for the dry run's estimate;
//! - `direct`: the output file (direct I/O with a writer thread);
//! - `parquet`: the Parquet encoders, float pages and file writer, with the
//!   parquet-crate items each of its workarounds stands in for.

pub mod arrow_file;
pub(crate) mod commit;
pub(crate) mod direct;
mod layout;
pub(crate) mod measure;
pub(crate) mod parquet;
pub(crate) mod row_groups;
pub(crate) mod sink;
pub mod target;
pub(crate) mod trajectory;

use std::io;

use ::parquet::errors::ParquetError;

/// Why writing a table failed. Each variant keeps the error it comes from as
/// its [`source`](std::error::Error::source); the message says a full disk,
/// an exceeded quota or a read-only file system in plain words (`no space
/// left on device`, not `No space left on device (os error 28)`).
#[derive(Debug, thiserror::Error)]
pub enum SinkError {
    /// The temporary file could not be created.
    #[error("{}", plain_io(.0))]
    Create(#[source] io::Error),
    /// Writing, flushing, syncing or renaming failed. An I/O error the
    /// parquet crate returns (wrapped in `ParquetError::External`) is
    /// unwrapped into this variant.
    #[error("{}", plain_io(.0))]
    Io(#[source] io::Error),
    /// The Parquet writer refused or failed, other than by I/O.
    #[error("{0}")]
    Parquet(#[source] ParquetError),
    /// The file writer thread stopped before the file was finished.
    #[error("the file writer thread stopped")]
    WriterStopped,
    /// The file writer thread panicked.
    #[error("the file writer thread panicked")]
    WriterPanicked,
    /// The caller asked the run to stop ([`crate::WriteOptions::stop`]).
    #[error("stopped on request")]
    Stopped,
}

impl From<io::Error> for SinkError {
    fn from(e: io::Error) -> Self {
        SinkError::Io(e)
    }
}

impl From<ParquetError> for SinkError {
    /// An I/O error inside the parquet crate's error becomes [`SinkError::Io`],
    /// so that a full disk reads as one, not as `External: No space left on
    /// device`.
    fn from(e: ParquetError) -> Self {
        match e {
            ParquetError::External(inner) => match inner.downcast::<io::Error>() {
                Ok(io) => SinkError::Io(*io),
                Err(other) => SinkError::Parquet(ParquetError::External(other)),
            },
            other => SinkError::Parquet(other),
        }
    }
}

/// `e` as a message: a full disk, an exceeded quota and a read-only file
/// system in plain words (`no space left on device`, not `No space left on
/// device (os error 28)`), anything else as the error says it.
pub(crate) fn plain_io(e: &io::Error) -> String {
    match e.kind() {
        io::ErrorKind::StorageFull => "no space left on device".into(),
        io::ErrorKind::QuotaExceeded => "disk quota exceeded".into(),
        io::ErrorKind::ReadOnlyFilesystem => "read-only file system".into(),
        _ => e.to_string(),
    }
}

pub(crate) use parquet::copy_io_error;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn full_disk_quota_and_read_only_are_said_plainly() {
        let plain = |code| plain_io(&io::Error::from_raw_os_error(code));
        assert_eq!(plain(libc::ENOSPC), "no space left on device");
        assert_eq!(plain(libc::EDQUOT), "disk quota exceeded");
        assert_eq!(plain(libc::EROFS), "read-only file system");
        // Anything else as the error says it.
        let other = io::Error::from_raw_os_error(libc::EIO);
        assert_eq!(plain_io(&other), other.to_string());
    }

    #[test]
    fn an_io_error_inside_a_parquet_error_is_unwrapped() {
        let wrapped = ParquetError::from(io::Error::from_raw_os_error(libc::ENOSPC));
        assert!(wrapped.to_string().starts_with("External: "), "{wrapped}");
        let e = SinkError::from(wrapped);
        let SinkError::Io(io) = &e else {
            panic!("not an I/O error: {e:?}");
        };
        assert_eq!(io.raw_os_error(), Some(libc::ENOSPC));
        assert_eq!(e.to_string(), "no space left on device");
        // Other parquet errors stay what they are, with their source.
        let e = SinkError::from(ParquetError::General("bad chunk".into()));
        assert!(matches!(e, SinkError::Parquet(_)), "{e:?}");
        assert_eq!(e.to_string(), "Parquet error: bad chunk");
        let e = SinkError::from(ParquetError::External("not io".into()));
        assert!(matches!(e, SinkError::Parquet(_)), "{e:?}");
        let source = std::error::Error::source(&e).expect("the parquet error");
        assert_eq!(source.to_string(), "External: not io");
    }

    #[test]
    fn a_copied_io_error_keeps_its_os_code() {
        let e = copy_io_error(&io::Error::from_raw_os_error(libc::ENOSPC));
        assert_eq!(e.raw_os_error(), Some(libc::ENOSPC));
        assert_eq!(e.kind(), io::ErrorKind::StorageFull);
        let e = copy_io_error(&io::Error::other("the writer stopped"));
        assert_eq!(
            (e.kind(), e.to_string()),
            (io::ErrorKind::Other, "the writer stopped".into())
        );
    }
}
