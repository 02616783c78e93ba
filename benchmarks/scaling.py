"""Scaling of piezoflag (issue #13, item 5): figures in ``results/``.

* cost of one point from scratch against the number of modes N (defaults:
  automatic Δt, n_q = 6N), with the fitted exponent of cost ∝ N^p, over the
  whole range and over N ≥ 10, and of the cost per RK4 step (the rest is the
  step Δt, capped at 0.6 × the RK4 limit 2.8/ω_N, ω_N ∝ λ_N² ∝ N²); the error
  printed beside each time is |η(N)/η(N_max) − 1|, the truncation error;
* cost against the number of electrode pairs P (equal pairs tiling the flag,
  the same circuit on each, N = 10), with the fit cost ≈ a + bP;
* sweep throughput (the 50 Fig. 2 points through ``piezoflag.sweep``,
  defaults, chains with continuation) on 1 and 2 worker processes and on a
  2-worker Dask ``LocalCluster``, beside the machine's control ratio
  (2 processes vs 1 on a pure-Python loop: ≈ 2 on an idle 2-core machine).

Run alone: ``python benchmarks/scaling.py [--quick]`` (writes
``results/scaling.json`` and the PNGs).
"""

# ruff: noqa: E501

from __future__ import annotations

import argparse
import itertools
import json
import math
import time
from pathlib import Path
from typing import Any

import _common as C
import numpy as np

from piezoflag.analysis.limit_cycle import limit_cycle
from piezoflag.circuits.electrode import ElectrodePair
from piezoflag.params.options import SolverOptions

RESULTS_DIR = C.HERE / "results"
N_VALUES = (4, 6, 8, 10, 12, 16, 20)
N_VALUES_QUICK = (4, 8, 12, 16)
P_VALUES = (1, 2, 4, 8)
P_VALUES_QUICK = (1, 2, 4)
#: The β of each circuit's sweep: the 25 of Fig. 2.
SWEEP_BETAS = C.BETAS


def _point(flag: Any, prs: tuple[ElectrodePair, ...], repeats: int) -> dict[str, Any]:
    """One point from scratch, piezoflag defaults; best CPU s of ``repeats``."""
    limit_cycle(flag, prs, SolverOptions(t_max=1.0, t_min=0.5))  # compile/load
    best, lc = math.inf, None
    for _ in range(repeats):
        c0 = time.process_time()
        lc = limit_cycle(flag, prs, SolverOptions())
        best = min(best, time.process_time() - c0)
    assert lc is not None
    dt = lc.solution.options.dt
    steps = lc.t_end / dt
    return {
        "cpu": best,
        "dt": dt,
        "t_end": lc.t_end,
        "n_steps": steps,
        "us_per_step": best / steps * 1e6,
        "n_quad": flag.quad_nodes,
        "eta": lc.efficiency,
        "status": lc.status.name,
    }


def fit_power(x: Any, y: Any) -> float:
    """Least-squares exponent p of y ∝ x^p (log-log)."""
    lx, ly = np.log(np.asarray(x, float)), np.log(np.asarray(y, float))
    return float(np.polyfit(lx, ly, 1)[0])


def cost_vs_modes(quick: bool) -> dict[str, Any]:
    """Cost per point against N for both circuits, with fitted exponents."""
    ns = N_VALUES_QUICK if quick else N_VALUES
    out: dict[str, Any] = {"n_modes": list(ns)}
    for kind in C.KINDS:
        beta = C.BETAS[C.POINT_INDEX[kind]]
        rows = []
        for n in ns:
            r = _point(C.flag_with(None, n), C.pairs(kind, beta), 2 if n <= 10 else 1)
            rows.append({"n_modes": n} | r)
        eta_hi = rows[-1]["eta"]
        for r in rows:
            r["eta_vs_nmax"] = abs(r["eta"] / eta_hi - 1.0)
            print(
                f"  N={r['n_modes']:2d} {kind:8s} beta={beta:.3f}: {r['cpu']:7.3f} CPU s  dt {r['dt']:.4f}  "
                f"n_q {r['n_quad']:3d}  {r['n_steps']:7.0f} steps  {r['us_per_step']:6.1f} us/step  "
                f"|eta/eta(N={ns[-1]}) - 1| {r['eta_vs_nmax']:.1e}  {r['status']}",
                flush=True,
            )
        n_arr = [r["n_modes"] for r in rows]
        big = [r for r in rows if r["n_modes"] >= 10]
        fit = {
            "cost_exponent": fit_power(n_arr, [r["cpu"] for r in rows]),
            "step_exponent": fit_power(n_arr, [r["us_per_step"] for r in rows]),
            "cost_exponent_n_ge_10": fit_power(
                [r["n_modes"] for r in big], [r["cpu"] for r in big]
            )
            if len(big) > 1
            else math.nan,
        }
        print(
            f"  {kind}: cost ~ N^{fit['cost_exponent']:.2f} (N >= 10: N^{fit['cost_exponent_n_ge_10']:.2f}); "
            f"cost per step ~ N^{fit['step_exponent']:.2f}",
            flush=True,
        )
        out[kind] = {"beta": beta, "rows": rows, "fit": fit}
    return out


def tiling_pairs(kind: str, beta: float, n: int) -> tuple[ElectrodePair, ...]:
    """``n`` equal electrode pairs tiling [0, 1], the same circuit on each."""
    edges = np.linspace(0.0, 1.0, n + 1)
    return tuple(
        ElectrodePair(s_minus=float(a), s_plus=float(b), circuit=C.circuit(kind, beta))
        for a, b in itertools.pairwise(edges)
    )


def cost_vs_pairs(quick: bool) -> dict[str, Any]:
    """Cost per point against the number of pairs (N = 10)."""
    ps = P_VALUES_QUICK if quick else P_VALUES
    out: dict[str, Any] = {"n_pairs": list(ps)}
    for kind in C.KINDS:
        beta = C.BETAS[C.POINT_INDEX[kind]]
        rows = []
        for p in ps:
            r = _point(C.FLAG, tiling_pairs(kind, beta, p), 2)
            rows.append({"n_pairs": p} | r)
            print(
                f"  P={p} {kind:8s} beta={beta:.3f}: {r['cpu']:7.3f} CPU s  dt {r['dt']:.4f}  "
                f"{r['n_steps']:7.0f} steps  {r['us_per_step']:6.1f} us/step  eta {r['eta']:.4e}  {r['status']}",
                flush=True,
            )
        b, a = np.polyfit(
            [r["n_pairs"] for r in rows], [r["us_per_step"] for r in rows], 1
        )
        fit = {
            "us_per_step_intercept": float(a),
            "us_per_step_per_pair": float(b),
            "cost_exponent": fit_power(
                [r["n_pairs"] for r in rows], [r["cpu"] for r in rows]
            ),
        }
        print(
            f"  {kind}: cost per step ≈ {a:.1f} + {b:.2f} P us; cost ~ P^{fit['cost_exponent']:.2f}",
            flush=True,
        )
        out[kind] = {"beta": beta, "rows": rows, "fit": fit}
    return out


def _engine(ref: dict, **backend: Any) -> dict[str, Any]:
    """The 50 Fig. 2 points through ``piezoflag.sweep`` (defaults)."""
    from piezoflag.sweeps.run import sweep

    t0 = time.perf_counter()
    errs: list[float] = []
    for kind in C.KINDS:
        ds = sweep(
            (C.FLAG, C.pairs(kind, 1.0), SolverOptions()),
            beta=list(SWEEP_BETAS),
            progress=False,
            **backend,
        )
        pts = [
            {"beta": float(b), "eta": float(e)}
            for b, e in zip(ds.beta.values, ds.efficiency.values, strict=True)
        ]
        errs += C.eta_errors(kind, pts, ref)
    wall = time.perf_counter() - t0
    n = 2 * len(SWEEP_BETAS)
    return {
        "points": n,
        "wall": wall,
        "points_per_s": n / wall,
        "max_eta_err": max(errs),
    }


def _dask_sweep(ref: dict) -> dict[str, Any]:
    """The same sweep on one 2-worker Dask ``LocalCluster`` (single-threaded
    workers, as ``sweep(dask_local=2)`` starts them), started and warmed by
    a one-point sweep beforehand, both circuits on it through ``scheduler=``."""
    import logging

    from distributed import LocalCluster

    from piezoflag.sweeps.run import sweep

    t0 = time.perf_counter()
    with LocalCluster(
        n_workers=2,
        threads_per_worker=1,
        processes=True,
        host="127.0.0.1",
        dashboard_address=None,
        silence_logs=logging.CRITICAL,
    ) as cluster:
        addr = cluster.scheduler_address
        t1 = time.perf_counter()
        for kind in C.KINDS:  # every worker loads and compiles what it runs
            sweep(
                (C.FLAG, C.pairs(kind, 1.0), SolverOptions(t_max=1.0, t_min=0.5)),
                beta=[1.0, 2.0, 3.0, 4.0],
                scheduler=addr,
                progress=False,
            )
        t2 = time.perf_counter()
        r = _engine(ref, scheduler=addr)
    return r | {"cluster_start_s": t1 - t0, "warmup_s": t2 - t1}


def sweep_throughput(ref: dict) -> dict[str, Any]:
    """1 and 2 worker processes, a 2-worker Dask LocalCluster; control ratio."""
    out: dict[str, Any] = {
        "what": "50 Fig. 2 points (2 circuits x 25 beta), piezoflag.sweep defaults, "
        "wall time including pool/cluster start-up",
    }
    for label, kw in (("workers=1", {"workers": 1}), ("workers=2", {"workers": 2})):
        r = _engine(ref, **kw)
        out[label] = r
        print(
            f"  {label:13s}: {r['wall']:6.1f} s wall, {r['points_per_s']:5.2f} points/s, "
            f"max eta err {r['max_eta_err']:.1e}  (load {C.load_average()})",
            flush=True,
        )
    r = _dask_sweep(ref)
    out["dask_local=2"] = r
    print(
        f"  {'dask_local=2':13s}: {r['wall']:6.1f} s wall, {r['points_per_s']:5.2f} points/s, "
        f"max eta err {r['max_eta_err']:.1e}  (cluster start {r['cluster_start_s']:.1f} s and "
        f"warm-up {r['warmup_s']:.1f} s apart; load {C.load_average()})",
        flush=True,
    )
    control = C.available_parallelism()
    out["control_2_vs_1"] = control
    out["speedup_2_workers"] = out["workers=1"]["wall"] / out["workers=2"]["wall"]
    out["speedup_dask_2"] = out["workers=1"]["wall"] / out["dask_local=2"]["wall"]
    print(
        f"  2 workers x{out['speedup_2_workers']:.2f}, Dask 2 workers x{out['speedup_dask_2']:.2f} "
        f"over 1; machine control (2 processes vs 1, pure-Python loop) x{control:.2f}",
        flush=True,
    )
    return out


def figures(data: dict[str, Any]) -> list[str]:
    """The PNGs of what ``data`` holds; returns their paths."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    RESULTS_DIR.mkdir(exist_ok=True)
    paths = []
    if "modes" in data:
        d = data["modes"]
        fig, ax = plt.subplots(figsize=(5.5, 4))
        for kind, mk, col in zip(C.KINDS, "os", ("C0", "C3"), strict=True):
            rows = d[kind]["rows"]
            n = np.array([r["n_modes"] for r in rows])
            c = np.array([r["cpu"] for r in rows])
            p = d[kind]["fit"]["cost_exponent"]
            ax.loglog(n, c, mk + "-", color=col, label=f"{kind}: cost ~ N^{p:.2f}")
            s = np.array([r["us_per_step"] for r in rows]) * 1e-6 * rows[0]["n_steps"]
            ax.loglog(
                n,
                s,
                mk + ":",
                color=col,
                alpha=0.6,
                label=f"{kind}: per step x {rows[0]['n_steps']:.0f}",
            )
        ax.set_xlabel("N (modes)")
        ax.set_ylabel("CPU s per point (from scratch, 1 core)")
        ax.set_title("piezoflag: cost per point vs N")
        ax.legend(fontsize=7)
        fig.tight_layout()
        paths.append(str(RESULTS_DIR / "scaling_modes.png"))
        fig.savefig(paths[-1], dpi=120)
        plt.close(fig)
    if "pairs" in data:
        d = data["pairs"]
        fig, ax = plt.subplots(figsize=(5.5, 4))
        for kind, mk in zip(C.KINDS, "os", strict=True):
            rows = d[kind]["rows"]
            ax.plot(
                [r["n_pairs"] for r in rows],
                [r["cpu"] for r in rows],
                mk + "-",
                label=f"{kind}: cost ~ P^{d[kind]['fit']['cost_exponent']:.2f}",
            )
        ax.set_xlabel("electrode pairs P (N = 10)")
        ax.set_ylabel("CPU s per point")
        ax.set_xscale("log", base=2)
        ax.set_title("piezoflag: cost per point vs electrode pairs")
        ax.legend(fontsize=8)
        fig.tight_layout()
        paths.append(str(RESULTS_DIR / "scaling_pairs.png"))
        fig.savefig(paths[-1], dpi=120)
        plt.close(fig)
    if "sweep" in data:
        d = data["sweep"]
        labels = ["workers=1", "workers=2", "dask_local=2"]
        fig, ax = plt.subplots(figsize=(5.5, 4))
        ax.bar(labels, [d[k]["points_per_s"] for k in labels], color=["C0", "C1", "C2"])
        ax.set_ylabel("points per second (Fig. 2 sweep, 50 points)")
        ax.set_title(f"sweep throughput (machine control x{d['control_2_vs_1']:.2f})")
        fig.tight_layout()
        paths.append(str(RESULTS_DIR / "scaling_workers.png"))
        fig.savefig(paths[-1], dpi=120)
        plt.close(fig)
    return paths


def bench_scaling(
    ref: dict, quick: bool, parts: tuple[str, ...] = ("modes", "pairs", "sweep")
) -> dict[str, Any]:
    """The scaling section: measurements, JSON and figures."""
    data: dict[str, Any] = {"load_start": C.load_average()}
    if "modes" in parts:
        print("-- cost per point vs N (from scratch, defaults, 1 core)", flush=True)
        data["modes"] = cost_vs_modes(quick)
    if "pairs" in parts:
        print("-- cost per point vs electrode pairs (N = 10)", flush=True)
        data["pairs"] = cost_vs_pairs(quick)
    if "sweep" in parts:
        print("-- sweep throughput (Fig. 2, 50 points)", flush=True)
        data["sweep"] = sweep_throughput(ref)
    data["figures"] = figures(data)
    data["load_end"] = C.load_average()
    RESULTS_DIR.mkdir(exist_ok=True)
    (RESULTS_DIR / "scaling.json").write_text(json.dumps(data, indent=1, default=str))
    print(f"  figures: {', '.join(Path(p).name for p in data['figures'])}", flush=True)
    return data


def main() -> None:
    """CLI."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--parts", nargs="*", default=["modes", "pairs", "sweep"])
    args = ap.parse_args()
    bench_scaling(C.load_reference(), args.quick, tuple(args.parts))


if __name__ == "__main__":
    main()
