"""A sweep chain does not continue from a decayed point (issue #15, item 4).

With u_star = [11, 13] and t_max = 400 (the paper's flag, N = 10, standard
load), U* = 11 decays; DECAYED reported fluttering=True, so the chain started
U* = 13 from the decayed state (A ≈ 1e-7) and ended at T_MAX with A = 0.0031,
against A = 0.178 from the usual perturbation. DECAYED now reports
fluttering=False and the sweep's continuation rule (sweeps/run.py
``_next_x0``) starts U* = 13 afresh.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from piezoflag.analysis.limit_cycle import limit_cycle
from piezoflag.circuits.electrode import ElectrodePair
from piezoflag.circuits.standard import StandardCircuit
from piezoflag.params.options import SolverOptions

PAIRS = (ElectrodePair(circuit=StandardCircuit(alpha=0.065, beta=0.9)),)
OPTS = SolverOptions(t_max=400.0)


@pytest.mark.slow
def test_chain_after_a_decayed_point_matches_a_fresh_run(paper_flag) -> None:
    from piezoflag.sweeps.run import sweep

    ds = sweep(
        (paper_flag, PAIRS, OPTS),
        u_star=[11.0, 13.0],
        continuation=True,
        workers=1,
        progress=False,
    )
    fresh = limit_cycle(dataclasses.replace(paper_flag, u_star=13.0), PAIRS, OPTS)
    status = [str(s) for s in ds.status.values]
    assert status == ["DECAYED", fresh.status.name]
    assert [bool(f) for f in ds.fluttering.values] == [False, True]
    assert float(ds.amplitude.values[0]) == 0.0
    assert fresh.amplitude == pytest.approx(0.178, abs=1e-3)
    np.testing.assert_allclose(
        float(ds.amplitude.values[1]), fresh.amplitude, rtol=1e-12, atol=0.0
    )
    np.testing.assert_allclose(
        float(ds.efficiency.values[1]), fresh.efficiency, rtol=1e-12, atol=0.0
    )
