"""The compiled RK4 backend: buffers in, :class:`Solution` out.

The time loop itself is compiled (:mod:`piezoflag.integrate._compiled`); this
module sizes its output buffers, packs the options and builds the result.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from piezoflag.circuits.switching import new_state
from piezoflag.integrate._compiled.cycles import CS_PERIOD, new_cycle_state
from piezoflag.integrate._compiled.events import new_pair_state
from piezoflag.integrate._compiled.loop import (
    LoopOptions,
    Records,
    RunState,
    integrate,
)
from piezoflag.integrate.solution import STATUS_FROM_CODE, Solution
from piezoflag.model.system import FlagSystem
from piezoflag.params.options import CycleOptions, SolverOptions, StepOptions

__all__ = ["simulate_rk4"]


def simulate_rk4(
    system: FlagSystem,
    step: StepOptions,
    cycle: CycleOptions,
    x0: NDArray[np.float64],
) -> Solution:
    """Integrate with the compiled fixed-step RK4 loop (``dt`` already resolved)."""
    assert step.dt is not None  # resolved by simulate()
    dt = float(step.dt)
    lay = system.layout
    n_steps = int(np.ceil(cycle.t_max / dt - 1e-9))
    n_rec = n_steps // step.record_stride + 2
    out = Records(
        rec=np.zeros((n_rec, lay.n_state)),
        rec_t=np.zeros(n_rec),
        cyc=np.zeros((n_steps // 8 + 16, 3 + lay.n_acc + lay.n_pairs)),
        ev=np.zeros((max(16, n_steps // 4) if lay.n_pairs else 1, 6)),
    )
    opts = LoopOptions(
        dt=dt,
        t_max=float(cycle.t_max),
        t_min=float(cycle.t_min),
        stride=int(step.record_stride),
        sat_tol=float(cycle.saturation_tol),
        sat_cycles=int(cycle.saturation_cycles),
        blowup=float(cycle.blowup_amplitude),
        stat_tol=float(cycle.stationary_tol),
        stat_window=int(cycle.stationary_window),
    )
    st = RunState(
        mode=np.zeros(max(lay.n_pairs, 1), dtype=np.int64),
        pr=new_pair_state(lay.n_pairs),
        sw=new_state(lay.n_pairs),
        cs=new_cycle_state(),
    )
    status, nr, nc, ne, t_end, x_end = integrate(
        np.asarray(x0, dtype=np.float64), 0.0, system.kernel_model(), opts, out, st
    )
    return Solution(
        system=system,
        options=SolverOptions.from_parts(step, cycle),
        t=out.rec_t[:nr].copy(),
        x=out.rec[:nr].copy(),
        cycles=out.cyc[:nc].copy(),
        events=out.ev[: min(ne, out.ev.shape[0])].copy(),
        status=STATUS_FROM_CODE[int(status)],
        t_end=float(t_end),
        x_end=np.asarray(x_end).copy(),
        period_multiplicity=int(st.cs[CS_PERIOD]),
    )
