"""write(), sensitivity(), models() and the exceptions."""

from __future__ import annotations

import errno
import json
import subprocess
import sys
import os
from pathlib import Path

import pyarrow.parquet as pq
import pytest

import msd_sweep
from conftest import ROOT, run_cli, small_grid


def test_a_grid_error_lists_every_problem_with_line_column_and_key() -> None:
    text = "[parameters]\nm = -1.0\nk = 4.0\nwf = 1.0\nq = 3\n"
    with pytest.raises(msd_sweep.GridError) as info:
        msd_sweep.evaluate(text)
    assert isinstance(info.value, ValueError)
    errors = info.value.errors
    by_key = {e["key"]: e for e in errors}
    assert set(by_key) == {"parameters.c", "parameters.m", "parameters.q"}
    assert by_key["parameters.m"]["line"] == 2 and by_key["parameters.m"]["column"] == 5
    assert "must be > 0" in by_key["parameters.m"]["message"]
    assert by_key["parameters.q"]["line"] == 5
    assert all(set(e) == {"line", "column", "key", "message", "hint"} for e in errors)


def test_an_invalid_grid_file_names_its_path(tmp_path: Path) -> None:
    grid = tmp_path / "bad.toml"
    grid.write_text("[parameters]\nm = 1.0\nk = 0.0\nc = 0.1\nwf = 1.0\n")
    with pytest.raises(msd_sweep.GridError, match="bad.toml") as info:
        msd_sweep.evaluate(grid)
    assert [e["key"] for e in info.value.errors] == ["parameters.k"]


def test_a_missing_grid_file_is_an_os_error_with_errno(tmp_path: Path) -> None:
    missing = tmp_path / "nope.toml"
    with pytest.raises(FileNotFoundError) as info:
        msd_sweep.evaluate(missing)
    assert info.value.errno == errno.ENOENT
    assert info.value.filename == str(missing)


def test_write_runs_the_sweep_and_refuses_to_replace_without_overwrite(tmp_path: Path) -> None:
    out = tmp_path / "curves.parquet"
    summary = msd_sweep.write(small_grid(), out)
    assert summary == {
        "path": str(out),
        "rows": 104,
        "trajectory_path": None,
        "trajectory_rows": None,
        "skipped": False,
    }
    assert pq.read_table(out).equals(msd_sweep.evaluate(small_grid()))
    with pytest.raises(msd_sweep.OutputExistsError, match="overwrite=True") as info:
        msd_sweep.write(small_grid(), out)
    assert isinstance(info.value, FileExistsError)
    assert msd_sweep.write(small_grid(), out, overwrite=True)["rows"] == 104


def test_write_into_a_missing_directory_is_an_os_error(tmp_path: Path) -> None:
    out = tmp_path / "nodir" / "x.parquet"
    with pytest.raises(OSError) as info:
        msd_sweep.write(small_grid(), out)
    assert info.value.errno == errno.ENOENT
    assert "does not exist" in str(info.value)
    assert not out.exists()


def test_write_a_shard_and_a_sweep_error_carries_the_exit_code(tmp_path: Path) -> None:
    out = tmp_path / "ds"
    parts = [msd_sweep.write(small_grid(), out, shard=f"{i}/2") for i in range(2)]
    assert sum(p["rows"] for p in parts) == 104
    assert sorted(os.listdir(out)) == [
        "part-00000-of-00002.parquet",
        "part-00001-of-00002.parquet",
    ]
    again = msd_sweep.write(small_grid(), out, shard="0/2")
    assert again["skipped"] is True
    with pytest.raises(ValueError, match="is not a shard"):
        msd_sweep.write(small_grid(), out, shard="2")
    file = tmp_path / "plain"
    file.write_text("not ours")
    with pytest.raises(msd_sweep.SweepError) as info:
        msd_sweep.write(small_grid(), file, shard="0/2")
    assert info.value.exit_code == 73
    assert file.read_text() == "not ours"


def test_sensitivity_equals_the_command(tmp_path: Path) -> None:
    grid = ROOT / "sweeps" / "absorber-sensitivity.toml"
    out = tmp_path / "s.parquet"
    msd_sweep.write(grid, out)
    table = msd_sweep.sensitivity(out, columns=["peak_primary_amplification"], resamples=50, seed=3)
    done = run_cli(
        "sensitivity", str(out), "--y", "peak_primary_amplification",
        "--resamples", "50", "--seed", "3", "--json",
    )
    cli = json.loads(done.stdout)
    rows = cli["rows"]
    assert table.num_rows == len(rows) == 3
    by_param = {r["parameter"]: r for r in rows}
    for i, p in enumerate(table.column("parameter").to_pylist()):
        for measure in ["S1", "S1_conf", "ST", "ST_conf"]:
            assert table.column(measure)[i].as_py() == pytest.approx(by_param[p][measure], rel=1e-12)
    with pytest.raises(ValueError):
        msd_sweep.sensitivity(out, columns=["no_such_column"])


def test_models_list_parameters_and_columns_with_units() -> None:
    models = {m["name"]: m for m in msd_sweep.models()}
    assert list(models) == ["mechanical", "electrical", "chain", "absorber", "quarter_car"]
    mech = models["mechanical"]
    params = {p["name"]: p for p in mech["parameters"]}
    assert params["m"]["unit"] == "kg" and params["k"]["unit"] == "N/m"
    assert params["f0"]["default"] == 1.0 and params["m"]["default"] is None
    cols = {c["name"]: c for c in mech["columns"]}
    assert cols["amplitude"]["unit"] == "m" and cols["amplitude"]["type"] == "float64"
    assert cols["damping_class"]["type"].startswith("dictionary")
    assert [c["name"] for c in mech["columns"]][:2] == ["point", "m"]
    assert "wd" in cols and cols["wd"]["doc"]


FAILING = """
import os, sys
import msd_sweep
grid = "[parameters]\\nm = 1.0\\nk = { start = 1.0, stop = 4.0, num = 100 }\\nc = 0.2\\nwf = { start = 0.1, stop = 3.0, num = 1000 }\\n"
for call in (lambda: msd_sweep.evaluate(grid), lambda: msd_sweep.batches(grid).read_all()):
    try:
        call()
        print("no error")
    except Exception as e:
        print(type(e).__name__, "engine failed" in str(e))
"""


def test_a_failure_in_the_engine_is_raised_never_a_short_table() -> None:
    # The debug build's fault injection: the producer panics after 1 batch.
    env = dict(os.environ, MSD_SWEEP_TEST_PANIC_AFTER="1")
    done = subprocess.run(
        [sys.executable, "-c", FAILING], capture_output=True, text=True, env=env, check=True
    )
    lines = done.stdout.split("\n")
    assert lines[0] == "RuntimeError True", done.stdout
    assert lines[1].endswith(" True") and lines[1] != "no error", done.stdout


def test_threads_zero_is_refused_for_every_call_and_size() -> None:
    big = ROOT / "sweeps" / "tolerance-monte-carlo.toml"
    for call in (
        lambda: msd_sweep.evaluate(big, threads=0),
        lambda: msd_sweep.batches(big, threads=0),
        lambda: msd_sweep.cube(small_grid(), threads=0),
        lambda: msd_sweep.write(small_grid(), "never.parquet", threads=0),
    ):
        with pytest.raises(ValueError, match="threads=0"):
            call()
    assert not Path("never.parquet").exists()


def test_a_path_with_an_equals_sign_is_a_path(tmp_path: Path) -> None:
    d = tmp_path / "k=1"
    d.mkdir()
    grid = d / "grid.toml"
    grid.write_text(small_grid())
    assert msd_sweep.evaluate(str(grid)).num_rows == 104
    with pytest.raises(TypeError, match="list of names"):
        msd_sweep.evaluate(small_grid(), columns="wf")


def test_sensitivity_of_a_missing_file_is_file_not_found(tmp_path: Path) -> None:
    with pytest.raises(FileNotFoundError) as info:
        msd_sweep.sensitivity(tmp_path / "none.parquet")
    assert info.value.errno == errno.ENOENT
