"""Electrode placement: weak-coupling predictor (MODEL.md §6.4) and optimiser.

Fast tests at N = 6 (MODEL.md §5.1: tests may use fewer modes; the limit
cycle at the paper's point changes by ~0.3 % from N = 6 to 10 at weak
coupling). No randomness is involved (the searches are deterministic).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from piezoflag.analysis.electrode import (
    angle_harmonic,
    contiguous_pairs,
    optimal_x,
    optimize_electrode,
    predict_electrode,
)
from piezoflag.analysis.limit_cycle import limit_cycle
from piezoflag.circuits.electrode import ElectrodePair
from piezoflag.circuits.sshi import SSHICircuit
from piezoflag.circuits.standard import StandardCircuit
from piezoflag.paper.claims import table2_groups


@pytest.fixture(scope="module")
def uncoupled():
    from piezoflag.params.flag import FlagParams

    flag = FlagParams(u_star=14.5, m_star=0.67, h_star=0.3, c_d=1.8, n_modes=6)
    return flag, limit_cycle(flag, ())


def test_harmonic_tip_matches_tip_angle(uncoupled):
    """Θ(1) is the first harmonic of θ(L, t): |Θ(1)| ≈ half the θ(L) swing.

    θ(L) is nearly sinusoidal at the paper's point but slightly flattened by a
    third harmonic: measured |Θ(1)| = 1.032 × (max − min)/2 at N = 6 (1.03 at
    N = 10). Pinned to ±0.01 (harmonic content changes little with N).
    """
    _flag, lc = uncoupled
    s, th, omega = angle_harmonic(lc)
    assert s[0] == 0.0 and s[-1] == 1.0
    assert abs(th[0]) < 1e-12  # clamped: θ(0) = 0
    sw = lc.solution.tip_angle[lc.solution.t > lc.solution.t[-1] - 20]
    assert abs(abs(th[-1]) / (0.5 * (sw.max() - sw.min())) - 1.032) < 0.01
    assert abs(omega - 2 * math.pi * lc.frequency) / omega < 1e-3


def test_predictor_matches_coupled_weak_coupling(uncoupled):
    """MODEL.md §8.3: at weak coupling the coupled η agrees with (6.2) on the
    uncoupled cycle to a few percent. α = 0.02 at β = 1/ω; tolerance 2 %."""
    flag, lc = uncoupled
    pred = predict_electrode(flag, StandardCircuit(alpha=0.02, beta=1.0), base=lc)
    pair = ElectrodePair(circuit=StandardCircuit(alpha=0.02, beta=pred.beta))
    sim = limit_cycle(flag, (pair,), x0=np.r_[lc.solution.x_end[:12], np.zeros(6)])
    assert abs(sim.efficiency / pred.efficiency_full - 1) < 0.02
    # the predicted partial electrode does better than the full one, also in the model
    part = limit_cycle(flag, pred.pairs(StandardCircuit(alpha=0.02, beta=1.0)))
    assert part.efficiency > 1.5 * sim.efficiency


def test_predictor_geometry_and_circuit_independence(uncoupled):
    """J = |ΔΘ|²/ℓ is circuit independent; β_opt = x_opt/ω (CIRCUITS.md §2.3).

    Pinned: [s⁻, s⁺] = [0.325, 0.825], gain 2.01 measured at N = 10; at N = 6
    the optimum moves by < 0.03 (grid step 0.005).
    """
    flag, lc = uncoupled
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


def test_optimizer_improves_on_start(uncoupled):
    """Nelder–Mead from the predictor never returns worse than its start."""
    flag, lc = uncoupled
    c = StandardCircuit(alpha=0.1, beta=1.0)
    pred = predict_electrode(flag, c, base=lc)
    opt = optimize_electrode(flag, c, grid="none", maxfev=8, prediction=pred)
    start = limit_cycle(flag, pred.pairs(c), x0=opt.result.solution.x_end)
    assert opt.efficiency >= start.efficiency * (1 - 1e-3)
    assert opt.n_evaluations <= 8 + 2
    assert 0.0 <= opt.s_minus < opt.s_plus <= 1.0


def test_bad_arguments(uncoupled):
    flag, lc = uncoupled
    with pytest.raises(ValueError, match="n_pairs"):
        predict_electrode(
            flag, StandardCircuit(alpha=0.1, beta=1.0), n_pairs=0, base=lc
        )
    with pytest.raises(ValueError, match="grid"):
        optimize_electrode(flag, StandardCircuit(alpha=0.1, beta=1.0), grid="coarse")
    with pytest.raises(ValueError, match="one beta per pair"):
        contiguous_pairs(StandardCircuit(alpha=0.1, beta=1.0), (0.5,), (1.0,))


def test_table2_groups():
    """C9: Table 2 → α = 0.0649, U* = 14.60, Γ = 146.2 (hand computation)."""
    g = table2_groups()
    assert abs(g["alpha"] - 0.06494) < 1e-4
    assert abs(g["u_star"] - 14.596) < 1e-2
    assert abs(g["gamma"] - 146.22) < 0.05


def test_cli_optimize_electrode_predict_only(capsys):
    """``piezoflag optimize-electrode --predict-only`` prints the predictor."""
    from piezoflag.cli import main

    rc = main(
        [
            "optimize-electrode",
            "--alpha",
            "0.1",
            "--predict-only",
            "--n-modes",
            "6",
            "--json",
        ]
    )
    assert rc == 0
    import json

    out = json.loads(capsys.readouterr().out)
    assert 1.9 < out["prediction"]["gain"] < 2.1
    assert "conventions" in out


def test_cli_rejects_unknown_figure(capsys):
    from piezoflag.cli import main

    assert main(["reproduce", "--out", "unused", "--only", "7"]) == 2
    assert "unknown figure" in capsys.readouterr().err
