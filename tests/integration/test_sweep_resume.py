"""A sweep killed with SIGKILL halfway, then resumed, equals an uninterrupted run.

The sweep runs as a real ``piezoflag sweep`` subprocess (the console script);
it is killed once some points are in the store. The resumed run must (i) give
a dataset equal bit for bit to an uninterrupted run (continuation inside a
chain restarts from the stored final state of the last finished point), and
(ii) recompute no finished point: every point done before the kill keeps
compute_count = 1 and run = 1, every other point is computed by run 2.
"""

from __future__ import annotations

import os
import signal
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest
import zarr

from piezoflag import load_case, open_store, sweep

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


def _n_done(store: Path) -> int:
    try:
        return int(zarr.open_group(str(store), mode="r")["done"][...].sum())
    except Exception:  # not created yet
        return 0


@pytest.mark.slow
def test_sigkill_then_resume(
    tmp_path, cli_command, cli_subprocess, assert_same_dataset
):
    case = tmp_path / "case.toml"
    case.write_text(CASE)
    store = tmp_path / "s.zarr"
    argv = ["sweep", case, "--store", store, "--workers", "1", "--quiet"]
    cmd = cli_command(argv)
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

    res = cli_subprocess(argv, timeout=300)
    assert res.code == 0, res.err
    resumed = zarr.open_group(str(store), mode="r")
    count, run = resumed["compute_count"][...], resumed["run"][...]
    assert resumed["done"][...].all()
    assert (count[done_before] == 1).all() and (run[done_before] == 1).all()
    assert (run[~done_before] == 2).all()
    print(f"killed after {n_before}/16 points; resume computed {16 - n_before}")

    got = open_store(store)
    ref = sweep(load_case(case), workers=1, progress=False)
    assert_same_dataset(ref, got)


@pytest.mark.slow
def test_local_pool_worker_killed_mid_sweep(tmp_path, cli_command):
    """A dead pool worker breaks the pool; it is rebuilt and the sweep completes."""
    psutil = pytest.importorskip("psutil")
    case = tmp_path / "case.toml"
    case.write_text(CASE)
    store = tmp_path / "p.zarr"
    cmd = cli_command(["sweep", case, "--store", store, "--workers", "2", "--quiet"])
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
    got = open_store(store)
    assert got.done.all() and (got.status == "SATURATED").all()
    ref = sweep(load_case(case), workers=1, progress=False)
    for v in ("efficiency", "amplitude", "power", "frequency"):
        assert np.array_equal(ref[v].values, got[v].values), v
