//! The real binary on good and bad grid files: exit codes, messages, files.

use std::path::Path;

use assert_cmd::Command;
use predicates::prelude::*;

const GOOD: &str =
    "[parameters]\nm = 1.0\nk = 1.0\nc = [0.0, 0.5]\nwf = { start = 0.0, stop = 2.0, num = 21 }\n";

fn msd() -> Command {
    Command::cargo_bin("msd-sweep").unwrap()
}

fn write(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn good_grid_writes_the_default_output_in_the_working_directory() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "curves.toml", GOOD);
    msd()
        .current_dir(dir.path())
        .arg("curves.toml")
        .assert()
        .success()
        .stderr(predicate::str::contains("wrote 42 rows"));
    let bytes = std::fs::read(dir.path().join("curves.parquet")).unwrap();
    assert_eq!(&bytes[..4], b"PAR1");
    assert_eq!(&bytes[bytes.len() - 4..], b"PAR1");
}

#[test]
fn dry_run_describes_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let grid = write(dir.path(), "g.toml", GOOD);
    msd()
        .current_dir(dir.path())
        .arg(&grid)
        .arg("--dry-run")
        .assert()
        .success()
        .stdout(predicate::str::contains("rows: 42"))
        .stdout(predicate::str::contains("damping_class"))
        .stdout(predicate::str::contains("transmissibility"))
        .stdout(predicate::str::contains("estimated size"));
    let entries: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
    assert_eq!(entries.len(), 1, "dry run wrote files");
}

#[test]
fn existing_output_needs_overwrite() {
    let dir = tempfile::tempdir().unwrap();
    let grid = write(dir.path(), "g.toml", GOOD);
    let out = write(dir.path(), "out.parquet", "previous");
    msd()
        .arg(&grid)
        .arg("-o")
        .arg(&out)
        .assert()
        .code(73)
        .stderr(
            predicate::str::contains("already exists").and(predicate::str::contains("--overwrite")),
        );
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "previous");
    msd()
        .arg(&grid)
        .arg("-o")
        .arg(&out)
        .arg("--overwrite")
        .assert()
        .success();
    assert_eq!(&std::fs::read(&out).unwrap()[..4], b"PAR1");
}

#[test]
fn missing_grid_file_is_66() {
    msd()
        .arg("/nonexistent/grid.toml")
        .assert()
        .code(66)
        .stderr(predicate::str::contains("/nonexistent/grid.toml"));
}

#[test]
fn usage_errors_are_64() {
    msd().assert().code(64);
    msd()
        .args(["g.toml", "--threads", "many"])
        .assert()
        .code(64);
}

#[test]
fn unwritable_output_directory_is_73() {
    let dir = tempfile::tempdir().unwrap();
    let grid = write(dir.path(), "g.toml", GOOD);
    msd()
        .arg(&grid)
        .arg("-o")
        .arg(dir.path().join("no/such/dir/out.parquet"))
        .assert()
        .code(73)
        .stderr(predicate::str::contains("cannot create"));
}

/// Each bad grid, the exit code 65, and what the message must name.
#[test]
fn bad_grids_are_65_and_name_key_value_and_line() {
    let cases: &[(&str, &[&str])] = &[
        (
            "[parameters]\nm = 1\nk = 0\nc = 0\n",
            &["parameters.k", "line 3", "= 0", "> 0"],
        ),
        (
            "[parameters]\nm = 1\nk = 1\nc = -0.5\n",
            &["parameters.c", "line 4", "-0.5", ">= 0"],
        ),
        (
            "[parameters]\nm = 1\nk = 1\nc = 0\nwf = [1.0, -2.0]\n",
            &["parameters.wf", "line 5, column 12", "-2"],
        ),
        (
            "[parameters]\nm = inf\nk = 1\nc = 0\n",
            &["parameters.m", "line 2", "inf", "finite"],
        ),
        (
            "[parameters]\nm = 1\nk = 1\nc = 0\nK = 2\n",
            &["parameters.K", "line 5", "case-sensitive"],
        ),
        ("[parameters]\nm = 1\nk = 1\n", &["parameters.c", "missing"]),
        (
            "model = \"hydraulic\"\n[parameters]\nm = 1\nk = 1\nc = 0\n",
            &["model", "line 1", "hydraulic"],
        ),
        (
            "[parameters]\nm = 1\nk = 1\nc = []\n",
            &["parameters.c", "line 4", "empty"],
        ),
        (
            "[parameters]\nm = 1\nk = 1\nc = { start = 1, stop = 0, step = 0.1 }\n",
            &["parameters.c", "empty"],
        ),
        (
            "[parameters]\nm = 1\nk = 1\nc = { start = 0, stop = 1, step = -0.1 }\n",
            &["parameters.c.step", "-0.1"],
        ),
        (
            "[parameters]\nm = 1\nk = 1\nc = { start = 0, stop = 1, num = 0 }\n",
            &["parameters.c.num", "line 4"],
        ),
        (
            "[parameters]\nm = 1\nk = 1\nc = \"soft\"\n",
            &["line 4", "soft"],
        ),
        (
            "[parameters]\nm = 1\nk = 1\nc = 0\n[metrics]\ngroups = [\"system\", \"modal\"]\n",
            &["metrics.groups", "line 6", "modal"],
        ),
        (
            "[parameters]\nm = 1\nk = 1\nc = 0\n[output]\ncompression = \"gzip\"\n",
            &["output.compression", "line 6", "gzip"],
        ),
        (
            "[parameters]\nm = 1\nk = 1\nc = 0\n[metrics]\ncolour = 1\n",
            &["line 6", "colour"],
        ),
        ("[parameters\nm = 1\n", &["line 1"]),
    ];
    let dir = tempfile::tempdir().unwrap();
    for (i, (text, needles)) in cases.iter().enumerate() {
        let grid = write(dir.path(), &format!("bad{i}.toml"), text);
        let out = msd().arg(&grid).current_dir(dir.path()).output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(65), "case {i}: {text:?}\n{stderr}");
        for n in *needles {
            assert!(stderr.contains(n), "case {i}: {n:?} not in\n{stderr}");
        }
    }
    // Nothing was written for any of them.
    let parquet = std::fs::read_dir(dir.path())
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .path()
                .extension()
                .is_some_and(|x| x == "parquet")
        })
        .count();
    assert_eq!(parquet, 0);
}

#[test]
fn too_many_rows_is_refused_unless_raised() {
    let dir = tempfile::tempdir().unwrap();
    let grid = write(
        dir.path(),
        "big.toml",
        "[parameters]\nm = { start = 1, stop = 2, num = 100000 }\nk = { start = 1, stop = 2, num = 100000 }\nc = { start = 0, stop = 1, num = 100000 }\n",
    );
    msd()
        .arg(&grid)
        .arg("--dry-run")
        .assert()
        .code(65)
        .stderr(predicate::str::contains("--max-rows"));
    msd()
        .arg(&grid)
        .args(["--dry-run", "--max-rows", "1000000000000000"])
        .assert()
        .success()
        .stdout(predicate::str::contains("rows: 1000000000000000"));
}

#[test]
fn every_shipped_sweep_is_valid() {
    for entry in std::fs::read_dir("sweeps").unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|x| x == "toml") {
            msd().arg(&path).arg("--dry-run").assert().success();
        }
    }
}

/// The same grid gives byte-identical files, metrics and trajectory, for any
/// thread count, nor on direct or buffered I/O: nothing in the output depends
/// on the run.
#[test]
fn output_bytes_do_not_depend_on_threads_or_runs() {
    let dir = tempfile::tempdir().unwrap();
    let grid = write(
        dir.path(),
        "g.toml",
        "[parameters]\nm = [1.0, 2.0]\nk = { start = 1.0, stop = 9.0, num = 17 }\nc = { start = 0.0, stop = 4.0, num = 21 }\n\
         y0 = 0.1\nwf = { start = 0.0, stop = 3.0, num = 97 }\n[metrics]\ngroups = [\"system\", \"response\", \"transient\", \"step\"]\nhorizon = 5.0\n\
         [output]\nrow_group_rows = 20000\n[trajectory]\nt = { start = 0.0, stop = 2.0, num = 5 }\n",
    );
    let mut outputs = Vec::new();
    // The last run writes through the page cache instead of direct I/O.
    let runs = [("1", false), ("2", false), ("3", false), ("2", true)];
    for (i, (threads, buffered)) in runs.iter().enumerate() {
        let out = dir.path().join(format!("run{i}.parquet"));
        let mut cmd = msd();
        cmd.arg(&grid)
            .arg("-o")
            .arg(&out)
            .args(["--threads", threads]);
        if *buffered {
            cmd.arg("--buffered-io");
        }
        cmd.assert().success();
        let traj = dir.path().join(format!("run{i}-trajectory.parquet"));
        outputs.push((std::fs::read(&out).unwrap(), std::fs::read(&traj).unwrap()));
    }
    for (i, o) in outputs.iter().enumerate().skip(1) {
        assert!(o.0 == outputs[0].0, "metrics of run {i} differ from run 0");
        assert!(
            o.1 == outputs[0].1,
            "trajectory of run {i} differs from run 0"
        );
    }
}

#[test]
fn trajectory_and_metrics_on_one_path_are_refused_before_writing() {
    let dir = tempfile::tempdir().unwrap();
    let grid = write(
        dir.path(),
        "g.toml",
        "output = \"x.parquet\"\n[parameters]\nm = 1.0\nk = 1.0\nc = [0.1, 0.2]\n[trajectory]\nt = [0.0, 1.0]\noutput = \"x.parquet\"\n",
    );
    msd()
        .current_dir(dir.path())
        .arg(&grid)
        .assert()
        .code(65)
        .stderr(
            predicate::str::contains("both be written to")
                .and(predicate::str::contains("x.parquet")),
        );
    assert!(!dir.path().join("x.parquet").exists());
    // -o onto the trajectory's explicit path clashes the same way.
    let grid = write(
        dir.path(),
        "h.toml",
        "[parameters]\nm = 1.0\nk = 1.0\nc = 0.1\n[trajectory]\nt = [0.0]\noutput = \"t.parquet\"\n",
    );
    msd()
        .current_dir(dir.path())
        .arg(&grid)
        .args(["-o", "./t.parquet"])
        .assert()
        .code(65);
}

#[test]
fn a_grid_file_that_is_not_text_is_65_and_a_directory_66() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("bad.toml");
    std::fs::write(&p, b"[parameters]\nm = 1.0\nk = 1.0\nc = 0.1 # \xff\n").unwrap();
    msd()
        .arg(&p)
        .arg("--dry-run")
        .assert()
        .code(65)
        .stderr(predicate::str::contains("UTF-8"));
    msd().arg(dir.path()).arg("--dry-run").assert().code(66);
}

/// The stderr of a grid run that must fail with `code`.
fn failing(text: &str, args: &[&str], code: i32) -> String {
    let dir = tempfile::tempdir().unwrap();
    let grid = write(dir.path(), "g.toml", text);
    let out = msd()
        .current_dir(dir.path())
        .arg(&grid)
        .args(args)
        .output()
        .unwrap();
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert_eq!(out.status.code(), Some(code), "{stderr}");
    // Nothing was written.
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        1,
        "{stderr}"
    );
    stderr
}

#[test]
fn every_error_of_a_grid_is_reported_at_once_in_its_own_words() {
    let stderr = failing(
        "[parameters]\nm = 1\nK = 1\nc = [[0.5]]\nwf = { start = 0, stop = 1, num = 5.5 }\n\
         [metrics]\nhorizon = -1\ngroups = [\"system\", \"modal\"]\n[output]\ncompression = \"gzip\"\n",
        &["--dry-run"],
        65,
    );
    let expected = [
        "invalid grid file ",
        "\n  line 3, column 1: key `parameters.K`: unknown parameter `K` for the mechanical model\n    help: did you mean `k`? ",
        "\n  line 4, column 6: key `parameters.c`: the list of `c` must hold numbers, but element 1 is the list [0.5]\n",
        "\n  line 5, column 35: key `parameters.wf.num`: `num` must be a whole number of values, got 5.5\n",
        "\n  line 7, column 11: key `metrics.horizon`: horizon is -1",
        "\n  line 8, column 21: key `metrics.groups`: unknown metric group \"modal\"",
        "\n  line 10, column 15: key `output.compression`: unknown compression \"gzip\"",
    ];
    let mut at = 0;
    for part in expected {
        let found = stderr[at..].find(part);
        assert!(found.is_some(), "{part:?} not in order in\n{stderr}");
        at += found.unwrap() + part.len();
    }
    for leak in ["invalid type", "expected", "i64", "f64", "sequence"] {
        assert!(!stderr.contains(leak), "{leak:?} in\n{stderr}");
    }
    // `k` was taken for `K`: it is not reported missing as well.
    assert!(!stderr.contains("missing"), "{stderr}");
}

#[test]
fn more_than_twenty_grid_errors_are_counted_not_shown() {
    let mut text = String::from("[parameters]\nm = 1\nk = 1\nc = 0\n");
    for i in 0..23 {
        text.push_str(&format!("extra{i} = 1\n"));
    }
    let stderr = failing(&text, &[], 65);
    assert_eq!(stderr.matches("unknown parameter").count(), 20, "{stderr}");
    assert!(
        stderr
            .trim_end()
            .ends_with("… and 3 more errors, not shown"),
        "{stderr}"
    );
}

#[test]
fn an_output_string_with_an_output_table_says_they_clash() {
    let stderr = failing(
        "output = \"x.parquet\"\n[parameters]\nm = 1\nk = 1\nc = 0\n[output]\ncompression = \"lz4\"\n",
        &[],
        65,
    );
    assert!(
        stderr.contains("line 6, column 1: key `output`: the top-level `output = \"x.parquet\"` (line 1) and the [output] table clash"),
        "{stderr}"
    );
    assert!(stderr.contains("[output] path = \"x.parquet\""), "{stderr}");
    assert!(!stderr.contains("duplicate key"), "{stderr}");
}

#[test]
fn zero_threads_or_zero_max_rows_is_a_usage_error() {
    for (flag, says) in [
        ("--threads", "leave --threads out for one worker per core"),
        (
            "--max-rows",
            "must be 1 or more (the default is 10000000000)",
        ),
    ] {
        let stderr = failing(GOOD, &[flag, "0"], 64);
        assert!(
            stderr.contains(&format!("invalid value '0' for '{flag}")) && stderr.contains(says),
            "{stderr}"
        );
    }
    // 1 is the least of each.
    let dir = tempfile::tempdir().unwrap();
    let grid = write(dir.path(), "g.toml", GOOD);
    msd()
        .current_dir(dir.path())
        .arg(&grid)
        .args(["--threads", "1", "--max-rows", "42"])
        .assert()
        .success();
}

#[test]
fn a_num_range_from_high_to_low_sweeps_descending() {
    let dir = tempfile::tempdir().unwrap();
    let grid = write(
        dir.path(),
        "g.toml",
        "[parameters]\nm = 1\nk = 1\nc = 0\nwf = { start = 2.0, stop = 0.0, num = 5 }\n",
    );
    msd()
        .arg(&grid)
        .arg("--dry-run")
        .assert()
        .success()
        .stdout(predicate::str::contains("rows: 5"));
}
