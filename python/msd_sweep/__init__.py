"""Exact parameter sweeps of damped oscillators, straight into Arrow, numpy and xarray.

msd-sweep evaluates the mass-spring-damper, the series RLC circuit, chains of
masses, the tuned mass damper and the quarter car over a grid of parameters,
by exact closed forms, in parallel. This package calls the engine in-process:

- :func:`evaluate` gives the metric table as a ``pyarrow.Table``, through the
  Arrow C data interface, so ``polars.from_arrow``, DuckDB and pandas take it
  without a copy;
- :func:`batches` streams the same table in row order, in bounded memory;
- :func:`cube` gives numpy arrays shaped by the swept axes, and
  :func:`to_xarray` an ``xarray.Dataset`` of them;
- :func:`write` runs the command's sweep into Parquet files;
- :func:`sensitivity` computes Sobol' or Morris indices of a design's output;
- :func:`models` lists each model's parameters and columns.

A grid is what ``msd-sweep`` reads: a path to a grid file, TOML text, or a
``dict`` with the grid file's structure (a ``str`` with a newline is TOML;
a one-line ``str`` is a path when it names a file or has no ``=``). The
guide is docs/python.md.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Dict, Iterator, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import _native
from ._native import GridError, OutputExistsError, SweepError

if TYPE_CHECKING:
    import pyarrow
    import xarray

__all__ = [
    "Cube",
    "GridError",
    "GridLike",
    "OutputExistsError",
    "SweepError",
    "batches",
    "cube",
    "evaluate",
    "models",
    "sensitivity",
    "to_xarray",
    "write",
]

__version__: str = _native.VERSION

GridLike = Union[str, "os.PathLike[str]", Mapping[str, Any]]
"""A grid: a path to a grid file, TOML text, or a dict shaped like the file."""


def _source(grid: GridLike) -> Tuple[str, bool]:
    """The grid as (text or path, whether it is a path)."""
    if isinstance(grid, Mapping):
        return _toml(grid), False
    if isinstance(grid, os.PathLike):
        return os.fspath(grid), True
    if isinstance(grid, str):
        # A grid's TOML has lines; a one-line string is a path when it names
        # a file (even `runs/k=1/grid.toml`), and TOML when it has a `=`.
        if "\n" in grid:
            return grid, False
        if os.path.exists(grid) or "=" not in grid:
            return grid, True
        return grid, False
    raise TypeError(
        f"grid must be a path, TOML text or a dict, not {type(grid).__name__}"
    )


def _toml_string(text: str) -> str:
    """A TOML basic string: quotes, backslashes and control characters escaped."""
    out = []
    for ch in text:
        if ch in ('"', "\\"):
            out.append("\\" + ch)
        elif ord(ch) < 0x20 or ord(ch) == 0x7F:
            out.append(f"\\u{ord(ch):04x}")
        else:
            out.append(ch)
    return '"' + "".join(out) + '"'


def _toml_value(v: Any, key: str) -> str:
    if isinstance(v, np.ndarray) and v.ndim == 0:
        v = v.item()
    if isinstance(v, (bool, np.bool_)):
        return "true" if v else "false"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        f = float(v)
        if math.isnan(f):
            return "nan"
        if math.isinf(f):
            return "inf" if f > 0 else "-inf"
        return repr(f)
    if isinstance(v, str):
        return _toml_string(v)
    if isinstance(v, Mapping):
        return "{ " + ", ".join(f"{_bare(k)} = {_toml_value(x, k)}" for k, x in v.items()) + " }"
    if isinstance(v, (list, tuple, np.ndarray)):
        return "[" + ", ".join(_toml_value(x, key) for x in v) + "]"
    raise TypeError(f"grid key {key!r}: {type(v).__name__} is not a TOML value")


_BARE = set("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_-")


def _bare(key: str) -> str:
    """A key as TOML writes it: bare when it is ASCII letters, digits, _ and -."""
    if key and set(key) <= _BARE:
        return key
    return _toml_string(key)


def _toml(grid: Mapping[str, Any]) -> str:
    """A dict grid as TOML text: top-level values first, then each table."""
    lines: List[str] = []
    tables: List[Tuple[str, Mapping[str, Any]]] = []
    for key, value in grid.items():
        if isinstance(value, Mapping):
            tables.append((key, value))
        else:
            lines.append(f"{_bare(key)} = {_toml_value(value, key)}")
    for name, table in tables:
        lines.append(f"\n[{_bare(name)}]")
        for key, value in table.items():
            lines.append(f"{_bare(key)} = {_toml_value(value, key)}")
    return "\n".join(lines) + "\n"


def _columns(columns: Optional[Sequence[str]]) -> Optional[List[str]]:
    if isinstance(columns, str):
        raise TypeError(f"columns must be a list of names, not the string {columns!r}")
    return None if columns is None else list(columns)


def evaluate(
    grid: GridLike,
    *,
    columns: Optional[Sequence[str]] = None,
    threads: Optional[int] = None,
) -> "pyarrow.Table":
    """Evaluate every row of ``grid`` into a ``pyarrow.Table``.

    The table holds exactly the columns, values, nulls and metadata of the
    Parquet file ``msd-sweep`` writes (or only ``columns``, in that order).
    Its buffers are the engine's, handed over through the Arrow C data
    interface: ``polars.from_arrow(table)`` and DuckDB share them.

    The GIL is released while the engine runs, and Ctrl-C raises
    ``KeyboardInterrupt`` between chunks. ``threads`` sets the worker
    threads (default: one per core); the table is the same for any number.

    Raises :class:`GridError` for an invalid grid, ``OSError`` for a grid
    file that cannot be read, ``ValueError`` for an unknown column.
    """
    source, is_path = _source(grid)
    table: "pyarrow.Table" = _native.evaluate(source, is_path, _columns(columns), threads)
    return table


def batches(
    grid: GridLike,
    *,
    columns: Optional[Sequence[str]] = None,
    threads: Optional[int] = None,
) -> "pyarrow.RecordBatchReader":
    """Stream the metric table of ``grid`` as a ``pyarrow.RecordBatchReader``.

    Batches come in row order (32 768 rows each, 4 096 with a time-domain
    group), computed by a background thread a window ahead (two batches
    per worker thread, and two more waiting), so memory stays bounded for
    sweeps larger than RAM. Concatenated, they are :func:`evaluate`'s
    table. A failure in the engine is raised by the reader, never read as
    the end of the stream.
    """
    source, is_path = _source(grid)
    reader: "pyarrow.RecordBatchReader" = _native.batches(source, is_path, _columns(columns), threads)
    return reader


@dataclass(frozen=True)
class Cube:
    """Every metric of a sweep as a numpy array over the swept axes.

    ``axes`` maps each swept axis (more than one value), slowest first, to
    its values; every array in ``data`` has the shape of the axes' lengths.
    A null is NaN. A damping class column (``damping_class``, a chain's
    ``damping_class_r``) holds int8 codes, whose names are
    ``categories[name]`` (``names(column)`` gives them as strings): one
    byte a row, where the names would take 68.
    """

    axes: Dict[str, np.ndarray]
    data: Dict[str, np.ndarray]
    units: Dict[str, str]
    categories: Dict[str, List[str]]

    def names(self, name: str) -> np.ndarray:
        """A damping class column's values as names (numpy strings)."""
        names: np.ndarray = np.asarray(self.categories[name])[self.data[name]]
        return names

    @property
    def dims(self) -> Tuple[str, ...]:
        """The names of the axes, in the arrays' order."""
        return tuple(self.axes)

    @property
    def shape(self) -> Tuple[int, ...]:
        """The arrays' shape."""
        return tuple(len(v) for v in self.axes.values())

    def __getitem__(self, name: str) -> np.ndarray:
        return self.data[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self.data)

    def __len__(self) -> int:
        return len(self.data)


def _units() -> Dict[str, str]:
    units: Dict[str, str] = {}
    for m in models():
        for c in m["parameters"]:
            units.setdefault(c["name"], c["unit"])
        for c in m["columns"]:
            units.setdefault(c["name"], c["unit"])
    units.setdefault("f_hz", "Hz")
    return units


def cube(grid: GridLike, *, threads: Optional[int] = None, limit: Optional[int] = None) -> Cube:
    """Evaluate ``grid`` into numpy arrays shaped by its swept axes.

    The arrays own the engine's memory (no copy). The grid must fit in
    ``limit`` bytes of arrays (default 1 GiB), else ``MemoryError``: stream
    it with :func:`batches` or write it with :func:`write` instead.
    """
    source, is_path = _source(grid)
    axes, columns = _native.cube(source, is_path, threads, limit)
    data: Dict[str, np.ndarray] = dict(columns)
    categories = {
        name: list(_native.DAMPING_CLASSES) for name, a in data.items() if a.dtype == np.int8
    }
    all_units = _units()
    units = {n: all_units.get(n, "") for n in [a for a, _ in axes] + list(data)}
    return Cube(axes=dict(axes), data=data, units=units, categories=categories)


def to_xarray(grid: GridLike, *, threads: Optional[int] = None, limit: Optional[int] = None) -> "xarray.Dataset":
    """Evaluate ``grid`` into an ``xarray.Dataset``.

    Every metric is a variable over the swept axes as named coordinates,
    with its unit in ``attrs["units"]``; a damping class is int8 codes with
    CF's ``flag_values`` and ``flag_meanings``. Needs xarray, imported only
    here.
    """
    import xarray as xr

    c = cube(grid, threads=threads, limit=limit)
    coords = {
        name: xr.Variable(name, values, attrs={"units": c.units.get(name, "")})
        for name, values in c.axes.items()
    }
    data_vars = {}
    for name, array in c.data.items():
        attrs: Dict[str, Any] = {"units": c.units.get(name, "")}
        if name in c.categories:
            # CF's convention for a coded category (flag_values, flag_meanings).
            attrs = {
                "flag_values": np.arange(len(c.categories[name]), dtype=np.int8),
                "flag_meanings": " ".join(c.categories[name]),
            }
        data_vars[name] = xr.Variable(c.dims, array, attrs=attrs)
    return xr.Dataset(data_vars=data_vars, coords=coords)


def write(
    grid: GridLike,
    output: Optional[Union[str, "os.PathLike[str]"]] = None,
    *,
    overwrite: bool = False,
    threads: Optional[int] = None,
    shard: Optional[str] = None,
) -> Dict[str, Any]:
    """Run the sweep into Parquet, as ``msd-sweep GRID -o OUTPUT`` does.

    ``output`` defaults to the grid's ``output`` key, else the command's
    default name. ``shard="I/N"`` writes one part of a sharded dataset.
    Returns the summary: ``path``, ``rows``, ``trajectory_path``,
    ``trajectory_rows`` and ``skipped`` (a shard's part already complete).

    Raises :class:`OutputExistsError` when the output exists and
    ``overwrite`` is false, ``OSError`` (with ``errno``) for an I/O error,
    :class:`SweepError` (with the command's ``exit_code``) otherwise. The
    output appears only when it is complete. Ctrl-C stops the run between
    chunks and raises ``KeyboardInterrupt`` once its temporary files are
    gone; one that comes after the last chunk is too late to stop the
    commit, and is raised over a complete output.
    """
    source, is_path = _source(grid)
    out = None if output is None else os.fspath(output)
    summary: Dict[str, Any] = _native.write(source, is_path, out, overwrite, threads, shard)
    return summary


def sensitivity(
    path: Union[str, "os.PathLike[str]"],
    *,
    columns: Optional[Sequence[str]] = None,
    resamples: int = 100,
    conf: float = 0.95,
    seed: int = 0,
    fill: Optional[float] = None,
) -> "pyarrow.Table":
    """Sobol' or Morris indices of a saltelli or morris sweep's output file.

    ``path`` is a file or a dataset directory written by :func:`write` or
    the command; the method follows the design. The table is the
    ``msd-sweep sensitivity`` command's: one row per output column, grid
    point and parameter, with the indices and their bootstrap confidence
    intervals (``resamples`` resamples at level ``conf``, seeded by
    ``seed``). ``fill`` replaces nulls; without it a null is an error.
    """
    table: "pyarrow.Table" = _native.sensitivity(
        os.fspath(path), _columns(columns), resamples, conf, seed, fill
    )
    return table


def models() -> List[Dict[str, Any]]:
    """Each model: ``name``, ``summary``, ``parameters`` and ``columns``.

    A parameter has ``name``, ``unit``, ``default`` and ``doc``; a column
    ``name``, ``type``, ``unit`` and ``doc``. The chain's entry is a
    one-mass chain: a chain's columns follow its ``dofs``.
    """
    result: List[Dict[str, Any]] = _native.models()
    return result
