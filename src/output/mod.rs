//! The output layer: writes what the engine hands it and computes nothing.
//!
//! A table is described by a [`layout::Layout`] (columns, where each one's
//! values come from, codec, metadata), which the engine builds from a grid;
//! nothing here knows grids, models or physics.
//!
//! - [`chunk`]: the column buffers of a range of rows, in run form;
//! - [`row_groups`]: chunks → encoded column chunks of a row group;
//! - [`sink`]: the metrics table, streamed through a file thread;
//! - [`trajectory`]: the trajectory table, through the stock Arrow writer;
//! - [`commit`]: temporary file → fsync → rename;
//! - [`measure`]: tables written to a byte counter, for the dry run's estimate;
//! - [`direct`]: the output file (direct I/O with a writer thread);
//! - [`parquet`]: the Parquet encoders, float pages and file writer.

pub mod chunk;
pub mod commit;
pub mod direct;
pub mod layout;
pub mod measure;
pub mod parquet;
pub mod row_groups;
pub mod sink;
pub mod trajectory;

/// Parquet compression codec of the output.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Compression {
    /// zstd level 1 (the default): fast, and small on repetitive columns.
    Zstd,
    /// Snappy.
    Snappy,
    /// LZ4 (raw).
    Lz4,
    /// No compression.
    None,
}

/// Why writing a table failed: creating the file, or writing it.
#[derive(Debug)]
pub enum SinkError {
    /// The temporary file could not be created.
    Create(std::io::Error),
    /// Writing, flushing or renaming failed.
    Write(String),
}

pub(crate) fn write_err(e: impl std::fmt::Display) -> SinkError {
    SinkError::Write(e.to_string())
}
