"""pytest-benchmark: one RHS evaluation and one short SSHI run (on demand).

Run with ``pytest benchmarks/bench_rhs.py --benchmark-only -p no:cacheprovider``
(``bench_*.py`` is never collected by ``pytest tests``). Each benchmark stores
its error next to its time in ``extra_info``.
"""

from __future__ import annotations

import numpy as np
import pytest
from _common import flag_with, pairs

from piezoflag.integrate.simulate import simulate
from piezoflag.model.system import FlagSystem
from piezoflag.params.options import SolverOptions


@pytest.fixture(scope="module", params=[8, 10])
def system(request: pytest.FixtureRequest) -> FlagSystem:
    """The Fig. 2 flag with one SSHI pair."""
    return FlagSystem(flag_with(None, request.param), pairs("sshi", 4.0))


def test_rhs_numba(benchmark, system: FlagSystem) -> None:
    """Compiled RHS (includes the Python call overhead of ``eval_rhs``)."""
    x = 0.1 * np.random.default_rng(0).standard_normal(system.n_state)
    dx, _ = benchmark(system.compiled_rhs, x)
    ref = system.rhs(0.0, x)
    benchmark.extra_info["max_rel_diff_vs_numpy"] = float(
        np.max(np.abs(dx - ref)) / np.max(np.abs(ref))
    )


def test_rhs_numpy(benchmark, system: FlagSystem) -> None:
    """NumPy reference RHS."""
    x = 0.1 * np.random.default_rng(0).standard_normal(system.n_state)
    benchmark(system.rhs, 0.0, x)


def test_sshi_period(benchmark, system: FlagSystem) -> None:
    """About one flapping period with SSHI events (t = 6), error vs dt/2."""
    opts = SolverOptions(t_max=6.0, t_min=6.0)
    simulate(system, opts)
    sol = benchmark(simulate, system, opts)
    fine = simulate(system, SolverOptions(t_max=6.0, t_min=6.0, dt=0.005))
    benchmark.extra_info["x_end_err_vs_dt_half"] = float(
        np.max(np.abs(sol.x_end - fine.x_end))
    )
