"""Settling a rectifier's slow storage in coupled runs (analysis/storage.py,
docs/circuits.md §5)."""

from __future__ import annotations

import numpy as np
import pytest

import piezoflag as pf
from piezoflag.analysis import storage
from piezoflag.circuits.sshi_dc import SSHIDCCircuit
from piezoflag.circuits.standard_dc import StandardDCCircuit


class _Sol:
    """The two fields _extrapolate reads."""

    def __init__(self, t, x):
        self.t, self.x = t, x


def test_extrapolate_recovers_the_limit_of_a_decaying_drift() -> None:
    """Block means of V_s(t) = V* + C e^{−t/τ} + ripple give V* by Aitken's Δ²
    to within the ripple's share of the block means: the error of the initial
    guess (1.1) falls 2000-fold in one extrapolation."""
    t = np.linspace(0.0, 300.0, 30001)
    vs = 2.0 - 1.5 * np.exp(-t / 400.0) + 1e-3 * np.sin(2 * np.pi * t / 3.0)
    x = np.column_stack([np.zeros_like(t), vs])
    got = storage._extrapolate(_Sol(t, x), [1])
    assert got is not None
    assert got[0] == pytest.approx(2.0, abs=1e-3)
    # a record too short to split: no extrapolation
    assert storage._extrapolate(_Sol(t[:20], x[:20]), [1]) is None


def test_storage_indices(paper_flag_tiny) -> None:
    pairs = (
        pf.ElectrodePair(
            s_minus=0.0, s_plus=0.5, circuit=pf.StandardCircuit(alpha=0.1, beta=1.0)
        ),
        pf.ElectrodePair(
            s_minus=0.5, s_plus=1.0, circuit=StandardDCCircuit(alpha=0.1, beta=1.0)
        ),
    )
    sysm = pf.FlagSystem(paper_flag_tiny, pairs)
    assert storage.storage_indices(sysm) == [sysm.layout.j0 + 1]


def test_slow_storage_is_settled(paper_flag_small) -> None:
    """c_store β = 4000 ≫ t_max: the plain run ends at t_max with the storage
    still charging; the driver extrapolates it and saturates, amplitude *and*
    power repeating, with the energy balance closed to 1 %."""
    c = SSHIDCCircuit(alpha=0.065, beta=4.0, c_store=1e3)
    pair = pf.ElectrodePair(circuit=c)
    opts = pf.SolverOptions(t_max=600.0)
    plain = pf.simulate(pf.FlagSystem(paper_flag_small, (pair,)), opts)
    assert plain.status is pf.Status.T_MAX
    lc = pf.limit_cycle(paper_flag_small, [pair], opts)
    assert lc.saturated and lc.storage_corrections >= 1
    assert abs(lc.balance_residual) < 1e-2
    assert lc.to_dict()["storage_corrections"] == lc.storage_corrections


def test_continued_run_keeps_a_rest_mode_state(paper_flag_tiny) -> None:
    """A run continued from a state keeps the storage voltage (a state of the
    rest mode) and zeroes a closed switch's current (docs/model.md §5.8)."""
    pairs = (
        pf.ElectrodePair(
            s_minus=0.0, s_plus=0.5, circuit=StandardDCCircuit(alpha=0.1, beta=1.0)
        ),
        pf.ElectrodePair(
            s_minus=0.5, s_plus=1.0, circuit=pf.SSHIRLCCircuit(alpha=0.1, beta=1.0)
        ),
    )
    sysm = pf.FlagSystem(paper_flag_tiny, pairs)
    assert [c.rest_state_j for c in sysm.circuits] == [True, False]
    x = np.ones(sysm.n_state)
    lay = sysm.layout
    y = lay.restart(x, [c.rest_state_j for c in sysm.circuits])
    assert y[lay.j0] == 1.0 and y[lay.j0 + 1] == 0.0
    assert not np.any(y[lay.base :])
