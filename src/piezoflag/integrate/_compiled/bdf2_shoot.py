"""The full model's period map: the compiled BDF2 scheme of
:mod:`piezoflag.integrate._compiled.bdf2` over n equal steps, for shooting
(docs/full_model.md §9).

The map starts with the Taylor start from the state (as the time loop does
after every event), so it is a function of the state and the discrete state
alone, never of a step history. Every circuit event is handled as in the time
loop (the step redone to the event, the jump, the history restarted), so a
perturbed start moves the switch times with it: a finite-difference monodromy
of this map carries the saltation matrices implicitly.

Two things differ from the loop after an event, so that the map is smooth in
the start's phase (docs/full_model.md §9.1; the loop is unchanged): the
velocity handed to the restart is the derivative of the cubic through the
redone step's end and the three history nodes (the scheme's own is the
quadratic's, whose O(τ(τ + h)) error depends on where the event falls in its
step), and the steps after the event are a fresh uniform grid from the event
to ``t_end`` (not the remainder of the old grid, whose first step's length
again depends on that position).
"""

from __future__ import annotations

from collections import namedtuple
from typing import Any

import numpy as np

from piezoflag._jit import jit
from piezoflag.integrate._compiled.bdf2 import (
    History,
    _advance,
    _push,
    new_work_compiled,
    restart,
)
from piezoflag.integrate._compiled.events import StepEnds, apply_events, find_events
from piezoflag.integrate._compiled.loop import substep

__all__ = ["SHOOT_NEWTON", "SHOOT_OK", "ShootDiscrete", "bdf2_period_map"]

#: The discrete state the event logic reads and updates: each pair's mode,
#: the events' runtime columns, the switching law's memory and the event ring.
ShootDiscrete = namedtuple("ShootDiscrete", "mode pr sw ev")

#: Statuses of :func:`bdf2_period_map`.
SHOOT_OK = 0
SHOOT_NEWTON = 1


@jit
def _event_velocity(t1: float, hist: Any, xn: Any, n: int) -> None:  # pragma: no cover
    """θ_t in ``xn`` ← the derivative at t1 of the cubic through θ(t1) (in
    ``xn``) and the history nodes (docs/full_model.md §9.1): O(h³), against
    the step's O(τ(τ + h)) quadratic one."""
    nd = np.empty(4)
    nd[0] = t1
    for j in range(3):
        nd[j + 1] = hist.t[j]
    w = np.zeros(4)
    for j in range(1, 4):
        w[0] += 1.0 / (t1 - nd[j])
    for i in range(1, 4):  # the Lagrange basis' derivatives at node 0
        num = 1.0
        den = 1.0
        for j in range(4):
            if j != i:
                den *= nd[i] - nd[j]
                if j != 0:
                    num *= t1 - nd[j]
        w[i] = num / den
    for i in range(n):
        xn[n + i] = (
            w[0] * xn[i]
            + w[1] * hist.th[0, i]
            + w[2] * hist.th[1, i]
            + w[3] * hist.th[2, i]
        )


@jit
def bdf2_period_map(
    x0: Any, t_end: float, n_steps: int, model: Any, opts: Any, st: Any
) -> tuple[int, int, Any, Any]:  # pragma: no cover - compiled
    """Integrate ``x0`` from t = 0 to ``t_end`` in ``n_steps`` equal steps
    h, each event's step redone to it and followed by ⌈(t_end − t_e)/h⌉ equal
    steps to ``t_end`` (docs/full_model.md §9.1).

    ``st`` (mode, pr, sw, ev) is updated in place to the discrete state at
    ``t_end`` (the law's times counted from 0). ``opts`` is a
    :data:`~piezoflag.integrate._compiled.bdf2.BDFOptions` (only ``dt``,
    ``newton_tol`` and ``jac_reuse`` are read; ``dt`` sets the Taylor start's
    history spacing, as in the loop).

    Returns
    -------
    tuple
        (status SHOOT_*, number of events logged, x at ``t_end``, ẋ at
        ``t_end`` from the exact acceleration, for the Newton matrix).
    """
    n = model.D.shape[0]
    npair = model.circuits.shape[0]
    m = x0.size
    p1 = max(npair, 1)
    ws = new_work_compiled(n, npair)
    hist = History(np.zeros((3, n)), np.zeros((2, max(2 * npair, 1))), np.zeros(3))
    x = x0.copy()
    xn = np.empty(m)
    k1 = np.zeros(m)
    k1n = np.zeros(m)
    aux = np.zeros(6 * p1)
    auxn = np.zeros(6 * p1)
    sp = StepEnds(x, xn, k1, k1n, aux, auxn)
    h_grid = t_end / n_steps
    # the Taylor start's spacing is the step itself, as in the loop
    dt = h_grid
    t = 0.0
    if not restart(x, dt, t, st.mode, model, ws, hist, k1, aux):
        return SHOOT_NEWTON, 0, x, k1
    # the grid: t0 + k·hg, k = 0 … n_tot (restarted at each event)
    t0 = 0.0
    n_tot = n_steps
    n_done = 0
    grid_next = h_grid
    n_ev = 0
    while n_done < n_tot:
        h = substep(grid_next - t, st.mode, model)
        if not _advance(h, sp, st.mode, model, ws, hist, opts):
            return SHOOT_NEWTON, n_ev, x, k1
        t_ev = find_events(t, h, sp, st.mode, st.pr, st.sw, model)
        jumped = False
        if t_ev <= h:
            if t_ev > 1e-14 * h:
                if not _advance(t_ev, sp, st.mode, model, ws, hist, opts):
                    return SHOOT_NEWTON, n_ev, x, k1
                _event_velocity(t + t_ev, hist, xn, n)
            else:
                for i in range(m):
                    xn[i] = x[i]
                t_ev = 0.0
            h = t_ev
            n_ev = apply_events(
                t, t_ev, dt, xn, st.mode, st.pr, st.sw, model, st.ev, n_ev
            )
            jumped = True
        t += h
        for i in range(m):
            x[i] = xn[i]
        if jumped:
            # a fresh uniform grid from the event to t_end, steps ≤ h_grid
            n_tot = max(int(np.ceil((t_end - t) / h_grid - 1e-9)), 1)
            t0 = t
            dt = (t_end - t) / n_tot
            n_done = 0
            grid_next = t0 + dt
            if dt <= 1e-9 * h_grid:  # the event is at t_end itself
                t = t_end
                n_done = n_tot
                dt = h_grid
            if not restart(x, dt, t, st.mode, model, ws, hist, k1, aux):
                return SHOOT_NEWTON, n_ev, x, k1
        else:
            _push(hist, xn, t, model)
            for i in range(m):
                k1[i] = k1n[i]
            for i in range(aux.size):
                aux[i] = auxn[i]
        if not jumped and abs(grid_next - t) <= 1e-9 * dt:
            # on the grid: pin t to t0 + k·hg exactly (no drift of the period)
            n_done += 1
            t = t0 + n_done * dt
            grid_next = t0 + (n_done + 1) * dt
    # ẋ at the end from the exact acceleration (the Taylor start computes it)
    if not restart(x, dt, t, st.mode, model, ws, hist, k1, aux):
        return SHOOT_NEWTON, n_ev, x, k1
    return SHOOT_OK, n_ev, x, k1
