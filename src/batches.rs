//! The metric table as Arrow record batches, in row order, without a file.
//!
//! The engine evaluates a window of chunks in parallel on the current rayon
//! pool; each chunk becomes one [`RecordBatch`] with the columns, types,
//! nulls and metadata of the Parquet file [`crate::write()`] writes. Memory
//! stays at one window of chunks whatever the number of rows.

use std::collections::VecDeque;
use std::ops::Range;
use std::sync::Arc;

use arrow_array::types::Int8Type;
use arrow_array::{
    ArrayRef, DictionaryArray, Float64Array, Int8Array, RecordBatch, StringArray, UInt64Array,
};
use arrow_schema::SchemaRef;
use rayon::prelude::*;

use crate::engine::kernel::Kernel;
use crate::engine::sweep::{Chunks, WINDOW_PER_THREAD, chunk_rows};
use crate::grid::Grid;
use crate::table::Chunk;
use crate::table::{Layout, Source};

/// The metric table of a grid as a stream of [`RecordBatch`]es in row
/// order (see [`record_batches`]).
pub struct RecordBatches<'g> {
    kernel: Kernel<'g>,
    layout: Layout,
    schema: SchemaRef,
    chunks: Chunks,
    ready: VecDeque<RecordBatch>,
}

/// The metric table of `grid` as record batches in row order: exactly the
/// columns, values, nulls and schema metadata of the Parquet file that
/// [`crate::write()`] writes, one batch per chunk of the sweep (32 768 rows, or
/// 4 096 with a time-domain group).
///
/// ```
/// let grid = msd_sweep::Grid::from_toml_str(
///     "model = \"mechanical\"\n[parameters]\nm = 1.0\nk = 4.0\nc = [0.1, 0.2]\nwf = { start = 0.5, stop = 3.0, num = 6 }\n",
/// )?;
/// let rows: usize = msd_sweep::record_batches(&grid).map(|b| b.num_rows()).sum();
/// assert_eq!(rows, 12);
/// # Ok::<(), msd_sweep::GridErrors>(())
/// ```
pub fn record_batches(grid: &Grid) -> RecordBatches<'_> {
    let layout = crate::engine::layout::metrics(grid);
    RecordBatches {
        kernel: Kernel::new(grid),
        schema: layout.schema(),
        layout,
        chunks: Chunks::new(grid.rows, grid.row_group_rows, chunk_rows(grid)),
        ready: VecDeque::new(),
    }
}

impl RecordBatches<'_> {
    /// The schema of every batch, with the table's metadata.
    pub fn schema(&self) -> SchemaRef {
        self.schema.clone()
    }
}

impl Iterator for RecordBatches<'_> {
    type Item = RecordBatch;

    fn next(&mut self) -> Option<RecordBatch> {
        if self.ready.is_empty() {
            let window = WINDOW_PER_THREAD * rayon::current_num_threads();
            let ranges: Vec<Range<u64>> = self.chunks.by_ref().take(window).collect();
            let (kernel, layout, schema) = (&self.kernel, &self.layout, &self.schema);
            let batches: Vec<RecordBatch> = ranges
                .into_par_iter()
                .map(|r| to_record_batch(layout, schema, &kernel.evaluate(r.start, r.end)))
                .collect();
            self.ready.extend(batches);
        }
        self.ready.pop_front()
    }
}

/// `chunk` as a record batch of `layout` (whose schema is `schema`): the
/// values per run repeated along their runs, NaN as null in nullable
/// columns.
pub(crate) fn to_record_batch(layout: &Layout, schema: &SchemaRef, chunk: &Chunk) -> RecordBatch {
    let runs = || chunk.run_len.iter().map(|&n| n as usize);
    // Per-run values, one per row.
    let expand = |values: &[f64]| -> Vec<f64> {
        values
            .iter()
            .zip(runs())
            .flat_map(|(&v, n)| std::iter::repeat_n(v, n))
            .collect()
    };
    let floats = |values: Vec<f64>, nullable: bool| -> ArrayRef {
        if nullable {
            Arc::new(Float64Array::from_iter(
                values.into_iter().map(|v| (!v.is_nan()).then_some(v)),
            ))
        } else {
            Arc::new(Float64Array::from(values))
        }
    };
    let category = |codes: Vec<Option<i8>>, names: &[&str]| -> ArrayRef {
        let keys = Int8Array::from(codes);
        let values = Arc::new(StringArray::from(names.to_vec()));
        Arc::new(DictionaryArray::<Int8Type>::try_new(keys, values).expect("codes index the names"))
    };
    let arrays: Vec<ArrayRef> = layout
        .columns
        .iter()
        .map(|c| match &c.source {
            Source::Point => Arc::new(UInt64Array::from_iter_values(chunk.points())) as ArrayRef,
            Source::Sample(points) => Arc::new(UInt64Array::from_iter_values(
                chunk
                    .run_index
                    .iter()
                    .zip(runs())
                    .flat_map(|(&r, n)| std::iter::repeat_n(r % points, n)),
            )) as ArrayRef,
            Source::RunParam(i) => floats(expand(&chunk.run_params[*i]), c.nullable),
            Source::Cyclic(values) => floats(
                chunk
                    .points()
                    .map(|p| values[(p % values.len() as u64) as usize])
                    .collect(),
                c.nullable,
            ),
            Source::RunMetric(i) => floats(expand(&chunk.metrics[*i]), c.nullable),
            Source::RowMetric(i) => floats(chunk.metrics[*i][..chunk.len].to_vec(), c.nullable),
            Source::Category(names) => category(
                chunk
                    .class
                    .iter()
                    .zip(runs())
                    .flat_map(|(&code, n)| std::iter::repeat_n(Some(code), n))
                    .collect(),
                names,
            ),
            Source::CategoryRun(i, names) => category(
                expand(&chunk.metrics[*i])
                    .into_iter()
                    .map(|v| Some(v as i8))
                    .collect(),
                names,
            ),
            Source::Repeated | Source::RowValues => {
                unreachable!("only the trajectory table has whole columns")
            }
        })
        .collect();
    RecordBatch::try_new(schema.clone(), arrays).expect("columns match the schema")
}
