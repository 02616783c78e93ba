"""The mode start falls back to the perturbation when it blows up
(docs/speed.md §1).

``SolverOptions(start="mode")`` starts on the unstable linear mode at a tip
amplitude of 0.3. A heavy flag in water (M* = 80, H* = 0.1, U* = 7.35: the
PVDF device of tests/integration/test_figure_case.py) saturates on a cycle of
tip amplitude ≈ 0.02, and from 0.3 the cubic model blows up at t ≈ 0.4: the
start is an acceleration, not physics, so the run is redone from the paper's
perturbation and its answer is that run's, to the bit.
"""

from __future__ import annotations

import dataclasses
import warnings

import pytest

from piezoflag.circuits.electrode import ElectrodePair
from piezoflag.circuits.standard import StandardCircuit
from piezoflag.integrate.simulate import simulate
from piezoflag.integrate.solution import Status
from piezoflag.model.system import FlagSystem
from piezoflag.params.flag import FlagParams
from piezoflag.params.options import SolverOptions

HEAVY = FlagParams(u_star=7.3484692283495345, m_star=80.0, h_star=0.1, n_modes=6)
PAIR = ElectrodePair(circuit=StandardCircuit(alpha=0.03, beta=1.0))


@pytest.fixture(scope="module")
def system() -> FlagSystem:
    return FlagSystem(HEAVY, (PAIR,))


def test_mode_start_that_blows_up_is_redone_from_the_perturbation(
    system: FlagSystem,
) -> None:
    fast = SolverOptions(start="mode", extrapolate=True)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sol = simulate(system, fast)
        ref = simulate(system, dataclasses.replace(fast, start="perturbation"))
    assert sol.status is Status.SATURATED
    assert sol.options.start == "perturbation"  # it says which start it used
    assert sol.t_end == ref.t_end
    assert (sol.x_end == ref.x_end).all()


def test_the_mode_start_itself_blows_up_here(system: FlagSystem) -> None:
    # what the fallback guards against (measured: BLEW_UP at t = 0.42 at N = 10)
    from piezoflag.integrate.registry import BACKENDS
    from piezoflag.integrate.start import mode_start

    opts = SolverOptions(start="mode", dt=0.005, t_max=5.0, t_min=1.0)
    x0 = mode_start(system)
    assert x0 is not None
    sol = BACKENDS["numba"](system, opts.step, opts.cycle, x0)
    assert sol.status in (Status.BLEW_UP, Status.SINGULAR)
    assert sol.t_end < 2.0
