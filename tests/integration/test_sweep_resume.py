"""A sweep killed with SIGKILL halfway, then resumed, equals an uninterrupted run.

The sweep runs as a real ``piezoflag sweep`` subprocess; it is killed once
some points are in the store. The resumed run must (i) give a dataset equal
bit for bit to an uninterrupted run (continuation inside a chain restarts from
the stored final state of the last finished point), and (ii) recompute no
finished point: every point done before the kill keeps compute_count = 1 and
run = 1, every other point is computed by run 2.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import zarr

from piezoflag.case.toml import load_case
from piezoflag.sweeps.run import sweep
from piezoflag.sweeps.store import BOOKKEEPING_VARS

CASE = """
[flag]
u_star = 14.5
m_star = 0.67
h_star = 0.3
n_modes = 6
[[pairs]]
alpha = 0.065
beta = 1.0
[solver]
dt = 0.01
t_max = 300.0
saturation_tol = 1e-4
[sweep]
beta = {logspace = [0.2, 5.0, 16]}
chain_length = 4
"""


def _cli(*args: str) -> list[str]:
    return [
        sys.executable,
        "-c",
        "import sys; from piezoflag.cli import main; sys.exit(main(sys.argv[1:]))",
        *args,
    ]


def _n_done(store: Path) -> int:
    try:
        return int(zarr.open_group(str(store), mode="r")["done"][...].sum())
    except Exception:  # not created yet
        return 0


@pytest.mark.slow
def test_sigkill_then_resume(tmp_path):
    case = tmp_path / "case.toml"
    case.write_text(CASE)
    store = tmp_path / "s.zarr"
    cmd = _cli("sweep", str(case), "--store", str(store), "--workers", "1", "--quiet")
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 120
    while _n_done(store) < 5:
        assert proc.poll() is None, proc.stderr.read().decode()
        assert time.monotonic() < deadline, "sweep made no progress"
        time.sleep(0.01)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    g = zarr.open_group(str(store), mode="r")
    done_before = g["done"][...].copy()
    n_before = int(done_before.sum())
    assert 5 <= n_before < 16, n_before  # killed halfway

    res = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    resumed = zarr.open_group(str(store), mode="r")
    count, run = resumed["compute_count"][...], resumed["run"][...]
    assert resumed["done"][...].all()
    assert (count[done_before] == 1).all() and (run[done_before] == 1).all()
    assert (run[~done_before] == 2).all()
    print(f"killed after {n_before}/16 points; resume computed {16 - n_before}")

    from piezoflag.sweeps.run import open_store

    got = open_store(store)
    ref = sweep(load_case(case), workers=1, progress=False)
    for v in ref.data_vars:
        if v in BOOKKEEPING_VARS:
            continue
        a, b = ref[v].values, got[v].values
        same = (
            np.array_equal(a, b, equal_nan=True)
            if a.dtype.kind == "f"
            else (np.array_equal(a, b))
        )
        assert same, v


@pytest.mark.slow
def test_local_pool_worker_killed_mid_sweep(tmp_path):
    """A dead pool worker breaks the pool; it is rebuilt and the sweep completes."""
    psutil = pytest.importorskip("psutil")
    case = tmp_path / "case.toml"
    case.write_text(CASE)
    store = tmp_path / "p.zarr"
    cmd = _cli("sweep", str(case), "--store", str(store), "--workers", "2", "--quiet")
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 120
    while _n_done(store) < 3:
        assert proc.poll() is None, proc.stderr.read().decode()
        assert time.monotonic() < deadline
        time.sleep(0.01)
    children = psutil.Process(proc.pid).children()
    assert children, "no pool worker found"
    os.kill(children[0].pid, signal.SIGKILL)
    _, err = proc.communicate(timeout=300)
    assert proc.returncode == 0, err.decode()
    from piezoflag.sweeps.run import open_store

    got = open_store(store)
    assert got.done.all() and (got.status == "SATURATED").all()
    ref = sweep(load_case(case), workers=1, progress=False)
    for v in ("efficiency", "amplitude", "power", "frequency"):
        assert np.array_equal(ref[v].values, got[v].values), v
