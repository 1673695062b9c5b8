"""cube() and to_xarray() against the table, reshaped."""

from __future__ import annotations

import numpy as np
import pyarrow as pa
import pytest

import msd_sweep
from conftest import ROOT, small_grid

GRIDS = [
    small_grid(),
    (ROOT / "sweeps" / "seed-resonance.toml").read_text(),
    (ROOT / "sweeps" / "shear-building.toml").read_text(),
    (ROOT / "sweeps" / "absorber-sensitivity.toml").read_text(),
]


@pytest.mark.parametrize("grid", GRIDS, ids=["small", "seed-resonance", "shear-building", "saltelli"])
def test_the_cube_is_the_table_reshaped(grid: str) -> None:
    table = msd_sweep.evaluate(grid)
    cube = msd_sweep.cube(grid)
    n = int(np.prod(cube.shape))
    assert n == table.num_rows
    for name, values in cube.axes.items():
        if name == "sample":
            continue
        col = table.column(name).to_numpy()
        stride = int(np.prod(cube.shape[cube.dims.index(name) + 1 :]))
        # the axis's values, in order, at the rows where it steps
        assert np.array_equal(col[:: stride][: len(values)], values), name
    for name, array in cube.data.items():
        assert array.shape == cube.shape, name
        col = table.column(name)
        if pa.types.is_dictionary(col.type):
            expected = np.asarray(col.to_pylist()).reshape(cube.shape)
            assert array.dtype == np.int8
            assert np.array_equal(cube.names(name), expected)
        else:
            expected = col.to_numpy(zero_copy_only=False).astype(float).reshape(cube.shape)
            np.testing.assert_array_equal(array, expected, err_msg=name)


def test_the_cubes_arrays_own_the_engines_memory() -> None:
    cube = msd_sweep.cube(small_grid())
    a = cube["amplitude"]
    assert a.flags.c_contiguous and a.flags.writeable
    # The engine's storage, owned through rust-numpy's container: a numpy
    # copy would own its data (base None) or view another ndarray.
    assert type(a.base).__name__ == "PySliceContainer"


def test_to_xarray_names_the_axes_and_carries_the_units() -> None:
    ds = msd_sweep.to_xarray(small_grid())
    cube = msd_sweep.cube(small_grid())
    assert tuple(ds["amplitude"].dims) == ("c", "wf")
    assert ds["amplitude"].attrs["units"] == "m"
    assert ds["wf"].attrs["units"] == "rad/s"
    assert ds["c"].attrs["units"] == "N·s/m"
    np.testing.assert_array_equal(ds["c"].values, [0.1, 0.4, 2.0, 4.0])
    np.testing.assert_array_equal(ds["phase"].values, cube["phase"])
    classes = ds["damping_class"]
    assert classes.attrs["flag_meanings"].split()[2] == "critically_damped"
    assert list(np.unique(classes.sel(c=4.0).values)) == [2]  # c = 2 sqrt(km)
    peak = ds["amplitude"].sel(c=0.1).max().item()
    assert peak == pytest.approx(float(np.nanmax(cube["amplitude"][0])))


def test_a_cube_over_the_memory_limit_is_a_memory_error() -> None:
    with pytest.raises(MemoryError, match="write them to Parquet"):
        msd_sweep.cube(small_grid(), limit=1000)
