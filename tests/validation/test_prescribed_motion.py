"""simulate_prescribed against the exact periodic states of CIRCUITS.md §2.

The grid is that of CIRCUITS.md §2.5 (x in {0.5, 1, 3.558334, 10} x gamma in
{0, 0.437475, 0.8} x omega in {1, 6}). Tolerance 1e-9 relative (the brief asks
for 1e-6; the exact propagator reaches ~1e-15).
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

import piezoflag as pf
from piezoflag.circuits.motion import SampledMotion, SineMotion
from piezoflag.circuits.prescribed import closed_form_power, simulate_prescribed
from piezoflag.circuits.sshi import SSHICircuit, inversion_from_q_i, p_sshi
from piezoflag.circuits.sshi_rlc import SSHIRLCCircuit
from piezoflag.circuits.standard import StandardCircuit, p_standard

G19 = inversion_from_q_i(1.9)
XOPT = 3.558334
GRID = list(itertools.product((0.5, 1.0, XOPT, 10.0), (0.0, 0.437475, 0.8), (1.0, 6.0)))


@pytest.mark.parametrize(
    ("x", "omega"), [(x, w) for x in (0.5, 1.0, XOPT, 10.0) for w in (1.0, 6.0)]
)
def test_standard_vs_closed_form(x: float, omega: float) -> None:
    """CIRCUITS.md §2.1: P = alpha^2 theta0^2 omega x/(2(1+x^2)); 1e-9 relative."""
    c = StandardCircuit(alpha=0.7, beta=x / omega)
    m = SineMotion(theta0=0.3, omega=omega)
    r = simulate_prescribed(c, m)
    exact = 0.49 * 0.09 * omega * p_standard(x)
    assert r.converged
    assert r.power == pytest.approx(exact, rel=1e-9)
    # no switch: all the input power is harvested (energy balance)
    assert r.power_in == pytest.approx(r.power, rel=1e-9)
    assert len(r.switches) == 0


@pytest.mark.spec("T14")
@pytest.mark.parametrize(("x", "gamma", "omega"), GRID)
def test_sshi_vs_closed_form(x: float, gamma: float, omega: float) -> None:
    """CIRCUITS.md §2.2 power, V_M and loss; MODEL.md (5.4). 1e-9 relative."""
    c = SSHICircuit(alpha=1.0, beta=x / omega, inversion=gamma)
    r = simulate_prescribed(c, SineMotion(theta0=1.0, omega=omega))
    assert r.converged
    assert r.power == pytest.approx(omega * p_sshi(x, gamma), rel=1e-9)
    e = math.exp(-math.pi / x)
    vm = x * x * (1 + e) / ((1 + x * x) * (1 - gamma * e))
    np.testing.assert_allclose(np.abs(r.switches.v_before), vm, rtol=1e-9)
    np.testing.assert_allclose(
        r.switches.v_after, -gamma * r.switches.v_before, rtol=1e-14
    )
    # P_in = P + (1 - g^2) V_M^2 omega/(2 pi)   (CIRCUITS.md §2.2 bookkeeping)
    loss = (1 - gamma**2) * vm**2 * omega / (2 * math.pi)
    assert r.switch_loss == pytest.approx(loss, rel=1e-9)
    assert r.power_in == pytest.approx(r.power + loss, rel=1e-9)
    assert abs(r.energy_residual) < 1e-10
    # exactly two switches per period, at the extrema of theta
    assert r.switches_per_period == 2.0
    phase = np.mod(omega * r.switches.times, math.pi)
    np.testing.assert_allclose(phase, math.pi / 2, atol=1e-12)


@pytest.mark.spec("T14")
@pytest.mark.parametrize(("u_star", "ell"), [(1.0, 1.0), (14.5, 1.0), (3.0, 0.4)])
def test_flag_units_scaling(u_star: float, ell: float) -> None:
    """MODEL.md (2.4)/(6.2): coupling alpha/(U* ell), P = ell<v^2>/beta, so
    P = alpha^2 theta0^2 omega p(x)/(U*^2 ell). 1e-9 relative; phase-invariant."""
    c = SSHICircuit(alpha=0.065, beta=1.3, q_i=1.9)
    m = SineMotion(theta0=0.25, omega=2.2, phase=0.7)
    r = simulate_prescribed(c, m, u_star=u_star, ell=ell)
    scale = 0.065**2 * 0.25**2 * 2.2 / (u_star**2 * ell)
    assert r.power == pytest.approx(scale * p_sshi(1.3 * 2.2, G19), rel=1e-9)
    assert closed_form_power(c, m, u_star=u_star, ell=ell) == pytest.approx(
        r.power, rel=1e-9
    )
    assert abs(r.energy_residual) < 1e-10


def test_rlc_regression_values() -> None:
    """CIRCUITS.md §4 regression (match, I = 0) at x = 3.558334; 1e-6 relative."""
    ref = {50: 0.48404909, 150: 0.48098799, 180: 0.48071115, 500: 0.47980292}
    for ratio, p_ref in ref.items():
        for omega in (1.0, 6.0):  # p depends only on (x, Q_i, Gamma/omega), §2.4
            c = SSHIRLCCircuit(
                alpha=1.0, beta=XOPT / omega, q_i=1.9, gamma=ratio * omega
            )
            r = simulate_prescribed(c, SineMotion(theta0=1.0, omega=omega))
            assert r.converged
            assert r.power / omega == pytest.approx(p_ref, rel=1e-6)
            assert r.switches_per_period == 2.0
            assert abs(r.energy_residual) < 1e-10  # r I^2 loss closes the balance
            np.testing.assert_allclose(
                r.switch_loss * r.averaging_time,
                r.switches.energy_lost.sum(),
                rtol=1e-12,
            )


def test_ode_propagator_matches_exact() -> None:
    """The DOP853 propagator (rtol 1e-12) agrees with the exact one: 1e-9."""
    m = SineMotion(theta0=1.0, omega=1.0)
    for c in (
        SSHICircuit(alpha=1.0, beta=XOPT, q_i=1.9),
        SSHIRLCCircuit(alpha=1.0, beta=XOPT, q_i=1.9, gamma=50.0),
    ):
        a = simulate_prescribed(c, m, method="exact")
        b = simulate_prescribed(c, m, method="ode")
        assert b.method == "ode" and a.method == "exact"
        assert b.power == pytest.approx(a.power, rel=1e-9)
        assert b.power_in == pytest.approx(a.power_in, rel=1e-9)


def test_voltage_trigger_costs_34_percent() -> None:
    """CIRCUITS.md §2.6: voltage-peak triggering switches 0.475 rad early and
    costs -34 % at x = 3.56 (Q_i = 1.9). Checked to +-0.5 %; timing to 2e-3 rad."""
    m = SineMotion(theta0=1.0, omega=1.0)
    c = SSHICircuit(alpha=1.0, beta=XOPT, q_i=1.9, trigger="voltage")
    r = simulate_prescribed(c, m)
    assert r.converged and r.switches_per_period == 2.0
    loss = r.power / p_sshi(XOPT, G19) - 1
    assert loss == pytest.approx(-0.34, abs=0.005)
    early = math.pi / 2 - np.mod(r.switches.times, math.pi)
    np.testing.assert_allclose(early, 0.475, atol=2e-3)
    assert abs(r.energy_residual) < 1e-10


def test_switch_delay_sensitivity() -> None:
    """CIRCUITS.md §2.6 table: inversion 0.1 rad late gives +2.94 %, the
    optimum phi = +0.204 rad gives +3.99 % (printed digits, +-5e-5)."""
    m = SineMotion(theta0=1.0, omega=1.0)
    for delay, gain in ((0.1, 0.0294), (0.204, 0.0399), (0.01, 0.0038)):
        c = SSHICircuit(alpha=1.0, beta=XOPT, q_i=1.9, switch_delay=delay)
        r = simulate_prescribed(c, m)
        assert r.power / p_sshi(XOPT, G19) - 1 == pytest.approx(gain, abs=5e-5)


def test_sampled_sine_matches_sine(tmp_path) -> None:
    """A CSV record of a sampled sine (64 points/period, 14 periods) gives the
    sine result: spline error ~ h^4, checked to 1e-5 relative."""
    omega = 1.3
    t = np.linspace(0.0, 14 * 2 * math.pi / omega, 14 * 64 + 1)
    f = tmp_path / "motion.csv"
    f.write_text(
        "# sampled sine, omega=1.3\nt,theta\n"
        + "".join(f"{float(a)!r},{0.2 * math.sin(omega * a)!r}\n" for a in t)
    )
    m = SampledMotion.from_csv(f)
    for c in (
        SSHICircuit(alpha=1.0, beta=XOPT / omega, q_i=1.9),
        StandardCircuit(alpha=1.0, beta=2.0),
    ):
        r = simulate_prescribed(c, m)
        exact = closed_form_power(c, SineMotion(theta0=0.2, omega=omega))
        assert r.method == "ode"
        assert r.power == pytest.approx(exact, rel=1e-5)
        assert abs(r.energy_residual) < 1e-8
    assert r.converged


def test_lockout_and_hysteresis_filter_chatter() -> None:
    """CIRCUITS.md §3.3: a small ripple near each extremum would re-trigger;
    amplitude hysteresis keeps exactly 2 switches per period (ideal SSHI)."""
    t = np.linspace(0.0, 8 * 2 * math.pi, 8 * 200 + 1)
    th = np.sin(t) + 0.01 * np.sin(15 * t)  # adds extra extrema near the peaks
    m = SampledMotion(t=t, theta=th)
    r = simulate_prescribed(
        SSHICircuit(alpha=1.0, beta=3.0, q_i=1.9, hysteresis=0.5), m, rtol=1e-9
    )
    assert r.switches_per_period == 2.0
    assert r.n_switches_total == 16  # one per extremum: 16 in 8 periods
    r0 = simulate_prescribed(
        SSHICircuit(alpha=1.0, beta=3.0, q_i=1.9, hysteresis=0.0), m, rtol=1e-9
    )
    assert r0.n_switches_total > 2 * r.n_switches_total
    assert r0.power < 0.8 * r.power  # chatter scrambles the inversions


#: MODEL.md §8.1-6: (β, γ, the closed form (6.3) as printed, the prototype's
#: integration as printed), units α/U* = Θ = ℓ = 1, Δθ = cos t.
ORACLE_8_1_6 = [
    (1.0, 0.7, "0.372047", 0.372038),
    (3.0, 0.7, "0.724087", 0.724060),
    (1.0, 0.0, "0.289714", 0.289697),
]


@pytest.mark.spec("T14")
@pytest.mark.parametrize("method", ["exact", "ode"])
@pytest.mark.parametrize(
    ("beta", "gamma", "formula", "prototype"),
    ORACLE_8_1_6,
    ids=[f"beta{b}-gamma{g}" for b, g, _, _ in ORACLE_8_1_6],
)
def test_t14_sshi_oracle_numbers(
    beta: float, gamma: float, formula: str, prototype: float, method: str
) -> None:
    """T14 (MODEL.md §10; data of §8.1-6): the SSHI circuit alone, driven by the
    prescribed Δθ = cos t, harvests the closed-form power (6.3).

    The closed form is checked to its printed digits (half a unit of the 6th
    decimal); the integrated power, by the exact propagator and by DOP853
    (``method="ode"``), to the spec's 1e-4 relative (measured ≲ 2e-6: the
    difference is the printed rounding). The prototype's own integration
    (printed in §8.1-6) is within the same 1e-4 of the formula.
    """
    c = pf.SSHICircuit(alpha=1.0, beta=beta, inversion=gamma)
    closed = pf.p_sshi(beta, gamma)  # x = ωβ with ω = 1
    assert abs(closed - float(formula)) <= 0.5e-6
    # Δθ = cos t = sin(t + π/2): the phase of the drive does not change the power
    r = pf.simulate_prescribed(
        c, pf.SineMotion(theta0=1.0, omega=1.0, phase=math.pi / 2), method=method
    )
    assert r.converged and r.method == method
    assert r.power == pytest.approx(float(formula), rel=1e-4)
    assert r.power == pytest.approx(closed, rel=1e-4)
    assert r.switches_per_period == 2.0
    assert prototype == pytest.approx(closed, rel=1e-4)
