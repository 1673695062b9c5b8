//! The Parquet file around encoded column chunks: the magic, the row groups,
//! the page indexes and the footer.
//!
//! Every column chunk of a sweep arrives already encoded ([`EncodedChunk`]:
//! its pages as buffers, and its metadata with offsets relative to them). The
//! stock [`SerializedRowGroupWriter::append_column`] would splice it in
//! through `std::io::copy`'s 8 KiB buffer, copying every byte twice on its way
//! to the output; [`ChunkFileWriter`] writes each page buffer once, straight to
//! the output, and keeps the metadata the stock writer would keep. The footer
//! is written by the parquet crate's own [`ParquetMetaDataWriter`], so the
//! file is the one the stock writer makes from the same chunks, byte for byte
//! (a test checks it).
//!
//! [`SerializedRowGroupWriter::append_column`]: parquet::file::writer::SerializedRowGroupWriter::append_column

use std::io::Write;
use std::sync::Arc;

use arrow_schema::Schema;
use parquet::arrow::{ArrowSchemaConverter, add_encoded_arrow_schema_to_metadata};
use parquet::errors::{ParquetError, Result};
use parquet::file::metadata::page_index::PageIndexBuilder;
use parquet::file::metadata::{
    FileMetaData, ParquetMetaDataBuilder, ParquetMetaDataWriter, RowGroupMetaData,
};
use parquet::file::page_index::column_index::ColumnIndexMetaData;
use parquet::file::page_index::offset_index::OffsetIndexMetaData;
use parquet::file::properties::WriterProperties;
use parquet::file::writer::TrackedWrite;
use parquet::schema::types::SchemaDescPtr;

use crate::encode::EncodedChunk;

/// The four bytes at the start and at the end of every Parquet file.
const MAGIC: &[u8; 4] = b"PAR1";

/// Writes a Parquet file of pre-encoded column chunks, row group by row
/// group, to `W`.
pub struct ChunkFileWriter<W: Write> {
    out: TrackedWrite<W>,
    descr: SchemaDescPtr,
    props: WriterProperties,
    row_groups: Vec<RowGroupMetaData>,
    /// Per row group, per column.
    column_indexes: Vec<Vec<Option<ColumnIndexMetaData>>>,
    offset_indexes: Vec<Vec<Option<OffsetIndexMetaData>>>,
}

impl<W: Write> ChunkFileWriter<W> {
    /// Starts a file of `schema` written with `props` (the Parquet schema and
    /// the embedded Arrow schema as the stock Arrow writer derives them).
    pub fn new(out: W, schema: &Schema, mut props: WriterProperties) -> Result<Self> {
        let descr = ArrowSchemaConverter::new()
            .with_coerce_types(props.coerce_types())
            .convert(schema)?;
        add_encoded_arrow_schema_to_metadata(schema, &mut props);
        let mut out = TrackedWrite::new(out);
        out.write_all(MAGIC)?;
        Ok(ChunkFileWriter {
            out,
            descr: Arc::new(descr),
            props,
            row_groups: Vec::new(),
            column_indexes: Vec::new(),
            offset_indexes: Vec::new(),
        })
    }

    /// The file's Parquet schema.
    pub fn schema_descr(&self) -> &SchemaDescPtr {
        &self.descr
    }

    /// Appends a row group of one chunk per column, in schema order, with the
    /// same number of rows each.
    pub fn append_row_group(&mut self, chunks: Vec<EncodedChunk>) -> Result<()> {
        if chunks.len() != self.descr.num_columns() {
            return Err(ParquetError::General(format!(
                "a row group of {} column chunks for {} columns",
                chunks.len(),
                self.descr.num_columns()
            )));
        }
        let ordinal = i32::try_from(self.row_groups.len())
            .map_err(|_| ParquetError::General("too many row groups".into()))?;
        let file_offset = self.out.bytes_written() as i64;
        let (mut rows, mut uncompressed) = (None, 0i64);
        let mut columns = Vec::with_capacity(chunks.len());
        let mut column_indexes = Vec::with_capacity(chunks.len());
        let mut offset_indexes = Vec::with_capacity(chunks.len());
        for (i, chunk) in chunks.into_iter().enumerate() {
            let EncodedChunk { bytes, close } = chunk;
            let meta = close.metadata;
            if meta.column_descr() != self.descr.column(i).as_ref() {
                return Err(ParquetError::General(format!(
                    "column chunk {i} is not of column {}",
                    self.descr.column(i).path()
                )));
            }
            if *rows.get_or_insert(close.rows_written) != close.rows_written {
                return Err(ParquetError::General(format!(
                    "column chunk {i} has {} rows, not {}",
                    close.rows_written,
                    rows.unwrap_or_default()
                )));
            }
            // The chunk's offsets are relative to its first page: move them
            // to where it lands in the file.
            let src = meta
                .dictionary_page_offset()
                .unwrap_or(meta.data_page_offset());
            let at = self.out.bytes_written() as i64;
            let to_file = |x: i64| x - src + at;
            let mut written = 0u64;
            for piece in bytes.parts() {
                self.out.write_all(piece)?;
                written += piece.len() as u64;
            }
            if written as i64 != meta.compressed_size() {
                return Err(ParquetError::General(format!(
                    "column chunk {i} has {written} bytes, its metadata says {}",
                    meta.compressed_size()
                )));
            }
            uncompressed += meta.uncompressed_size();
            let (data, dictionary) = (meta.data_page_offset(), meta.dictionary_page_offset());
            columns.push(
                meta.into_builder()
                    .set_data_page_offset(to_file(data))
                    .set_dictionary_page_offset(dictionary.map(to_file))
                    .build()?,
            );
            let mut offset_index = close.offset_index;
            if let Some(index) = offset_index.as_mut() {
                for page in &mut index.page_locations {
                    page.offset = to_file(page.offset);
                }
            }
            column_indexes.push(close.column_index);
            offset_indexes.push(offset_index);
        }
        let row_group = RowGroupMetaData::builder(self.descr.clone())
            .set_column_metadata(columns)
            .set_total_byte_size(uncompressed)
            .set_num_rows(rows.unwrap_or(0) as i64)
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
    pub fn flush(&mut self) -> std::io::Result<()> {
        self.out.flush()
    }

    /// The output the file is written to.
    pub fn inner_mut(&mut self) -> &mut W {
        self.out.inner_mut()
    }

    /// Writes the page indexes and the footer, and flushes.
    pub fn finish(self) -> Result<()> {
        let ChunkFileWriter {
            mut out,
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
        // The metadata writer owns `out` and flushes it as it drops it; a
        // failed write there is the output's to report (see `OutputFile`).
        ParquetMetaDataWriter::new_with_tracked(out, &metadata)
            .with_write_path_in_schema(props.write_path_in_schema())
            .with_preserve_page_index_locations(false)
            .finish()
    }
}
