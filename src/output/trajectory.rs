//! The trajectory table's writer: batches of rows, handed over whole by the
//! engine, encoded with the layout's writer properties, every page with its
//! CRC-32 ([`ArrowFileWriter`]), and written through the same hidden
//! temporary file, fsync and rename as the metrics table.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use arrow_schema::SchemaRef;
use parquet::file::metadata::RowGroupMetaData;

use super::SinkError;
use super::arrow_file::ArrowFileWriter;
use super::commit::{Sealed, TempFile};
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

/// The trajectory table of a [`Layout`] encoded into `W`, every page with
/// its CRC-32 ([`ArrowFileWriter`]): the file's writer
/// ([`TrajectoryWriter`]) and the dry run's measure
/// ([`super::measure::TrajectoryMeasure`]), which is therefore exact.
pub(crate) struct TrajectoryEncoder<W: Write + Send> {
    writer: ArrowFileWriter<W>,
    schema: SchemaRef,
}

impl<W: Write + Send> TrajectoryEncoder<W> {
    /// An empty table of `layout` into `out`.
    pub(crate) fn new(out: W, layout: &Layout) -> parquet::errors::Result<Self> {
        let schema = layout.schema();
        Ok(TrajectoryEncoder {
            writer: ArrowFileWriter::try_new(out, &schema, layout.writer_properties())?,
            schema,
        })
    }

    /// Appends `batch`'s rows, closing each row group as it fills.
    pub(crate) fn write(&mut self, batch: TableBatch) -> parquet::errors::Result<()> {
        self.writer.write(&batch.into_record_batch(&self.schema))
    }

    /// Closes the open row group, if any.
    pub(crate) fn close_row_group(&mut self) -> parquet::errors::Result<()> {
        self.writer.flush()
    }

    /// Writes the last row group and the footer; returns the row groups'
    /// metadata and the output.
    pub(crate) fn finish(self) -> parquet::errors::Result<(Vec<RowGroupMetaData>, W)> {
        self.writer.finish()
    }
}

/// Streams [`TableBatch`]es into a Parquet file.
pub struct TrajectoryWriter {
    // Dropped before `temp`.
    encoder: TrajectoryEncoder<BufWriter<File>>,
    temp: TempFile,
}

impl TrajectoryWriter {
    /// Creates the temporary file beside `target` for a table of `layout`.
    pub fn create(target: &Path, layout: &Layout) -> Result<Self, SinkError> {
        let (temp, file) = TempFile::create(target)?;
        let out = BufWriter::with_capacity(1 << 20, file);
        Ok(TrajectoryWriter {
            encoder: TrajectoryEncoder::new(out, layout)?,
            temp,
        })
    }

    /// Appends `batch`'s rows.
    pub fn write(&mut self, batch: TableBatch) -> Result<(), SinkError> {
        Ok(self.encoder.write(batch)?)
    }

    /// Writes the last row group and the footer and fsyncs the file, leaving
    /// it under its temporary name to be committed with
    /// [`super::commit::commit_all`].
    pub fn seal(self) -> Result<Sealed, SinkError> {
        let (_, buf) = self.encoder.finish()?;
        let file = buf.into_inner().map_err(|e| e.into_error())?;
        self.temp.seal(file)
    }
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
