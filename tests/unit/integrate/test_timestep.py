"""The automatic RK4 step (integrate/timestep.py): 0.03 without switching,
0.008 with a switched pair, never above 0.6 × 2.8/ω_N with
ω_N = λ_N²/(U*√(1 + 𝓜))."""

from __future__ import annotations

import math

import pytest

from piezoflag.circuits.electrode import ElectrodePair
from piezoflag.circuits.sshi import SSHICircuit
from piezoflag.circuits.sshi_rlc import SSHIRLCCircuit
from piezoflag.circuits.standard import StandardCircuit
from piezoflag.integrate.timestep import DT_NO_SWITCH, DT_SWITCHING, default_time_step
from piezoflag.model.modes import clamped_free_roots
from piezoflag.model.system import FlagSystem

STD = ElectrodePair(circuit=StandardCircuit(alpha=0.065, beta=0.9))
SSHI = ElectrodePair(circuit=SSHICircuit(alpha=0.065, beta=3.0))
RLC = ElectrodePair(circuit=SSHIRLCCircuit(alpha=0.065, beta=3.0))


def _cap(flag) -> float:
    lam = clamped_free_roots(flag.n_modes)[-1]
    return 0.6 * 2.8 * flag.u_star * math.sqrt(1.0 + flag.added_mass) / lam**2


def test_constants() -> None:
    assert (DT_NO_SWITCH, DT_SWITCHING) == (0.03, 0.008)


def test_documented_values(make_paper_flag) -> None:
    """The doctest's numbers: 0.03 at N = 8, the cap 0.0294 at N = 10
    (U* = 14.5); the cap at N = 16 from docs/model.md (6.3) is 0.01105."""
    assert default_time_step(FlagSystem(make_paper_flag(n_modes=8))) == 0.03
    dt10 = default_time_step(FlagSystem(make_paper_flag(n_modes=10)))
    assert dt10 == pytest.approx(0.0294, abs=5e-5)
    assert dt10 == pytest.approx(_cap(make_paper_flag(n_modes=10)), rel=1e-14)
    dt16 = default_time_step(FlagSystem(make_paper_flag(n_modes=16)))
    assert dt16 == pytest.approx(0.01105, abs=1e-5)


@pytest.mark.parametrize("n_modes", [4, 8, 10, 16])
def test_switching_and_cap(make_paper_flag, n_modes: int) -> None:
    flag = make_paper_flag(n_modes=n_modes)
    cap = _cap(flag)
    assert default_time_step(FlagSystem(flag)) == pytest.approx(
        min(0.03, cap), rel=1e-14
    )
    # a standard load does not switch
    assert default_time_step(FlagSystem(flag, (STD,))) == pytest.approx(
        min(0.03, cap), rel=1e-14
    )
    for pairs in ((SSHI,), (RLC,), (STD, SSHI)):
        assert default_time_step(FlagSystem(flag, pairs)) == pytest.approx(
            min(0.008, cap), rel=1e-14
        )


def test_cap_scales_with_u_star_and_added_mass(make_paper_flag) -> None:
    """Stiffer flags (lower U*) and lighter fluid load have faster high modes."""
    slow = make_paper_flag(n_modes=6, u_star=2.0)
    dt = default_time_step(FlagSystem(slow))
    assert dt == pytest.approx(_cap(slow), rel=1e-14) and dt < 0.03
    vac = make_paper_flag(n_modes=6, u_star=2.0, m_star=0.0)
    assert vac.added_mass == 0.0
    assert default_time_step(FlagSystem(vac)) == pytest.approx(
        0.6 * 2.8 * 2.0 / clamped_free_roots(6)[-1] ** 2, rel=1e-14
    )
    assert default_time_step(FlagSystem(vac)) < dt
