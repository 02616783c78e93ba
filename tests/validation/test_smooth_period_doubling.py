"""A smooth period doubling and the switch onto its period-2 branch (issue #12,
docs/orbits.md §3.6 and §5.5).

The unforced cubic flag (no electrodes; M* = 0.67, H* = 0.3, C_d = 1.8,
N = 6) is symmetric under y → −y. Its symmetric period-1 orbit loses
stability at U* ≈ 29.93 through a real multiplier +1 (a symmetry-breaking
pitchfork: a symmetric orbit cannot double its period generically), and the
asymmetric period-1 orbit born there doubles its period at U*_PD ≈ 30.027: a
complex pair near −1 turns real and one of the two reals crosses −1 (measured
−0.9161 ± 0.1352i at U* = 30.0, −1.172 at 30.05). No switching law is
involved, so the doubling is a flip of the smooth normal form (Kuznetsov,
*Elements of Applied Bifurcation Theory*, §4.4), unlike the SSHI border
collision of docs/orbits.md §5.1 (test_period_doubling.py): a period-2 branch
leaves it, with a half-period split growing as |λ − λ_PD|^{1/2}.
"""

from __future__ import annotations

import numpy as np
import pytest

from piezoflag import FlagParams
from piezoflag.analysis.branch_switching import switch_period_doubling
from piezoflag.analysis.continuation import ContinuationOptions, continue_orbits
from piezoflag.analysis.limit_cycle import limit_cycle
from piezoflag.analysis.orbits import OrbitOptions
from piezoflag.params.options import SolverOptions

FLAG = FlagParams(u_star=30.0, m_star=0.67, h_star=0.3, n_modes=6)
# dt = 0.005 instead of the automatic 0.0037 (refined to 0.0012-0.0019 for the
# trivial multiplier's 1e-8): 19 s of CPU instead of 54 s; lambda_PD moves by
# 4e-7 (measured), the trivial multiplier is then within 2e-6 of 1
OPTS = SolverOptions(dt=0.005)
ORBIT = OrbitOptions(trivial_tol=1e-5)


@pytest.fixture(scope="module")
def primary():
    # the transient from the perturbation passes the symmetric orbit (unstable
    # at 30.0, multiplier 1.024) and settles on the asymmetric one; t_min keeps
    # it from stopping on the slowly departing symmetric cycle
    lc = limit_cycle(FLAG, (), SolverOptions(t_max=1500.0, t_min=1500.0))
    return continue_orbits(
        FLAG,
        (),
        "u_star",
        30.0,
        30.05,
        guess=lc,
        options=OPTS,
        orbit_options=ORBIT,
        continuation=ContinuationOptions(method="natural", step=1.0, max_step=1.0),
    )


@pytest.mark.slow
def test_switch_at_a_smooth_period_doubling(primary) -> None:
    # docs/orbits.md §5.5
    assert primary.status == "done" and len(primary.points) == 2
    a, b = primary.points
    assert a.orbit.stable and not b.orbit.stable
    mu_a, mu_b = a.orbit.floquet, b.orbit.floquet
    # below: the pair near -1 is still complex (|Im| 0.135 measured) ...
    pair = mu_a[np.argmin(mu_a.real)]
    assert abs(pair.imag) > 0.05 and -1.0 < pair.real < -0.85
    # ... above: a real multiplier beyond -1 (-1.172 measured)
    k = int(np.argmin(mu_b.real))
    assert mu_b[k].real < -1.1 and abs(mu_b[k].imag) < 1e-9
    (bif,) = [x for x in primary.bifurcations if x.kind == "period_doubling"]
    res = switch_period_doubling(
        primary,
        bif,
        30.035,
        epsilons=(1e-2,),
        approach=(0.6, 0.3),
        options=OPTS,
        orbit_options=ORBIT,
    )
    assert res.status == "switched", res.message
    # lambda_PD located on det(Phi + I) to |mu + 1| < 2e-3 (30.02760 measured)
    # although the linear label sits where the pair is still complex
    assert abs(res.multiplier + 1.0) < 2e-3
    assert 30.02 < res.value_pd < 30.035
    br = res.branch
    assert br is not None and br.label == "period_doubling_1"
    lam = br.values
    s2 = np.asarray(res.splits) ** 2
    # square-root law: split^2 / (lambda - lambda_PD) constant along the
    # approach (measured 0.0438, 0.0423, 0.0414: spread 6 %); 15 % allows the
    # O(lambda - lambda_PD) correction of the normal form
    ratio = s2 / (lam - res.value_pd)
    assert np.ptp(ratio) < 0.15 * np.mean(ratio)
    # the square-root law's root is the doubling (measured 2.0e-4 apart)
    assert abs(res.value_pd_fit - res.value_pd) < 1e-3
    for p in br.points:
        o = p.orbit
        assert o.multiplicity == 2 and abs(o.period - 2.0 * a.orbit.period) < 0.05
        # 1.5e-6 measured at dt = 0.005 (1e-8 at the automatic, refined dt)
        assert abs(o.trivial_multiplier - 1.0) < 1e-5
    # supercritical: the period-2 orbit nearest the doubling is stable (its
    # multipliers are the squares of the period-1 pair's, near +1) ...
    assert br.points[0].orbit.stable
    # ... until a complex pair of it leaves the unit circle (abs mu 0.975 at
    # 30.0288, 1.0008 at 30.0338 measured): a Neimark-Sacker label on the
    # switched branch, between the points followed back and the start
    ns = [x for x in br.bifurcations if x.kind == "neimark_sacker"]
    assert len(ns) == 1 and 30.029 < ns[0].value < 30.035
    k = ns[0].index
    assert br.points[k - 1].orbit.stable and not br.points[k].orbit.stable
