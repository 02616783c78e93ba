"""The backends registry (integrate/registry.py): the names the options
accept, each backend's signature and result type."""

from __future__ import annotations

import typing

import numpy as np
import pytest

from piezoflag.integrate.registry import BACKENDS
from piezoflag.integrate.rk4 import simulate_rk4
from piezoflag.integrate.solution import Solution, Status
from piezoflag.model.system import FlagSystem
from piezoflag.params.options import SolverOptions


def test_names() -> None:
    assert list(BACKENDS) == ["numba", "scipy"]
    assert BACKENDS["numba"] is simulate_rk4
    assert all(callable(b) for b in BACKENDS.values())
    # the options accept exactly the registered names
    hints = typing.get_type_hints(SolverOptions)
    assert set(typing.get_args(hints["backend"])) == set(BACKENDS)
    for name in BACKENDS:
        assert SolverOptions(backend=name).backend == name
    with pytest.raises(ValueError, match="backend must be one of 'numba', 'scipy'"):
        SolverOptions(backend="jax")  # type: ignore[arg-type]


@pytest.mark.parametrize("name", ["numba", "scipy"])
def test_backend_signature(paper_flag_tiny, name: str) -> None:
    """backend(system, step, cycle, x0) -> Solution on the same grid."""
    sysm = FlagSystem(paper_flag_tiny)
    opts = SolverOptions(dt=0.01, t_max=0.5, t_min=0.5, backend=name)
    sol = BACKENDS[name](sysm, opts.step, opts.cycle, sysm.initial_state(0.01))
    assert isinstance(sol, Solution)
    assert sol.status is Status.T_MAX
    assert sol.options == opts
    assert sol.t.shape == (51,)
    np.testing.assert_allclose(sol.t, 0.01 * np.arange(51), rtol=0, atol=1e-12)
    assert sol.t_end == pytest.approx(0.5, abs=1e-12)


def test_backends_agree_on_a_short_run(paper_flag_tiny) -> None:
    sysm = FlagSystem(paper_flag_tiny)
    opts = SolverOptions(dt=0.01, t_max=0.5, t_min=0.5)
    x0 = sysm.initial_state(0.01)
    a = BACKENDS["numba"](sysm, opts.step, opts.cycle, x0)
    b = BACKENDS["scipy"](sysm, opts.step, opts.cycle, x0)
    np.testing.assert_allclose(a.x_end, b.x_end, rtol=0, atol=1e-8)
