"""The mode start and the extrapolated approach to the cycle (issue #13,
docs/speed.md §1–§2): the jump rule on synthetic section sequences, and whole
runs against the old start and stop rule at small N."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import piezoflag as pf
from piezoflag.integrate._compiled.accel import NSEC, extrapolation_weights
from piezoflag.integrate.start import (
    MODE_START_AMPLITUDE,
    leading_eigenpair,
    mode_start,
)
from piezoflag.model.system import FlagSystem

RNG = np.random.default_rng(0)

# the paper's point is outside the cubic model's calibrated validity: the runs
# here test the solver, not the physics
pytestmark = pytest.mark.filterwarnings(
    "ignore::piezoflag.analysis.feedback.ResultWarning"
)


def _ring(seq: list[np.ndarray]) -> tuple[np.ndarray, int]:
    """The kernel's section ring holding ``seq`` (k = len(seq) − 1)."""
    sec = np.zeros((NSEC + 1, seq[0].size))
    for k, s in enumerate(seq):
        sec[k % NSEC] = s
    return sec, len(seq) - 1


def _limit(seq: list[np.ndarray]) -> np.ndarray | None:
    sec, k = _ring(seq)
    c1, c2 = extrapolation_weights(sec, k)
    if c1 == 0.0 and c2 == 0.0:
        return None
    return (seq[-1] - c1 * seq[-2] - c2 * seq[-3]) / (1.0 - c1 - c2)


def test_geometric_sequences_jump_to_their_limit() -> None:
    """One multiplier (Aitken, 3 sections) and two (MPE, 4 sections): exact."""
    x_inf, v1, v2 = RNG.normal(size=(3, 12))
    one = [x_inf + 0.69**k * v1 for k in range(3)]
    two = [x_inf + 0.69**k * v1 + 0.3**k * v2 for k in range(4)]
    for seq in (one, two):
        got = _limit(seq)
        assert got is not None
        np.testing.assert_allclose(got, x_inf, rtol=0, atol=1e-9)


@pytest.mark.parametrize(
    "rho",
    [-0.7, 1.05, 0.99, complex(0.5, 0.5)],
    ids=["alternating", "growing", "too-slow", "rotating"],
)
def test_no_jump_unless_a_convergent_real_approach(rho: complex) -> None:
    """A period-2-like (ρ < 0), growing, too slow (ρ > 0.95) or rotating
    (complex ρ) approach never jumps, from three or from four sections."""
    x_inf, a, b = RNG.normal(size=(3, 12))
    for n in (3, 4):
        seq = [
            x_inf
            + (rho**k * complex(1.0, 0.3)).real * a
            + (rho**k * complex(1.0, 0.3)).imag * b
            for k in range(n)
        ]
        assert _limit(seq) is None


def test_no_jump_on_a_period_two_cycle() -> None:
    """Sections alternating between two points (a saturated period-2 cycle)."""
    a, b = RNG.normal(size=(2, 12))
    for n in (3, 4):
        assert _limit([a if k % 2 == 0 else b for k in range(n)]) is None


def test_mode_start_is_the_unstable_mode(paper_flag_tiny: pf.FlagParams) -> None:
    """max y(1) = the start amplitude, on the growing mode; none when stable."""
    pair = pf.ElectrodePair(circuit=pf.StandardCircuit(alpha=0.065, beta=0.9))
    sysm = FlagSystem(paper_flag_tiny, (pair,))
    x = mode_start(sysm)
    assert x is not None
    assert np.isclose(sysm.basis.tip @ x[:4], MODE_START_AMPLITUDE, rtol=1e-12)
    # at the maximum of the oscillation: ẏ(1) = Re(σ) y(1), the growth only
    sigma = leading_eigenpair(sysm)[0]
    assert np.isclose(sysm.basis.tip @ x[4:8], sigma.real * MODE_START_AMPLITUDE)
    assert x[sysm.layout.v0] != 0.0 and np.all(x[sysm.layout.base :] == 0.0)
    stable = dataclasses.replace(paper_flag_tiny, u_star=5.0)
    assert mode_start(FlagSystem(stable, (pair,))) is None


@pytest.mark.parametrize("kind", ["standard", "sshi"])
def test_same_cycle_in_fewer_periods(paper_flag_tiny: pf.FlagParams, kind: str) -> None:
    """start="mode" + extrapolate reach the old rule's cycle (η, A within 1e-4,
    both runs saturated to 1e-5) in at most half its simulated time."""
    circ = (
        pf.StandardCircuit(alpha=0.065, beta=0.9)
        if kind == "standard"
        else pf.SSHICircuit(alpha=0.065, beta=3.0, q_i=1.9)
    )
    pairs = (pf.ElectrodePair(circuit=circ),)
    old = pf.limit_cycle(paper_flag_tiny, pairs, pf.SolverOptions())
    new = pf.limit_cycle(
        paper_flag_tiny, pairs, pf.SolverOptions(start="mode", extrapolate=True)
    )
    assert old.periodic and new.periodic and new.period_multiplicity == 1
    assert new.efficiency == pytest.approx(old.efficiency, rel=1e-4)
    assert new.amplitude == pytest.approx(old.amplitude, rel=1e-4)
    assert new.t_end < 0.5 * old.t_end


@pytest.mark.slow  # ~7 s idle: DOP853 on the NumPy right-hand side
def test_scipy_path_has_the_same_rule(paper_flag_tiny: pf.FlagParams) -> None:
    """The NumPy/SciPy cross-check with the same start and jumps: the same
    cycle as the kernel (to the DOP853/RK4 difference, 1e-4) in as many
    cycles (±2)."""
    pairs = (pf.ElectrodePair(circuit=pf.StandardCircuit(alpha=0.065, beta=0.9)),)
    opts = pf.SolverOptions(start="mode", extrapolate=True, rtol=1e-5)
    kern = pf.limit_cycle(paper_flag_tiny, pairs, opts)
    ref = pf.limit_cycle(
        paper_flag_tiny, pairs, dataclasses.replace(opts, backend="scipy")
    )
    assert kern.periodic and ref.periodic
    assert ref.efficiency == pytest.approx(kern.efficiency, rel=1e-4)
    assert abs(ref.n_cycles - kern.n_cycles) <= 2


def test_bad_options() -> None:
    with pytest.raises(ValueError, match="start"):
        pf.SolverOptions(start="cycle")  # type: ignore[arg-type]
    with pytest.raises(TypeError, match="extrapolate"):
        pf.SolverOptions(extrapolate=1)  # type: ignore[arg-type]
