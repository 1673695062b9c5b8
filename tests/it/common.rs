//! Helpers shared by the integration tests: the binary, grid files,
//! relative closeness, a seeded generator, an ODE reference and the stock
//! writer's reference file.

use std::path::{Path, PathBuf};

/// The `msd-sweep` binary of this build, as a command to run.
pub fn msd() -> assert_cmd::Command {
    assert_cmd::Command::cargo_bin("msd-sweep").unwrap()
}

/// The path of the `msd-sweep` binary of this build.
pub fn bin_path() -> PathBuf {
    assert_cmd::cargo::cargo_bin("msd-sweep")
}

/// Writes `text` into `dir/name` and returns its path.
pub fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// |a − b| relative to the larger of |a| and |b| (0 when equal, also for
/// infinities of one sign).
pub fn rel(a: f64, b: f64) -> f64 {
    if a == b {
        0.0
    } else {
        (a - b).abs() / a.abs().max(b.abs())
    }
}

/// Asserts that `a` and `b` agree to `tol` relative (two NaNs agree).
pub fn close(a: f64, b: f64, tol: f64, what: &str) {
    let ok = rel(a, b) <= tol || (a.is_nan() && b.is_nan());
    assert!(ok, "{what}: {a} vs {b} (rel {:e})", rel(a, b));
}

/// A seeded xorshift generator for random systems: the same seed gives the
/// same systems on every machine.
pub struct Rng(pub u64);

impl Rng {
    /// The next 64 random bits.
    pub fn bits(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
    /// Uniform in [0, 1).
    #[allow(clippy::should_implement_trait)]
    pub fn next(&mut self) -> f64 {
        (self.bits() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Log-uniform in [lo, hi).
    pub fn log_uniform(&mut self, lo: f64, hi: f64) -> f64 {
        (lo.ln() + (hi.ln() - lo.ln()) * self.next()).exp()
    }
}

/// States (t, y, v) of `m y'' + c y' + k y = f0 sin(wf t)` from rest, by
/// classic fourth-order Runge–Kutta with step `h`: `steps + 1` states from
/// t = 0. An independent formulation to test the closed forms against.
pub fn rk4(m: f64, k: f64, c: f64, f0: f64, wf: f64, h: f64, steps: usize) -> Vec<(f64, f64, f64)> {
    let f = |t: f64, y: f64, v: f64| (v, (f0 * (wf * t).sin() - c * v - k * y) / m);
    let (mut t, mut y, mut v) = (0.0, 0.0, 0.0);
    let mut out = Vec::with_capacity(steps + 1);
    out.push((t, y, v));
    for i in 0..steps {
        let (a1, b1) = f(t, y, v);
        let (a2, b2) = f(t + h / 2.0, y + h / 2.0 * a1, v + h / 2.0 * b1);
        let (a3, b3) = f(t + h / 2.0, y + h / 2.0 * a2, v + h / 2.0 * b2);
        let (a4, b4) = f(t + h, y + h * a3, v + h * b3);
        y += h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
        v += h / 6.0 * (b1 + 2.0 * b2 + 2.0 * b3 + b4);
        t = (i + 1) as f64 * h;
        out.push((t, y, v));
    }
    out
}

/// Asserts that two files' column chunks carry equal statistics, row group by
/// row group (the streamed file's against the stock writer's).
pub fn assert_same_statistics(
    meta: &parquet::file::metadata::ParquetMetaData,
    reference: &parquet::file::metadata::ParquetMetaData,
) {
    assert_eq!(meta.num_row_groups(), reference.num_row_groups());
    for (rg, ref_rg) in meta.row_groups().iter().zip(reference.row_groups()) {
        for (col, ref_col) in rg.columns().iter().zip(ref_rg.columns()) {
            assert_eq!(
                col.statistics(),
                ref_col.statistics(),
                "{}",
                col.column_path()
            );
            assert_eq!(col.num_values(), ref_col.num_values());
        }
    }
}

/// The whole sweep of `g`, written in memory by the stock Arrow writer alone
/// from the kernel's rows, with the schema and properties of the streamed
/// file: the reference its direct encodings are tested against.
pub fn stock_file(g: &msd_sweep::Grid) -> Vec<u8> {
    use parquet::arrow::ArrowWriter;
    use parquet::arrow::arrow_writer::ArrowWriterOptions;
    let layout = msd_sweep::internals::engine::layout::metrics(g);
    let schema = layout.schema();
    let options = ArrowWriterOptions::new().with_properties(layout.writer_properties());
    let mut out = Vec::new();
    let mut w = ArrowWriter::try_new_with_options(&mut out, schema.clone(), options).unwrap();
    msd_sweep::internals::engine::sweep::for_each_chunk_sequential(g, |chunk| {
        let rows = msd_sweep::internals::engine::kernel::Rows::of(chunk, g);
        w.write(&record_batch(&schema, g, rows)).unwrap();
        Ok::<_, ()>(())
    })
    .unwrap();
    w.close().unwrap();
    out
}

/// Rows as a record batch of `schema`, column by column by name; NaN in a
/// nullable metric is null.
#[allow(dead_code)]
pub fn record_batch(
    schema: &arrow_schema::SchemaRef,
    g: &msd_sweep::Grid,
    rows: msd_sweep::internals::engine::kernel::Rows,
) -> arrow_array::RecordBatch {
    use std::sync::Arc;

    use arrow_array::types::Int8Type;
    use arrow_array::{
        ArrayRef, DictionaryArray, Float64Array, Int8Array, StringArray, UInt64Array,
    };
    use msd_sweep::physics::sdof::DampingClass;
    let metrics = g.selected_metrics();
    let arrays: Vec<ArrayRef> = schema
        .fields()
        .iter()
        .map(|f| -> ArrayRef {
            let name = f.name().as_str();
            if name == "point" {
                return Arc::new(UInt64Array::from(rows.point.clone()));
            }
            if let Some(i) = g.def().parameter(name) {
                return Arc::new(Float64Array::from(rows.params[i].clone()));
            }
            if let Some(alias) = &g.fast_alias
                && g.def().fast().alias.is_some_and(|a| a.name == name)
            {
                let n = alias.len() as u64;
                let col: Vec<f64> = rows.point.iter().map(|p| alias[(p % n) as usize]).collect();
                return Arc::new(Float64Array::from(col));
            }
            let spec = metrics.iter().find(|s| s.name == name).expect("a metric");
            if spec.metric == msd_sweep::internals::columns::Metric::DampingClass {
                let keys = Int8Array::from(rows.class.clone());
                let names: StringArray = DampingClass::NAMES.iter().map(|c| Some(*c)).collect();
                return Arc::new(
                    DictionaryArray::<Int8Type>::try_new(keys, Arc::new(names)).unwrap(),
                );
            }
            let values = rows.metric(spec.metric);
            Arc::new(Float64Array::from_iter(
                values
                    .iter()
                    .map(|&x| (!(spec.nullable && x.is_nan())).then_some(x)),
            ))
        })
        .collect();
    arrow_array::RecordBatch::try_new(schema.clone(), arrays).unwrap()
}

/// Every column of the batches as bits per row (u64 for `point`, f64 bits
/// for floats, the category's string for the damping class), by name.
pub fn columns(
    batches: &[arrow_array::RecordBatch],
) -> std::collections::HashMap<String, Vec<String>> {
    use arrow_array::Array;
    use arrow_array::cast::AsArray;
    use arrow_array::types::{Float64Type, UInt64Type};
    let mut out: std::collections::HashMap<String, Vec<String>> = Default::default();
    for b in batches {
        for (field, col) in b.schema().fields().iter().zip(b.columns()) {
            let v = out.entry(field.name().clone()).or_default();
            for r in 0..col.len() {
                v.push(if col.is_null(r) {
                    "null".into()
                } else if let Some(p) = col.as_primitive_opt::<UInt64Type>() {
                    p.value(r).to_string()
                } else if let Some(p) = col.as_primitive_opt::<Float64Type>() {
                    format!("{:x}", p.value(r).to_bits())
                } else {
                    let d = col.as_dictionary::<arrow_array::types::Int8Type>();
                    let names = d.values().as_string::<i32>();
                    names.value(d.keys().value(r) as usize).to_owned()
                });
            }
        }
    }
    out
}
