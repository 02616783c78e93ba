"""The prescribed-motion path reads a circuit only through its automaton
(docs/model.md §5.8): a circuit defined in this file runs through
``simulate_prescribed`` unchanged, and each circuit module holds its own
closed form and ngspice netlist."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pytest

from piezoflag.circuits.hybrid import (
    GUARD_TRIGGER,
    HybridCircuit,
    SwitchLaw,
    Transition,
)
from piezoflag.circuits.motion import SampledMotion, SineMotion
from piezoflag.circuits.prescribed import closed_form_power, simulate_prescribed
from piezoflag.circuits.propagators import accepted_extrema
from piezoflag.circuits.sshi import SSHICircuit, p_sshi
from piezoflag.circuits.sshi_rlc import SSHIRLCCircuit
from piezoflag.circuits.standard import StandardCircuit, p_standard
from piezoflag.circuits.switching import (
    accept_extremum,
    commit_extremum,
    new_state,
    observe,
)


@dataclass(frozen=True, kw_only=True)
class SECECircuit:
    """Open-circuit piezo emptied at each accepted extremum (SECE-like): one
    state, dv/dt = −(α/(U*ℓ)) g, and v → 0 harvesting ½ ℓ v²."""

    alpha: float
    beta: float = 1.0  # unused: no load
    trigger: str = "theta"
    kind = "sece-test"

    def hybrid(self, *, u_star: float, ell: float) -> HybridCircuit:
        kc = self.alpha / u_star
        flow = np.zeros((1, 2, 4))
        flow[0, 0, 2] = -kc / ell
        harvest = np.zeros((2, 2))
        harvest[0, 0] = 0.5 * ell
        empty = Transition(
            source=0,
            target=0,
            guard=GUARD_TRIGGER,
            reset=np.array([[0.0, 0.0, 0.0], [0.0, 1.0, 0.0]]),
            jump_harvest=harvest,
        )
        return HybridCircuit(
            kind=self.kind,
            modes=("open",),
            coupling=kc,
            ell=ell,
            flow=flow,
            harvest=np.zeros((1, 4, 4)),
            loss=np.zeros((1, 4, 4)),
            max_step=np.array([np.inf]),
            energy=np.diag([ell, 0.0]),
            transitions=(empty,),
            switch=SwitchLaw(trigger=self.trigger, hysteresis=0.5),
        )


def _sece_power(alpha: float, theta0: float, omega: float, u_star: float, ell: float):
    """Two emptyings per period of V = 2 α θ₀/(U* ℓ): P = (2/π) α² θ₀² ω/(U*² ℓ)."""
    return 2.0 / math.pi * alpha**2 * theta0**2 * omega / (u_star**2 * ell)


@pytest.mark.parametrize("trigger", ["theta", "voltage"])
@pytest.mark.parametrize(("u_star", "ell"), [(1.0, 1.0), (3.0, 0.4)])
def test_hand_made_circuit_runs_unchanged(trigger: str, u_star: float, ell: float):
    """Exact propagator: the closed form to 1e-12; the balance closes to 1e-12;
    DOP853 agrees to 1e-9."""
    c = SECECircuit(alpha=0.8, trigger=trigger)
    m = SineMotion(theta0=0.3, omega=1.7, phase=0.4)
    r = simulate_prescribed(c, m, u_star=u_star, ell=ell)
    assert r.converged and r.method == "exact" and r.circuit_kind == "sece-test"
    assert r.power == pytest.approx(_sece_power(0.8, 0.3, 1.7, u_star, ell), rel=1e-12)
    assert r.power_in == pytest.approx(r.power, rel=1e-12)
    assert r.switch_loss == 0.0 and abs(r.energy_residual) < 1e-12
    assert r.switches_per_period == 2.0 and r.j is None
    np.testing.assert_allclose(r.switches.v_after, 0.0, atol=0.0)
    np.testing.assert_allclose(
        np.abs(r.switches.v_before), 2 * 0.8 * 0.3 / (u_star * ell), rtol=1e-12
    )
    o = simulate_prescribed(c, m, u_star=u_star, ell=ell, method="ode")
    assert o.power == pytest.approx(r.power, rel=1e-9)
    assert closed_form_power(c, m) is None  # no closed_form method: none known


def test_hand_made_circuit_on_a_record() -> None:
    """A sampled sine (64 points/period) gives the sine's power to 1e-5."""
    omega = 1.3
    t = np.linspace(0.0, 10 * 2 * math.pi / omega, 10 * 64 + 1)
    m = SampledMotion(t=t, theta=0.2 * np.sin(omega * t))
    r = simulate_prescribed(SECECircuit(alpha=1.0), m)
    assert r.method == "ode" and r.switches_per_period == 2.0
    assert r.power == pytest.approx(_sece_power(1.0, 0.2, omega, 1.0, 1.0), rel=1e-5)


def test_circuit_type_check_is_duck_typed() -> None:
    with pytest.raises(TypeError, match="hybrid"):
        simulate_prescribed(object(), SineMotion(theta0=1.0, omega=1.0))


def test_closed_forms_live_in_the_circuit_modules() -> None:
    """closed_form = scale × p(x); closed_form_power dispatches to it; the
    resolved switch's closed form is the ideal one (Γ → ∞), not exact."""
    kw = {"omega": 2.2, "theta0": 0.25, "u_star": 3.0, "ell": 0.4}
    scale = 0.065**2 * 0.25**2 * 2.2 / (3.0**2 * 0.4)
    std = StandardCircuit(alpha=0.065, beta=1.3)
    sshi = SSHICircuit(alpha=0.065, beta=1.3, q_i=1.9)
    rlc = SSHIRLCCircuit(alpha=0.065, beta=1.3, q_i=1.9, gamma=180.0)
    assert std.closed_form(**kw) == pytest.approx(scale * p_standard(2.86), rel=1e-15)
    p_ideal = scale * p_sshi(2.86, sshi.gamma_inv)
    assert sshi.closed_form(**kw) == pytest.approx(p_ideal, rel=1e-15)
    assert rlc.closed_form(**kw) == sshi.closed_form(**kw)
    assert rlc.closed_form(**kw, exact=True) is None
    m = SineMotion(theta0=0.25, omega=2.2)
    assert closed_form_power(sshi, m, u_star=3.0, ell=0.4) == sshi.closed_form(**kw)
    assert closed_form_power(rlc, m, u_star=3.0, ell=0.4) is None
    for c in (
        SSHICircuit(alpha=1.0, beta=1.0, trigger="voltage"),
        SSHICircuit(alpha=1.0, beta=1.0, switch_delay=0.1),
    ):
        assert c.closed_form(omega=1.0, theta0=1.0) is None


def test_netlists_live_in_the_circuit_modules() -> None:
    """The netlists of CIRCUITS.md §4 (C = ℓ, R = β/ℓ, current −(α/U*) θ̇)."""
    std = StandardCircuit(alpha=1.0, beta=2.0).netlist(omega=1.0, theta0=1.0)
    assert "R1 v 0 2.0\n" in std and "C1 v 0 1.0\n" in std and "S1" not in std
    rlc = SSHIRLCCircuit(alpha=1.0, beta=2.0, q_i=1.9, gamma=50.0)
    text = rlc.netlist(omega=1.0, theta0=1.0)
    assert f"L1 a b {1 / 50.0**2!r}\n" in text
    assert f"Rr b 0 {2 * rlc.zeta / 50.0 - 1e-4!r}\n" in text
    assert "PULSE(0 1 1.5707963267948966 " in text and text.endswith(".end\n")
    sshi = SSHICircuit(alpha=1.0, beta=2.0, q_i=1.9).netlist(
        omega=1.0, theta0=1.0, gamma=50.0
    )
    assert sshi == text  # the ideal inversion as the resolved loop at Γ
    with pytest.raises(ValueError, match="trigger"):
        SSHIRLCCircuit(alpha=1.0, beta=2.0, trigger="voltage").netlist(
            omega=1.0, theta0=1.0
        )


def test_record_filter_is_the_switching_law() -> None:
    """The cycle filter of a record is switching.py's law, shown the motion's
    start and every extremum: the ripple is rejected from the first peak on
    (one accepted extremum per half period); without that history the law
    accepts the ripple pair at the first peak, before a swing is known."""
    t = np.linspace(0.0, 4 * 2 * math.pi, 4 * 200 + 1)
    m = SampledMotion(t=t, theta=np.sin(t) + 0.01 * np.sin(15 * t))
    law = SwitchLaw(hysteresis=0.5)
    for shown in (True, False):
        st, ref = new_state(1), []
        if shown:
            observe(st, 0, float(m.theta_at(0.0)))
        for te, th, typ in m.extrema(0.0):
            if shown:
                observe(st, 0, th)
            if accept_extremum(st, 0, te, float(typ), th, 0.0, 0.5):
                commit_extremum(st, 0, te, float(typ), th)
                ref.append(te)
        if shown:
            got = [te for te, _, _ in accepted_extrema(m, 0.0, law)]
            assert got == ref
            assert len(got) == 8  # one per extremum of the sine
        else:
            assert len(ref) == 8 + 2  # plus the ripple pair at the first peak
