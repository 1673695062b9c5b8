//! The real binary on good and bad grid files: exit codes, messages, files.

use std::path::Path;

use predicates::prelude::*;

const GOOD: &str =
    "[parameters]\nm = 1.0\nk = 1.0\nc = [0.0, 0.5]\nwf = { start = 0.0, stop = 2.0, num = 21 }\n";

use crate::common::msd;

use crate::common::write;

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

/// The names in `dir`, sorted.
fn names(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

/// `GOOD` with a trajectory table of two sample times.
const GOOD_TRAJECTORY: &str = "[parameters]\nm = 1.0\nk = 1.0\nc = [0.0, 0.5]\n\
                               wf = { start = 0.0, stop = 2.0, num = 21 }\n\
                               [trajectory]\nt = [0.0, 1.0]\n";

/// Runs the grid into `out` with `--overwrite` (and `extra`), expecting 73
/// with a message that names `named` and `what`, and nothing written.
fn refused(dir: &Path, grid: &Path, out: &Path, extra: &[&str], named: &str, what: &str) {
    let before = names(dir);
    let result = msd()
        .current_dir(dir)
        .arg(grid)
        .arg("-o")
        .arg(out)
        .arg("--overwrite")
        .args(extra)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&result.stderr);
    let case = format!("-o {} {extra:?}", out.display());
    assert_eq!(result.status.code(), Some(73), "{case}: {err}");
    assert!(err.contains(named), "{case}: {named:?} not in {err}");
    assert!(err.contains(what), "{case}: {what:?} not in {err}");
    assert_eq!(names(dir), before, "{case}: files changed");
}

#[test]
fn outputs_that_are_not_regular_files_are_refused_with_73() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let grid = write(d, "g.toml", GOOD_TRAJECTORY);
    std::fs::create_dir(d.join("sub")).unwrap();
    refused(d, &grid, &d.join("sub"), &[], "sub", "is a directory");
    let fifo = d.join("fifo");
    let c = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
    // SAFETY: `c` is a NUL-terminated path that outlives the call.
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
    refused(d, &grid, &fifo, &[], "fifo", "is a FIFO");
    let sock = d.join("sock");
    let _listener = std::os::unix::net::UnixListener::bind(&sock).unwrap();
    refused(d, &grid, &sock, &[], "sock", "is a socket");
    // The case of the issue, `-o /dev/null --overwrite`, on a node of our own
    // (a regression must not replace the machine's /dev/null); mknod needs root.
    // SAFETY: `geteuid` has no preconditions.
    if unsafe { libc::geteuid() } == 0 {
        let null = d.join("null");
        let c = std::ffi::CString::new(null.to_str().unwrap()).unwrap();
        // SAFETY: `c` is a NUL-terminated path that outlives the call.
        let rc = unsafe { libc::mknod(c.as_ptr(), libc::S_IFCHR | 0o666, libc::makedev(1, 3)) };
        assert_eq!(rc, 0);
        refused(d, &grid, &null, &[], "null", "is a character device");
        use std::os::unix::fs::FileTypeExt;
        assert!(
            std::fs::symlink_metadata(&null)
                .unwrap()
                .file_type()
                .is_char_device()
        );
    } else {
        println!("character device case skipped: mknod needs root");
    }
    // The trajectory table's path is checked the same way, before the
    // metrics table is written.
    let out = d.join("out.parquet");
    refused(
        d,
        &grid,
        &out,
        &["--trajectory-output", "fifo"],
        "trajectory output fifo",
        "is a FIFO",
    );
    refused(
        d,
        &grid,
        &out,
        &["--trajectory-output", "sub"],
        "trajectory output sub",
        "is a directory",
    );
}

#[test]
fn the_grid_file_is_never_an_output() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let grid = write(d, "g.toml", GOOD_TRAJECTORY);
    std::fs::hard_link(&grid, d.join("hard.toml")).unwrap();
    for out in ["g.toml", "./g.toml", "hard.toml"] {
        refused(d, &grid, Path::new(out), &[], out, "is the grid file");
    }
    refused(
        d,
        &grid,
        &d.join("g.toml"),
        &[],
        "g.toml",
        "is the grid file",
    );
    refused(
        d,
        &grid,
        Path::new("out.parquet"),
        &["--trajectory-output", "./g.toml"],
        "trajectory output ./g.toml",
        "is the grid file",
    );
    // Through the grid's own [trajectory] output, and without --overwrite.
    let own = write(
        d,
        "own.toml",
        &format!("{GOOD_TRAJECTORY}output = \"own.toml\"\n"),
    );
    msd()
        .current_dir(d)
        .arg(&own)
        .assert()
        .code(73)
        .stderr(predicate::str::contains(
            "trajectory output own.toml is the grid file",
        ));
    assert_eq!(std::fs::read_to_string(&grid).unwrap(), GOOD_TRAJECTORY);
    assert!(!d.join("own.parquet").exists());
}

/// A symbolic link is never replaced, nor written through: refused with or
/// without --overwrite, the link and the file it points to left as they were.
#[test]
fn a_symlink_output_is_refused_and_left_alone() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let grid = write(d, "g.toml", GOOD);
    let real = write(d, "real.parquet", "previous");
    std::os::unix::fs::symlink("real.parquet", d.join("link.parquet")).unwrap();
    std::os::unix::fs::symlink("g.toml", d.join("grid-link.parquet")).unwrap();
    std::os::unix::fs::symlink("nowhere.parquet", d.join("dangling.parquet")).unwrap();
    for link in ["link.parquet", "grid-link.parquet", "dangling.parquet"] {
        refused(d, &grid, Path::new(link), &[], link, "is a symbolic link");
        msd()
            .current_dir(d)
            .arg(&grid)
            .args(["-o", link])
            .assert()
            .code(73)
            .stderr(predicate::str::contains("is a symbolic link"));
    }
    assert_eq!(std::fs::read_to_string(&real).unwrap(), "previous");
    assert_eq!(std::fs::read_to_string(&grid).unwrap(), GOOD);
    assert_eq!(
        std::fs::read_link(d.join("link.parquet")).unwrap(),
        Path::new("real.parquet")
    );
    assert!(!d.join("nowhere.parquet").exists());
}

#[test]
fn trajectory_output_moves_the_trajectory_table() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::create_dir(d.join("runs")).unwrap();
    // The grid sets the trajectory's path; -o alone moves only the metrics.
    let grid = write(
        d,
        "g.toml",
        &format!("{GOOD_TRAJECTORY}output = \"grid-trajectory.parquet\"\n"),
    );
    msd()
        .current_dir(d)
        .arg(&grid)
        .args([
            "-o",
            "runs/m.parquet",
            "--trajectory-output",
            "runs/t.parquet",
        ])
        .assert()
        .success()
        .stderr(predicate::str::contains(
            "84 trajectory rows to runs/t.parquet",
        ));
    assert_eq!(names(&d.join("runs")), ["m.parquet", "t.parquet"]);
    assert_eq!(names(d), ["g.toml", "runs"]);
    let t = std::fs::read(d.join("runs/t.parquet")).unwrap();
    assert_eq!(&t[t.len() - 4..], b"PAR1");
    // Existing, it needs --overwrite like the metrics table.
    msd()
        .current_dir(d)
        .arg(&grid)
        .args([
            "-o",
            "runs/m2.parquet",
            "--trajectory-output",
            "runs/t.parquet",
        ])
        .assert()
        .code(73)
        .stderr(predicate::str::contains("runs/t.parquet already exists"));
    // The dry run shows where it would go.
    msd()
        .current_dir(d)
        .arg(&grid)
        .args(["--dry-run", "--trajectory-output", "elsewhere.parquet"])
        .assert()
        .success()
        .stdout(predicate::str::contains("to elsewhere.parquet"));
}

#[test]
fn trajectory_output_without_a_trajectory_table_is_64() {
    let dir = tempfile::tempdir().unwrap();
    let grid = write(dir.path(), "g.toml", GOOD);
    for dry in [false, true] {
        let mut cmd = msd();
        cmd.current_dir(dir.path())
            .arg(&grid)
            .args(["--trajectory-output", "t.parquet"]);
        if dry {
            cmd.arg("--dry-run");
        }
        cmd.assert().code(64).stderr(
            predicate::str::contains("trajectory output t.parquet")
                .and(predicate::str::contains("no [trajectory] table"))
                .and(predicate::str::contains("leave out --trajectory-output")),
        );
    }
    assert_eq!(names(dir.path()), ["g.toml"]);
}

#[test]
fn an_output_without_extension_gets_a_parquet_trajectory() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let grid = write(d, "g.toml", GOOD_TRAJECTORY);
    msd()
        .current_dir(d)
        .arg(&grid)
        .args(["-o", "foo"])
        .assert()
        .success();
    msd()
        .current_dir(d)
        .arg(&grid)
        .args(["-o", "bar.pq"])
        .assert()
        .success();
    assert_eq!(
        names(d),
        [
            "bar-trajectory.pq",
            "bar.pq",
            "foo",
            "foo-trajectory.parquet",
            "g.toml"
        ]
    );
}

#[test]
fn help_names_the_trajectory_output_flag() {
    msd()
        .arg("--help")
        .assert()
        .success()
        .stdout(predicate::str::contains("--trajectory-output <PATH>"));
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

#[test]
fn help_shows_the_exit_codes_and_where_the_grid_format_is() {
    let out = msd().arg("--help").assert().success();
    let help = String::from_utf8(out.get_output().stdout.clone()).unwrap();
    assert!(help.contains("Exit codes:"), "{help}");
    for (code, meaning) in [
        ("0", "success"),
        ("64", "bad command line"),
        ("65", "invalid grid file"),
        ("66", "input not found or unreadable (the grid file"),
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
    assert!(help.contains("docs/grid.md"), "{help}");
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
    // The longest name: the Hz twin of a grid given in f_hz.
    assert_eq!(first[1], 2 + "current_resonance_frequency_hz".len() + 2);
}
