//! Helpers shared by the integration tests.

/// States (t, y, v) of `m y'' + c y' + k y = f0 sin(wf t)` from rest, by
/// classic fourth-order Runge–Kutta with step `h`: `steps + 1` states from
/// t = 0. An independent formulation to test the closed forms against.
#[allow(dead_code)] // not every test uses every helper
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
#[allow(dead_code)] // not every test uses every helper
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
