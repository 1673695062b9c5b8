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

#[test]
fn help_shows_the_exit_codes_and_where_the_grid_format_is() {
    let out = msd().arg("--help").assert().success();
    let help = String::from_utf8(out.get_output().stdout.clone()).unwrap();
    assert!(help.contains("Exit codes:"), "{help}");
    for (code, meaning) in [
        ("0", "success"),
        ("64", "bad command line"),
        ("65", "invalid grid file"),
        ("66", "grid file not found or unreadable"),
        (
            "73",
            "output exists (without --overwrite) or cannot be created",
        ),
        ("74", "I/O error while writing"),
    ] {
        assert!(
            help.lines()
                .any(|l| l.trim_start().starts_with(&format!("{code} ")) && l.contains(meaning)),
            "exit code {code} ({meaning}) missing from:\n{help}"
        );
    }
    assert!(
        help.contains("\"Grid files\" section of the README"),
        "{help}"
    );
    assert!(help.contains("sweeps/"), "{help}");
}

/// The `name type unit` lines of the section `title` of a dry run's output.
fn column_lines<'a>(stdout: &'a str, title: &str) -> Vec<&'a str> {
    stdout
        .lines()
        .skip_while(|l| *l != title)
        .skip(1)
        .take_while(|l| l.starts_with("  "))
        .collect()
}

#[test]
fn dry_run_lists_the_trajectory_columns_and_estimates_both_tables() {
    let dir = tempfile::tempdir().unwrap();
    let grid = write(
        dir.path(),
        "g.toml",
        "[parameters]\nm = 1.0\nk = 1.0\nc = [0.1, 0.5]\n[metrics]\ngroups = [\"system\", \"transient\"]\n\
         [trajectory]\nt = { start = 0.0, stop = 10.0, num = 101 }\n",
    );
    let out = msd()
        .current_dir(dir.path())
        .arg(&grid)
        .arg("--dry-run")
        .assert()
        .success();
    let stdout = String::from_utf8(out.get_output().stdout.clone()).unwrap();
    let size = stdout
        .lines()
        .find(|l| l.starts_with("estimated size"))
        .unwrap();
    // A grid this small is written whole into a counter: the sizes are exact.
    assert!(
        size.starts_with("estimated size (zstd, exact): metrics ")
            && size.contains(" kB, trajectory ")
            && size.contains(" kB, total "),
        "{size}"
    );
    let traj: Vec<Vec<&str>> = column_lines(&stdout, "trajectory columns:")
        .iter()
        .map(|l| l.split_whitespace().collect())
        .collect();
    let expected = [
        ["point", "uint64", "-"],
        ["m", "float64", "kg"],
        ["k", "float64", "N/m"],
        ["c", "float64", "N·s/m"],
        ["f0", "float64", "N"],
        ["y0", "float64", "m"],
        ["v0", "float64", "m/s"],
        ["wf", "float64", "rad/s"],
        ["t", "float64", "s"],
        ["y", "float64", "m"],
        ["v", "float64", "m/s"],
    ];
    assert_eq!(traj, expected, "{stdout}");
    // Without a trajectory table there is no such section.
    let grid = write(dir.path(), "h.toml", GOOD);
    msd()
        .current_dir(dir.path())
        .arg(&grid)
        .arg("--dry-run")
        .assert()
        .success()
        .stdout(predicate::str::contains("trajectory").not());
}

#[test]
fn dry_run_says_what_happens_to_existing_outputs() {
    let dir = tempfile::tempdir().unwrap();
    let grid = write(
        dir.path(),
        "g.toml",
        "[parameters]\nm = 1.0\nk = 1.0\nc = 0.1\n[trajectory]\nt = [0.0, 1.0]\n",
    );
    let dry = |overwrite: bool| {
        let mut cmd = msd();
        cmd.current_dir(dir.path()).arg(&grid).arg("--dry-run");
        if overwrite {
            cmd.arg("--overwrite");
        }
        let out = cmd.assert().success();
        String::from_utf8(out.get_output().stdout.clone()).unwrap()
    };
    assert!(!dry(false).contains("exists"));
    let fails = "  exists: the run would fail with exit code 73 (--overwrite replaces it)";
    let replaces = "  exists: --overwrite replaces it once the new file is complete";
    // Each note follows the line of the output it is about.
    write(dir.path(), "g-trajectory.parquet", "previous");
    let stdout = dry(false);
    let after = |what: &str| {
        let lines: Vec<&str> = stdout.lines().collect();
        let i = lines.iter().position(|l| l.starts_with(what)).unwrap();
        lines.get(i + 1).copied().unwrap_or("")
    };
    assert_eq!(after("trajectory:"), fails, "{stdout}");
    assert_ne!(after("output:"), fails, "{stdout}");
    write(dir.path(), "g.parquet", "previous");
    let stdout = dry(false);
    assert_eq!(stdout.matches(fails).count(), 2, "{stdout}");
    let stdout = dry(true);
    assert_eq!(stdout.matches(replaces).count(), 2, "{stdout}");
    // The dry run wrote nothing, and the run fails as it said.
    assert_eq!(
        std::fs::read_to_string(dir.path().join("g.parquet")).unwrap(),
        "previous"
    );
    msd().current_dir(dir.path()).arg(&grid).assert().code(73);
}

#[test]
fn dry_run_aligns_columns_whatever_the_length_of_the_names() {
    // The electrical model's longest name, current_resonance_frequency, has
    // 27 characters.
    let dir = tempfile::tempdir().unwrap();
    let grid = write(
        dir.path(),
        "rlc.toml",
        "model = \"electrical\"\n[parameters]\nL = 1.0\nC = 1.0\nR = [0.5, 1.0]\n\
         f_hz = [0.1, 0.2]\n[trajectory]\nt = [0.0, 1.0]\n",
    );
    let out = msd().arg(&grid).arg("--dry-run").assert().success();
    let stdout = String::from_utf8(out.get_output().stdout.clone()).unwrap();
    let mut lines = column_lines(&stdout, "columns:");
    assert!(
        lines
            .iter()
            .any(|l| l.contains("current_resonance_frequency"))
    );
    lines.extend(column_lines(&stdout, "trajectory columns:"));
    assert!(lines.iter().any(|l| l.trim_start().starts_with("vout ")));
    // Every line's type and unit start in the same column (in characters,
    // as units such as Ω are not ASCII), two spaces after the longest. The
    // fields are two spaces apart or more; a type has single spaces
    // (`dictionary<int8, utf8>`).
    let starts = |l: &str| -> Vec<usize> {
        let chars: Vec<char> = l.chars().collect();
        (2..chars.len())
            .filter(|&i| chars[i] != ' ' && chars[i - 1] == ' ' && chars[i - 2] == ' ')
            .collect()
    };
    let first = starts(lines[0]);
    assert_eq!(first.len(), 3, "{}", lines[0]);
    for l in &lines {
        assert_eq!(starts(l), first, "{l:?} is out of line in\n{stdout}");
    }
    assert_eq!(first[1], 2 + "current_resonance_frequency".len() + 2);
}
