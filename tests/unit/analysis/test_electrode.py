"""Electrode placement (analysis/electrode.py): predictor and optimiser.

Fast tests at N = 6 (MODEL.md §5.1: tests may use fewer modes; the limit
cycle at the paper's point changes by ~0.3 % from N = 6 to 10 at weak
coupling). No randomness is involved (the searches are deterministic).
"""

from __future__ import annotations

import math

import pytest

from piezoflag import SSHICircuit, StandardCircuit, limit_cycle
from piezoflag.analysis.electrode import (
    angle_harmonic,
    contiguous_pairs,
    coupled_start,
    optimal_x,
    optimize_electrode,
    predict_electrode,
)


def test_harmonic_tip_matches_tip_angle(uncoupled_cycle):
    """Θ(1) is the first harmonic of θ(L, t): |Θ(1)| ≈ half the θ(L) swing.

    θ(L) is nearly sinusoidal at the paper's point but slightly flattened by a
    third harmonic: measured |Θ(1)| = 1.032 × (max − min)/2 at N = 6 (1.03 at
    N = 10). Pinned to ±0.01 (harmonic content changes little with N).
    """
    _flag, lc = uncoupled_cycle
    s, th, omega = angle_harmonic(lc)
    assert s[0] == 0.0 and s[-1] == 1.0
    assert abs(th[0]) < 1e-12  # clamped: θ(0) = 0
    sw = lc.solution.tip_angle[lc.solution.t > lc.solution.t[-1] - 20]
    assert abs(abs(th[-1]) / (0.5 * (sw.max() - sw.min())) - 1.032) < 0.01
    assert abs(omega - 2 * math.pi * lc.frequency) / omega < 1e-3


def test_predictor_geometry_and_circuit_independence(uncoupled_cycle):
    """J = |ΔΘ|²/ℓ is circuit independent; β_opt = x_opt/ω (CIRCUITS.md §2.3).

    Pinned: [s⁻, s⁺] = [0.325, 0.825], gain 2.01 measured at N = 10; at N = 6
    the optimum moves by < 0.03 (grid step 0.005).
    """
    flag, lc = uncoupled_cycle
    ps = predict_electrode(flag, StandardCircuit(alpha=0.1, beta=1.0), base=lc)
    pi = predict_electrode(flag, SSHICircuit(alpha=0.1, beta=1.0, q_i=1.9), base=lc)
    assert (ps.s_minus, ps.s_plus) == (pi.s_minus, pi.s_plus)
    assert abs(ps.s_minus - 0.325) < 0.03 and abs(ps.s_plus - 0.825) < 0.03
    assert 1.9 < ps.gain < 2.1
    assert abs(ps.beta * ps.omega - 1.0) < 1e-12
    assert (
        abs(pi.beta * pi.omega - optimal_x(pi_c := SSHICircuit(alpha=0.1, beta=1.0)))
        < 1e-9
    )
    assert pi_c.q_i == 1.9
    two = predict_electrode(
        flag, StandardCircuit(alpha=0.1, beta=1.0), n_pairs=2, base=lc
    )
    assert len(two.splits) == 1 and two.objective > ps.objective_full


def test_optimizer_improves_on_start(uncoupled_cycle):
    """Nelder–Mead from the predictor never returns worse than its start."""
    flag, lc = uncoupled_cycle
    c = StandardCircuit(alpha=0.1, beta=1.0)
    pred = predict_electrode(flag, c, base=lc)
    opt = optimize_electrode(flag, c, grid="none", maxfev=8, prediction=pred)
    start = limit_cycle(flag, pred.pairs(c), x0=opt.result.solution.x_end)
    assert opt.efficiency >= start.efficiency * (1 - 1e-3)
    assert opt.n_evaluations <= 8 + 2
    assert 0.0 <= opt.s_minus < opt.s_plus <= 1.0


def test_quadratic_search_from_a_neighbour_start(uncoupled_cycle):
    """``method="quadratic"`` (COBYQA) from a continuation start off the
    optimum (as Fig. 4 starts each α from the previous one's optimum and
    final state) starts exactly there and improves on it within its budget."""
    flag, lc = uncoupled_cycle
    c = StandardCircuit(alpha=0.1, beta=1.0)
    pred = predict_electrode(flag, c, base=lc)
    start = (pred.s_minus + 0.06, pred.s_plus - 0.04, 1.3 * pred.beta)
    opt = optimize_electrode(
        flag,
        c,
        method="quadratic",
        start=start,
        x0=coupled_start(lc, flag, 1),
        maxfev=9,
        prediction=pred,
    )
    (sm, sp, b), *_ = opt.history[0]["pairs"]
    assert abs(sm - start[0]) < 1e-12 and abs(sp - start[1]) < 1e-12
    assert abs(b / start[2] - 1) < 1e-12
    assert opt.efficiency > opt.history[0]["efficiency"]
    assert opt.n_evaluations <= 9
    with pytest.raises(ValueError, match="method"):
        optimize_electrode(flag, c, method="powell", prediction=pred)
    with pytest.raises(ValueError, match="start"):
        optimize_electrode(flag, c, start=(0.2, 0.8), prediction=pred)


def test_bad_arguments(uncoupled_cycle):
    flag, lc = uncoupled_cycle
    with pytest.raises(ValueError, match="n_pairs"):
        predict_electrode(
            flag, StandardCircuit(alpha=0.1, beta=1.0), n_pairs=0, base=lc
        )
    with pytest.raises(ValueError, match="grid"):
        optimize_electrode(flag, StandardCircuit(alpha=0.1, beta=1.0), grid="coarse")
    with pytest.raises(ValueError, match="one beta per pair"):
        contiguous_pairs(StandardCircuit(alpha=0.1, beta=1.0), (0.5,), (1.0,))


def test_predictor_takes_every_registered_circuit(uncoupled_cycle) -> None:
    """The weak-coupling predictor asks a resonant load for its power at the
    flapping frequency (its p depends on ω as well as on x) and a DC circuit
    for its c_store → ∞ closed form; the predicted optimal β is x_opt/ω."""
    from piezoflag.analysis.electrode import optimal_x, predict_electrode
    from piezoflag.circuits.registry import CIRCUIT_KINDS

    flag, lc = uncoupled_cycle
    for kind, cls in CIRCUIT_KINDS.items():
        c = cls(alpha=0.065, beta=1.0)
        if kind.startswith("rl-"):
            c = cls(alpha=0.065, beta=1.0, omega_0=1.3 * lc.omega)
        pred = predict_electrode(flag, c, base=lc)
        assert 0.0 <= pred.s_minus < pred.s_plus <= 1.0, kind
        assert pred.efficiency > 0, kind
        if kind != "sece":
            assert pred.beta == pytest.approx(
                optimal_x(c, lc.omega) / lc.omega, rel=1e-6
            )
