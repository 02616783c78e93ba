"""Sweeps on a real Dask cluster: same results as the local run, survive a dead worker.

A ``dask scheduler`` and two ``dask worker`` processes (no nanny, one thread
each) are started on 127.0.0.1 with free ports; ``piezoflag sweep
--scheduler`` (the console script) runs against them as a subprocess.
Results must equal those of the local (in-process) run bit for bit, because
every point is a fixed function of the sweep description (chains do not
depend on the workers).
Killing one worker with SIGKILL mid-sweep must not stop the sweep: the
scheduler reschedules its points on the other worker.
"""

from __future__ import annotations

import os
import shutil
import signal
import socket
import subprocess
import sys
import time

import pytest
import zarr

from piezoflag import load_case, open_store, sweep

pytestmark = [pytest.mark.dask, pytest.mark.slow]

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
u_star = [14.0, 14.5]
beta = {logspace = [0.2, 5.0, 8]}
chain_length = 4
"""

DASK = shutil.which("dask", path=os.path.dirname(sys.executable)) or shutil.which(
    "dask"
)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def cluster(tmp_path):
    if DASK is None:
        pytest.skip("the dask CLI (distributed) is not installed")
    from distributed import Client

    port = _free_port()
    addr = f"tcp://127.0.0.1:{port}"
    log = open(tmp_path / "dask.log", "w")
    procs = [
        subprocess.Popen(
            [
                DASK,
                "scheduler",
                "--host",
                "127.0.0.1",
                "--port",
                str(port),
                # --no-dashboard alone still serves HTTP on 0.0.0.0:8787
                "--dashboard-address",
                "127.0.0.1:0",
                "--no-dashboard",
            ],
            stdout=log,
            stderr=log,
        )
    ]
    for k in range(2):
        procs.append(
            subprocess.Popen(
                [
                    DASK,
                    "worker",
                    addr,
                    "--nthreads",
                    "1",
                    "--no-nanny",
                    "--dashboard-address",
                    "127.0.0.1:0",
                    "--no-dashboard",
                    "--host",
                    "127.0.0.1",
                    "--name",
                    f"w{k}",
                    "--local-directory",
                    str(tmp_path / f"w{k}"),
                ],
                stdout=log,
                stderr=log,
            )
        )
    try:
        with Client(addr, timeout="60s") as c:
            c.wait_for_workers(2, timeout=120)
        yield addr, procs
    finally:
        for p in reversed(procs):
            if p.poll() is None:
                p.terminate()
        for p in procs:
            try:
                p.wait(timeout=5)
            except subprocess.TimeoutExpired:
                p.kill()
        log.close()


@pytest.fixture(scope="module")
def case_and_reference(tmp_path_factory):
    case = tmp_path_factory.mktemp("case") / "case.toml"
    case.write_text(CASE)
    return case, sweep(load_case(case), workers=1, progress=False)


def test_scheduler_equals_local_bit_for_bit(
    cluster, case_and_reference, tmp_path, cli_subprocess, assert_same_dataset
):
    addr, _ = cluster
    case, ref = case_and_reference
    store = tmp_path / "d.zarr"
    res = cli_subprocess(
        ["sweep", case, "--store", store, "--scheduler", addr, "--quiet"],
        timeout=300,
    )
    assert res.code == 0, res.err
    got = open_store(store)
    assert got.done.all()
    assert_same_dataset(ref, got)


def test_worker_killed_mid_sweep_still_completes(
    cluster, case_and_reference, tmp_path, cli_command, assert_same_dataset
):
    addr, procs = cluster
    case, ref = case_and_reference
    store = tmp_path / "k.zarr"
    sweep_proc = subprocess.Popen(
        cli_command(["sweep", case, "--store", store, "--scheduler", addr, "--quiet"]),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    deadline = time.monotonic() + 120
    while True:
        try:
            n = int(zarr.open_group(str(store), mode="r")["done"][...].sum())
        except Exception:
            n = 0
        if n >= 2:
            break
        assert sweep_proc.poll() is None, sweep_proc.stderr.read()
        assert time.monotonic() < deadline
        time.sleep(0.01)
    os.kill(procs[1].pid, signal.SIGKILL)  # worker w1 dies mid-sweep
    _, err = sweep_proc.communicate(timeout=300)
    assert sweep_proc.returncode == 0, err
    got = open_store(store)
    assert got.done.all() and n < got.sizes["beta"] * got.sizes["u_star"]
    assert procs[1].poll() is not None
    assert_same_dataset(ref, got)


def test_dask_local_cluster_equals_local(
    case_and_reference, tmp_path, assert_same_dataset
):
    case, ref = case_and_reference
    got = sweep(load_case(case), dask_local=2, progress=False)
    assert_same_dataset(ref, got)


def test_scheduler_address_checked(case_and_reference):
    case, _ = case_and_reference
    with pytest.raises(ValueError, match="tcp://"):
        sweep(load_case(case), scheduler="localhost", progress=False)
