//! Sharded sweeps: the parts of any shard count are the single run's rows,
//! byte-identical for any thread count and any scheduler convention; a
//! complete part is skipped, another grid's refused, a truncated one
//! replaced; bad shard specs are usage errors.

use std::collections::HashMap;
use std::fs::File;
use std::path::{Path, PathBuf};

use arrow_array::cast::AsArray;
use arrow_array::types::{Float64Type, UInt64Type};
use arrow_array::{Array, RecordBatch};
use assert_cmd::Command;
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use parquet::file::reader::{FileReader, SerializedFileReader};

const GRID: &str = "[parameters]\nm = [1.0, 2.0, 3.0]\nk = [1.0, 4.0]\nc = [0.0, 0.3, 2.5]\n\
                    wf = { start = 0.0, stop = 3.0, num = 37 }\n[output]\nrow_group_rows = 50\n";

fn bin() -> Command {
    Command::cargo_bin("msd-sweep").unwrap()
}

fn read(path: &Path) -> Vec<RecordBatch> {
    let b = ParquetRecordBatchReaderBuilder::try_new(File::open(path).unwrap()).unwrap();
    b.build().unwrap().map(|b| b.unwrap()).collect()
}

/// Every column of the batches as bits per row (u64 for `point`, f64 bits
/// for floats, the category's string for the damping class), by name.
fn columns(batches: &[RecordBatch]) -> HashMap<String, Vec<String>> {
    let mut out: HashMap<String, Vec<String>> = HashMap::new();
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
