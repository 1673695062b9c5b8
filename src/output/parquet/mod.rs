//! A Parquet writer for the sweep's column chunks, on the parquet crate.
//!
//! [`encode`] encodes the run-structured columns directly, [`pages`] the
//! per-row float columns as `BYTE_STREAM_SPLIT` pages, and [`file`](mod@file) writes
//! them into a file with the parquet crate's footer.
//!
//! # What the parquet crate (60.2.0) keeps to itself
//!
//! Parts of this layer re-implement what the parquet crate does internally
//! but does not export. Each can be deleted once the named item is public
//! (the tests that compare against the stock writer then show the
//! replacement byte-identical):
//!
//! - `SerializedRowGroupWriter::append_column_from_pages` (`pub(crate)`, in
//!   `parquet::file::writer`) writes an encoded chunk's page buffers straight
//!   to the output; the public `append_column` goes through
//!   `append_column_from_read`, which copies every byte through
//!   `std::io::copy`'s 8 KiB buffer. This forces the whole of
//!   [`file::ChunkFileWriter`]: its chunk checks and offset rewriting
//!   re-implement the private `begin_appended_column` and
//!   `finish_appended_column`, and its row-group metadata
//!   `SerializedRowGroupWriter::close`. With the method public, the stock
//!   `SerializedFileWriter` (from `ArrowWriter::into_serialized_writer`)
//!   would do it all, and report the footer's last write error itself, so the
//!   error-keeping output (`Lent`) would go too: the public
//!   `ParquetMetaDataWriter` used here for the footer (the stock writer's own
//!   `ThriftMetadataWriter` is `pub(crate)`) owns its buffer and drops it
//!   unflushed, losing the error of the final flush.
//! - `CompressedPage::to_thrift_header` (`pub(crate)`, in
//!   `parquet::column::page`), the thrift `PageHeader` (in the `pub(crate)`
//!   module `parquet::file::metadata::thrift`) and the private
//!   `SerializedPageWriter::serialize_page_header`: there is no public way to
//!   get a page header's bytes alone. [`pages`] writes the whole page through
//!   `SerializedPageWriter` into a writer that keeps the header and drops the
//!   body (`page_header`, `HeaderOnly`).
//! - `GenericColumnWriter`'s `write_dictionary_page`, `write_data_page`,
//!   `add_data_page` and `build_column_metadata` (private or `pub(crate)`, in
//!   `parquet::column::writer`): the column writer takes values only, never
//!   pages encoded elsewhere, so a chunk's `ColumnCloseResult` (metadata,
//!   statistics, page index) is assembled here, in one place
//!   (`EncodedChunk::new`).
//! - The codecs (`parquet::compression::create_codec`, `Codec`) and the
//!   encoders (`parquet::encodings::rle::RleEncoder`,
//!   `DeltaBitPackEncoder`, `ByteStreamSplitEncoder`) are public only with the
//!   crate's unstable, hidden `experimental` feature. [`encode`] calls zstd,
//!   snap and lz4_flex itself (`compress`), which could use the crate's codecs
//!   once they are public. Its run encoders and the byte split of [`pages`]
//!   would stay: the crate's encoders take one value at a time, where these
//!   take a run of equal values at once (time per run, not per row) or fuse
//!   the min/max scan into the split.
//!
//! Everything else here is the crate's public API: `SerializedPageWriter` and
//! `TrackedWrite` for pages in memory, the metadata and page-index builders,
//! `ParquetMetaDataWriter` for the footer.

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
