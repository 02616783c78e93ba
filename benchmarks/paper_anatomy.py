"""Where the whole paper's CPU time goes (#13 item 3, docs/speed.md "Third pass").

``python benchmarks/paper_anatomy.py [--figures 2 4 5] [--out F]`` with
``OMP_NUM_THREADS=1 NUMBA_NUM_THREADS=1``: computes the FULL figures one after
the other on one worker (``jobs=1``, so every run is in this process) and
times every ``limit_cycle`` call, recording its circuit, α, electrode,
whether it was continued (``x0`` given), the cycles it ran and the cycle it
ended on (period m, 0: statistically stationary).

It prints and stores (``benchmarks/results/paper_anatomy.json``; with
``--runs`` also every run's record) the CPU time per figure and, per figure,
by (switched, continued) and by the period of the final cycle: the table of docs/speed.md "Third pass". About 4 min on
an idle core. It is a measurement, not a target: ``make bench`` times the
whole command instead (``targets.py``).
"""

# ruff: noqa: E501

from __future__ import annotations

import argparse
import collections
import dataclasses
import importlib
import json
import sys
import time
import warnings
from pathlib import Path
from typing import Any

import piezoflag.analysis.limit_cycle as lcmod
from piezoflag.analysis.feedback import ResultWarning
from piezoflag.paper import figures
from piezoflag.paper.constants import FULL

HERE = Path(__file__).resolve().parent


def _instrument(runs: list[dict[str, Any]], label: list[str]) -> None:
    """Replace ``limit_cycle`` wherever a piezoflag module bound it by name
    (the modules that run the figures' points imported first)."""
    for m in (
        "piezoflag.analysis.electrode",
        "piezoflag.paper.own_pair",
        "piezoflag.sweeps.executors",
    ):
        importlib.import_module(m)
    orig = lcmod.limit_cycle

    def timed(
        flag: Any, pairs: Any = (), options: Any = None, x0: Any = None, **kw: Any
    ) -> Any:
        t = time.process_time()
        lc = orig(flag, pairs, options, x0, **kw)
        c = pairs[0].circuit if pairs else None
        runs.append(
            {
                "figure": label[0],
                "cpu_s": time.process_time() - t,
                "cycles": int(lc.n_cycles),
                "period": int(lc.period_multiplicity),
                "status": lc.status.name,
                "continued": x0 is not None,
                "switched": bool(
                    c is not None and c.hybrid(u_star=1.0, ell=1.0).is_switched
                ),
                "alpha": float(c.alpha) if c is not None else 0.0,
                "electrode": [float(pairs[0].s_minus), float(pairs[0].s_plus)]
                if pairs
                else [],
                "efficiency": float(lc.efficiency),
            }
        )
        return lc

    for name, mod in list(sys.modules.items()):
        if name.startswith("piezoflag") and getattr(mod, "limit_cycle", None) is orig:
            mod.limit_cycle = timed  # type: ignore[attr-defined]


def _summary(runs: list[dict[str, Any]]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    groups: dict[tuple[Any, ...], list[dict[str, Any]]] = collections.defaultdict(list)
    for r in runs:
        groups[(r["switched"], r["continued"])].append(r)
    out["by_kind"] = {
        f"{'switched' if sw else 'not switched'}, {'continued' if co else 'fresh'}": _stats(
            v
        )
        for (sw, co), v in sorted(groups.items())
    }
    by_m: dict[int, list[dict[str, Any]]] = collections.defaultdict(list)
    for r in runs:
        if r["switched"]:
            by_m[r["period"]].append(r)
    out["switched_by_period"] = {str(m): _stats(v) for m, v in sorted(by_m.items())}
    return out


def _stats(v: list[dict[str, Any]]) -> dict[str, float]:
    return {
        "runs": len(v),
        "cpu_s": round(sum(r["cpu_s"] for r in v), 2),
        "mean_cycles": round(sum(r["cycles"] for r in v) / len(v), 1),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--figures", nargs="+", default=["1d", "2", "3", "4", "5"])
    ap.add_argument("--out", default=str(HERE / "results" / "paper_anatomy.json"))
    ap.add_argument("--runs", action="store_true", help="also store every run's record")
    args = ap.parse_args()
    warnings.simplefilter("ignore", ResultWarning)
    runs: list[dict[str, Any]] = []
    label = ["?"]
    _instrument(runs, label)
    res = dataclasses.replace(FULL, jobs=1)
    report: dict[str, Any] = {"resolution": res.to_dict(), "figures": {}}
    for f in args.figures:
        label[0] = f
        n0 = len(runs)
        t0 = time.process_time()
        getattr(figures, f"figure_{f}")(res)
        cpu = time.process_time() - t0
        mine = runs[n0:]
        report["figures"][f] = {"cpu_s": round(cpu, 2), **_summary(mine)}
        print(f"figure {f}: {cpu:.1f} CPU s, {len(mine)} runs", flush=True)
        for k, s in report["figures"][f]["by_kind"].items():
            print(f"  {k}: {s['runs']} runs, {s['cpu_s']} s, {s['mean_cycles']} cycles")
        for m, s in report["figures"][f]["switched_by_period"].items():
            end = "a stationary regime" if m == "0" else f"a period-{m} cycle"
            print(
                f"  switched, ending on {end}: {s['runs']} runs, {s['cpu_s']} s, {s['mean_cycles']} cycles"
            )
    if args.runs:
        report["runs"] = runs
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps(report, indent=1))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
