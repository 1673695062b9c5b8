//! The Parquet output: an in-memory write→read round trip, the streamed file
//! (row groups, metadata, units, nulls), and identical bytes for any thread count.

use crate::common;

use arrow_array::RecordBatch;
use arrow_array::cast::AsArray;
use arrow_array::types::{Float64Type, Int8Type, UInt64Type};
use arrow_schema::DataType;
use bytes::Bytes;
use msd_sweep::grid::{Limits, parse};
use msd_sweep::internals::columns::Metric;
use msd_sweep::internals::engine::kernel::Kernel;
use msd_sweep::internals::table::{META_GRID, META_VERSION};
use msd_sweep::{Grid, Phase, WriteOptions};
use parquet::arrow::arrow_reader::{
    ArrowReaderOptions, ParquetRecordBatchReaderBuilder, RowSelection, RowSelector,
};
use parquet::file::metadata::PageIndexPolicy;

const GRID: &str = "# round trip\n[parameters]\nm = [1.0, 2.0]\nk = 4.0\nc = [0.0, 1.0, 4.0, 9.0]\n\
                    wf = { start = 0.0, stop = 4.0, num = 37 }\nf0 = 0.5\n[output]\nrow_group_rows = 100\n";

fn grid() -> Grid {
    parse(GRID, "t", Limits::default()).unwrap()
}

fn read_all(bytes: Vec<u8>) -> (Vec<RecordBatch>, parquet::file::metadata::ParquetMetaData) {
    let builder = ParquetRecordBatchReaderBuilder::try_new(Bytes::from(bytes)).unwrap();
    let meta = builder.metadata().as_ref().clone();
    let batches = builder
        .build()
        .unwrap()
        .collect::<Result<Vec<_>, _>>()
        .unwrap();
    (batches, meta)
}

fn f64s(batches: &[RecordBatch], name: &str) -> Vec<Option<f64>> {
    batches
        .iter()
        .flat_map(|b| {
            b.column_by_name(name)
                .unwrap()
                .as_primitive::<Float64Type>()
                .iter()
                .collect::<Vec<_>>()
        })
        .collect()
}

/// The whole sweep written in memory by the stock Arrow writer alone.
fn stock_file(g: &Grid) -> Vec<u8> {
    common::stock_file(g)
}

#[test]
fn in_memory_round_trip_keeps_values_units_and_metadata() {
    let g = grid();
    let (read, meta) = read_all(stock_file(&g));

    let expected = Kernel::new(&g).rows(0, g.rows);
    let n: usize = read.iter().map(|b| b.num_rows()).sum();
    assert_eq!(n as u64, g.rows);
    assert_eq!(n, 2 * 4 * 37);

    // Schema: every registry column, units in the field metadata.
    let rs = read[0].schema();
    let names: Vec<_> = rs.fields().iter().map(|f| f.name().as_str()).collect();
    let want: Vec<_> = g.output_columns().iter().map(|c| c.name).collect();
    assert_eq!(names, want);
    assert_eq!(
        rs.field_with_name("wn").unwrap().metadata()["unit"],
        "rad/s"
    );
    assert_eq!(rs.field_with_name("c").unwrap().metadata()["unit"], "N·s/m");
    assert_eq!(
        rs.field_with_name("damping_class").unwrap().data_type(),
        &DataType::Dictionary(Box::new(DataType::Int8), Box::new(DataType::Utf8))
    );

    // The file's key-value metadata holds the grid text and the version.
    let kv = meta.file_metadata().key_value_metadata().unwrap();
    let get = |k: &str| kv.iter().find(|e| e.key == k).and_then(|e| e.value.clone());
    assert_eq!(get(META_GRID).as_deref(), Some(GRID));
    assert_eq!(
        get(META_VERSION).as_deref(),
        Some(env!("CARGO_PKG_VERSION"))
    );

    // Values are bit-identical; NaN in the kernel is null in the file.
    for spec in g.selected_metrics() {
        if spec.metric == Metric::DampingClass {
            continue;
        }
        let got = f64s(&read, spec.name);
        for (i, (g, e)) in got.iter().zip(expected.metric(spec.metric)).enumerate() {
            match g {
                Some(v) => assert_eq!(v.to_bits(), e.to_bits(), "{} row {i}", spec.name),
                None => assert!(spec.nullable && e.is_nan(), "{} row {i}", spec.name),
            }
        }
    }
    let points: Vec<u64> = read
        .iter()
        .flat_map(|b| {
            b.column_by_name("point")
                .unwrap()
                .as_primitive::<UInt64Type>()
                .values()
                .to_vec()
        })
        .collect();
    assert_eq!(points, (0..g.rows).collect::<Vec<_>>());

    // c = 9 > 2 sqrt(k m) for both masses: overdamped, so wd is null there.
    let wd = f64s(&read, "wd");
    let c = f64s(&read, "c");
    let classes: Vec<String> = read
        .iter()
        .flat_map(|b| {
            let d = b
                .column_by_name("damping_class")
                .unwrap()
                .as_dictionary::<Int8Type>();
            let values = d.values().as_string::<i32>().clone();
            d.keys()
                .iter()
                .map(move |k| values.value(k.unwrap() as usize).to_owned())
                .collect::<Vec<_>>()
        })
        .collect();
    for i in 0..n {
        if c[i] == Some(9.0) {
            assert_eq!(classes[i], "overdamped");
            assert_eq!(wd[i], None);
        }
        if c[i] == Some(0.0) {
            assert_eq!(classes[i], "undamped");
            assert!(wd[i].is_some());
        }
    }
    // m = 1, k = 4, c = 4 is exactly critical.
    assert_eq!(classes[2 * 37], "critically_damped");
}

fn run_to_file(g: &Grid, threads: usize, dir: &std::path::Path, name: &str) -> Vec<u8> {
    run_to_file_with(g, threads, dir, name, false)
}

fn run_to_file_with(
    g: &Grid,
    threads: usize,
    dir: &std::path::Path,
    name: &str,
    buffered_io: bool,
) -> Vec<u8> {
    let path = dir.join(name);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    let options = WriteOptions {
        output: Some(path.clone()),
        overwrite: false,
        buffered_io,
        ..Default::default()
    };
    let summary = pool
        .install(|| msd_sweep::write(g, &options, |_, _| {}))
        .unwrap();
    assert_eq!(summary.rows, g.rows);
    std::fs::read(path).unwrap()
}

#[test]
fn streamed_file_has_row_groups_and_is_identical_for_any_thread_count() {
    // Enough rows for several windows of chunks and several row groups.
    check_streamed(
        "[parameters]\nm = { start = 0.5, stop = 2.0, num = 7 }\nk = [1.0, 3.0]\n\
         c = { start = 0.0, stop = 3.0, num = 31 }\nwf = { start = 0.0, stop = 3.0, num = 997 }\n\
         [output]\nrow_group_rows = 50000\n",
        50_000,
    );
}

#[test]
fn streamed_per_row_nulls_match_the_stock_writer() {
    // settling_time is per row and null when undamped (c = 0): pages mixing
    // nulls and values, two pages in the row group.
    let read = check_streamed(
        "[parameters]\nm = [1.0, 2.0]\nk = [1.0, 4.0]\nc = [0.0, 0.5, 3.0]\n\
         wf = { start = 0.0, stop = 3.0, num = 3001 }\n\
         [metrics]\ngroups = [\"system\", \"response\", \"transient\"]\nhorizon = 5.0\n\
         [output]\nrow_group_rows = 40000\n",
        40_000,
    );
    let (settling, c) = (f64s(&read, "settling_time"), f64s(&read, "c"));
    let nulls = settling.iter().filter(|v| v.is_none()).count();
    assert!(nulls > settling.len() / 4, "{nulls} nulls");
    for (s, c) in settling.iter().zip(&c) {
        assert!(s.is_some() || *c == Some(0.0), "null only when undamped");
    }
}

/// Runs `text` into files with 1 and 2 threads and checks them against each
/// other and against the stock writer's file of the same rows.
fn check_streamed(text: &str, row_group_rows: u64) -> Vec<RecordBatch> {
    let dir = tempfile::tempdir().unwrap();
    let g = parse(text, "t", Limits::default()).unwrap();
    let one = run_to_file(&g, 1, dir.path(), "one.parquet");
    let two = run_to_file(&g, 2, dir.path(), "two.parquet");
    assert!(one == two, "1 and 2 threads wrote different bytes");
    // Through the page cache: a write-back per row group, same bytes.
    let buffered = run_to_file_with(&g, 2, dir.path(), "buffered.parquet", true);
    assert!(one == buffered, "buffered I/O wrote different bytes");
    let (read, meta) = read_all(one.clone());
    assert_eq!(
        meta.num_row_groups(),
        g.rows.div_ceil(row_group_rows) as usize
    );
    let n: usize = read.iter().map(|b| b.num_rows()).sum();
    assert_eq!(n as u64, g.rows);
    // Every column of the streamed file (direct encodings for the run, point
    // and wf columns) reads back equal to the stock writer's file of the same rows.
    let (reference, ref_meta) = read_all(stock_file(&g));
    // Statistics too are the stock writer's (same order, NaN count, ±0 rules).
    common::assert_same_statistics(&meta, &ref_meta);
    let concat =
        |b: &[RecordBatch]| arrow_select::concat::concat_batches(&b[0].schema(), b).unwrap();
    let (got, want) = (concat(&read), concat(&reference));
    assert_eq!(got.schema(), want.schema());
    for (i, f) in want.schema().fields().iter().enumerate() {
        assert_eq!(
            got.column(i).to_data(),
            want.column(i).to_data(),
            "column {}",
            f.name()
        );
    }
    // A reader that skips pages through the offset index gets the same rows:
    // skip into the middle of the first page, read across page boundaries.
    let n = got.num_rows();
    let (skip, take) = (n / 3, n / 2);
    let options = ArrowReaderOptions::new().with_page_index_policy(PageIndexPolicy::Required);
    let builder =
        ParquetRecordBatchReaderBuilder::try_new_with_options(Bytes::from(one.clone()), options)
            .unwrap();
    assert!(builder.metadata().page_index().is_some(), "a page index");
    let selection = RowSelection::from(vec![
        RowSelector::skip(skip),
        RowSelector::select(take),
        RowSelector::skip(n - skip - take),
    ]);
    let selected: Vec<RecordBatch> = builder
        .with_row_selection(selection)
        .build()
        .unwrap()
        .collect::<Result<_, _>>()
        .unwrap();
    assert_eq!(concat(&selected), got.slice(skip, take));
    // Row-group statistics bound the values (readers prune on them).
    for rg in meta.row_groups() {
        for col in rg.columns() {
            let stats = col
                .statistics()
                .unwrap_or_else(|| panic!("{} has statistics", col.column_path()));
            assert!(
                stats.min_bytes_opt().is_some()
                    || stats.null_count_opt() == Some(rg.num_rows() as u64)
            );
        }
    }
    // No temporary file is left behind.
    let names: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names.len(), 3, "{names:?}");
    read
}

/// The metadata of the Arrow schema embedded in a Parquet file (its
/// `ARROW:schema` key alone, without the key-value metadata a reader such as
/// arrow-rs merges in), and how often each key is in the key-value metadata.
fn embedded_and_kv(
    meta: &parquet::file::metadata::ParquetMetaData,
) -> (
    std::collections::HashMap<String, String>,
    std::collections::HashMap<String, usize>,
) {
    let file = meta.file_metadata();
    let kv = file.key_value_metadata().expect("key-value metadata");
    let mut counts = std::collections::HashMap::new();
    for e in kv {
        *counts.entry(e.key.clone()).or_default() += 1;
    }
    let arrow: Vec<_> = kv
        .iter()
        .filter(|e| e.key == "ARROW:schema")
        .cloned()
        .collect();
    assert_eq!(arrow.len(), 1, "one embedded Arrow schema");
    let schema =
        parquet::arrow::parquet_to_arrow_schema(file.schema_descr(), Some(&arrow)).unwrap();
    (schema.metadata().clone().into(), counts)
}

#[test]
fn grid_text_and_version_are_in_the_embedded_arrow_schema_and_once_in_the_key_value_metadata() {
    // pyarrow (and pandas) return the embedded schema's metadata only;
    // polars and DuckDB read the key-value metadata. Both tables, both writers
    // (the sink's file writer and the stock Arrow writer of the trajectory).
    let text = format!("{GRID}[trajectory]\nt = [0.0, 0.5, 1.0]\n");
    let g = parse(&text, "t", Limits::default()).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let metrics = run_to_file(&g, 2, dir.path(), "meta.parquet");
    let trajectory = std::fs::read(dir.path().join("meta-trajectory.parquet")).unwrap();
    for (table, bytes) in [("metrics", metrics), ("trajectory", trajectory)] {
        let (_, meta) = read_all(bytes);
        let (embedded, counts) = embedded_and_kv(&meta);
        assert_eq!(
            embedded.get(META_GRID).map(String::as_str),
            Some(text.as_str()),
            "{table}: the grid text in the embedded schema"
        );
        assert_eq!(
            embedded.get(META_VERSION).map(String::as_str),
            Some(env!("CARGO_PKG_VERSION")),
            "{table}: the version in the embedded schema"
        );
        assert_eq!(embedded.len(), 2, "{table}: {embedded:?}");
        for key in [META_GRID, META_VERSION, "ARROW:schema"] {
            assert_eq!(counts.get(key), Some(&1), "{table}: {key} in {counts:?}");
        }
        assert_eq!(counts.len(), 3, "{table}: {counts:?}");
    }
}

#[test]
fn a_stop_request_ends_the_run_with_nothing_written() {
    use std::sync::Arc;
    use std::sync::atomic::{AtomicBool, Ordering};
    // With a trajectory table, so that a stop in either phase is checked.
    let g = Grid::from_toml_str(
        "[parameters]\nm = 1.0\nk = { start = 1.0, stop = 4.0, num = 400 }\nc = 0.2\n\
         wf = { start = 0.1, stop = 3.0, num = 400 }\n\
         [trajectory]\nt = { start = 0.0, stop = 1.0, num = 4 }\n",
    )
    .unwrap();
    // Stop before the start, after the metrics table's first and third
    // chunks, and as the trajectory table starts: each ends the run at once
    // (no chunk is written after the request) and leaves nothing.
    let metrics_chunks = g.rows.div_ceil(32_768);
    assert!(metrics_chunks > 3);
    for (stop_after, phase) in [
        (0, Phase::Metrics),
        (1, Phase::Metrics),
        (3, Phase::Metrics),
        (1, Phase::Trajectory),
    ] {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("out.parquet");
        let stop = Arc::new(AtomicBool::new(stop_after == 0));
        let options = WriteOptions {
            output: Some(path.clone()),
            stop: Some(stop.clone()),
            ..Default::default()
        };
        let (mut calls, mut after) = (0, 0);
        let err = msd_sweep::write(&g, &options, |p, _| {
            if stop.load(Ordering::Relaxed) {
                after += 1;
            }
            if p == phase {
                calls += 1;
                if calls == stop_after {
                    stop.store(true, Ordering::Relaxed);
                }
            }
        })
        .unwrap_err();
        assert!(matches!(err, msd_sweep::Error::Interrupted), "{err}");
        assert_eq!(err.exit_code(), 130);
        assert_eq!(after, 0, "{phase:?} {stop_after}: calls after the stop");
        let left: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
        assert!(left.is_empty(), "stop after {stop_after}: {left:?} left");
    }
    // Never set, the same options write the file.
    let dir = tempfile::tempdir().unwrap();
    let options = WriteOptions {
        output: Some(dir.path().join("out.parquet")),
        stop: Some(Arc::new(AtomicBool::new(false))),
        ..Default::default()
    };
    assert_eq!(
        msd_sweep::write(&g, &options, |_, _| {}).unwrap().rows,
        g.rows
    );
}
