"""The three trigger sources of the switching law (docs/model.md §5.4).

``"pair"`` switches at the extrema of the pair's own Δθ_p, ``"tip"`` at the
extrema of θ(L), the seed paper's rule ([SSHI16] §2.2: the switch closes "when
θ(L) reaches its maximal and minimal values"), ``"voltage"`` at the peaks of
v_p. On the full-length pair Δθ = θ(1) − θ(0) = θ(1): the first two are one
signal. On a partial pair they are not, and the issue's numbers (Δθ over
[0.325, 0.825] lags θ(L) by about 0.4 rad on the uncoupled cycle; switching
0.4 rad early costs about a quarter of the SSHI power under a sine) are
measured here.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import piezoflag as pf
from piezoflag.circuits.sshi import SSHICircuit

PARTIAL = (0.325, 0.825)


def _run(flag, circuit, span=(0.0, 1.0), **opts):
    pair = pf.ElectrodePair(s_minus=span[0], s_plus=span[1], circuit=circuit)
    return pf.limit_cycle(flag, [pair], pf.SolverOptions(**opts))


def test_full_pair_tip_is_pair(paper_flag_small) -> None:
    """Full length: the two triggers give the same limit cycle (1e-12)."""
    a = _run(paper_flag_small, SSHICircuit(alpha=0.1, beta=3.0, trigger="pair"))
    b = _run(paper_flag_small, SSHICircuit(alpha=0.1, beta=3.0, trigger="tip"))
    assert a.saturated and b.saturated
    assert b.efficiency == pytest.approx(a.efficiency, rel=1e-12)
    np.testing.assert_allclose(b.solution.x_end, a.solution.x_end, rtol=0, atol=1e-12)


def _phase(t: np.ndarray, sig: np.ndarray, omega: float) -> float:
    """Phase of the fundamental of ``sig`` (least squares on cos, sin)."""
    basis = np.column_stack([np.cos(omega * t), np.sin(omega * t), np.ones_like(t)])
    c, s, _ = np.linalg.lstsq(basis, sig, rcond=None)[0]
    return math.atan2(-s, c)


def test_partial_pair_lags_the_tip(uncoupled_cycle) -> None:
    """On the uncoupled cycle, Δθ over [0.325, 0.825] lags θ(L) by 0.3–0.5 rad
    (the issue says about 0.4), and the ideal SSHI under a sine switched that
    early loses about a quarter of its power (docs/model.md §5.5.6)."""
    flag, lc = uncoupled_cycle
    sysm = pf.FlagSystem(
        flag,
        (
            pf.ElectrodePair(
                s_minus=PARTIAL[0],
                s_plus=PARTIAL[1],
                circuit=SSHICircuit(alpha=1e-9, beta=1.0),
            ),
        ),
    )
    sol = lc.solution
    keep = sol.t > sol.t[-1] - 5 * 2 * math.pi / lc.omega
    t, x = sol.t[keep], sol.x[keep]
    n = flag.n_modes
    dth = np.array([sysm.electrode_terms(q[:n], q[n : 2 * n])["dtheta"][0] for q in x])
    tip = sol.tip_angle[keep]
    lag = (_phase(t, dth, lc.omega) - _phase(t, tip, lc.omega)) % (2 * math.pi)
    lag = lag - 2 * math.pi if lag > math.pi else lag
    assert 0.3 < -lag < 0.5 or 0.3 < lag < 0.5, lag
    # switching |lag| early under a sine (ω = 1), at the SSHI optimum (Q_i =
    # 1.9): each switch π − |lag| after the previous extremum
    c = SSHICircuit(alpha=1.0, beta=3.558334, switch_delay=math.pi - abs(lag))
    early = pf.simulate_prescribed(c, pf.SineMotion(theta0=1.0, omega=1.0))
    on_time = SSHICircuit(alpha=1.0, beta=3.558334).closed_form(omega=1.0, theta0=1.0)
    loss = 1.0 - early.power / on_time
    assert 0.15 < loss < 0.35, loss


@pytest.mark.slow
def test_partial_pair_triggers_differ_and_switch_on_their_signal(paper_flag) -> None:
    """On [0.325, 0.825] at α = 0.065, β = 4: the tip trigger switches at the
    extrema of θ(L) (to a few steps), the pair trigger at those of Δθ_p; the
    own-pair trigger harvests more (the better engineering choice), both
    close their energy balance to 1 %."""
    out = {}
    for trig in ("tip", "pair"):
        lc = _run(paper_flag, SSHICircuit(alpha=0.065, beta=4.0, trigger=trig), PARTIAL)
        assert lc.saturated and abs(lc.balance_residual) < 1e-2
        assert lc.switches_per_period[0] == pytest.approx(2.0)
        out[trig] = lc
    assert out["pair"].efficiency > 1.2 * out["tip"].efficiency
    lc = out["tip"]
    sol = lc.solution
    ts = sol.events[:, 0]
    rate = sol.tip_angle_rate
    # θ̇(L) changes sign at each switch: sample just before and after
    idx = np.searchsorted(sol.t, ts[(ts > sol.t[1]) & (ts < sol.t[-2])])
    before, after = rate[idx - 1], rate[idx + 1]
    assert np.all(before * after <= 0.0)


@pytest.mark.parametrize("trigger", ["tip", "voltage"])
def test_backends_agree_on_each_trigger(paper_flag_tiny, trigger: str) -> None:
    """The SciPy path reads the same trigger signal: same switch times to
    1e-4 over the first switches of a partial pair."""
    c = SSHICircuit(alpha=0.1, beta=3.0, trigger=trigger)
    ev = {}
    for backend in ("numba", "scipy"):
        lc = _run(paper_flag_tiny, c, PARTIAL, backend=backend, dt=0.005, t_max=60.0)
        ev[backend] = lc.solution.events[:, 0]
    k = min(len(ev["numba"]), len(ev["scipy"]), 8)
    assert k >= 4
    np.testing.assert_allclose(ev["numba"][:k], ev["scipy"][:k], atol=1e-4)
