"""The compiled RK4 backend (integrate/rk4.py): the Solution it builds from
its buffers on short runs -- shapes, the uniform record grid, the cycle table
and the switch log."""

from __future__ import annotations

import numpy as np
import pytest

from piezoflag.circuits.electrode import ElectrodePair
from piezoflag.circuits.sshi import SSHICircuit
from piezoflag.circuits.sshi_rlc import SSHIRLCCircuit
from piezoflag.circuits.standard import StandardCircuit
from piezoflag.integrate.rk4 import simulate_rk4
from piezoflag.integrate.solution import EVENT_CLOSE_END, EVENT_JUMP, Solution, Status
from piezoflag.model.system import FlagSystem
from piezoflag.params.options import SolverOptions

CONFIGS = {
    "none": (),
    "standard": (ElectrodePair(circuit=StandardCircuit(alpha=0.3, beta=1.0)),),
    "sshi": (ElectrodePair(circuit=SSHICircuit(alpha=0.065, beta=3.0)),),
    "rlc": (ElectrodePair(circuit=SSHIRLCCircuit(alpha=0.065, beta=3.0, gamma=40.0)),),
    "two": (
        ElectrodePair(
            s_minus=0.0, s_plus=0.5, circuit=SSHICircuit(alpha=0.1, beta=2.0)
        ),
        ElectrodePair(
            s_minus=0.5, s_plus=1.0, circuit=StandardCircuit(alpha=0.1, beta=1.0)
        ),
    ),
}


def _run(flag, config: str, *, t_max=30.0, dt=0.01, stride=3, q1=0.1) -> Solution:
    sysm = FlagSystem(flag, CONFIGS[config])
    opts = SolverOptions(dt=dt, t_max=t_max, t_min=1.0, record_stride=stride)
    return simulate_rk4(sysm, opts.step, opts.cycle, sysm.initial_state(q1))


@pytest.fixture(scope="module")
def runs(paper_flag_tiny) -> dict[str, Solution]:
    """30 flow units from q₁ = 0.1 (about five cycles), N = 4."""
    return {c: _run(paper_flag_tiny, c) for c in CONFIGS}


@pytest.mark.parametrize("config", sorted(CONFIGS))
def test_solution_shapes(runs, config: str) -> None:
    sol = runs[config]
    sysm = sol.system
    lay = sysm.layout
    assert sol.status is Status.T_MAX and sol.period_multiplicity == 0
    assert sol.t_end == 30.0
    n_rec = 3000 // 3 + 1
    assert sol.t.shape == (n_rec,)
    assert sol.x.shape == (n_rec, sysm.n_state)
    assert sol.cycles.ndim == 2 and sol.cycles.shape[1] == 3 + lay.n_acc + lay.n_pairs
    assert sol.cycles.shape[0] >= 4
    assert sol.events.ndim == 2 and sol.events.shape[1] == 6
    assert sol.x_end.shape == (sysm.n_state,)
    np.testing.assert_array_equal(sol.x_end, sol.x[-1])  # t_max is on the grid
    assert sol.options == SolverOptions(dt=0.01, t_max=30.0, t_min=1.0, record_stride=3)
    np.testing.assert_array_equal(sol.x[0], sysm.initial_state(0.1))
    assert np.all(np.isfinite(sol.x))


@pytest.mark.parametrize("config", sorted(CONFIGS))
def test_time_grid_is_uniform(runs, config: str) -> None:
    t = runs[config].t
    assert t[0] == 0.0
    np.testing.assert_allclose(np.diff(t), 0.03, rtol=0, atol=1e-12)
    np.testing.assert_allclose(t, 0.03 * np.arange(t.size), rtol=0, atol=1e-11)


def test_last_step_shortened_to_t_max(paper_flag_tiny) -> None:
    """t_max off the grid: the run ends exactly at t_max; samples stay on it."""
    sol = _run(paper_flag_tiny, "standard", t_max=1.005, stride=1)
    assert sol.t_end == pytest.approx(1.005, abs=1e-12)
    assert sol.t.size == 101 and sol.t[-1] == pytest.approx(1.0, abs=1e-12)
    assert not np.array_equal(sol.x_end, sol.x[-1])


@pytest.mark.parametrize("config", sorted(CONFIGS))
def test_cycle_table(runs, config: str) -> None:
    """Times increase by about one period (±15 % while the cycle grows);
    max ≥ min; the harvested and switch energy integrals never decrease;
    switch counts are integers."""
    sol = runs[config]
    lay = sol.system.layout
    cyc = sol.cycles
    dT = np.diff(cyc[:, 0])
    assert np.all(dT > 0) and np.ptp(dT) < 0.15 * dT.mean()
    assert np.all(cyc[:, 1] >= cyc[:, 2])
    col = 3 - lay.base
    monotone = [
        *range(lay.harv0, lay.harv0 + lay.n_pairs),
        *range(lay.switch0, lay.switch0 + lay.n_pairs),
    ]
    for k in monotone:
        assert np.all(np.diff(cyc[:, col + k]) >= 0.0), k
    counts = cyc[:, 3 + lay.n_acc :]
    np.testing.assert_array_equal(counts, np.round(counts))


def test_sshi_switch_log(runs) -> None:
    """Ideal jumps: v⁺ = −γv⁻, loss ½ℓ(1 − γ²)v⁻², kind EVENT_JUMP, pair 0,
    two switches per cycle (the counts in the cycle table agree)."""
    sol = runs["sshi"]
    ev = sol.events
    gam = sol.system.pairs[0].circuit.gamma_inv
    assert ev.shape[0] >= 8
    assert np.all(np.diff(ev[:, 0]) > 0) and np.all(ev[:, 0] <= sol.t_end)
    np.testing.assert_array_equal(ev[:, 1], 0.0)
    np.testing.assert_array_equal(ev[:, 5], EVENT_JUMP)
    np.testing.assert_allclose(ev[:, 3], -gam * ev[:, 2], rtol=1e-12)
    np.testing.assert_allclose(ev[:, 4], 0.5 * (1 - gam**2) * ev[:, 2] ** 2, rtol=1e-12)
    counts = sol.cycles[:, -1]
    np.testing.assert_array_equal(np.diff(counts), 2.0)
    assert counts[-1] <= ev.shape[0]


def test_rlc_switch_log(runs) -> None:
    """Resolved closures: one EVENT_CLOSE_END row per closure, the voltage
    inverted (partly) and a positive loss."""
    ev = runs["rlc"].events
    assert ev.shape[0] >= 8
    np.testing.assert_array_equal(ev[:, 5], EVENT_CLOSE_END)
    assert np.all(ev[:, 2] * ev[:, 3] < 0)
    assert np.all(np.abs(ev[:, 3]) < np.abs(ev[:, 2]))
    assert np.all(ev[:, 4] > 0)


def test_two_pairs_switch_log(runs) -> None:
    """Only the SSHI pair (pair 0) switches; the standard pair's count is 0."""
    sol = runs["two"]
    np.testing.assert_array_equal(sol.events[:, 1], 0.0)
    np.testing.assert_array_equal(sol.cycles[:, -1], 0.0)
    assert sol.cycles[-1, -2] > 0


def test_no_events_without_switching(runs) -> None:
    assert runs["standard"].events.shape == (0, 6)
    assert runs["none"].events.shape == (0, 6)
