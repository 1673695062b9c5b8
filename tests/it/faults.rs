//! Fault behaviour of the real binary: what is left on disk when a sweep is
//! killed with SIGKILL part-way (with and without `--overwrite`), when the
//! disk fills up, and when the target directory is read-only; and that a clean
//! run leaves nothing but its output. SPEC §3: "a file that is not complete is
//! never visible under its final name"; SPEC §4 and the README: exit 73 when
//! the output cannot be created, 74 on an I/O error while writing, with the
//! temporary file removed.
//!
//! The disk-full and read-only tests mount tmpfs file systems and so need
//! root: they are `#[ignore]`d, and `scripts/test` runs them as root with
//! `--ignored`, where a failure to mount fails the test.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

use bytes::Bytes;
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;

/// A small, complete sweep: 2 × 21 = 42 rows.
const SMALL: &str =
    "[parameters]\nm = 1.0\nk = 1.0\nc = [0.0, 0.5]\nwf = { start = 0.0, stop = 2.0, num = 21 }\n";
const SMALL_ROWS: i64 = 42;

/// A sweep of 6 M rows: several seconds in a debug build (about 1 M rows/s
/// on an idle machine), so there is time to kill it part-way. Row groups of
/// 256 Ki rows make the temporary file grow in ~9 MB steps, so the size-based
/// kill points below land at different stages of the write.
const LONG: &str = "[parameters]\n\
                    m = { start = 0.5, stop = 2.0, num = 10 }\n\
                    k = { start = 0.5, stop = 2.0, num = 10 }\n\
                    c = { start = 0.0, stop = 3.0, num = 30 }\n\
                    wf = { start = 0.0, stop = 4.0, num = 2000 }\n\
                    [output]\nrow_group_rows = 262144\n";

/// Larger than the 2 MiB tmpfs of the disk-full tests (about 7 MB of Parquet),
/// yet fast to fail.
const MEDIUM: &str = "[parameters]\nm = 1.0\nk = 1.0\n\
                      c = { start = 0.0, stop = 3.0, num = 20 }\n\
                      wf = { start = 0.0, stop = 4.0, num = 10000 }\n";

/// Generous: CI machines have two cores and may be running other test
/// binaries' builds at the same time.
const TIMEOUT: Duration = Duration::from_secs(180);

use crate::common::bin_path as bin;

/// Writes `text` as `g.toml` in a directory of its own, so that the output
/// directories under test hold only what the binary writes.
fn grid_file(text: &str) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("g.toml");
    std::fs::write(&path, text).unwrap();
    (dir, path)
}

/// Runs the binary to completion with stdin closed.
fn run(grid: &Path, out: &Path, extra: &[&str]) -> Output {
    Command::new(bin())
        .arg(grid)
        .arg("-o")
        .arg(out)
        .args(extra)
        .stdin(Stdio::null())
        .output()
        .unwrap()
}

/// The names in `dir`, sorted.
fn entries(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

/// The hidden temporary name the README documents: `.NAME.PID.tmp`.
fn temp_name(out: &Path, pid: u32) -> String {
    format!(".{}.{pid}.tmp", out.file_name().unwrap().to_string_lossy())
}

/// Number of rows of a Parquet file, read through the Arrow reader so that a
/// truncated or corrupt file fails here.
fn parquet_rows(bytes: Vec<u8>) -> i64 {
    let builder = ParquetRecordBatchReaderBuilder::try_new(Bytes::from(bytes))
        .expect("the file is valid Parquet");
    let rows = builder.metadata().file_metadata().num_rows();
    let read: usize = builder
        .build()
        .unwrap()
        .map(|b| b.expect("every batch decodes").num_rows())
        .sum();
    assert_eq!(read as i64, rows, "footer and data disagree");
    rows
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// A deterministic jitter source (splitmix64), so kill points vary between
/// the cases of one run but a failure can be replayed with `MSD_FAULT_SEED`.
struct Jitter(u64);

impl Jitter {
    fn from_env() -> Self {
        let seed = std::env::var("MSD_FAULT_SEED")
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(0x5eed_1234_u64);
        eprintln!("kill-point jitter seed: {seed} (set MSD_FAULT_SEED to replay)");
        Jitter(seed)
    }

    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    fn millis(&mut self, max: u64) -> Duration {
        Duration::from_millis(self.next() % (max + 1))
    }
}

/// A spawned sweep, killed and reaped on drop so that a failing assertion
/// does not leave it running.
struct Running(Child);

impl Drop for Running {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// Spawns a sweep of `grid` into `out`, waits until its temporary file has
/// reached `min_bytes` (polling, so a slow machine only makes it wait longer),
/// sleeps `jitter`, and sends SIGKILL. Panics if the sweep ends on its own
/// first: the kill point was never reached, so the test would prove nothing.
fn kill_at(grid: &Path, out: &Path, extra: &[&str], min_bytes: u64, jitter: Duration) {
    kill_watching(grid, out, extra, out, min_bytes, jitter)
}

/// [`kill_at`], watching the temporary file of `watch` (a shard's part in
/// the dataset directory `out`).
fn kill_watching(
    grid: &Path,
    out: &Path,
    extra: &[&str],
    watch: &Path,
    min_bytes: u64,
    jitter: Duration,
) {
    let child = Command::new(bin())
        .arg(grid)
        .arg("-o")
        .arg(out)
        .args(extra)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut running = Running(child);
    let temp = watch.with_file_name(temp_name(watch, running.0.id()));
    let start = Instant::now();
    loop {
        if let Some(status) = running.0.try_wait().unwrap() {
            panic!(
                "the sweep ended ({status}) before its temp file reached {min_bytes} bytes; \
                 enlarge the LONG grid"
            );
        }
        if std::fs::metadata(&temp).is_ok_and(|m| m.len() >= min_bytes) {
            break;
        }
        assert!(
            start.elapsed() < TIMEOUT,
            "no temp file {} of {min_bytes} bytes after {TIMEOUT:?}",
            temp.display()
        );
        std::thread::sleep(Duration::from_millis(2));
    }
    std::thread::sleep(jitter);
    assert!(
        running.0.try_wait().unwrap().is_none(),
        "the sweep ended before the kill; enlarge the LONG grid"
    );
    // `Child::kill` sends SIGKILL: no destructor or handler in the binary runs.
    running.0.kill().unwrap();
    let status = running.0.wait().unwrap();
    assert!(!status.success(), "killed sweep reported success");
}

/// After a crash, the only thing allowed beside `keep` is the crashed run's
/// own hidden temporary file; nothing visible.
fn assert_no_visible_strays(dir: &Path, keep: &[&str]) {
    for name in entries(dir) {
        if keep.contains(&name.as_str()) {
            continue;
        }
        assert!(
            name.starts_with('.') && name.ends_with(".tmp"),
            "stray visible file {name:?} in {}",
            dir.display()
        );
    }
}

/// The kill points: when the temp file appears, after the first ~MB, and well
/// into the row groups. The byte thresholds are far below the ~200 MB output.
const KILL_POINTS: [u64; 3] = [0, 1 << 20, 24 << 20];

#[test]
fn sigkill_mid_run_leaves_nothing_under_the_final_name() {
    let (_g, grid) = grid_file(LONG);
    let mut jitter = Jitter::from_env();
    for min_bytes in KILL_POINTS {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("out.parquet");
        let delay = jitter.millis(150);
        kill_at(&grid, &out, &[], min_bytes, delay);
        assert!(
            !out.exists(),
            "killed at {min_bytes} bytes + {delay:?}: a file exists under the final name"
        );
        assert_no_visible_strays(dir.path(), &[]);
    }
}

#[test]
fn sigkill_mid_overwrite_keeps_the_previous_complete_result() {
    let (_s, small) = grid_file(SMALL);
    let (_l, long) = grid_file(LONG);
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.parquet");
    let first = run(&small, &out, &[]);
    assert!(first.status.success(), "{}", stderr(&first));
    let before = std::fs::read(&out).unwrap();
    assert_eq!(parquet_rows(before.clone()), SMALL_ROWS);

    let mut jitter = Jitter::from_env();
    for min_bytes in KILL_POINTS {
        let delay = jitter.millis(150);
        kill_at(&long, &out, &["--overwrite"], min_bytes, delay);
        let after = std::fs::read(&out).expect("the previous result is still there");
        assert!(
            after == before,
            "killed at {min_bytes} bytes + {delay:?}: the previous result changed"
        );
        assert_eq!(parquet_rows(after), SMALL_ROWS);
        assert_no_visible_strays(dir.path(), &["out.parquet"]);
    }
}

#[test]
fn clean_runs_leave_exactly_the_output_file() {
    let (_g, grid) = grid_file(SMALL);
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.parquet");
    let first = run(&grid, &out, &[]);
    assert!(first.status.success(), "{}", stderr(&first));
    assert_eq!(entries(dir.path()), ["out.parquet"]);
    assert_eq!(parquet_rows(std::fs::read(&out).unwrap()), SMALL_ROWS);

    // Replacing goes through a temp file too; it must be gone afterwards.
    let second = run(&grid, &out, &["--overwrite"]);
    assert!(second.status.success(), "{}", stderr(&second));
    assert_eq!(entries(dir.path()), ["out.parquet"]);
    assert_eq!(parquet_rows(std::fs::read(&out).unwrap()), SMALL_ROWS);
}

/// A tmpfs mounted on a fresh directory, unmounted on drop (also when the
/// test panics, so a failure does not leave mounts behind).
struct Tmpfs {
    // Dropped after the unmount in `Drop::drop`: the mount point must outlive it.
    dir: tempfile::TempDir,
}

impl Tmpfs {
    fn mount(options: &str) -> Self {
        let dir = tempfile::tempdir().unwrap();
        let status = Command::new("mount")
            .args(["-t", "tmpfs", "-o", options, "tmpfs"])
            .arg(dir.path())
            .status()
            .expect("mount can be run");
        assert!(
            status.success(),
            "mount -t tmpfs -o {options} failed ({status}); the fault tests need root"
        );
        Tmpfs { dir }
    }

    fn path(&self) -> &Path {
        self.dir.path()
    }

    fn remount(&self, options: &str) {
        let status = Command::new("mount")
            .args(["-o", &format!("remount,{options}")])
            .arg(self.path())
            .status()
            .unwrap();
        assert!(status.success(), "remount,{options} failed ({status})");
    }
}

impl Drop for Tmpfs {
    fn drop(&mut self) {
        let umount = |lazy: bool| {
            let mut cmd = Command::new("umount");
            if lazy {
                cmd.arg("-l");
            }
            cmd.arg(self.dir.path()).status().is_ok_and(|s| s.success())
        };
        if !umount(false) && !umount(true) {
            eprintln!("could not unmount {}", self.dir.path().display());
        }
    }
}

/// The message names the output path and what went wrong.
fn assert_names_path(out: &Output, path: &Path, what: &[&str]) {
    let err = stderr(out);
    assert!(
        err.contains(&path.display().to_string()),
        "stderr does not name {}: {err}",
        path.display()
    );
    assert!(
        what.iter().any(|w| err.contains(w)),
        "stderr names none of {what:?}: {err}"
    );
}

/// A full disk's message: the path, then plainly what is wrong (not the
/// parquet crate's `External: No space left on device (os error 28)`).
fn no_space(path: &Path) -> String {
    format!(
        "msd-sweep: error: error while writing {}: no space left on device\n",
        path.display()
    )
}

/// A read-only file system's message, as plainly.
fn read_only(path: &Path) -> String {
    format!(
        "msd-sweep: error: cannot create output {}: read-only file system\n",
        path.display()
    )
}

#[test]
#[ignore = "needs root: mounts tmpfs file systems (scripts/test runs it as root)"]
fn full_disk_exits_74_and_removes_the_temp_file() {
    let (_g, grid) = grid_file(MEDIUM);
    let disk = Tmpfs::mount("size=2m");
    let out = disk.path().join("out.parquet");
    // Past the free-space check, which would stop the run before it
    // writes: this is the disk filling up mid-write.
    let result = run(&grid, &out, &["--no-space-check"]);
    assert_eq!(result.status.code(), Some(74), "{}", stderr(&result));
    assert_names_path(&result, &out, &[&no_space(&out)]);
    assert_eq!(
        entries(disk.path()),
        Vec::<String>::new(),
        "files left on the full disk"
    );
}

#[test]
#[ignore = "needs root: mounts tmpfs file systems (scripts/test runs it as root)"]
fn full_disk_during_overwrite_keeps_the_previous_result() {
    let (_s, small) = grid_file(SMALL);
    let (_m, medium) = grid_file(MEDIUM);
    let disk = Tmpfs::mount("size=2m");
    let out = disk.path().join("out.parquet");
    let first = run(&small, &out, &[]);
    assert!(first.status.success(), "{}", stderr(&first));
    let before = std::fs::read(&out).unwrap();

    let result = run(&medium, &out, &["--overwrite", "--no-space-check"]);
    assert_eq!(result.status.code(), Some(74), "{}", stderr(&result));
    assert_names_path(&result, &out, &[&no_space(&out)]);
    assert_eq!(entries(disk.path()), ["out.parquet"]);
    let after = std::fs::read(&out).unwrap();
    assert!(after == before, "the previous result changed");
    assert_eq!(parquet_rows(after), SMALL_ROWS);
}

#[test]
#[ignore = "needs root: mounts tmpfs file systems (scripts/test runs it as root)"]
fn read_only_directory_exits_73_and_creates_nothing() {
    // Root ignores permission bits, so read-only is made by the file system.
    let (_g, grid) = grid_file(SMALL);
    let disk = Tmpfs::mount("ro");
    let out = disk.path().join("out.parquet");
    let result = run(&grid, &out, &[]);
    assert_eq!(result.status.code(), Some(73), "{}", stderr(&result));
    assert_names_path(&result, &out, &[&read_only(&out)]);
    assert_eq!(entries(disk.path()), Vec::<String>::new());
}

#[test]
#[ignore = "needs root: mounts tmpfs file systems (scripts/test runs it as root)"]
fn read_only_directory_with_overwrite_exits_73_and_keeps_the_file() {
    let (_g, grid) = grid_file(SMALL);
    let disk = Tmpfs::mount("size=2m");
    let out = disk.path().join("out.parquet");
    let first = run(&grid, &out, &[]);
    assert!(first.status.success(), "{}", stderr(&first));
    let before = std::fs::read(&out).unwrap();
    disk.remount("ro");

    let result = run(&grid, &out, &["--overwrite"]);
    assert_eq!(result.status.code(), Some(73), "{}", stderr(&result));
    assert_names_path(&result, &out, &[&read_only(&out)]);
    assert_eq!(entries(disk.path()), ["out.parquet"]);
    assert!(std::fs::read(&out).unwrap() == before, "the file changed");
}

/// A sweep whose metrics table is small (10 000 rows, a second or so) and
/// whose trajectory table is large (10 M rows, a minute in a debug build):
/// signals aimed at the trajectory's temporary file land in that phase.
const LONG_TRAJECTORY: &str = "[parameters]\nm = 1.0\nk = 1.0\n\
                               c = { start = 0.0, stop = 3.0, num = 100 }\n\
                               wf = { start = 0.0, stop = 4.0, num = 100 }\n\
                               [output]\nrow_group_rows = 65536\n\
                               [trajectory]\nt = { start = 0.0, stop = 10.0, num = 1000 }\n";

/// [`SMALL`] with a trajectory table of 2 × 42 rows.
const SMALL_TRAJECTORY: &str = "[parameters]\nm = 1.0\nk = 1.0\nc = [0.0, 0.5]\n\
                                wf = { start = 0.0, stop = 2.0, num = 21 }\n\
                                [trajectory]\nt = [0.0, 1.0]\n";

/// The signals that stop a sweep cleanly, their names and the exit codes
/// the README documents (128 + the signal's number).
const SIGNALS: [(libc::c_int, &str, i32); 3] = [
    (libc::SIGINT, "SIGINT", 130),
    (libc::SIGTERM, "SIGTERM", 143),
    (libc::SIGHUP, "SIGHUP", 129),
];

/// Spawns a sweep of `grid` into `out`, waits until the temporary file of
/// `watch` (the metrics output or the trajectory table) has reached
/// `min_bytes`, sleeps `jitter`, sends `signal` and returns the exit code and
/// stderr. Panics if the sweep ends first, or is killed by the signal instead
/// of exiting on it.
fn signal_at(
    grid: &Path,
    out: &Path,
    extra: &[&str],
    watch: &Path,
    min_bytes: u64,
    jitter: Duration,
    signal: libc::c_int,
) -> (Option<i32>, String) {
    let child = Command::new(bin())
        .arg(grid)
        .arg("-o")
        .arg(out)
        .args(extra)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut running = Running(child);
    let temp = watch.with_file_name(temp_name(watch, running.0.id()));
    let start = Instant::now();
    loop {
        if let Some(status) = running.0.try_wait().unwrap() {
            panic!(
                "the sweep ended ({status}) before {} reached {min_bytes} bytes",
                temp.display()
            );
        }
        if std::fs::metadata(&temp).is_ok_and(|m| m.len() >= min_bytes) {
            break;
        }
        assert!(
            start.elapsed() < TIMEOUT,
            "no temp file {} of {min_bytes} bytes after {TIMEOUT:?}",
            temp.display()
        );
        std::thread::sleep(Duration::from_millis(2));
    }
    std::thread::sleep(jitter);
    assert!(
        running.0.try_wait().unwrap().is_none(),
        "the sweep ended before the signal; enlarge its grid"
    );
    // SAFETY: sends a signal to our own child, which is not reaped yet, so
    // its PID cannot have been reused.
    let sent = unsafe { libc::kill(running.0.id() as libc::pid_t, signal) };
    assert_eq!(sent, 0);
    let status = running.0.wait().unwrap();
    let mut err = String::new();
    std::io::Read::read_to_string(running.0.stderr.as_mut().unwrap(), &mut err).unwrap();
    assert_eq!(
        std::os::unix::process::ExitStatusExt::signal(&status),
        None,
        "killed by the signal instead of exiting on it: {err}"
    );
    (status.code(), err)
}

#[test]
fn signals_mid_run_remove_the_temp_file_and_exit_128_plus_the_signal() {
    let (_g, grid) = grid_file(LONG);
    let mut jitter = Jitter::from_env();
    for (signal, name, code) in SIGNALS {
        for min_bytes in KILL_POINTS {
            let dir = tempfile::tempdir().unwrap();
            let out = dir.path().join("out.parquet");
            let delay = jitter.millis(150);
            let (got, err) = signal_at(&grid, &out, &[], &out, min_bytes, delay, signal);
            let at = format!("{name} at {min_bytes} bytes + {delay:?}");
            assert_eq!(got, Some(code), "{at}: {err}");
            assert!(err.contains(&format!("stopped by {name}")), "{at}: {err}");
            assert_eq!(
                entries(dir.path()),
                Vec::<String>::new(),
                "{at}: files left"
            );
        }
    }
}

#[test]
fn signals_mid_overwrite_keep_the_previous_complete_result() {
    let (_s, small) = grid_file(SMALL);
    let (_l, long) = grid_file(LONG);
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.parquet");
    let first = run(&small, &out, &[]);
    assert!(first.status.success(), "{}", stderr(&first));
    let before = std::fs::read(&out).unwrap();

    let mut jitter = Jitter::from_env();
    for (i, (signal, name, code)) in SIGNALS.into_iter().enumerate() {
        let min_bytes = KILL_POINTS[i % KILL_POINTS.len()];
        let delay = jitter.millis(150);
        let (got, err) = signal_at(
            &long,
            &out,
            &["--overwrite"],
            &out,
            min_bytes,
            delay,
            signal,
        );
        let at = format!("{name} at {min_bytes} bytes + {delay:?}");
        assert_eq!(got, Some(code), "{at}: {err}");
        assert_eq!(entries(dir.path()), ["out.parquet"], "{at}");
        let after = std::fs::read(&out).unwrap();
        assert!(after == before, "{at}: the previous result changed");
        assert_eq!(parquet_rows(after), SMALL_ROWS);
    }
}

/// Neither table is renamed into place before both are complete: a signal
/// while the trajectory is written leaves no new metrics table either, and
/// with `--overwrite` both previous tables unchanged.
#[test]
fn signals_in_the_trajectory_phase_leave_neither_table() {
    let (_g, grid) = grid_file(LONG_TRAJECTORY);
    let (_s, small) = grid_file(SMALL_TRAJECTORY);
    let mut jitter = Jitter::from_env();
    for (i, (signal, name, code)) in SIGNALS.into_iter().enumerate() {
        for min_bytes in [0, 1 << 20, 8 << 20] {
            let dir = tempfile::tempdir().unwrap();
            let out = dir.path().join("out.parquet");
            let traj = dir.path().join("out-trajectory.parquet");
            let overwrite = (i + min_bytes as usize) % 2 == 1;
            let mut before = None;
            if overwrite {
                let first = run(&small, &out, &[]);
                assert!(first.status.success(), "{}", stderr(&first));
                before = Some((std::fs::read(&out).unwrap(), std::fs::read(&traj).unwrap()));
            }
            let extra: &[&str] = if overwrite { &["--overwrite"] } else { &[] };
            let delay = jitter.millis(150);
            let (got, err) = signal_at(&grid, &out, extra, &traj, min_bytes, delay, signal);
            let at = format!(
                "{name} at {min_bytes} trajectory bytes + {delay:?}, overwrite {overwrite}"
            );
            assert_eq!(got, Some(code), "{at}: {err}");
            match before {
                None => assert_eq!(entries(dir.path()), Vec::<String>::new(), "{at}"),
                Some((metrics, trajectory)) => {
                    assert_eq!(
                        entries(dir.path()),
                        ["out-trajectory.parquet", "out.parquet"],
                        "{at}"
                    );
                    assert!(
                        std::fs::read(&out).unwrap() == metrics,
                        "{at}: metrics changed"
                    );
                    assert!(
                        std::fs::read(&traj).unwrap() == trajectory,
                        "{at}: trajectory changed"
                    );
                }
            }
        }
    }
}

/// The PID of a process that has exited and been reaped.
fn dead_pid() -> u32 {
    let mut child = Command::new("true").spawn().unwrap();
    let pid = child.id();
    child.wait().unwrap();
    pid
}

#[test]
fn stale_temp_files_of_dead_runs_are_removed_and_nothing_else() {
    let (_g, grid) = grid_file(SMALL_TRAJECTORY);
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.parquet");
    let traj = dir.path().join("out-trajectory.parquet");
    let (dead, locked_dead) = (dead_pid(), dead_pid());
    let alive = std::process::id();
    let put = |name: &str| {
        std::fs::write(dir.path().join(name), "partial").unwrap();
        name.to_owned()
    };
    // Ours and stale: removed.
    let stale = [put(&temp_name(&out, dead)), put(&temp_name(&traj, dead))];
    // Kept: a live PID (this test), a dead PID whose file someone holds
    // locked (a run on another machine sharing the directory), other names,
    // not our pattern, and not a regular file.
    let mut kept = vec![
        put(&temp_name(&out, alive)),
        put(&temp_name(&out, locked_dead)),
        put(&temp_name(Path::new("other.parquet"), dead)),
        put(&format!(".out.parquet.{dead}x.tmp")),
        put(&format!("out.parquet.{dead}.tmp")),
        put(&format!(".out.parquet.{dead}.tmp.bak")),
    ];
    let dir_entry = format!(".out.parquet.{}.tmp", dead_pid());
    std::fs::create_dir(dir.path().join(&dir_entry)).unwrap();
    kept.push(dir_entry);
    let lock = std::fs::File::open(dir.path().join(temp_name(&out, locked_dead))).unwrap();
    // SAFETY: `flock` on a descriptor `lock` owns.
    let rc = unsafe {
        libc::flock(
            std::os::fd::AsRawFd::as_raw_fd(&lock),
            libc::LOCK_EX | libc::LOCK_NB,
        )
    };
    assert_eq!(rc, 0);

    let result = run(&grid, &out, &[]);
    assert!(result.status.success(), "{}", stderr(&result));
    let mut expected = kept.clone();
    expected.extend([
        "out-trajectory.parquet".to_owned(),
        "out.parquet".to_owned(),
    ]);
    expected.sort();
    assert_eq!(entries(dir.path()), expected, "stale: {stale:?}");
    for name in &kept {
        let path = dir.path().join(name);
        if path.is_file() {
            assert_eq!(std::fs::read_to_string(&path).unwrap(), "partial", "{name}");
        }
    }
}

/// A shard killed with SIGKILL part-way leaves no part under its name, only
/// its hidden temporary file: `status` reports the shard missing (exit 1,
/// with the `--array=` line), and rerunning it completes the dataset, equal
/// to the single run's rows.
#[test]
fn a_shard_killed_mid_write_is_missing_until_rerun() {
    let (_g, grid) = grid_file(LONG);
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("ds");
    let shard = |i: u64| {
        let out = Command::new(bin())
            .arg(&grid)
            .args(["--shard", &format!("{i}/4"), "-o"])
            .arg(&dir)
            .stdin(Stdio::null())
            .output()
            .unwrap();
        assert!(out.status.success(), "shard {i}: {}", stderr(&out));
        stderr(&out)
    };
    let status = |code: i32| -> String {
        let out = Command::new(bin())
            .arg("status")
            .arg(&dir)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(code), "{}", stderr(&out));
        String::from_utf8(out.stdout).unwrap()
    };
    for i in [0, 1, 3] {
        shard(i);
    }
    let part = dir.join("part-00002-of-00004.parquet");
    let delay = Jitter::from_env().millis(100);
    kill_watching(&grid, &dir, &["--shard", "2/4"], &part, 4 << 20, delay);
    assert!(!part.exists(), "a killed shard left a part under its name");
    assert_no_visible_strays(
        &dir,
        &[
            "part-00000-of-00004.parquet",
            "part-00001-of-00004.parquet",
            "part-00003-of-00004.parquet",
        ],
    );
    let text = status(1);
    assert!(
        text.contains("3 of 4 shards complete, 1 missing")
            && text.contains("--array=2")
            && text.contains("(shell): 2"),
        "{text}"
    );
    // Rerunning the whole array recomputes only shard 2.
    for i in 0..4 {
        let err = shard(i);
        assert_eq!(err.contains("skipped"), i != 2, "shard {i}: {err}");
    }
    let text = status(0);
    assert!(
        text.contains("4 of 4 shards complete") && text.contains("6000000 of 6000000 rows"),
        "{text}"
    );
}

/// SIGTERM, what schedulers send at a time limit or on preemption, stops a
/// shard with 143 and leaves no temporary file in the dataset directory.
#[test]
fn a_shard_stopped_by_sigterm_leaves_no_temporary_file() {
    let (_g, grid) = grid_file(LONG);
    let mut jitter = Jitter::from_env();
    for min_bytes in KILL_POINTS {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("ds");
        let part = dir.join("part-00001-of-00002.parquet");
        let delay = jitter.millis(150);
        let (code, err) = signal_at(
            &grid,
            &dir,
            &["--shard", "1/2"],
            &part,
            min_bytes,
            delay,
            libc::SIGTERM,
        );
        let at = format!("SIGTERM at {min_bytes} bytes + {delay:?}");
        assert_eq!(code, Some(143), "{at}: {err}");
        assert_eq!(entries(&dir), Vec::<String>::new(), "{at}: files left");
    }
}
