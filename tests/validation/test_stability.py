"""Linear stability: T9, T10, T11 of MODEL.md §10 and the paper's threshold."""

from __future__ import annotations

import math

import numpy as np
import pytest

from piezoflag import (
    FlagParams,
    FlagSystem,
    SolverOptions,
    critical_velocity,
    leading_mode,
    simulate,
)


@pytest.mark.spec("T9")
def test_t9_pipe_equivalence() -> None:
    """T9: with 𝓜 = 1 (β_pipe = 0.5) the model is the cantilevered pipe
    conveying fluid; u_pipe,c = U*_c √𝓜 ≈ 9.32 (Gregory & Païdoussis 1966,
    MODEL.md §6.3), tolerance 1e-3 relative."""
    flag = FlagParams(u_star=5.0, m_star=4.0 / math.pi, h_star=1.0, n_modes=10)
    assert flag.added_mass == pytest.approx(1.0, rel=1e-14)
    th = critical_velocity(flag)
    assert th.u_star_c * math.sqrt(flag.added_mass) == pytest.approx(9.32, rel=1e-3)


@pytest.mark.spec("T10")
def test_t10_threshold_independent_of_drag(make_paper_flag) -> None:
    """T10: the drag is quadratic, so U*_c does not depend on C_d (1e-10).
    (critical_velocity scans U*: only the flag's other parameters matter.)"""
    a = critical_velocity(make_paper_flag(c_d=0.0, n_modes=8))
    b = critical_velocity(make_paper_flag(c_d=2.0, n_modes=8))
    assert abs(a.u_star_c - b.u_star_c) <= 1e-10 * a.u_star_c


def test_paper_point_is_above_threshold(paper_flag, std_pair) -> None:
    """[SSHI16] §2.1: U* = 14.5 is "just above the instability threshold" at
    M* = 0.67. Measured with H* = 0.3 (the seed's flag): U*_c = 12.62, so the
    operating point is unstable (15 % above threshold)."""
    th = critical_velocity(paper_flag)
    assert th.u_star_c < 14.5
    assert th.u_star_c == pytest.approx(12.617, abs=2e-3)
    # piezo coupling with a resistive load barely moves it at α = 0.065
    pair = std_pair
    th2 = critical_velocity(paper_flag, [pair])
    assert abs(th2.u_star_c - th.u_star_c) < 0.01


def test_threshold_converged_in_n(make_paper_flag) -> None:
    """MODEL.md §5.1: the linear threshold is within 0.05 % of its converged
    value for N ≥ 5."""
    ref = critical_velocity(make_paper_flag(n_modes=14))
    for n in (6, 8, 10):
        th = critical_velocity(make_paper_flag(n_modes=n))
        assert abs(th.u_star_c / ref.u_star_c - 1) < 5e-4


@pytest.mark.spec("T11")
def test_t11_growth_rate_of_tiny_nonlinear_run(make_paper_flag, std_pair) -> None:
    """T11: a tiny-amplitude nonlinear run grows at the leading linear rate (2 %)."""
    flag = make_paper_flag(n_modes=8)
    pair = std_pair
    lin = leading_mode(flag, [pair])
    sysm = FlagSystem(flag, (pair,))
    sol = simulate(
        sysm, SolverOptions(dt=0.01, t_max=60.0, t_min=60.0, perturbation=1e-7)
    )
    y = sol.tip_deflection
    t = sol.t
    # peaks of |y(1,t)| after the initial transient of the stable modes
    k = np.where((y[1:-1] > y[:-2]) & (y[1:-1] > y[2:]) & (t[1:-1] > 15.0))[0] + 1
    slope = np.polyfit(t[k], np.log(y[k]), 1)[0]
    assert slope == pytest.approx(lin.growth_rate, rel=0.02)
    period = np.mean(np.diff(t[k]))
    assert 2 * np.pi / period == pytest.approx(lin.omega, rel=0.02)
