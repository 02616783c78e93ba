"""A run's memory is bounded whatever t_max/dt (issue #15, item 7).

``run --t-max 1e7`` pre-allocated 66 GiB and died with MemoryError, ``--dt
1e-9`` asked for 284 TiB: the sample, cycle and event buffers were sized by
t_max/dt. They are now bounded (integrate/limits.py: rings of the last
samples and events, a cycle table that drops its older half) and the number
of steps is capped with a clear error.
"""

from __future__ import annotations

import dataclasses
import time
import tracemalloc

import numpy as np
import pytest

from piezoflag.analysis.limit_cycle import analyse
from piezoflag.circuits.electrode import ElectrodePair
from piezoflag.circuits.sshi import SSHICircuit
from piezoflag.circuits.standard import StandardCircuit
from piezoflag.integrate import limits
from piezoflag.integrate.simulate import simulate
from piezoflag.integrate.solution import Solution, Status
from piezoflag.model.system import FlagSystem
from piezoflag.params.options import SolverOptions

STD = (ElectrodePair(circuit=StandardCircuit(alpha=0.065, beta=0.9)),)
SSHI = (ElectrodePair(circuit=SSHICircuit(alpha=0.065, beta=3.0)),)
MB = 2**20


def _peak(fn, *args, **kwargs) -> tuple[object, float]:
    """fn's result and the peak of the memory it allocated (bytes)."""
    tracemalloc.start()
    try:
        out = fn(*args, **kwargs)
        return out, tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


# -- the step cap -------------------------------------------------------------
@pytest.mark.parametrize(
    ("opts", "numbers"),
    [
        (SolverOptions(t_max=1e7), ("1e+07/0.03", "3.33e+08 steps", "2e+07")),
        (SolverOptions(dt=1e-9), ("1500/1e-09", "1.5e+12 steps", "2e+07")),
    ],
)
def test_too_many_steps_fail_fast(paper_flag_small, opts, numbers) -> None:
    """A clear one-line ValueError, before anything is allocated."""
    sysm = FlagSystem(paper_flag_small, STD)
    t0 = time.perf_counter()
    with pytest.raises(ValueError) as err:
        _peak(simulate, sysm, opts)
    assert time.perf_counter() - t0 < 5.0
    msg = str(err.value)
    assert "\n" not in msg and "t_max/dt" in msg and "max_steps" in msg
    for part in numbers:
        assert part in msg, (part, msg)


def test_automatic_step_is_named_in_the_error(paper_flag_small) -> None:
    with pytest.raises(ValueError, match="the automatic step"):
        simulate(FlagSystem(paper_flag_small, STD), SolverOptions(t_max=1e7))


def test_step_cap_is_overridable(paper_flag_tiny) -> None:
    sysm = FlagSystem(paper_flag_tiny, STD)
    opts = SolverOptions(dt=0.01, t_max=2.0, t_min=1.0)
    with pytest.raises(ValueError, match=r"200 steps exceeds max_steps = 100"):
        simulate(sysm, opts, max_steps=100)
    assert simulate(sysm, opts, max_steps=200).status is Status.T_MAX
    with pytest.raises(ValueError, match="max_steps must be in"):
        simulate(sysm, opts, max_steps=0)


@pytest.mark.parametrize("pairs", [STD, SSHI], ids=["standard", "sshi"])
def test_t_max_1e7_runs_in_bounded_memory(make_paper_flag, pairs) -> None:
    """With the cap lifted, t_max = 1e7 allocates a few MB, not 66 GiB: a
    blow-up at U* = 40 ends the run at t ≈ 20."""
    sysm = FlagSystem(make_paper_flag(n_modes=6, u_star=40.0), pairs)
    sol, peak = _peak(simulate, sysm, SolverOptions(t_max=1e7), max_steps=10**10)
    assert sol.status is Status.BLEW_UP and sol.t_end < 100.0
    assert peak < 200 * MB, peak / MB


def test_decayed_run_with_huge_t_max_is_bounded(make_paper_flag) -> None:
    sysm = FlagSystem(make_paper_flag(n_modes=6, u_star=5.0), STD)
    sol, peak = _peak(simulate, sysm, SolverOptions(t_max=1e7), max_steps=10**10)
    assert sol.status is Status.DECAYED
    assert peak < 200 * MB, peak / MB


@pytest.mark.parametrize("n_state", [14, 26, 58, 400])
def test_sample_capacity_fits_the_budget(n_state: int) -> None:
    cap = limits.sample_capacity(n_state)
    assert cap >= 1024
    assert cap * 8 * (n_state + 1) <= max(limits.SAMPLE_BUFFER_BYTES, 1024 * 8 * 401)


# -- the rings keep the last records, unchanged ---------------------------------
def _run(flag, pairs, backend: str = "numba", **kw) -> Solution:
    opts = SolverOptions(
        backend=backend, t_max=kw.pop("t_max", 60.0), t_min=1.0, dt=0.01, **kw
    )
    sysm = FlagSystem(flag, pairs)
    return simulate(sysm, opts, sysm.initial_state(0.1))


@pytest.mark.parametrize("backend", ["numba", "scipy"])
def test_sample_ring_keeps_the_last_samples(
    monkeypatch, paper_flag_tiny, backend: str
) -> None:
    t_max = 60.0 if backend == "numba" else 12.0
    full = _run(paper_flag_tiny, STD, backend, t_max=t_max)
    monkeypatch.setattr(limits, "sample_capacity", lambda n_state: 500)
    ring = _run(paper_flag_tiny, STD, backend, t_max=t_max)
    assert full.samples_dropped == 0 and full.t.size > 1000
    assert ring.t.size == 500 and ring.samples_dropped == full.t.size - 500
    np.testing.assert_array_equal(ring.t, full.t[-500:])
    np.testing.assert_array_equal(ring.x, full.x[-500:])
    np.testing.assert_array_equal(ring.x_end, full.x_end)
    np.testing.assert_allclose(np.diff(ring.t), 0.01, rtol=0, atol=1e-9)


def test_cycle_table_keeps_the_last_cycles(monkeypatch, paper_flag_tiny) -> None:
    """A full table drops its older half; the run and its analysis are those
    of the unbounded table (the tests look back only a few cycles)."""
    kw = {"t_max": 400.0, "stationary_window": 0}
    full = _run(paper_flag_tiny, STD, **kw)
    monkeypatch.setattr(limits, "CYCLE_ROWS", 16)
    small = _run(paper_flag_tiny, STD, **kw)
    n = full.cycles.shape[0]
    assert n > 30 and full.cycles_dropped == 0
    assert small.cycles.shape[0] <= 16
    assert small.cycles.shape[0] + small.cycles_dropped == n
    np.testing.assert_array_equal(small.cycles, full.cycles[-small.cycles.shape[0] :])
    assert small.status is full.status and small.t_end == full.t_end
    a, b = analyse(full), analyse(small)
    assert (b.amplitude, b.power, b.frequency) == (a.amplitude, a.power, a.frequency)
    assert b.n_cycles == a.n_cycles == n


def test_scipy_cycle_table_is_bounded(monkeypatch, paper_flag_tiny) -> None:
    full = _run(paper_flag_tiny, STD, "scipy", t_max=40.0)
    monkeypatch.setattr(limits, "CYCLE_ROWS", 4)
    small = _run(paper_flag_tiny, STD, "scipy", t_max=40.0)
    n = full.cycles.shape[0]
    assert n > 4 and small.cycles.shape[0] <= 4
    assert small.cycles.shape[0] + small.cycles_dropped == n
    np.testing.assert_array_equal(small.cycles, full.cycles[-small.cycles.shape[0] :])


@pytest.mark.parametrize("backend", ["numba", "scipy"])
def test_event_ring_keeps_the_last_events(
    monkeypatch, paper_flag_tiny, backend: str
) -> None:
    t_max = 60.0 if backend == "numba" else 20.0
    full = _run(paper_flag_tiny, SSHI, backend, t_max=t_max)
    monkeypatch.setattr(limits, "EVENT_ROWS", 4)
    small = _run(paper_flag_tiny, SSHI, backend, t_max=t_max)
    n = full.events.shape[0]
    assert n > 8 and full.events_dropped == 0
    assert small.events.shape == (4, 6) and small.events_dropped == n - 4
    np.testing.assert_array_equal(small.events, full.events[-4:])
    np.testing.assert_array_equal(small.x_end, full.x_end)


def test_the_solution_records_what_was_dropped(paper_flag_tiny) -> None:
    sol = _run(paper_flag_tiny, STD, t_max=5.0)
    assert (sol.samples_dropped, sol.cycles_dropped, sol.events_dropped) == (0, 0, 0)
    d = analyse(sol).to_dict()["solver"]
    assert (d["samples_dropped"], d["cycles_dropped"], d["events_dropped"]) == (0, 0, 0)
    assert dataclasses.replace(sol, samples_dropped=3).samples_dropped == 3
