"""Second baseline: a plain vectorised NumPy RK4 of the same equations (issue #13).

The package's NumPy right-hand side :meth:`piezoflag.model.system.FlagSystem.rhs`
(vectorised over the quadrature nodes, ``np.linalg.solve`` for q̈) stepped by
the classical RK4 in a Python time loop, at **the same Δt as piezoflag**
(``default_time_step``: 0.03 standard, 0.008 SSHI at N = 10), from the same
initial state (q₁(0) = ``SolverOptions.perturbation`` = 1e-3, all else 0).

Everything but the stepping reuses the package's own code, so the two codes
take the same steps and stop at the same cycle:

* the loop is :func:`piezoflag.integrate._compiled.loop.integrate` line by
  line, with ``rk4_step``/``deriv`` replaced by NumPy;
* the events (location by Hermite, the switching law's ``accept_extremum`` /
  ``commit_extremum``, the jumps) are the package's compiled
  ``find_events``/``apply_events``, called from Python once per step;
* the cycle table and the stop rule (saturation of A and P_e for
  ``saturation_cycles`` cycles, stationarity, decay) are the package's
  ``cycle_step``/``stop_status``; the result is built by ``loop_solution``
  and analysed by :func:`piezoflag.analysis.limit_cycle.analyse`.

The trigger signals the event finder reads (g, ġ, Δθ, Θ̇, Θ̈, Θ per pair) come
from the NumPy ``electrode_terms``/``trigger_terms`` and the SciPy backend's
rates (docs/model.md §3), once per step and only where a circuit uses them.
The compiled helpers cost a few µs a step against ≈ 4 NumPy right-hand sides
of 0.1–0.5 ms: they only make this baseline faster, so a ratio against it is
conservative.

Run alone::

    python benchmarks/baseline_numpy_rk4.py --kind sshi --beta 3.53
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import time
from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

from piezoflag.analysis.limit_cycle import LimitCycle, analyse
from piezoflag.circuits.hybrid import GUARD_CROSS, GUARD_RETURN
from piezoflag.integrate._compiled.cycles import cycle_step
from piezoflag.integrate._compiled.events import (
    PR_NSW,
    StepEnds,
    apply_events,
    find_events,
)
from piezoflag.integrate._compiled.loop import (
    LoopOptions,
    on_grid_point,
    stop_status,
    substep,
)
from piezoflag.integrate.rk4 import loop_solution, new_buffers
from piezoflag.integrate.scipy_backend import _Automata
from piezoflag.integrate.simulate import _checked_x0
from piezoflag.integrate.solution import (
    STATUS_BLEW_UP,
    STATUS_SINGULAR,
    STATUS_TMAX,
    Solution,
)
from piezoflag.integrate.timestep import default_time_step
from piezoflag.model.system import FlagSystem
from piezoflag.params.options import SolverOptions

FloatArray = NDArray[np.float64]


class _NumpyField:
    """dX/dt and the event finder's per-pair signals, in NumPy."""

    def __init__(self, system: FlagSystem, mode: NDArray[np.int64]) -> None:
        self.system, self.mode = system, mode
        self.nm = system.n_modes
        self.np = system.n_pairs
        self.p1 = max(self.np, 1)
        circ = system.circuits
        self.switched = any(c.switch is not None for c in circ)
        # g, ġ, Δθ are read only by guards that weigh g (a resolved switch, a bridge)
        self.guards = any(
            tr.guard in (GUARD_RETURN, GUARD_CROSS)
            for c in circ
            for tr in c.transitions
        )
        self.rates = _Automata(system, lambda y: self.rhs(y), {})._end_rates
        self.n_rhs = 0

    def rhs(self, x: FloatArray) -> FloatArray:
        self.n_rhs += 1
        return self.system.rhs(0.0, x, self.mode)

    def aux(self, x: FloatArray, dx: FloatArray) -> FloatArray:
        """(g, ġ, Δθ, Θ̇, Θ̈, Θ) per pair, the compiled ``deriv``'s layout."""
        aux = np.zeros(6 * self.p1)
        if not self.np:
            return aux
        q, qd = x[: self.nm], x[self.nm : 2 * self.nm]
        b, n = self.system.basis, self.np
        if self.guards:
            el = self.system.electrode_terms(q, qd)
            aux[:n] = el["g"]
            aux[n : 2 * n] = self.rates(b.end_coef, x, dx)
            aux[2 * n : 3 * n] = el["dtheta"]
        if self.switched:
            tt = self.system.trigger_terms(q, qd)
            aux[3 * n : 4 * n] = tt["g"]
            aux[4 * n : 5 * n] = self.rates(b.trig_coef, x, dx)
            aux[5 * n : 6 * n] = tt["dtheta"]
        return aux

    def rk4(self, x: FloatArray, k1: FloatArray, h: float) -> FloatArray:
        """The classical RK4 step from x given k1 = f(x)."""
        k2 = self.rhs(x + 0.5 * h * k1)
        k3 = self.rhs(x + 0.5 * h * k2)
        k4 = self.rhs(x + h * k3)
        return np.asarray(x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4))


def _blew_up(x: FloatArray, tip: FloatArray, blowup: float) -> bool:
    """As the kernel's ``_blew_up``: |q|, |q̇| or |y(1)| beyond ``blowup``."""
    nm = tip.size
    y1 = float(tip @ x[:nm])
    big = np.abs(x[: 2 * nm])
    return bool(
        not np.all(np.isfinite(big))
        or np.any(big > blowup)
        or not math.isfinite(y1)
        or abs(y1) > blowup
    )


def _loop(
    x0: FloatArray,
    f: _NumpyField,
    model: Any,
    opts: Any,
    out: Any,
    st: Any,
    max_wall: float,
) -> tuple[int, int, int, int, float, FloatArray]:
    """The compiled loop's algorithm with NumPy stepping (see the module doc);
    stops with T_MAX after ``max_wall`` seconds (a timed probe)."""
    x = x0.copy()
    t, dt = 0.0, opts.dt
    try:
        k1 = f.rhs(x)
    except np.linalg.LinAlgError:
        return STATUS_SINGULAR, 0, 0, 0, t, x
    aux = f.aux(x, k1)
    grid_next = min(dt, opts.t_max)
    n_steps, n_rec, n_cyc, n_ev = 0, 1, 0, 0
    out.rec[0, :] = x
    out.rec_t[0] = t
    status = STATUS_TMAX
    nsw = st.pr[:, PR_NSW]
    t_wall = time.perf_counter() + max_wall
    while t < opts.t_max - 1e-12 * dt:
        h = substep(grid_next - t, st.mode, model)
        try:
            xn = f.rk4(x, k1, h)
            k1n = f.rhs(xn)
            auxn = f.aux(xn, k1n)
            sp = StepEnds(x, xn, k1, k1n, aux, auxn)
            t_ev = find_events(t, h, sp, st.mode, st.pr, st.sw, model)
            if t_ev <= h:
                # split the step at the earliest event
                if t_ev > 1e-14 * h:
                    xn = f.rk4(x, k1, t_ev)
                else:
                    xn, t_ev = x.copy(), 0.0
                h = t_ev
                n_ev = apply_events(
                    t, t_ev, dt, xn, st.mode, st.pr, st.sw, model, out.ev, n_ev
                )
                k1n = f.rhs(xn)
                auxn = f.aux(xn, k1n)
                sp = StepEnds(x, xn, k1, k1n, aux, auxn)
        except np.linalg.LinAlgError:
            status = STATUS_SINGULAR
            break
        n_cyc = cycle_step(t, h, sp, nsw, model, out.cyc, n_cyc, st.cs, opts)
        x, k1, aux = xn, k1n, auxn
        t += h
        if _blew_up(x, model.tip, opts.blowup):
            status = STATUS_BLEW_UP
            break
        t, n_steps, grid_next, n_rec = on_grid_point(
            t, 0.0, n_steps, grid_next, x, opts, out, n_rec
        )
        stop = stop_status(t, st, opts)
        if stop >= 0:
            status = stop
            break
        if time.perf_counter() > t_wall:
            break
    return status, n_rec, n_cyc, n_ev, t, x


def simulate_numpy_rk4(
    system: FlagSystem,
    options: SolverOptions | None = None,
    x0: FloatArray | None = None,
    *,
    max_wall: float = math.inf,
) -> tuple[Solution, int]:
    """Integrate with the NumPy RK4 loop; the Solution and the number of
    right-hand-side evaluations. ``dt=None`` resolves as piezoflag's."""
    opts = options if options is not None else SolverOptions()
    if opts.dt is None:
        opts = dataclasses.replace(opts, dt=default_time_step(system))
    step, cycle = opts.step, opts.cycle
    out, st = new_buffers(system.layout, step, cycle)
    fields: dict[str, Any] = {
        "dt": float(step.dt),  # type: ignore[arg-type]
        "t_max": float(cycle.t_max),
        "t_min": float(cycle.t_min),
        "stride": int(step.record_stride),
        "sat_tol": float(cycle.saturation_tol),
        "sat_cycles": int(cycle.saturation_cycles),
        "blowup": float(cycle.blowup_amplitude),
        "stat_tol": float(cycle.stationary_tol),
        "stat_window": int(cycle.stationary_window),
    }
    # a plain baseline: none of piezoflag's extrapolation of the transient
    # (LoopOptions.accel/sigma0 where the package has them)
    extra = {"accel": 0.0, "sigma0": 0.0}
    lopts = LoopOptions(**{k: fields.get(k, extra.get(k)) for k in LoopOptions._fields})
    # the start piezoflag's simulate() makes of these options (q1(0) = 1e-3 by default)
    start = _checked_x0(system, opts, None) if x0 is None else x0
    f = _NumpyField(system, st.mode)
    result = _loop(
        np.asarray(start, float), f, system.kernel_model(), lopts, out, st, max_wall
    )
    return loop_solution(system, step, cycle, out, st, result), f.n_rhs


def numpy_rk4_point(
    system_factory: Callable[[], FlagSystem],
    options: SolverOptions | None = None,
    *,
    max_wall: float = math.inf,
) -> dict[str, Any]:
    """One limit-cycle point from scratch; CPU and wall seconds, RHS count.

    With a finite ``max_wall`` the run stops early (status T_MAX) and the
    caller extrapolates its cost per simulated time unit.
    """
    c0, t0 = time.process_time(), time.perf_counter()
    system = system_factory()
    sol, n_rhs = simulate_numpy_rk4(system, options, max_wall=max_wall)
    lc: LimitCycle | None = analyse(sol) if sol.t_end > 0 else None
    return {
        "cpu": time.process_time() - c0,
        "wall": time.perf_counter() - t0,
        "n_rhs": n_rhs,
        "t_end": sol.t_end,
        "dt": sol.options.dt,
        "status": sol.status.name,
        "eta": lc.efficiency if lc is not None else math.nan,
        "n_events": len(sol.events),
    }


def main() -> None:
    """CLI: one point, error against the converged reference."""
    import _common as C

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--kind", choices=C.KINDS, default="standard")
    ap.add_argument("--beta", type=float, default=C.BETAS[9])
    args = ap.parse_args()
    ref = C.load_reference()
    r = numpy_rk4_point(lambda: FlagSystem(C.FLAG, C.pairs(args.kind, args.beta)))
    err = C.eta_errors(args.kind, [{"beta": args.beta, "eta": r["eta"]}], ref)[0]
    print(
        f"numpy RK4 {args.kind} beta={args.beta:.3f} dt={r['dt']:g}: "
        f"{r['cpu']:.1f} CPU s ({r['wall']:.1f} s wall), {r['n_rhs']} RHS, "
        f"t_end {r['t_end']:.1f}, "
        f"{r['status']}, eta err {err:.1e}"
    )


if __name__ == "__main__":
    main()
