"""Plain NumPy/SciPy integration path: ``SolverOptions(backend="scipy")``.

The same equations as the compiled kernel (:meth:`FlagSystem.rhs`,
docs/model.md §5), integrated with :func:`scipy.integrate.solve_ivp` (DOP853,
``rtol = SolverOptions.rtol``, ``atol = 1e-3 rtol``) and switching handled by
``solve_ivp`` events. It returns the same :class:`~piezoflag.integrate.Solution`
as the kernel: samples on the uniform grid ``dt·k`` every ``record_stride``
steps (from the dense output, through ``t_eval``), the cycle table at each
up-crossing of y(1, t), the switch log, status, ``t_end`` and ``x_end``.

It exists to cross-check the kernel and as the honest baseline of the
benchmarks; it is one to two orders of magnitude slower.

Each pair's circuit is read only through its automaton
(:class:`~piezoflag.circuits.hybrid.HybridCircuit`, ``system.circuits[p]``)
and the switching law only through :mod:`piezoflag.circuits.switching`: a new
circuit module runs through this file unchanged. With w = (v_p, j_p, g_p, 1):

* trigger of pair p (mode 0, a switching law, no switch scheduled): a
  *terminal* event on g_p = dΔθ_p/dt (``trigger="theta"``) or on
  dv_p/dt = (F[0] w)_v (``"voltage"``). Its ``direction`` enforces strict
  max/min alternation; at each stop the law's ``accept_extremum`` applies the
  lock-out and the amplitude hysteresis, an accepted extremum is committed
  (``commit_extremum``), a rejected one is stepped over;
* an accepted trigger applies the ``GUARD_TRIGGER`` transition out of the
  pair's mode, at once or ``delay`` later (the law's ``SW_SCHED`` column; a
  segment end): z⁺ = R (v, j, 1), the jump's loss and harvest are booked in
  E_switch and E_harv, and the integrator restarts (no stale stage reused);
* in mode m, every ``GUARD_RETURN`` transition out of m is a terminal event on
  a·w whose ``direction`` is opposite to the sign a·w takes just after
  entering m (the current of a resolved switch returning to zero);
* y(1, t) = 0 upwards: a terminal event that records a cycle and runs the
  saturation and decay tests; extrema of y(1) (non-terminal) give its max/min;
* blow-up: a terminal event on ``blowup_amplitude`` − max(|q|, |q̇|, |y(1)|).

After an event stops the integration at t_e, that event function is held at
the sign it has just after the crossing until t_e + 1e-9 (well below any
step): a root-finder residual of either sign at the restart point would
otherwise be detected again as a crossing. A jump that moves the trigger
signal off zero lifts the hold.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray
from scipy.integrate import solve_ivp

from piezoflag.circuits import switching
from piezoflag.circuits.hybrid import GUARD_RETURN, GUARD_TRIGGER, Transition
from piezoflag.integrate._compiled.cycles import MAX_PERIOD
from piezoflag.integrate.solution import EVENT_CLOSE_END, EVENT_JUMP, Solution, Status
from piezoflag.integrate.timestep import default_time_step
from piezoflag.model.system import FlagSystem
from piezoflag.params.options import SolverOptions

__all__ = ["simulate_scipy"]

FloatArray = NDArray[np.float64]
EventFun = Callable[[float, FloatArray], float]
Key = tuple[str, int, int]  # ("cycle"|"ext"|"blow"|"trig"|"ret", pair, transition)
Spec = tuple[Key, EventFun, float, bool]  # key, function, direction, terminal

_MASK_TIME = 1e-9  # flow time units; far below the smallest DOP853 step here
_SCHED = switching.SW_SCHED


class _Singular(Exception):
    """The mass matrix could not be solved."""


def _make_event(
    fun: EventFun, direction: float, terminal: bool, mask: tuple[float, float] | None
) -> EventFun:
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


def _jump(tr: Transition, v: float, j: float) -> tuple[float, float, float, float]:
    """NumPy twin of :func:`piezoflag.circuits.hybrid.jump`: (v⁺, j⁺, lost, harvest)."""
    z = np.array([v, j])
    vn, jn = tr.reset @ np.array([v, j, 1.0])
    loss, harv = z @ tr.jump_loss @ z, z @ tr.jump_harvest @ z
    return float(vn), float(jn), float(loss), float(harv)


class _Automata:
    """The circuits' automata and the switching law's state during one run.

    ``rhs(x)`` is the full right-hand side in the current modes (``mode``, a
    live array the integrator also reads).
    """

    def __init__(self, system: FlagSystem, rhs: Callable[[FloatArray], FloatArray]):
        self.system, self.rhs = system, rhs
        self.circuits = system.circuits
        lay = system.layout
        self.v0, self.j0, self.harv0, self.sw0 = lay.v0, lay.j0, lay.harv0, lay.switch0
        n = system.n_pairs
        self.n = n
        self.mode = np.zeros(n, dtype=np.int64)
        self.law = switching.new_state(n)
        self.n_switch = np.zeros(n)
        self.v_entry = np.zeros(n)  # v and E_switch when the current excursion began
        self.e_entry = np.zeros(n)
        self.ret_dir: dict[tuple[int, int], float] = {}
        for c in self.circuits:
            if c.switch is not None and c.switch.trigger not in ("theta", "voltage"):
                raise ValueError(f"{c.kind}: unknown trigger {c.switch.trigger!r}.")
        nm = system.n_modes
        self._q, self._qd = slice(0, nm), slice(nm, 2 * nm)

    # -- inputs -------------------------------------------------------------------
    def _electrode(self, x: FloatArray) -> dict[str, FloatArray]:
        return self.system.electrode_terms(x[self._q], x[self._qd])

    def _w(self, p: int, x: FloatArray, g: float) -> FloatArray:
        return np.array([x[self.v0 + p], x[self.j0 + p], g, 1.0])

    def _gdot(self, x: FloatArray, dx: FloatArray) -> FloatArray:
        """ġ_p of every pair from q̈ (docs/model.md (3.3))."""
        b = self.system.basis
        es, ec = b.end_slopes, b.end_coef
        ype, ydpe, yddpe = es @ x[self._q], es @ x[self._qd], es @ dx[self._qd]
        if self.system.flag.coupling == "cubic":
            return ec @ ((1.0 + 0.5 * ype**2) * yddpe + ype * ydpe**2)
        return ec @ yddpe

    def _theta(self, p: int) -> bool:
        law = self.circuits[p].switch
        return law is not None and law.trigger == "theta"

    # -- the trigger signal ------------------------------------------------------
    def trigger_signal(self, p: int, x: FloatArray) -> float:
        """g_p (``"theta"``) or dv_p/dt in mode 0 (``"voltage"``)."""
        g = float(self._electrode(x)["g"][p])
        if self._theta(p):
            return g
        return float(self.circuits[p].flow[0][0] @ self._w(p, x, g))

    def trigger_rate(self, p: int, x: FloatArray) -> float:
        """Time derivative of :meth:`trigger_signal` (its sign gives max/min)."""
        dx = self.rhs(x)
        gdot = float(self._gdot(x, dx)[p])
        if self._theta(p):
            return gdot
        f = self.circuits[p].flow[0][0]
        return float(f[0] * dx[self.v0 + p] + f[1] * dx[self.j0 + p] + f[2] * gdot)

    def trigger_value(self, p: int, x: FloatArray) -> float:
        """Δθ_p or v_p, the value the hysteresis compares."""
        if self._theta(p):
            return float(self._electrode(x)["dtheta"][p])
        return float(x[self.v0 + p])

    def armed(self, p: int) -> bool:
        """Mode 0, a switching law, and no switch scheduled."""
        return (
            self.circuits[p].switch is not None
            and self.mode[p] == 0
            and self.law[p, _SCHED] == math.inf
        )

    # -- return guards -----------------------------------------------------------
    def guard_signal(self, p: int, tr: Transition, x: FloatArray) -> float:
        """a·w of a ``GUARD_RETURN`` transition."""
        a = tr.signal
        g = float(self._electrode(x)["g"][p]) if a[2] != 0.0 else 0.0
        return float(a @ self._w(p, x, g))

    def _returns(self, p: int) -> list[tuple[int, Transition]]:
        m = int(self.mode[p])
        return [
            (k, tr)
            for k, tr in enumerate(self.circuits[p].transitions)
            if tr.source == m and tr.guard == GUARD_RETURN
        ]

    def _enter(self, p: int, x: FloatArray) -> None:
        """Directions of the return guards out of the mode pair p has just entered:
        a·w leaves (or starts from) zero with the sign of a·w or of d(a·w)/dt."""
        for k, tr in self._returns(p):
            s = self.guard_signal(p, tr, x)
            if s == 0.0:
                dx = self.rhs(x)
                a = tr.signal
                gdot = float(self._gdot(x, dx)[p]) if a[2] != 0.0 else 0.0
                s = a[0] * dx[self.v0 + p] + a[1] * dx[self.j0 + p] + a[2] * gdot
            self.ret_dir[(p, k)] = -1.0 if s > 0.0 else 1.0

    def start(self, x: FloatArray) -> None:
        """Every pair starts in mode 0: the directions of its return guards."""
        for p in range(self.n):
            self._enter(p, x)

    # -- events ------------------------------------------------------------------
    def event_specs(
        self, t: float, x: FloatArray, masks: dict[Key, tuple[float, float]]
    ) -> list[Spec]:
        """The return guards and armed triggers of every pair (may add masks)."""
        specs: list[Spec] = []
        for p in range(self.n):
            for k, tr in self._returns(p):
                specs.append(
                    (
                        ("ret", p, k),
                        lambda _t, y, p=p, tr=tr: self.guard_signal(p, tr, y),
                        self.ret_dir[(p, k)],
                        True,
                    )
                )
            if not self.armed(p):
                continue
            key: Key = ("trig", p, 0)
            if key not in masks and self.trigger_signal(p, x) == 0.0:
                # a signal that starts exactly at zero (q̇ = 0 at t = 0) is not an
                # extremum; the kernel ignores it too
                rate = self.trigger_rate(p, x)
                masks[key] = (t + _MASK_TIME, 1.0 if rate > 0.0 else -1.0)
            # a maximum (+1: signal decreasing through 0) must follow −1 and vice versa
            direction = float(self.law[p, switching.SW_TYPE])
            specs.append(
                (key, lambda _t, y, p=p: self.trigger_signal(p, y), direction, True)
            )
        return specs

    def on_trigger(
        self,
        p: int,
        t: float,
        x: FloatArray,
        masks: dict[Key, tuple[float, float]],
        events: list[list[float]],
    ) -> None:
        """An extremum of pair p's trigger signal stopped the integration at t."""
        law, sw = self.law, self.circuits[p].switch
        assert sw is not None
        last = float(law[p, switching.SW_TYPE])
        if last != 0.0:
            typ = -last
        else:
            typ = 1.0 if self.trigger_rate(p, x) < 0.0 else -1.0
        val = self.trigger_value(p, x)
        key: Key = ("trig", p, 0)
        masks[key] = (t + _MASK_TIME, -typ)
        ok = switching.accept_extremum(law, p, t, typ, val, sw.lockout, sw.hysteresis)
        if not ok:
            return
        switching.commit_extremum(law, p, t, typ, val)
        if sw.delay > 0.0:
            law[p, _SCHED] = t + sw.delay
            return
        before = self.trigger_signal(p, x)
        self.apply_trigger(p, t, x, events)
        if self.mode[p] == 0 and self.trigger_signal(p, x) != before:
            masks.pop(key, None)  # the jump moved the signal off zero

    def apply_trigger(
        self, p: int, t: float, x: FloatArray, events: list[list[float]]
    ) -> None:
        """Apply the ``GUARD_TRIGGER`` transition out of pair p's mode to x in place."""
        self.law[p, _SCHED] = math.inf
        m = int(self.mode[p])
        trs = [
            tr
            for tr in self.circuits[p].transitions
            if tr.source == m and tr.guard == GUARD_TRIGGER
        ]
        if not trs:
            return
        self.n_switch[p] += 1.0
        vb, eb = float(x[self.v0 + p]), float(x[self.sw0 + p])
        loss = self._apply(p, trs[0], x)
        if trs[0].target == m:
            events.append([t, p, vb, float(x[self.v0 + p]), loss, EVENT_JUMP])
        else:
            self.v_entry[p], self.e_entry[p] = vb, eb
        self._enter(p, x)

    def on_return(
        self, p: int, k: int, t: float, x: FloatArray, events: list[list[float]]
    ) -> None:
        """Return guard k of pair p fired at t: its reset and target mode."""
        self._apply(p, self.circuits[p].transitions[k], x)
        if self.mode[p] == 0:
            de = float(x[self.sw0 + p]) - self.e_entry[p]
            v = float(x[self.v0 + p])
            events.append([t, p, self.v_entry[p], v, de, EVENT_CLOSE_END])
        self._enter(p, x)

    def _apply(self, p: int, tr: Transition, x: FloatArray) -> float:
        """Reset, jump energies and target mode of ``tr``; returns the loss."""
        iv, ij = self.v0 + p, self.j0 + p
        x[iv], x[ij], loss, harv = _jump(tr, float(x[iv]), float(x[ij]))
        x[self.sw0 + p] += loss
        x[self.harv0 + p] += harv
        self.mode[p] = tr.target
        return loss

    def run_scheduled(
        self,
        t: float,
        x: FloatArray,
        masks: dict[Key, tuple[float, float]],
        events: list[list[float]],
    ) -> None:
        """Apply the delayed switches due at t."""
        for p in range(self.n):
            if self.law[p, _SCHED] <= t + 1e-12:
                self.apply_trigger(p, t, x, events)
                masks.pop(("trig", p, 0), None)

    def next_scheduled(self, t: float) -> float:
        """The earliest scheduled switch after t (inf if none)."""
        s = self.law[: self.n, _SCHED]
        s = s[s > t]
        return float(s.min()) if s.size else math.inf

    def idle(self) -> bool:
        """Every pair in mode 0 and no switch scheduled (saturation may stop)."""
        return bool(
            np.all(self.mode == 0) and np.all(self.law[: self.n, _SCHED] == math.inf)
        )


def _close(a1: float, a0: float, p1: float, p0: float, tol: float) -> bool:
    ok_p = abs(p1 - p0) <= tol * abs(p1) or (p1 == 0.0 and p0 == 0.0)
    return abs(a1 - a0) <= tol * abs(a1) and ok_p


class _Cycles:
    """The cycle table, the extrema of y(1) and the saturation/decay tests."""

    def __init__(self, opts: SolverOptions, system: FlagSystem):
        self.opts = opts
        self.base, self.n_acc = system.layout.base, system.layout.n_acc
        self.npair = system.n_pairs
        self.rows: list[FloatArray] = []
        self.ymax, self.ymin = -1e300, 1e300
        self.conv_m = [0] * (MAX_PERIOD + 1)
        self.period_m = 0
        self.stationary = False
        self.a_first = -1.0

    def note_y(self, val: float) -> None:
        self.ymax = max(self.ymax, val)
        self.ymin = min(self.ymin, val)

    def _stats(self, k: int) -> tuple[float, float]:
        """A and P_e of the cycle ending at up-crossing k (k ≥ 1)."""
        c1, c0 = self.rows[k], self.rows[k - 1]
        h = slice(5, 5 + self.npair)
        pe = float(np.sum(c1[h] - c0[h]) / (c1[0] - c0[0]))
        return float(c1[1] - c1[2]), pe

    def record(self, tc: float, xc: FloatArray, n_switch: FloatArray) -> bool:
        """Append a cycle row, update saturation and decay; True if decayed."""
        opts = self.opts
        row = np.empty(3 + self.n_acc + self.npair)
        row[0], row[1], row[2] = tc, self.ymax, self.ymin
        row[3 : 3 + self.n_acc] = xc[self.base :]
        row[3 + self.n_acc :] = n_switch
        self.rows.append(row)
        self.ymax, self.ymin = -1e300, 1e300
        nc = len(self.rows) - 1
        if nc < 2:
            return False
        a1, p1 = self._stats(nc)
        a0 = float(self.rows[nc - 1][1] - self.rows[nc - 1][2])
        # cycle k repeats cycle k − m, m = 1 … MAX_PERIOD (period-m cycles)
        for m in range(1, MAX_PERIOD + 1):
            if nc >= m + 1:
                am, pm = self._stats(nc - m)
                ok = _close(a1, am, p1, pm, opts.saturation_tol)
                self.conv_m[m] = self.conv_m[m] + 1 if ok else 0
                if self.conv_m[m] >= opts.saturation_cycles * m and self.period_m == 0:
                    self.period_m = m
        decayed = False
        if self.a_first < 0.0:
            self.a_first = a1
        elif a1 < 1e-4 * self.a_first and a1 < a0:
            decayed = True
        win = opts.stationary_window
        if self.period_m == 0 and win > 0 and nc >= 2 * win + 1:
            s1 = np.array([self._stats(nc - i) for i in range(win)]).sum(axis=0)
            s0 = np.array([self._stats(nc - win - i) for i in range(win)]).sum(axis=0)
            if _close(s1[0], s0[0], s1[1], s0[1], opts.stationary_tol):
                self.stationary = True
        return decayed

    def table(self) -> FloatArray:
        return np.array(self.rows).reshape(-1, 3 + self.n_acc + self.npair)


class _Run:
    """One integration: segments of ``solve_ivp`` between terminal events."""

    def __init__(self, system: FlagSystem, opts: SolverOptions, x0: FloatArray):
        self.system, self.opts = system, opts
        self.nm = system.n_modes
        self.tip = system.basis.tip
        self.auto = _Automata(system, lambda y: self.rhs(0.0, y))
        self.cycles = _Cycles(opts, system)
        stride_dt = opts.dt * opts.record_stride
        n_grid = math.floor(opts.t_max / stride_dt + 1e-9) + 1
        self.grid = stride_dt * np.arange(n_grid)
        self.t = 0.0
        self.x = np.asarray(x0, float).copy()
        self.rec_t: list[FloatArray] = [np.array([0.0])]
        self.rec_x: list[FloatArray] = [self.x[None, :].copy()]
        self.events: list[list[float]] = []
        self.masks: dict[Key, tuple[float, float]] = {}  # key -> (t_unmask, sign)

    def rhs(self, t: float, x: FloatArray) -> FloatArray:
        try:
            return self.system.rhs(t, x, self.auto.mode)
        except np.linalg.LinAlgError as exc:
            raise _Singular from exc

    def _y1(self, x: FloatArray) -> float:
        return float(self.tip @ x[: self.nm])

    def _blow_signal(self, _t: float, y: FloatArray) -> float:
        """Positive while max(|q|, |q̇|, |y(1)|) is below ``blowup_amplitude``."""
        big = max(float(np.max(np.abs(y[: 2 * self.nm]))), abs(self._y1(y)))
        return self.opts.blowup_amplitude - big

    def run(self) -> Solution:
        opts = self.opts
        stop: Status | None = None
        self.cycles.note_y(self._y1(self.x))
        try:
            self.auto.start(self.x)
        except _Singular:
            stop = Status.SINGULAR
        while stop is None and self.t < opts.t_max - 1e-12 * opts.dt:
            try:
                stop = self._segment()
            except _Singular:
                stop = Status.SINGULAR
        status = Status.T_MAX if stop is None else stop
        return Solution(
            system=self.system,
            options=opts,
            t=np.concatenate(self.rec_t),
            x=np.concatenate(self.rec_x, axis=0),
            cycles=self.cycles.table(),
            events=np.array(self.events, dtype=float).reshape(-1, 6),
            status=status,
            t_end=float(self.t),
            x_end=self.x,
            period_multiplicity=int(self.cycles.period_m),
        )

    def _specs(self) -> list[Spec]:
        nm, tip = self.nm, self.tip
        specs: list[Spec] = [
            (("cycle", 0, 0), lambda _t, y: float(tip @ y[:nm]), 1.0, True),
            (("ext", 0, 0), lambda _t, y: float(tip @ y[nm : 2 * nm]), 0.0, False),
            (("blow", 0, 0), self._blow_signal, -1.0, True),
        ]
        return specs + self.auto.event_specs(self.t, self.x, self.masks)

    def _segment(self) -> Status | None:
        """Integrate to the next terminal event or segment end; a status to stop."""
        opts, t = self.opts, self.t
        specs = self._specs()
        keys = [sp[0] for sp in specs]
        funs = [_make_event(f, d, term, self.masks.get(k)) for k, f, d, term in specs]
        t_stop = opts.t_max
        if t < opts.t_min:
            t_stop = min(t_stop, opts.t_min)
        t_stop = min(t_stop, self.auto.next_scheduled(t))
        sel = (self.grid > t + 1e-12) & (self.grid <= t_stop + 1e-12)
        t_eval = np.clip(self.grid[sel], t, t_stop)
        # the segment end is always evaluated; dropped below unless on the grid
        end_on_grid = t_eval.size > 0 and t_eval[-1] == t_stop
        if not end_on_grid:
            t_eval = np.append(t_eval, t_stop)
        res = solve_ivp(
            self.rhs,
            (t, t_stop),
            self.x,
            method="DOP853",
            rtol=opts.rtol,
            atol=1e-3 * opts.rtol,
            t_eval=t_eval,
            events=funs,
        )
        res_t = np.asarray(res.t, dtype=float).reshape(-1)
        res_y = np.asarray(res.y, dtype=float).reshape(self.system.n_state, -1)
        keep = res_t.size - (1 if res.status == 0 and not end_on_grid else 0)
        if keep > 0:
            self.rec_t.append(res_t[:keep])
            self.rec_x.append(res_y[:, :keep].T)
        if res.status == -1:
            # step size collapsed: blow-up if the state was growing out of range
            last = res_y[:, -1] if res_y.shape[1] else self.x
            big = (
                not np.all(np.isfinite(last))
                or np.max(np.abs(last[: 2 * self.nm])) > 0.5 * opts.blowup_amplitude
            )
            return Status.BLEW_UP if big else Status.SINGULAR
        # non-terminal events: extrema of y(1) up to the stop
        for ye in res.y_events[keys.index(("ext", 0, 0))]:
            self.cycles.note_y(self._y1(ye))
        fired: Key | None = None
        t_new, x_new = t_stop, res_y[:, -1]
        if res.status == 1:
            best = math.inf
            for k, key in enumerate(keys):
                if specs[k][3] and res.t_events[k].size:
                    te = float(res.t_events[k][-1])
                    if te < best:
                        best, fired, x_new = te, key, res.y_events[k][-1]
            t_new = best
        self.t, self.x = t_new, np.array(x_new, dtype=float)
        self.cycles.note_y(self._y1(self.x))
        self.masks = {k: m for k, m in self.masks.items() if m[0] > self.t}
        return self._handle(fired)

    def _handle(self, fired: Key | None) -> Status | None:
        """Act on the event that stopped the segment; a status to stop."""
        t, x, auto, cyc = self.t, self.x, self.auto, self.cycles
        decayed = False
        if fired is not None:
            what, p, k = fired
            if what == "blow":
                return Status.BLEW_UP
            if what == "cycle":
                decayed = cyc.record(t, x, auto.n_switch)
                self.masks[fired] = (t + _MASK_TIME, 1.0)
            elif what == "ret":
                auto.on_return(p, k, t, x, self.events)
            elif what == "trig":
                auto.on_trigger(p, t, x, self.masks, self.events)
        auto.run_scheduled(t, x, self.masks, self.events)
        if decayed:
            return Status.DECAYED
        if (cyc.period_m > 0 or cyc.stationary) and t >= self.opts.t_min:
            if auto.idle():
                return Status.SATURATED if cyc.period_m > 0 else Status.STATIONARY
        return None


def simulate_scipy(system: FlagSystem, opts: SolverOptions, x0: FloatArray) -> Solution:
    """Integrate with ``solve_ivp`` (DOP853) and ``solve_ivp`` events.

    Parameters
    ----------
    system
        The flag and its electrode pairs (their circuits' automata,
        ``system.circuits``).
    opts
        Solver options (``dt`` and ``record_stride`` define the output grid,
        ``rtol`` the accuracy; saturation, decay and blow-up criteria as for
        the compiled kernel).
    x0
        Initial state, shape (n_state,), already validated by
        :func:`~piezoflag.integrate.simulate`; every circuit starts in mode 0.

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
    if opts.dt is None:
        opts = dataclasses.replace(opts, dt=default_time_step(system))
    return _Run(system, opts, x0).run()
