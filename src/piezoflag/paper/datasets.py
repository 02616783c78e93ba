"""Figure datasets: the parallel map that computes their runs, their variables and
their self-describing attributes (parameters, resolution, conventions, version)."""

from __future__ import annotations

import json
import multiprocessing as mp
import os
import time
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from typing import Any

import numpy as np

from piezoflag._version import __version__
from piezoflag.analysis.limit_cycle import CONVENTIONS
from piezoflag.paper.constants import Resolution

__all__ = ["RECORD_KEYS", "dataset_attrs", "import_xarray", "pmap", "records_to_vars"]


def pmap(
    fn: Callable[..., Any], tasks: list[tuple[Any, ...]], jobs: int | None
) -> list[Any]:
    """Run ``fn(*task)`` for every task, in worker processes when useful."""
    n = jobs if jobs is not None else (os.cpu_count() or 1)
    n = min(n, len(tasks))
    if n <= 1:
        return [fn(*t) for t in tasks]
    ctx = mp.get_context("fork") if "fork" in mp.get_all_start_methods() else None
    with ProcessPoolExecutor(max_workers=n, mp_context=ctx) as pool:
        futs = [pool.submit(fn, *t) for t in tasks]
        return [f.result() for f in futs]


def dataset_attrs(
    name: str, title: str, res: Resolution, params: dict[str, Any], t0: float
) -> dict[str, Any]:
    return {
        "figure": name,
        "title": title,
        "source": "Pineirua, Michelin, Vasic & Doare, Smart Mater. Struct. 25 "
        "085004 (2016) [SSHI16]",
        "resolution": json.dumps(res.to_dict()),
        "parameters": json.dumps(params),
        "conventions": json.dumps(CONVENTIONS),
        "piezoflag_version": __version__,
        "compute_seconds": round(time.perf_counter() - t0, 2),
        "validity_note": "valid=0 marks runs beyond the cubic model's range "
        "(tip slope > 0.8 or A > 1), blow-ups and non-fluttering runs",
    }


def records_to_vars(
    recs: list[list[dict[str, float]]], dims: tuple[str, str], keys: Sequence[str]
) -> dict[str, Any]:
    return {k: (dims, np.array([[r[k] for r in row] for row in recs])) for k in keys}


RECORD_KEYS = (
    "efficiency",
    "amplitude",
    "frequency",
    "power",
    "switch_loss",
    "tip_slope_max",
    "hf_theta",
    "hf_theta_dot",
    "valid",
    "saturated",
    "blew_up",
)


def import_xarray() -> Any:
    import xarray as xr

    return xr
