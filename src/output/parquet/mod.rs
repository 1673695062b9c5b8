//! A Parquet writer for the sweep's column chunks, on the parquet crate.
//!
//! [`encode`] encodes the run-structured columns directly, [`pages`] the
//! per-row float columns as `BYTE_STREAM_SPLIT` pages, and [`file`](mod@file) writes
//! them into a file with the parquet crate's footer. Every page header
//! carries the CRC-32 of its page (`checksum`).
//!
//! Parts of it re-implement what the parquet crate (60.2.0) does internally
//! but does not export; docs/parquet-writer.md lists each, with the item
//! whose publication would let it go.

pub(crate) mod checksum;
pub mod encode;
pub mod file;
pub mod pages;

#[cfg(test)]
mod tests;

use crate::table::FloatEncoding;

/// The Parquet side of the table settings of [`crate::table`].
impl FloatEncoding {
    /// The Parquet encoding of the data pages.
    pub fn encoding(self) -> parquet::basic::Encoding {
        match self {
            FloatEncoding::ByteStreamSplit => parquet::basic::Encoding::BYTE_STREAM_SPLIT,
            FloatEncoding::Plain => parquet::basic::Encoding::PLAIN,
        }
    }
}

/// A copy of `e` for an error that is returned again (an `io::Error` is not
/// `Clone`): the same OS error code where there is one, else the same kind
/// and message.
pub(crate) fn copy_io_error(e: &std::io::Error) -> std::io::Error {
    match e.raw_os_error() {
        Some(code) => std::io::Error::from_raw_os_error(code),
        None => std::io::Error::new(e.kind(), e.to_string()),
    }
}
