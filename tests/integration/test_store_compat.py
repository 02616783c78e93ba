"""Sweep stores written before the architecture refactor still open and resume
(issue #9).

``tests/data/store_before_refactor.zarr`` was written by piezoflag at commit
d265242 (the last commit before the refactor) from
``tests/data/store_before_refactor.toml`` (4 points of a resolved-switch
β sweep, N = 4, chains of 2).
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

DATA = Path(__file__).resolve().parents[1] / "data"
STORE = DATA / "store_before_refactor.zarr"
CASE = DATA / "store_before_refactor.toml"


@pytest.fixture
def old_store(tmp_path: Path) -> Path:
    dst = tmp_path / "old.zarr"
    shutil.copytree(STORE, dst)
    return dst


def test_old_store_opens(old_store: Path) -> None:
    """The old store opens and reports every point done, with its values."""
    from piezoflag.sweeps.run import open_store

    ds = open_store(old_store)
    assert bool(ds["done"].all())
    assert list(ds["status"].values) == ["SATURATED"] * 4
    assert np.all(np.isfinite(ds["efficiency"].values))


@pytest.mark.filterwarnings("ignore::UserWarning")
def test_old_store_resumes_bit_for_bit(old_store: Path) -> None:
    """Marking the second chain undone and resuming recomputes exactly those
    points, with the new code, to 1e-12 of the values the old code stored."""
    import zarr

    from piezoflag.sweeps.run import open_store, sweep

    before = open_store(old_store)
    ref = before["efficiency"].values.copy()
    root = zarr.open_group(str(old_store), mode="r+")
    done = root["done"]
    flags = np.asarray(done[...])
    flags[2:] = False
    done[...] = flags
    zarr.consolidate_metadata(str(old_store))
    ds = sweep(str(CASE), store=old_store, progress=False)
    got = ds["efficiency"].values
    np.testing.assert_allclose(got, ref, rtol=1e-12, atol=0.0)
    assert bool(ds["done"].all())
    # only the undone chain was recomputed
    assert list(ds["compute_count"].values) == [1, 1, 2, 2]
