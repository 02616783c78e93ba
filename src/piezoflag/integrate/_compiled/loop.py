"""The compiled time loop: fixed-step RK4 on a uniform grid, steps split at
every circuit event and limited by each circuit mode's longest step
(docs/model.md §6.2–§6.4).
"""

from __future__ import annotations

import math
from collections import namedtuple
from typing import Any

import numpy as np

from piezoflag._jit import jit, jit_nogil
from piezoflag.circuits.hybrid import C_MAXSTEP
from piezoflag.circuits.switching import SW_SCHED
from piezoflag.integrate._compiled.accel import ACC_LEN, NSEC, section_jump
from piezoflag.integrate._compiled.cycles import (
    CS_DECAYED,
    CS_PERIOD,
    CS_STATIONARY,
    cycle_step,
    geometric_stop,
)
from piezoflag.integrate._compiled.events import (
    PR_NSW,
    StepEnds,
    apply_events,
    find_events,
)
from piezoflag.integrate._compiled.lawson import lawson_step, propagators
from piezoflag.integrate._compiled.stepper import Scratch, rk4_step
from piezoflag.integrate.solution import (
    STATUS_BLEW_UP,
    STATUS_DECAYED,
    STATUS_SATURATED,
    STATUS_SINGULAR,
    STATUS_STATIONARY,
    STATUS_TMAX,
)
from piezoflag.model.layout import L_BASE
from piezoflag.model.rhs import deriv

__all__ = [
    "LoopOptions",
    "Records",
    "RunState",
    "integrate",
    "on_grid_point",
    "stop_status",
    "substep",
]

#: Stepping and stop options of the loop (from StepOptions and CycleOptions);
#: ``accel`` > 0 turns on the extrapolation of :mod:`.accel`, ``geometric``
#: > 0 the geometric saturation rule (:func:`.cycles.geometric_stop`).
LoopOptions = namedtuple(
    "LoopOptions",
    "dt t_max t_min stride sat_tol sat_cycles blowup stat_tol stat_window accel "
    "geometric",
)

#: Output buffers, each bounded whatever t_max/dt: the rings of samples
#: ``rec`` (state) and ``rec_t`` (time) every ``stride`` grid steps (sample k
#: at row k mod len), the cycle table ``cyc`` (its older half dropped when
#: full) and the ring of the switch log ``ev`` (time, pair, v before, v after,
#: energy lost, kind).
Records = namedtuple("Records", "rec rec_t cyc ev")

#: Per-run state of the circuits: each pair's mode, runtime columns
#: (events.PR_*) and switching-law state (switching.SW_*); the cycle state.
RunState = namedtuple("RunState", "mode pr sw cs")


@jit
def substep(h: float, mode: Any, model: Any) -> float:  # pragma: no cover - compiled
    """h limited by the longest step of each pair's current mode."""
    ctab = model.circuits
    for p in range(ctab.shape[0]):
        ms = ctab[p, C_MAXSTEP + mode[p]]
        if ms < h:
            h = ms
    return h


@jit
def _advance(
    x: Any, k1: Any, h: float, mode: Any, out: Any, model: Any, scratch: Any, lw: Any
) -> bool:  # pragma: no cover - compiled
    """One step of the chosen scheme: the classical RK4 step where ``lw`` is
    None, else the Lawson RK4 step."""
    if lw is None:
        return rk4_step(x, k1, h, mode, out, model, scratch)
    return lawson_step(x, k1, h, mode, out, model, scratch, lw)


@jit
def _start_lawson(lw: Any, dt: float) -> None:  # pragma: no cover - compiled
    """The grid step's e^{A dt} into cache slot 0 (Lawson step only)."""
    if lw is not None:
        propagators(lw, dt)


@jit
def _blew_up(xn: Any, model: Any, blowup: float) -> bool:  # pragma: no cover
    """|q|, |q̇| or |y(1)| beyond ``blowup``, or not finite."""
    tip = model.tip
    nm = tip.shape[0]
    y1 = 0.0
    for k in range(nm):
        y1 += tip[k] * xn[k]
    for i in range(2 * nm):
        if not math.isfinite(xn[i]) or abs(xn[i]) > blowup:
            return True
    return not math.isfinite(y1) or abs(y1) > blowup


@jit
def _idle(mode: Any, sw: Any) -> bool:  # pragma: no cover - compiled
    """Every pair in mode 0 with no switch scheduled (a cycle may end a run)."""
    for p in range(mode.shape[0]):
        if mode[p] != 0 or sw[p, SW_SCHED] < np.inf:
            return False
    return True


@jit
def on_grid_point(
    t: float,
    t0: float,
    n_steps: int,
    grid_next: float,
    x: Any,
    opts: Any,
    out: Any,
    n_rec: int,
) -> tuple[float, int, float, int]:  # pragma: no cover - compiled
    """After a step ending at t: if it reached the next grid point, snap t to
    it, advance the grid and record the sample every ``opts.stride`` grid
    steps (ring ``out.rec``). Returns (t, n_steps, grid_next, n_rec)."""
    dt = opts.dt
    if abs(grid_next - t) <= 1e-9 * dt:
        t = grid_next
        n_steps += 1
        # the last step is shortened so that the run ends exactly at t_max
        on_grid = abs(t - (t0 + n_steps * dt)) <= 1e-9 * dt
        grid_next = min(t0 + (n_steps + 1) * dt, opts.t_max)
        if on_grid and n_steps % opts.stride == 0:
            r = n_rec % out.rec.shape[0]  # a ring: the last samples are kept
            out.rec[r, :] = x
            out.rec_t[r] = t
            n_rec += 1
    return t, n_steps, grid_next, n_rec


@jit
def stop_status(t: float, st: Any, opts: Any) -> int:  # pragma: no cover - compiled
    """The status that ends the run at t (decayed; saturated or stationary
    once t ≥ t_min with every switch open), or −1 to go on."""
    if st.cs[CS_DECAYED] > 0.5:
        return STATUS_DECAYED
    periodic = st.cs[CS_PERIOD] > 0.0
    if (periodic or st.cs[CS_STATIONARY] > 0.5) and t >= opts.t_min:
        if _idle(st.mode, st.sw):
            return STATUS_SATURATED if periodic else STATUS_STATIONARY
    return -1


@jit_nogil  # piezoflag.integrate.watch runs it in a thread
def integrate(
    x0: Any, t0: float, model: Any, opts: Any, out: Any, st: Any, lw: Any
) -> tuple[int, int, int, int, float, Any]:  # pragma: no cover - compiled
    """Integrate from ``x0`` until saturation, blow-up, decay or ``t_max``.

    ``lw`` is the :class:`~.lawson.Lawson` state of the Lawson step, or
    ``None`` for the classical RK4 step (StepOptions.scheme, docs/speed.md §5).
    Each is its own specialisation: numba prunes the ``lw is None`` branches,
    so the RK4 loop compiles and runs without the Lawson code, as before it,
    and the functions that take ``opts`` are shared by both.

    Returns
    -------
    tuple
        (status, n_rec, n_cyc, n_ev, t_end, x_end): n_rec and n_ev count every
        sample and event written to their rings, n_cyc the rows of the cycle
        table; the period multiplicity of a saturated cycle is
        ``st.cs[CS_PERIOD]``, the cycles dropped from the table
        ``st.cs[CS_DROPPED]``.
    """
    n = x0.size
    npair = model.circuits.shape[0]
    p1 = max(npair, 1)
    nm = model.phi.shape[0]
    rows = 15 + 4 * nm + p1
    cols = max(model.phi.shape[1], 2 * nm + 3 * max(model.end_slopes.shape[0], 1))
    work = np.zeros((rows, cols))
    scratch = Scratch(
        np.empty(n), np.empty(n), np.empty(n), np.empty(n), np.zeros(6 * p1), work
    )
    x = x0.copy()
    xn = np.empty(n)
    k1 = np.empty(n)
    k1n = np.empty(n)
    aux = np.zeros(6 * p1)
    auxn = np.zeros(6 * p1)
    sp = StepEnds(x, xn, k1, k1n, aux, auxn)
    acc = np.zeros(ACC_LEN)
    sec = np.zeros((NSEC + 1, max(model.layout[L_BASE], 1)))
    is_accel = opts.accel > 0.0
    dt = opts.dt
    t = t0
    if not deriv(x, st.mode, k1, aux, model, work):
        return STATUS_SINGULAR, 0, 0, 0, t, x
    grid_next = min(t0 + dt, opts.t_max)
    n_steps = 0
    out.rec[0, :] = x
    out.rec_t[0] = t
    n_rec = 1
    n_cyc = 0
    n_ev = 0
    status = STATUS_TMAX
    nsw = st.pr[:, PR_NSW]
    _start_lawson(lw, dt)
    while t < opts.t_max - 1e-12 * dt:
        h = substep(grid_next - t, st.mode, model)
        if not _advance(x, k1, h, st.mode, xn, model, scratch, lw):
            status = STATUS_SINGULAR
            break
        if not deriv(xn, st.mode, k1n, auxn, model, work):
            status = STATUS_SINGULAR
            break
        t_ev = find_events(t, h, sp, st.mode, st.pr, st.sw, model)
        if t_ev <= h:
            # split the step at the earliest event
            if t_ev > 1e-14 * h:
                if not _advance(x, k1, t_ev, st.mode, xn, model, scratch, lw):
                    status = STATUS_SINGULAR
                    break
            else:
                for i in range(n):
                    xn[i] = x[i]
                t_ev = 0.0
            h = t_ev
            n_ev = apply_events(
                t, t_ev, dt, xn, st.mode, st.pr, st.sw, model, out.ev, n_ev
            )
            if not deriv(xn, st.mode, k1n, auxn, model, work):
                status = STATUS_SINGULAR
                break
        n_prev = n_cyc
        n_cyc = cycle_step(t, h, sp, nsw, model, out.cyc, n_cyc, st.cs, opts)
        if opts.geometric > 0.0 and n_cyc != n_prev and n_cyc >= 4:
            geometric_stop(out.cyc, n_cyc, npair, st.cs, opts)
        if is_accel and n_cyc != n_prev and _idle(st.mode, st.sw):
            h_cut = section_jump(
                t, h, sp, out.cyc, n_cyc, st.cs, acc, sec, opts, model.tip
            )
            if h_cut >= 0.0:
                h = h_cut
                if not deriv(xn, st.mode, k1n, auxn, model, work):
                    status = STATUS_SINGULAR
                    break
        # accept the step
        for i in range(n):
            x[i] = xn[i]
            k1[i] = k1n[i]
        for i in range(aux.size):
            aux[i] = auxn[i]
        t += h
        if _blew_up(x, model, opts.blowup):
            status = STATUS_BLEW_UP
            break
        t, n_steps, grid_next, n_rec = on_grid_point(
            t, t0, n_steps, grid_next, x, opts, out, n_rec
        )
        stop = stop_status(t, st, opts)
        if stop >= 0:
            status = stop
            break
    return status, n_rec, n_cyc, n_ev, t, x
