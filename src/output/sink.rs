//! The sink: chunks → Parquet, streamed row group by row group, written safely.
//!
//! The row groups are assembled by [`RowGroups`] (run columns encoded
//! directly, per-row pages collected); a file thread writes them and the
//! footer into the [`OutputFile`] while the next row group is assembled; the
//! file is committed by the protocol of [`super::commit`].

use std::path::Path;
use std::sync::mpsc;

use arrow_schema::SchemaRef;
use parquet::file::properties::WriterProperties;

use super::SinkError;
use super::commit::{Sealed, TempFile};
use super::direct::OutputFile;
use super::parquet::encode::EncodedChunk;
use super::parquet::file::{self, ChunkFileWriter};
use super::parquet::pages::FloatPage;
pub use super::row_groups::{PageEncoder, RowGroups};
use crate::table::{Chunk, Layout};

/// What the consumer sends the file thread.
enum ToFile {
    /// The next row group's column chunks.
    Group(Vec<EncodedChunk>),
    /// All row groups are sent: write the footer.
    Finish,
}

/// The thread that writes encoded row groups into the [`OutputFile`], so
/// that copying them into its buffers and waiting for the disk overlap with
/// encoding the next row group. The channel holds one row group besides the
/// one being written, so that a write that stalls for a moment does not
/// stall the workers (on an 8-mass chain, 4 row groups of 90 MB, that took
/// the run to disk from 2.38 s to 2.11 s); the consumer waits with the next
/// row group when the disk falls behind by two. The thread returns the
/// output once the footer is written.
struct FileThread {
    sender: Option<mpsc::SyncSender<ToFile>>,
    handle: Option<std::thread::JoinHandle<Result<OutputFile, SinkError>>>,
}

impl FileThread {
    fn spawn(mut out: OutputFile, schema: SchemaRef, props: WriterProperties) -> Self {
        let (sender, receiver) = mpsc::sync_channel::<ToFile>(1);
        let handle = std::thread::spawn(move || {
            let mut writer = ChunkFileWriter::new(&mut out, &schema, props)?;
            for message in receiver {
                match message {
                    ToFile::Group(group) => {
                        writer.append_row_group(group)?;
                        // Write back as we go, so the fsync before the rename
                        // finds little left to do; this thread is the only
                        // one that waits.
                        writer.flush()?;
                        writer.inner_mut().write_back()?;
                    }
                    ToFile::Finish => {
                        writer.finish()?;
                        return Ok(out);
                    }
                }
            }
            // The sink dropped its end unfinished: no footer.
            Err(SinkError::WriterStopped)
        });
        FileThread {
            sender: Some(sender),
            handle: Some(handle),
        }
    }

    /// Queues a message; if the thread has stopped on an error, returns it.
    fn send(&mut self, message: ToFile) -> Result<(), SinkError> {
        let sender = self.sender.as_ref().expect("open until close");
        if sender.send(message).is_err() {
            return Err(self.join().err().unwrap_or(SinkError::WriterStopped));
        }
        Ok(())
    }

    fn join(&mut self) -> Result<OutputFile, SinkError> {
        self.sender = None;
        match self.handle.take().map(|h| h.join()) {
            Some(Ok(result)) => result,
            Some(Err(_)) => Err(SinkError::WriterPanicked),
            None => Err(SinkError::WriterStopped),
        }
    }

    /// Writes the footer after every queued row group and returns the output.
    fn close(mut self) -> Result<OutputFile, SinkError> {
        self.send(ToFile::Finish)?;
        self.join()
    }
}

impl Drop for FileThread {
    fn drop(&mut self) {
        // Unfinished: stop the thread (no footer); the sink then removes
        // the temp file.
        let _ = self.join();
    }
}

/// Streams chunks into a Parquet file.
pub struct ParquetSink<'l> {
    // Dropped before `temp`: the file thread stops before the file is removed.
    file: FileThread,
    temp: TempFile,
    groups: RowGroups<'l>,
}

impl<'l> ParquetSink<'l> {
    /// Creates the temporary file beside `target`, with the schema and
    /// properties of `layout`, written with `direct` I/O where possible.
    pub fn create(target: &Path, layout: &'l Layout, direct: bool) -> Result<Self, SinkError> {
        let schema = layout.schema();
        let (temp, out) = TempFile::create_output(target, direct)?;
        let props = layout.writer_properties();
        let descr = file::parquet_schema(&schema, &props)?;
        let groups = RowGroups::new(layout, &descr);
        Ok(ParquetSink {
            file: FileThread::spawn(out, schema, props),
            temp,
            groups,
        })
    }

    /// The encoder of this file's per-row columns, in schema order, for the
    /// workers.
    pub fn page_encoder(&self) -> PageEncoder {
        self.groups.page_encoder()
    }

    /// Adds `chunk`, whose per-row pages [`PageEncoder::encode`] made, to the
    /// open row group, and hands the row group to the file thread when it is
    /// full. Chunks must not straddle row groups (the sweep cuts them at
    /// multiples of `row_group_rows`).
    pub fn write(&mut self, chunk: &Chunk, pages: &mut Vec<FloatPage>) -> Result<(), SinkError> {
        match self.groups.push(chunk, pages) {
            Some(group) => self.file.send(ToFile::Group(group)),
            None => Ok(()),
        }
    }

    /// Closes the file and fsyncs it, leaving it under its temporary name to
    /// be committed with [`super::commit::commit_all`] (with the tables
    /// written after it).
    pub fn seal(mut self) -> Result<Sealed, SinkError> {
        if let Some(group) = self.groups.take() {
            self.file.send(ToFile::Group(group))?;
        }
        let out = self.file.close()?;
        self.temp.seal(out.finish()?)
    }
}
