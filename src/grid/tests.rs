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
        e.message.contains("combinations") && e.hint.contains("raise the row limit"),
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

const OK: &str = "[parameters]\nm = 1\nk = 1\nc = 0\n";

/// Words of a deserializer that must not reach the user.
fn assert_our_words(e: &GridError) {
    let text = format!("{} {}", e.message, e.hint);
    for leak in [
        "invalid type",
        "expected",
        "i64",
        "f64",
        "sequence",
        "a map",
        "field",
        "$__toml",
    ] {
        assert!(!text.contains(leak), "{leak:?} leaks into: {e}");
    }
}

#[test]
fn wrong_types_are_said_in_the_grids_words() {
    // (grid, key, line, column, what the message says)
    let p = "[parameters]\nm = 1\nk = 1\n";
    let cases: &[(String, &str, usize, usize, &str)] = &[
        (
            format!("{p}c = {{ start = 0, stop = 1, num = 5.5 }}\n"),
            "parameters.c.num",
            4,
            34,
            "`num` must be a whole number of values, got 5.5",
        ),
        (
            format!("{p}c = [[0.5]]\n"),
            "parameters.c",
            4,
            6,
            "the list of `c` must hold numbers, but element 1 is the list [0.5]",
        ),
        (
            format!("{p}c = [0.1, \"0.2\"]\n"),
            "parameters.c",
            4,
            11,
            "the list of `c` must hold numbers, but element 2 is the string \"0.2\"",
        ),
        (
            format!("{p}c = true\n"),
            "parameters.c",
            4,
            5,
            "`c` must be a number, a list of numbers or a range table { start, stop, num | step }, got true",
        ),
        (
            format!("{p}c = 1979-05-27\n"),
            "parameters.c",
            4,
            5,
            "got the date-time 1979-05-27",
        ),
        (
            format!("{p}c = {{ start = 0, num = 5 }}\n"),
            "parameters.c",
            4,
            5,
            "the range of `c` has no `stop`",
        ),
        (
            format!("{p}c = {{ start = \"0\", stop = 1, num = 5 }}\n"),
            "parameters.c.start",
            4,
            15,
            "`start` must be a number, got the string \"0\"",
        ),
        (
            format!("{p}c = {{ start = 0, stop = 1, num = 5, scale = 10 }}\n"),
            "parameters.c.scale",
            4,
            45,
            "`scale` must be a string, got 10",
        ),
        (
            format!("{p}c = 1e309\n"),
            "parameters.c",
            4,
            5,
            "`c` is 1e309, beyond the largest 64-bit float",
        ),
        (
            format!("{OK}[output]\nrow_group_rows = 1.5\n"),
            "output.row_group_rows",
            6,
            18,
            "`row_group_rows` must be a whole number of rows, got 1.5",
        ),
        (
            format!("{OK}[output]\ncompression = 1\n"),
            "output.compression",
            6,
            15,
            "`compression` must be a string, got 1",
        ),
        (
            format!("{OK}[metrics]\nhorizon = \"30\"\n"),
            "metrics.horizon",
            6,
            11,
            "`horizon` must be a number, got the string \"30\"",
        ),
        (
            format!("{OK}[metrics]\ngroups = [\"system\", 3]\n"),
            "metrics.groups",
            6,
            21,
            "`groups` must hold group names in quotes, but element 2 is 3",
        ),
        (
            format!("{OK}[metrics]\ngroups = \"system\"\n"),
            "metrics.groups",
            6,
            10,
            "`groups` must be a list, got the string \"system\"",
        ),
        (
            format!("{OK}[metrics]\nrise_limits = [0.1, [0.9]]\n"),
            "metrics.rise_limits",
            6,
            21,
            "`rise_limits` must hold numbers, but element 2 is the list [0.9]",
        ),
        (
            format!("{OK}[trajectory]\nt = \"0..10\"\n"),
            "trajectory.t",
            6,
            5,
            "`t` must be a number, a list of numbers or a range table",
        ),
        (
            format!("model = 2\n{OK}"),
            "model",
            1,
            9,
            "`model` must be a string, got 2",
        ),
        (
            format!("output = 5\n{OK}"),
            "output",
            1,
            10,
            "`output` must be a file path in quotes or an [output] table, got 5",
        ),
        (
            "parameters = [1, 2]\n".into(),
            "parameters",
            1,
            14,
            "`parameters` must be a table, got the list [1, 2]",
        ),
        (
            format!("metrics = 3\n{OK}"),
            "metrics",
            1,
            11,
            "`metrics` must be a table, got 3",
        ),
    ];
    for (text, key, line, column, says) in cases {
        let e = one(text);
        assert_eq!(
            (e.key.as_str(), e.line, e.column),
            (*key, *line, *column),
            "{text:?}: {e}"
        );
        assert!(e.message.contains(says), "{text:?}: {e}");
        assert!(!e.hint.is_empty(), "{text:?}: {e}");
        assert_our_words(&e);
    }
    // A number in quotes: the hint says to remove them.
    let e = one(&format!("{OK}[metrics]\nhorizon = \"30\"\n"));
    assert_eq!(e.hint, "remove the quotes: horizon = 30");
    // A whole number written as a float is a whole number.
    let g = grid(&format!("{p}c = {{ start = 0, stop = 1, num = 5.0 }}\n")).unwrap();
    assert_eq!(g.axis("c"), [0.0, 0.25, 0.5, 0.75, 1.0]);
}

#[test]
fn closest_names_are_suggested_only_when_unambiguous() {
    use super::diagnostics::closest;
    let params = ["m", "k", "c", "f0", "y0", "v0", "wf", "f_hz"];
    assert_eq!(closest("M", params), Some("m"));
    assert_eq!(closest("wff", params), Some("wf"));
    assert_eq!(closest("fhz", params), Some("f_hz"));
    assert_eq!(closest("f1", params), Some("f0"));
    // One letter is as close to m, k and c: no guess; nor for far names.
    assert_eq!(closest("x", params), None);
    assert_eq!(closest("mass", params), None);
    let range = ["start", "stop", "num", "step", "scale"];
    assert_eq!(closest("nm", range), Some("num"));
    assert_eq!(closest("stpo", range), Some("stop"));
    assert_eq!(closest("sart", range), Some("start"));
    assert_eq!(closest("colour", range), None);
    assert_eq!(closest("horizn", ["groups", "horizon"]), Some("horizon"));
}

#[test]
fn unknown_keys_get_a_did_you_mean() {
    // (grid, key, line, the guess)
    let cases: &[(String, &str, usize, Option<&str>)] = &[
        (
            format!("modle = \"electrical\"\n{OK}"),
            "modle",
            1,
            Some("model"),
        ),
        (
            "[parameter]\nm = 1\nk = 1\nc = 0\n".into(),
            "parameter",
            1,
            Some("parameters"),
        ),
        (format!("{OK}M = 2\n"), "parameters.M", 5, Some("m")),
        (
            format!("{OK}f_hx = 2\n"),
            "parameters.f_hx",
            5,
            Some("f_hz"),
        ),
        (format!("{OK}mass = 2\n"), "parameters.mass", 5, None),
        (
            format!("{OK}[metrics]\nhorizn = 3\n"),
            "metrics.horizn",
            6,
            Some("horizon"),
        ),
        (
            format!("{OK}[metrics]\ncolour = 1\n"),
            "metrics.colour",
            6,
            None,
        ),
        (
            format!("{OK}[output]\ncompresion = \"lz4\"\n"),
            "output.compresion",
            6,
            Some("compression"),
        ),
        (
            format!("{OK}[trajectory]\ntt = [0.0, 1.0]\n"),
            "trajectory.tt",
            6,
            Some("t"),
        ),
        (
            format!("{OK}wf = {{ start = 0, stop = 1, nm = 3 }}\n"),
            "parameters.wf.nm",
            5,
            Some("num"),
        ),
        (
            "model = \"electrical\"\n[parameters]\nL = 1\nc = 1\nR = 1\n".into(),
            "parameters.c",
            4,
            Some("C"),
        ),
    ];
    for (text, key, line, guess) in cases {
        // One error each: a key taken for a missing one (`[parameter]`,
        // `tt`, `c` for `C`) does not make that one "missing" too.
        let e = one(text);
        assert_eq!((e.key.as_str(), e.line), (*key, *line), "{text:?}: {e}");
        assert!(e.message.contains("unknown"), "{e}");
        match guess {
            Some(g) => assert!(
                e.hint.starts_with(&format!("did you mean `{g}`? ")),
                "{text:?}: {e}"
            ),
            None => assert!(!e.hint.contains("did you mean"), "{text:?}: {e}"),
        }
        assert_our_words(&e);
    }
    // Misspelt names of a value, too.
    let e = one(&format!("{OK}[output]\ncompression = \"zstdd\"\n"));
    assert!(e.hint.starts_with("did you mean \"zstd\"? "), "{e}");
    let e = one(&format!("{OK}[metrics]\ngroups = [\"sytem\"]\n"));
    assert!(e.hint.starts_with("did you mean \"system\"? "), "{e}");
    let e = one(&format!("model = \"electric\"\n{OK}"));
    assert!(e.hint.starts_with("did you mean \"electrical\"? "), "{e}");
}

#[test]
fn output_string_and_table_clash_says_how_to_write_it() {
    let e = one(&format!(
        "output = \"x.parquet\"  # the path\n{OK}[output]\ncompression = \"lz4\"\n"
    ));
    assert_eq!((e.key.as_str(), e.line, e.column), ("output", 6, 1));
    assert_eq!(
        e.message,
        "the top-level `output = \"x.parquet\"` (line 1) and the [output] table clash: the file may name `output` only once"
    );
    assert_eq!(
        e.hint,
        "remove the top-level key and put the path inside the table: [output] path = \"x.parquet\""
    );
    // The same file with the path inside the table is valid.
    let g = grid(&format!(
        "{OK}[output]\npath = \"x.parquet\"\ncompression = \"lz4\"\n"
    ))
    .unwrap();
    assert_eq!(g.output, PathBuf::from("x.parquet"));
    // Another syntax error is still the parser's, at its own place.
    let e = one("output = \"x.parquet\"\n[output\n");
    assert_eq!(e.line, 2);
    assert!(!e.message.contains("clash"), "{e}");
}

#[test]
fn every_independent_error_is_reported_at_once() {
    let text = "model = \"mechanical\"\n\
                [parameters]\n\
                m = -1\n\
                k = \"stiff\"\n\
                c = [0.1, -0.2]\n\
                wf = { start = 0, stop = 1, num = 2.5 }\n\
                [metrics]\n\
                groups = [\"system\", \"nope\"]\n\
                horizon = -3\n\
                colour = 1\n\
                [output]\n\
                compression = \"gzip\"\n\
                row_group_rows = 0\n\
                [trajectory]\n\
                t = [0.0, -1.0]\n";
    let e = grid(text).unwrap_err();
    let got: Vec<_> = e
        .errors()
        .iter()
        .map(|e| (e.key.as_str(), e.line, e.column))
        .collect();
    assert_eq!(
        got,
        [
            ("parameters.m", 3, 5),
            ("parameters.k", 4, 5),
            ("parameters.c", 5, 11),
            ("parameters.wf.num", 6, 35),
            ("metrics.groups", 8, 21),
            ("metrics.horizon", 9, 11),
            ("metrics.colour", 10, 1),
            ("output.compression", 12, 15),
            ("output.row_group_rows", 13, 18),
            ("trajectory.t", 15, 5),
        ],
        "{e}"
    );
    for e in &e {
        assert_our_words(e);
    }
    // Each on its own lines, indented under the caller's heading.
    let shown = e.to_string();
    assert!(
        shown.starts_with("  line 3, column 5: key `parameters.m`: "),
        "{shown}"
    );
    assert_eq!(
        shown.lines().filter(|l| l.starts_with("  line ")).count(),
        10
    );
    assert_eq!(
        shown
            .lines()
            .filter(|l| l.starts_with("    help: "))
            .count(),
        10
    );

    // A TOML syntax error comes alone, even with other problems around it.
    let e = grid("bogus = 1\n[parameters]\nm = -1\nk = [1,\n").unwrap_err();
    assert_eq!(e.errors().len(), 1, "{e}");
    assert_eq!(e.first().line, 4);

    // A failed axis stops the row count, not the other axes' checks.
    assert_eq!(
        all("[parameters]\nm = \"1\"\nk = 0\nc = 0\n"),
        [
            ("parameters.m".to_string(), 2, 5),
            ("parameters.k".to_string(), 3, 5)
        ]
    );
    // Past the row limit nothing is computed, so nothing more is checked.
    let t = "[parameters]\nm = { start = 1, stop = 2, num = 10000000 }\nk = { start = 1, stop = 2, num = 10000000 }\nc = -1\n[metrics]\nhorizon = 0\n";
    let e = all(t);
    assert_eq!(e.len(), 2, "{e:?}");
    assert_eq!(
        (e[0].0.as_str(), e[1].0.as_str()),
        ("parameters", "metrics.horizon")
    );
}

#[test]
fn at_most_twenty_errors_are_shown_and_the_rest_counted() {
    let mut text = String::from(OK);
    for i in 0..25 {
        text.push_str(&format!("extra{i} = 1\n"));
    }
    let e = grid(&text).unwrap_err();
    assert_eq!(e.errors().len(), 25);
    let shown = e.to_string();
    assert_eq!(
        shown.lines().filter(|l| l.starts_with("  line ")).count(),
        MAX_SHOWN_ERRORS
    );
    assert!(shown.contains("key `parameters.extra19`"), "{shown}");
    assert!(!shown.contains("key `parameters.extra20`"), "{shown}");
    assert!(
        shown.ends_with("\n  … and 5 more errors, not shown"),
        "{shown}"
    );
    // Twenty are shown in full, with no count.
    let text: String = text
        .lines()
        .take(4 + 20)
        .map(|l| format!("{l}\n"))
        .collect();
    let shown = grid(&text).unwrap_err().to_string();
    assert!(!shown.contains("more error"), "{shown}");
}

#[test]
fn a_num_range_from_high_to_low_runs_descending() {
    let g = grid(
        "[parameters]\nm = 1\nk = { start = 4, stop = 1, num = 4 }\nc = 0\n\
         wf = { start = 100, stop = 1, num = 3, scale = \"log\" }\n",
    )
    .unwrap();
    assert_eq!(g.axis("k"), [4.0, 3.0, 2.0, 1.0]);
    assert_eq!(g.axis("wf")[0], 100.0);
    assert!((g.axis("wf")[1] - 10.0).abs() < 1e-12);
    assert_eq!(g.axis("wf")[2], 1.0);
    // Rows run in that order: the first row has the first value.
    assert_eq!(g.parameters_at(0)[1], 4.0);
    // A step range must rise; the hint points to num.
    let e = one("[parameters]\nm = 1\nk = 1\nc = { start = 1, stop = 0, step = 0.1 }\n");
    assert_eq!(e.key, "parameters.c");
    assert!(e.hint.contains("use num for a descending range"), "{e}");
}

/// A force chain of `n` equal masses, with `[output]` lines `extra`.
fn chain_grid(n: usize, extra: &str) -> Grid {
    let mut text = format!("model = \"chain\"\ndofs = {n}\nforced_mass = {n}\n[parameters]\n");
    for i in 1..=n {
        text += &format!("m{i} = 1.0\nk{i} = 1.0\nc{i} = 0.01\n");
    }
    text += "wf = { start = 0.0, stop = 2.0, num = 11 }\n";
    grid(&format!("{text}{extra}")).unwrap()
}

#[test]
fn default_row_groups_shrink_for_wide_tables_only() {
    // Up to eight columns that change every row keep 2^20 rows: the
    // mechanical model's six response metrics and wf, with f_hz too.
    let g =
        grid("[parameters]\nm=1\nk=1\nc=0\nwf = { start = 0.0, stop = 2.0, num = 5 }\n").unwrap();
    assert_eq!(g.per_row_columns(), 7);
    assert_eq!(g.row_group_rows, DEFAULT_ROW_GROUP_ROWS);
    let g = grid("[parameters]\nm=1\nk=1\nc=0\nf_hz = [1.0, 2.0]\n").unwrap();
    assert_eq!(g.per_row_columns(), 8);
    assert_eq!(g.row_group_rows, DEFAULT_ROW_GROUP_ROWS);
    // A two-mass chain (4 response columns and wf) too.
    assert_eq!(chain_grid(2, "").row_group_rows, DEFAULT_ROW_GROUP_ROWS);
    // Eight masses: 16 response columns and wf, 64 MiB / (17 · 8 B) =
    // 493 447 rows, cut to whole chunks of 2^15: 15 of them.
    let g = chain_grid(8, "");
    assert_eq!(g.per_row_columns(), 17);
    assert_eq!(g.row_group_rows, 15 << 15);
    // Sixteen: 33 columns, 254 200 rows, 7 chunks.
    assert_eq!(chain_grid(16, "").row_group_rows, 7 << 15);
    // Without the response group only wf changes every row.
    let g = chain_grid(8, "[metrics]\ngroups = [\"system\"]\n");
    assert_eq!(g.row_group_rows, DEFAULT_ROW_GROUP_ROWS);
    // A value the grid gives is kept, however wide the table.
    let g = chain_grid(8, "[output]\nrow_group_rows = 1048576\n");
    assert_eq!(g.row_group_rows, 1 << 20);
    // Never below one chunk.
    assert_eq!(default_row_group_rows(10_000), 1 << 15);
}

#[test]
fn runs_count_on_as_the_rows_are_numbered() {
    // The slow parameters the kernel counts on from a run's (Runs) are those
    // parameters_at decodes for each run's first row, from every start,
    // through the last run and around to the first again; length-1 axes
    // among them.
    let g = grid(
        "[parameters]\nm = { start = 1, stop = 3, num = 3 }\nk = 2\n\
         c = { start = 0, stop = 0.3, num = 4 }\nf0 = { start = 1, stop = 2, num = 2 }\n\
         y0 = 0.5\nwf = { start = 0.5, stop = 1.5, num = 5 }\n",
    )
    .unwrap();
    let (nw, slow) = (g.inner_len() as u64, g.slow_len());
    let runs = g.rows / nw;
    assert_eq!(runs, 24);
    for start in 0..runs {
        let mut walk = g.runs_from(start);
        for run in start..start + runs + 3 {
            let want = g.parameters_at((run % runs) * nw);
            assert_eq!(walk.values(), &want[..slow], "run {run} from {start}");
            walk.advance();
        }
    }
}
