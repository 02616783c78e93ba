"""Periodic orbits of the full model by shooting on the BDF2 period map
(issue #12 for ``model = "full"``; FULL_MODEL.md F7; docs/full_model.md §9).

* The orbit is the cycle the time loop saturates to. F7's rows (no circuit;
  α = 0.5, β = 1) at N = 12: A, f, η agree with ``limit_cycle`` to 1e-6 at
  Δt = 0.005 (measured 2.2e-7, 1.6e-7 without circuit). At Δt = 0.01 the gap
  is 1.1e-6 (A), 7e-7 (f): it is O(Δt²) (÷4.9 per halving), the period map's
  Taylor restart at the section against the loop's unbroken history, two
  orders below the scheme's own error (F7: 1e-4 relative per halving).
* The monodromy is central differences of the map: step-independent to
  2e-7 (ε = 1e-5 against 1e-6). The switch times move with the perturbation
  (the loop's located events), so the saltation is implicit: the cubic
  model's check that such differences equal the saltation-corrected
  monodromy is tests/validation/test_orbit_shooting.py.
* The trivial multiplier is measured: BDF2 restarted at the section is no
  exact flow map, so it is 1 + O(Δt³) (6.3e-6 at Δt = 0.01, 7.8e-7 at 0.005),
  never exactly 1; with the SSHI switch 1 − 2.0e-4, 1 − 7.1e-5 (it was
  1 − O(Δt), 1.4e-2 and 7.4e-3, before the period map handed the restart the
  cubic's velocity and regridded after each event: docs/full_model.md §9.1).
"""

from __future__ import annotations

import numpy as np
import pytest

import piezoflag as pf
from piezoflag import ElectrodePair, FlagParams, SolverOptions, StandardCircuit
from piezoflag.analysis import full_orbits as fo
from piezoflag.analysis.feedback import ResultWarning
from piezoflag.analysis.full_orbits import FullPeriodicOrbit, FullPeriodMap

SEED = dict(m_star=0.67, h_star=0.3, c_d=1.8, model="full")
FLAG = FlagParams(u_star=14.5, n_nodes=12, **SEED)
STANDARD = (ElectrodePair(circuit=StandardCircuit(alpha=0.5, beta=1.0)),)


def _orbit(pairs: tuple[ElectrodePair, ...], dt: float):  # type: ignore[no-untyped-def]
    lc = pf.limit_cycle(FLAG, pairs, SolverOptions(dt=dt))
    orb = pf.periodic_orbit(FLAG, pairs, guess=lc, options=SolverOptions(dt=dt))
    return lc, orb


@pytest.mark.slow
@pytest.mark.spec("F7")
@pytest.mark.parametrize("pairs", [(), STANDARD], ids=["no_circuit", "alpha_0.5"])
def test_orbit_matches_limit_cycle(pairs: tuple[ElectrodePair, ...]) -> None:
    """F7's rows: the orbit's (A, f, η) are the time-marched cycle's to 1e-6
    at Δt = 0.005; stable, trivial multiplier measured within 1e-5 of 1."""
    lc, orb = _orbit(pairs, 0.005)
    assert isinstance(orb, FullPeriodicOrbit)
    assert orb.converged and orb.stable, orb.message
    assert orb.newton_residual < 1e-10
    cyc = orb.cycle
    assert cyc is not None
    assert abs(cyc.amplitude - lc.amplitude) < 1e-6
    assert abs(cyc.frequency - lc.frequency) < 1e-6
    assert abs(cyc.efficiency - lc.efficiency) < 1e-6
    # F7's numbers themselves (0.5 % in the spec; N = 12 is coarser than F7's)
    assert cyc.amplitude == pytest.approx(0.4524 if not pairs else 0.4577, rel=5e-3)
    assert cyc.frequency == pytest.approx(0.1670 if not pairs else 0.1669, rel=5e-3)
    mu = orb.trivial_multiplier
    assert 0.0 < abs(mu - 1.0) < 1e-5  # measured, never set to 1
    assert orb.max_multiplier < 0.5  # measured 0.363 (no circuit)


@pytest.mark.slow
def test_sshi_orbit() -> None:
    """Ideal SSHI (α = 0.1, β = 1, Q_i = 1.9) at Δt = 0.005: the orbit switches
    twice per period and matches ``limit_cycle`` (A to 2e-6, f to 1e-6, η to
    1e-9; measured 1.39e-6, 6.0e-7, 1e-11); the monodromy is step-independent
    (ε = 1e-5 against 1e-6: 1.2e-5). The trivial multiplier is 1 − 7.06e-5
    (1 − 2.0e-4 at Δt = 0.01; docs/full_model.md §9.1): the period map is
    smooth in the start's phase to that level (it was 1 − 7.4e-3, O(Δt),
    before the event velocity and the regridding); tolerance 1e-4, 1.4× the
    measured value, an order below the old error."""
    from piezoflag import SSHICircuit

    pairs = (ElectrodePair(circuit=SSHICircuit(alpha=0.1, beta=1.0, q_i=1.9)),)
    lc, orb = _orbit(pairs, 0.005)
    assert orb.converged and orb.stable, orb.message
    cyc = orb.cycle
    assert cyc is not None
    assert cyc.switches_per_period[0] == pytest.approx(2.0)
    assert abs(cyc.amplitude - lc.amplitude) < 2e-6
    assert abs(cyc.frequency - lc.frequency) < 1e-6
    assert abs(cyc.efficiency - lc.efficiency) < 1e-9
    # measured −7.06e-5 (N = 12, Δt = 0.005); −7.4e-3 before §9.1's fix
    assert 0.0 < abs(orb.trivial_multiplier - 1.0) < 1e-4
    assert orb.max_multiplier < 0.5  # measured 0.3626
    pm = FullPeriodMap(orb.system, 0.005)  # type: ignore[arg-type]
    n = round(orb.period / orb.dt)
    old = fo.FD_STEP
    try:
        fo.FD_STEP = 1e-5
        coarse = pm.monodromy(orb.x0, orb.period, n, orb.discrete, orb.active)
    finally:
        fo.FD_STEP = old
    assert coarse is not None
    assert np.max(np.abs(coarse - orb.monodromy)) < 1e-4


@pytest.mark.slow
def test_monodromy_independent_of_the_difference_step() -> None:
    """Central differences at ε = 1e-5 and 1e-6 agree to 1e-6 (measured
    1.5e-7); the chord Newton converges from a limit cycle in a few maps."""
    lc = pf.limit_cycle(FLAG, (), SolverOptions(dt=0.01))
    orb = pf.periodic_orbit(FLAG, (), guess=lc, options=SolverOptions(dt=0.01))
    assert orb.converged and orb.newton_iterations <= 6
    pm = FullPeriodMap(orb.system, 0.01)  # type: ignore[arg-type]
    n = round(orb.period / orb.dt)
    old = fo.FD_STEP
    try:
        fo.FD_STEP = 1e-5
        coarse = pm.monodromy(orb.x0, orb.period, n, orb.discrete, orb.active)
    finally:
        fo.FD_STEP = old
    assert coarse is not None
    assert np.max(np.abs(coarse - orb.monodromy)) < 1e-6
    # the trivial eigenvector: Φ f(x₀) = f(x₀) on the orbit, up to the scheme's
    # O(Δt²) phase error (f from the exact acceleration; measured 2e-4)
    ok, _xe, f_end, _d = pm(orb.x0, orb.period, n, orb.discrete)
    assert ok
    f = f_end[orb.active]
    assert np.max(np.abs(orb.monodromy @ f - f)) < 1e-3 * np.max(np.abs(f))


@pytest.mark.slow
def test_continuation_from_a_neighbouring_orbit() -> None:
    """A PeriodicOrbit guess at a neighbouring U* converges without a transient,
    and the result describes itself (model, method, version)."""
    lc = pf.limit_cycle(FLAG, (), SolverOptions(dt=0.01))
    orb = pf.periodic_orbit(FLAG, (), guess=lc, options=SolverOptions(dt=0.01))
    near = FlagParams(u_star=14.6, n_nodes=12, **SEED)
    orb2 = pf.periodic_orbit(near, (), guess=orb, options=SolverOptions(dt=0.01))
    assert orb2.converged, orb2.message
    assert orb2.cycle is not None and orb.cycle is not None
    assert orb2.cycle.amplitude > orb.cycle.amplitude  # above onset A grows with U*
    d = orb2.to_dict()
    assert d["model"] == "full" and d["method"] == "shooting"
    assert d["parameters"]["u_star"] == 14.6 and "version" in d
    assert d["trivial_multiplier_error"] > 0.0


def test_bad_guesses_are_refused() -> None:
    """A guess of another size is a clear ValueError; a decayed guess a
    ``no_cycle`` result with what to try."""
    other = FlagParams(u_star=14.5, n_nodes=10, **SEED)
    with pytest.warns(ResultWarning, match="not saturated"):  # a short run
        lc = pf.limit_cycle(other, (), SolverOptions(dt=0.01, t_max=5.0, t_min=1.0))
    with pytest.raises(ValueError, match="n_nodes"):
        pf.periodic_orbit(FLAG, (), guess=lc, options=SolverOptions(dt=0.01))
    with pytest.raises(TypeError, match="guess"):
        pf.periodic_orbit(FLAG, (), guess=1.0, options=SolverOptions(dt=0.01))  # type: ignore[arg-type]
    below = FlagParams(u_star=3.0, n_nodes=10, **SEED)  # below flutter onset
    orb = pf.periodic_orbit(below, (), options=SolverOptions(dt=0.01, t_max=60.0))
    assert orb.status == "no_cycle" and not orb.converged
    assert "no cycle" in orb.message


@pytest.mark.slow
def test_cli_orbit_full_model(cli) -> None:  # type: ignore[no-untyped-def]
    """``piezoflag orbit --model full --json``: the keys of ``run`` plus the
    orbit's, for the full model (issue #12's acceptance, model = "full")."""
    res = cli(["orbit", "--model", "full", "--n-nodes", "10", "--dt", "0.01", "--json"])
    assert res.code == 0, res.err
    d = res.json()
    assert d["status"] == "CONVERGED" and d["model"] == "full" and d["stable"]
    assert d["amplitude"] == pytest.approx(0.4524, rel=5e-3)  # F7, coarse N
    # θ, θ_t at the 11 nodes and the default case's circuit voltage
    assert len(d["floquet"]) == 23 and d["monodromy_method"].startswith("central")
    assert 0.0 < d["trivial_multiplier_error"] < 1e-4
