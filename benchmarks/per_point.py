"""Per point, on one core, from scratch: piezoflag against its baselines (#13).

Each code solves the same limit-cycle point (the Fig. 2 flag, N = 10, one
full-length pair) from the same state, q₁(0) = 1e-3 and everything else 0,
with the same stop rule (the package's saturation test, tol 1e-5, 4 cycles),
in this process with ``OMP_NUM_THREADS = NUMBA_NUM_THREADS = 1`` (set by
``run_all.py`` before NumPy loads). Time is CPU time (``time.process_time``,
single thread), the best of ``repeats`` for piezoflag (compiled once before);
the error is |η − η_ref|/η_ref against the converged reference (``_common``).

* piezoflag: ``limit_cycle`` with its defaults (automatic Δt, n_q = 6N) and,
  where the package has them, the extrapolation of the transient and the
  Lawson step (``scheme="lawson"``, docs/speed.md §5), alone and together;
  the fastest setting that meets η within 1e-4 is the one compared, by name;
* SciPy: ``solve_ivp`` DOP853 on the NumPy RHS at the loosest rtol meeting
  η within 1e-4 (:func:`baseline_scipy.rtol_scan`), plus RK45/LSODA at that
  rtol and DOP853 at rtol 1e-8 (the benchmark's old baseline);
* NumPy RK4: :mod:`baseline_numpy_rk4`, at piezoflag's Δt.
"""

# ruff: noqa: E501

from __future__ import annotations

import math
import time
from typing import Any

import _common as C
import numpy as np
from baseline_numpy_rk4 import numpy_rk4_point
from baseline_scipy import OLD_RTOL, RTOLS, rtol_scan, scipy_point

from piezoflag.analysis.limit_cycle import limit_cycle
from piezoflag.model.system import FlagSystem
from piezoflag.params.options import SolverOptions

#: A probe of the NumPy RK4 in ``--quick`` runs this long (s), then its cost
#: per simulated time unit is scaled to piezoflag's t_end (the two take the
#: same steps: same Δt, same events, same stop rule).
QUICK_PROBE_S = 15.0


def piezoflag_configs() -> dict[str, SolverOptions]:
    """piezoflag's settings measured per point: its defaults and, where the
    package has the options, the extrapolation of the transient and the
    Lawson step for switched runs (docs/speed.md §2, §5), alone and together
    (all with the baselines' start, ``SolverOptions().start``)."""
    fields = SolverOptions.__dataclass_fields__
    out = {"defaults": SolverOptions()}
    if "extrapolate" in fields:
        out["extrapolate=True"] = SolverOptions(extrapolate=True)  # type: ignore[call-arg]
    if "scheme" in fields:
        out["scheme=lawson"] = SolverOptions(scheme="lawson")  # type: ignore[call-arg]
        if "extrapolate" in fields:
            out["scheme=lawson, extrapolate=True"] = SolverOptions(  # type: ignore[call-arg]
                scheme="lawson", extrapolate=True
            )
    # the start on the unstable linear mode (docs/speed.md §1), computed from
    # the parameters alone: still "from scratch", but not the baselines' start,
    # so the verdict reports the ratio with and without it
    if "start" in fields and "extrapolate" in fields:
        out[f"{MODE}, extrapolate=True"] = SolverOptions(  # type: ignore[call-arg]
            start="mode", extrapolate=True
        )
        if "scheme" in fields:
            out[f"{MODE}, scheme=lawson, extrapolate=True"] = SolverOptions(  # type: ignore[call-arg]
                start="mode", scheme="lawson", extrapolate=True
            )
    # the geometric stop rule (docs/speed.md §6) on the fastest settings; for
    # switched runs also the Lawson step at Δt = LAWSON_DT_LOOSE, the largest
    # of docs/speed.md §6's scan within η 1e-4 at all five β measured (a fixed
    # setting, not tuned per point)
    if "saturation_rule" in fields:
        out[f"extrapolate=True, {GEO}"] = SolverOptions(  # type: ignore[call-arg]
            extrapolate=True, saturation_rule="geometric"
        )
        out[f"scheme=lawson, extrapolate=True, {GEO}"] = SolverOptions(  # type: ignore[call-arg]
            scheme="lawson", extrapolate=True, saturation_rule="geometric"
        )
        geo = {"start": "mode", "extrapolate": True, "saturation_rule": "geometric"}
        out[f"{MODE}, extrapolate=True, {GEO}"] = SolverOptions(**geo)  # type: ignore[arg-type]
        out[f"{MODE}, scheme=lawson, extrapolate=True, {GEO}"] = SolverOptions(
            scheme="lawson", **geo  # type: ignore[arg-type]
        )
        out[f"{MODE}, scheme=lawson, dt={LAWSON_DT_LOOSE}, extrapolate=True, {GEO}"] = (
            SolverOptions(scheme="lawson", dt=LAWSON_DT_LOOSE, **geo)  # type: ignore[arg-type]
        )
    return out


#: the settings name of the geometric stop rule (piezoflag_configs)
GEO = "saturation_rule=geometric"
#: the Lawson step of the loose setting (docs/speed.md §6: η within 5.3e-5 of
#: the reference at the five SSHI β of its scan; the automatic step is 0.02)
LAWSON_DT_LOOSE = 0.025


#: the settings name of the mode start (piezoflag_configs)
MODE = "start=mode"


def piezoflag_point(
    kind: str,
    beta: float,
    ref: dict,
    repeats: int,
    options: SolverOptions | None = None,
) -> dict[str, Any]:
    """piezoflag from scratch (default options); best CPU time of ``repeats``."""
    prs = C.pairs(kind, beta)
    opts = options if options is not None else SolverOptions()
    limit_cycle(C.FLAG, prs, SolverOptions(t_max=1.0, t_min=0.5))  # compile/load
    best, lc = math.inf, None
    for _ in range(repeats):
        c0 = time.process_time()
        lc = limit_cycle(C.FLAG, prs, opts)
        best = min(best, time.process_time() - c0)
    assert lc is not None
    sol = lc.solution
    err = C.eta_errors(kind, [{"beta": beta, "eta": lc.efficiency}], ref)[0]
    return {
        "kind": kind,
        "beta": beta,
        "cpu": best,
        "dt": sol.options.dt,
        "n_quad": C.FLAG.quad_nodes,
        "t_end": lc.t_end,
        "n_steps": round(lc.t_end / sol.options.dt),
        "n_rhs_approx": 4 * round(lc.t_end / sol.options.dt),
        "status": lc.status.name,
        "eta": lc.efficiency,
        "eta_err": err,
    }


def numpy_point(
    kind: str, beta: float, ref: dict, t_end: float, quick: bool
) -> dict[str, Any]:
    """The NumPy RK4 baseline; in ``quick`` mode a timed probe, extrapolated."""

    def factory() -> FlagSystem:
        return FlagSystem(C.FLAG, C.pairs(kind, beta))

    r = numpy_rk4_point(factory, max_wall=QUICK_PROBE_S if quick else math.inf)
    r |= {"kind": kind, "beta": beta, "extrapolated": False}
    if r["status"] == "T_MAX" and r["t_end"] < t_end:
        scale = t_end / r["t_end"]
        r |= {"extrapolated": True, "probe_cpu": r["cpu"], "probe_t_end": r["t_end"]}
        r["cpu"] *= scale
        r["n_rhs"] = int(r["n_rhs"] * scale)
        r["eta_err"] = math.nan
    else:
        r["eta_err"] = C.eta_errors(kind, [{"beta": beta, "eta": r["eta"]}], ref)[0]
    return r


def _ratio(base: dict | None, pf: dict) -> float:
    return base["cpu"] / pf["cpu"] if base else math.nan


def bench_per_point(
    ref: dict, quick: bool, verdict: Any, kinds: tuple[str, ...] = C.KINDS
) -> dict[str, Any]:
    """The per-point section for ``kinds``; returns its JSON record, prints
    the PASS/FAIL."""
    out: dict[str, Any] = {
        "initial_state": "q1(0) = 1e-3, all else 0 (SolverOptions.perturbation)",
        "threads": "OMP_NUM_THREADS = NUMBA_NUM_THREADS = 1, one process",
        "time": "time.process_time (CPU s); piezoflag best of repeats",
        "eta_tol": C.ETA_TOL,
        "circuits": {},
    }
    for kind in kinds:
        idx = C.POINT_INDICES[kind][:1] if quick else C.POINT_INDICES[kind]
        rec: dict[str, Any] = {"points": []}
        beta0 = C.BETAS[idx[0]]
        print(
            f"-- {kind}: SciPy DOP853 rtol scan at beta = {beta0:.3f} (atol = 1e-3 rtol)",
            flush=True,
        )
        scan = rtol_scan(kind, beta0, ref, RTOLS, stop_at_first=quick)
        rec["scan"] = scan["rows"]
        best = scan["best"]
        rtol = best["rtol"] if best else min(RTOLS)
        rec["scipy_rtol"] = rtol if best else None
        others: list[dict[str, Any]] = []
        # the other methods on the standard load only: the ranking of SciPy's
        # methods is the same question for both circuits, and SSHI runs cost 2x
        if not quick and kind == "standard":
            for how in ("RK45", "LSODA"):
                r = scipy_point(kind, beta0, rtol, ref, how)
                others.append(r)
                print(
                    f"  {how:6s} at rtol {rtol:g}: eta err {r['eta_err']:.1e}  {r['cpu']:6.1f} CPU s  {r['n_rhs']} RHS  {r['status']}",
                    flush=True,
                )
        rec["other_methods"] = others
        old = next((r for r in scan["rows"] if r["rtol"] == OLD_RTOL), None)
        for i in idx:
            beta = C.BETAS[i]
            cfg = {
                name: piezoflag_point(kind, beta, ref, 2 if quick else 3, o)
                | {"settings": name}
                for name, o in piezoflag_configs().items()
            }
            for name, r in cfg.items():
                print(
                    f"  piezoflag {name:32s} beta={beta:6.3f}: {r['cpu']:6.3f} CPU s  eta err {r['eta_err']:.1e}  t_end {r['t_end']:.0f}",
                    flush=True,
                )
            # the fastest settings that meet the accuracy target (else the
            # defaults), over all settings and over those with the baselines'
            # start (no mode start)
            good = [r for r in cfg.values() if r["eta_err"] <= C.ETA_TOL]
            pf = min(good, key=lambda r: r["cpu"]) if good else cfg["defaults"]
            same = [r for r in good if MODE not in r["settings"]]
            pf_same = min(same, key=lambda r: r["cpu"]) if same else cfg["defaults"]
            sp = best if i == idx[0] else scipy_point(kind, beta, rtol, ref)
            # the baseline does not extrapolate: its horizon is the defaults' t_end
            npy = numpy_point(kind, beta, ref, cfg["defaults"]["t_end"], quick)
            old_i = old if i == idx[0] else None
            row = {
                "beta": beta,
                "piezoflag": pf,
                "piezoflag_settings": cfg,
                "scipy": sp,
                "numpy_rk4": npy,
                "scipy_rtol_1e-8": old_i,
                "ratio_scipy": _ratio(sp, pf),
                "piezoflag_baseline_start": pf_same,
                "ratio_scipy_baseline_start": _ratio(sp, pf_same),
                "ratio_numpy_rk4": _ratio(npy, pf),
                "ratio_scipy_rtol_1e-8": _ratio(old_i, pf),
            }
            rec["points"].append(row)
            npy_err = (
                "extrapolated"
                if npy["extrapolated"]
                else f"eta err {npy['eta_err']:.1e}"
            )
            print(
                f"  {kind:8s} beta={beta:6.3f}: piezoflag [{pf['settings']}] {pf['cpu']:6.3f} CPU s (dt {pf['dt']:.4g}, "
                f"t_end {pf['t_end']:.0f}, eta err {pf['eta_err']:.1e}) | SciPy DOP853 rtol {rtol:g} "
                f"{sp['cpu'] if sp else math.nan:6.1f} s (x{row['ratio_scipy']:.0f}, eta err "
                f"{sp['eta_err'] if sp else math.nan:.1e}) | NumPy RK4 {npy['cpu']:6.1f} s "
                f"(x{row['ratio_numpy_rk4']:.0f}, {npy_err})"
                + (
                    f" | DOP853 rtol 1e-8 {old_i['cpu']:.1f} s (x{row['ratio_scipy_rtol_1e-8']:.0f})"
                    if old_i
                    else ""
                ),
                flush=True,
            )
        out["circuits"][kind] = rec
        ratios = [p["ratio_scipy"] for p in rec["points"]]
        errs = [p["piezoflag"]["eta_err"] for p in rec["points"]]
        serrs = [p["scipy"]["eta_err"] for p in rec["points"] if p["scipy"]]
        matched = (
            bool(best)
            and max(errs) <= C.ETA_TOL
            and max(serrs, default=math.inf) <= C.ETA_TOL
        )
        rmin = min(ratios)
        same_min = min(p["ratio_scipy_baseline_start"] for p in rec["points"])
        print(
            f"  {kind}: with the baselines' start (no {MODE}): x{same_min:.0f} "
            f"[{rec['points'][0]['piezoflag_baseline_start']['settings']}]",
            flush=True,
        )
        verdict(
            f"per point, 1 core, from scratch, {kind}: >= 100x SciPy DOP853 at its loosest adequate rtol",
            rmin >= 100.0 and matched,
            f"x{rmin:.0f} (SciPy rtol {rtol:g}; piezoflag [{rec['points'][0]['piezoflag']['settings']}] {np.mean([p['piezoflag']['cpu'] for p in rec['points']]):.3f} CPU s/pt, "
            f"max eta err {max(errs):.1e}; SciPy max eta err {max(serrs, default=math.nan):.1e})",
        )
    return out


def main() -> None:
    """``python benchmarks/per_point.py [--quick] [--kinds sshi] [--out F]``:
    this section alone (``run_all.py --only perpoint`` runs it in the suite)."""
    import argparse
    import json
    import os

    ap = argparse.ArgumentParser(description=main.__doc__)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--kinds", default=",".join(C.KINDS))
    ap.add_argument("--out", default=None)
    a = ap.parse_args()
    if os.environ.get("NUMBA_NUM_THREADS") != "1" or os.environ.get("OMP_NUM_THREADS") != "1":
        print("warning: set OMP_NUM_THREADS=1 NUMBA_NUM_THREADS=1 (one core per point)")

    def verdict(name: str, ok: bool, detail: str) -> None:
        print(f"{'PASS' if ok else 'FAIL'}  {name}: {detail}", flush=True)

    ref = json.loads(C.REFERENCE_FILE.read_text())
    res = bench_per_point(ref, a.quick, verdict, tuple(a.kinds.split(",")))
    if a.out:
        with open(a.out, "w") as f:
            json.dump(res, f, indent=1, default=str)


if __name__ == "__main__":
    main()
