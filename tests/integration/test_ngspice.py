"""Circuits under prescribed motion against ngspice, from each circuit's own
netlist (``circuit.netlist(...)``, kept in its module).

docs/model.md §5.7: a current source −(α/U*) θ̇ feeds C = ℓ, R = β/ℓ and, for
the resolved switch, a switch + L + r branch pulsed at the extrema of θ for
half the damped period of the isolated loop (r reduced by the switch's ron so
that the loop's loss is the matched one). The power is ℓ ⟨v²⟩/β over the last
2 periods (``.meas tran vsq``). Tolerance 1e-3 relative; measured ~3e-5.

Without ngspice the test is skipped locally, but fails when CI is set.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from piezoflag import SineMotion, SSHIRLCCircuit, StandardCircuit, simulate_prescribed

pytestmark = pytest.mark.ngspice


@pytest.mark.parametrize(
    ("circuit", "u_star", "ell"),
    [
        (SSHIRLCCircuit(alpha=1.0, beta=3.558334, q_i=1.9, gamma=50.0), 1.0, 1.0),
        (SSHIRLCCircuit(alpha=1.0, beta=3.558334, q_i=1.9, gamma=50.0), 3.0, 0.4),
        (StandardCircuit(alpha=1.0, beta=1.1), 1.0, 1.0),
        (StandardCircuit(alpha=1.0, beta=1.1), 3.0, 0.4),
    ],
    ids=["rlc", "rlc-flag-units", "standard", "standard-flag-units"],
)
def test_against_ngspice(
    tmp_path: Path, ngspice_vsq, circuit, u_star: float, ell: float
) -> None:
    """Γ/ω = 50, Q_i = 1.9, x = 3.558334 (resolved switch) and x = 1.1
    (resistive load), in circuit and in flag units; 1e-3 relative."""
    motion = SineMotion(theta0=1.0, omega=1.0)
    ref = simulate_prescribed(circuit, motion, u_star=u_star, ell=ell)
    text = circuit.netlist(omega=1.0, theta0=1.0, u_star=u_star, ell=ell)
    p_spice = ell * ngspice_vsq(text, tmp_path) / circuit.beta
    rel = p_spice / ref.power - 1
    print(f"ngspice p = {p_spice:.8f}, piezoflag p = {ref.power:.8f}, rel = {rel:.2e}")
    assert abs(rel) < 1e-3
