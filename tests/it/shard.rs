//! Sharded sweeps: the parts of any shard count are the single run's rows,
//! byte-identical for any thread count and any scheduler convention; a
//! complete part is skipped, another grid's refused, a truncated one
//! replaced; bad shard specs are usage errors.

use std::collections::HashMap;

use crate::common::columns;
use std::fs::File;
use std::path::{Path, PathBuf};

use arrow_array::RecordBatch;
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use parquet::file::reader::{FileReader, SerializedFileReader};

const GRID: &str = "[parameters]\nm = [1.0, 2.0, 3.0]\nk = [1.0, 4.0]\nc = [0.0, 0.3, 2.5]\n\
                    wf = { start = 0.0, stop = 3.0, num = 37 }\n[output]\nrow_group_rows = 50\n";

use crate::common::msd as bin;

fn read(path: &Path) -> Vec<RecordBatch> {
    let b = ParquetRecordBatchReaderBuilder::try_new(File::open(path).unwrap()).unwrap();
    b.build().unwrap().map(|b| b.unwrap()).collect()
}

fn write_grid(dir: &Path) -> PathBuf {
    let g = dir.join("g.toml");
    std::fs::write(&g, GRID).unwrap();
    g
}

fn parts(dir: &Path) -> Vec<PathBuf> {
    let mut p: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "parquet"))
        .collect();
    p.sort();
    p
}

#[test]
fn the_union_of_the_shards_is_the_single_run() {
    let tmp = tempfile::tempdir().unwrap();
    let grid = write_grid(tmp.path());
    let single = tmp.path().join("single.parquet");
    bin().arg(&grid).arg("-o").arg(&single).assert().success();
    let whole = columns(&read(&single));
    let rows = 3 * 2 * 3 * 37;
    // 7 shards of 666 rows are uneven; 40 are more than the 18 systems.
    for n in [1u64, 3, 7, 40] {
        let dir = tmp.path().join(format!("ds{n}"));
        for i in 0..n {
            bin()
                .arg(&grid)
                .args(["--shard", &format!("{i}/{n}"), "-o"])
                .arg(&dir)
                .assert()
                .success();
        }
        let files = parts(&dir);
        assert_eq!(files.len() as u64, n);
        let mut batches = Vec::new();
        let mut next = 0u64;
        for (i, f) in files.iter().enumerate() {
            assert_eq!(
                f.file_name().unwrap().to_str().unwrap(),
                format!("part-{i:05}-of-{n:05}.parquet")
            );
            // The footer says which shard and which points.
            let reader = SerializedFileReader::new(File::open(f).unwrap()).unwrap();
            let kv: HashMap<String, String> = reader
                .metadata()
                .file_metadata()
                .key_value_metadata()
                .unwrap()
                .iter()
                .map(|k| (k.key.clone(), k.value.clone().unwrap_or_default()))
                .collect();
            assert_eq!(kv["msd-sweep.shard_index"], i.to_string());
            assert_eq!(kv["msd-sweep.shard_count"], n.to_string());
            assert_eq!(kv["msd-sweep.point_start"], next.to_string());
            let end: u64 = kv["msd-sweep.point_end"].parse().unwrap();
            assert_eq!(end, (i as u64 + 1) * rows / n);
            assert_eq!(kv["msd-sweep.grid"], GRID);
            assert_eq!(
                reader.metadata().file_metadata().num_rows() as u64,
                end - next
            );
            next = end;
            batches.extend(read(f));
        }
        assert_eq!(next, rows);
        assert_eq!(columns(&batches), whole, "{n} shards");
    }
}

#[test]
fn a_shard_is_the_same_bytes_for_any_threads_and_scheduler() {
    let tmp = tempfile::tempdir().unwrap();
    let grid = write_grid(tmp.path());
    let run = |name: &str, args: &[&str], env: &[(&str, &str)]| -> Vec<u8> {
        let dir = tmp.path().join(name);
        let mut cmd = bin();
        cmd.arg(&grid).args(args).arg("-o").arg(&dir);
        for v in [
            "SLURM_ARRAY_TASK_ID",
            "SLURM_ARRAY_TASK_MIN",
            "SLURM_ARRAY_TASK_MAX",
            "SLURM_ARRAY_TASK_COUNT",
            "JOB_COMPLETION_INDEX",
            "AWS_BATCH_JOB_ARRAY_INDEX",
        ] {
            cmd.env_remove(v);
        }
        cmd.envs(env.iter().copied()).assert().success();
        let files = parts(&dir);
        assert_eq!(files.len(), 1, "{name}");
        assert_eq!(
            files[0].file_name().unwrap(),
            "part-00002-of-00005.parquet",
            "{name}"
        );
        std::fs::read(&files[0]).unwrap()
    };
    let reference = run("plain", &["--shard", "2/5", "--threads", "1"], &[]);
    assert_eq!(
        run("threads", &["--shard", "2/5", "--threads", "2"], &[]),
        reference
    );
    let slurm = [
        ("SLURM_ARRAY_TASK_ID", "7"),
        ("SLURM_ARRAY_TASK_MIN", "5"),
        ("SLURM_ARRAY_TASK_MAX", "9"),
        ("SLURM_ARRAY_TASK_COUNT", "5"),
    ];
    assert_eq!(run("slurm", &["--shard", "auto"], &slurm), reference);
    let k8s = [("JOB_COMPLETION_INDEX", "2")];
    assert_eq!(
        run("k8s", &["--shard", "auto", "--shards", "5"], &k8s),
        reference
    );
    let aws = [("AWS_BATCH_JOB_ARRAY_INDEX", "2")];
    assert_eq!(
        run("aws", &["--shard", "auto", "--shards", "5"], &aws),
        reference
    );
}

#[test]
fn complete_parts_are_skipped_foreign_ones_refused_and_truncated_ones_replaced() {
    let tmp = tempfile::tempdir().unwrap();
    let grid = write_grid(tmp.path());
    let dir = tmp.path().join("ds");
    let shard = |extra: &[&str]| {
        let mut c = bin();
        c.arg(&grid)
            .args(["--shard", "1/3", "-o"])
            .arg(&dir)
            .args(extra);
        c.assert()
    };
    shard(&[]).success();
    let part = dir.join("part-00001-of-00003.parquet");
    let bytes = std::fs::read(&part).unwrap();
    let modified = std::fs::metadata(&part).unwrap().modified().unwrap();
    // A rerun is skipped, with a message, and leaves the part as it was.
    let out = shard(&[]).success();
    let err = String::from_utf8(out.get_output().stderr.clone()).unwrap();
    assert!(
        err.contains("already complete") && err.contains("skipped"),
        "{err}"
    );
    assert_eq!(std::fs::read(&part).unwrap(), bytes);
    assert_eq!(
        std::fs::metadata(&part).unwrap().modified().unwrap(),
        modified
    );
    // A truncated part (no footer) is replaced by the complete one.
    std::fs::write(&part, &bytes[..bytes.len() / 2]).unwrap();
    shard(&[]).success();
    assert_eq!(std::fs::read(&part).unwrap(), bytes);
    // A part of another grid is refused with 73, and replaced with --overwrite.
    let other = tmp.path().join("other.toml");
    std::fs::write(
        &other,
        GRID.replace("c = [0.0, 0.3, 2.5]", "c = [0.0, 0.3, 2.6]"),
    )
    .unwrap();
    let out = bin()
        .arg(&other)
        .args(["--shard", "1/3", "-o"])
        .arg(&dir)
        .assert()
        .code(73);
    let err = String::from_utf8(out.get_output().stderr.clone()).unwrap();
    assert!(
        err.contains("part of another sweep") && err.contains("--overwrite"),
        "{err}"
    );
    assert_eq!(std::fs::read(&part).unwrap(), bytes);
    bin()
        .arg(&other)
        .args(["--shard", "1/3", "--overwrite", "-o"])
        .arg(&dir)
        .assert()
        .success();
    assert_ne!(std::fs::read(&part).unwrap(), bytes);
    // No temporary file is left behind.
    let names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, ["part-00001-of-00003.parquet"]);
}

#[test]
fn bad_shard_specs_are_usage_errors() {
    let tmp = tempfile::tempdir().unwrap();
    let grid = write_grid(tmp.path());
    let dir = tmp.path().join("ds");
    for spec in ["3/3", "0/0", "x/3", "3", "1/2/3", "-1/2"] {
        let out = bin()
            .arg(&grid)
            .arg(format!("--shard={spec}"))
            .arg("-o")
            .arg(&dir)
            .env_remove("SLURM_ARRAY_TASK_ID")
            .assert()
            .code(64);
        let err = String::from_utf8(out.get_output().stderr.clone()).unwrap();
        assert!(err.contains("--shard"), "{spec}: {err}");
    }
    // A Slurm array with a step: refused, with the --array line to use.
    let out = bin()
        .arg(&grid)
        .args(["--shard", "auto", "-o"])
        .arg(&dir)
        .envs([
            ("SLURM_ARRAY_TASK_ID", "4"),
            ("SLURM_ARRAY_TASK_MIN", "0"),
            ("SLURM_ARRAY_TASK_MAX", "14"),
            ("SLURM_ARRAY_TASK_COUNT", "8"),
        ])
        .assert()
        .code(64);
    let err = String::from_utf8(out.get_output().stderr.clone()).unwrap();
    assert!(err.contains("--array=0-7"), "{err}");
    // No scheduler variable at all.
    let out = bin()
        .arg(&grid)
        .args(["--shard", "auto", "--shards", "4", "-o"])
        .arg(&dir)
        .env_remove("SLURM_ARRAY_TASK_ID")
        .env_remove("JOB_COMPLETION_INDEX")
        .env_remove("AWS_BATCH_JOB_ARRAY_INDEX")
        .assert()
        .code(64);
    let err = String::from_utf8(out.get_output().stderr.clone()).unwrap();
    assert!(err.contains("JOB_COMPLETION_INDEX"), "{err}");
    // --max-rows counts a shard's rows.
    bin()
        .arg(&grid)
        .args(["--shard", "0/2", "--max-rows", "300", "-o"])
        .arg(&dir)
        .assert()
        .code(64);
    bin()
        .arg(&grid)
        .args(["--shard", "0/4", "--max-rows", "300", "-o"])
        .arg(&dir)
        .assert()
        .success();
    assert!(
        !tmp.path()
            .join("ds")
            .join("part-00000-of-00002.parquet")
            .exists()
    );
}

/// `msd-sweep status DIR`: complete, missing and stale shards, the rows, the
/// `--array=` line to resubmit; exit 0 only when complete.
#[test]
fn status_reports_missing_and_stale_shards_until_the_dataset_is_complete() {
    let tmp = tempfile::tempdir().unwrap();
    let grid = write_grid(tmp.path());
    let dir = tmp.path().join("ds");
    let shard = |i: u64| {
        bin()
            .arg(&grid)
            .args(["--shard", &format!("{i}/8"), "-o"])
            .arg(&dir)
            .assert()
            .success();
    };
    let status = |code: i32| -> String {
        let out = bin().arg("status").arg(&dir).assert().code(code);
        String::from_utf8(out.get_output().stdout.clone()).unwrap()
    };
    for i in [0, 2, 3, 4, 7] {
        shard(i);
    }
    let text = status(1);
    assert!(
        text.contains("5 of 8 shards complete, 3 missing, 0 stale"),
        "{text}"
    );
    assert!(
        text.contains("--array=1,5-6") && text.contains("(shell): 1 5 6"),
        "{text}"
    );
    // A part cut short is stale, and its shard missing.
    let part = dir.join("part-00003-of-00008.parquet");
    let bytes = std::fs::read(&part).unwrap();
    std::fs::write(&part, &bytes[..100]).unwrap();
    let text = status(1);
    assert!(
        text.contains("1 stale") && text.contains("--array=1,3,5-6"),
        "{text}"
    );
    for i in [1, 3, 5, 6] {
        shard(i);
    }
    let text = status(0);
    assert!(
        text.contains("8 of 8 shards complete") && text.contains("666 of 666 rows"),
        "{text}"
    );
    // Not a dataset: 66.
    bin()
        .arg("status")
        .arg(tmp.path().join("none"))
        .assert()
        .code(66);
}

/// A grid with a trajectory table: each shard writes its points' rows of the
/// trajectory into `DIR-trajectory/`, and their union is the single run's
/// trajectory table; `status DIR` checks both directories.
#[test]
fn trajectory_tables_shard_into_their_own_directory() {
    let tmp = tempfile::tempdir().unwrap();
    let text = "[parameters]\nm = 1.0\nk = [1.0, 4.0]\nc = [0.0, 0.3, 2.5]\n\
                wf = [0.0, 0.9]\ny0 = 0.1\n[trajectory]\nt = { start = 0.0, stop = 5.0, num = 11 }\n";
    let grid = tmp.path().join("t.toml");
    std::fs::write(&grid, text).unwrap();
    let single = tmp.path().join("single.parquet");
    bin().arg(&grid).arg("-o").arg(&single).assert().success();
    let whole = columns(&read(&tmp.path().join("single-trajectory.parquet")));
    let dir = tmp.path().join("ds");
    // 12 points in 5 shards: 2 or 3 points, 22 or 33 trajectory rows each.
    for i in 0..5 {
        bin()
            .arg(&grid)
            .args(["--shard", &format!("{i}/5"), "-o"])
            .arg(&dir)
            .assert()
            .success();
    }
    let tdir = tmp.path().join("ds-trajectory");
    let files = parts(&tdir);
    assert_eq!(files.len(), 5);
    let batches: Vec<RecordBatch> = files.iter().flat_map(|f| read(f)).collect();
    assert_eq!(columns(&batches), whole);
    let out = bin().arg("status").arg(&dir).assert().code(0);
    let text = String::from_utf8(out.get_output().stdout.clone()).unwrap();
    assert!(
        text.contains("metrics: 5 of 5 shards complete") && text.contains("12 of 12 rows"),
        "{text}"
    );
    assert!(
        text.contains("trajectory: 5 of 5 shards complete") && text.contains("132 of 132 rows"),
        "{text}"
    );
    // A shard whose trajectory part is gone is recomputed, not skipped.
    std::fs::remove_file(tdir.join("part-00003-of-00005.parquet")).unwrap();
    bin().arg("status").arg(&dir).assert().code(1);
    let out = bin()
        .arg(&grid)
        .args(["--shard", "3/5", "-o"])
        .arg(&dir)
        .assert()
        .success();
    let err = String::from_utf8(out.get_output().stderr.clone()).unwrap();
    assert!(
        err.contains("trajectory rows") && !err.contains("skipped"),
        "{err}"
    );
    bin().arg("status").arg(&dir).assert().code(0);
    assert_eq!(
        columns(
            &parts(&tdir)
                .iter()
                .flat_map(|f| read(f))
                .collect::<Vec<_>>()
        ),
        whole
    );
}

/// `status` writes `_SUCCESS` once the dataset is complete (grid hash,
/// version, shards, rows, each part's size and checksum), verifies it on
/// later calls (a byte changed inside a part, footer intact, is caught and
/// the shard counted missing), leaves another tool's `_SUCCESS` alone, and
/// says the same as JSON with `--json`.
#[test]
fn status_writes_and_verifies_the_success_manifest() {
    let tmp = tempfile::tempdir().unwrap();
    let grid = write_grid(tmp.path());
    let dir = tmp.path().join("ds");
    for i in 0..3 {
        bin()
            .arg(&grid)
            .args(["--shard", &format!("{i}/3"), "-o"])
            .arg(&dir)
            .assert()
            .success();
    }
    let status = |code: i32, json: bool| -> String {
        let mut cmd = bin();
        cmd.arg("status").arg(&dir);
        if json {
            cmd.arg("--json");
        }
        let out = cmd.assert().code(code);
        String::from_utf8(out.get_output().stdout.clone()).unwrap()
    };
    let success = dir.join("_SUCCESS");
    assert!(!success.exists());
    let text = status(0, false);
    assert!(text.contains("wrote"), "{text}");
    let m: serde_json::Value = serde_json::from_slice(&std::fs::read(&success).unwrap()).unwrap();
    assert_eq!(m["format"], "msd-sweep dataset 1");
    assert_eq!(m["shards"], 3);
    assert_eq!(m["rows"], 666);
    assert_eq!(m["version"], env!("CARGO_PKG_VERSION"));
    let listed = m["parts"].as_array().unwrap();
    assert_eq!(listed.len(), 3);
    for (i, (e, f)) in listed.iter().zip(parts(&dir)).enumerate() {
        assert_eq!(e["index"], i as u64);
        assert_eq!(e["name"], f.file_name().unwrap().to_str().unwrap());
        assert_eq!(e["bytes"], std::fs::metadata(&f).unwrap().len());
        assert_eq!(e["rows"], [222, 222, 222][i]);
        assert_eq!(e["xxh64"].as_str().unwrap().len(), 16);
    }
    let written = std::fs::read(&success).unwrap();
    assert!(status(0, false).contains("verified"));
    assert_eq!(std::fs::read(&success).unwrap(), written, "rewritten");
    // The readers' view: `_`-prefixed files are not data.
    assert_eq!(parts(&dir).len(), 3);

    // One byte in the middle of part 1 changes: its footer still reads.
    let part = dir.join("part-00001-of-00003.parquet");
    let good = std::fs::read(&part).unwrap();
    let mut bad = good.clone();
    bad[good.len() / 3] ^= 0x40;
    std::fs::write(&part, &bad).unwrap();
    let text = status(1, false);
    assert!(
        text.contains("2 of 3 shards complete, 1 missing")
            && text.contains("part-00001-of-00003.parquet")
            && text.contains("--array=1"),
        "{text}"
    );
    let report: serde_json::Value = serde_json::from_str(&status(1, true)).unwrap();
    assert_eq!(report["complete"], false);
    assert_eq!(report["missing"], serde_json::json!([1]));
    assert_eq!(report["missing_array"], "1");
    assert_eq!(report["shards"], 3);
    assert_eq!(
        report["tables"][0]["success"]["mismatch"],
        serde_json::json!(["part-00001-of-00003.parquet"])
    );
    // The manifest is kept, so the part cannot pass for complete later.
    assert_eq!(std::fs::read(&success).unwrap(), written);
    std::fs::write(&part, &good).unwrap();
    let report: serde_json::Value = serde_json::from_str(&status(0, true)).unwrap();
    assert_eq!(report["complete"], true);
    assert_eq!(report["tables"][0]["rows_present"], 666);
    assert_eq!(report["tables"][0]["success"], "verified");

    // Another tool's _SUCCESS (Spark writes an empty one) is not replaced.
    std::fs::write(&success, "").unwrap();
    let text = status(0, false);
    assert!(text.contains("not an msd-sweep manifest"), "{text}");
    assert_eq!(std::fs::read(&success).unwrap(), b"");
    // Bad usage: 64.
    bin()
        .args(["status", "--bogus"])
        .arg(&dir)
        .assert()
        .code(64);
}

/// The container commands of the Kubernetes and AWS Batch deployment files,
/// run here with the index variable each scheduler sets, write the parts
/// `--shard I/N` writes, byte for byte; and their failure policies fail the
/// job on the exit codes no retry can fix and retry I/O errors.
#[test]
fn the_deployment_files_commands_write_the_shards() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("deploy");
    let yaml = std::fs::read_to_string(root.join("kubernetes/indexed-job.yaml")).unwrap();
    // The command is a flow sequence of quoted strings: JSON.
    let line = yaml
        .lines()
        .find_map(|l| l.trim().strip_prefix("command: "))
        .expect("a command line");
    let k8s: Vec<String> = serde_json::from_str(line).unwrap();
    let completions: u64 = yaml
        .lines()
        .find_map(|l| l.trim().strip_prefix("completions: "))
        .unwrap()
        .parse()
        .unwrap();
    assert!(yaml.contains("completionMode: Indexed"));
    assert!(yaml.contains("restartPolicy: Never"));
    let fail_job = yaml
        .lines()
        .find_map(|l| l.trim().strip_prefix("values: "))
        .unwrap();
    let codes: Vec<u64> = serde_json::from_str(fail_job).unwrap();
    for c in [64, 65] {
        assert!(codes.contains(&c), "{c} must fail the job");
    }
    assert!(!codes.contains(&74), "74 (I/O) is retried");
    let aws: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(root.join("aws-batch/job-definition.json")).unwrap(),
    )
    .unwrap();
    let aws_cmd: Vec<String> =
        serde_json::from_value(aws["containerProperties"]["command"].clone()).unwrap();
    let exits: Vec<&str> = aws["retryStrategy"]["evaluateOnExit"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|r| r["action"] == "EXIT")
        .filter_map(|r| r["onExitCode"].as_str())
        .collect();
    assert!(exits.contains(&"64") && exits.contains(&"65") && !exits.contains(&"74"));
    let size = serde_json::from_str::<serde_json::Value>(
        &std::fs::read_to_string(root.join("aws-batch/submit-job.json")).unwrap(),
    )
    .unwrap()["arrayProperties"]["size"]
        .as_u64()
        .unwrap();

    let tmp = tempfile::tempdir().unwrap();
    let grid = write_grid(tmp.path());
    // The file's command with its grid and dataset paths made ours.
    let run = |cmd: &[String], env: (&str, String), dir: &Path| {
        assert_eq!(cmd[0], "msd-sweep");
        let mut c = bin();
        for a in &cmd[1..] {
            if a.ends_with(".toml") {
                c.arg(&grid);
            } else if a.starts_with("/data/") {
                c.arg(dir);
            } else {
                c.arg(a);
            }
        }
        for v in [
            "SLURM_ARRAY_TASK_ID",
            "SLURM_ARRAY_TASK_COUNT",
            "JOB_COMPLETION_INDEX",
        ] {
            c.env_remove(v);
        }
        c.env_remove("AWS_BATCH_JOB_ARRAY_INDEX");
        c.env(env.0, env.1).assert().success();
    };
    for (name, cmd, var, n) in [
        ("k8s", &k8s, "JOB_COMPLETION_INDEX", completions),
        ("aws", &aws_cmd, "AWS_BATCH_JOB_ARRAY_INDEX", size),
    ] {
        let dir = tmp.path().join(name);
        let plain = tmp.path().join(format!("{name}-plain"));
        for i in [0, n / 2, n - 1] {
            run(cmd, (var, i.to_string()), &dir);
            bin()
                .arg(&grid)
                .args(["--shard", &format!("{i}/{n}"), "--threads", "1", "-o"])
                .arg(&plain)
                .assert()
                .success();
            let part = format!("part-{i:05}-of-{n:05}.parquet");
            assert_eq!(
                std::fs::read(dir.join(&part)).unwrap(),
                std::fs::read(plain.join(&part)).unwrap(),
                "{name} index {i}"
            );
        }
    }
}
