"""Coupled flag + circuits: weak-coupling oracles (6.2), (6.3), T16, several pairs."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from piezoflag import (
    ElectrodePair,
    SolverOptions,
    SSHICircuit,
    SSHIRLCCircuit,
    StandardCircuit,
)
from piezoflag.analysis.limit_cycle import limit_cycle
from piezoflag.circuits.sshi import sshi_power_ratio

OPTS = SolverOptions(saturation_tol=1e-7)


def _harmonics(t: np.ndarray, sig: np.ndarray, omega: float, kmax: int = 7):
    """Complex Fourier amplitudes Θ_k of sig over whole periods at the end."""
    T = 2 * np.pi / omega
    m = t >= t[-1] - 4 * T  # the last four (saturated) periods
    tt, ss = t[m], sig[m]
    amps = []
    for k in range(1, kmax + 1):
        e = np.exp(-1j * k * omega * tt)
        amps.append(2 * np.trapezoid(ss * e, tt) / (tt[-1] - tt[0]))
    return np.array(amps)


@pytest.mark.parametrize("beta", [0.5, 0.9, 2.0])
def test_weak_coupling_power_formula(paper_flag_small, beta: float) -> None:
    """MODEL.md (6.2): ⟨P⟩ = (α²/(2U*²ℓ))|Θ|²ω²β/(1+ω²β²) at weak coupling,
    evaluated on the simulated θ(1, t). The first harmonic alone agrees within
    a few percent (spec: 2–3 % at α = 0.1); summing the odd harmonics
    (the same formula at kω) closes it to 0.5 %."""
    alpha = 0.05
    lc = limit_cycle(
        paper_flag_small,
        [ElectrodePair(circuit=StandardCircuit(alpha=alpha, beta=beta))],
        OPTS,
    )
    sol = lc.solution
    th = _harmonics(sol.t, sol.tip_angle, lc.omega)
    k = np.arange(1, len(th) + 1)
    w = k * lc.omega
    pk = (
        alpha**2 / (2 * 14.5**2) * np.abs(th) ** 2 * w**2 * beta / (1 + (w * beta) ** 2)
    )
    assert pk[0] == pytest.approx(lc.power, rel=0.03)
    assert pk.sum() == pytest.approx(lc.power, rel=5e-3)


def test_weak_coupling_sshi_gain(paper_flag_small) -> None:
    """MODEL.md (6.3): at weak coupling (α = 0.05) the coupled SSHI/standard
    power ratio at the same β follows the closed form for sinusoidal motion.

    Near threshold (U* = 13, A = 0.18) θ(1, t) is close to a sine and the
    ratio (at equal tip-angle amplitude) matches (6.3) to 1 % (measured 0.9 %;
    0.3 % at U* = 12.8). At the paper's point (A = 0.71) the waveform's
    harmonics lower the SSHI gain by 8 %; there the coupled ratio is checked
    against the prescribed-motion circuit driven by the simulated θ(1, t)
    itself (measured 0.2 %).
    """
    from piezoflag.circuits.motion import SampledMotion
    from piezoflag.circuits.prescribed import simulate_prescribed

    alpha, beta = 0.05, 3.0
    g = SSHICircuit(alpha=alpha, beta=beta).gamma_inv
    near = dataclasses.replace(paper_flag_small, u_star=13.0)
    res = {}
    for flag in (near, paper_flag_small):
        std = limit_cycle(
            flag, [ElectrodePair(circuit=StandardCircuit(alpha=alpha, beta=beta))], OPTS
        )
        sshi = limit_cycle(
            flag, [ElectrodePair(circuit=SSHICircuit(alpha=alpha, beta=beta))], OPTS
        )
        assert std.saturated and sshi.saturated
        assert abs(sshi.amplitude / std.amplitude - 1) < 5e-3  # dynamics unchanged
        res[flag.u_star] = (std, sshi)
    std, sshi = res[13.0]
    measured = sshi.power / std.power * (std.tip_angle_max / sshi.tip_angle_max) ** 2
    assert measured == pytest.approx(sshi_power_ratio(beta * std.omega, g), rel=0.02)
    std, sshi = res[14.5]
    sol = std.solution
    m = sol.t >= sol.t[-1] - 12.0 / std.frequency
    motion = SampledMotion(t=sol.t[m] - sol.t[m][0], theta=sol.tip_angle[m])
    p_std = simulate_prescribed(
        StandardCircuit(alpha=alpha, beta=beta), motion, u_star=14.5
    )
    p_sshi = simulate_prescribed(
        SSHICircuit(alpha=alpha, beta=beta), motion, u_star=14.5
    )
    assert std.power == pytest.approx(p_std.power, rel=1e-5)
    assert sshi.power / std.power == pytest.approx(p_sshi.power / p_std.power, rel=0.01)


@pytest.mark.parametrize("kind", ["sshi", "sshi-rlc"])
@pytest.mark.spec("T16")
def test_t16_two_switches_per_period_strong_coupling(
    paper_flag_small, kind: str
) -> None:
    """T16: under strong coupling (α = 0.5) the chatter guard keeps exactly two
    switches per flapping period, counted over the averaged cycles and over the
    whole log after the transient."""
    c = (
        SSHICircuit(alpha=0.5, beta=4.0, q_i=1.9)
        if kind == "sshi"
        else SSHIRLCCircuit(alpha=0.5, beta=4.0, q_i=1.9, gamma=180.0)
    )
    lc = limit_cycle(paper_flag_small, [ElectrodePair(circuit=c)], SolverOptions())
    assert lc.saturated
    assert lc.switches_per_period == (2.0,)
    sol = lc.solution
    cyc = sol.cycles
    t0, t1 = cyc[len(cyc) // 2, 0], cyc[-1, 0]
    counts = cyc[len(cyc) // 2 :, -1]
    n_cycles = len(counts) - 1
    assert counts[-1] - counts[0] == 2 * n_cycles
    ev = sol.events
    jumps = ev[(ev[:, 0] > t0) & (ev[:, 0] <= t1)]
    if kind == "sshi":
        # inversions alternate in sign: v_before changes sign at every switch
        assert np.all(np.sign(jumps[1:, 2]) != np.sign(jumps[:-1, 2]))


def test_without_guard_the_switch_chatters(paper_flag_small) -> None:
    """With the amplitude hysteresis off, strong coupling re-triggers the switch
    right after an inversion (the kick of the piezo moment makes dΔθ/dt cross
    zero again, MODEL.md §5.5): double inversions v → γ²v appear. The default
    guard keeps the switches a half period apart."""
    c = SSHICircuit(alpha=0.5, beta=4.0, q_i=1.9, hysteresis=0.0)
    bad = limit_cycle(
        paper_flag_small, [ElectrodePair(circuit=c)], SolverOptions(t_max=300)
    )
    good = limit_cycle(
        paper_flag_small,
        [ElectrodePair(circuit=SSHICircuit(alpha=0.5, beta=4.0))],
        SolverOptions(t_max=300),
    )
    half_period = 0.5 / good.frequency
    gaps_bad = np.diff(bad.solution.events[:, 0])
    gaps_good = np.diff(good.solution.events[20:, 0])
    assert np.min(gaps_bad) < 0.05 * half_period
    assert np.min(gaps_good) > 0.8 * half_period


def test_two_pairs_with_different_circuits(paper_flag_small) -> None:
    """Several pairs, each with its own circuit: powers add, balance closes."""
    pairs = [
        ElectrodePair(
            s_minus=0.0, s_plus=0.5, circuit=StandardCircuit(alpha=0.3, beta=0.9)
        ),
        ElectrodePair(
            s_minus=0.5, s_plus=1.0, circuit=SSHICircuit(alpha=0.3, beta=3.0)
        ),
    ]
    lc = limit_cycle(paper_flag_small, pairs, OPTS)
    assert lc.saturated
    assert lc.power == pytest.approx(sum(lc.power_per_pair), rel=1e-12)
    assert lc.switches_per_period == (0.0, 2.0)
    assert abs(lc.balance_residual) < 0.01
    assert np.isnan(lc.inversion[0]) and lc.inversion[1] == pytest.approx(
        0.437475, abs=1e-6
    )


def test_switch_log_and_timing_options(paper_flag_small) -> None:
    """The switch log records each inversion at an extremum of θ(1, t); the
    voltage trigger and a detection delay change the circuit as CIRCUITS.md
    §2.6 predicts at weak coupling (voltage-peak trigger ≈ −34 % at x ≈ 3.56;
    a delay of +0.1 rad ≈ +2.9 %)."""
    alpha, beta = 0.05, 3.0
    base = limit_cycle(
        paper_flag_small,
        [ElectrodePair(circuit=SSHICircuit(alpha=alpha, beta=beta))],
        OPTS,
    )
    sol = base.solution
    ev = sol.events[-6:]
    g = SSHICircuit(alpha=alpha, beta=beta).gamma_inv
    np.testing.assert_allclose(ev[:, 3], -g * ev[:, 2], rtol=1e-12)
    np.testing.assert_allclose(ev[:, 4], 0.5 * (1 - g * g) * ev[:, 2] ** 2, rtol=1e-12)
    # each switch sits at an extremum of θ(1): θ̇(1) changes sign there
    th_rate = np.interp(ev[:, 0], sol.t, sol.tip_angle_rate)
    assert np.max(np.abs(th_rate)) < 2e-3 * np.max(np.abs(sol.tip_angle_rate))
    volt = limit_cycle(
        paper_flag_small,
        [ElectrodePair(circuit=SSHICircuit(alpha=alpha, beta=beta, trigger="voltage"))],
        OPTS,
    )
    assert volt.switches_per_period == (2.0,)
    assert volt.power / base.power < 0.8
    delay = 0.1 / base.omega
    late = limit_cycle(
        paper_flag_small,
        [
            ElectrodePair(
                circuit=SSHICircuit(alpha=alpha, beta=beta, switch_delay=delay)
            )
        ],
        OPTS,
    )
    assert late.power / base.power - 1 == pytest.approx(0.029, abs=0.01)
    d_ev = late.solution.events[-4:, 0]
    ref = base.solution.events[-40:, 0]
    # the delayed switches sit `delay` after the base switches (same cycle phase)
    shift = np.min(np.abs(d_ev[:, None] - ref[None, :] - delay), axis=1)
    assert np.max(shift) < 0.05
    lock = limit_cycle(
        paper_flag_small,
        [
            ElectrodePair(
                circuit=SSHICircuit(
                    alpha=alpha, beta=beta, lockout=0.75 / base.frequency
                )
            )
        ],
        OPTS,
    )
    gaps = np.diff(lock.solution.events[:, 0])
    assert np.min(gaps) >= 0.75 / base.frequency - 1e-9


def test_resolved_switch_converges_to_ideal_in_coupled_flag(paper_flag_small) -> None:
    """sshi-rlc → sshi as Γ grows, in the coupled flag at weak coupling, with
    the first-order excess of CIRCUITS.md §2.4 (≈ 0.55 ω/Γ at Q_i = 1.9)."""
    alpha, beta = 0.05, 3.0
    ideal = limit_cycle(
        paper_flag_small,
        [ElectrodePair(circuit=SSHICircuit(alpha=alpha, beta=beta))],
        OPTS,
    )
    gammas = np.array([60.0, 120.0, 240.0])
    exc = []
    for G in gammas:
        c = SSHIRLCCircuit(alpha=alpha, beta=beta, gamma=float(G))
        lc = limit_cycle(paper_flag_small, [ElectrodePair(circuit=c)], OPTS)
        exc.append(lc.power / ideal.power - 1)
    exc = np.array(exc)
    slope = np.polyfit(np.log(gammas), np.log(exc), 1)[0]
    assert slope == pytest.approx(-1.0, abs=0.15)
    coef = exc * gammas / ideal.omega
    assert coef[-1] == pytest.approx(0.55, rel=0.2)
