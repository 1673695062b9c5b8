//! The trajectory table: y(t) and v(t) of every combination at the grid's
//! sample times, from the exact closed forms (never a numerical integration).
//!
//! Rows run point by point in the metrics table's order, and within a point
//! by time. Batches of points are evaluated in parallel and streamed into the
//! stock Arrow writer, through the same hidden temporary file, fsync and
//! rename as the metrics table.

use std::collections::HashMap;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use arrow_array::{ArrayRef, Float64Array, RecordBatch, UInt64Array};
use arrow_schema::{DataType, Field, Schema, SchemaRef};
use parquet::arrow::ArrowWriter;
use parquet::arrow::arrow_writer::ArrowWriterOptions;
use parquet::basic::Encoding;
use parquet::file::properties::WriterProperties;
use parquet::schema::types::ColumnPath;
use rayon::prelude::*;

use crate::columns;
use crate::grid::{Grid, Model, Trajectory};
use crate::output::sink::{self, SinkError, TempFile, write_err};
use crate::physics::time::{Oscillator, Response};

/// Rows per record batch (whole points only).
const BATCH_ROWS: usize = 1 << 16;

/// The default trajectory path for a metrics table at `metrics`: its name
/// followed by `-trajectory`, as `sweep.parquet` → `sweep-trajectory.parquet`.
pub fn default_path(metrics: &Path) -> PathBuf {
    let stem = metrics
        .file_stem()
        .map_or_else(|| "sweep".into(), |s| s.to_string_lossy().into_owned());
    let name = match metrics.extension() {
        Some(ext) => format!("{stem}-trajectory.{}", ext.to_string_lossy()),
        None => format!("{stem}-trajectory"),
    };
    metrics.with_file_name(name)
}

/// Names and units of the time-domain columns of `model`: t, y, v
/// (electrical: t, charge q, current i and the voltage across the resistor vout).
pub fn columns(model: Model) -> &'static [(&'static str, &'static str)] {
    match model {
        Model::Mechanical => &[("t", "s"), ("y", "m"), ("v", "m/s")],
        Model::Electrical => &[("t", "s"), ("q", "C"), ("i", "A"), ("vout", "V")],
    }
}

/// The Arrow schema: `point`, the parameters, `t`, `y`, `v`.
pub fn schema(grid: &Grid) -> SchemaRef {
    let unit = |u: &str| HashMap::from([("unit".to_owned(), u.to_owned())]);
    let mut fields = vec![Field::new("point", DataType::UInt64, false).with_metadata(unit(""))];
    for p in columns::parameters(grid.model) {
        fields.push(Field::new(p.name, DataType::Float64, false).with_metadata(unit(p.unit)));
    }
    for (name, u) in columns(grid.model) {
        fields.push(Field::new(*name, DataType::Float64, false).with_metadata(unit(u)));
    }
    Arc::new(Schema::new(fields))
}

/// One point's parameters and its (y, v) at every sample time.
type PointSamples = ([f64; 7], Vec<(f64, f64)>);

/// The rows of points `points` at every sample time.
pub fn batch(
    grid: &Grid,
    traj: &Trajectory,
    schema: &SchemaRef,
    points: std::ops::Range<u64>,
) -> RecordBatch {
    let nt = traj.t.len();
    let per_point: Vec<PointSamples> = points
        .clone()
        .into_par_iter()
        .map(|p| {
            let v = grid.parameters_at(p);
            let slow = [v[0], v[1], v[2], v[3], v[4], v[5]];
            let [m, k, c, f0, y0, v0] = grid.model.mechanical(slow);
            let wf = v[6];
            let resp = Response::new(
                &Oscillator {
                    m,
                    k,
                    c,
                    f0,
                    wf,
                    y0,
                    v0,
                },
                grid.critical_tolerance,
            );
            (v, traj.t.iter().map(|&t| resp.eval(t)).collect())
        })
        .collect();
    let n = per_point.len() * nt;
    let mut arrays: Vec<ArrayRef> = Vec::with_capacity(11);
    arrays.push(Arc::new(UInt64Array::from_iter_values(
        points.flat_map(|p| std::iter::repeat_n(p, nt)),
    )));
    for i in 0..7 {
        let col = per_point
            .iter()
            .flat_map(|(v, _)| std::iter::repeat_n(v[i], nt));
        arrays.push(Arc::new(Float64Array::from_iter_values(col)));
    }
    arrays.push(Arc::new(Float64Array::from_iter_values(
        traj.t.iter().copied().cycle().take(n),
    )));
    arrays.push(Arc::new(Float64Array::from_iter_values(
        per_point.iter().flat_map(|(_, yv)| yv.iter().map(|x| x.0)),
    )));
    arrays.push(Arc::new(Float64Array::from_iter_values(
        per_point.iter().flat_map(|(_, yv)| yv.iter().map(|x| x.1)),
    )));
    if grid.model == Model::Electrical {
        // vout = R i, the voltage across the resistor.
        let vout = per_point
            .iter()
            .flat_map(|(v, yv)| yv.iter().map(move |x| v[2] * x.1));
        arrays.push(Arc::new(Float64Array::from_iter_values(vout)));
    }
    RecordBatch::try_new(schema.clone(), arrays).expect("columns match the schema")
}

/// The metrics table's properties, with the per-row time-domain columns as
/// unique floats (no dictionary, `BYTE_STREAM_SPLIT`).
fn properties(grid: &Grid) -> WriterProperties {
    let mut b = sink::writer_properties(grid).into_builder();
    for (name, _) in columns(grid.model) {
        let col = ColumnPath::from(*name);
        b = b
            .set_column_dictionary_enabled(col.clone(), false)
            .set_column_encoding(col, Encoding::BYTE_STREAM_SPLIT);
    }
    b.set_column_dictionary_enabled(ColumnPath::from("point"), false)
        .build()
}

/// Writes the trajectory table of `grid` to `path`.
pub fn write(grid: &Grid, traj: &Trajectory, path: &Path) -> Result<PathBuf, SinkError> {
    let schema = schema(grid);
    let (temp, file) = TempFile::create(path)?;
    let options = ArrowWriterOptions::new().with_properties(properties(grid));
    let mut writer = ArrowWriter::try_new_with_options(
        BufWriter::with_capacity(1 << 20, file),
        schema.clone(),
        options,
    )
    .map_err(write_err)?;
    let points_per_batch = (BATCH_ROWS / traj.t.len()).max(1) as u64;
    let mut start = 0;
    while start < grid.rows {
        let end = (start + points_per_batch).min(grid.rows);
        writer
            .write(&batch(grid, traj, &schema, start..end))
            .map_err(write_err)?;
        start = end;
    }
    let buf = writer.into_inner().map_err(write_err)?;
    let file = buf.into_inner().map_err(|e| write_err(e.into_error()))?;
    temp.commit(file)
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
            default_path(Path::new("seed")),
            PathBuf::from("seed-trajectory")
        );
    }
}
