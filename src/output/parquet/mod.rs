//! A Parquet writer for the sweep's column chunks, on the parquet crate.
//!
//! [`encode`] encodes the run-structured columns directly, [`pages`] the
//! per-row float columns as `BYTE_STREAM_SPLIT` pages, and [`file`](mod@file) writes
//! them into a file with the parquet crate's footer.

pub mod encode;
pub mod file;
pub mod pages;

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
