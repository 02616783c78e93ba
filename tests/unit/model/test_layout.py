"""The state vector's layout (model/layout.py): the named slices partition the
state, the packed offsets match the properties, restart() clears only j and
the energy integrals."""

from __future__ import annotations

import numpy as np
import pytest

from piezoflag.model import layout as lay_mod
from piezoflag.model.layout import L_LEN, StateLayout

SIZES = [(1, 0), (4, 0), (4, 1), (6, 2), (10, 3)]
ORDER = ("q", "qd", "v", "j", "e_fluid", "e_drag", "e_harv", "e_switch")


@pytest.mark.parametrize(("n", "p"), SIZES)
def test_slices_partition_the_state(n: int, p: int) -> None:
    lay = StateLayout(n, p)
    assert lay.n_state == 2 * n + 4 * p + 2
    assert lay.n_acc == 2 + 2 * p
    sl = lay.slices()
    assert tuple(sl) == ORDER  # the documented order
    covered = np.zeros(lay.n_state, dtype=int)
    for s in sl.values():
        covered[s] += 1
    np.testing.assert_array_equal(covered, np.ones(lay.n_state, dtype=int))
    # contiguous, in order, without gaps
    stops = [0]
    for name in ORDER:
        assert sl[name].start == stops[-1], name
        assert sl[name].step is None
        stops.append(sl[name].stop)
    assert stops[-1] == lay.n_state
    sizes = {k: s.stop - s.start for k, s in sl.items()}
    assert sizes == {
        "q": n,
        "qd": n,
        "v": p,
        "j": p,
        "e_fluid": 1,
        "e_drag": 1,
        "e_harv": p,
        "e_switch": p,
    }


@pytest.mark.parametrize(("n", "p"), SIZES)
def test_offsets_match_properties(n: int, p: int) -> None:
    lay = StateLayout(n, p)
    off = lay.offsets()
    assert off.shape == (L_LEN,) and off.dtype == np.int64
    expect = {
        lay_mod.L_NM: n,
        lay_mod.L_NP: p,
        lay_mod.L_V: lay.v0,
        lay_mod.L_J: lay.j0,
        lay_mod.L_BASE: lay.base,
        lay_mod.L_HARV: lay.harv0,
        lay_mod.L_SWITCH: lay.switch0,
        lay_mod.L_N: lay.n_state,
    }
    assert sorted(expect) == list(range(L_LEN))
    for k, val in expect.items():
        assert off[k] == val, k
    sl = lay.slices()
    assert lay.v0 == sl["v"].start
    assert lay.j0 == sl["j"].start
    assert lay.base == sl["e_fluid"].start
    assert lay.harv0 == sl["e_harv"].start
    assert lay.switch0 == sl["e_switch"].start


@pytest.mark.parametrize(("n", "p"), SIZES)
def test_restart_zeroes_j_and_energies_only(n: int, p: int) -> None:
    lay = StateLayout(n, p)
    rng = np.random.default_rng(0)
    x0 = rng.standard_normal(lay.n_state) + 3.0  # no accidental zeros
    keep = x0.copy()
    x = lay.restart(x0)
    np.testing.assert_array_equal(x0, keep)  # the input is not modified
    assert x is not x0 and x.dtype == np.float64
    sl = lay.slices()
    for name in ("q", "qd", "v"):
        np.testing.assert_array_equal(x[sl[name]], x0[sl[name]], err_msg=name)
    for name in ("j", "e_fluid", "e_drag", "e_harv", "e_switch"):
        assert not np.any(x[sl[name]]), name


def test_restart_accepts_a_list() -> None:
    lay = StateLayout(1, 1)
    x = lay.restart([1, 2, 3, 4, 5, 6, 7, 8])
    np.testing.assert_array_equal(x, [1.0, 2.0, 3.0, 0.0, 0.0, 0.0, 0.0, 0.0])


def test_frozen() -> None:
    lay = StateLayout(4, 1)
    with pytest.raises(AttributeError):
        lay.n_modes = 5  # type: ignore[misc]
    assert lay == StateLayout(4, 1) and hash(lay) == hash(StateLayout(4, 1))
