//! The command's shell: subcommands, help, exit codes, closed pipes, paths
//! and free space.

use std::path::Path;
use std::process::Stdio;

const GOOD: &str =
    "[parameters]\nm = 1.0\nk = 1.0\nc = [0.0, 0.5]\nwf = { start = 0.0, stop = 2.0, num = 21 }\n";

use crate::common::msd;

use crate::common::write;

fn stdout(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn stderr(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// Runs the binary with `args` and its stdout a pipe whose reader is gone
/// before anything is written, as `| head` is once it has its lines;
/// returns the exit code and stderr.
fn with_closed_stdout(dir: &Path, args: &[&std::ffi::OsStr]) -> (Option<i32>, String) {
    let mut child = std::process::Command::new(assert_cmd::cargo::cargo_bin("msd-sweep"))
        .current_dir(dir)
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    (out.status.code(), stderr(&out))
}

#[test]
fn a_closed_pipe_ends_json_and_dry_run_output_quietly() {
    let dir = tempfile::tempdir().unwrap();
    let grid = write(dir.path(), "g.toml", GOOD);
    msd().current_dir(dir.path()).arg(&grid).assert().success();
    msd()
        .current_dir(dir.path())
        .arg(&grid)
        .args(["--shard", "0/1", "-o", "ds"])
        .assert()
        .success();
    let cases: [&[&str]; 4] = [
        &["inspect", "g.parquet", "--json"],
        &["g.toml", "--dry-run"],
        &["status", "ds", "--json"],
        &["inspect", "g.parquet"],
    ];
    for args in cases {
        let args: Vec<&std::ffi::OsStr> = args.iter().map(std::ffi::OsStr::new).collect();
        let (code, err) = with_closed_stdout(dir.path(), &args);
        assert_eq!(code, Some(0), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
}

#[test]
fn help_is_a_subcommand_and_usage_lines_name_the_program() {
    let out = msd().arg("help").output().unwrap();
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(
        stdout(&out).contains("Usage: msd-sweep"),
        "{}",
        stdout(&out)
    );
    for sub in ["run", "plot", "inspect", "status"] {
        let out = msd().args([sub, "--help"]).output().unwrap();
        assert_eq!(out.status.code(), Some(0), "{sub}: {}", stderr(&out));
        let text = stdout(&out);
        assert!(
            text.contains(&format!("Usage: msd-sweep {sub}")),
            "{sub}: {text}"
        );
        assert!(text.contains("Exit codes:"), "{sub}: {text}");
        assert!(
            text.contains("\n  0   ") && text.contains("\n  64  "),
            "{sub}: {text}"
        );
    }
    let status = stdout(&msd().args(["status", "--help"]).output().unwrap());
    assert!(status.contains("\n  1   "), "{status}");
}

#[test]
fn main_help_lists_every_exit_code_and_names_the_models() {
    let out = msd().arg("--help").output().unwrap();
    let help = stdout(&out);
    for code in [0, 1, 64, 65, 66, 73, 74, 129, 130, 143] {
        assert!(
            help.contains(&format!("\n  {code:<3} ")),
            "exit code {code} missing from:\n{help}"
        );
    }
    for model in [
        "mechanical",
        "electrical",
        "chain",
        "absorber",
        "quarter_car",
    ] {
        assert!(help.contains(model), "{model} missing from:\n{help}");
    }
}

#[test]
fn run_is_the_default_subcommand() {
    let dir = tempfile::tempdir().unwrap();
    let grid = write(dir.path(), "g.toml", GOOD);
    msd()
        .current_dir(dir.path())
        .args([
            "run".as_ref(),
            grid.as_os_str(),
            "-o".as_ref(),
            "a.parquet".as_ref(),
        ])
        .assert()
        .success();
    msd()
        .current_dir(dir.path())
        .args([grid.as_os_str(), "-o".as_ref(), "b.parquet".as_ref()])
        .assert()
        .success();
    let a = std::fs::read(dir.path().join("a.parquet")).unwrap();
    let b = std::fs::read(dir.path().join("b.parquet")).unwrap();
    assert_eq!(a, b);
}

#[test]
fn float_encoding_is_a_value_enum() {
    let dir = tempfile::tempdir().unwrap();
    let grid = write(dir.path(), "g.toml", GOOD);
    let out = msd()
        .current_dir(dir.path())
        .arg(&grid)
        .args(["--float-encoding", "bogus"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(64));
    let err = stderr(&out);
    assert!(
        err.contains("byte_stream_split") && err.contains("plain"),
        "{err}"
    );
}

#[test]
fn a_missing_output_directory_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let grid = write(dir.path(), "g.toml", GOOD);
    let out = msd()
        .current_dir(dir.path())
        .arg(&grid)
        .args(["-o", "nodir/sub/out.parquet"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(73));
    let err = stderr(&out);
    assert!(
        err.contains("the directory nodir/sub does not exist"),
        "{err}"
    );
}

#[test]
fn plot_names_the_figure_not_its_temporary_file() {
    let dir = tempfile::tempdir().unwrap();
    let grid = write(dir.path(), "g.toml", GOOD);
    msd().current_dir(dir.path()).arg(&grid).assert().success();
    let plot = |out: &str| {
        msd()
            .current_dir(dir.path())
            .args([
                "plot",
                "g.parquet",
                "--x",
                "wf",
                "--y",
                "amplitude",
                "-o",
                out,
            ])
            .output()
            .unwrap()
    };
    let out = plot("x.jpg");
    assert_eq!(out.status.code(), Some(64));
    let err = stderr(&out);
    assert!(
        err.contains("x.jpg:") && err.contains(".svg or .png"),
        "{err}"
    );
    assert!(!err.contains(".tmp"), "{err}");
    let out = plot("nodir/x.png");
    assert_eq!(out.status.code(), Some(73));
    let err = stderr(&out);
    assert!(
        err.contains("nodir/x.png") && err.contains("the directory nodir does not exist"),
        "{err}"
    );
    assert!(!err.contains("IoError") && !err.contains(".tmp"), "{err}");
    let entries = std::fs::read_dir(dir.path()).unwrap().count();
    assert_eq!(entries, 2, "only the grid and its table");
}

#[test]
#[ignore = "needs root: writes into a directory without write permission (root ignores modes), so it runs as another user via setpriv"]
fn plot_says_when_the_directory_is_not_writable() {
    // Run by scripts/test as root, with `setpriv` dropping to nobody.
    let dir = tempfile::tempdir().unwrap();
    let grid = write(dir.path(), "g.toml", GOOD);
    msd().current_dir(dir.path()).arg(&grid).assert().success();
    let ro = dir.path().join("ro");
    std::fs::create_dir(&ro).unwrap();
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(dir.path(), std::fs::Permissions::from_mode(0o755)).unwrap();
    std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o555)).unwrap();
    let out = std::process::Command::new("setpriv")
        .args(["--reuid=65534", "--regid=65534", "--clear-groups"])
        .arg(assert_cmd::cargo::cargo_bin("msd-sweep"))
        .current_dir(dir.path())
        .args([
            "plot",
            "g.parquet",
            "--x",
            "wf",
            "--y",
            "amplitude",
            "-o",
            "ro/x.png",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(73), "{}", stderr(&out));
    let err = stderr(&out);
    assert!(
        err.contains("ro/x.png") && err.contains("the directory ro is not writable"),
        "{err}"
    );
}

/// A tmpfs of `size` mounted at a fresh directory, unmounted when dropped.
struct Tmpfs(tempfile::TempDir);

impl Tmpfs {
    fn new(size: &str) -> Tmpfs {
        let dir = tempfile::tempdir().unwrap();
        let ok = std::process::Command::new("mount")
            .args(["-t", "tmpfs", "-o", &format!("size={size}"), "tmpfs"])
            .arg(dir.path())
            .status()
            .unwrap()
            .success();
        assert!(ok, "mount tmpfs (needs root)");
        Tmpfs(dir)
    }
}

impl Drop for Tmpfs {
    fn drop(&mut self) {
        let _ = std::process::Command::new("umount")
            .arg(self.0.path())
            .status();
    }
}

#[test]
#[ignore = "needs root: mounts a 1 MiB tmpfs"]
fn a_run_larger_than_the_free_space_stops_before_it_writes() {
    let fs = Tmpfs::new("1m");
    let dir = tempfile::tempdir().unwrap();
    // About 2.6 MB of incompressible per-row floats.
    let grid = write(
        dir.path(),
        "big.toml",
        "[parameters]\nm = 1.0\nk = { start = 1.0, stop = 2.0, num = 100 }\nc = 0.3\nwf = { start = 0.1, stop = 3.0, num = 1000 }\n",
    );
    let target = fs.0.path().join("big.parquet");
    let dry = msd()
        .arg(&grid)
        .arg("-o")
        .arg(&target)
        .arg("--dry-run")
        .output()
        .unwrap();
    assert_eq!(dry.status.code(), Some(0));
    let text = stdout(&dry);
    assert!(
        text.contains("free space: ") && text.contains("exit code 73"),
        "{text}"
    );
    let out = msd().arg(&grid).arg("-o").arg(&target).output().unwrap();
    assert_eq!(out.status.code(), Some(73), "{}", stderr(&out));
    let err = stderr(&out);
    assert!(err.contains("need about") && err.contains("free"), "{err}");
    assert!(
        err.contains(" MB (estimated)") && err.contains(" MB free"),
        "{err}"
    );
    assert_eq!(
        std::fs::read_dir(fs.0.path()).unwrap().count(),
        0,
        "nothing written"
    );
    // The flag writes anyway, and the file system's own error stops it (74).
    let out = msd()
        .arg(&grid)
        .arg("-o")
        .arg(&target)
        .arg("--no-space-check")
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(74), "{}", stderr(&out));
    // A small run fits, and says so in the dry run.
    let small = write(dir.path(), "small.toml", GOOD);
    let dry = msd()
        .arg(&small)
        .arg("-o")
        .arg(&target)
        .arg("--dry-run")
        .output()
        .unwrap();
    assert!(!stdout(&dry).contains("exit code 73"), "{}", stdout(&dry));
    msd().arg(&small).arg("-o").arg(&target).assert().success();
}
