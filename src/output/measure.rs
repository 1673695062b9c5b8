//! Tables written to nowhere, for their size: the dry run's estimate writes
//! a sample of a table's rows through the real writers (the metrics table's
//! [`ChunkFileWriter`], the trajectory table's encoder) into a byte counter,
//! and scales what they measure.

use std::io::{self, Write};

use super::parquet::encode::EncodedChunk;
use super::parquet::file::ChunkFileWriter;
use super::trajectory;
use crate::table::{Layout, TableBatch};

/// What a table written in memory took.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Measured {
    /// The whole file, in bytes.
    pub file: u64,
    /// Its column chunks' bytes (the pages), without the page indexes and
    /// the footer.
    pub data: u64,
    /// Its row groups.
    pub row_groups: u64,
    /// Its rows.
    pub rows: u64,
}

/// A writer that only counts the bytes.
#[derive(Debug, Default)]
struct Counter(u64);

impl Write for Counter {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.0 += buf.len() as u64;
        Ok(buf.len())
    }

    fn flush(&mut self) -> io::Result<()> {
        Ok(())
    }
}

/// The metrics table of `layout` made of `groups` (each a row group's
/// encoded column chunks, as [`super::row_groups::RowGroups`] makes them),
/// as the sink's file thread writes it.
pub fn metrics_file(layout: &Layout, groups: Vec<Vec<EncodedChunk>>) -> Measured {
    let mut out = Counter::default();
    let mut measured = Measured::default();
    let mut writer = ChunkFileWriter::new(&mut out, &layout.schema(), layout.writer_properties())
        .expect("the layout's schema converts");
    for group in groups {
        measured.row_groups += 1;
        measured.rows += group.first().map_or(0, |c| c.close.rows_written);
        measured.data += group.iter().map(|c| c.bytes.len()).sum::<u64>();
        writer
            .append_row_group(group)
            .expect("the row groups fit the layout, and counting cannot fail");
    }
    writer.finish().expect("counting cannot fail");
    measured.file = out.0;
    measured
}

/// The trajectory table of a [`Layout`], written by the trajectory table's
/// own encoder into a byte counter: the same bytes as the file.
pub struct TrajectoryMeasure {
    encoder: trajectory::TrajectoryEncoder<Counter>,
}

impl TrajectoryMeasure {
    /// An empty table of `layout`.
    pub fn new(layout: &Layout) -> Self {
        TrajectoryMeasure {
            encoder: trajectory::TrajectoryEncoder::new(Counter::default(), layout)
                .expect("the layout's schema converts"),
        }
    }

    /// Appends `batch`'s rows.
    pub fn write(&mut self, batch: TableBatch) {
        self.encoder.write(batch).expect("counting cannot fail");
    }

    /// Closes the open row group, so that the next rows start another (as a
    /// sample's pieces from far apart in the table would not share one).
    pub fn close_row_group(&mut self) {
        self.encoder
            .close_row_group()
            .expect("counting cannot fail");
    }

    /// Writes the footer and says what the table took.
    pub fn finish(self) -> Measured {
        let (groups, counter) = self.encoder.finish().expect("counting cannot fail");
        Measured {
            file: counter.0,
            data: groups.iter().map(|g| g.compressed_size() as u64).sum(),
            row_groups: groups.len() as u64,
            rows: groups.iter().map(|g| g.num_rows() as u64).sum(),
        }
    }
}
