"""The resolved switch's "quasi-periodic" regime was a slow transient onto a
stable periodic orbit, not a torus (issue #12 validation; docs/orbits.md
§5.4).

At sshi-rlc, α = 0.5, β = 3, q_i = 1.9, Γ = 180, N = 4, U* = 13.2 (just above
U*_c = 13.04) time marching from the perturbation used to end STATIONARY (not
periodic). Shooting finds a stable period-1 orbit there whose largest
non-trivial Floquet multiplier is real, μ = 0.946 (no complex pair above
0.17: no Neimark–Sacker crossing near). The marched cycle amplitudes approach
the orbit monotonically, each increment μ times the last, and the two
30-cycle windows of the stationarity test agree to 2e-3 while the per-cycle
change of P_e is still above saturation_tol: for a geometric approach with
ratio μ the windows' difference is δ [(μ^-W − 1)/(μ^-1 − 1)]² / W for a
per-cycle change δ, so the window test is met at δ* = 2e-3 W /
[(μ^-W − 1)/(μ^-1 − 1)]² ≈ 1.06e-5 > saturation_tol = 1e-5. The
stationarity test now also needs A's changes to reverse sign
(``MIN_REVERSALS``), so the run goes on and saturates on the orbit.
"""

from __future__ import annotations

import numpy as np
import pytest

import piezoflag as pf
from piezoflag.circuits.electrode import ElectrodePair
from piezoflag.circuits.sshi_rlc import SSHIRLCCircuit
from piezoflag.integrate._compiled.cycles import MIN_REVERSALS, _reversals
from piezoflag.integrate.solution import Status
from piezoflag.params.flag import FlagParams
from piezoflag.params.options import SolverOptions

pytestmark = pytest.mark.slow


def test_slow_approach_saturates_on_the_stable_orbit() -> None:
    flag = FlagParams(u_star=13.2, m_star=0.67, h_star=0.3, c_d=1.8, n_modes=4)
    pairs = (ElectrodePair(circuit=SSHIRLCCircuit(alpha=0.5, beta=3.0)),)
    opts = SolverOptions()
    lc = pf.limit_cycle(flag, pairs, opts)
    # the regime the issue reported as STATIONARY is a periodic cycle
    assert lc.status is Status.SATURATED and lc.periodic
    assert lc.period_multiplicity == 1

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
    # the marched cycle's A is within 0.3 % of the orbit's (measured 1.6e-3,
    # the same at the old STATIONARY stop and at saturation: the marching
    # step's discretisation error against the orbit's refined grid; what is
    # left of the approach at saturation is ~1e-5 / (1 - mu) = 2e-4)
    assert lc.amplitude == pytest.approx(orbit.cycle.amplitude, rel=3e-3)

    # the approach is monotone and geometric with the orbit's multiplier:
    # no beat (a torus would make the increments change sign)
    cyc = lc.solution.cycles
    amp = cyc[:, 1] - cyc[:, 2]
    d_amp = np.diff(amp)[-60:]
    assert np.all(d_amp > 0.0)

    # where the window test alone stopped the run before: the first cycle at
    # which the two W-cycle windows agree to stationary_tol; its changes do
    # not reverse, so the stationarity test (MIN_REVERSALS) refuses it
    w, m = opts.stationary_window, float(lead.real)
    period = np.diff(cyc[:, 0])
    pe = np.diff(cyc[:, 5]) / period  # P_e of the cycle ending at row k + 1
    fired = [
        k
        for k in range(2 * w + 1, amp.size)
        if abs(amp[k - w + 1 : k + 1].sum() - amp[k - 2 * w + 1 : k - w + 1].sum())
        <= opts.stationary_tol * amp[k - w + 1 : k + 1].sum()
        and abs(pe[k - w : k].sum() - pe[k - 2 * w : k - w].sum())
        <= opts.stationary_tol * pe[k - w : k].sum()
    ]
    assert fired, "the window test alone would have declared the run stationary"
    k = fired[0]
    assert _reversals(cyc, k, 2 * w - 1) < MIN_REVERSALS
    # up to there each increment is mu times the last (measured ±6e-5)
    d_old = np.diff(amp[k - 2 * w + 1 : k + 1])
    assert np.allclose(d_old[1:] / d_old[:-1], m, atol=1e-3)
    # and it fired while the cycles still changed by more than saturation_tol,
    # at the delta_star that the geometric approach predicts
    gain = ((m**-w - 1.0) / (m**-1 - 1.0)) ** 2 / w
    delta_star = opts.stationary_tol / gain
    assert delta_star > opts.saturation_tol  # measured 1.06e-5 > 1e-5
    d_pe = abs(pe[k - 1] - pe[k - 2]) / pe[k - 1]
    assert opts.saturation_tol < d_pe < 1.2 * delta_star
