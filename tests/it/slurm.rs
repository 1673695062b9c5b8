//! The Slurm deployment file on a real Slurm cluster: `scripts/slurm-up`
//! starts a single-node cluster (munged, slurmctld, slurmd from Debian's
//! packages, all state in a temporary directory), and the tests submit
//! `deploy/slurm/sweep.sbatch` as an 8-task array with `sbatch --wait`:
//!
//! - the chained status job reports the dataset complete, and the dataset
//!   equals the single run;
//! - one array task cancelled mid-run with `scancel` (SIGTERM) leaves no
//!   temporary file; the resubmitted array recomputes only that shard, as the
//!   skip messages in the job logs show.
//!
//! They need root and Debian's Slurm packages, so they are `#[ignore]`d;
//! `scripts/test` installs the packages and runs them as root with
//! `--ignored`, where a cluster that does not come up fails.

use std::collections::HashMap;

use crate::common::columns;
use std::fs::File;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use arrow_array::RecordBatch;
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;

const TIMEOUT: Duration = Duration::from_secs(300);

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// A running single-node cluster in a directory of its own, stopped (by the
/// daemons' PIDs) when dropped.
struct Cluster {
    dir: tempfile::TempDir,
    conf: PathBuf,
}

impl Cluster {
    fn up(port: u16) -> Cluster {
        let dir = tempfile::tempdir().unwrap();
        let out = Command::new(root().join("scripts/slurm-up"))
            .arg(dir.path().join("slurm"))
            .env("MSD_SLURM_PORT", port.to_string())
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "slurm-up failed ({}):\n{}{}",
            out.status,
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
        let conf = dir.path().join("slurm/slurm.conf");
        Cluster { dir, conf }
    }

    /// A Slurm client command against this cluster, run in the work
    /// directory (where the job logs go).
    fn cmd(&self, program: &str) -> Command {
        let mut c = Command::new(program);
        c.env("SLURM_CONF", &self.conf)
            .env("MSD_SWEEP", assert_cmd::cargo::cargo_bin("msd-sweep"))
            .current_dir(self.work())
            .stdin(Stdio::null());
        c
    }

    fn work(&self) -> PathBuf {
        let w = self.dir.path().join("work");
        std::fs::create_dir_all(&w).unwrap();
        w
    }

    fn logs(&self) -> HashMap<String, String> {
        std::fs::read_dir(self.work())
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "out"))
            .map(|p| {
                (
                    p.file_name().unwrap().to_string_lossy().into_owned(),
                    std::fs::read_to_string(&p).unwrap(),
                )
            })
            .collect()
    }

    /// Waits until the cluster has no job left (the chained status job
    /// included).
    fn drain(&self) {
        let start = Instant::now();
        loop {
            let out = ok(self
                .cmd("squeue")
                .args(["-h", "-o", "%i %T"])
                .output()
                .unwrap());
            if out.trim().is_empty() {
                return;
            }
            assert!(start.elapsed() < TIMEOUT, "jobs still queued: {out}");
            std::thread::sleep(Duration::from_millis(200));
        }
    }
}

impl Drop for Cluster {
    fn drop(&mut self) {
        let _ = Command::new(root().join("scripts/slurm-down"))
            .arg(self.dir.path().join("slurm"))
            .status();
    }
}

fn ok(out: Output) -> String {
    assert!(
        out.status.success(),
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

fn read_dir_rows(dir: &Path) -> Vec<RecordBatch> {
    let mut parts: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| {
            p.file_name()
                .unwrap()
                .to_string_lossy()
                .starts_with("part-")
        })
        .collect();
    parts.sort();
    parts.iter().flat_map(|p| read(p)).collect()
}

fn read(path: &Path) -> Vec<RecordBatch> {
    let b = ParquetRecordBatchReaderBuilder::try_new(File::open(path).unwrap()).unwrap();
    b.build().unwrap().map(|b| b.unwrap()).collect()
}

fn single_run(grid: &Path, out: &Path) -> HashMap<String, Vec<String>> {
    let status = Command::new(assert_cmd::cargo::cargo_bin("msd-sweep"))
        .arg(grid)
        .arg("-o")
        .arg(out)
        .stdin(Stdio::null())
        .output()
        .unwrap();
    ok(status);
    columns(&read(out))
}

/// An 8-task array of the deployment file, the status job it chains, and
/// the dataset against the single run.
#[test]
#[ignore = "needs root and Slurm: a single-node cluster (scripts/test installs and runs it as root)"]
fn an_array_job_writes_the_dataset_and_its_status_job_finds_it_complete() {
    let cluster = Cluster::up(16_817);
    let work = cluster.work();
    let grid = work.join("grid.toml");
    std::fs::write(
        &grid,
        "[parameters]\nm = [1.0, 2.0]\nk = [1.0, 4.0, 9.0]\nc = [0.0, 0.2, 1.0, 5.0]\n\
         wf = { start = 0.0, stop = 4.0, num = 501 }\n[output]\nrow_group_rows = 4096\n",
    )
    .unwrap();
    let started = Instant::now();
    ok(cluster
        .cmd("sbatch")
        .args(["--wait", "--array=0-7", "--cpus-per-task=1"])
        .arg(root().join("deploy/slurm/sweep.sbatch"))
        .arg(&grid)
        .arg(work.join("ds"))
        .output()
        .unwrap());
    cluster.drain();
    println!("8-task array and status job: {:?}", started.elapsed());
    let logs = cluster.logs();
    let status_log: Vec<&String> = logs
        .iter()
        .filter(|(name, _)| name.starts_with("msd-sweep-status-"))
        .map(|(_, text)| text)
        .collect();
    assert_eq!(status_log.len(), 1, "one status job: {logs:?}");
    assert!(
        status_log[0].contains("8 of 8 shards complete, 0 missing, 0 stale; 12024 of 12024 rows")
            && status_log[0].contains("_SUCCESS"),
        "{}",
        status_log[0]
    );
    assert!(work.join("ds/_SUCCESS").exists());
    let tasks = logs
        .keys()
        .filter(|n| n.starts_with("msd-sweep-") && !n.starts_with("msd-sweep-status"))
        .count();
    assert_eq!(tasks, 8, "{logs:?}");
    let whole = single_run(&grid, &work.join("single.parquet"));
    assert_eq!(columns(&read_dir_rows(&work.join("ds"))), whole);
}

/// One task of the array cancelled while it runs: SIGTERM from `scancel`
/// removes its temporary file; the status job lists it missing with the
/// `--array=` line; the whole array resubmitted computes only that shard.
#[test]
#[ignore = "needs root and Slurm: a single-node cluster (scripts/test installs and runs it as root)"]
fn a_cancelled_task_is_the_only_one_recomputed_on_resubmit() {
    let cluster = Cluster::up(16_827);
    let work = cluster.work();
    let grid = work.join("grid.toml");
    // The transient group is slow enough (debug build) that a task of its
    // 125 000 rows runs for seconds: time to cancel it part-way.
    std::fs::write(
        &grid,
        "[parameters]\nm = [1.0, 2.0]\nk = [1.0, 4.0]\nc = { start = 0.05, stop = 3.0, num = 50 }\n\
         wf = { start = 0.1, stop = 3.0, num = 5000 }\nf0 = 1.0\n\
         [metrics]\ngroups = [\"system\", \"transient\"]\n[output]\nrow_group_rows = 8192\n",
    )
    .unwrap();
    let sbatch = |extra: &[&str]| -> String {
        let out = cluster
            .cmd("sbatch")
            .args(["--parsable", "--array=0-7", "--cpus-per-task=1"])
            .args(extra)
            .arg(root().join("deploy/slurm/sweep.sbatch"))
            .arg(&grid)
            .arg(work.join("ds"))
            .output()
            .unwrap();
        ok(out).trim().to_owned()
    };
    let job = sbatch(&[]);
    // Wait for task 3 to run and its temporary part to appear, then cancel it.
    let temp_of_3 = || {
        std::fs::read_dir(work.join("ds")).ok().and_then(|d| {
            d.flatten().find(|e| {
                let n = e.file_name().to_string_lossy().into_owned();
                n.starts_with(".part-00003-of-00008.parquet.") && n.ends_with(".tmp")
            })
        })
    };
    let start = Instant::now();
    while temp_of_3().is_none() {
        assert!(start.elapsed() < TIMEOUT, "task 3 never started writing");
        std::thread::sleep(Duration::from_millis(20));
    }
    ok(cluster
        .cmd("scancel")
        .arg(format!("{job}_3"))
        .output()
        .unwrap());
    cluster.drain();
    assert!(
        temp_of_3().is_none(),
        "the cancelled task left its temp file"
    );
    let logs = cluster.logs();
    let status = logs
        .iter()
        .find(|(n, _)| n.starts_with("msd-sweep-status-"))
        .map(|(_, t)| t.clone())
        .expect("a status job log");
    assert!(
        status.contains("7 of 8 shards complete, 1 missing") && status.contains("--array=3"),
        "{status}"
    );
    assert!(!work.join("ds/_SUCCESS").exists());
    let task3 = &logs[&format!("msd-sweep-{job}_3.out")];
    assert!(task3.contains("stopped by SIGTERM"), "{task3}");

    // Resubmit the whole array: seven skips, one shard computed.
    for name in logs.keys() {
        std::fs::remove_file(work.join(name)).unwrap();
    }
    let job2 = sbatch(&["--wait"]);
    cluster.drain();
    let logs = cluster.logs();
    for i in 0..8 {
        let log = &logs[&format!("msd-sweep-{job2}_{i}.out")];
        assert_eq!(
            log.contains("is already complete for this grid") && log.contains("skipped"),
            i != 3,
            "task {i}: {log}"
        );
    }
    let status = logs
        .iter()
        .find(|(n, _)| n.starts_with("msd-sweep-status-"))
        .map(|(_, t)| t.clone())
        .expect("a status job log");
    assert!(status.contains("8 of 8 shards complete"), "{status}");
    let whole = single_run(&grid, &work.join("single.parquet"));
    assert_eq!(columns(&read_dir_rows(&work.join("ds"))), whole);
}
