//! The trajectory table's writer: batches of rows, handed over whole by the
//! engine, streamed into the stock Arrow writer through the same hidden
//! temporary file, fsync and rename as the metrics table.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use arrow_schema::SchemaRef;
use parquet::arrow::ArrowWriter;
use parquet::arrow::arrow_writer::ArrowWriterOptions;

use super::SinkError;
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

/// The stock Arrow writer of a table of `layout` into `out`: the trajectory
/// file's writer, and the dry run's ([`super::measure`]).
pub(crate) fn arrow_writer<W: Write + Send>(
    out: W,
    layout: &Layout,
) -> parquet::errors::Result<ArrowWriter<W>> {
    let options = ArrowWriterOptions::new().with_properties(layout.writer_properties());
    ArrowWriter::try_new_with_options(out, layout.schema(), options)
}

/// Streams [`TableBatch`]es into a Parquet file.
pub struct TrajectoryWriter {
    // Dropped before `temp`.
    writer: ArrowWriter<BufWriter<File>>,
    schema: SchemaRef,
    temp: TempFile,
}

impl TrajectoryWriter {
    /// Creates the temporary file beside `target` for a table of `layout`.
    pub fn create(target: &Path, layout: &Layout) -> Result<Self, SinkError> {
        let schema = layout.schema();
        let (temp, file) = TempFile::create(target)?;
        let writer = arrow_writer(BufWriter::with_capacity(1 << 20, file), layout)?;
        Ok(TrajectoryWriter {
            writer,
            schema,
            temp,
        })
    }

    /// Appends `batch`'s rows.
    pub fn write(&mut self, batch: TableBatch) -> Result<(), SinkError> {
        Ok(self.writer.write(&batch.into_record_batch(&self.schema))?)
    }

    /// Writes the footer and fsyncs the file, leaving it under its temporary
    /// name to be committed with [`super::commit::commit_all`].
    pub fn seal(self) -> Result<Sealed, SinkError> {
        let buf = self.writer.into_inner()?;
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
