"""Convergence in Δt (fitted order ≈ 4) and in the number of modes N.

The Δt test integrates a fixed interval (no saturation stop) from the same
finite-amplitude state, with and without SSHI switching, and fits the order
of the final-state error against a Δt/8 reference. With the in-step event
location and step splitting, switching must not lower the RK4 order
(CIRCUITS.md §3.1: applying the jump at the next step would make it 1).
"""

from __future__ import annotations

import numpy as np
import pytest

from piezoflag import (
    ElectrodePair,
    FlagParams,
    FlagSystem,
    SolverOptions,
    SSHICircuit,
    SSHIRLCCircuit,
    StandardCircuit,
    limit_cycle,
    simulate,
)


def _final_state(flag: FlagParams, circuit, dt: float) -> np.ndarray:
    sysm = FlagSystem(flag, (ElectrodePair(circuit=circuit),))
    x0 = sysm.initial_state(0.25)
    opts = SolverOptions(dt=dt, t_max=20.0, t_min=20.0, saturation_cycles=1000)
    sol = simulate(sysm, opts, x0)
    return sol.x_end[: 2 * flag.n_modes + 1]


@pytest.mark.parametrize(
    "circuit",
    [StandardCircuit(alpha=0.5, beta=0.9), SSHICircuit(alpha=0.5, beta=4.0, q_i=1.9)],
    ids=["standard", "sshi"],
)
def test_time_order_is_four(paper_flag_small, circuit) -> None:
    """Paper point, N = 6: the final-state error falls like Δt⁴ (3.6 … 4.6)."""
    flag = paper_flag_small
    dts = np.array([0.04, 0.02, 0.01])
    ref = _final_state(flag, circuit, 0.00125)
    err = np.array(
        [np.linalg.norm(_final_state(flag, circuit, dt) - ref) for dt in dts]
    )
    order = np.polyfit(np.log(dts), np.log(err), 1)[0]
    assert 3.6 < order < 4.6, (order, err)


def test_resolved_switch_converges_in_substeps(paper_flag_small) -> None:
    """The sub-stepped closure converges (RK4 on the π/Γ closure, order ≥ 3.5)."""

    def final(sub: int) -> np.ndarray:
        c = SSHIRLCCircuit(alpha=0.5, beta=4.0, q_i=1.9, gamma=180.0, substeps=int(sub))
        return _final_state(paper_flag_small, c, 0.01)

    ref = final(512)
    subs = np.array([16, 32, 64])
    err = np.array([np.linalg.norm(final(s) - ref) for s in subs])
    order = -np.polyfit(np.log(subs), np.log(err), 1)[0]
    assert order > 3.5, (order, err)


@pytest.mark.slow
def test_modal_convergence_of_limit_cycle(make_paper_flag, std_pair) -> None:
    """N convergence at the paper's point (MODEL.md §5.1: ≈ 0.1 % between
    N = 6 and 10). Differences to N = 12 must shrink and be < 0.5 % at N ≥ 8."""
    pair = std_pair
    res = {}
    for n in (4, 6, 8, 10, 12):
        flag = make_paper_flag(n_modes=n)
        lc = limit_cycle(flag, [pair], SolverOptions(saturation_tol=1e-7))
        assert lc.saturated
        res[n] = (lc.amplitude, lc.efficiency)
    dA = [abs(res[n][0] / res[12][0] - 1) for n in (4, 6, 8, 10)]
    de = [abs(res[n][1] / res[12][1] - 1) for n in (4, 6, 8, 10)]
    assert dA[2] < 5e-3 and de[2] < 5e-3
    assert dA[3] < 2e-3 and de[3] < 2e-3
    assert dA[3] < dA[0] and de[3] < de[0]
