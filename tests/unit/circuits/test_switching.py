"""The one switching law (circuits/switching.py, docs/model.md §5.4).

Each test drives :func:`accept_extremum` / :func:`commit_extremum` by hand on
a fresh :func:`new_state` and checks one rule: strict alternation, lock-out,
hysteresis relative to the last swing, the "range seen so far" reference
(:func:`observe`) before a swing is known, and the law's memory. The law is
exact arithmetic on a few floats, so decisions are checked exactly.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from piezoflag.circuits import switching as sw
from piezoflag.circuits.hybrid import SwitchLaw
from piezoflag.circuits.switching import (
    SW_LEN,
    accept_extremum,
    check_switch_options,
    commit_extremum,
    new_state,
    observe,
    switch_law,
)

MAX, MIN = 1.0, -1.0


def _accept(st, t, typ, val, *, lockout=0.0, hysteresis=0.5, p=0) -> bool:
    return bool(accept_extremum(st, p, t, typ, val, lockout, hysteresis))


def _step(st, t, typ, val, *, lockout=0.0, hysteresis=0.5, p=0) -> bool:
    """Offer an extremum and commit it when accepted (what integrators do)."""
    ok = _accept(st, t, typ, val, lockout=lockout, hysteresis=hysteresis, p=p)
    if ok:
        commit_extremum(st, p, t, typ, val)
    return ok


@pytest.mark.parametrize("n_pairs", [0, 1, 3])
def test_new_state_initial_values(n_pairs: int) -> None:
    st = new_state(n_pairs)
    assert st.shape == (max(n_pairs, 1), SW_LEN) and st.dtype == np.float64
    assert np.all(st[:, sw.SW_TYPE] == 0.0)  # no extremum yet
    assert np.all(st[:, sw.SW_T] == -1e300)  # far past: no lock-out at start
    assert np.all(st[:, sw.SW_VAL] == 0.0)
    assert np.all(st[:, sw.SW_SWING] == 0.0)
    assert np.all(st[:, sw.SW_SCHED] == math.inf)  # no switch scheduled
    assert np.all(st[:, sw.SW_KNOWN] == 0.0)
    assert np.all(st[:, sw.SW_LO] == math.inf)  # empty range
    assert np.all(st[:, sw.SW_HI] == -math.inf)


def test_first_extremum_always_counts() -> None:
    """No previous extremum: any type and value is accepted, even with a
    lock-out and the strongest hysteresis."""
    for typ in (MAX, MIN):
        for val in (0.0, 1e-12, -3.0):
            st = new_state(1)
            assert _accept(st, 0.0, typ, val, lockout=10.0, hysteresis=0.99)


def test_strict_alternation() -> None:
    st = new_state(1)
    assert _step(st, 0.0, MAX, 1.0)
    # a second maximum never counts, whatever its value or time
    for t, val in ((5.0, 100.0), (50.0, -100.0)):
        assert not _accept(st, t, MAX, val, hysteresis=0.0)
    assert _step(st, 1.0, MIN, -1.0)
    assert not _accept(st, 2.0, MIN, -5.0, hysteresis=0.0)
    assert _step(st, 2.0, MAX, 1.0)
    assert st[0, sw.SW_TYPE] == MAX


def test_lockout() -> None:
    """An extremum closer than ``lockout`` to the last accepted one is ignored;
    exactly ``lockout`` later it counts."""
    st = new_state(1)
    assert _step(st, 1.0, MAX, 1.0, lockout=0.25)
    assert not _accept(st, 1.125, MIN, -1.0, lockout=0.25)
    assert not _accept(st, 1.2499, MIN, -1.0, lockout=0.25)
    assert _accept(st, 1.25, MIN, -1.0, lockout=0.25)
    # the lock-out is measured from the last *accepted* extremum
    assert _step(st, 2.0, MIN, -1.0, lockout=0.25)
    assert not _accept(st, 2.125, MAX, 1.0, lockout=0.25)
    assert _accept(st, 2.5, MAX, 1.0, lockout=0.25)


def test_no_range_shown_reference_is_zero() -> None:
    """Before a swing is known and with nothing observed, the reference is 0:
    the first swing counts however small, but it must move the right way."""
    st = new_state(1)
    assert _step(st, 0.0, MAX, 1.0)
    assert not _accept(st, 1.0, MIN, 1.001, hysteresis=0.9)  # moved up: no
    assert _accept(st, 1.0, MIN, 0.999, hysteresis=0.9)
    assert _accept(st, 1.0, MIN, 1.0, hysteresis=0.9)  # no move: 0 ≥ 0.9·0


def test_observed_range_is_the_reference_before_a_swing() -> None:
    """Before the second accepted extremum, the hysteresis reference is the
    range of the values shown with observe()."""
    st = new_state(1)
    observe(st, 0, -1.0)
    observe(st, 0, 0.5)
    observe(st, 0, 1.0)
    observe(st, 0, 0.2)  # inside the range: no change
    assert (st[0, sw.SW_LO], st[0, sw.SW_HI]) == (-1.0, 1.0)
    # observe() touches the range only
    assert st[0, sw.SW_TYPE] == 0.0 and st[0, sw.SW_KNOWN] == 0.0
    assert _step(st, 0.0, MAX, 1.0)  # first extremum: always
    # reference 2 (range), hysteresis 0.5: the minimum must drop by ≥ 1
    assert not _accept(st, 1.0, MIN, 0.5)
    assert not _accept(st, 1.0, MIN, 0.0001)
    assert _accept(st, 1.0, MIN, 0.0)
    assert _accept(st, 1.0, MIN, -0.1)


def test_hysteresis_relative_to_last_swing() -> None:
    """Once a swing is known it replaces the observed range as the reference,
    and each accepted extremum updates it."""
    st = new_state(1)
    observe(st, 0, -100.0)
    observe(st, 0, 100.0)  # a huge range, ignored once a swing is known
    assert _step(st, 0.0, MAX, 1.0, hysteresis=0.0)
    assert _step(st, 1.0, MIN, -1.0, hysteresis=0.0)
    assert st[0, sw.SW_SWING] == 2.0 and st[0, sw.SW_KNOWN] == 1.0
    # swing 2, hysteresis 0.5: the next maximum must rise by ≥ 1 from −1
    assert not _accept(st, 2.0, MAX, -0.1)
    assert _accept(st, 2.0, MAX, 0.0)
    assert _step(st, 2.0, MAX, 0.2)  # swing becomes 1.2
    assert st[0, sw.SW_SWING] == pytest.approx(1.2, abs=1e-15)
    # now the minimum must fall by ≥ 0.6 from 0.2
    assert not _accept(st, 3.0, MIN, -0.3)
    assert _accept(st, 3.0, MIN, -0.45)
    # hysteresis 0: any move in the right direction counts
    assert _accept(st, 3.0, MIN, 0.2, hysteresis=0.0)
    assert not _accept(st, 3.0, MIN, 0.21, hysteresis=0.0)


def test_commit_extremum_memory() -> None:
    st = new_state(2)
    commit_extremum(st, 0, 1.5, MAX, 0.75)
    assert st[0, sw.SW_TYPE] == MAX
    assert st[0, sw.SW_T] == 1.5
    assert st[0, sw.SW_VAL] == 0.75
    # the first extremum sets no swing
    assert st[0, sw.SW_SWING] == 0.0 and st[0, sw.SW_KNOWN] == 0.0
    commit_extremum(st, 0, 2.0, MIN, -0.5)
    assert (st[0, sw.SW_TYPE], st[0, sw.SW_T], st[0, sw.SW_VAL]) == (MIN, 2.0, -0.5)
    assert st[0, sw.SW_SWING] == 1.25 and st[0, sw.SW_KNOWN] == 1.0
    # commit never touches the schedule or the observed range
    assert st[0, sw.SW_SCHED] == math.inf
    assert (st[0, sw.SW_LO], st[0, sw.SW_HI]) == (math.inf, -math.inf)
    # pairs are independent
    np.testing.assert_array_equal(st[1], new_state(1)[0])


def test_pairs_are_independent() -> None:
    st = new_state(2)
    assert _step(st, 0.0, MAX, 1.0, p=0)
    # pair 1 has seen nothing: a maximum still counts there
    assert _accept(st, 0.0, MAX, 1.0, p=1)
    observe(st, 1, 5.0)
    assert st[0, sw.SW_HI] == -math.inf and st[1, sw.SW_HI] == 5.0


def test_switch_law_maps_the_circuit_fields() -> None:
    c = SimpleNamespace(
        trigger="voltage", switch_delay=0.1, lockout=0.2, hysteresis=0.3
    )
    assert switch_law(c) == SwitchLaw(
        trigger="voltage", delay=0.1, lockout=0.2, hysteresis=0.3
    )


def _opts(**kw) -> SimpleNamespace:
    base = dict(trigger="theta", switch_delay=0.0, lockout=0.0, hysteresis=0.5)
    return SimpleNamespace(**{**base, **kw})


def test_check_switch_options_accepts_valid() -> None:
    for kw in (
        {},
        {"trigger": "voltage"},
        {"switch_delay": 1e3, "lockout": 1e3},
        {"hysteresis": 0.0},
        {"hysteresis": 0.999},
    ):
        assert check_switch_options(_opts(**kw)) is None


@pytest.mark.parametrize(
    ("kw", "pattern"),
    [
        ({"trigger": "current"}, r"trigger must be one of 'pair', 'tip', 'voltage'"),
        ({"switch_delay": -0.1}, r"switch_delay must be in \[0, 1000\]"),
        ({"switch_delay": 2e3}, r"switch_delay must be in \[0, 1000\]"),
        ({"lockout": -1.0}, r"lockout must be in \[0, 1000\]"),
        ({"hysteresis": 1.0}, r"hysteresis must be in \[0, 1\)"),
        ({"hysteresis": -0.01}, r"hysteresis must be in \[0, 1\)"),
        ({"lockout": math.nan}, r"lockout must be finite"),
    ],
)
def test_check_switch_options_errors(kw: dict, pattern: str) -> None:
    with pytest.raises(ValueError, match=pattern):
        check_switch_options(_opts(**kw))


def test_check_switch_options_type_error() -> None:
    with pytest.raises(TypeError, match="lockout must be a real number"):
        check_switch_options(_opts(lockout="1"))
