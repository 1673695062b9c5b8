//! The output as pandas, polars, pyarrow and DuckDB read it: runs
//! `tests/interop/check_outputs.py` with the Python of `MSD_INTEROP_PYTHON`
//! (a venv made by `scripts/interop-venv`, with the pinned readers of
//! `tests/interop/requirements.txt`) against the real binary. The script
//! writes its own grid, sweeps it and compares every reader's view with
//! numpy's; `tests/interop/check_salib.py` runs SALib's analysers on
//! saltelli and morris outputs against `msd-sweep sensitivity`, and
//! `tests/interop/check_random.py` the random group against scipy, and
//! `tests/interop/check_checksums.py` the page checksums against pyarrow's
//! verification. A plain
//! `cargo test` cannot assume those packages are installed, so the tests are
//! `#[ignore]`d; `scripts/test` runs them with the venv.

use std::path::Path;
use std::process::{Command, Stdio};

/// Runs `tests/interop/{script}` with the venv's python on the binary and
/// a scratch directory; returns its output once it has succeeded.
fn run_script(script: &str) -> String {
    let python = std::env::var_os("MSD_INTEROP_PYTHON")
        .expect("MSD_INTEROP_PYTHON names a python with tests/interop/requirements.txt (scripts/interop-venv prints one)");
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/interop")
        .join(script);
    let scratch = tempfile::tempdir().unwrap();
    let out = Command::new(&python)
        .arg(&path)
        .arg(assert_cmd::cargo::cargo_bin("msd-sweep"))
        .arg(scratch.path())
        .stdin(Stdio::null())
        .output()
        .unwrap_or_else(|e| panic!("cannot run {}: {e}", Path::new(&python).display()));
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success(),
        "{script} failed ({}):\n{stdout}{stderr}",
        out.status
    );
    stdout
}

#[test]
#[ignore = "needs a venv with the pinned readers: MSD_INTEROP_PYTHON (scripts/test makes one)"]
fn pandas_polars_pyarrow_and_duckdb_read_the_output() {
    println!("{}", run_script("check_outputs.py"));
}

/// SALib's `sobol.analyze` and `morris.analyze` on msd-sweep's saltelli and
/// morris outputs equal `msd-sweep sensitivity` (S1, ST, S2; μ, μ*, σ) to
/// 1e-10: `tests/interop/check_salib.py`, with the pinned SALib of the venv.
#[test]
#[ignore = "needs a venv with the pinned SALib: MSD_INTEROP_PYTHON (scripts/test makes one)"]
fn salib_agrees_with_the_sensitivity_command() {
    let stdout = run_script("check_salib.py");
    assert!(stdout.contains("SALib agrees"), "{stdout}");
}

/// The `random` group's figures equal scipy's `solve_continuous_lyapunov`
/// in coordinates of its own, for quarter cars on roads (through the
/// benchmark's peer, `benches/compare/peers/scipy_random.py`) and a forced
/// 3-mass chain, to 1e-9: `tests/interop/check_random.py`.
#[test]
#[ignore = "needs a venv with the pinned scipy: MSD_INTEROP_PYTHON (scripts/test makes one)"]
fn scipy_agrees_with_the_random_group() {
    let stdout = run_script("check_random.py");
    assert!(stdout.contains("scipy agrees"), "{stdout}");
}

/// pyarrow with `page_checksum_verification=True` reads every file of
/// `sweeps/` (both tables) as without it, and raises on each of 200 seeded
/// byte flips inside the data pages of a zstd, a snappy and an uncompressed
/// file: `tests/interop/check_checksums.py`.
#[test]
#[ignore = "needs a venv with the pinned pyarrow: MSD_INTEROP_PYTHON (scripts/test makes one)"]
fn pyarrow_verifies_every_page_checksum() {
    let stdout = run_script("check_checksums.py");
    assert!(stdout.contains("pyarrow checks every page"), "{stdout}");
}
