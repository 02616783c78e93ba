"""The integrators, registered in one place.

Each backend is ``backend(system, step, cycle, x0) -> Solution`` with the
step already resolved (``step.dt`` not ``None``):

* ``"numba"``: the compiled fixed-step RK4 loop (:mod:`.rk4`), the default;
* ``"scipy"``: DOP853 on the NumPy right-hand side (:mod:`.scipy_backend`),
  the cross-check and benchmark baseline.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

from piezoflag.integrate.rk4 import simulate_rk4
from piezoflag.integrate.solution import Solution
from piezoflag.model.system import FlagSystem
from piezoflag.params.options import CycleOptions, SolverOptions, StepOptions

__all__ = ["BACKENDS"]


def _scipy(
    system: FlagSystem,
    step: StepOptions,
    cycle: CycleOptions,
    x0: NDArray[np.float64],
) -> Solution:
    # imported on use: the baseline is not needed by a plain run
    from piezoflag.integrate.scipy_backend import simulate_scipy

    return simulate_scipy(system, SolverOptions.from_parts(step, cycle), x0)


BACKENDS: dict[str, Callable[..., Any]] = {
    "numba": simulate_rk4,
    "scipy": _scipy,
}
