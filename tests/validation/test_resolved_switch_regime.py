"""The resolved switch's "quasi-periodic" regime is a slow transient onto a
stable periodic orbit, not a torus (issue #12 validation; docs/orbits.md
§5.4).

At sshi-rlc, α = 0.5, β = 3, q_i = 1.9, Γ = 180, N = 4, U* = 13.2 (just above
U*_c = 13.04) time marching from the perturbation ends STATIONARY (not
periodic). Shooting finds a stable period-1 orbit there whose largest
non-trivial Floquet multiplier is real, μ = 0.946 (no complex pair above
0.17: no Neimark–Sacker crossing near). The marched cycle amplitudes approach
the orbit monotonically, each increment μ times the last, and the two
30-cycle windows of the stationarity test agree to 2e-3 while the per-cycle
change of P_e is still above saturation_tol: for a geometric approach with
ratio μ the windows' difference is δ [(μ^-W − 1)/(μ^-1 − 1)]² / W for a
per-cycle change δ, so the stationarity test fires at δ* = 2e-3 W /
[(μ^-W − 1)/(μ^-1 − 1)]² ≈ 1.06e-5 > saturation_tol = 1e-5.
"""

from __future__ import annotations

import numpy as np
import pytest

import piezoflag as pf
from piezoflag.circuits.electrode import ElectrodePair
from piezoflag.circuits.sshi_rlc import SSHIRLCCircuit
from piezoflag.integrate.solution import Status
from piezoflag.params.flag import FlagParams
from piezoflag.params.options import SolverOptions

pytestmark = pytest.mark.slow


def test_stationary_label_is_a_slow_approach_to_a_stable_orbit() -> None:
    flag = FlagParams(u_star=13.2, m_star=0.67, h_star=0.3, c_d=1.8, n_modes=4)
    pairs = (ElectrodePair(circuit=SSHIRLCCircuit(alpha=0.5, beta=3.0)),)
    opts = SolverOptions()
    lc = pf.limit_cycle(flag, pairs, opts)
    # the regime the issue reports: statistically stationary, not periodic
    assert lc.status is Status.STATIONARY and not lc.periodic

    orbit = pf.periodic_orbit(flag, pairs, guess=lc)
    assert orbit.converged and orbit.stable
    mu = orbit.floquet
    others = np.delete(mu, np.argmin(np.abs(mu - 1.0)))
    lead = others[np.argmax(np.abs(others))]
    # the slowest direction is real and inside the unit circle (measured
    # 0.9459); every complex pair is far inside it (measured |mu| <= 0.163)
    assert abs(lead.imag) < 1e-9 and 0.93 < lead.real < 0.96
    cplx = others[np.abs(others.imag) > 1e-9]
    assert np.all(np.abs(cplx) < 0.3)
    # the marched run ends within 0.3 % of the orbit's A (measured 1.6e-3:
    # the part of the approach still to come, ~ dA/(1 - mu))
    assert lc.amplitude == pytest.approx(orbit.cycle.amplitude, rel=3e-3)

    # the approach is monotone and geometric with the orbit's multiplier:
    # no beat (a torus would make the increments change sign)
    cyc = lc.solution.cycles
    amp = cyc[:, 1] - cyc[:, 2]
    d_amp = np.diff(amp)[-60:]
    assert np.all(d_amp > 0.0)
    ratio = d_amp[1:] / d_amp[:-1]
    assert np.allclose(ratio, lead.real, atol=1e-3)  # measured ±6e-5

    # why STATIONARY and not SATURATED: with ratio mu the stationarity test
    # (windows of W cycles agree to stationary_tol) is met at a per-cycle
    # change delta_star above saturation_tol
    w, m = opts.stationary_window, float(lead.real)
    gain = ((m**-w - 1.0) / (m**-1 - 1.0)) ** 2 / w
    delta_star = opts.stationary_tol / gain
    assert delta_star > opts.saturation_tol  # measured 1.06e-5 > 1e-5
    period = np.diff(cyc[:, 0])
    pe = np.diff(cyc[:, 5]) / period  # P_e of each cycle (one pair)
    d_pe = abs(pe[-1] - pe[-2]) / pe[-1]
    assert opts.saturation_tol < d_pe < 1.1 * delta_star  # measured 1.03e-5
