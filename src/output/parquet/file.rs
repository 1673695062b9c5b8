//! The Parquet file around encoded column chunks: the magic, the row groups,
//! the page indexes and the footer.
//!
//! Every column chunk of a sweep arrives already encoded ([`EncodedChunk`]:
//! its pages as buffers, and its metadata with offsets relative to them). The
//! stock [`SerializedRowGroupWriter::append_column`] would splice it in
//! through `std::io::copy`'s 8 KiB buffer, copying every byte twice on its way
//! to the output; [`ChunkFileWriter`] writes each page buffer once, straight to
//! the output, and records the metadata the stock writer records for an
//! appended chunk. The footer is written by the parquet crate's own
//! [`ParquetMetaDataWriter`], so the file is the one the stock writer makes
//! from the same chunks, byte for byte (tests check it for every kind of chunk
//! the sweep writes). Bloom filters are not supported (the sweep writes none).
//!
//! The whole writer exists because the parquet crate's
//! `SerializedRowGroupWriter::append_column_from_pages`, which writes page
//! buffers once, is `pub(crate)` (see [the parquet layer](super)); with it
//! public, the stock `SerializedFileWriter` replaces this file.
//!
//! [`SerializedRowGroupWriter::append_column`]: parquet::file::writer::SerializedRowGroupWriter::append_column

use std::io::{self, Write};
use std::sync::{Arc, Mutex};

use arrow_schema::Schema;
use parquet::arrow::{ArrowSchemaConverter, add_encoded_arrow_schema_to_metadata};
use parquet::errors::{ParquetError, Result};
use parquet::file::metadata::page_index::PageIndexBuilder;
use parquet::file::metadata::{
    ColumnChunkMetaData, FileMetaData, ParquetMetaDataBuilder, ParquetMetaDataWriter,
    RowGroupMetaData,
};
use parquet::file::page_index::column_index::ColumnIndexMetaData;
use parquet::file::page_index::offset_index::OffsetIndexMetaData;
use parquet::file::properties::WriterProperties;
use parquet::file::writer::TrackedWrite;
use parquet::schema::types::SchemaDescPtr;

use super::copy_io_error;
use crate::output::parquet::encode::EncodedChunk;

/// The four bytes at the start and at the end of every Parquet file.
const MAGIC: &[u8; 4] = b"PAR1";

/// The output, lent to the writer, with the first write error kept: the
/// footer's last bytes are flushed when the parquet crate's metadata writer
/// (`ParquetMetaDataWriter`, public; the stock writer's `ThriftMetadataWriter`
/// is `pub(crate)`) drops its buffer, which ignores errors.
struct Lent<'a, W> {
    out: &'a mut W,
    error: Arc<Mutex<Option<io::Error>>>,
}

impl<W: Write> Lent<'_, W> {
    fn keep<T>(&self, result: io::Result<T>) -> io::Result<T> {
        result.inspect_err(|e| {
            let mut slot = self.error.lock().unwrap_or_else(|p| p.into_inner());
            slot.get_or_insert_with(|| copy_io_error(e));
        })
    }
}

impl<W: Write> Write for Lent<'_, W> {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        let result = self.out.write(buf);
        self.keep(result)
    }

    fn flush(&mut self) -> io::Result<()> {
        let result = self.out.flush();
        self.keep(result)
    }
}

/// Writes a Parquet file of pre-encoded column chunks, row group by row
/// group, to a `W` it borrows.
pub struct ChunkFileWriter<'a, W: Write> {
    out: TrackedWrite<Lent<'a, W>>,
    error: Arc<Mutex<Option<io::Error>>>,
    descr: SchemaDescPtr,
    props: WriterProperties,
    row_groups: Vec<RowGroupMetaData>,
    /// Per row group, per column.
    column_indexes: Vec<Vec<Option<ColumnIndexMetaData>>>,
    offset_indexes: Vec<Vec<Option<OffsetIndexMetaData>>>,
}

/// The Parquet schema of a file of `schema` written with `props`, as the
/// stock Arrow writer derives it.
pub fn parquet_schema(schema: &Schema, props: &WriterProperties) -> Result<SchemaDescPtr> {
    let descr = ArrowSchemaConverter::new()
        .with_coerce_types(props.coerce_types())
        .convert(schema)?;
    Ok(Arc::new(descr))
}

impl<'a, W: Write> ChunkFileWriter<'a, W> {
    /// Starts a file of `schema` written with `props` (the Parquet schema and
    /// the embedded Arrow schema as the stock Arrow writer derives them).
    pub fn new(out: &'a mut W, schema: &Schema, mut props: WriterProperties) -> Result<Self> {
        let descr = parquet_schema(schema, &props)?;
        add_encoded_arrow_schema_to_metadata(schema, &mut props);
        let error = Arc::new(Mutex::new(None));
        let mut out = TrackedWrite::new(Lent {
            out,
            error: error.clone(),
        });
        out.write_all(MAGIC)?;
        Ok(ChunkFileWriter {
            out,
            error,
            descr,
            props,
            row_groups: Vec::new(),
            column_indexes: Vec::new(),
            offset_indexes: Vec::new(),
        })
    }

    /// The file's Parquet schema.
    #[cfg(test)]
    pub fn schema_descr(&self) -> &SchemaDescPtr {
        &self.descr
    }

    /// Checks that `chunks` make a row group of this file: one chunk per
    /// column, in schema order, with the same number of rows, whose bytes
    /// start at its first page and match its metadata; no bloom filters.
    /// (The checks of the parquet crate's private `begin_appended_column`.)
    fn check(&self, chunks: &[EncodedChunk]) -> Result<u64> {
        let fail = |m: String| Err(ParquetError::General(m));
        if chunks.len() != self.descr.num_columns() {
            return fail(format!(
                "a row group of {} column chunks for {} columns",
                chunks.len(),
                self.descr.num_columns()
            ));
        }
        let rows = chunks.first().map_or(0, |c| c.close.rows_written);
        for (i, EncodedChunk { bytes, close }) in chunks.iter().enumerate() {
            let meta = &close.metadata;
            let column = self.descr.column(i);
            if meta.column_descr() != column.as_ref() {
                return fail(format!(
                    "column chunk {i} is not of column {}",
                    column.path()
                ));
            }
            if close.rows_written != rows {
                return fail(format!(
                    "column chunk {i} has {} rows, not {rows}",
                    close.rows_written
                ));
            }
            let first = meta
                .dictionary_page_offset()
                .unwrap_or(meta.data_page_offset());
            if first != 0 || bytes.len() as i64 != meta.compressed_size() {
                return fail(format!(
                    "column chunk {i} has {} bytes from offset 0; its metadata says {} from {first}",
                    bytes.len(),
                    meta.compressed_size()
                ));
            }
            if close.bloom_filter.is_some() {
                return fail(format!("column chunk {i} has a bloom filter"));
            }
        }
        Ok(rows)
    }

    /// Appends a row group of one chunk per column, in schema order, with the
    /// same number of rows each, each chunk's offsets relative to its first
    /// page. Nothing is written if they do not fit.
    pub fn append_row_group(&mut self, chunks: Vec<EncodedChunk>) -> Result<()> {
        let rows = self.check(&chunks)?;
        let ordinal = i32::try_from(self.row_groups.len())
            .map_err(|_| ParquetError::General("too many row groups".into()))?;
        let file_offset = self.out.bytes_written() as i64;
        let mut uncompressed = 0i64;
        let mut columns = Vec::with_capacity(chunks.len());
        let mut column_indexes = Vec::with_capacity(chunks.len());
        let mut offset_indexes = Vec::with_capacity(chunks.len());
        for EncodedChunk { bytes, close } in chunks {
            let at = self.out.bytes_written() as i64;
            for piece in bytes.parts() {
                self.out.write_all(piece)?;
            }
            uncompressed += close.metadata.uncompressed_size();
            columns.push(at_file_offset(&close.metadata, at)?);
            let mut offset_index = close.offset_index;
            if let Some(index) = offset_index.as_mut() {
                for page in &mut index.page_locations {
                    page.offset += at;
                }
            }
            column_indexes.push(close.column_index);
            offset_indexes.push(offset_index.filter(|_| !self.props.offset_index_disabled()));
        }
        let row_group = RowGroupMetaData::builder(self.descr.clone())
            .set_column_metadata(columns)
            .set_total_byte_size(uncompressed)
            .set_num_rows(rows as i64)
            .set_sorting_columns(self.props.sorting_columns().cloned())
            .set_ordinal(ordinal)
            .set_file_offset(file_offset)
            .build()?;
        self.row_groups.push(row_group);
        self.column_indexes.push(column_indexes);
        self.offset_indexes.push(offset_indexes);
        Ok(())
    }

    /// Passes everything written so far on to `W`.
    pub fn flush(&mut self) -> io::Result<()> {
        self.out.flush()
    }

    /// The output the file is written to.
    pub fn inner_mut(&mut self) -> &mut W {
        self.out.inner_mut().out
    }

    /// Writes the page indexes and the footer, and flushes them to `W` (not
    /// `W`'s own buffers, if it has any).
    pub fn finish(self) -> Result<()> {
        let ChunkFileWriter {
            mut out,
            error,
            descr,
            props,
            row_groups,
            column_indexes,
            offset_indexes,
        } = self;
        out.flush()?;
        let mut index = PageIndexBuilder::try_new(row_groups.len(), descr.num_columns())?;
        for (g, (cis, ois)) in column_indexes.into_iter().zip(offset_indexes).enumerate() {
            for (c, (ci, oi)) in cis.into_iter().zip(ois).enumerate() {
                if let Some(ci) = ci {
                    index.try_put_column_index(ci, g, c)?;
                }
                if let Some(oi) = oi {
                    index.try_put_offset_index(oi, g, c)?;
                }
            }
        }
        let num_rows = row_groups.iter().map(|g| g.num_rows()).sum();
        let file = FileMetaData::new(
            props.writer_version().as_num(),
            num_rows,
            Some(props.created_by().to_owned()),
            props.key_value_metadata().cloned(),
            descr,
            None,
        );
        let metadata = ParquetMetaDataBuilder::new(file)
            .set_row_groups(row_groups)
            .set_page_index(Some(Arc::new(index.try_build()?)))
            .build();
        // The metadata writer flushes `out` as it drops it, keeping quiet
        // about errors; `Lent` keeps them.
        ParquetMetaDataWriter::new_with_tracked(out, &metadata)
            .with_write_path_in_schema(props.write_path_in_schema())
            .with_preserve_page_index_locations(false)
            .finish()?;
        let lost = error.lock().unwrap_or_else(|p| p.into_inner()).take();
        lost.map_or(Ok(()), |e| Err(e.into()))
    }
}

/// `meta` of a chunk whose first page is at file offset `at`, with the fields
/// the stock writer keeps for an appended chunk
/// (`SerializedRowGroupWriter::append_column`): the parquet crate's private
/// `finish_appended_column`, without encryption.
fn at_file_offset(meta: &ColumnChunkMetaData, at: i64) -> Result<ColumnChunkMetaData> {
    let mut b = ColumnChunkMetaData::builder(meta.column_descr_ptr())
        .set_compression_codec(meta.compression_codec())
        .set_encodings_mask(*meta.encodings_mask())
        .set_total_compressed_size(meta.compressed_size())
        .set_total_uncompressed_size(meta.uncompressed_size())
        .set_num_values(meta.num_values())
        .set_data_page_offset(meta.data_page_offset() + at)
        .set_dictionary_page_offset(meta.dictionary_page_offset().map(|d| d + at))
        .set_unencoded_byte_array_data_bytes(meta.unencoded_byte_array_data_bytes());
    if let Some(h) = meta.repetition_level_histogram() {
        b = b.set_repetition_level_histogram(Some(h.clone()));
    }
    if let Some(h) = meta.definition_level_histogram() {
        b = b.set_definition_level_histogram(Some(h.clone()));
    }
    if let Some(s) = meta.statistics() {
        b = b.set_statistics(s.clone());
    }
    if let Some(s) = meta.geo_statistics() {
        b = b.set_geo_statistics(Box::new(s.clone()));
    }
    if let Some(s) = meta.page_encoding_stats() {
        b = b.set_page_encoding_stats(s.clone());
    }
    b.build()
}
