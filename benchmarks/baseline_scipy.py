"""SciPy baseline at its loosest adequate tolerance, with piezoflag's stop rule (#13).

``scipy.integrate.solve_ivp`` on the package's own NumPy right-hand side
:meth:`piezoflag.model.system.FlagSystem.rhs`: exactly
``SolverOptions(backend="scipy", rtol=rtol)`` (:mod:`piezoflag.integrate.
scipy_backend`), i.e. DOP853 with ``atol = 1e-3 rtol``, the SSHI switches as
terminal ``solve_ivp`` events decided by the package's switching law
(``accept_extremum``/``commit_extremum``), and the package's saturation test
(A and P_e cycle to cycle within ``saturation_tol`` = 1e-5 for 4 cycles, its
NumPy twin of the kernel's ``cycle_step``). Each point from scratch, from the
same state as piezoflag: q₁(0) = 1e-3, everything else 0.

:func:`rtol_scan` runs rtol = 1e-3 … 1e-8 and keeps the **loosest** rtol whose
η is within ``ETA_TOL`` = 1e-4 of the converged reference (``_common``). The
baseline's best method is checked too: the same backend with ``solve_ivp``'s
method swapped (RK45, LSODA) by :func:`method`, a benchmark-side patch of the
backend's ``solve_ivp`` call (the package has no method option).

Run alone::

    python benchmarks/baseline_scipy.py                  # the scan, 1 point per circuit
    python benchmarks/baseline_scipy.py --rtols 1e-3 1e-5 --methods RK45 LSODA
"""

# ruff: noqa: E501

from __future__ import annotations

import argparse
import contextlib
import functools
import math
import time
from collections.abc import Iterator, Sequence
from typing import Any

import _common as C

import piezoflag.integrate.scipy_backend as scipy_backend
from piezoflag.analysis.limit_cycle import limit_cycle
from piezoflag.model.system import FlagSystem
from piezoflag.params.options import SolverOptions

#: The rtol scan of issue #13 (atol = 1e-3 rtol, the backend's rule).
RTOLS = (1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8)
#: The benchmark's baseline before issue #13 (README "×266").
OLD_RTOL = 1e-8


@contextlib.contextmanager
def count_rhs() -> Iterator[list[int]]:
    """Count calls of the NumPy right-hand side ``FlagSystem.rhs`` (a class
    patch, undone on exit); yields a one-element list holding the count."""
    n = [0]
    orig = FlagSystem.rhs

    @functools.wraps(orig)
    def counted(self: FlagSystem, *a: Any, **kw: Any) -> Any:
        n[0] += 1
        return orig(self, *a, **kw)

    FlagSystem.rhs = counted  # type: ignore[method-assign]
    try:
        yield n
    finally:
        FlagSystem.rhs = orig  # type: ignore[method-assign]


@contextlib.contextmanager
def method(name: str) -> Iterator[None]:
    """Run the package's SciPy backend with ``solve_ivp(method=name)``."""
    orig = scipy_backend.solve_ivp
    if name == "DOP853":
        yield
        return

    def swapped(fun: Any, span: Any, y0: Any, _method: str, **kw: Any) -> Any:
        return orig(fun, span, y0, name, **kw)

    scipy_backend.solve_ivp = swapped  # type: ignore[assignment]
    try:
        yield
    finally:
        scipy_backend.solve_ivp = orig  # type: ignore[assignment]


def scipy_point(
    kind: str, beta: float, rtol: float, ref: dict, how: str = "DOP853"
) -> dict[str, Any]:
    """One point from scratch: CPU/wall seconds, RHS evaluations, η error."""
    opts = SolverOptions(backend="scipy", rtol=rtol)
    with method(how), count_rhs() as n:
        c0, t0 = time.process_time(), time.perf_counter()
        lc = limit_cycle(C.FLAG, C.pairs(kind, beta), opts)
        cpu, wall = time.process_time() - c0, time.perf_counter() - t0
    err = C.eta_errors(kind, [{"beta": beta, "eta": lc.efficiency}], ref)[0]
    return {
        "kind": kind,
        "beta": beta,
        "method": how,
        "rtol": rtol,
        "atol": 1e-3 * rtol,
        "cpu": cpu,
        "wall": wall,
        "n_rhs": n[0],
        "t_end": lc.t_end,
        "status": lc.status.name,
        "eta": lc.efficiency,
        "eta_err": err,
        "load": C.load_average(),
    }


def _line(r: dict[str, Any]) -> str:
    ok = "ok " if r["eta_err"] <= C.ETA_TOL else "BAD"
    return (
        f"  {r['method']:6s} {r['kind']:8s} beta={r['beta']:6.3f} rtol={r['rtol']:<6g}: "
        f"eta err {r['eta_err']:.1e} {ok} {r['cpu']:6.1f} CPU s ({r['wall']:6.1f} wall) "
        f"{r['n_rhs']:7d} RHS  t_end {r['t_end']:6.1f} {r['status']}  load {r['load']}"
    )


def rtol_scan(
    kind: str,
    beta: float,
    ref: dict,
    rtols: Sequence[float] = RTOLS,
    stop_at_first: bool = False,
) -> dict[str, Any]:
    """DOP853 at each rtol (loose to tight); the loosest meeting ``ETA_TOL``.

    ``stop_at_first`` ends the scan at the first adequate rtol (``--quick``).
    """
    rows = []
    for rtol in sorted(rtols, reverse=True):
        r = scipy_point(kind, beta, rtol, ref)
        rows.append(r)
        print(_line(r), flush=True)
        if stop_at_first and r["eta_err"] <= C.ETA_TOL:
            break
    ok = [r for r in rows if r["eta_err"] <= C.ETA_TOL]
    best = max(ok, key=lambda r: r["rtol"]) if ok else None
    return {"kind": kind, "beta": beta, "rows": rows, "best": best}


def main() -> None:
    """CLI: the scan on one point per circuit (and other methods at one rtol)."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rtols", type=float, nargs="*", default=list(RTOLS))
    ap.add_argument("--methods", nargs="*", default=[], help="e.g. RK45 LSODA")
    args = ap.parse_args()
    ref = C.load_reference()
    for kind in C.KINDS:
        beta = C.BETAS[C.POINT_INDEX[kind]]
        scan = rtol_scan(kind, beta, ref, args.rtols)
        best = scan["best"]
        rtol = best["rtol"] if best else min(args.rtols)
        print(
            f"  -> loosest adequate rtol for {kind}: {best['rtol'] if best else 'none'}"
        )
        for how in args.methods:
            print(_line(scipy_point(kind, beta, rtol, ref, how)), flush=True)
    if not math.isfinite(ref["standard_eta"][0]):
        print("warning: the reference has non-finite entries")


if __name__ == "__main__":
    main()
