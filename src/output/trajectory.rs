//! The trajectory table's writer: batches of rows, handed over whole by the
//! engine, encoded by the parquet crate's column writers and written
//! through the same hidden temporary file, fsync and rename as the metrics
//! table.
//!
//! The stock Arrow writer would encode the same pages, but its page writer
//! is private and leaves out the pages' CRC-32, so each column writer is
//! given a [`MemoryPages`], whose pages carry it, and each column chunk is
//! appended to the row group whole. The Arrow schema is stored in the
//! footer as the Arrow writer stores it.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::Arc;

use bytes::Bytes;
use parquet::arrow::ArrowWriter;
use parquet::arrow::arrow_writer::ArrowWriterOptions;
use parquet::arrow::{ArrowSchemaConverter, add_encoded_arrow_schema_to_metadata};
use parquet::column::writer::{ColumnWriter, get_column_writer};
use parquet::file::properties::WriterPropertiesPtr;
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::types::SchemaDescPtr;

use super::SinkError;
use super::commit::{Sealed, TempFile};
use super::parquet::checksum::MemoryPages;
use crate::table::{Layout, TableBatch};

/// The default trajectory path for a metrics table at `metrics`: its name
/// followed by `-trajectory`, before its extension, as `sweep.parquet` →
/// `sweep-trajectory.parquet`; a name without an extension gets `.parquet`,
/// as `sweep` → `sweep-trajectory.parquet`.
pub fn default_path(metrics: &Path) -> PathBuf {
    let stem = metrics
        .file_stem()
        .map_or_else(|| "sweep".into(), |s| s.to_string_lossy().into_owned());
    let ext = metrics
        .extension()
        .map_or_else(|| "parquet".into(), |e| e.to_string_lossy().into_owned());
    let name = format!("{stem}-trajectory.{ext}");
    metrics.with_file_name(name)
}

/// The stock Arrow writer of a table of `layout` into `out`: the dry run's
/// measure of the trajectory file ([`super::measure`]), whose pages are the
/// same but for their CRC-32.
pub(crate) fn arrow_writer<W: Write + Send>(
    out: W,
    layout: &Layout,
) -> parquet::errors::Result<ArrowWriter<W>> {
    let options = ArrowWriterOptions::new().with_properties(layout.writer_properties());
    ArrowWriter::try_new_with_options(out, layout.schema(), options)
}

/// The open row group: a column writer per column, each into its pages.
struct RowGroup {
    columns: Vec<(ColumnWriter<'static>, MemoryPages)>,
    rows: usize,
}

/// Streams [`TableBatch`]es into a Parquet file.
pub struct TrajectoryWriter {
    // Dropped before `temp`.
    writer: SerializedFileWriter<BufWriter<File>>,
    descr: SchemaDescPtr,
    props: WriterPropertiesPtr,
    /// Rows per row group.
    row_group_rows: usize,
    open: Option<RowGroup>,
    temp: TempFile,
}

impl TrajectoryWriter {
    /// Creates the temporary file beside `target` for a table of `layout`.
    pub fn create(target: &Path, layout: &Layout) -> Result<Self, SinkError> {
        let schema = layout.schema();
        let mut props = layout.writer_properties();
        let descr = Arc::new(
            ArrowSchemaConverter::new()
                .with_coerce_types(props.coerce_types())
                .convert(&schema)?,
        );
        add_encoded_arrow_schema_to_metadata(&schema, &mut props);
        let props = Arc::new(props);
        let (temp, file) = TempFile::create(target)?;
        let out = BufWriter::with_capacity(1 << 20, file);
        let writer = SerializedFileWriter::new(out, descr.root_schema_ptr(), props.clone())?;
        Ok(TrajectoryWriter {
            descr,
            writer,
            props,
            row_group_rows: layout.row_group_rows.max(1),
            open: None,
            temp,
        })
    }

    /// Appends `batch`'s rows, closing each row group as it fills.
    pub fn write(&mut self, batch: TableBatch) -> Result<(), SinkError> {
        let n = batch.point.len();
        debug_assert!(batch.floats.iter().all(|f| f.len() == n));
        let point: &[i64] = as_i64(&batch.point);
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
            for (i, (writer, _)) in group.columns.iter_mut().enumerate() {
                match writer {
                    ColumnWriter::Int64ColumnWriter(w) if i == 0 => {
                        w.write_batch(&point[at..at + take], None, None)?;
                    }
                    ColumnWriter::DoubleColumnWriter(w) if i > 0 => {
                        w.write_batch(&batch.floats[i - 1][at..at + take], None, None)?;
                    }
                    _ => unreachable!("a trajectory is `point` (UINT64) and doubles"),
                };
            }
            group.rows += take;
            at += take;
            if group.rows == self.row_group_rows {
                self.close_row_group()?;
            }
        }
        Ok(())
    }

    /// Closes every column writer of the open row group and appends their
    /// chunks to the file.
    fn close_row_group(&mut self) -> Result<(), SinkError> {
        let Some(group) = self.open.take() else {
            return Ok(());
        };
        let mut row_group = self.writer.next_row_group()?;
        for (writer, pages) in group.columns {
            let close = match writer {
                ColumnWriter::Int64ColumnWriter(w) => w.close()?,
                ColumnWriter::DoubleColumnWriter(w) => w.close()?,
                _ => unreachable!("a trajectory is `point` (UINT64) and doubles"),
            };
            row_group.append_column(&Bytes::from(pages.take()), close)?;
        }
        row_group.close()?;
        Ok(())
    }

    /// Writes the last row group and the footer and fsyncs the file, leaving
    /// it under its temporary name to be committed with
    /// [`super::commit::commit_all`].
    pub fn seal(mut self) -> Result<Sealed, SinkError> {
        self.close_row_group()?;
        let buf = self.writer.into_inner()?;
        let file = buf.into_inner().map_err(|e| e.into_error())?;
        self.temp.seal(file)
    }
}

/// `point`'s values as the INT64 the Parquet column stores (UINT_64 is the
/// same bits; the column's unsigned sort order is in its descriptor).
fn as_i64(values: &[u64]) -> &[i64] {
    // SAFETY: u64 and i64 have the same size, alignment and validity (every
    // bit pattern is a value of both), so the slice is reinterpreted in place
    // for as long as `values` is borrowed.
    unsafe { std::slice::from_raw_parts(values.as_ptr().cast::<i64>(), values.len()) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_name_follows_the_metrics_table() {
        assert_eq!(
            default_path(Path::new("out/seed.parquet")),
            PathBuf::from("out/seed-trajectory.parquet")
        );
        assert_eq!(
            default_path(Path::new("out/seed")),
            PathBuf::from("out/seed-trajectory.parquet")
        );
        assert_eq!(
            default_path(Path::new("seed.pq")),
            PathBuf::from("seed-trajectory.pq")
        );
    }
}
