"""Type stubs of the native module (see msd_sweep/__init__.py for the API)."""

from typing import Any, Dict, List, Optional, Tuple

import numpy as np
import pyarrow

VERSION: str
DAMPING_CLASSES: List[str]

class GridError(ValueError):
    errors: List[Dict[str, Any]]

class OutputExistsError(FileExistsError): ...

class SweepError(RuntimeError):
    exit_code: int

def evaluate(
    source: str, is_path: bool, columns: Optional[List[str]] = ..., threads: Optional[int] = ...
) -> pyarrow.Table: ...
def batches(
    source: str, is_path: bool, columns: Optional[List[str]] = ..., threads: Optional[int] = ...
) -> pyarrow.RecordBatchReader: ...
def cube(
    source: str, is_path: bool, threads: Optional[int] = ..., limit: Optional[int] = ...
) -> Tuple[List[Tuple[str, np.ndarray]], List[Tuple[str, np.ndarray]]]: ...
def write(
    source: str,
    is_path: bool,
    output: Optional[str] = ...,
    overwrite: bool = ...,
    threads: Optional[int] = ...,
    shard: Optional[str] = ...,
) -> Dict[str, Any]: ...
def sensitivity(
    path: str,
    columns: Optional[List[str]] = ...,
    resamples: int = ...,
    conf: float = ...,
    seed: int = ...,
    fill: Optional[float] = ...,
) -> pyarrow.Table: ...
def models() -> List[Dict[str, Any]]: ...
