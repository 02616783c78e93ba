"""Plain NumPy/SciPy integration path: ``SolverOptions(backend="scipy")``.

The same equations as the compiled kernel (:meth:`FlagSystem.rhs`, MODEL.md
§5.3, §5.5), integrated with :func:`scipy.integrate.solve_ivp` (DOP853,
``rtol = SolverOptions.rtol``, ``atol = 1e-3 rtol``) and switching handled by
``solve_ivp`` events. It returns the same :class:`~piezoflag.integrate.Solution`
as the kernel: samples on the uniform grid ``dt·k`` every ``record_stride``
steps (from the dense output, through ``t_eval``), the cycle table at each
up-crossing of y(1, t), the switch log, status, ``t_end`` and ``x_end``.

It exists to cross-check the kernel and as the honest baseline of the
benchmarks; it is one to two orders of magnitude slower.

Event handling, the same rules as :func:`piezoflag.kernels.integrate`:

* trigger of pair p (switch open, none scheduled): a *terminal* event on
  g_p = dΔθ_p/dt (``trigger="theta"``) or on dv_p/dt (``"voltage"``). Its
  ``direction`` enforces strict max/min alternation; at each stop the lock-out
  and the amplitude hysteresis (fraction of the last swing) are checked, and a
  rejected extremum is stepped over;
* ideal SSHI: v_p → −γ v_p, the loss ½ℓ(1 − γ²)v² is booked, the integrator
  restarts (no stale stage reused across the jump);
* resolved SSHI (``sshi-rlc``): the switch closes (``FlagSystem.rhs`` takes
  ``closed``) and a terminal event on j_p = 0 opens it again;
* ``switch_delay``: the switch acts at a scheduled time (a segment end);
* y(1, t) = 0 upwards: a terminal event that records a cycle and runs the
  saturation and decay tests; extrema of y(1) (non-terminal) give its max/min;
* blow-up: a terminal event on ``blowup_amplitude`` − max(|q|, |q̇|, |y(1)|).

After an event stops the integration at t_e, that event function is held at
the sign it has just after the crossing until t_e + 1e-9 (well below any
step): a root-finder residual of either sign at the restart point would
otherwise be detected again as a crossing.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.integrate import solve_ivp

from piezoflag.integrate import kernels
from piezoflag.integrate.solution import EVENT_JUMP, Solution, Status
from piezoflag.model.system import FlagSystem
from piezoflag.params.options import SolverOptions

__all__ = ["simulate_scipy"]

FloatArray = NDArray[np.float64]

_MASK_TIME = 1e-9  # flow time units; far below the smallest DOP853 step here


class _Singular(Exception):
    """The mass matrix could not be solved."""


@dataclass
class _PairState:
    """Switching state of one electrode pair (mirrors the kernel's arrays)."""

    kind: int
    trigger: int
    inv: float
    delay: float
    lockout: float
    hysteresis: float
    ell: float
    beta: float
    kc: float
    last_type: float = 0.0
    last_t: float = -1e300
    last_val: float = 0.0
    last_swing: float = 0.0
    sched: float = math.inf
    closed: bool = False
    j_direction: float = 0.0
    v_close: float = 0.0
    e_close: float = 0.0
    n_switch: float = 0.0


def _make_event(
    fun: Callable[[float, FloatArray], float],
    direction: float,
    terminal: bool,
    mask: tuple[float, float] | None,
) -> Callable[[float, FloatArray], float]:
    """Wrap an event function with ``solve_ivp`` attributes and a restart mask.

    ``mask = (t_unmask, sign)`` holds the function at ``sign`` before
    ``t_unmask`` (see the module docstring).
    """
    if mask is None:

        def ev(t: float, x: FloatArray) -> float:
            return fun(t, x)

    else:
        t_unmask, sgn = mask

        def ev(t: float, x: FloatArray) -> float:
            val = fun(t, x)
            if t < t_unmask:
                return sgn * (abs(val) + 1e-300)
            return val

    ev.terminal = terminal  # type: ignore[attr-defined]
    ev.direction = direction  # type: ignore[attr-defined]
    return ev


def simulate_scipy(system: FlagSystem, opts: SolverOptions, x0: FloatArray) -> Solution:
    """Integrate with ``solve_ivp`` (DOP853) and ``solve_ivp`` events.

    Parameters
    ----------
    system
        The flag and its electrode pairs.
    opts
        Solver options (``dt`` and ``record_stride`` define the output grid,
        ``rtol`` the accuracy; saturation, decay and blow-up criteria as for
        the compiled kernel).
    x0
        Initial state, shape (n_state,), already validated by
        :func:`~piezoflag.integrate.simulate`.

    Returns
    -------
    Solution
        Same layout as the compiled path.

    Examples
    --------
    >>> from piezoflag.params import FlagParams
    >>> sysm = FlagSystem(FlagParams(u_star=14.5, m_star=0.67, h_star=0.3, n_modes=4))
    >>> sol = simulate_scipy(sysm, SolverOptions(dt=0.01, t_max=5.0, t_min=1.0),
    ...                      sysm.initial_state())
    >>> sol.status.name, round(sol.t_end, 12), float(sol.t[-1]), sol.cycles.shape[1]
    ('T_MAX', 5.0, 5.0, 5)
    """
    nm, npair = system.n_modes, system.n_pairs
    base = 2 * nm + 2 * npair
    n_state = system.n_state
    n_acc = n_state - base
    tip = system.basis.tip
    end_slopes = system.basis.end_slopes
    end_coef = system.basis.end_coef
    cubic = system.flag.coupling == "cubic"
    tab = system.pair_table()
    pairs = [
        _PairState(
            kind=int(r[0]),
            trigger=int(r[6]),
            inv=float(r[3]),
            delay=float(r[7]),
            lockout=float(r[8]),
            hysteresis=float(r[9]),
            ell=float(r[11]),
            beta=float(r[2]),
            kc=float(r[1]),
        )
        for r in tab
    ]
    rtol = opts.rtol
    atol = 1e-3 * rtol
    blowup = opts.blowup_amplitude
    closed = np.zeros(npair, dtype=bool)

    def rhs(t: float, x: FloatArray) -> FloatArray:
        try:
            return system.rhs(t, x, closed)
        except np.linalg.LinAlgError as exc:
            raise _Singular from exc

    # -- signals ------------------------------------------------------------------
    def g_theta(x: FloatArray) -> FloatArray:
        """g_p = dΔθ_p/dt = Σ_i D_p[φ_i] q̇_i (MODEL.md (4.3))."""
        q, qd = x[:nm], x[nm : 2 * nm]
        ype = end_slopes @ q
        fac = 1.0 + 0.5 * ype**2 if cubic else np.ones_like(ype)
        return end_coef @ (fac * (end_slopes @ qd))

    def dtheta(x: FloatArray) -> FloatArray:
        ype = end_slopes @ x[:nm]
        th = ype + ype**3 / 6.0 if cubic else ype
        return end_coef @ th

    def trigger_signal(p: int, x: FloatArray) -> float:
        g = g_theta(x)[p]
        if pairs[p].trigger == 0:
            return float(g)
        st = pairs[p]
        # open switch: dv/dt = −v/β − (α/(U*ℓ)) g   (MODEL.md (2.4))
        return float(-x[2 * nm + p] / st.beta - st.kc / st.ell * g)

    def trigger_rate(p: int, x: FloatArray) -> float:
        """Time derivative of :func:`trigger_signal` (its sign gives max/min)."""
        dx = rhs(0.0, x)
        q, qd, qdd = x[:nm], x[nm : 2 * nm], dx[nm : 2 * nm]
        ype, ydpe, yddpe = end_slopes @ q, end_slopes @ qd, end_slopes @ qdd
        if cubic:
            gdot = end_coef @ ((1.0 + 0.5 * ype**2) * yddpe + ype * ydpe**2)
        else:
            gdot = end_coef @ yddpe
        st = pairs[p]
        if st.trigger == 0:
            return float(gdot[p])
        return float(-dx[2 * nm + p] / st.beta - st.kc / st.ell * gdot[p])

    def trigger_value(p: int, x: FloatArray) -> float:
        return float(dtheta(x)[p] if pairs[p].trigger == 0 else x[2 * nm + p])

    if opts.dt is None:
        from piezoflag.integrate.simulate import default_time_step

        opts = dataclasses.replace(opts, dt=default_time_step(system))
    # -- outputs ------------------------------------------------------------------
    stride_dt = opts.dt * opts.record_stride
    n_grid = math.floor(opts.t_max / stride_dt + 1e-9) + 1
    grid = stride_dt * np.arange(n_grid)
    rec_t: list[FloatArray] = [np.array([0.0])]
    rec_x: list[FloatArray] = [np.asarray(x0, float)[None, :].copy()]
    cycles: list[FloatArray] = []
    events: list[list[float]] = []

    t = 0.0
    x = np.asarray(x0, float).copy()
    ymax, ymin = -1e300, 1e300
    sat_tol = opts.saturation_tol
    conv_m = [0] * (kernels.MAX_PERIOD + 1)
    period_m = 0
    stationary = False
    a_first = -1.0
    status = Status.T_MAX
    # masks: key -> (t_unmask, sign)
    masks: dict[tuple[str, int], tuple[float, float]] = {}

    def note_y(val: float) -> None:
        nonlocal ymax, ymin
        ymax = max(ymax, val)
        ymin = min(ymin, val)

    def blow_signal(_t: float, y: FloatArray) -> float:
        """Positive while max(|q|, |q̇|, |y(1)|) is below ``blowup_amplitude``."""
        big = max(float(np.max(np.abs(y[: 2 * nm]))), abs(float(tip @ y[:nm])))
        return blowup - big

    def stats(k: int) -> tuple[float, float]:
        """A and P_e of the cycle ending at up-crossing k (k ≥ 1)."""
        c1, c0 = cycles[k], cycles[k - 1]
        pe = float(np.sum(c1[5 : 5 + npair] - c0[5 : 5 + npair]) / (c1[0] - c0[0]))
        return float(c1[1] - c1[2]), pe

    def close(a1: float, a0: float, p1: float, p0: float, tol: float) -> bool:
        ok_p = abs(p1 - p0) <= tol * abs(p1) or (p1 == 0.0 and p0 == 0.0)
        return abs(a1 - a0) <= tol * abs(a1) and ok_p

    def record_cycle(tc: float, xc: FloatArray) -> bool:
        """Append a cycle row, update saturation and decay; True if decayed."""
        nonlocal a_first, period_m, stationary
        row = np.empty(3 + n_acc + npair)
        row[0], row[1], row[2] = tc, ymax, ymin
        row[3 : 3 + n_acc] = xc[base:]
        row[3 + n_acc :] = [st.n_switch for st in pairs]
        cycles.append(row)
        nc = len(cycles) - 1
        decayed = False
        if nc >= 2:
            a1, p1 = stats(nc)
            a0 = float(cycles[nc - 1][1] - cycles[nc - 1][2])
            # cycle k repeats cycle k − m, m = 1 … MAX_PERIOD (period-m cycles)
            for m in range(1, kernels.MAX_PERIOD + 1):
                if nc >= m + 1:
                    am, pm = stats(nc - m)
                    conv_m[m] = conv_m[m] + 1 if close(a1, am, p1, pm, sat_tol) else 0
                    if conv_m[m] >= opts.saturation_cycles * m and period_m == 0:
                        period_m = m
            if a_first < 0.0:
                a_first = a1
            elif a1 < 1e-4 * a_first and a1 < a0:
                decayed = True
            win = opts.stationary_window
            if period_m == 0 and win > 0 and nc >= 2 * win + 1:
                s1 = np.array([stats(nc - i) for i in range(win)]).sum(axis=0)
                s0 = np.array([stats(nc - win - i) for i in range(win)]).sum(axis=0)
                if close(s1[0], s0[0], s1[1], s0[1], opts.stationary_tol):
                    stationary = True
        return decayed

    note_y(float(tip @ x[:nm]))
    while t < opts.t_max - 1e-12 * opts.dt:
        # ---- build this segment's events ---------------------------------------
        specs: list[
            tuple[tuple[str, int], Callable[[float, FloatArray], float], float, bool]
        ]
        specs = [
            (("cycle", 0), lambda _t, y: float(tip @ y[:nm]), 1.0, True),
            (("ext", 0), lambda _t, y: float(tip @ y[nm : 2 * nm]), 0.0, False),
            (("blow", 0), blow_signal, -1.0, True),
        ]
        for p, st in enumerate(pairs):
            if st.kind == 0:
                continue
            if st.closed:
                jp = 2 * nm + npair + p
                specs.append(
                    (
                        ("open", p),
                        lambda _t, y, jp=jp: float(y[jp]),
                        st.j_direction,
                        True,
                    )
                )
                continue
            if ("trig", p) not in masks and trigger_signal(p, x) == 0.0:
                # a signal that starts exactly at zero (q̇ = 0 at t = 0) is not an
                # extremum; the kernel ignores it too (s0 = 0)
                rate = trigger_rate(p, x)
                masks[("trig", p)] = (t + _MASK_TIME, 1.0 if rate > 0.0 else -1.0)
            # +1 maximum (signal decreasing through 0) must follow −1 and vice versa
            direction = 0.0 if st.last_type == 0.0 else st.last_type
            specs.append(
                (("trig", p), lambda _t, y, p=p: trigger_signal(p, y), direction, True)
            )
        keys = [sp[0] for sp in specs]
        funs = [_make_event(f, d, term, masks.get(k)) for k, f, d, term in specs]
        t_stop = opts.t_max
        if t < opts.t_min:
            t_stop = min(t_stop, opts.t_min)
        for st in pairs:
            if st.sched > t:
                t_stop = min(t_stop, st.sched)
        sel = (grid > t + 1e-12) & (grid <= t_stop + 1e-12)
        t_eval = np.clip(grid[sel], t, t_stop)
        # the segment end is always evaluated; dropped below unless on the grid
        end_on_grid = t_eval.size > 0 and t_eval[-1] == t_stop
        if not end_on_grid:
            t_eval = np.append(t_eval, t_stop)
        try:
            res = solve_ivp(
                rhs,
                (t, t_stop),
                x,
                method="DOP853",
                rtol=rtol,
                atol=atol,
                t_eval=t_eval,
                events=funs,
            )
        except _Singular:
            status = Status.SINGULAR
            break
        res_t = np.asarray(res.t, dtype=float).reshape(-1)
        res_y = np.asarray(res.y, dtype=float).reshape(n_state, -1)
        reached_end = res.status == 0
        keep = res_t.size - (1 if reached_end and not end_on_grid else 0)
        if keep > 0:
            rec_t.append(res_t[:keep])
            rec_x.append(res_y[:, :keep].T)
        if res.status == -1:
            # step size collapsed: blow-up if the state was growing out of range
            last = res_y[:, -1] if res_y.shape[1] else x
            big = (
                not np.all(np.isfinite(last))
                or np.max(np.abs(last[: 2 * nm])) > 0.5 * blowup
            )
            status = Status.BLEW_UP if big else Status.SINGULAR
            break
        # non-terminal events: extrema of y(1) up to the stop
        k_ext = keys.index(("ext", 0))
        for ye in res.y_events[k_ext]:
            note_y(float(tip @ ye[:nm]))
        # which terminal event stopped us (if any)
        fired: tuple[str, int] | None = None
        t_new, x_new = t_stop, None
        if res.status == 1:
            best = math.inf
            for k, key in enumerate(keys):
                if funs[k].terminal and res.t_events[k].size:  # type: ignore[attr-defined]
                    te = float(res.t_events[k][-1])
                    if te < best:
                        best, fired = te, key
                        x_new = res.y_events[k][-1].copy()
            t_new = best
        if x_new is None:
            x_new = res_y[:, -1].copy()
        t, x = t_new, x_new
        note_y(float(tip @ x[:nm]))
        masks = {k: m for k, m in masks.items() if m[0] > t}
        decayed = False

        if fired == ("blow", 0):
            status = Status.BLEW_UP
            break
        if fired is not None and fired[0] == "cycle":
            decayed = record_cycle(t, x)
            ymax, ymin = -1e300, 1e300
            masks[fired] = (t + _MASK_TIME, 1.0)
        elif fired is not None and fired[0] == "open":
            p = fired[1]
            st = pairs[p]
            x[2 * nm + npair + p] = 0.0
            st.closed = False
            closed[p] = False
            events.append(
                [
                    t,
                    p,
                    st.v_close,
                    x[2 * nm + p],
                    x[base + 2 + npair + p] - st.e_close,
                    2,
                ]
            )
        elif fired is not None and fired[0] == "trig":
            p = fired[1]
            st = pairs[p]
            typ = st.last_type * -1.0 if st.last_type != 0.0 else 0.0
            if typ == 0.0:
                typ = 1.0 if trigger_rate(p, x) < 0.0 else -1.0
            val = trigger_value(p, x)
            accept = typ != st.last_type
            if accept and t - st.last_t < st.lockout:
                accept = False
            if accept and st.last_type != 0.0:
                if (val - st.last_val) * typ < st.hysteresis * st.last_swing:
                    accept = False
            masks[fired] = (t + _MASK_TIME, -typ)
            if accept:
                if st.last_type != 0.0:
                    st.last_swing = abs(val - st.last_val)
                st.last_type, st.last_val, st.last_t = typ, val, t
                if st.delay > 0.0:
                    st.sched = t + st.delay
                else:
                    _switch(st, p, t, x, nm, npair, base, closed, events)
                    if st.kind == 1 and st.trigger == 1:
                        masks.pop(fired, None)  # the jump moved v̇ off zero
        # scheduled (delayed) switches due now
        for p, st in enumerate(pairs):
            if st.sched <= t + 1e-12 and not st.closed:
                _switch(st, p, t, x, nm, npair, base, closed, events)
                masks.pop(("trig", p), None)
        if decayed:
            status = Status.DECAYED
            break
        if (period_m > 0 or stationary) and t >= opts.t_min:
            if not any(st.closed or st.sched < math.inf for st in pairs):
                status = Status.SATURATED if period_m > 0 else Status.STATIONARY
                break

    t_rec = np.concatenate(rec_t)
    x_rec = np.concatenate(rec_x, axis=0)
    n_acc_cols = 3 + n_acc + npair
    return Solution(
        system=system,
        options=opts,
        t=t_rec,
        x=x_rec,
        cycles=np.array(cycles).reshape(-1, n_acc_cols),
        events=np.array(events, dtype=float).reshape(-1, 6),
        status=status,
        t_end=float(t),
        x_end=x,
        period_multiplicity=int(period_m),
    )


def _switch(
    st: _PairState,
    p: int,
    t: float,
    x: FloatArray,
    nm: int,
    npair: int,
    base: int,
    closed: NDArray[np.bool_],
    events: list[list[float]],
) -> None:
    """Apply the switch of pair ``p`` at time ``t`` to ``x`` in place."""
    st.sched = math.inf
    st.n_switch += 1.0
    iv = 2 * nm + p
    if st.kind == 1:
        vb = float(x[iv])
        loss = 0.5 * st.ell * (1.0 - st.inv**2) * vb * vb
        x[iv] = -st.inv * vb  # MODEL.md (5.4)
        x[base + 2 + npair + p] += loss
        events.append([t, p, vb, x[iv], loss, EVENT_JUMP])
    else:
        st.closed = True
        closed[p] = True
        x[2 * nm + npair + p] = 0.0
        st.v_close = float(x[iv])
        st.e_close = float(x[base + 2 + npair + p])
        # dj/dt = Γ² v at closure: j leaves zero with the sign of v and returns
        st.j_direction = -1.0 if st.v_close > 0.0 else 1.0
