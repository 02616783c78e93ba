"""Acceptance of issue #9: a new circuit is one new module and its tests.

:class:`SECEDemo` below is a complete circuit written the way a circuit module
is (parameters + automaton), here in the test file: synchronous electric
charge extraction, whose trigger empties the piezo capacitance (v → 0) and
counts its energy ½ℓv² as harvested, with an open circuit in between
(dv/dt = −(α/(U*ℓ)) g). It runs, unchanged and without any edit to the time
loop or to another circuit, through the compiled RK4 loop
(:func:`piezoflag.limit_cycle`), the SciPy backend, the prescribed-motion path
and the linear stability.

Prescribed-motion check: between extrema of θ = θ₀ sin ωt the open voltage
swings by 2 (α/(U*ℓ)) θ₀, so each extraction harvests ½ℓ (2αθ₀/(U*ℓ))², twice
per period: P = (2/π) α² θ₀² ω/(U*² ℓ) (docs/model.md §5.5; CIRCUITS' SECE).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pytest

import piezoflag as pf
from piezoflag.circuits.hybrid import (
    GUARD_TRIGGER,
    HybridCircuit,
    SwitchLaw,
    Transition,
)


@dataclass(frozen=True, kw_only=True, slots=True)
class SECEDemo:
    """SECE on an electrode pair (the whole circuit: 30 lines)."""

    alpha: float
    beta: float = 1.0  # unused: there is no load resistor
    kind = "sece-demo"

    def hybrid(self, *, u_star: float, ell: float) -> HybridCircuit:
        flow = np.zeros((1, 2, 4))
        flow[0, 0, 2] = -(self.alpha / u_star / ell)  # open: dv/dt = −k g
        harvest_jump = np.zeros((2, 2))
        harvest_jump[0, 0] = 0.5 * ell  # ½ℓv² extracted at each trigger
        extract = Transition(
            source=0,
            target=0,
            guard=GUARD_TRIGGER,
            reset=np.array([[0.0, 0.0, 0.0], [0.0, 1.0, 0.0]]),
            jump_harvest=harvest_jump,
        )
        return HybridCircuit(
            kind=self.kind,
            modes=("open",),
            coupling=self.alpha / u_star,
            ell=ell,
            flow=flow,
            harvest=np.zeros((1, 4, 4)),
            loss=np.zeros((1, 4, 4)),
            max_step=np.array([np.inf]),
            energy=np.diag([ell, 0.0]),
            transitions=(extract,),
            switch=SwitchLaw(trigger="theta", hysteresis=0.5),
        )


@pytest.mark.parametrize(("u_star", "ell"), [(1.0, 1.0), (14.5, 0.5)])
def test_prescribed_closed_form(u_star: float, ell: float) -> None:
    """P = (2/π) α² θ₀² ω/(U*² ℓ) to 1e-9 under a sine motion."""
    alpha, theta0, omega = 0.3, 0.2, 1.3
    res = pf.simulate_prescribed(
        SECEDemo(alpha=alpha),
        pf.SineMotion(theta0=theta0, omega=omega),
        u_star=u_star,
        ell=ell,
    )
    expected = 2.0 / math.pi * alpha**2 * theta0**2 * omega / (u_star**2 * ell)
    assert res.power == pytest.approx(expected, rel=1e-9)


@pytest.mark.parametrize("backend", ["numba", "scipy"])
def test_coupled_flag_runs_unchanged(paper_flag_tiny, backend: str) -> None:
    """The coupled flag with the new circuit: two extractions per flapping
    period once saturated, v = 0 after each, and the energy balance
    (fluid power = harvested power) closes to 1 %."""
    pair = pf.ElectrodePair(circuit=SECEDemo(alpha=0.1))
    opts = pf.SolverOptions(
        backend=backend, dt=0.02, t_max=400.0 if backend == "numba" else 120.0
    )
    lc = pf.limit_cycle(paper_flag_tiny, [pair], opts)
    ev = lc.solution.events
    assert ev.shape[0] > 10
    np.testing.assert_array_equal(ev[:, 3], 0.0)  # v after each extraction
    if backend == "numba":
        assert lc.saturated
        assert lc.switches_per_period[0] == pytest.approx(2.0)
        assert abs(lc.balance_residual) < 1e-2
        assert lc.power > 0


def test_linear_stability_sees_it(paper_flag_tiny) -> None:
    """The linear stability reads the new circuit's automaton: an open
    electrode is a stiffness (v = −(α/(U*ℓ)) Δθ), no neutral mode appears."""
    pair = pf.ElectrodePair(circuit=SECEDemo(alpha=0.1))
    bare = pf.critical_velocity(paper_flag_tiny)
    with_sece = pf.critical_velocity(paper_flag_tiny, [pair])
    assert math.isfinite(with_sece.u_star_c)
    # an open circuit only stiffens the flag (no damping): the threshold moves
    # a little, by much less than a resistive load at its optimum would
    assert abs(with_sece.u_star_c / bare.u_star_c - 1) < 0.05
