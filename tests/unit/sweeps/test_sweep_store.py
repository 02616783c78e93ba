"""Sweep results and their store (sweeps/): layout, metadata, resume, refusal.

Small, fast cases (N = 4 modes, dt = 0.02, saturation_tol = 1e-4); every
comparison of results is exact (bit for bit), since every point is a
deterministic function of the sweep description.
"""

from __future__ import annotations

import dataclasses
import json

import pytest
import xarray as xr
import zarr

from piezoflag import SolverOptions
from piezoflag.sweeps.run import open_store, sweep

OPTS = SolverOptions(dt=0.02, t_max=300.0, saturation_tol=1e-4)
AXES = {"u_star": [14.0, 14.5], "beta": [0.3, 0.9, 3.0], "chain_length": 2}


@pytest.fixture(scope="module")
def case(paper_flag_tiny, std_pair):
    """(flag, pairs, options): the paper's flag at N = 4 on the standard load
    (β is swept in every test, so the pair's own β never enters a result)."""
    return paper_flag_tiny, (std_pair,), OPTS


@pytest.fixture(scope="module")
def reference(case) -> xr.Dataset:
    return sweep(case, workers=1, progress=False, **AXES)


def test_dataset_layout_and_metadata(reference):
    ds = reference
    assert ds.efficiency.dims == ("u_star", "beta")
    assert ds.power_per_pair.dims == ("u_star", "beta", "pair")
    for v in (
        "amplitude",
        "frequency",
        "power",
        "efficiency",
        "switch_loss",
        "power_fluid",
        "balance_residual",
        "saturated",
        "valid",
        "blew_up",
        "status",
    ):
        assert v in ds
    assert ds.done.all() and (ds.compute_count == 1).all()
    assert ds.saturated.all() and (ds.status == "SATURATED").all()
    params = json.loads(ds.attrs["parameters"])
    assert params["m_star"] == 0.67 and params["u_star"] is None  # swept
    assert params["pairs"][0]["beta"] is None and params["pairs"][0]["alpha"] == 0.065
    assert json.loads(ds.attrs["solver"])["dt"] == 0.02
    assert "efficiency" in json.loads(ds.attrs["conventions"])
    assert ds.attrs["piezoflag_version"]
    assert json.loads(ds.attrs["swept"]) == ["u_star", "beta"]


def test_process_pool_equals_serial(reference, case, assert_same_dataset):
    ds = sweep(case, workers=2, progress=False, **AXES)
    assert_same_dataset(reference, ds)


def test_store_written_resumed_and_readable(
    tmp_path, reference, case, assert_same_dataset
):
    path = tmp_path / "s.zarr"
    ds = sweep(case, store=path, workers=1, progress=False, **AXES)
    assert_same_dataset(reference, ds)
    # the store is self-describing: xarray opens it on its own
    raw = xr.open_zarr(path, consolidated=False)
    assert raw.efficiency.dims == ("u_star", "beta")
    assert "piezoflag" in raw.attrs
    # complete store: rerun computes nothing
    again = sweep(case, store=path, workers=1, progress=False, **AXES)
    assert (again.compute_count == 1).all() and (again.run == 1).all()
    assert_same_dataset(reference, open_store(path))


def test_partial_store_resumes_only_missing_points(
    tmp_path, reference, case, assert_same_dataset
):
    path = tmp_path / "s.zarr"
    sweep(case, store=path, workers=1, progress=False, **AXES)
    # forget three points as a crash would: done flag back to False
    g = zarr.open_group(str(path), mode="r+")
    done = g["done"][...]
    lost = [(0, 1), (0, 2), (1, 2)]
    for i in lost:
        done[i] = False
    g["done"][...] = done
    ds = sweep(case, store=path, workers=2, progress=False, **AXES)
    assert_same_dataset(reference, ds)
    run = ds.run.values
    assert all(run[i] == 2 for i in lost)
    assert int((run == 2).sum()) == len(lost)


def test_incompatible_store_refused_then_overwritten(tmp_path, case):
    path = tmp_path / "s.zarr"
    sweep(case, store=path, workers=1, progress=False, beta=[0.9])
    flag, pairs, opts = case
    other = dataclasses.replace(flag, m_star=0.5)
    with pytest.raises(
        ValueError,
        match=r"other settings.*m_star: 0\.67 \(store\) vs "
        r"0\.5 \(requested\).*--overwrite",
    ):
        sweep((other, pairs, opts), store=path, workers=1, progress=False, beta=[0.9])
    with pytest.raises(ValueError, match="sweep"):
        sweep(case, store=path, workers=1, progress=False, beta=[0.9, 1.0])
    ds = sweep(
        (other, pairs, opts),
        store=path,
        workers=1,
        progress=False,
        beta=[0.9],
        overwrite=True,
    )
    assert json.loads(ds.attrs["parameters"])["m_star"] == 0.5


def test_store_from_other_version_refused(tmp_path, case):
    path = tmp_path / "s.zarr"
    sweep(case, store=path, workers=1, progress=False, beta=[0.9])
    g = zarr.open_group(str(path), mode="r+")
    meta = dict(g.attrs["piezoflag"])
    meta["version"] = "0.0.1"
    g.attrs["piezoflag"] = meta
    with pytest.raises(ValueError, match=r"made by piezoflag '0\.0\.1'"):
        sweep(case, store=path, workers=1, progress=False, beta=[0.9])


def test_foreign_directory_never_deleted(tmp_path, case):
    path = tmp_path / "data"
    path.mkdir()
    (path / "keep.txt").write_text("precious")
    with pytest.raises(ValueError, match="not a piezoflag sweep store"):
        sweep(
            case,
            store=path,
            workers=1,
            progress=False,
            beta=[0.9],
            overwrite=True,
        )
    assert (path / "keep.txt").exists()


def test_failed_points_recorded_and_sweep_carries_on(case):
    # t_max = 50 cannot saturate from the initial perturbation: T_MAX
    ds = sweep(
        case,
        workers=1,
        progress=False,
        **{"solver.t_max": [50.0, 300.0], "beta": [0.9]},
    )
    assert list(ds.status.values[:, 0]) == ["T_MAX", "SATURATED"]
    assert not bool(ds.saturated[0, 0]) and bool(ds.saturated[1, 0])
    assert ds.done.all()


def test_second_writer_is_refused_and_stale_lock_taken_over(
    tmp_path, reference, case, assert_same_dataset
):
    """One writer per store: a live process's lock is refused with a clear
    error; a lock left by a dead process (SIGKILL) is taken over. The finished
    store opens in xarray with consolidated metadata, without a warning."""
    import subprocess
    import sys
    import warnings

    path = tmp_path / "s.zarr"
    lock = tmp_path / ".s.zarr.lock"
    sleeper = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    try:
        lock.write_text(str(sleeper.pid))
        with pytest.raises(
            ValueError, match=f"another piezoflag process \\(PID {sleeper.pid}"
        ):
            sweep(case, store=path, workers=1, progress=False, **AXES)
    finally:
        sleeper.kill()
        sleeper.wait()
    # the owner is gone: its lock is stale and the sweep proceeds
    ds = sweep(case, store=path, workers=1, progress=False, **AXES)
    assert_same_dataset(reference, ds)
    assert not lock.exists()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        raw = xr.open_zarr(path)
    assert "piezoflag" in raw.attrs
