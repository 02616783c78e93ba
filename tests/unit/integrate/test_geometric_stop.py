"""The geometric saturation rule (``saturation_rule="geometric"``,
docs/speed.md §6): saturated after two matching cycles only when the last two
cycle-to-cycle changes of A and P_e contract (ρ ≤ ``RHO_STOP``) and their
geometric tail |d|ρ/(1 − ρ) stays within ``saturation_tol``; any other
sequence keeps the count rule, so the rule never stops a run earlier on an
approach that the tail bound does not cover. The compiled rule
(``_compiled.cycles.geometric_stop``) and the SciPy backend's mirror
(``_Cycles._geometric``) stop at the same cycle.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import piezoflag as pf
from piezoflag.integrate._compiled.cycles import (
    CS_PERIOD,
    RHO_STOP,
    _tests,
    geometric_stop,
    geometric_tail_ok,
    new_cycle_state,
)
from piezoflag.integrate._compiled.loop import LoopOptions
from piezoflag.integrate.scipy_backend import _Cycles
from piezoflag.params.options import GEOMETRIC_MATCHES, SolverOptions

TOL = 1e-5

# the paper's point is outside the cubic model's calibrated validity: the runs
# here test the solver, not the physics
pytestmark = pytest.mark.filterwarnings(
    "ignore::piezoflag.analysis.feedback.ResultWarning"
)


def _sequence(rho: float, first: float, n: int = 14) -> np.ndarray:
    """Relative deviations c ρ^k from the limit whose first change (k = 1) is
    ``first`` relative (ρ < 0 alternates)."""
    c = first / abs(rho - 1.0)
    return c * rho ** np.arange(n, dtype=float)


def _kernel_stop(dev: np.ndarray, geometric: bool) -> int:
    """Row at which the compiled tests declare period 1 (−1: never) on cycles
    of A = 0.5 (1 + dev), P_e = 0.02 (1 + dev), period 5.6, one pair."""
    n = dev.size
    cyc = np.zeros((n + 1, 8))
    cyc[:, 0] = 5.6 * np.arange(n + 1.0)
    cs = new_cycle_state()
    opts = LoopOptions(
        dt=0.02, t_max=1e3, t_min=0.0, stride=1, sat_tol=TOL, sat_cycles=4,
        blowup=5.0, stat_tol=2e-3, stat_window=0, accel=0.0,
        geometric=1.0 if geometric else 0.0,
    )  # fmt: skip
    for k in range(1, n + 1):
        a = 0.5 * (1.0 + dev[k - 1])
        cyc[k, 1], cyc[k, 2] = a / 2.0, -a / 2.0
        cyc[k, 5] = cyc[k - 1, 5] + 5.6 * 0.02 * (1.0 + dev[k - 1])
        if k >= 2:
            _tests(cyc, k, 1, cs, opts)
        if geometric and k + 1 >= 4:
            geometric_stop(cyc, k + 1, 1, cs, opts)
        if cs[CS_PERIOD] != 0.0:
            return k
    return -1


def _scipy_stop(dev: np.ndarray, geometric: bool) -> int:
    """The same cycles through the SciPy backend's ``_Cycles``."""
    rule = "geometric" if geometric else "matches"
    cycles = object.__new__(_Cycles)  # the attributes __init__ sets
    cycles.opts = SolverOptions(
        saturation_tol=TOL, stationary_window=0, saturation_rule=rule
    )
    cycles.base, cycles.n_acc, cycles.npair = 0, 4, 1
    cycles.rows, cycles.dropped, cycles.jump_row = [], 0, -1
    cycles.ymax, cycles.ymin = -1e300, 1e300
    cycles.conv_m = [0] * 5
    cycles.period_m, cycles.stationary, cycles.a_first = 0, False, -1.0
    energy = np.zeros(4)
    cycles.record(0.0, energy.copy(), np.zeros(1))
    for k in range(1, dev.size + 1):
        a = 0.5 * (1.0 + dev[k - 1])
        cycles.note_y(a / 2.0)
        cycles.note_y(-a / 2.0)
        energy[2] += 5.6 * 0.02 * (1.0 + dev[k - 1])
        cycles.record(5.6 * k, energy.copy(), np.zeros(1))
        if cycles.period_m:
            return k
    return -1


CASES = {
    # ρ = 0.6 (the paper's point after a jump): stops at the second match
    "fast": (_sequence(0.6, 0.1 * TOL), 3, 5),
    # ρ = 0.97 > RHO_STOP, changes far below tol: the count rule decides
    "slow": (_sequence(0.97, 0.01 * TOL), 5, 5),
    # ρ = 0.9 contracts, but its tail 9 |d| exceeds tol: the count rule
    "long-tail": (_sequence(0.9, 0.5 * TOL), 5, 5),
    # alternating changes of constant size (ρ = −1): the count rule
    "alternating": (_sequence(-1.0, 0.2 * TOL), 5, 5),
    # changes above tol that grow (ρ = 1.1): neither rule stops
    "growing": (_sequence(1.1, 2.0 * TOL), -1, -1),
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_stop_row_compiled_and_scipy_agree(name: str) -> None:
    """Each sequence stops at the expected cycle under both rules, in the
    kernel and in the SciPy backend alike; never earlier than the count rule
    unless the sequence contracts with a tail below tol."""
    dev, geometric_row, matches_row = CASES[name]
    assert _kernel_stop(dev, True) == _scipy_stop(dev, True) == geometric_row
    assert _kernel_stop(dev, False) == _scipy_stop(dev, False) == matches_row


def test_tail_bound() -> None:
    """ρ ≤ RHO_STOP and |d|ρ/(1 − ρ) ≤ tol|x|; exact repeats pass."""
    assert geometric_tail_ok(1.0, 1.0, 1.0, TOL)
    assert geometric_tail_ok(1.0 + 3e-6, 1.0 + 1e-6, 1.0, TOL)  # ρ = 0.5
    rho = RHO_STOP + 0.01
    assert not geometric_tail_ok(1.0 + 1e-9 * (1 + rho), 1.0 + 1e-9 * rho, 1.0, TOL)
    # ρ = 0.9: the tail 9 × 1.2e-6 exceeds 1e-5; 9 × 1e-6 does not
    assert not geometric_tail_ok(1.0 + 1.2e-6 + 1.2e-6 / 0.9, 1.0 + 1.2e-6, 1.0, TOL)
    assert geometric_tail_ok(1.0 + 1e-6 + 1e-6 / 0.9, 1.0 + 1e-6, 1.0, TOL)
    assert not geometric_tail_ok(1.0, 1.0, 1.0 + 1e-9, TOL)  # d₁ = 0, d₂ ≠ 0


def test_whole_run(paper_flag_tiny: pf.FlagParams) -> None:
    """The Fig. 2 SSHI point at N = 4 from the mode start with extrapolation:
    the geometric rule stops earlier, on the same cycle (η and A within the
    saturation tolerance 1e-5 of the count rule's: each run's answer is only
    defined to it), averaging its two confirmed cycles; the defaults keep the
    count rule."""
    assert SolverOptions().saturation_rule == "matches"
    pairs = (pf.ElectrodePair(circuit=pf.SSHICircuit(alpha=0.065, beta=3.5, q_i=1.9)),)
    opts = pf.SolverOptions(start="mode", extrapolate=True)
    old = pf.limit_cycle(paper_flag_tiny, pairs, opts)
    geo = dataclasses.replace(opts, saturation_rule="geometric")
    new = pf.limit_cycle(paper_flag_tiny, pairs, geo)
    assert old.periodic and new.periodic and new.period_multiplicity == 1
    assert new.t_end < old.t_end
    assert new.efficiency == pytest.approx(old.efficiency, rel=TOL)
    assert new.amplitude == pytest.approx(old.amplitude, rel=TOL)
    assert geo.averaged_cycles == GEOMETRIC_MATCHES < opts.averaged_cycles


def test_bad_options(paper_flag_tiny: pf.FlagParams) -> None:
    with pytest.raises(ValueError, match="saturation_rule"):
        pf.SolverOptions(saturation_rule="tail")  # type: ignore[arg-type]
    full = dataclasses.replace(paper_flag_tiny, model="full")
    with pytest.raises(ValueError, match="saturation_rule must be 'matches'"):
        pf.limit_cycle(full, (), pf.SolverOptions(saturation_rule="geometric"))


@pytest.mark.slow  # ~1.5 s: DOP853 on the NumPy right-hand side
def test_scipy_path_has_the_same_rule(paper_flag_tiny: pf.FlagParams) -> None:
    """The NumPy/SciPy cross-check with the mode start, the jumps and the
    geometric rule: the kernel's cycle (to the DOP853/RK4 difference, 1e-4,
    as ``test_extrapolation``) in as many cycles (±2)."""
    pairs = (pf.ElectrodePair(circuit=pf.StandardCircuit(alpha=0.065, beta=0.9)),)
    opts = pf.SolverOptions(
        start="mode", extrapolate=True, rtol=1e-5, saturation_rule="geometric"
    )
    kern = pf.limit_cycle(paper_flag_tiny, pairs, opts)
    ref = pf.limit_cycle(
        paper_flag_tiny, pairs, dataclasses.replace(opts, backend="scipy")
    )
    assert kern.periodic and ref.periodic and ref.period_multiplicity == 1
    assert ref.efficiency == pytest.approx(kern.efficiency, rel=1e-4)
    assert abs(ref.n_cycles - kern.n_cycles) <= 2
    count = dataclasses.replace(opts, saturation_rule="matches")
    assert kern.n_cycles < pf.limit_cycle(paper_flag_tiny, pairs, count).n_cycles
