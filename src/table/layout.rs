//! What a table looks like to the writer: its columns in file order, where
//! each column's values come from in a [`Chunk`](super::Chunk), and
//! the file's settings. The engine builds a [`Layout`] from a grid; the
//! writer derives the Arrow schema and the Parquet writer properties from it
//! and knows nothing of grids or models.

use std::collections::HashMap;
use std::sync::Arc;

use arrow_schema::{DataType, Field, Metadata, Schema, SchemaRef};

/// Key of the grid file's text in the file's key-value metadata and in the
/// embedded Arrow schema's metadata.
pub const META_GRID: &str = "msd-sweep.grid";
/// Key of the msd-sweep version, in the same two places.
pub const META_VERSION: &str = "msd-sweep.version";

/// Parquet compression codec of the output.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Compression {
    /// zstd level 1 (the default): fast, and small on repetitive columns.
    Zstd,
    /// Snappy.
    Snappy,
    /// LZ4 (raw).
    Lz4,
    /// No compression.
    None,
}

/// How the per-row float columns are encoded.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum FloatEncoding {
    /// `BYTE_STREAM_SPLIT` (the default): each value's eight bytes in eight
    /// streams, so the codec finds the shared sign and exponent bytes.
    /// Smaller files; pyarrow, polars and DuckDB read it, older readers
    /// (fastparquet, older Spark, Hive and Trino) do not.
    #[default]
    ByteStreamSplit,
    /// `PLAIN`: the values' little-endian bytes, which every Parquet reader
    /// reads.
    Plain,
}

impl FloatEncoding {
    /// The name in grid files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            FloatEncoding::ByteStreamSplit => "byte_stream_split",
            FloatEncoding::Plain => "plain",
        }
    }
}

/// Where a column's values come from.
#[derive(Clone, Debug)]
pub enum Source {
    /// `point` (uint64): the row's index, consecutive from the row group's first.
    Point,
    /// The design point of the row (uint64): run `r`'s is `r` modulo this
    /// many points (see [`Grid::design`](crate::grid::Grid::design)).
    Sample(u64),
    /// Slow parameter `i` (float64): one value per run, `Chunk::run_params[i]`.
    RunParam(usize),
    /// A float64 cyclic in the point: `values[point % values.len()]` (the
    /// fastest axis, and its alias).
    Cyclic(Arc<[f64]>),
    /// A float64 metric constant along a run: `Chunk::metrics[i]`, one value per run.
    RunMetric(usize),
    /// A category (`dictionary<int8, utf8>`) per run: `Chunk::class` codes
    /// into these names.
    Category(&'static [&'static str]),
    /// A category per run whose codes (indices into the names) are held as
    /// floats in `Chunk::metrics[i]`: a model with several category columns
    /// (a damping class per mode).
    CategoryRun(usize, &'static [&'static str]),
    /// A float64 metric per row: `Chunk::metrics[i]`, encoded into pages on
    /// the workers.
    RowMetric(usize),
    /// A float64 per row handed over whole, with repeats (dictionary
    /// encoded: the trajectory table's parameters).
    Repeated,
    /// A float64 per row handed over whole, unique (the trajectory table's
    /// time-domain columns).
    RowValues,
}

/// One column of a table.
#[derive(Clone, Debug)]
pub struct Column {
    /// Column name.
    pub name: &'static str,
    /// Unit, stored in the field's metadata (`""` for dimensionless).
    pub unit: &'static str,
    /// Whether the column may hold nulls (NaN in the buffers becomes null).
    pub nullable: bool,
    /// Where the values come from.
    pub source: Source,
}

impl Column {
    /// The column's Arrow type.
    pub fn data_type(&self) -> DataType {
        match self.source {
            Source::Point | Source::Sample(_) => DataType::UInt64,
            Source::Category(_) | Source::CategoryRun(..) => {
                DataType::Dictionary(Box::new(DataType::Int8), Box::new(DataType::Utf8))
            }
            _ => DataType::Float64,
        }
    }
}

/// A table: its columns and the file's settings.
#[derive(Clone, Debug)]
pub struct Layout {
    /// Columns in file order.
    pub columns: Vec<Column>,
    /// The codec of every page.
    pub compression: Compression,
    /// The per-row float columns' encoding.
    pub float_encoding: FloatEncoding,
    /// Rows per row group.
    pub row_group_rows: usize,
    /// Whether the run columns' values are mostly distinct (a sampled
    /// design's systems): their dictionaries then hold each run's value
    /// without looking for repeats, which would cost a hash per run and
    /// find few.
    pub distinct_runs: bool,
    /// The file's metadata (grid text, version): in its key-value metadata and
    /// in the embedded Arrow schema's.
    pub metadata: Vec<(String, String)>,
}

impl Layout {
    /// The Arrow schema: each field with its `unit`, and the table's
    /// [`metadata`](Layout::metadata) (grid text, version) as the schema's.
    ///
    /// The writers embed the schema in the file (the `ARROW:schema` key), so
    /// the metadata is there for readers that take it from the embedded
    /// schema (pyarrow, and pandas through it, return only that one); it is
    /// in the file's key-value metadata too (the writer properties)
    /// for those that read that (polars, DuckDB). arrow-rs's reader merges
    /// the two. The parquet crate's writers copy neither into the other, so
    /// each key is once in each place.
    pub fn schema(&self) -> SchemaRef {
        let fields: Vec<Field> = self
            .columns
            .iter()
            .map(|c| {
                let unit = HashMap::from([("unit".to_owned(), c.unit.to_owned())]);
                Field::new(c.name, c.data_type(), c.nullable).with_metadata(unit)
            })
            .collect();
        let metadata: Metadata = self.metadata.iter().cloned().collect();
        Arc::new(Schema::new(fields).with_metadata(metadata))
    }

    /// The metric buffers held per run, in file order.
    pub(crate) fn run_slots(&self) -> Vec<usize> {
        self.columns
            .iter()
            .filter_map(|c| match c.source {
                Source::RunMetric(i) | Source::CategoryRun(i, _) => Some(i),
                _ => None,
            })
            .collect()
    }

    /// The per-row metric columns, in file order: (buffer index, nullable).
    pub(crate) fn row_metrics(&self) -> Vec<(usize, bool)> {
        self.columns
            .iter()
            .filter_map(|c| match c.source {
                Source::RowMetric(i) => Some((i, c.nullable)),
                _ => None,
            })
            .collect()
    }
}
