"""The first arclength steps from a small orbit near the Hopf point, away from
it (docs/orbits.md §3.7): the spurious fold of the upward continuation of
``examples/u_star_continuation.toml`` from U* = 12.7.

From the orbit at U* = 12.7 (A = 0.038, N = 4, standard load α = 0.065,
β = 0.9; U*_c = 12.63) the first predictor, at fixed λ with the start's
nominal tangent, is corrected onto x = 0 at U* = 12.865 (the rest state is a
trivial root of the shooting equations), and that step is rejected and
halved. The retry used to take the rest state's tangent (its λ component
0.178, against 0.55–0.66 on the branch), was corrected onto the branch
*below* the start (U* = 12.652, dλ/ds = −0.415): a ``fold`` between the
first two points, and the branch ran down to the Hopf point.
"""

from __future__ import annotations

import numpy as np
import pytest

from piezoflag import ElectrodePair, FlagParams, StandardCircuit
from piezoflag.analysis.continuation import ContinuationOptions, continue_orbits

FLAG = FlagParams(u_star=14.5, m_star=0.67, h_star=0.3, c_d=1.8, n_modes=4)
PAIRS = (ElectrodePair(circuit=StandardCircuit(alpha=0.065, beta=0.9)),)


@pytest.mark.slow
def test_upward_start_near_hopf_has_no_spurious_fold() -> None:
    br = continue_orbits(
        FLAG,
        PAIRS,
        "u_star",
        12.7,
        16.0,
        continuation=ContinuationOptions(step=0.05, max_step=0.1, max_points=3),
    )
    # measured after the fix: 12.7, 12.741, 12.764 (A 0.038, 0.059, 0.070)
    assert len(br.points) == 3
    assert [b.kind for b in br.bifurcations] == []
    assert np.all(np.diff(br.values) > 0.0)
    assert np.all(np.diff(br.amplitudes) > 0.0)
    assert all(p.dlambda_ds > 0.0 for p in br.points)
    assert all(p.orbit.stable for p in br.points)
