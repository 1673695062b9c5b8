//! Record batches into Parquet whose every page carries its CRC-32: the
//! trajectory table's writer, and the `sensitivity` command's table.
//!
//! The stock Arrow writer's page writer is private and leaves the pages'
//! `crc` out, so each column is encoded by the parquet crate's public column
//! writer (`get_column_writer`) into a page writer of ours, whose pages carry
//! it, and each column chunk is appended to its row group whole. The Arrow
//! schema is stored in the footer as the Arrow writer stores it, so readers
//! see the same types (a dictionary column is a dictionary again). Flat
//! schemas of the types these tables hold are supported: Float64, Int64,
//! UInt64, Utf8 and dictionaries of Utf8, nullable or not.

use std::io::Write;
use std::sync::Arc;

use arrow_array::cast::AsArray;
use arrow_array::types::{Float64Type, Int64Type, UInt64Type};
use arrow_array::{Array, RecordBatch};
use arrow_schema::{DataType, SchemaRef};
use bytes::Bytes;
use parquet::arrow::{ArrowSchemaConverter, add_encoded_arrow_schema_to_metadata};
use parquet::column::writer::{ColumnWriter, get_column_writer};
use parquet::data_type::ByteArray;
use parquet::errors::{ParquetError, Result};
use parquet::file::metadata::RowGroupMetaData;
use parquet::file::properties::{WriterProperties, WriterPropertiesPtr};
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::types::SchemaDescPtr;

use super::parquet::checksum::MemoryPages;

/// The open row group: a column writer per column, each into its pages.
struct RowGroup {
    columns: Vec<(ColumnWriter<'static>, MemoryPages)>,
    rows: usize,
}

/// A Parquet file of record batches of one schema, written into `W`, every
/// page with its CRC-32 (see the module doc).
pub struct ArrowFileWriter<W: Write + Send> {
    writer: SerializedFileWriter<W>,
    descr: SchemaDescPtr,
    props: WriterPropertiesPtr,
    /// Rows per row group (the properties' maximum).
    row_group_rows: usize,
    open: Option<RowGroup>,
}

impl<W: Write + Send> ArrowFileWriter<W> {
    /// A file of `schema` into `out`, with `props`.
    ///
    /// # Errors
    ///
    /// When the schema does not convert, or has a type or a nesting that
    /// this writer does not support.
    pub fn try_new(out: W, schema: &SchemaRef, mut props: WriterProperties) -> Result<Self> {
        for f in schema.fields() {
            if !supported(f.data_type()) {
                return Err(ParquetError::NYI(format!(
                    "column {} of type {}",
                    f.name(),
                    f.data_type()
                )));
            }
        }
        let descr = Arc::new(
            ArrowSchemaConverter::new()
                .with_coerce_types(props.coerce_types())
                .convert(schema)?,
        );
        add_encoded_arrow_schema_to_metadata(schema, &mut props);
        let row_group_rows = props.max_row_group_row_count().unwrap_or(1 << 20).max(1);
        let props = Arc::new(props);
        let writer = SerializedFileWriter::new(out, descr.root_schema_ptr(), props.clone())?;
        Ok(ArrowFileWriter {
            writer,
            descr,
            props,
            row_group_rows,
            open: None,
        })
    }

    /// Appends `batch`'s rows, closing each row group as it fills.
    ///
    /// # Errors
    ///
    /// When encoding or writing fails.
    pub fn write(&mut self, batch: &RecordBatch) -> Result<()> {
        let n = batch.num_rows();
        let mut at = 0;
        while at < n {
            let group = self.open.get_or_insert_with(|| RowGroup {
                columns: (0..self.descr.num_columns())
                    .map(|i| {
                        let pages = MemoryPages::default();
                        let writer = get_column_writer(
                            self.descr.column(i),
                            self.props.clone(),
                            Box::new(pages.clone()),
                        );
                        (writer, pages)
                    })
                    .collect(),
                rows: 0,
            });
            let take = (n - at).min(self.row_group_rows - group.rows);
            for (array, (writer, _)) in batch.columns().iter().zip(&mut group.columns) {
                write_column(writer, &array.slice(at, take))?;
            }
            group.rows += take;
            at += take;
            if group.rows == self.row_group_rows {
                self.flush()?;
            }
        }
        Ok(())
    }

    /// Closes the open row group, if any: its column chunks are appended to
    /// the file.
    ///
    /// # Errors
    ///
    /// When encoding or writing fails.
    pub fn flush(&mut self) -> Result<()> {
        let Some(group) = self.open.take() else {
            return Ok(());
        };
        let mut row_group = self.writer.next_row_group()?;
        for (writer, pages) in group.columns {
            let close = match writer {
                ColumnWriter::Int64ColumnWriter(w) => w.close()?,
                ColumnWriter::DoubleColumnWriter(w) => w.close()?,
                ColumnWriter::ByteArrayColumnWriter(w) => w.close()?,
                _ => unreachable!("only the supported types have writers"),
            };
            row_group.append_column(&Bytes::from(pages.take()), close)?;
        }
        row_group.close()?;
        Ok(())
    }

    /// Writes the last row group and the footer; returns the row groups'
    /// metadata and the output.
    ///
    /// # Errors
    ///
    /// When encoding or writing fails.
    pub fn finish(mut self) -> Result<(Vec<RowGroupMetaData>, W)> {
        self.flush()?;
        let groups = self.writer.flushed_row_groups().to_vec();
        Ok((groups, self.writer.into_inner()?))
    }
}

/// Whether a column of `t` can be written.
fn supported(t: &DataType) -> bool {
    match t {
        DataType::Float64 | DataType::Int64 | DataType::UInt64 | DataType::Utf8 => true,
        DataType::Dictionary(_, value) => **value == DataType::Utf8,
        _ => false,
    }
}

/// Writes `array`'s rows into its column writer: the non-null values, with
/// definition levels where the column is nullable.
fn write_column(writer: &mut ColumnWriter<'static>, array: &dyn Array) -> Result<()> {
    let levels: Option<Vec<i16>> = (writer_def_level(writer) > 0).then(|| {
        (0..array.len())
            .map(|i| i16::from(array.is_valid(i)))
            .collect()
    });
    let levels = levels.as_deref();
    let valid = |i: &usize| array.is_valid(*i);
    match (writer, array.data_type()) {
        (ColumnWriter::DoubleColumnWriter(w), DataType::Float64) => {
            let values = array.as_primitive::<Float64Type>().values();
            if array.null_count() == 0 {
                w.write_batch(values, levels, None)?;
            } else {
                let kept: Vec<f64> = (0..array.len()).filter(valid).map(|i| values[i]).collect();
                w.write_batch(&kept, levels, None)?;
            }
        }
        (ColumnWriter::Int64ColumnWriter(w), DataType::Int64) => {
            let values = array.as_primitive::<Int64Type>().values();
            let kept: Vec<i64> = (0..array.len()).filter(valid).map(|i| values[i]).collect();
            w.write_batch(&kept, levels, None)?;
        }
        (ColumnWriter::Int64ColumnWriter(w), DataType::UInt64) => {
            // UINT_64 is the same bits in INT64; the column's unsigned sort
            // order is in its descriptor.
            let values = array.as_primitive::<UInt64Type>().values();
            let kept: Vec<i64> = (0..array.len())
                .filter(valid)
                .map(|i| values[i] as i64)
                .collect();
            w.write_batch(&kept, levels, None)?;
        }
        (ColumnWriter::ByteArrayColumnWriter(w), DataType::Utf8) => {
            let strings = array.as_string::<i32>();
            let kept: Vec<ByteArray> = (0..array.len())
                .filter(valid)
                .map(|i| ByteArray::from(strings.value(i)))
                .collect();
            w.write_batch(&kept, levels, None)?;
        }
        (ColumnWriter::ByteArrayColumnWriter(w), DataType::Dictionary(..)) => {
            let dict = array.as_any_dictionary();
            let strings = dict.values().as_string::<i32>();
            let keys = dict.normalized_keys();
            let kept: Vec<ByteArray> = (0..array.len())
                .filter(valid)
                .map(|i| ByteArray::from(strings.value(keys[i])))
                .collect();
            w.write_batch(&kept, levels, None)?;
        }
        (_, t) => return Err(ParquetError::NYI(format!("a column of type {t}"))),
    }
    Ok(())
}

/// The column's largest definition level (0 for a required column).
fn writer_def_level(writer: &ColumnWriter<'static>) -> i16 {
    match writer {
        ColumnWriter::Int64ColumnWriter(w) => w.get_descriptor().max_def_level(),
        ColumnWriter::DoubleColumnWriter(w) => w.get_descriptor().max_def_level(),
        ColumnWriter::ByteArrayColumnWriter(w) => w.get_descriptor().max_def_level(),
        _ => 0,
    }
}
