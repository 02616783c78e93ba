"""Time integration: :func:`simulate` → :class:`~piezoflag.integrate.solution.Solution`.

The solver (compiled RK4 kernel, or SciPy's DOP853 on the NumPy right-hand
side), the switching events and the result are kept separate, after diffrax:
the result object carries a :class:`Status` whose values are actionable
messages, and ``raise_on_failure=True`` turns failures into
:class:`~piezoflag.errors.IntegrationError`.

Every run's step is compared with the RK4 stability limit of the fastest
time scale of the system (:func:`~piezoflag.integrate.timestep.stability_limit`):
a compiled-RK4 run whose step is above it is reported as
``Status.NUMERICAL_INSTABILITY``, never as physics. The number of steps is
capped (:mod:`piezoflag.integrate.limits`) and every record is bounded.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np
from numpy.typing import NDArray

from piezoflag.errors import IntegrationError
from piezoflag.integrate.limits import check_steps, resolve_max_steps
from piezoflag.integrate.registry import BACKENDS
from piezoflag.integrate.solution import Solution, Status, StepLimit
from piezoflag.integrate.start import mode_start
from piezoflag.integrate.timestep import (
    LOWERED_FRACTION,
    default_time_step,
    stability_limit,
)
from piezoflag.model.full.system import ExactFlagSystem
from piezoflag.model.system import FlagSystem
from piezoflag.params.options import SolverOptions

__all__ = ["simulate"]

FloatArray = NDArray[np.float64]


def _raise_or_return(sol: Solution, raise_on_failure: bool) -> Solution:
    if raise_on_failure and sol.status not in (
        Status.SATURATED,
        Status.DECAYED,
        Status.STATIONARY,
    ):
        raise IntegrationError(sol.message)
    return sol


def _checked_x0(system: Any, opts: SolverOptions, x0: Any) -> FloatArray:
    """``x0`` validated (shape, finite) and restarted, or the system's start."""
    if x0 is None:
        if opts.start == "mode" and isinstance(system, FlagSystem):
            # docs/speed.md §1: on the unstable mode (None: linearly stable)
            x_mode = mode_start(system)
            if x_mode is not None:
                return x_mode
        return np.asarray(system.initial_state(opts.perturbation))
    x = np.array(x0, dtype=float)
    if x.shape != (system.n_state,):
        raise ValueError(
            f"x0 must have shape ({system.n_state},) for this system (got "
            f"x0.shape={x.shape})."
        )
    if not np.all(np.isfinite(x)):
        raise ValueError("x0 must be finite (got NaN or inf entries).")
    # energy integrals restart from zero; a closed switch cannot be resumed
    return np.asarray(
        system.layout.restart(x, [c.rest_state_j for c in system.circuits])
    )


def _simulate_full(
    system: ExactFlagSystem,
    opts: SolverOptions,
    x0: FloatArray | None,
    max_steps: int | None,
) -> Solution:
    """The exact flag: the compiled BDF2 loop (its step is an accuracy choice,
    default :data:`~piezoflag.integrate.bdf2.DEFAULT_DT_FULL`; the scheme is
    implicit, so no stability limit applies)."""
    from piezoflag.integrate.bdf2 import DEFAULT_DT_FULL, simulate_bdf2

    if opts.backend != "numba":
        raise ValueError(
            f"backend must be 'numba' for the full model (got backend="
            f"{opts.backend!r}): its NumPy reference is the residual "
            "ExactFlagSystem.structural_residual, checked against the kernel."
        )
    if opts.scheme != "rk4":
        raise ValueError(
            f"scheme must be 'rk4' for the full model (got scheme="
            f"{opts.scheme!r}): its BDF2 loop has no Lawson step."
        )
    if opts.saturation_rule != "matches":
        raise ValueError(
            f"saturation_rule must be 'matches' for the full model (got "
            f"saturation_rule={opts.saturation_rule!r}): its BDF2 loop keeps "
            "the count rule."
        )
    x = _checked_x0(system, opts, x0)
    step = opts.step
    if step.dt is None:
        # a switch restarts the history; at 0.01 the energy balance of an SSHI
        # cycle closes to 11 %, at 0.005 to 0.5 % (docs/full_model.md §4)
        dt = DEFAULT_DT_FULL if not system.is_switched else 0.5 * DEFAULT_DT_FULL
        step = dataclasses.replace(step, dt=dt)
    assert step.dt is not None
    check_steps(
        opts.cycle.t_max, step.dt, resolve_max_steps(opts, max_steps),
        "the full model's default step",
    )
    return simulate_bdf2(system, step, opts.cycle, x)


#: Ends of a run from the mode start that make it start again from the
#: perturbation (see :func:`simulate`).
_START_FAILURES = frozenset({Status.BLEW_UP, Status.SINGULAR})


def simulate(
    system: FlagSystem | ExactFlagSystem,
    options: SolverOptions | None = None,
    x0: FloatArray | None = None,
    *,
    raise_on_failure: bool = False,
    max_steps: int | None = None,
) -> Solution:
    """Integrate the coupled flag–circuit system until its cycle saturates.

    Parameters
    ----------
    system
        The flag and its electrode pairs: a :class:`FlagSystem` (the cubic
        model, compiled RK4 or SciPy) or an
        :class:`~piezoflag.model.full.system.ExactFlagSystem` (the full model,
        compiled BDF2).
    options
        Solver options; default :class:`SolverOptions()`.
    x0
        Initial state, shape (n_state,); default q₁ = ``options.perturbation``.
        Pass a previous ``Solution.x_end`` to continue from a neighbour's
        cycle (continuation).
    raise_on_failure
        Raise :class:`IntegrationError` unless the run saturated or decayed.
    max_steps
        Cap on the grid steps ceil(t_max/dt) (default ``options.max_steps``
        where SolverOptions has it, else
        :data:`~piezoflag.integrate.limits.DEFAULT_MAX_STEPS`).

    Returns
    -------
    Solution
        With ``status`` NUMERICAL_INSTABILITY if the compiled RK4 step was
        above the stability limit (``step_limit`` gives the numbers).

    Raises
    ------
    ValueError
        On a bad ``x0``, or if t_max/dt exceeds ``max_steps``.

    Examples
    --------
    >>> from piezoflag.params import FlagParams
    >>> sysm = FlagSystem(FlagParams(u_star=14.5, m_star=0.67, h_star=0.3, n_modes=4))
    >>> sol = simulate(sysm, SolverOptions(t_max=5.0, t_min=1.0))
    >>> sol.status.name, round(sol.t_end, 12)
    ('T_MAX', 5.0)
    """
    opts = options if options is not None else SolverOptions()
    if not isinstance(opts, SolverOptions):
        raise TypeError(f"options must be a SolverOptions (got {type(opts).__name__}).")
    if isinstance(system, ExactFlagSystem):
        return _raise_or_return(
            _simulate_full(system, opts, x0, max_steps), raise_on_failure
        )
    from_mode = x0 is None and opts.start == "mode"
    x0 = _checked_x0(system, opts, x0)
    from_mode = from_mode and not np.array_equal(
        x0, system.initial_state(opts.perturbation)
    )
    step, cycle = opts.step, opts.cycle
    fastest = stability_limit(system)
    auto_dt = default_time_step(system, fastest, step.scheme)
    auto = step.dt is None
    if auto:
        step = dataclasses.replace(step, dt=auto_dt)
    assert step.dt is not None
    why = ""
    if auto:
        lowered = auto_dt == LOWERED_FRACTION * fastest.limit
        why = f"{LOWERED_FRACTION} x the RK4 limit of {fastest.describe()}"
        why = why if lowered else "the accuracy rule of docs/model.md (6.3)"
    check_steps(cycle.t_max, step.dt, resolve_max_steps(opts, max_steps), why)
    limit = StepLimit(
        dt=float(step.dt),
        limit=fastest.limit,
        scale=fastest.describe(),
        auto_dt=auto_dt,
    )
    sol = BACKENDS[step.backend](system, step, cycle, x0)
    if from_mode and sol.status in _START_FAILURES:
        # the mode start is an acceleration, never physics: its amplitude
        # (MODE_START_AMPLITUDE) can lie far above a small cycle and past the
        # cubic model's range (a heavy flag in water: tip 0.3 against a cycle
        # of 0.02 blows up at t = 0.4), so the run is redone from the paper's
        # perturbation, whose answer stands (docs/speed.md §1)
        return simulate(
            system,
            dataclasses.replace(opts, start="perturbation"),
            raise_on_failure=raise_on_failure,
            max_steps=max_steps,
        )
    sol = dataclasses.replace(sol, step_limit=limit)
    if step.backend == "numba" and limit.exceeded:
        # an explicit step beyond the limit: whatever the loop returned
        # (blow-up, or a spurious cycle), the run says nothing about physics
        sol = dataclasses.replace(
            sol, status=Status.NUMERICAL_INSTABILITY, loop_status=sol.status
        )
    return _raise_or_return(sol, raise_on_failure)
