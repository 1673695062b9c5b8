//! The output as pandas, polars, pyarrow and DuckDB read it: runs
//! `tests/interop/check_outputs.py` with the Python of `MSD_INTEROP_PYTHON`
//! (a venv made by `scripts/interop-venv`, with the pinned readers of
//! `tests/interop/requirements.txt`) against the real binary. The script
//! writes its own grid, sweeps it and compares every reader's view with
//! numpy's. A plain `cargo test` cannot assume those packages are installed,
//! so the test is `#[ignore]`d; `scripts/test` runs it with the venv.

use std::path::Path;
use std::process::{Command, Stdio};

#[test]
#[ignore = "needs a venv with the pinned readers: MSD_INTEROP_PYTHON (scripts/test makes one)"]
fn pandas_polars_pyarrow_and_duckdb_read_the_output() {
    let python = std::env::var_os("MSD_INTEROP_PYTHON")
        .expect("MSD_INTEROP_PYTHON names a python with tests/interop/requirements.txt (scripts/interop-venv prints one)");
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/interop/check_outputs.py");
    let scratch = tempfile::tempdir().unwrap();
    let out = Command::new(&python)
        .arg(&script)
        .arg(assert_cmd::cargo::cargo_bin("msd-sweep"))
        .arg(scratch.path())
        .stdin(Stdio::null())
        .output()
        .unwrap_or_else(|e| panic!("cannot run {}: {e}", Path::new(&python).display()));
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success(),
        "check_outputs.py failed ({}):\n{stdout}{stderr}",
        out.status
    );
    println!("{stdout}");
}

/// SALib's `sobol.analyze` and `morris.analyze` on msd-sweep's saltelli and
/// morris outputs equal `msd-sweep sensitivity` (S1, ST, S2; μ, μ*, σ) to
/// 1e-10: `tests/interop/check_salib.py`, with the pinned SALib of the venv.
#[test]
#[ignore = "needs a venv with the pinned SALib: MSD_INTEROP_PYTHON (scripts/test makes one)"]
fn salib_agrees_with_the_sensitivity_command() {
    let python = std::env::var_os("MSD_INTEROP_PYTHON")
        .expect("MSD_INTEROP_PYTHON names a python with tests/interop/requirements.txt (scripts/interop-venv prints one)");
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/interop/check_salib.py");
    let scratch = tempfile::tempdir().unwrap();
    let out = Command::new(&python)
        .arg(&script)
        .arg(assert_cmd::cargo::cargo_bin("msd-sweep"))
        .arg(scratch.path())
        .stdin(Stdio::null())
        .output()
        .unwrap_or_else(|e| panic!("cannot run {}: {e}", Path::new(&python).display()));
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success(),
        "check_salib.py failed ({}):\n{stdout}{stderr}",
        out.status
    );
    assert!(stdout.contains("SALib agrees"), "{stdout}");
}
