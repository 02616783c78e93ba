"""Plain NumPy/SciPy integration path: ``SolverOptions(backend="scipy")``.

The same equations as the compiled kernel (:meth:`FlagSystem.rhs`,
docs/model.md §5), integrated with :func:`scipy.integrate.solve_ivp` (DOP853,
``rtol = SolverOptions.rtol``, ``atol = 1e-3 rtol``) and switching handled by
``solve_ivp`` events. It returns the same :class:`~piezoflag.integrate.Solution`
as the kernel: samples on the uniform grid ``dt·k`` every ``record_stride``
steps (from the dense output, through ``t_eval``), the cycle table at each
up-crossing of y(1, t), the switch log, status, ``t_end`` and ``x_end``. It
cross-checks the kernel and is the benchmarks' baseline (10–100× slower).

Each pair's circuit is read only through its automaton (``system.circuits[p]``,
a :class:`~piezoflag.circuits.hybrid.HybridCircuit`) and the switching law
only through :mod:`piezoflag.circuits.switching`: a new circuit module runs
through this file unchanged. With w = (v_p, j_p, g_p, 1):

* trigger of pair p (a mode with a ``GUARD_TRIGGER`` transition, a switching
  law, no switch scheduled): a *terminal* event on the trigger rotation's rate
  Θ̇_p (the pair's g_p for ``trigger="pair"``, θ̇(1) for ``"tip"``) or on
  dv_p/dt = (F[m] w)_v (``"voltage"``); its ``direction`` enforces strict
  max/min alternation. At each stop the law's ``accept_extremum`` applies the
  lock-out and the hysteresis; an accepted extremum is committed, a rejected
  one stepped over;
* an accepted trigger applies the first ``GUARD_TRIGGER`` transition out of
  the pair's mode whose condition holds, at once or ``delay`` later (the law's
  ``SW_SCHED`` column, a segment end): z⁺ = R (v, j, 1), the jump's loss and
  harvest are booked in E_switch and E_harv, and the integrator restarts (no
  stale stage reused);
* in mode m, each ``GUARD_RETURN`` transition out of m is a terminal event on
  a·w, its ``direction`` opposite to the sign a·w takes just after entering m
  (the current of a resolved switch returning to zero); each ``GUARD_CROSS``
  transition is a terminal event on a·w with direction +1 (a diode of a
  bridge starting or stopping to conduct), and fires at once where a·w is
  already positive and rising at the start or after a trigger's jump;
* y(1, t) = 0 upwards: a terminal event that records a cycle and runs the
  saturation and decay tests; extrema of y(1) (non-terminal) give its max/min;
* blow-up: a terminal event on ``blowup_amplitude`` − max(|q|, |q̇|, |y(1)|).

The samples, the cycle table and the switch log are bounded as the kernel's
(:mod:`piezoflag.integrate.limits`): the last ones are kept.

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
from functools import partial

import numpy as np
from numpy.typing import NDArray
from scipy.integrate import solve_ivp

from piezoflag.circuits import switching
from piezoflag.circuits.hybrid import (
    GUARD_CROSS,
    GUARD_RETURN,
    GUARD_TRIGGER,
    TRIGGER_CODES,
    Transition,
)
from piezoflag.integrate import limits
from piezoflag.integrate._compiled.accel import (
    MAX_JUMPS,
    NSEC,
    extrapolation_weights,
)
from piezoflag.integrate._compiled.cycles import (
    MAX_PERIOD,
    MIN_REVERSALS,
    geometric_tail_ok,
)
from piezoflag.integrate.solution import EVENT_CLOSE_END, EVENT_JUMP, Solution, Status
from piezoflag.integrate.timestep import default_time_step
from piezoflag.model.system import FlagSystem
from piezoflag.params.options import GEOMETRIC_MATCHES, SolverOptions

__all__ = ["simulate_scipy"]

FloatArray = NDArray[np.float64]
EventFun = Callable[[float, FloatArray], float]
Key = tuple[str, int, int]  # ("cycle"|"ext"|"blow"|"trig"|"ret"|"cross", pair, k)
Spec = tuple[Key, EventFun, float, bool]  # key, function, direction, terminal
Masks = dict[Key, tuple[float, float]]  # key -> (t_unmask, sign)

_MASK_TIME = 1e-9  # flow time units; far below the smallest DOP853 step here
_TYPE, _SCHED = switching.SW_TYPE, switching.SW_SCHED


class _Singular(Exception):
    """The mass matrix could not be solved."""


def _make_event(
    fun: EventFun, direction: float, terminal: bool, mask: tuple[float, float] | None
) -> EventFun:
    """Wrap an event function with ``solve_ivp`` attributes and a restart mask
    ``(t_unmask, sign)``: held at ``sign`` before ``t_unmask``."""
    t_unmask, sgn = mask if mask is not None else (-math.inf, 0.0)

    def ev(t: float, x: FloatArray) -> float:
        val = fun(t, x)
        return sgn * (abs(val) + 1e-300) if t < t_unmask else val

    ev.terminal = terminal  # type: ignore[attr-defined]
    ev.direction = direction  # type: ignore[attr-defined]
    return ev


def _jump(tr: Transition, v: float, j: float) -> tuple[float, float, float, float]:
    """NumPy twin of :func:`piezoflag.circuits.hybrid.jump`: (v⁺, j⁺, lost, harvest)."""
    vn, jn = tr.reset @ np.array([v, j, 1.0])
    loss, harv = tr.energies(v, j)
    return float(vn), float(jn), loss, harv


class _Automata:
    """The circuits' automata, the switching law's state and the switch log.

    ``rhs(x)`` is the full right-hand side in the current modes (``mode``, a
    live array the integrator reads too); ``masks`` is shared with it.
    """

    def __init__(
        self, system: FlagSystem, rhs: Callable[..., FloatArray], masks: Masks
    ):
        self.system, self.rhs, self.masks = system, rhs, masks
        self.circuits = system.circuits
        lay = system.layout
        self.v0, self.j0, self.harv0, self.sw0 = lay.v0, lay.j0, lay.harv0, lay.switch0
        self.n = n = system.n_pairs
        self.mode = np.zeros(n, dtype=np.int64)
        self.law = switching.new_state(n)
        self.n_switch = np.zeros(n)
        self.v_entry = np.zeros(n)  # v and E_switch when the current excursion began
        self.e_entry = np.zeros(n)
        self.ret_dir: dict[tuple[int, int], float] = {}
        self.events: list[list[float]] = []
        self.events_dropped = 0
        # rotation triggers (Θ̇_p: "pair" or "tip") or the voltage trigger
        self.rotation = [
            c.switch is not None and TRIGGER_CODES[c.switch.trigger] == 0
            for c in self.circuits
        ]
        nm = system.n_modes
        self._q, self._qd = slice(0, nm), slice(nm, 2 * nm)

    # -- signals: linear forms a·w, w = (v_p, j_p, g_p, 1) ---------------------------
    def _electrode(self, x: FloatArray) -> dict[str, FloatArray]:
        return self.system.electrode_terms(x[self._q], x[self._qd])

    def signal(self, p: int, a: FloatArray, x: FloatArray) -> float:
        """a·w of pair p (g_p computed only when a weighs it)."""
        g = float(self._electrode(x)["g"][p]) if a[2] != 0.0 else 0.0
        return float(a @ np.array([x[self.v0 + p], x[self.j0 + p], g, 1.0]))

    def _event(self, p: int, a: FloatArray, _t: float, y: FloatArray) -> float:
        return self.signal(p, a, y)

    def _end_rates(self, coef: FloatArray, x: FloatArray, dx: FloatArray) -> FloatArray:
        """d/dt Σ_e c_pe (1 + ½y'_e²) ẏ'_e per row of ``coef`` (docs/model.md §3)."""
        es = self.system.basis.end_slopes
        ype, ydpe, yddpe = es @ x[self._q], es @ x[self._qd], es @ dx[self._qd]
        if self.system.flag.coupling == "cubic":
            return np.asarray(coef @ ((1.0 + 0.5 * ype**2) * yddpe + ype * ydpe**2))
        return np.asarray(coef @ yddpe)

    def rate(self, p: int, a: FloatArray, x: FloatArray) -> float:
        """d(a·w)/dt of pair p in its current mode, ġ_p from q̈ (docs/model.md §3)."""
        dx = self.rhs(x)
        gdot = 0.0
        if a[2] != 0.0:
            gdot = float(self._end_rates(self.system.basis.end_coef, x, dx)[p])
        return float(a[0] * dx[self.v0 + p] + a[1] * dx[self.j0 + p] + a[2] * gdot)

    def trig_signal(self, p: int, x: FloatArray) -> float:
        """The trigger signal: Θ̇_p (rotation triggers) or dv_p/dt (voltage)."""
        if self.rotation[p]:
            return float(self.system.trigger_terms(x[self._q], x[self._qd])["g"][p])
        return self.signal(p, self.circuits[p].flow[self.mode[p]][0], x)

    def _trig_event(self, p: int, _t: float, y: FloatArray) -> float:
        return self.trig_signal(p, y)

    def trig_rate(self, p: int, x: FloatArray) -> float:
        """d/dt of :meth:`trig_signal` (Θ̈_p, or the flow's rate of dv_p/dt)."""
        if self.rotation[p]:
            dx = self.rhs(x)
            return float(self._end_rates(self.system.basis.trig_coef, x, dx)[p])
        return self.rate(p, self.circuits[p].flow[self.mode[p]][0], x)

    def trig_value(self, p: int, x: FloatArray) -> float:
        """The value the hysteresis compares: Θ_p or v_p."""
        if self.rotation[p]:
            tt = self.system.trigger_terms(x[self._q], x[self._qd])
            return float(tt["dtheta"][p])
        return float(x[self.v0 + p])

    def out(self, p: int, guard: int) -> list[tuple[int, Transition]]:
        """The transitions with ``guard`` out of pair p's current mode."""
        m = self.mode[p]
        trs = enumerate(self.circuits[p].transitions)
        return [(k, tr) for k, tr in trs if tr.source == m and tr.guard == guard]

    def armed(self, p: int) -> bool:
        """A mode with a trigger transition, a switching law, no switch scheduled."""
        law = self.circuits[p].switch
        return (
            law is not None
            and bool(self.out(p, GUARD_TRIGGER))
            and self.law[p, _SCHED] == math.inf
        )

    def _enter(self, p: int, x: FloatArray, *, check: bool = False) -> None:
        """Directions of the return guards out of the mode pair p has just entered:
        a·w leaves (or starts from) zero with the sign of a·w or of d(a·w)/dt.

        With ``check`` (the start, a trigger's jump), a crossing guard already
        positive and rising fires at once; after a crossing the state sits on
        the guard it crossed by construction, so there is nothing to check."""
        for _ in range(2 * len(self.circuits[p].modes)):  # bounded chain
            fired = None
            for _k, tr in self.out(p, GUARD_CROSS) if check else ():
                s = self.signal(p, tr.signal, x)
                if s > 0.0 or (s == 0.0 and self.rate(p, tr.signal, x) > 0.0):
                    fired = tr
                    break
            if fired is None:
                break
            self._apply(p, fired, x)
        for k, tr in self.out(p, GUARD_RETURN):
            s = self.signal(p, tr.signal, x)
            if s == 0.0:
                s = self.rate(p, tr.signal, x)
            self.ret_dir[(p, k)] = -1.0 if s > 0.0 else 1.0

    def start(self, x: FloatArray) -> None:
        """Every pair starts in mode 0: the directions of its return guards."""
        for p in range(self.n):
            self._enter(p, x, check=True)

    # -- events ------------------------------------------------------------------
    def event_specs(self, t: float, x: FloatArray) -> list[Spec]:
        """The return guards and armed triggers of every pair (may add masks)."""
        specs: list[Spec] = []
        for p in range(self.n):
            for k, tr in self.out(p, GUARD_RETURN):
                ev = partial(self._event, p, tr.signal)
                specs.append((("ret", p, k), ev, self.ret_dir[(p, k)], True))
            for k, tr in self.out(p, GUARD_CROSS):
                ev = partial(self._event, p, tr.signal)
                specs.append((("cross", p, k), ev, 1.0, True))
            if not self.armed(p):
                continue
            key: Key = ("trig", p, 0)
            if key not in self.masks and self.trig_signal(p, x) == 0.0:
                # a signal that starts exactly at zero (q̇ = 0 at t = 0) is not an
                # extremum; the kernel ignores it too
                sgn = 1.0 if self.trig_rate(p, x) > 0.0 else -1.0
                self.masks[key] = (t + _MASK_TIME, sgn)
            # a maximum (+1: signal decreasing through 0) must follow −1 and vice versa
            ev = partial(self._trig_event, p)
            specs.append((key, ev, float(self.law[p, _TYPE]), True))
        return specs

    def on_trigger(self, p: int, t: float, x: FloatArray) -> None:
        """An extremum of pair p's trigger signal stopped the integration at t:
        the switching law decides; the switch acts now or is scheduled."""
        law, sw = self.law, self.circuits[p].switch
        assert sw is not None
        last = float(law[p, _TYPE])
        if last != 0.0:
            typ = -last
        else:
            typ = 1.0 if self.trig_rate(p, x) < 0.0 else -1.0
        val = self.trig_value(p, x)
        key: Key = ("trig", p, 0)
        self.masks[key] = (t + _MASK_TIME, -typ)
        if not switching.accept_extremum(
            law, p, t, typ, val, sw.lockout, sw.hysteresis
        ):
            return
        switching.commit_extremum(law, p, t, typ, val)
        if sw.delay > 0.0:
            law[p, _SCHED] = t + sw.delay
            return
        before = self.trig_signal(p, x)
        self.apply_trigger(p, t, x)
        if self.armed(p) and self.trig_signal(p, x) != before:
            self.masks.pop(key, None)  # the jump moved the signal off zero

    def apply_trigger(self, p: int, t: float, x: FloatArray) -> None:
        """Apply the first ``GUARD_TRIGGER`` transition out of pair p's mode
        whose condition a·(v, j, 0, 1) ≥ 0 holds, to x in place."""
        self.law[p, _SCHED] = math.inf
        trs = self.out(p, GUARD_TRIGGER)
        if not trs:
            return
        self.n_switch[p] += 1.0
        v, j = float(x[self.v0 + p]), float(x[self.j0 + p])
        ok = [tr for _k, tr in trs if tr.signal @ np.array([v, j, 0.0, 1.0]) >= 0.0]
        if not ok:
            return
        tr = ok[0]
        vb, eb = float(x[self.v0 + p]), float(x[self.sw0 + p])
        loss = self._apply(p, tr, x)
        excursion = any(
            t2.source == tr.target and t2.guard == GUARD_RETURN
            for t2 in self.circuits[p].transitions
        )
        if not excursion:  # an ideal jump
            self._log([t, p, vb, float(x[self.v0 + p]), loss, EVENT_JUMP])
        else:
            self.v_entry[p], self.e_entry[p] = vb, eb
        self._enter(p, x, check=True)

    def on_return(self, p: int, k: int, t: float, x: FloatArray) -> None:
        """Return guard k of pair p fired at t: its reset and target mode."""
        self._apply(p, self.circuits[p].transitions[k], x)
        de = float(x[self.sw0 + p]) - self.e_entry[p]
        v = float(x[self.v0 + p])
        self._log([t, p, self.v_entry[p], v, de, EVENT_CLOSE_END])
        self._enter(p, x)

    def on_cross(self, p: int, k: int, x: FloatArray) -> None:
        """Crossing guard k of pair p fired (a bridge's diode): reset and mode;
        not a switching, so not logged."""
        self._apply(p, self.circuits[p].transitions[k], x)
        self._enter(p, x)

    def _log(self, row: list[float]) -> None:
        """Append to the switch log; keep the last ``limits.EVENT_ROWS``."""
        self.events.append(row)
        if len(self.events) > limits.EVENT_ROWS + limits.EVENT_ROWS // 8:
            drop = len(self.events) - limits.EVENT_ROWS
            del self.events[:drop]
            self.events_dropped += drop

    def _apply(self, p: int, tr: Transition, x: FloatArray) -> float:
        """Reset, jump energies and target mode of ``tr``; returns the loss."""
        iv, ij = self.v0 + p, self.j0 + p
        x[iv], x[ij], loss, harv = _jump(tr, float(x[iv]), float(x[ij]))
        x[self.sw0 + p] += loss
        x[self.harv0 + p] += harv
        self.mode[p] = tr.target
        return loss

    def run_scheduled(self, t: float, x: FloatArray) -> None:
        """Apply the delayed switches due at t."""
        for p in range(self.n):
            if self.law[p, _SCHED] <= t + 1e-12:
                self.apply_trigger(p, t, x)
                self.masks.pop(("trig", p, 0), None)

    def next_scheduled(self, t: float) -> float:
        """The earliest scheduled switch after t (inf if none)."""
        s = self.law[: self.n, _SCHED]
        return float(s[s > t].min(initial=math.inf))

    def idle(self) -> bool:
        """Every pair in mode 0 and no switch scheduled (saturation may stop)."""
        sched = self.law[: self.n, _SCHED]
        return bool(np.all(self.mode == 0) and np.all(sched == math.inf))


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
        self.period_m, self.stationary, self.a_first = 0, False, -1.0
        self.dropped = 0
        # row of the last jump of the state (_Sections; −1: none): only cycles
        # wholly after it are compared, as in the kernel (_compiled.cycles)
        self.jump_row = -1

    def note_y(self, val: float) -> None:
        self.ymax, self.ymin = max(self.ymax, val), min(self.ymin, val)

    def _stats(self, k: int) -> tuple[float, float]:
        """A and P_e of the cycle ending at up-crossing k (k ≥ 1)."""
        c1, c0 = self.rows[k], self.rows[k - 1]
        h = slice(5, 5 + self.npair)
        pe = float(np.sum(c1[h] - c0[h]) / (c1[0] - c0[0]))
        return float(c1[1] - c1[2]), pe

    def _reversals(self, k: int, n: int) -> int:
        """Sign reversals of A_i − A_{i−1} over the cycles (k − n, k] (the
        kernel's ``_reversals``: a monotone approach is never stationary)."""
        amp = np.array([r[1] - r[2] for r in self.rows[k - n : k + 1]])
        d = np.diff(amp)
        d = d[d != 0.0]
        return int(np.count_nonzero(np.diff(np.sign(d))))

    def record(self, tc: float, xc: FloatArray, n_switch: FloatArray) -> bool:
        """Append a cycle row, update saturation and decay; True if decayed."""
        opts = self.opts
        row = np.empty(3 + self.n_acc + self.npair)
        row[0], row[1], row[2] = tc, self.ymax, self.ymin
        row[3 : 3 + self.n_acc] = xc[self.base :]
        row[3 + self.n_acc :] = n_switch
        self.rows.append(row)
        if len(self.rows) > limits.CYCLE_ROWS:  # as the kernel: keep the last half
            drop = len(self.rows) - limits.CYCLE_ROWS // 2
            del self.rows[:drop]
            self.dropped += drop
            self.jump_row = max(self.jump_row - drop, -1) if self.jump_row >= 0 else -1
        self.ymax, self.ymin = -1e300, 1e300
        nc = len(self.rows) - 1
        if nc < 2:
            return False
        a1, p1 = self._stats(nc)
        a0 = float(self.rows[nc - 1][1] - self.rows[nc - 1][2])
        # cycle k repeats cycle k − m, m = 1 … MAX_PERIOD (period-m cycles)
        for m in range(1, min(MAX_PERIOD, nc - 1) + 1):
            if nc - m < self.jump_row + 1:
                self.conv_m[m] = 0
                continue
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
        if self.period_m == 0 and win > 0 and nc - 2 * win >= max(self.jump_row + 1, 1):
            s1 = np.array([self._stats(nc - i) for i in range(win)]).sum(axis=0)
            s0 = np.array([self._stats(nc - win - i) for i in range(win)]).sum(axis=0)
            if (
                _close(s1[0], s0[0], s1[1], s0[1], opts.stationary_tol)
                and self._reversals(nc, 2 * win - 1) >= MIN_REVERSALS
            ):
                self.stationary = True
        if opts.saturation_rule == "geometric" and self.period_m == 0:
            self._geometric(nc)
        return decayed

    def _geometric(self, nc: int) -> None:
        """The kernel's geometric rule (:func:`_compiled.cycles.geometric_stop`):
        period 1 after GEOMETRIC_MATCHES matches whose A and P_e contract."""
        if self.conv_m[1] < GEOMETRIC_MATCHES or nc < 3:
            return
        (a0, p0), (a1, p1), (a2, p2) = (self._stats(nc - i) for i in (2, 1, 0))
        tol = self.opts.saturation_tol
        if geometric_tail_ok(a0, a1, a2, tol) and geometric_tail_ok(p0, p1, p2, tol):
            self.period_m = 1


class _Sections:
    """The extrapolation of the approach to the cycle (``extrapolate=True``):
    the kernel's rule (:mod:`piezoflag.integrate._compiled.accel`, the same
    weights function) on the exact event states of the up-crossings."""

    def __init__(self, base: int, sat_tol: float):
        self.sec = np.zeros((NSEC + 1, max(base, 1)))
        self.base, self.sat_tol = base, sat_tol
        self.k, self.jumps = 0, 0

    def jump(self, t: float, x: FloatArray) -> bool:
        """Record the section x[:base] at t; jump x in place; True if it did."""
        k, sec, nd = self.k, self.sec, self.base
        r = k % NSEC
        sec[r, :nd] = x[:nd]
        sec[NSEC, r] = t
        self.k = k + 1
        if k < 1:
            return False
        d = sec[r, :nd] - sec[(k - 1) % NSEC, :nd]
        if d @ d <= self.sat_tol**2 * (sec[r, :nd] @ sec[r, :nd]):
            return False
        if k < 2 or self.jumps >= MAX_JUMPS:
            return False
        c1, c2 = extrapolation_weights(sec, k)
        if c1 == 0.0 and c2 == 0.0:
            return False
        s_prev, s_prev2 = sec[(k - 1) % NSEC, :nd], sec[(k - 2) % NSEC, :nd]
        x[:nd] = (sec[r, :nd] - c1 * s_prev - c2 * s_prev2) / (1.0 - c1 - c2)
        self.jumps += 1
        # s∞ is itself a section: the first of the next series
        sec[0, :nd], sec[NSEC, 0] = x[:nd], t
        self.k = 1
        return True


class _Run:
    """One integration: segments of ``solve_ivp`` between terminal events."""

    def __init__(self, system: FlagSystem, opts: SolverOptions, x0: FloatArray):
        self.system, self.opts = system, opts
        self.nm, self.tip = system.n_modes, system.basis.tip
        self.masks: Masks = {}
        self.auto = _Automata(system, lambda y: self.rhs(0.0, y), self.masks)
        self.cycles = _Cycles(opts, system)
        self.sections = (
            _Sections(system.layout.base, opts.saturation_tol)
            if opts.extrapolate
            else None
        )
        assert opts.dt is not None  # resolved by simulate_scipy
        self.dt = float(opts.dt)
        self.stride_dt = self.dt * opts.record_stride
        self.n_grid = math.floor(opts.t_max / self.stride_dt + 1e-9) + 1
        self.t, self.x = 0.0, np.asarray(x0, float).copy()
        self.rec_t: list[FloatArray] = [np.array([0.0])]
        self.rec_x: list[FloatArray] = [self.x[None, :].copy()]
        # bounded records (piezoflag.integrate.limits): the last samples
        self.cap = limits.sample_capacity(system.n_state)
        self.n_rec, self.samples_dropped = 1, 0

    def _grid(self, t: float, t_stop: float) -> FloatArray:
        """The output grid points in (t, t_stop] (k·stride_dt, as one array
        over [0, t_max] would give them, without holding that array)."""
        lo = max(math.floor(t / self.stride_dt) - 1, 0)
        hi = min(math.ceil(t_stop / self.stride_dt) + 2, self.n_grid)
        # integers held as floats: the same products as int64 * float
        grid = self.stride_dt * np.arange(lo, max(hi, lo), dtype=np.float64)
        return grid[(grid > t + 1e-12) & (grid <= t_stop + 1e-12)]

    def _record(self, t: FloatArray, x: FloatArray) -> None:
        """Append samples; keep the last ``cap`` of them."""
        self.rec_t.append(t)
        self.rec_x.append(x)
        self.n_rec += t.size
        if self.n_rec > self.cap + max(self.cap // 8, 1):
            tt, xx = np.concatenate(self.rec_t), np.concatenate(self.rec_x, axis=0)
            drop = tt.size - self.cap
            self.rec_t, self.rec_x = [tt[drop:]], [xx[drop:]]
            self.n_rec, self.samples_dropped = self.cap, self.samples_dropped + drop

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
        opts, stop = self.opts, None
        self.cycles.note_y(self._y1(self.x))
        try:
            self.auto.start(self.x)
        except _Singular:
            stop = Status.SINGULAR
        while stop is None and self.t < opts.t_max - 1e-12 * self.dt:
            try:
                stop = self._segment()
            except _Singular:
                stop = Status.SINGULAR
        n_cols = 3 + self.cycles.n_acc + self.cycles.npair
        t, x = np.concatenate(self.rec_t), np.concatenate(self.rec_x, axis=0)
        drop = max(t.size - self.cap, 0)
        ev = self.auto.events
        ev_drop = max(len(ev) - limits.EVENT_ROWS, 0)
        return Solution(
            system=self.system,
            options=opts,
            t=t[drop:],
            x=x[drop:],
            cycles=np.array(self.cycles.rows).reshape(-1, n_cols),
            events=np.array(ev[ev_drop:], dtype=float).reshape(-1, 6),
            status=Status.T_MAX if stop is None else stop,
            t_end=float(self.t),
            x_end=self.x,
            period_multiplicity=int(self.cycles.period_m),
            samples_dropped=self.samples_dropped + drop,
            cycles_dropped=self.cycles.dropped,
            events_dropped=self.auto.events_dropped + ev_drop,
        )

    def _specs(self) -> list[Spec]:
        nm, tip = self.nm, self.tip
        specs: list[Spec] = [
            (("cycle", 0, 0), lambda _t, y: float(tip @ y[:nm]), 1.0, True),
            (("ext", 0, 0), lambda _t, y: float(tip @ y[nm : 2 * nm]), 0.0, False),
            (("blow", 0, 0), self._blow_signal, -1.0, True),
        ]
        return specs + self.auto.event_specs(self.t, self.x)

    def _segment(self) -> Status | None:
        """Integrate to the next terminal event or segment end; a status to stop."""
        opts, t = self.opts, self.t
        specs = self._specs()
        funs = [_make_event(f, d, term, self.masks.get(k)) for k, f, d, term in specs]
        t_stop = min(opts.t_max, self.auto.next_scheduled(t))
        if t < opts.t_min:
            t_stop = min(t_stop, opts.t_min)
        t_eval = np.clip(self._grid(t, t_stop), t, t_stop)
        # the segment end is always evaluated; dropped below unless on the grid
        end_on_grid = t_eval.size > 0 and t_eval[-1] == t_stop
        if not end_on_grid:
            t_eval = np.append(t_eval, t_stop)
        res = solve_ivp(
            self.rhs,
            (t, t_stop),
            self.x,
            "DOP853",
            t_eval=t_eval,
            events=funs,
            rtol=opts.rtol,
            atol=1e-3 * opts.rtol,
        )
        res_t = np.asarray(res.t, dtype=float).reshape(-1)
        res_y = np.asarray(res.y, dtype=float).reshape(self.system.n_state, -1)
        keep = res_t.size - (1 if res.status == 0 and not end_on_grid else 0)
        if keep > 0:
            self._record(res_t[:keep], res_y[:, :keep].T)
        if res.status == -1:
            # step size collapsed: blow-up if the state was growing out of range
            last = res_y[:, -1] if res_y.shape[1] else self.x
            big = not np.all(np.isfinite(last)) or (
                np.max(np.abs(last[: 2 * self.nm])) > 0.5 * opts.blowup_amplitude
            )
            return Status.BLEW_UP if big else Status.SINGULAR
        # events= is always a list: scipy then always returns the event lists
        assert res.t_events is not None and res.y_events is not None
        for ye in res.y_events[1]:  # ("ext", 0, 0): the extrema of y(1) to the stop
            self.cycles.note_y(self._y1(ye))
        fired: Key | None = None
        t_new, x_new = t_stop, None
        if res.status == 1:  # the earliest terminal event
            t_new = math.inf
            for k, (key, _f, _d, terminal) in enumerate(specs):
                if terminal and res.t_events[k].size and res.t_events[k][-1] < t_new:
                    t_new, fired = float(res.t_events[k][-1]), key
                    x_new = res.y_events[k][-1]
        self.t = t_new
        self.x = np.array(res_y[:, -1] if x_new is None else x_new, dtype=float)
        self.cycles.note_y(self._y1(self.x))
        for old in [key for key, m in self.masks.items() if m[0] <= self.t]:
            del self.masks[old]  # in place: the automata share this dict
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
                sec = self.sections
                if sec is not None and auto.idle() and sec.jump(t, x):
                    cyc.jump_row = len(cyc.rows) - 1
            elif what == "ret":
                auto.on_return(p, k, t, x)
            elif what == "cross":
                auto.on_cross(p, k, x)
                # the new mode's crossing guards start on or below zero by
                # construction: hold them negative past the restart
                for k2, _tr in auto.out(p, GUARD_CROSS):
                    self.masks[("cross", p, k2)] = (t + _MASK_TIME, -1.0)
            elif what == "trig":
                auto.on_trigger(p, t, x)
        auto.run_scheduled(t, x)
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
        The flag and its electrode pairs (their automata, ``system.circuits``).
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
