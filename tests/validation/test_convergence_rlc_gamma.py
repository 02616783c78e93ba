"""Resolved RLC switch -> ideal jump as Gamma -> infinity (CIRCUITS.md §2.4).

With the matched series loss (zeta = 1/sqrt(1+4 Q_i^2), MODEL.md Decisions)
and opening at the current zero, p_RLC/p_ideal - 1 ~ 0.55 omega/Gamma at
Q_i = 1.9, x = x_opt. Measured: log-log slope -0.968 over Gamma/omega in
{50, ..., 1000}; two-term fit c = 0.554.
"""

from __future__ import annotations

import numpy as np
import pytest

from piezoflag.circuits.motion import SineMotion
from piezoflag.circuits.prescribed import simulate_prescribed
from piezoflag.circuits.sshi import inversion_from_q_i, p_sshi, sshi_optimum
from piezoflag.circuits.sshi_rlc import SSHIRLCCircuit

RATIOS = np.array([50.0, 100.0, 200.0, 500.0, 1000.0])


def _excess(omega: float) -> np.ndarray:
    g = inversion_from_q_i(1.9)
    x, _ = sshi_optimum(g)
    m = SineMotion(theta0=1.0, omega=omega)
    out = []
    for ratio in RATIOS:
        c = SSHIRLCCircuit(alpha=1.0, beta=x / omega, q_i=1.9, gamma=ratio * omega)
        r = simulate_prescribed(c, m)
        assert r.converged and r.switches_per_period == 2.0
        out.append(r.power / (omega * p_sshi(x, g)) - 1.0)
    return np.array(out)


@pytest.mark.parametrize("omega", [1.0, 6.0])
def test_first_order_convergence(omega: float) -> None:
    """Slope -1 within 0.1 (log-log fit); c = 0.55 within 10 % (fit of
    c h + d h^2, h = omega/Gamma); p depends only on Gamma/omega (1e-9)."""
    ex = _excess(omega)
    assert np.all(ex > 0) and np.all(np.diff(ex) < 0)
    slope = np.polyfit(np.log(RATIOS), np.log(ex), 1)[0]
    assert slope == pytest.approx(-1.0, abs=0.1)
    h = 1.0 / RATIOS
    c, _d = np.linalg.lstsq(np.c_[h, h * h], ex, rcond=None)[0]
    assert c == pytest.approx(0.55, rel=0.10)
    # CIRCUITS.md §2.4 table, first column, to its printed digits
    np.testing.assert_allclose(ex[[0, 3]], [9.96e-3, 1.10e-3], atol=5e-6)
    if omega != 1.0:
        np.testing.assert_allclose(ex, _excess(1.0), rtol=1e-7, atol=1e-12)
