"""Weak-coupling electrode predictor against the coupled flag (MODEL.md §6.4,
§8.3), at the paper's point with N = 6 (MODEL.md §5.1: the limit cycle changes
by ~0.3 % from N = 6 to 10 at weak coupling)."""

from __future__ import annotations

import numpy as np

from piezoflag import ElectrodePair, StandardCircuit, limit_cycle
from piezoflag.analysis.electrode import predict_electrode


def test_predictor_matches_coupled_weak_coupling(uncoupled_cycle):
    """MODEL.md §8.3: at weak coupling the coupled η agrees with (6.2) on the
    uncoupled cycle to a few percent. α = 0.02 at β = 1/ω; tolerance 2 %."""
    flag, lc = uncoupled_cycle
    pred = predict_electrode(flag, StandardCircuit(alpha=0.02, beta=1.0), base=lc)
    pair = ElectrodePair(circuit=StandardCircuit(alpha=0.02, beta=pred.beta))
    sim = limit_cycle(flag, (pair,), x0=np.r_[lc.solution.x_end[:12], np.zeros(6)])
    assert abs(sim.efficiency / pred.efficiency_full - 1) < 0.02
    # the predicted partial electrode does better than the full one, also in the model
    part = limit_cycle(flag, pred.pairs(StandardCircuit(alpha=0.02, beta=1.0)))
    assert part.efficiency > 1.5 * sim.efficiency
