"""The compiled RK4 backend: buffers in, :class:`Solution` out.

The time loop itself is compiled (:mod:`piezoflag.integrate._compiled`); this
module sizes its output buffers (bounded whatever t_max/dt,
:mod:`piezoflag.integrate.limits`), packs the options and builds the result.
"""

from __future__ import annotations

import threading
from typing import Any

import numpy as np
from numpy.typing import NDArray

from piezoflag.circuits.switching import new_state
from piezoflag.integrate import limits
from piezoflag.integrate._compiled import aot
from piezoflag.integrate._compiled.cycles import (
    CS_DROPPED,
    CS_PERIOD,
    new_cycle_state,
)
from piezoflag.integrate._compiled.events import new_pair_state
from piezoflag.integrate._compiled.lawson import new_lawson
from piezoflag.integrate._compiled.loop import (
    LoopOptions,
    Records,
    RunState,
    integrate,
)
from piezoflag.integrate.solution import STATUS_FROM_CODE, Solution
from piezoflag.integrate.watch import run_watched, watched
from piezoflag.model.stability import linear_system
from piezoflag.model.system import FlagSystem
from piezoflag.params.options import CycleOptions, SolverOptions, StepOptions

__all__ = [
    "linear_block",
    "loop_arguments",
    "loop_solution",
    "new_buffers",
    "simulate_rk4",
]


def linear_block(system: FlagSystem, scheme: str) -> NDArray[np.float64]:
    """The linear part that the step takes exactly: for ``scheme="lawson"``
    the structural block of :func:`~piezoflag.model.stability.linear_system`
    without the circuits, (q, q̇)' = [[0, I], [−K/m, −C_d/m]] (q, q̇)
    (docs/speed.md §5); an empty (0, 0) block for the plain RK4 step."""
    if scheme != "lawson":
        return np.zeros((0, 0))
    n = system.flag.n_modes
    a, _ = linear_system(system.flag, (), system.basis)
    return np.ascontiguousarray(a[: 2 * n, : 2 * n])


def new_buffers(
    layout: Any, step: StepOptions, cycle: CycleOptions
) -> tuple[Records, RunState]:
    """Output buffers of a compiled loop, each bounded whatever t_max/dt
    (:mod:`piezoflag.integrate.limits`), and the circuits' run state."""
    assert step.dt is not None
    n_steps = int(np.ceil(cycle.t_max / step.dt - 1e-9))
    n_rec = min(
        n_steps // step.record_stride + 2, limits.sample_capacity(layout.n_state)
    )
    n_cyc = min(n_steps // 8 + 16, limits.CYCLE_ROWS)
    n_ev = min(max(16, n_steps // 4), limits.EVENT_ROWS) if layout.n_pairs else 1
    out = Records(
        rec=np.zeros((n_rec, layout.n_state)),
        rec_t=np.zeros(n_rec),
        cyc=np.zeros((n_cyc, 3 + layout.n_acc + layout.n_pairs)),
        ev=np.zeros((n_ev, 6)),
    )
    st = RunState(
        mode=np.zeros(max(layout.n_pairs, 1), dtype=np.int64),
        pr=new_pair_state(layout.n_pairs),
        sw=new_state(layout.n_pairs),
        cs=new_cycle_state(),
    )
    return out, st


def loop_solution(
    system: Any,
    step: StepOptions,
    cycle: CycleOptions,
    out: Records,
    st: RunState,
    result: tuple[Any, ...],
) -> Solution:
    """The :class:`Solution` of a compiled loop's ``result`` (status, n_rec,
    n_cyc, n_ev, t_end, x_end) and buffers."""
    status, nr, nc, ne, t_end, x_end = result
    n_rec, n_ev = out.rec.shape[0], out.ev.shape[0]
    nr, ne = int(nr), int(ne) if system.layout.n_pairs else 0
    return Solution(
        system=system,
        options=SolverOptions.from_parts(step, cycle),
        t=limits.ring_order(out.rec_t, nr),
        x=limits.ring_order(out.rec, nr),
        cycles=out.cyc[:nc].copy(),
        events=limits.ring_order(out.ev, ne),
        status=STATUS_FROM_CODE[int(status)],
        t_end=float(t_end),
        x_end=np.asarray(x_end).copy(),
        period_multiplicity=int(st.cs[CS_PERIOD]),
        samples_dropped=max(nr - n_rec, 0),
        cycles_dropped=int(st.cs[CS_DROPPED]),
        events_dropped=max(ne - n_ev, 0),
    )


def loop_arguments(
    system: FlagSystem,
    step: StepOptions,
    cycle: CycleOptions,
    x0: NDArray[np.float64],
) -> tuple[Any, ...]:
    """The compiled loop's arguments (x0, t0, model, options, fresh output
    buffers, run state, the Lawson step's state or ``None`` for RK4), ``dt``
    already resolved; ``[4]`` and ``[5]`` are the buffers and run state
    :func:`loop_solution` reads."""
    assert step.dt is not None  # resolved by simulate()
    out, st = new_buffers(system.layout, step, cycle)
    opts = LoopOptions(
        dt=float(step.dt),
        t_max=float(cycle.t_max),
        t_min=float(cycle.t_min),
        stride=int(step.record_stride),
        sat_tol=float(cycle.saturation_tol),
        sat_cycles=int(cycle.saturation_cycles),
        blowup=float(cycle.blowup_amplitude),
        stat_tol=float(cycle.stationary_tol),
        stat_window=int(cycle.stationary_window),
        accel=1.0 if cycle.extrapolate else 0.0,
        geometric=1.0 if cycle.saturation_rule == "geometric" else 0.0,
    )
    lw = (
        new_lawson(linear_block(system, step.scheme), system.n_state)
        if step.scheme == "lawson"
        else None
    )
    x = np.asarray(x0, dtype=np.float64)
    return x, 0.0, system.kernel_model(), opts, out, st, lw


def simulate_rk4(
    system: FlagSystem,
    step: StepOptions,
    cycle: CycleOptions,
    x0: NDArray[np.float64],
) -> Solution:
    """Integrate with the compiled fixed-step RK4 loop (``dt`` already resolved).

    The loop compiled ahead of time (:mod:`piezoflag.integrate._compiled.aot`,
    the same function, equal to the bit) runs it when it is installed and
    fresh, nothing watches the run and it is called from the main thread (its
    call holds the GIL: a progress bar, or threads running loops side by side,
    need the JIT's ``nogil`` loop); else the JIT.
    """
    args = loop_arguments(system, step, cycle, x0)
    free = not watched() and threading.current_thread() is threading.main_thread()
    kernel = aot.loop_for(args) if free else None
    loop = integrate if kernel is None else kernel
    result = run_watched(  # a progress bar may watch it (integrate.watch)
        lambda: loop(*args), args[4].rec_t, args[3].t_max
    )
    return loop_solution(system, step, cycle, args[4], args[5], result)
