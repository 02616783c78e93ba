"""Per point, one core, from scratch: the levers of issue #13 item 2, side by side.

``python benchmarks/levers_13.py [--repeats 2] [--out results/levers_13.json]``

Each lever is a set of :class:`SolverOptions` run on the Fig. 2 configuration
(N = 10, one full-length pair, α = 0.065, Q_i = 1.9) at the reference grid's
β = 0.1, 0.849, 2.786 and 30 (indices 0, 9, 14, 24 of
``benchmarks/reference_fig2.json``: the grid points nearest the issue's 0.1,
0.9, 3, 30), each point from scratch (``limit_cycle`` builds its system), in
this one process, one after the other. Cost: CPU seconds (``time.process_time``,
best of ``--repeats``), the whole ``limit_cycle`` call (system build, step
choice, start, run, analysis). Error: |η/η_ref − 1| against the converged
reference. The system build is also timed alone, before and after the
vectorised Φ_kl tables (docs/speed.md §3). Machine load (``os.getloadavg``)
is printed beside each lever.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
import warnings
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _common import BETAS, FLAG, REFERENCE_FILE, pairs

from piezoflag._version import __version__
from piezoflag.analysis.limit_cycle import limit_cycle
from piezoflag.model import galerkin
from piezoflag.model.modes import basis_shapes
from piezoflag.model.system import FlagSystem
from piezoflag.params.options import SolverOptions

INDICES = (0, 9, 14, 24)
KINDS = ("standard", "sshi")

LEVERS: dict[str, dict[str, Any]] = {
    "L0 old defaults (q1 = 1e-3, 4 matching cycles)": {},
    "L1 start on the unstable mode": {"start": "mode"},
    "L2 extrapolation alone (q1 = 1e-3 start)": {"extrapolate": True},
    "L3 mode start + extrapolation": {"start": "mode", "extrapolate": True},
    "L4 L3 + saturation_cycles = 2": {
        "start": "mode",
        "extrapolate": True,
        "saturation_cycles": 2,
    },
    "L5 L4 + SSHI dt = 0.01": {
        "start": "mode",
        "extrapolate": True,
        "saturation_cycles": 2,
        "dt_sshi": 0.01,
    },
}


def _options(kind: str, spec: dict[str, Any]) -> SolverOptions:
    kw = {k: v for k, v in spec.items() if k != "dt_sshi"}
    if kind == "sshi" and "dt_sshi" in spec:
        kw["dt"] = spec["dt_sshi"]
    return SolverOptions(**kw)


def _old_slope_products(n_modes: int, s_nodes: Any, n_sub: int, kind: str) -> Any:
    """The per-node loop of Φ_kl before issue #13 (one basis call per node)."""
    xg, wg = np.polynomial.legendre.leggauss(n_sub)
    out = np.empty((n_modes, n_modes, s_nodes.size))
    for m, sm in enumerate(s_nodes):
        d = basis_shapes(0.5 * sm * (xg + 1.0), n_modes, kind, 1)[1]
        out[:, :, m] = (d * (0.5 * sm * wg)) @ d.T
    return out


def build_times(repeats: int) -> dict[str, float]:
    """CPU s of FlagSystem(FLAG, pairs) with the old and the vectorised tables."""
    new = galerkin._cumulative_slope_products
    out = {}
    for name, fn in (("per-node loop", _old_slope_products), ("vectorised", new)):
        galerkin._cumulative_slope_products = fn
        best = np.inf
        for _ in range(repeats + 1):
            t0 = time.process_time()
            FlagSystem(FLAG, pairs("standard", 1.0))
            best = min(best, time.process_time() - t0)
        out[name] = best
    galerkin._cumulative_slope_products = new
    return out


def run_lever(spec: dict[str, Any], ref: dict[str, Any], repeats: int) -> list[dict]:
    rows = []
    for kind in KINDS:
        for i in INDICES:
            beta = BETAS[i]
            opts = _options(kind, spec)
            best, lc = np.inf, None
            for _ in range(repeats):
                t0 = time.process_time()
                lc = limit_cycle(FLAG, pairs(kind, beta), opts)
                best = min(best, time.process_time() - t0)
            assert lc is not None
            rows.append(
                {
                    "kind": kind,
                    "beta": beta,
                    "cpu_s": best,
                    "eta_err": abs(lc.efficiency / ref[f"{kind}_eta"][i] - 1.0),
                    "t_end": lc.t_end,
                    "n_cycles": lc.n_cycles,
                    "status": lc.status.name,
                }
            )
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=2)
    out_default = Path(__file__).parent / "results" / "levers_13.json"
    ap.add_argument("--out", default=str(out_default))
    ap.add_argument("--only", nargs="*", help="lever name prefixes (e.g. L0 L3)")
    args = ap.parse_args()
    warnings.simplefilter("ignore")  # the validity warnings of the Fig. 2 point
    ref = json.loads(REFERENCE_FILE.read_text())
    # compile and warm every path first
    for kind in KINDS:
        for spec in LEVERS.values():
            limit_cycle(FLAG, pairs(kind, 1.0), _options(kind, spec))
    result: dict[str, Any] = {
        "version": __version__,
        "flag": repr(FLAG),
        "betas": [BETAS[i] for i in INDICES],
        "reference": str(REFERENCE_FILE.name),
        "build_cpu_s": build_times(args.repeats),
        "levers": {},
    }
    print(f"system build CPU s: {result['build_cpu_s']}")
    base: dict[str, float] = {}
    for name, spec in LEVERS.items():
        if args.only and not any(name.startswith(p) for p in args.only):
            continue
        load = os.getloadavg()[0]
        rows = run_lever(spec, ref, args.repeats)
        result["levers"][name] = {"options": spec, "load_1min": load, "points": rows}
        for kind in KINDS:
            sel = [r for r in rows if r["kind"] == kind]
            cpu = float(np.mean([r["cpu_s"] for r in sel]))
            base.setdefault(kind, cpu)
            err = max(r["eta_err"] for r in sel)
            t_end = np.mean([r["t_end"] for r in sel])
            cyc = np.mean([r["n_cycles"] for r in sel])
            print(
                f"{name:48s} {kind:8s} CPU {cpu:6.3f} s/point "
                f"(x{base[kind] / cpu:4.2f})  max eta err {err:.1e}  "
                f"t_end {t_end:6.1f}  cycles {cyc:4.1f}  load {load:.1f}",
                flush=True,
            )
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps(result, indent=1))


if __name__ == "__main__":
    main()
