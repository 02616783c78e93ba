"""The paper's SSHI trigger ([SSHI16] §2.2: the switch closes "when θ(L)
reaches its maximal and minimal values"): the figures' circuits use it, it is
the own-pair trigger on the full-length electrode, the lag of a partial pair's
Δθ behind θ(L), and the sine cost of switching that early."""

from __future__ import annotations

import ast
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import piezoflag as pf
from piezoflag.circuits.sshi import inversion_from_q_i, p_sshi
from piezoflag.paper import figures
from piezoflag.paper.claims import early_switch_power_ratio
from piezoflag.paper.constants import PAPER_TRIGGER
from piezoflag.paper.figures import FIG3_RUNS, phase_lag

SSHI_CLASSES = {"SSHICircuit", "SSHIRLCCircuit"}


def test_paper_trigger_is_the_tip_angle() -> None:
    """The constant is the tip trigger, and every SSHI circuit that
    paper/figures.py builds passes it (read from the source, so a new call
    that forgets it fails here), and the Fig. 3/4 builder returns it."""
    assert PAPER_TRIGGER == "tip"
    tree = ast.parse(Path(figures.__file__).read_text(encoding="utf-8"))
    calls = [
        n
        for n in ast.walk(tree)
        if isinstance(n, ast.Call)
        and isinstance(n.func, ast.Name)
        and n.func.id in SSHI_CLASSES
    ]
    assert len(calls) >= 5  # Figs. 1d, 2 (two), 3/4 builder (two), 5
    for c in calls:
        kw = {k.arg: k.value for k in c.keywords}
        assert isinstance(kw.get("trigger"), ast.Name), ast.unparse(c)
        assert kw["trigger"].id == "PAPER_TRIGGER", ast.unparse(c)
    kinds = {k for k, _, _ in FIG3_RUNS if k != "standard"} | {"sshi", "sshi_rlc"}
    for k in kinds:
        assert figures._circuit(k, 0.1, 2.0).trigger == PAPER_TRIGGER


@pytest.mark.parametrize("cls", [pf.SSHICircuit, pf.SSHIRLCCircuit])
def test_full_electrode_tip_and_pair_are_one_limit_cycle(paper_flag_tiny, cls) -> None:
    """On the full-length pair Δθ = θ(1) − θ(0) = θ(1): the two triggers are
    one signal, so the limit cycles agree to 1e-12. Not bitwise: the pair's
    signal is a difference of two modal sums whose θ(0) term is round-off, not
    an exact 0 (measured at N = 10, α = 0.065: |Δq| ≤ 1e-14, |Δv| ≤ 3e-14,
    η equal to 3e-15 relative); same time grid and same switch count."""
    kw = {"gamma": 180.0} if cls is pf.SSHIRLCCircuit else {}
    opts = pf.SolverOptions(dt=0.01, t_max=400.0, saturation_tol=1e-6)
    out = {}
    for trig in ("tip", "pair"):
        c = cls(alpha=0.1, beta=3.0, q_i=1.9, trigger=trig, **kw)
        out[trig] = pf.limit_cycle(paper_flag_tiny, [pf.ElectrodePair(circuit=c)], opts)
    a, b = out["tip"], out["pair"]
    assert a.solution.t.shape == b.solution.t.shape
    np.testing.assert_allclose(a.solution.q, b.solution.q, rtol=0, atol=1e-12)
    np.testing.assert_allclose(
        a.solution.voltage, b.solution.voltage, rtol=0, atol=1e-12
    )
    assert abs(a.efficiency - b.efficiency) <= 1e-12 * abs(a.efficiency)


def test_phase_lag_of_a_partial_pair(uncoupled_cycle) -> None:
    """The full pair does not lag θ(L); Δθ over the predictor's [0.325, 0.825]
    lags it by 0.398 rad at N = 10 (measured, QUICK preset): N = 6 is within
    0.02 rad of that (the band allows the mode truncation)."""
    _, base = uncoupled_cycle
    assert abs(phase_lag(base, 0.0, 1.0)) < 1e-12
    assert abs(phase_lag(base, 0.325, 0.825) - 0.398) < 0.02


def _brute_early_ratio(phase: float, gamma: float, beta: float) -> float:
    """⟨v²⟩/β under θ = sin t by time stepping, switch ``phase`` early, at β."""

    def rhs(t, v):
        return [-v[0] / beta - math.cos(t)]

    v, t0, acc = 0.0, 0.5 * math.pi - phase, []
    for k in range(40):  # 20 periods, the last 10 averaged
        sol = solve_ivp(
            rhs, (t0, t0 + math.pi), [v], rtol=1e-11, atol=1e-13, dense_output=True
        )
        if k >= 20:
            tt = np.linspace(t0, t0 + math.pi, 2001)
            acc.append(np.trapezoid(sol.sol(tt)[0] ** 2, tt) / (math.pi * beta))
        v, t0 = -gamma * sol.y[0, -1], t0 + math.pi
    return float(np.mean(acc))


def test_early_switch_power_ratio_matches_time_stepping() -> None:
    """The closed form of the early-switch cost against an event-by-event
    integration of v' = −v/β − θ' at the on-time optimal β (x_opt = 3.558,
    [SSHI16]/docs/model.md §5.5) and the re-optimised one: the issue's
    "0.4 rad early costs about a quarter" is 27 %. Tolerance 1e-6 (the two
    quadratures)."""
    g = inversion_from_q_i(1.9)
    x_opt = pf.SSHICircuit(alpha=0.1, beta=1.0, q_i=1.9).optimal_x()
    p0 = _brute_early_ratio(0.0, g, x_opt)
    p4 = _brute_early_ratio(0.4, g, x_opt)
    assert abs(p0 - float(p_sshi(x_opt, g))) < 1e-6
    r = early_switch_power_ratio(0.4, g)
    assert r >= p4 / p0 - 1e-6  # the re-optimised load can only do better
    assert abs(r - p4 / p0) < 5e-3  # ... and barely does (β moves by 11 %)
    assert abs(r - 0.728) < 1e-3
    assert early_switch_power_ratio(0.0, g) == pytest.approx(1.0, abs=1e-12)
