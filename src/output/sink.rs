//! The sink: chunks → Parquet, streamed row group by row group, written safely.
//!
//! Each column of the schema has a `Plan`. Columns whose structure the sweep
//! knows (`point`, the parameters, the `system` metrics: constant along wf;
//! `wf`: cyclic) are accumulated as runs and encoded directly by
//! [`crate::output::parquet::encode`] when the row group closes. Per-row metrics arrive as
//! pages already encoded by the worker that computed the chunk
//! ([`PageEncoder`], [`crate::output::parquet::pages`]); the sink only collects them. Memory
//! therefore depends on the row-group size, not on the number of rows.
//!
//! The file is written under a hidden temporary name (`.name.pid.tmp`) in the
//! target directory, flushed, fsynced, renamed over the final name and the
//! directory fsynced. A failed or interrupted write never leaves a file that
//! looks complete: the temporary file is removed when the sink is dropped
//! unfinished.

use std::collections::HashMap;
use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::{Arc, mpsc};

use arrow_array::types::Int8Type;
use arrow_array::{
    ArrayRef, DictionaryArray, Float64Array, Int8Array, RecordBatch, StringArray, UInt64Array,
};
use arrow_buffer::{BooleanBuffer, NullBuffer, ScalarBuffer};
use arrow_schema::{DataType, Field, Schema, SchemaRef};
use parquet::arrow::ArrowWriter;
use parquet::arrow::arrow_writer::ArrowWriterOptions;
use parquet::basic::Encoding;
use parquet::file::metadata::KeyValue;
use parquet::file::properties::{WriterProperties, WriterVersion};
use parquet::schema::types::{ColumnDescPtr, ColumnPath, SchemaDescPtr};
use rayon::prelude::*;

use crate::columns::{self, Kind, METRICS, MetricSpec};
use crate::engine::kernel::{Chunk, Rows};
use crate::grid::{Compression, Grid};
use crate::output::direct::OutputFile;
use crate::output::parquet::encode::{self, EncodedChunk};
use crate::output::parquet::file::{self, ChunkFileWriter};
use crate::output::parquet::pages::{FloatColumn, FloatPage, encode_float_page};
use crate::physics::sdof::DampingClass;

/// Key of the grid file's text in the Parquet key-value metadata.
pub const META_GRID: &str = "msd-sweep.grid";
/// Key of the msd-sweep version in the Parquet key-value metadata.
pub const META_VERSION: &str = "msd-sweep.version";

/// The Arrow schema of a sweep's output: `point`, parameters, selected metrics.
pub fn schema(grid: &Grid) -> SchemaRef {
    let unit = |u: &str| HashMap::from([("unit".to_owned(), u.to_owned())]);
    let mut fields = vec![Field::new("point", DataType::UInt64, false).with_metadata(unit(""))];
    for p in columns::parameters(grid.model) {
        fields.push(Field::new(p.name, DataType::Float64, false).with_metadata(unit(p.unit)));
    }
    for s in columns::selected_metrics(grid.model, &grid.groups) {
        let dt = match s.kind {
            Kind::UInt64 => DataType::UInt64,
            Kind::Float64 => DataType::Float64,
            Kind::Category => {
                DataType::Dictionary(Box::new(DataType::Int8), Box::new(DataType::Utf8))
            }
        };
        fields.push(Field::new(s.name, dt, s.nullable).with_metadata(unit(s.unit)));
    }
    Arc::new(Schema::new(fields))
}

/// Writer properties: the grid's codec (zstd level 1 by default), the grid
/// text and version in the key-value metadata, and for per-row float metrics
/// (unique values) no dictionary and `BYTE_STREAM_SPLIT`, which lets zstd find
/// the shared exponent bytes. Repeating columns get dictionaries.
pub fn writer_properties(grid: &Grid) -> WriterProperties {
    let mut b = WriterProperties::builder()
        .set_writer_version(WriterVersion::PARQUET_1_0)
        .set_compression(encode::parquet_codec(grid.compression))
        .set_max_row_group_row_count(Some(grid.row_group_rows))
        .set_key_value_metadata(Some(vec![
            KeyValue::new(META_GRID.to_owned(), grid.source.clone()),
            KeyValue::new(
                META_VERSION.to_owned(),
                env!("CARGO_PKG_VERSION").to_owned(),
            ),
        ]));
    b = b.set_column_dictionary_enabled(ColumnPath::from("point"), false);
    for s in columns::selected_metrics(grid.model, &grid.groups) {
        if !s.constant_along_wf() && s.kind == Kind::Float64 {
            let col = ColumnPath::from(s.name);
            b = b
                .set_column_dictionary_enabled(col.clone(), false)
                .set_column_encoding(col, Encoding::BYTE_STREAM_SPLIT);
        }
    }
    b.build()
}

/// Converts rows into a record batch of `schema` (zero-copy for float columns).
pub fn record_batch(schema: &SchemaRef, grid: &Grid, rows: Rows) -> RecordBatch {
    let Rows {
        point,
        params,
        mut metrics,
        class,
    } = rows;
    let mut arrays: Vec<ArrayRef> = Vec::with_capacity(schema.fields().len());
    arrays.push(Arc::new(UInt64Array::new(ScalarBuffer::from(point), None)));
    for p in params {
        arrays.push(Arc::new(Float64Array::new(ScalarBuffer::from(p), None)));
    }
    let mut class = Some(class);
    for s in columns::selected_metrics(grid.model, &grid.groups) {
        arrays.push(match s.kind {
            Kind::Category => class_array(class.take().unwrap_or_default()),
            _ => float_array(&s, std::mem::take(&mut metrics[s.metric as usize])),
        });
    }
    RecordBatch::try_new(schema.clone(), arrays).expect("buffers match the schema")
}

fn class_array(codes: Vec<i8>) -> ArrayRef {
    let keys = Int8Array::new(ScalarBuffer::from(codes), None);
    let names: StringArray = DampingClass::ALL.iter().map(|c| Some(c.name())).collect();
    Arc::new(
        DictionaryArray::<Int8Type>::try_new(keys, Arc::new(names))
            .expect("codes index the class names"),
    )
}

fn float_array(spec: &MetricSpec, values: Vec<f64>) -> ArrayRef {
    let nulls = if spec.nullable && values.iter().any(|x| x.is_nan()) {
        Some(NullBuffer::new(BooleanBuffer::collect_bool(
            values.len(),
            |i| !values[i].is_nan(),
        )))
    } else {
        None
    };
    Arc::new(Float64Array::new(ScalarBuffer::from(values), nulls))
}

/// Writes rows into an in-memory Parquet file with the grid's schema and
/// properties through the stock Arrow writer alone: the reference that the
/// streamed file's direct encodings are tested against.
pub fn write_to_vec(grid: &Grid, batches: impl IntoIterator<Item = RecordBatch>) -> Vec<u8> {
    let mut out = Vec::new();
    {
        let options = ArrowWriterOptions::new().with_properties(writer_properties(grid));
        let mut w = ArrowWriter::try_new_with_options(&mut out, schema(grid), options)
            .expect("valid schema");
        for b in batches {
            w.write(&b).expect("in-memory write");
        }
        w.close().expect("in-memory close");
    }
    out
}

/// How one column of the schema is produced.
#[derive(Clone, Copy, Debug)]
enum Plan {
    /// `point`: encoded directly from the row group's first point.
    Point,
    /// Slow parameter `i` (constant along wf): encoded from runs.
    Param(usize),
    /// `wf`: encoded from the axis, cyclic in the point.
    Wf,
    /// A metric constant along wf: encoded from runs.
    RunMetric(MetricSpec),
    /// `damping_class`: encoded from runs.
    Class,
    /// A per-row metric: the pages the workers encoded.
    RowMetric(MetricSpec),
}

/// The runs of the open row group, for the directly encoded columns.
#[derive(Default)]
struct GroupRuns {
    start: u64,
    rows: u64,
    run_index: Vec<u64>,
    run_len: Vec<u64>,
    params: [Vec<f64>; 6],
    metrics: Vec<Vec<f64>>,
    class: Vec<i8>,
}

impl GroupRuns {
    /// Appends `chunk`'s runs, merging a run split by the chunk boundary.
    fn push(&mut self, chunk: &Chunk) {
        if self.rows == 0 {
            self.start = chunk.start;
        }
        self.rows += chunk.len as u64;
        self.metrics.resize_with(METRICS.len(), Vec::new);
        let mut skip = 0;
        if let (Some(&last), Some(&first)) = (self.run_index.last(), chunk.run_index.first())
            && last == first
        {
            *self.run_len.last_mut().expect("non-empty") += chunk.run_len[0];
            skip = 1;
        }
        self.run_index.extend_from_slice(&chunk.run_index[skip..]);
        self.run_len.extend_from_slice(&chunk.run_len[skip..]);
        for (mine, theirs) in self.params.iter_mut().zip(&chunk.run_params) {
            mine.extend_from_slice(&theirs[skip..]);
        }
        for s in METRICS.iter().filter(|s| s.constant_along_wf()) {
            let theirs = &chunk.metrics[s.metric as usize];
            if !theirs.is_empty() {
                self.metrics[s.metric as usize].extend_from_slice(&theirs[skip..]);
            }
        }
        if !chunk.class.is_empty() {
            self.class.extend_from_slice(&chunk.class[skip..]);
        }
    }

    fn clear(&mut self) {
        *self = GroupRuns {
            metrics: std::mem::take(&mut self.metrics),
            ..GroupRuns::default()
        };
        self.metrics.iter_mut().for_each(Vec::clear);
    }
}

/// A hidden temporary file beside its target, removed when dropped unless
/// [`TempFile::commit`] renamed it into place.
#[derive(Debug)]
pub struct TempFile {
    path: PathBuf,
    target: PathBuf,
    armed: bool,
}

impl TempFile {
    /// Creates `.name.pid.tmp` beside `target`.
    pub fn create(target: &Path) -> Result<(TempFile, File), SinkError> {
        Self::create_with(target, |p| File::create(p))
    }

    /// Creates `.name.pid.tmp` beside `target` as an [`OutputFile`], with
    /// `direct` I/O where the file system allows it.
    pub fn create_output(target: &Path, direct: bool) -> Result<(TempFile, OutputFile), SinkError> {
        Self::create_with(target, |p| OutputFile::with_mode(p, direct))
    }

    fn create_with<F>(
        target: &Path,
        open: impl FnOnce(&Path) -> std::io::Result<F>,
    ) -> Result<(TempFile, F), SinkError> {
        let path = temp_path(target);
        let file = open(&path).map_err(SinkError::Create)?;
        let temp = TempFile {
            path,
            target: target.to_owned(),
            armed: true,
        };
        Ok((temp, file))
    }

    /// Fsyncs `file` (this temporary file), renames it over the target and
    /// fsyncs the directory, so the target is either the old file or the new
    /// complete one, before and after a crash.
    pub fn commit(mut self, file: File) -> Result<PathBuf, SinkError> {
        file.sync_all().map_err(write_err)?;
        drop(file);
        std::fs::rename(&self.path, &self.target).map_err(write_err)?;
        self.armed = false;
        let dir = match self.target.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_owned(),
            _ => PathBuf::from("."),
        };
        File::open(&dir)
            .and_then(|d| d.sync_all())
            .map_err(write_err)?;
        Ok(self.target.clone())
    }
}

impl Drop for TempFile {
    fn drop(&mut self) {
        if self.armed {
            let _ = std::fs::remove_file(&self.path);
        }
    }
}

/// The hidden temporary name for `target`: `.name.pid.tmp` in the same directory,
/// so the rename is atomic and dataset readers skip it.
pub fn temp_path(target: &Path) -> PathBuf {
    let name = target
        .file_name()
        .map_or_else(|| "out".into(), |n| n.to_string_lossy().into_owned());
    target.with_file_name(format!(".{name}.{}.tmp", std::process::id()))
}

/// Why a sink operation failed: creating the file, or writing it.
#[derive(Debug)]
pub enum SinkError {
    /// The temporary file could not be created.
    Create(std::io::Error),
    /// Writing, flushing or renaming failed.
    Write(String),
}

pub(crate) fn write_err(e: impl std::fmt::Display) -> SinkError {
    SinkError::Write(e.to_string())
}

/// Encodes column `leaf` of a closing row group: directly from the runs, or
/// by closing its pages.
fn encode(
    grid: &Grid,
    runs: &GroupRuns,
    descr: ColumnDescPtr,
    plan: Plan,
    pages: &mut Option<&mut FloatColumn>,
) -> EncodedChunk {
    let codec = grid.compression;
    let floats = |values: &[f64], nullable| {
        encode::encode_float_runs(descr.clone(), codec, values, &runs.run_len, nullable)
    };
    match plan {
        Plan::Point => encode::encode_points(descr, codec, runs.start, runs.rows),
        Plan::Param(i) => floats(&runs.params[i], false),
        Plan::Wf => encode::encode_cyclic(descr, codec, &grid.axes[6], runs.start, runs.rows),
        Plan::RunMetric(s) => floats(&runs.metrics[s.metric as usize], s.nullable),
        Plan::Class => {
            let names: Vec<&str> = DampingClass::ALL.iter().map(|c| c.name()).collect();
            encode::encode_category_runs(descr, codec, &names, &runs.class, &runs.run_len)
        }
        Plan::RowMetric(_) => pages
            .take()
            .expect("pages for every per-row column")
            .finish(descr, codec),
    }
}

/// What the consumer sends the file thread.
enum ToFile {
    /// The next row group's column chunks.
    Group(Vec<EncodedChunk>),
    /// All row groups are sent: write the footer.
    Finish,
}

/// The thread that writes encoded row groups into the [`OutputFile`], so
/// that copying them into its buffers and waiting for the disk overlap with
/// encoding the next row group. The channel is a rendezvous: the consumer
/// waits with the next row group when the disk falls behind. The thread
/// returns the output once the footer is written.
struct FileThread {
    sender: Option<mpsc::SyncSender<ToFile>>,
    handle: Option<std::thread::JoinHandle<Result<OutputFile, SinkError>>>,
}

impl FileThread {
    fn spawn(mut out: OutputFile, schema: SchemaRef, props: WriterProperties) -> Self {
        let (sender, receiver) = mpsc::sync_channel::<ToFile>(0);
        let handle = std::thread::spawn(move || {
            let mut writer = ChunkFileWriter::new(&mut out, &schema, props).map_err(write_err)?;
            for message in receiver {
                match message {
                    ToFile::Group(group) => {
                        writer.append_row_group(group).map_err(write_err)?;
                        // Write back as we go, so the fsync before the rename
                        // finds little left to do; this thread is the only
                        // one that waits.
                        writer.flush().map_err(write_err)?;
                        writer.inner_mut().write_back().map_err(write_err)?;
                    }
                    ToFile::Finish => {
                        writer.finish().map_err(write_err)?;
                        return Ok(out);
                    }
                }
            }
            Err(write_err("the file was not finished"))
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
            return Err(self
                .join()
                .err()
                .unwrap_or_else(|| write_err("the file writer stopped")));
        }
        Ok(())
    }

    fn join(&mut self) -> Result<OutputFile, SinkError> {
        self.sender = None;
        match self.handle.take().map(|h| h.join()) {
            Some(Ok(result)) => result,
            Some(Err(_)) => Err(write_err("the file writer thread panicked")),
            None => Err(write_err("the file writer already stopped")),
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

/// Encodes a chunk's per-row metrics into pages, one per column: the part of
/// the sink that runs on the workers ([`crate::engine::sweep::run_staged`]).
#[derive(Clone, Debug)]
pub struct PageEncoder {
    codec: Compression,
    columns: Vec<MetricSpec>,
}

impl PageEncoder {
    /// Replaces `pages` with one page per per-row column of `chunk`.
    pub fn encode(&self, chunk: &Chunk, pages: &mut Vec<FloatPage>) {
        pages.clear();
        pages.extend(
            self.columns.iter().map(|s| {
                encode_float_page(self.codec, &chunk.metrics[s.metric as usize], s.nullable)
            }),
        );
    }
}

/// The open row group of a file of `grid`: chunks in, column chunks out.
struct RowGroups<'g> {
    grid: &'g Grid,
    plans: Vec<Plan>,
    descrs: Vec<ColumnDescPtr>,
    runs: GroupRuns,
    columns: Vec<FloatColumn>,
}

impl<'g> RowGroups<'g> {
    /// The row groups of a file of `grid` with the Parquet schema `descr`.
    fn new(grid: &'g Grid, descr: &SchemaDescPtr) -> Self {
        let mut plans = vec![Plan::Point];
        plans.extend((0..6).map(Plan::Param));
        plans.push(Plan::Wf);
        for s in columns::selected_metrics(grid.model, &grid.groups) {
            plans.push(match (s.kind, s.constant_along_wf()) {
                (Kind::Category, _) => Plan::Class,
                (_, true) => Plan::RunMetric(s),
                (_, false) => Plan::RowMetric(s),
            });
        }
        let per_row = plans
            .iter()
            .filter(|p| matches!(p, Plan::RowMetric(_)))
            .count();
        RowGroups {
            grid,
            plans,
            descrs: (0..descr.num_columns()).map(|i| descr.column(i)).collect(),
            runs: GroupRuns::default(),
            columns: (0..per_row).map(|_| FloatColumn::default()).collect(),
        }
    }

    /// The encoder of the per-row columns, in schema order.
    fn page_encoder(&self) -> PageEncoder {
        PageEncoder {
            codec: self.grid.compression,
            columns: self
                .plans
                .iter()
                .filter_map(|p| match p {
                    Plan::RowMetric(s) => Some(*s),
                    _ => None,
                })
                .collect(),
        }
    }

    /// Adds `chunk` and its per-row `pages` to the open row group; returns
    /// its column chunks when that fills it.
    fn push(&mut self, chunk: &Chunk, pages: &mut Vec<FloatPage>) -> Option<Vec<EncodedChunk>> {
        assert_eq!(
            pages.len(),
            self.columns.len(),
            "one page per per-row column"
        );
        self.runs.push(chunk);
        for (column, page) in self.columns.iter_mut().zip(pages.drain(..)) {
            column.push(page);
        }
        (self.runs.rows >= self.grid.row_group_rows as u64).then(|| self.close())
    }

    /// The column chunks of the open row group, if it has rows, encoded in
    /// parallel; the next row group starts empty.
    fn take(&mut self) -> Option<Vec<EncodedChunk>> {
        (self.runs.rows > 0).then(|| self.close())
    }

    fn close(&mut self) -> Vec<EncodedChunk> {
        let mut columns = self.columns.iter_mut();
        let mut slots: Vec<Option<&mut FloatColumn>> = self
            .plans
            .iter()
            .map(|plan| match plan {
                Plan::RowMetric(_) => columns.next(),
                _ => None,
            })
            .collect();
        let (grid, runs, descrs) = (self.grid, &self.runs, &self.descrs);
        let encoded = self
            .plans
            .par_iter()
            .zip(slots.par_iter_mut())
            .zip(descrs.par_iter())
            .map(|((plan, pages), descr)| encode(grid, runs, descr.clone(), *plan, pages))
            .collect();
        self.runs.clear();
        encoded
    }
}

/// Streams chunks into a Parquet file.
pub struct ParquetSink<'g> {
    // Dropped before `temp`: the file thread stops before the file is removed.
    file: FileThread,
    temp: TempFile,
    groups: RowGroups<'g>,
}

impl<'g> ParquetSink<'g> {
    /// Creates the temporary file beside `target`, with the schema and
    /// properties of `grid`, written with `direct` I/O where possible.
    pub fn create(target: &Path, grid: &'g Grid, direct: bool) -> Result<Self, SinkError> {
        let schema = schema(grid);
        let (temp, out) = TempFile::create_output(target, direct)?;
        let props = writer_properties(grid);
        let descr = file::parquet_schema(&schema, &props).map_err(write_err)?;
        let groups = RowGroups::new(grid, &descr);
        Ok(ParquetSink {
            file: FileThread::spawn(out, schema, props),
            temp,
            groups,
        })
    }

    /// The encoder of this file's per-row columns, in schema order, for the
    /// workers ([`crate::engine::sweep::run_staged`]).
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

    /// Closes the file, fsyncs it, renames it to the target name and fsyncs
    /// the directory. Only after this returns is the output visible.
    pub fn finish(mut self) -> Result<PathBuf, SinkError> {
        if let Some(group) = self.groups.take() {
            self.file.send(ToFile::Group(group))?;
        }
        let out = self.file.close()?;
        self.temp.commit(out.finish().map_err(write_err)?)
    }
}

#[cfg(test)]
mod tests {
    use bytes::Bytes;

    use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;

    use super::*;
    use crate::grid::{Limits, parse};

    /// The row groups of `grid`'s sweep, as the sink makes them.
    fn row_groups(grid: &Grid, descr: &SchemaDescPtr) -> Vec<Vec<EncodedChunk>> {
        let mut groups = RowGroups::new(grid, descr);
        let encoder = groups.page_encoder();
        let (mut out, mut pages) = (Vec::new(), Vec::new());
        crate::engine::sweep::run(grid, |chunk| {
            encoder.encode(chunk, &mut pages);
            out.extend(groups.push(chunk, &mut pages));
            Ok::<(), ()>(())
        })
        .unwrap();
        out.extend(groups.take());
        out
    }

    /// `grid`'s file from [`ChunkFileWriter`], and from the stock file writer
    /// splicing in the same column chunks.
    fn both_files(grid: &Grid) -> (Vec<u8>, Vec<u8>) {
        let (schema, props) = (schema(grid), writer_properties(grid));
        let mut ours = Vec::new();
        let mut file = ChunkFileWriter::new(&mut ours, &schema, props.clone()).unwrap();
        let groups = row_groups(grid, &file.schema_descr().clone());
        let options = ArrowWriterOptions::new().with_properties(props);
        let stock = ArrowWriter::try_new_with_options(Vec::new(), schema, options).unwrap();
        let (mut stock, _) = stock.into_serialized_writer().unwrap();
        for group in groups {
            let mut rg = stock.next_row_group().unwrap();
            for chunk in &group {
                let bytes = Bytes::from(chunk.bytes.parts().concat());
                rg.append_column(&bytes, chunk.close.clone()).unwrap();
            }
            rg.close().unwrap();
            file.append_row_group(group).unwrap();
        }
        file.finish().unwrap();
        (ours, stock.into_inner().unwrap())
    }

    #[test]
    fn the_file_is_the_stock_writers_splice_for_every_kind_of_column() {
        // Every plan: point (delta), parameters and system metrics (dictionary
        // pages, runs split across chunks and row groups), damping_class
        // (strings), wf (cyclic), per-row pages; nullable run and per-row
        // columns (c = 0 is undamped: no settling time, no Q); both models,
        // every codec, a short last row group.
        let codecs = ["zstd", "snappy", "lz4", "none"];
        for (i, codec) in codecs.iter().enumerate() {
            let model = if i % 2 == 0 {
                "mechanical"
            } else {
                "electrical"
            };
            let (a, b, c) = if model == "mechanical" {
                ("m", "k", "c")
            } else {
                ("L", "C", "R")
            };
            let text = format!(
                "model = \"{model}\"\n[parameters]\n{a} = [1.0, 2.0]\n{b} = [1.0, 4.0]\n\
                 {c} = [0.0, 0.5, 3.0]\nwf = {{ start = 0.0, stop = 3.0, num = 3001 }}\n\
                 [metrics]\ngroups = [\"system\", \"response\", \"transient\"]\nhorizon = 5.0\n\
                 [output]\ncompression = \"{codec}\"\nrow_group_rows = 15000\n"
            );
            let grid = parse(&text, "t", Limits::default()).unwrap();
            let (ours, stock) = both_files(&grid);
            assert!(ours == stock, "{model} {codec}: not the stock splice");
            let meta = ParquetRecordBatchReaderBuilder::try_new(Bytes::from(ours)).unwrap();
            assert_eq!(meta.metadata().num_row_groups(), 3);
            assert_eq!(meta.metadata().file_metadata().num_rows(), 36012);
        }
    }
}
