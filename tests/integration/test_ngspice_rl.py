"""The resonant R–L loads under prescribed motion against ngspice, from each
circuit's own netlist (``circuit.netlist(...)``, docs/resonant.md §6).

A current source −(α/U*) θ̇ feeds C = ℓ with R = β/ℓ and the coil
L = 1/(ℓω0²), r = ρ/ℓ, in parallel (rl-parallel) or closing a series loop
(rl-series); the run starts from rest (``uic``) and lasts until the slowest
electrical mode has decayed by e^−18. ``.meas tran vsq`` is ⟨v²⟩ (parallel)
or ⟨v_R²⟩ (series) over the last 2 periods, so P_R = ℓ vsq/β for both.
Tolerance 1e-3 relative against both the closed form and
:func:`~piezoflag.simulate_prescribed`; measured ≤ 4e-5.

Without ngspice the test is skipped locally, but fails when CI is set.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from piezoflag import SineMotion, simulate_prescribed
from piezoflag.circuits.rl_parallel import RLParallelCircuit
from piezoflag.circuits.rl_series import RLSeriesCircuit

pytestmark = pytest.mark.ngspice


@pytest.mark.parametrize(
    ("circuit", "u_star", "ell"),
    [
        (RLParallelCircuit(alpha=1.0, beta=1.0, omega_0=0.9), 1.0, 1.0),
        (RLParallelCircuit(alpha=1.0, beta=3.0, omega_0=1.2, rho=0.2), 3.0, 0.4),
        (RLSeriesCircuit(alpha=1.0, beta=0.3, omega_0=0.9), 1.0, 1.0),
        (RLSeriesCircuit(alpha=1.0, beta=0.1, omega_0=1.0, rho=0.1), 3.0, 0.4),
    ],
    ids=["parallel", "parallel-lossy-flag-units", "series", "series-lossy-flag-units"],
)
def test_against_ngspice(
    tmp_path: Path, ngspice_vsq, circuit, u_star: float, ell: float
) -> None:
    """Ideal coils at r = 0.9 ((R3.1) x = 1, (R3.2) x = 0.3, the spec's R1
    numbers) in circuit units, and lossy coils in flag units (parallel
    Q_L ≈ 4.2 at r = 1.2; series Q_L = 10 at resonance, (R3.5)); 1e-3."""
    omega, theta0 = 1.0, 1.0
    ref = simulate_prescribed(
        circuit, SineMotion(theta0=theta0, omega=omega), u_star=u_star, ell=ell
    )
    closed = circuit.closed_form(omega=omega, theta0=theta0, u_star=u_star, ell=ell)
    text = circuit.netlist(omega=omega, theta0=theta0, u_star=u_star, ell=ell)
    p_spice = ell * ngspice_vsq(text, tmp_path) / circuit.beta
    rel_closed, rel_sim = p_spice / closed - 1, p_spice / ref.power - 1
    print(
        f"ngspice p = {p_spice:.8f}, closed {closed:.8f} ({rel_closed:.2e}), "
        f"simulated {ref.power:.8f} ({rel_sim:.2e})"
    )
    assert abs(rel_closed) < 1e-3
    assert abs(rel_sim) < 1e-3
