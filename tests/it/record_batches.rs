//! `msd_sweep::record_batches` against the Parquet file of the same grid:
//! on every grid in `sweeps/`, the batches hold the file's columns, values,
//! nulls and metadata, in row order.

use std::path::Path;
use std::sync::Arc;

use arrow_array::cast::AsArray;
use arrow_array::types::Int8Type;
use arrow_array::{Array, ArrayRef, RecordBatch};
use arrow_select::concat::concat_batches;
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;

/// Rows compared per sweep: a larger sweep is compared on its first shard
/// of at most this many rows (written by the same pipeline).
const MAX_ROWS: u64 = 40_000;

/// Each value of a column as text, nulls as `None`: dictionaries by their
/// strings, floats by their bits, so that equal means identical.
fn values(a: &ArrayRef) -> Vec<Option<String>> {
    (0..a.len())
        .map(|i| {
            if a.is_null(i) {
                return None;
            }
            Some(match a.data_type() {
                arrow_schema::DataType::Dictionary(..) => {
                    let d = a.as_dictionary::<Int8Type>();
                    let names = d.values().as_string::<i32>();
                    names.value(d.keys().value(i) as usize).to_owned()
                }
                arrow_schema::DataType::UInt64 => a
                    .as_primitive::<arrow_array::types::UInt64Type>()
                    .value(i)
                    .to_string(),
                _ => format!(
                    "{:016x}",
                    a.as_primitive::<arrow_array::types::Float64Type>()
                        .value(i)
                        .to_bits()
                ),
            })
        })
        .collect()
}

fn read(path: &Path) -> RecordBatch {
    let file = std::fs::File::open(path).unwrap();
    let builder = ParquetRecordBatchReaderBuilder::try_new(file).unwrap();
    // The builder's schema merges the file's key-value metadata in.
    let schema = builder.schema().clone();
    let batches: Vec<RecordBatch> = builder.build().unwrap().map(Result::unwrap).collect();
    concat_batches(&schema, &batches).unwrap()
}

#[test]
fn batches_equal_the_parquet_file_on_every_sweep() {
    let dir = tempfile::tempdir().unwrap();
    let mut grids: Vec<_> = std::fs::read_dir("sweeps")
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    grids.sort();
    assert!(grids.len() >= 10, "{grids:?}");
    for path in &grids {
        let text = std::fs::read_to_string(path).unwrap();
        let grid = msd_sweep::grid::parse(&text, "t", msd_sweep::grid::Limits::default()).unwrap();
        let whole = grid.rows <= MAX_ROWS;
        let shard = (!whole).then(|| {
            let count = grid.rows.div_ceil(MAX_ROWS);
            msd_sweep::shard::Shard::parse(&format!("0/{count}")).unwrap()
        });
        let out = dir
            .path()
            .join(path.file_stem().unwrap())
            .with_extension("parquet");
        let options = msd_sweep::WriteOptions {
            output: Some(out.clone()),
            trajectory_output: grid
                .trajectory
                .as_ref()
                .map(|_| out.with_extension("trajectory.parquet")),
            shard,
            ..Default::default()
        };
        let summary = msd_sweep::write(&grid, &options, |_, _| {}).unwrap();
        let file = read(&summary.path);
        let mut rows = 0;
        let batches: Vec<RecordBatch> = msd_sweep::record_batches(&grid)
            .take_while(|b| {
                let take = rows < file.num_rows();
                rows += b.num_rows();
                take
            })
            .collect();
        let batch = concat_batches(&batches[0].schema(), &batches).unwrap();
        let batch = batch.slice(0, file.num_rows());
        let name = path.display();
        assert_eq!(batch.num_rows(), file.num_rows(), "{name}");
        assert!(batch.num_rows() > 0, "{name}");
        assert_eq!(
            batch.schema().fields().len(),
            file.schema().fields().len(),
            "{name}"
        );
        for (f, g) in batch.schema().fields().iter().zip(file.schema().fields()) {
            assert_eq!(f.name(), g.name(), "{name}");
            assert_eq!(f.data_type(), g.data_type(), "{name}: {}", f.name());
            assert_eq!(f.is_nullable(), g.is_nullable(), "{name}: {}", f.name());
            assert_eq!(f.metadata(), g.metadata(), "{name}: {}", f.name());
        }
        let meta = |b: &RecordBatch, key: &str| b.schema().metadata().get(key).cloned();
        for key in ["msd-sweep.grid", "msd-sweep.version"] {
            assert!(meta(&batch, key).is_some(), "{name}: {key}");
            assert_eq!(meta(&batch, key), meta(&file, key), "{name}: {key}");
        }
        if whole {
            assert_eq!(
                batch.schema().metadata(),
                file.schema().metadata(),
                "{name}"
            );
        }
        for (i, f) in batch.schema().fields().iter().enumerate() {
            let (a, b): (ArrayRef, ArrayRef) =
                (batch.column(i).clone(), Arc::clone(file.column(i)));
            assert_eq!(values(&a), values(&b), "{name}: column {}", f.name());
        }
    }
}

#[test]
fn batches_come_in_row_order_and_cover_every_row() {
    let grid = msd_sweep::Grid::from_toml_str(
        "model = \"mechanical\"\n[parameters]\nm = [1.0, 2.0]\nk = { start = 1.0, stop = 9.0, num = 300 }\nc = 0.3\nwf = { start = 0.1, stop = 3.0, num = 250 }\n",
    )
    .unwrap();
    let mut next = 0u64;
    for b in msd_sweep::record_batches(&grid) {
        let point = b
            .column_by_name("point")
            .unwrap()
            .as_primitive::<arrow_array::types::UInt64Type>();
        for p in point.values() {
            assert_eq!(*p, next);
            next += 1;
        }
    }
    assert_eq!(next, grid.rows);
    assert_eq!(next, 150_000);
}
