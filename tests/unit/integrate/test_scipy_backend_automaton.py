"""The SciPy backend runs every circuit through its automaton alone (issue #9).

:mod:`piezoflag.integrate.scipy_backend` reads a pair's circuit only as a
:class:`~piezoflag.circuits.hybrid.HybridCircuit` and the switching law only
through :mod:`piezoflag.circuits.switching`. Short runs (N = 4, t ≤ 40, started
at q₁ = 0.3 so that the flag flaps from the first period) check, for the
standard, ideal SSHI (Δθ and voltage triggers, a detection delay) and
resolved-SSHI circuits:

* the switches sit at extrema of the trigger signal and alternate max/min;
* two switches per flapping period;
* the energy balance E_fluid = ΔE_stored + E_harv + E_switch closes along the
  trajectory (DOP853 at rtol 1e-9: ~1e-9 of the work exchanged).

Two circuits written here, in the test, run through the backend unchanged
(the acceptance "a new circuit is one new module"): a SECE-like one-state
circuit (the trigger resets v → 0 and harvests ½ℓv²) and a mirrored resolved
switch (its second state is −j, so its return guard leaves zero with the sign
of −v, not of v).
"""

from __future__ import annotations

import dataclasses
import functools
import inspect

import numpy as np
import pytest

from piezoflag.circuits.electrode import ElectrodePair
from piezoflag.circuits.hybrid import (
    GUARD_TRIGGER,
    HybridCircuit,
    SwitchLaw,
    Transition,
)
from piezoflag.circuits.sshi import SSHICircuit
from piezoflag.circuits.sshi_rlc import SSHIRLCCircuit
from piezoflag.circuits.standard import StandardCircuit
from piezoflag.integrate import scipy_backend
from piezoflag.integrate.scipy_backend import simulate_scipy
from piezoflag.integrate.solution import EVENT_CLOSE_END, EVENT_JUMP, Solution, Status
from piezoflag.model.system import FlagSystem
from piezoflag.params.flag import FlagParams
from piezoflag.params.options import SolverOptions

FLAG = FlagParams(u_star=14.5, m_star=0.67, h_star=0.3, n_modes=4)
T_MAX = 40.0
BALANCE_TOL = 1e-7  # of the fluid work exchanged; observed ~1e-9


@dataclasses.dataclass(frozen=True)
class SECETestCircuit:
    """SECE-like: the piezo is open between switches; at each extremum of Δθ the
    charge is extracted, v → 0, and ½ℓv² counts as harvested."""

    alpha: float
    beta: float = 1.0  # unused (no resistor); present as on every circuit
    kind = "sece-test"

    def hybrid(self, *, u_star: float, ell: float) -> HybridCircuit:
        kc = self.alpha / u_star
        flow = np.zeros((1, 2, 4))
        flow[0, 0, 2] = -kc / ell  # dv/dt = −(α/(U*ℓ)) g
        extract = Transition(
            source=0,
            target=0,
            guard=GUARD_TRIGGER,
            reset=np.array([[0.0, 0.0, 0.0], [0.0, 1.0, 0.0]]),
            jump_harvest=np.array([[0.5 * ell, 0.0], [0.0, 0.0]]),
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
            transitions=(extract,),
            switch=SwitchLaw(trigger="theta"),
        )


@dataclasses.dataclass(frozen=True)
class MirroredRLCTestCircuit:
    """The resolved SSHI with its second state stored as k = −j: same physics,
    but k leaves zero with the sign of −v at closure."""

    alpha: float
    beta: float
    kind = "mirrored-rlc-test"

    def hybrid(self, *, u_star: float, ell: float) -> HybridCircuit:
        ref = SSHIRLCCircuit(alpha=self.alpha, beta=self.beta).hybrid(
            u_star=u_star, ell=ell
        )
        s = np.diag([1.0, -1.0])  # (v, k) = S (v, j)
        flow = np.einsum("ab,mbc->mac", s, ref.flow)  # d(Sz)/dt = S F w
        flow[:, :, 1] *= -1.0  # j = −k in w
        # losses, stored energy and the resets (j⁺ = 0) are even in j; the
        # return guard is now k = 0, which k leaves with the sign of −v
        return dataclasses.replace(ref, kind=self.kind, flow=flow)


CIRCUITS = {
    "standard": StandardCircuit(alpha=0.3, beta=0.9),
    "sshi": SSHICircuit(alpha=0.3, beta=3.0),
    "sshi-voltage": SSHICircuit(alpha=0.3, beta=3.0, trigger="voltage"),
    "sshi-delay": SSHICircuit(alpha=0.3, beta=3.0, switch_delay=0.1),
    "sshi-rlc": SSHIRLCCircuit(alpha=0.3, beta=3.0),
    "sece-test": SECETestCircuit(alpha=0.3),
    "mirrored-rlc-test": MirroredRLCTestCircuit(alpha=0.3, beta=3.0),
}
SWITCHED = [k for k in CIRCUITS if k != "standard"]


def _system(circuit: object) -> FlagSystem:
    """A one-pair system; a circuit ElectrodePair does not accept (written
    here, not registered) replaces a standard pair's automaton."""
    try:
        return FlagSystem(FLAG, (ElectrodePair(circuit=circuit),))  # type: ignore[arg-type]
    except TypeError:
        sysm = FlagSystem(
            FLAG, (ElectrodePair(circuit=StandardCircuit(alpha=0.0, beta=1.0)),)
        )
        auto = circuit.hybrid(u_star=FLAG.u_star, ell=sysm.pairs[0].length)  # type: ignore[attr-defined]
        object.__setattr__(sysm, "circuits", (auto,))
        return sysm


@functools.cache
def _run(name: str) -> tuple[FlagSystem, Solution]:
    sysm = _system(CIRCUITS[name])
    opts = SolverOptions(backend="scipy", dt=0.01, t_max=T_MAX, t_min=1.0)
    return sysm, simulate_scipy(sysm, opts, sysm.initial_state(0.3))


def test_backend_names_no_circuit() -> None:
    """Nothing in the backend branches on a circuit kind."""
    src = inspect.getsource(scipy_backend).lower()
    for word in ("sshi", "rlc", "kind ==", "kind==", "kind_codes", "pair_table"):
        assert word not in src, word


@pytest.mark.parametrize("name", list(CIRCUITS))
def test_runs_and_balances(name: str) -> None:
    """Same layout as ever, and E_fluid = ΔE_stored + E_harv + E_switch."""
    sysm, sol = _run(name)
    assert sol.status is Status.T_MAX
    assert sol.t[-1] == pytest.approx(T_MAX)
    assert sol.cycles.shape[1] == 3 + sysm.layout.n_acc + 1
    assert sol.events.shape[1] == 6
    sl = sysm.slices()
    e = np.array([sysm.energy(x)["total"] for x in sol.x])
    work = sol.x[:, sl["e_fluid"]][:, 0]
    out = sol.x[:, sl["e_harv"]].sum(1) + sol.x[:, sl["e_switch"]].sum(1)
    scale = np.max(np.abs(work)) + e[0]
    assert np.max(np.abs(e - e[0] - (work - out))) < BALANCE_TOL * scale
    assert sol.x[-1, sl["e_harv"]][0] > 1e-3 * scale  # the circuit does harvest


def _signal(sysm: FlagSystem, sol: Solution, trigger: str) -> np.ndarray:
    if trigger == "voltage":
        return sol.voltage[:, 0]
    n = sysm.n_modes
    return np.array(
        [sysm.electrode_terms(x[:n], x[n : 2 * n])["dtheta"][0] for x in sol.x]
    )


@pytest.mark.parametrize("name", SWITCHED)
def test_switches_alternate_at_extrema(name: str) -> None:
    """Each logged switch sits at an extremum of the trigger signal, maxima and
    minima alternate, and v before the switch alternates in sign."""
    sysm, sol = _run(name)
    law = sysm.circuits[0].switch
    assert law is not None
    ev = sol.events
    assert len(ev) >= 10
    s = _signal(sysm, sol, law.trigger)
    # detection time: the switch time less the delay (and, for a closure logged
    # at its end, less the closure ≈ π/Γ)
    t_det = ev[:, 0] - law.delay - np.where(ev[:, 5] == EVENT_CLOSE_END, 0.02, 0.0)
    i = np.searchsorted(sol.t, t_det) - 1
    off = 15  # 0.15 time units either side, the period is ≈ 5.6
    here = ev[:, 2] if law.trigger == "voltage" else s[i]
    typ_before = np.sign(here - s[i - off])
    if law.trigger != "voltage":  # v jumps at the switch: only the left side
        assert np.all(np.sign(here - s[i + off]) == typ_before)
    assert np.all(np.abs(typ_before) == 1.0)
    assert np.all(typ_before[1:] == -typ_before[:-1])
    assert np.all(np.sign(ev[1:, 2]) == -np.sign(ev[:-1, 2]))


@pytest.mark.parametrize("name", SWITCHED)
def test_two_switches_per_period(name: str) -> None:
    """Once flapping, each cycle of y(1) holds exactly two switches."""
    _, sol = _run(name)
    per_cycle = np.diff(sol.cycles[:, -1])
    assert len(per_cycle) >= 4
    np.testing.assert_array_equal(per_cycle[-4:], 2.0)


def test_sece_circuit_books_the_extracted_energy() -> None:
    """The hand-made circuit: every jump empties the piezo (v⁺ = 0, no loss)
    and E_harv is exactly the sum of ½ℓv² over the jumps."""
    sysm, sol = _run("sece-test")
    ev = sol.events
    assert np.all(ev[:, 5] == EVENT_JUMP)
    assert np.all(ev[:, 3] == 0.0) and np.all(ev[:, 4] == 0.0)
    sl = sysm.slices()
    ell = sysm.circuits[0].ell
    harvested = float(np.sum(0.5 * ell * ev[:, 2] ** 2))
    assert sol.x_end[sl["e_harv"]][0] == pytest.approx(harvested, rel=1e-12)
    assert sol.x_end[sl["e_switch"]][0] == 0.0


def test_mirrored_resolved_switch_matches_sshi_rlc() -> None:
    """The return guard's direction comes from the automaton (the sign a·w takes
    on entering the mode), not from a circuit-specific rule: the mirrored
    circuit switches at the same instants as ``sshi-rlc``."""
    _, ref = _run("sshi-rlc")
    _, got = _run("mirrored-rlc-test")
    assert got.events.shape == ref.events.shape
    assert np.all(got.events[:, 5] == EVENT_CLOSE_END)
    np.testing.assert_allclose(
        got.events[:, [0, 2, 3, 4]], ref.events[:, [0, 2, 3, 4]], rtol=0, atol=1e-6
    )
    np.testing.assert_allclose(got.x_end[:8], ref.x_end[:8], rtol=0, atol=1e-6)
