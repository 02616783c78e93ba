"""Baseline: the Fig. 2 sweep the way a careful user would do it without the kernel.

``scipy.integrate.solve_ivp`` (DOP853, rtol = 1e-8, atol = 1e-11) on the
NumPy right-hand side :meth:`piezoflag.system.FlagSystem.rhs`, SSHI switches
as terminal ``solve_ivp`` events (extrema of Δθ with max/min alternation and
hysteresis, v → −γv and restart), the same saturation test, each point from
scratch (q₁(0) = 1e-3). This is exactly ``SolverOptions(backend="scipy",
rtol=1e-8)`` (:mod:`piezoflag.integrate_scipy`).

Run alone::

    python benchmarks/baseline_scipy.py --points 4

``run_all.py`` runs it side by side with piezoflag on a subset of the β points
and extrapolates per point (the full 50 points take about an hour).
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Sequence

from _common import BETAS, FLAG, eta_errors, load_reference, pairs, summary

from piezoflag.analysis.limit_cycle import limit_cycle
from piezoflag.params.options import SolverOptions

BASELINE_OPTIONS = SolverOptions(backend="scipy", rtol=1e-8)


def baseline_points(kind: str, betas: Sequence[float]) -> list[dict[str, float]]:
    """Solve each β point from scratch with the SciPy baseline."""
    out = []
    for b in betas:
        t0 = time.perf_counter()
        lc = limit_cycle(FLAG, pairs(kind, b), BASELINE_OPTIONS)
        out.append(summary(lc, b, time.perf_counter() - t0))
    return out


def subset(n: int) -> list[float]:
    """``n`` β values spread over the Fig. 2 range (from the 25)."""
    if n >= len(BETAS):
        return list(BETAS)
    step = (len(BETAS) - 1) / max(n - 1, 1)
    return [BETAS[round(i * step)] for i in range(n)] if n > 1 else [BETAS[12]]


def main() -> None:
    """CLI: baseline on a subset of points per circuit, error vs reference."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=2, help="β points per circuit")
    args = ap.parse_args()
    ref = load_reference()
    for kind in ("standard", "sshi"):
        pts = baseline_points(kind, subset(args.points))
        errs = eta_errors(kind, pts, ref)
        for p, e in zip(pts, errs, strict=True):
            print(
                f"{kind:8s} beta={p['beta']:7.3f} {p['status']:9s} "
                f"{p['seconds']:7.1f} s  eta err {e:.1e}"
            )


if __name__ == "__main__":
    main()
