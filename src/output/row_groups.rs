//! Row-group assembly: chunks in, encoded column chunks out.
//!
//! Columns whose structure the sweep knows (`point`, the slow parameters and
//! the metrics constant along wf, stored per run; `wf`, cyclic) are
//! accumulated as runs and encoded directly by [`super::parquet::encode`]
//! when the row group closes. Per-row metrics arrive as pages already encoded
//! by the worker that computed the chunk ([`PageEncoder`]); the row group
//! only collects them. Memory therefore depends on the row-group size, not on
//! the number of rows.

use parquet::schema::types::{ColumnDescPtr, SchemaDescPtr};
use rayon::prelude::*;

use super::parquet::encode::{self, EncodedChunk};
use super::parquet::pages::{FloatColumn, FloatPage, encode_float_page};
use crate::table::{Chunk, Column, Compression, FloatEncoding, Layout, Source};

/// The runs of the open row group, for the directly encoded columns.
#[derive(Default)]
struct GroupRuns {
    start: u64,
    rows: u64,
    run_index: Vec<u64>,
    run_len: Vec<u64>,
    params: Vec<Vec<f64>>,
    metrics: Vec<Vec<f64>>,
    class: Vec<i8>,
}

impl GroupRuns {
    /// Appends `chunk`'s runs, merging a run split by the chunk boundary;
    /// `run_slots` are the metric buffers held per run.
    fn push(&mut self, chunk: &Chunk, run_slots: &[usize]) {
        if self.rows == 0 {
            self.start = chunk.start;
        }
        self.rows += chunk.len as u64;
        self.metrics.resize_with(chunk.metrics.len(), Vec::new);
        let mut skip = 0;
        if let (Some(&last), Some(&first)) = (self.run_index.last(), chunk.run_index.first())
            && last == first
        {
            *self.run_len.last_mut().expect("non-empty") += chunk.run_len[0];
            skip = 1;
        }
        self.run_index.extend_from_slice(&chunk.run_index[skip..]);
        self.run_len.extend_from_slice(&chunk.run_len[skip..]);
        self.params.resize_with(chunk.run_params.len(), Vec::new);
        for (mine, theirs) in self.params.iter_mut().zip(&chunk.run_params) {
            mine.extend_from_slice(&theirs[skip..]);
        }
        for &slot in run_slots {
            self.metrics[slot].extend_from_slice(&chunk.metrics[slot][skip..]);
        }
        if !chunk.class.is_empty() {
            self.class.extend_from_slice(&chunk.class[skip..]);
        }
    }

    fn clear(&mut self) {
        *self = GroupRuns {
            params: std::mem::take(&mut self.params),
            metrics: std::mem::take(&mut self.metrics),
            ..GroupRuns::default()
        };
        self.params.iter_mut().for_each(Vec::clear);
        self.metrics.iter_mut().for_each(Vec::clear);
    }
}

/// Whether `runs` runs over `rows` rows are too short for a dictionary of
/// run values to pay: under two rows a run on average (a grid whose wf has
/// one value, a design's systems at one frequency), nearly every run has a
/// value of its own, and hashing each only to store it once is the most
/// expensive way to write it. A row group of fewer than [`MANY_RUNS`] runs
/// keeps its dictionary: it costs nothing there.
fn short_runs(runs: u64, rows: u64) -> bool {
    runs >= MANY_RUNS && runs * 2 > rows
}

/// See [`short_runs`].
const MANY_RUNS: u64 = 4096;

/// Rows per page of a column written row by row.
const PAGE_ROWS: usize = 1 << 15;

/// A column constant along runs, written as the per-row columns are: each
/// run's value repeated over its rows, in pages of `float_encoding`.
fn per_row_pages(
    (codec, float_encoding): (Compression, FloatEncoding),
    values: &[f64],
    lens: &[u64],
    nullable: bool,
    descr: ColumnDescPtr,
) -> EncodedChunk {
    let expanded: Vec<f64>;
    let rows = if lens.iter().all(|&n| n == 1) {
        values
    } else {
        expanded = values
            .iter()
            .zip(lens)
            .flat_map(|(&v, &n)| std::iter::repeat_n(v, n as usize))
            .collect();
        &expanded
    };
    let mut column = FloatColumn::default();
    for part in rows.chunks(PAGE_ROWS) {
        column.push(encode_float_page(codec, float_encoding, part, nullable));
    }
    column.finish(descr, codec)
}

/// Encodes column `source` of a closing row group: directly from the runs,
/// or by closing its pages.
fn encode(
    (codec, float_encoding, distinct): (Compression, FloatEncoding, bool),
    runs: &GroupRuns,
    descr: ColumnDescPtr,
    column: &Column,
    pages: &mut Option<&mut FloatColumn>,
) -> EncodedChunk {
    let floats = |values: &[f64], nullable| {
        if short_runs(values.len() as u64, runs.rows) {
            return per_row_pages(
                (codec, float_encoding),
                values,
                &runs.run_len,
                nullable,
                descr.clone(),
            );
        }
        let dedupe = !distinct;
        encode::encode_float_runs(
            descr.clone(),
            codec,
            values,
            &runs.run_len,
            nullable,
            dedupe,
        )
    };
    match &column.source {
        Source::Point => encode::encode_points(descr, codec, runs.start, runs.rows),
        Source::Sample(points) => {
            let samples: Vec<u64> = runs.run_index.iter().map(|r| r % points).collect();
            encode::encode_u64_runs(descr, codec, &samples, &runs.run_len)
        }
        Source::RunParam(i) => floats(&runs.params[*i], false),
        Source::Cyclic(values) => {
            encode::encode_cyclic(descr, codec, values, runs.start, runs.rows)
        }
        Source::RunMetric(i) => floats(&runs.metrics[*i], column.nullable),
        Source::Category(names) => {
            encode::encode_category_runs(descr, codec, names, &runs.class, &runs.run_len)
        }
        Source::CategoryRun(i, names) => {
            let codes: Vec<i8> = runs.metrics[*i].iter().map(|&c| c as i8).collect();
            encode::encode_category_runs(descr, codec, names, &codes, &runs.run_len)
        }
        Source::RowMetric(_) => pages
            .take()
            .expect("pages for every per-row column")
            .finish(descr, codec),
        Source::Repeated | Source::RowValues => {
            unreachable!("a metrics table has no columns handed over whole")
        }
    }
}

/// Encodes a chunk's per-row metrics into pages, one per column: the part of
/// the writer that runs on the workers, right after the kernel.
#[derive(Clone, Debug)]
pub struct PageEncoder {
    codec: Compression,
    float_encoding: FloatEncoding,
    /// (buffer index, nullable) of each per-row column, in file order.
    columns: Vec<(usize, bool)>,
}

impl PageEncoder {
    /// Replaces `pages` with one page per per-row column of `chunk`.
    pub fn encode(&self, chunk: &Chunk, pages: &mut Vec<FloatPage>) {
        pages.clear();
        pages.extend(self.columns.iter().map(|&(i, nullable)| {
            encode_float_page(self.codec, self.float_encoding, &chunk.metrics[i], nullable)
        }));
    }
}

/// The open row group of a table: chunks in, column chunks out.
pub struct RowGroups<'l> {
    layout: &'l Layout,
    /// The metric buffers held per run.
    run_slots: Vec<usize>,
    descrs: Vec<ColumnDescPtr>,
    runs: GroupRuns,
    /// The pages of each per-row column, in file order.
    columns: Vec<FloatColumn>,
}

impl<'l> RowGroups<'l> {
    /// The row groups of a table of `layout` with the Parquet schema `descr`.
    pub fn new(layout: &'l Layout, descr: &SchemaDescPtr) -> Self {
        let per_row = layout.row_metrics().len();
        RowGroups {
            layout,
            run_slots: layout.run_slots(),
            descrs: (0..descr.num_columns()).map(|i| descr.column(i)).collect(),
            runs: GroupRuns::default(),
            columns: (0..per_row).map(|_| FloatColumn::default()).collect(),
        }
    }

    /// The encoder of the per-row columns, in file order.
    pub fn page_encoder(&self) -> PageEncoder {
        PageEncoder {
            codec: self.layout.compression,
            float_encoding: self.layout.float_encoding,
            columns: self.layout.row_metrics(),
        }
    }

    /// Adds `chunk` and its per-row `pages` to the open row group; returns
    /// its column chunks when that fills it.
    pub fn push(&mut self, chunk: &Chunk, pages: &mut Vec<FloatPage>) -> Option<Vec<EncodedChunk>> {
        assert_eq!(
            pages.len(),
            self.columns.len(),
            "one page per per-row column"
        );
        self.runs.push(chunk, &self.run_slots);
        for (column, page) in self.columns.iter_mut().zip(pages.drain(..)) {
            column.push(page);
        }
        (self.runs.rows >= self.layout.row_group_rows as u64).then(|| self.close())
    }

    /// The column chunks of the open row group, if it has rows, encoded in
    /// parallel; the next row group starts empty.
    pub fn take(&mut self) -> Option<Vec<EncodedChunk>> {
        (self.runs.rows > 0).then(|| self.close())
    }

    fn close(&mut self) -> Vec<EncodedChunk> {
        let mut columns = self.columns.iter_mut();
        let mut slots: Vec<Option<&mut FloatColumn>> = self
            .layout
            .columns
            .iter()
            .map(|c| match c.source {
                Source::RowMetric(_) => columns.next(),
                _ => None,
            })
            .collect();
        let l = self.layout;
        let codec = (l.compression, l.float_encoding, l.distinct_runs);
        let (runs, descrs) = (&self.runs, &self.descrs);
        let encoded = self
            .layout
            .columns
            .par_iter()
            .zip(slots.par_iter_mut())
            .zip(descrs.par_iter())
            .map(|((column, pages), descr)| encode(codec, runs, descr.clone(), column, pages))
            .collect();
        self.runs.clear();
        encoded
    }
}
