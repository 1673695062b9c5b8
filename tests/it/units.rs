//! Numbers as people write them: with a unit, as a pasted numpy repr, in
//! the `1e7` form of a count; and sizes in messages in SI units.

use msd_sweep::grid::{CountError, GridError, Limits, parse, parse_count};
use msd_sweep::{CubeError, evaluate_with_limit};
use predicates::prelude::*;

use crate::common::msd;

/// The one error of grid `text`.
fn error(text: &str) -> GridError {
    let e = parse(text, "g", Limits::default()).unwrap_err();
    assert_eq!(e.errors().len(), 1, "{e}");
    e.first().clone()
}

#[test]
fn a_number_with_its_unit_is_told_that_units_are_fixed() {
    // Unquoted, it is not TOML; quoted, it is a string: the same answer.
    for (text, column) in [
        ("[parameters]\nm = 120 kg\nk = 1\nc = 0\n", 5),
        ("[parameters]\nm = \"120 kg\"\nk = 1\nc = 0\n", 5),
        ("[parameters]\nk = 1\nc = 0\nm = [1.0, 120 kg]\n", 11),
        ("[parameters]\nk = 1\nc = 0\nm = [1.0, \"120 kg\"]\n", 11),
    ] {
        let e = error(text);
        let line = text.lines().position(|l| l.starts_with("m =")).unwrap() + 1;
        assert_eq!(
            (e.key.as_str(), e.line, e.column),
            ("parameters.m", line, column),
            "{text}: {e}"
        );
        assert!(
            e.message.contains("120 kg")
                && e.message.contains("units are fixed (`m` is in kg)")
                && e.message.contains("only the number goes there"),
            "{e}"
        );
        assert!(e.hint.contains("120 instead of"), "{e}");
        assert!(!e.message.contains("must be quoted"), "{e}");
    }
    // Each parameter's unit is the model's, and a different one is named.
    let e = error("model = \"electrical\"\n[parameters]\nL = 10 mH\nC = 1e-6\nR = 1\n");
    assert_eq!(e.key, "parameters.L");
    assert!(e.message.contains("`L` is in H"), "{e}");
    assert!(e.hint.contains("in H as a bare number"), "{e}");
    let e =
        error("[parameters]\nm = 1\nk = 1\nc = 0\nf_hz = { start = 1 Hz, stop = 2, num = 3 }\n");
    assert_eq!((e.key.as_str(), e.line), ("parameters.f_hz", 5));
    assert!(e.message.contains("`f_hz` is in Hz"), "{e}");
    let e = error("model = \"absorber\"\n[parameters]\nm = 1\nk = 1\nmu = \"5 %\"\ntuning = 1\n");
    assert!(e.message.contains("`mu` has no unit"), "{e}");
}

#[test]
fn a_pasted_numpy_repr_is_told_to_write_the_number() {
    for text in [
        "[parameters]\nm = np.float64(1.0)\nk = 1\nc = 0\n",
        "[parameters]\nm = \"np.float64(1.0)\"\nk = 1\nc = 0\n",
        "[parameters]\nm = [np.float64(1.0), 2.0]\nk = 1\nc = 0\n",
    ] {
        let e = error(text);
        assert_eq!(
            (e.key.as_str(), e.line, e.column),
            ("parameters.m", 2, 5 + usize::from(text.contains("= ["))),
            "{e}"
        );
        assert!(
            e.message.contains("np.float64(1.0)")
                && e.message.contains("is a numpy value's repr, not a number"),
            "{e}"
        );
        assert!(
            e.hint.contains("write the number alone: 1.0 instead of"),
            "{e}"
        );
    }
}

#[test]
fn the_command_exits_65_naming_key_value_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("g.toml");
    std::fs::write(&p, "[parameters]\nm = 1.0\nk = 1\nc = 0\nwf = 3 rad/s\n").unwrap();
    msd()
        .arg(&p)
        .assert()
        .code(65)
        .stderr(predicate::str::contains("line 5"))
        .stderr(predicate::str::contains("parameters.wf"))
        .stderr(predicate::str::contains("`3 rad/s`"))
        .stderr(predicate::str::contains("`wf` is in rad/s"));
}

#[test]
fn counts_read_alike_in_the_grid_and_in_max_rows() {
    assert_eq!(parse_count("1e14"), Ok(100_000_000_000_000));
    assert_eq!(parse_count("10_000"), Ok(10_000));
    assert_eq!(parse_count("1.5"), Err(CountError::Fractional));
    // The grid takes the same forms for `num`.
    for num in ["4", "4.0", "4e0", "0.4e1", "4_0e-1"] {
        let g = parse(
            &format!("[parameters]\nm = 1\nk = 1\nc = 0\nwf = {{ start = 0.0, stop = 1.0, num = {num} }}\n"),
            "g",
            Limits::default(),
        )
        .unwrap_or_else(|e| panic!("{num}: {e}"));
        assert_eq!(g.rows, 4, "{num}");
    }
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("g.toml");
    std::fs::write(&p, "[parameters]\nm = 1.0\nk = 1\nc = [0.0, 0.5]\nwf = { start = 0.0, stop = 1.0, num = 1e1 }\n").unwrap();
    for flag in ["1e14", "20", "2e1", "2_0", "1.0e15"] {
        msd()
            .arg(&p)
            .args(["--dry-run", "--max-rows", flag])
            .assert()
            .success()
            .stdout(predicate::str::contains("rows: 20"));
    }
    // The limit is the number read: 1.9e1 rows is one too few.
    msd()
        .arg(&p)
        .args(["--dry-run", "--max-rows", "1.9e1"])
        .assert()
        .code(65)
        .stderr(predicate::str::contains("--max-rows"));
    for (flag, says) in [
        ("1.5e0", "not a whole number"),
        ("-5", "below zero"),
        ("lots", "not a number"),
        ("1e20", "above 18446744073709551615"),
    ] {
        msd()
            .arg(&p)
            .args(["--dry-run", &format!("--max-rows={flag}")])
            .assert()
            .code(64)
            .stderr(predicate::str::contains(says));
    }
}

#[test]
fn the_memory_limit_message_gives_sizes_in_si_units() {
    let g = parse(
        "[parameters]\nm = 1\nk = 1\nc = [0.0, 0.5]\nwf = { start = 0.0, stop = 1.0, num = 50 }\n[metrics]\ngroups = [\"response\"]\n",
        "g",
        Limits::default(),
    )
    .unwrap();
    // 100 rows × 6 columns × 8 bytes.
    let e = evaluate_with_limit(&g, 1000).unwrap_err();
    assert!(matches!(e, CubeError::TooLarge { need: 4800, .. }), "{e:?}");
    let text = e.to_string();
    assert!(
        text.contains("need 4.80 kB in memory, above the limit of 1.00 kB"),
        "{text}"
    );
    assert!(!text.contains("bytes"), "{text}");
}
