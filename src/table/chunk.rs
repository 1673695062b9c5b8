//! The column buffers of a range of rows, in run form: what the engine fills
//! and the writer writes.
//!
//! Rows come in runs that share every axis but the fastest (wf). What is
//! constant along wf (the slow parameters and the `system` and `step`
//! metrics) is stored once per run; what depends on wf once per row. `point`
//! and `wf` are implied by the chunk's first point.

use std::ops::Range;

#[cfg(feature = "internals")]
use crate::columns::Metric;

/// Rows `start..start + len` of a sweep, in run form.
///
/// Nullable metrics hold NaN where the value does not exist; sinks turn NaN
/// into null for exactly those columns (no non-null metric is ever NaN).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Chunk {
    /// First point index.
    pub start: u64,
    /// Number of rows.
    pub len: usize,
    /// Run index (the point divided by the wf axis length) of each run.
    pub run_index: Vec<u64>,
    /// Rows in each run.
    pub run_len: Vec<u64>,
    /// The slow parameters (all but wf), one value per run each, in row order.
    pub run_params: Vec<Vec<f64>>,
    /// Metric buffers indexed by `Metric as usize`: one value per run for
    /// metrics constant along wf, one per row for the others, empty when the
    /// metric's group is not selected.
    pub metrics: Vec<Vec<f64>>,
    /// `damping_class` codes per run (indices into the category's names).
    pub class: Vec<i8>,
}

impl Chunk {
    /// Number of rows.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether the chunk has no rows.
    #[cfg(feature = "internals")]
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The buffer of `metric` (per run or per row, see [`Chunk::metrics`]).
    #[cfg(feature = "internals")]
    pub fn metric(&self, metric: Metric) -> &[f64] {
        &self.metrics[metric as usize]
    }

    /// Points of the chunk.
    pub fn points(&self) -> Range<u64> {
        self.start..self.start + self.len as u64
    }

    /// Prepares the buffers for `len` rows from `start` in at most `runs`
    /// runs, keeping allocations: per-run buffers are emptied and given room
    /// for `runs` values at once (not grown by doubling, which copies and,
    /// in a fresh chunk, touches twice the memory), per-row ones sized to
    /// `len` (a no-op when the previous chunk had as many rows, so nothing is
    /// zeroed that the kernel is about to overwrite), unused ones emptied.
    pub fn reset(
        &mut self,
        (start, len): (u64, usize),
        runs: usize,
        slow: usize,
        buffers: &[Buffer],
    ) {
        self.start = start;
        self.len = len;
        per_run(&mut self.run_index, runs);
        per_run(&mut self.run_len, runs);
        self.run_params.resize_with(slow, Vec::new);
        self.run_params.iter_mut().for_each(|p| per_run(p, runs));
        per_run(&mut self.class, runs);
        self.metrics.resize_with(buffers.len(), Vec::new);
        for (kind, buf) in buffers.iter().zip(&mut self.metrics) {
            match kind {
                Buffer::PerRow => buf.resize(len, 0.0),
                Buffer::PerRun => per_run(buf, runs),
                Buffer::Unused => buf.clear(),
            }
        }
    }
}

/// Empties a per-run buffer, with room for `runs` values.
fn per_run<T>(buf: &mut Vec<T>, runs: usize) {
    buf.clear();
    buf.reserve(runs);
}

/// What a metric buffer of a chunk holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Buffer {
    /// Nothing (the column is not selected).
    Unused,
    /// One value per run (constant along wf).
    PerRun,
    /// One value per row.
    PerRow,
}
