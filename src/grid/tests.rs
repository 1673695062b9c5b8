//! Tests of parsing and validation.

use super::*;

fn grid(text: &str) -> Result<Grid, GridErrors> {
    parse(text, "g", Limits::default())
}

/// The one error of an invalid grid (failing if there are more or none).
fn one(text: &str) -> GridError {
    let e = grid(text).unwrap_err();
    assert_eq!(e.errors().len(), 1, "{text:?}:\n{e}");
    e.first().clone()
}

/// The errors of an invalid grid as (key, line, column).
fn all(text: &str) -> Vec<(String, usize, usize)> {
    let e = grid(text).unwrap_err();
    e.errors()
        .iter()
        .map(|e| (e.key.clone(), e.line, e.column))
        .collect()
}

#[test]
fn ranges_expand_like_numpy() {
    let g = grid(
        "[parameters]\nm = 1\nk = [1.0, 2.0]\nc = { start = 0.0, stop = 1.0, num = 5 }\n\
         wf = { start = 0.0, stop = 0.3, step = 0.1 }\nf0 = { start = 0.01, stop = 100.0, num = 5, scale = \"log\" }\n",
    )
    .unwrap();
    assert_eq!(g.axes[0], vec![1.0]);
    assert_eq!(g.axes[1], vec![1.0, 2.0]);
    assert_eq!(g.axes[2], vec![0.0, 0.25, 0.5, 0.75, 1.0]);
    // 0.3 / 0.1 rounds below 3 in binary; the stop is still included.
    assert_eq!(g.axes[6].len(), 4);
    assert!((g.axes[6][3] - 0.3).abs() < 1e-15);
    assert_eq!(g.axes[3][0], 0.01);
    assert!((g.axes[3][2] - 1.0).abs() < 1e-15);
    assert_eq!(g.axes[3][4], 100.0);
    assert_eq!(g.rows, 2 * 5 * 4 * 5);
    assert_eq!(g.axes[4], vec![0.0]); // y0 default
    assert_eq!(g.output, PathBuf::from("g.parquet"));
}

#[test]
fn output_table_and_string() {
    let g = grid("output = \"x.parquet\"\n[parameters]\nm=1\nk=1\nc=0\n").unwrap();
    assert_eq!(g.output, PathBuf::from("x.parquet"));
    let g = grid(
        "[parameters]\nm=1\nk=1\nc=0\n[output]\ncompression = \"snappy\"\nrow_group_rows = 1000\n",
    )
    .unwrap();
    assert_eq!(g.compression, Compression::Snappy);
    assert_eq!(g.row_group_rows, 1000);
}

#[test]
fn errors_name_key_value_and_line() {
    let e = one("[parameters]\nm = 1\nk = -2.5\nc = 0\n");
    assert_eq!((e.key.as_str(), e.line, e.column), ("parameters.k", 3, 5));
    assert!(e.message.contains("-2.5"), "{}", e.message);

    let e = one("[parameters]\nm = 1\nk = 1\nc = [0.1, -1]\n");
    assert_eq!((e.line, e.column), (4, 11));

    let e = one("[parameters]\nm = 1\nk = 1\nc = 0\nmass = 3\n");
    assert_eq!((e.key.as_str(), e.line), ("parameters.mass", 5));

    let e = one("[parameters]\nm = 1\nk = 1\nc = 0\n[metrics]\ngroups = [\"system\", \"nope\"]\n");
    assert_eq!(
        (e.key.as_str(), e.line, e.column),
        ("metrics.groups", 6, 21)
    );

    let e = one("bogus = 1\n[parameters]\nm = 1\nk = 1\nc = 0\n");
    assert_eq!(e.line, 1);
    assert!(e.message.contains("bogus"), "{}", e.message);

    let e = one("[parameters]\nm = nan\nk = 1\nc = 0\n");
    assert_eq!((e.key.as_str(), e.line), ("parameters.m", 2));

    let e = one("[parameters]\nm = 1\nk = 1\nc = 0\nwf = { start = 0, stop = 1, num = 0 }\n");
    assert_eq!(e.key, "parameters.wf.num");

    let e = one("[parameters]\nm = 1\nk = 1\nc = 0\nwf = { start = 0, stop = 1, step = 0 }\n");
    assert_eq!(e.key, "parameters.wf.step");
}

#[test]
fn row_count_checked_before_allocation() {
    // Each case would need terabytes if the axes were materialized first.
    let axis = |n: u64| format!("{{ start = 1, stop = 2, num = {n} }}");
    let t = format!(
        "[parameters]\nm = {}\nk = {}\nc = 0\n",
        axis(10_000_000),
        axis(10_000_000)
    );
    let e = one(&t);
    assert!(
        e.message.contains("combinations") && e.hint.contains("--max-rows"),
        "{}",
        e.message
    );
    let big = axis(10_000_000);
    let t = format!("[parameters]\nm = {big}\nk = {big}\nc = {big}\n");
    let e = one(&t);
    assert!(e.message.contains("overflows"), "{}", e.message);
    let t = format!(
        "[parameters]\nm = 1\nk = 1\nc = {}\n",
        axis(1_000_000_000_000)
    );
    let e = one(&t);
    assert_eq!(e.key, "parameters.c");
    assert!(e.message.contains("1000000000000 values"), "{}", e.message);
    let t = "[parameters]\nm = 1\nk = 1\nc = { start = 0, stop = 1, step = 1e-300 }\n";
    assert!(one(t).message.contains("values"));
}

#[test]
fn derived_quantities_must_be_representable() {
    let e = one("[parameters]\nm = 1e-200\nk = 1e200\nc = 1.0\n");
    assert_eq!((e.key.as_str(), e.line), ("parameters.k", 3));
    assert!(e.message.contains("k/m"), "{}", e.message);
    let e = one("model = \"electrical\"\n[parameters]\nL = 1.0\nC = 1e-310\nR = 1.0\n");
    assert_eq!(e.key, "parameters.C");
    assert!(grid("[parameters]\nm = 1e-3\nk = [1e-2, 1e9]\nc = 1.0\n").is_ok());
}

#[test]
fn parser_errors_name_the_key() {
    let e = one("[parameters]\nm = \"heavy\"\nk = 1\nc = 0\n");
    assert_eq!((e.key.as_str(), e.line, e.column), ("parameters.m", 2, 5));
    assert!(e.message.contains("heavy"), "{}", e.message);
    let e = one("[parameters]\nm = 1\nk = 1\nc = 0\n[output]\nrow_group_rows = 1.5\n");
    assert_eq!(e.key, "output.row_group_rows");
    assert!(e.message.contains("1.5"), "{}", e.message);
    assert_eq!(key_at("a = 1\n[x]\n", 9), "");
}

#[test]
fn line_col_counts_characters() {
    assert_eq!(line_col("ab\ncdé f", 8), (2, 5));
    assert_eq!(line_col("x", 0), (1, 1));
}
