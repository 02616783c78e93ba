"""piezoflag benchmark suite (issues #5 and #13): time next to error, on demand.

Run ``python benchmarks/run_all.py`` (``make bench``, ~15 min) or ``--quick``
(~4 min: one point per circuit, the SciPy scan stopped at its first adequate
rtol, the NumPy RK4 as a timed probe, fewer N and P, no ``reproduce``).
Results go to stdout and ``benchmarks/results/latest.json``; the scaling
figures to ``benchmarks/results/*.png``; ``benchmarks/README.md`` records
the last full run. Every target of issue #13 is printed as a PASS/FAIL line
with the error beside the time; nothing is asserted.

Sections (``--only`` picks; default: the issue-#13 set):

=========== ===================================================================
rhs         one RHS evaluation: numba now / before the refactor / first kernel
            vs NumPy (flop rate)
perpoint    one point, 1 core, from scratch: piezoflag vs SciPy DOP853 at its
            loosest adequate rtol (the scan), RK45/LSODA, rtol 1e-8, NumPy RK4
sweep       Fig. 2 sweep (50 points) on 1, 2 workers and a 2-worker Dask
            cluster, control ratio; the sweep ratio against SciPy
scaling     cost per point vs N (fitted exponent) and vs electrode pairs
process     ``piezoflag run --json`` warm wall and peak RSS; import ratio
reproduce   ``piezoflag reproduce`` at full resolution on 2 workers (not in
            ``--quick``)
point, levers, fig2, startup, rss
            the issue-#5 studies (:mod:`legacy`), only with ``--only``
=========== ===================================================================
"""

# Report lines are long f-strings; wrapping them hurts more than it helps.
# ruff: noqa: E501

from __future__ import annotations

import os

# One core per process (issue #13: per point, per core): before NumPy loads.
for _var in (
    "OMP_NUM_THREADS",
    "OPENBLAS_NUM_THREADS",
    "MKL_NUM_THREADS",
    "NUMBA_NUM_THREADS",
):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402
import platform  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
import warnings  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any  # noqa: E402

import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))

import _common as C  # noqa: E402
import legacy  # noqa: E402
from baseline_scipy import OLD_RTOL  # noqa: E402
from legacy import RESULTS, VERDICTS, section, verdict  # noqa: E402
from per_point import bench_per_point  # noqa: E402
from scaling import bench_scaling, figures  # noqa: E402
from targets import bench_import, bench_reproduce, bench_run_json  # noqa: E402

from piezoflag._version import __version__  # noqa: E402
from piezoflag.analysis.feedback import ResultWarning  # noqa: E402
from piezoflag.params.options import SolverOptions  # noqa: E402

DEFAULT = ("rhs", "perpoint", "sweep", "scaling", "process", "reproduce")
LEGACY = ("point", "levers", "fig2", "startup", "rss")


def machine() -> dict[str, Any]:
    """Machine and package description (every result describes itself)."""
    cpu = platform.processor() or ""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    import numba
    import scipy

    return {
        "cpu": cpu,
        "cores": os.cpu_count(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "numba": numba.__version__,
        "piezoflag": __version__,
        "threads": {
            v: os.environ.get(v) for v in ("OMP_NUM_THREADS", "NUMBA_NUM_THREADS")
        },
    }


def sweep_ratio(per_point: dict[str, Any] | None, sweep: dict[str, Any]) -> None:
    """The sweep ratio, apart from the per-point one: the 50 Fig. 2 points by
    ``piezoflag.sweep`` (continuation, 2 workers) against 50 SciPy points from
    scratch at the per-point section's tuned rtol (and at rtol 1e-8, the
    benchmark's old baseline behind the README's former ×266)."""
    if per_point is None:
        print("  (the sweep ratio needs the perpoint section)")
        return
    out: dict[str, Any] = {}
    for label, key in (("tuned", "scipy"), ("rtol_1e-8", "scipy_rtol_1e-8")):
        cpus = {
            k: [p[key]["cpu"] for p in per_point["circuits"][k]["points"] if p.get(key)]
            for k in C.KINDS
        }
        if not all(cpus.values()):
            continue
        est = sum(len(C.BETAS) * float(np.mean(v)) for v in cpus.values())
        out[label] = {"scipy_50_points_s": est}
        for w in ("workers=1", "workers=2", "dask_local=2"):
            out[label][w] = est / sweep[w]["wall"]
        print(
            f"  sweep ratio vs SciPy {label} ({est:.0f} s for 50 points, 1 core, each from scratch, "
            f"extrapolated from the per-point runs): x{out[label]['workers=2']:.0f} with 2 workers "
            f"(continuation + pool), x{out[label]['workers=1']:.0f} with 1, x{out[label]['dask_local=2']:.0f} on Dask 2",
            flush=True,
        )
    RESULTS["sweep_ratio"] = out


def main() -> None:
    """Run the suite."""
    ap = argparse.ArgumentParser(description="piezoflag benchmarks (issues #5, #13)")
    ap.add_argument("--quick", action="store_true", help="the ~4 min subset")
    ap.add_argument("--refresh-reference", action="store_true")
    ap.add_argument(
        "--only",
        nargs="*",
        default=None,
        help=f"sections: {' '.join(DEFAULT + LEGACY)}",
    )
    ap.add_argument("--reproduce-timeout", type=float, default=900.0)
    args = ap.parse_args()
    only = set(args.only) if args.only else set(DEFAULT)
    unknown = only - set(DEFAULT + LEGACY)
    if unknown:
        ap.error(
            f"unknown sections {sorted(unknown)}; valid: {' '.join(DEFAULT + LEGACY)}"
        )
    warnings.simplefilter("ignore", ResultWarning)  # validity notes of the test point

    t_start = time.perf_counter()
    RESULTS["machine"] = machine()
    RESULTS["load_start"] = C.load_average()
    print("machine:", json.dumps(RESULTS["machine"]), " load avg", C.load_average())
    section("converged reference (cached in benchmarks/reference_fig2.json)")
    ref = C.load_reference(refresh=args.refresh_reference)
    print(f"reference: {len(ref['betas'])} beta x 2 circuits, options {ref['options']}")
    RESULTS["reference_options"] = ref["options"]
    tuned = {"standard": SolverOptions(dt=0.03), "sshi": SolverOptions(dt=0.01)}
    if "rhs" in only:
        legacy.bench_rhs()
    pp = None
    if "perpoint" in only:
        section("Per point, 1 core, from scratch (CPU s; eta error vs reference)")
        pp = bench_per_point(ref, args.quick, verdict)
        RESULTS["per_point"] = pp
    scal: dict[str, Any] = {}
    if "sweep" in only:
        section("Sweep throughput: Fig. 2, 50 points, piezoflag.sweep defaults")
        scal.update(bench_scaling(ref, args.quick, ("sweep",)))
        sweep_ratio(pp, scal["sweep"])
        sw = scal["sweep"]
        verdict(
            "sweep: 2 workers >= 1.7x the throughput of 1",
            sw["speedup_2_workers"] >= 1.7,
            f"x{sw['speedup_2_workers']:.2f} (Dask 2: x{sw['speedup_dask_2']:.2f}; machine control "
            f"x{sw['control_2_vs_1']:.2f}{'' if sw['control_2_vs_1'] > 1.8 else ': other jobs hold the cores, not conclusive'}); "
            f"max eta err {sw['workers=2']['max_eta_err']:.1e}",
        )
    if "scaling" in only:
        section("Scaling: cost per point vs N and vs electrode pairs")
        scal.update(bench_scaling(ref, args.quick, ("modes", "pairs")))
    if scal:
        scal["figures"] = figures(scal)
        (C.HERE / "results" / "scaling.json").write_text(
            json.dumps(scal, indent=1, default=str)
        )
        RESULTS["scaling"] = scal
    if "process" in only:
        section("Whole process: piezoflag run --json, peak RSS, import time")
        RESULTS["run_json"] = bench_run_json(verdict)
        RESULTS["import"] = bench_import(verdict)
    if "reproduce" in only:
        section("piezoflag reproduce at full resolution, 2 workers")
        if args.quick and args.only is None:
            verdict(
                "piezoflag reproduce (full resolution) <= 60 s on 2 cores",
                False,
                "SKIPPED in --quick (run --only reproduce)",
            )
        else:
            RESULTS["reproduce"] = bench_reproduce(verdict, args.reproduce_timeout)
    _legacy(only, ref, tuned, args.quick)
    section("summary (issue #13 targets)")
    for line in VERDICTS:
        print(line)
    RESULTS["verdicts"] = VERDICTS
    RESULTS["old_baseline_rtol"] = OLD_RTOL
    RESULTS["load_end"] = C.load_average()
    RESULTS["total_seconds"] = time.perf_counter() - t_start
    RESULTS["quick"] = args.quick
    RESULTS["sections"] = sorted(only)
    out = C.HERE / "results"
    out.mkdir(exist_ok=True)
    # only a full default run is "latest"; a subset does not overwrite it
    name = (
        "latest_quick.json"
        if args.quick
        else "latest.json"
        if args.only is None
        else "latest_partial.json"
    )
    (out / name).write_text(json.dumps(RESULTS, indent=1, default=_json_default))
    print(f"\nwrote {out / name} ({RESULTS['total_seconds']:.0f} s total)")


def _legacy(
    only: set[str], ref: dict, tuned: dict[str, SolverOptions], quick: bool
) -> None:
    """The issue-#5 sections, when asked for by ``--only``."""
    nq = 60
    if "levers" in only:
        tuned = legacy.bench_levers(ref, quick)
    if "point" in only:
        legacy.bench_point(tuned, nq)
    if "fig2" in only:
        legacy.bench_fig2(ref, tuned, nq, quick)
    if "startup" in only:
        legacy.bench_startup()
    if "rss" in only:
        legacy.bench_rss()
    if "point" in only:
        legacy.flop_estimate()


def _json_default(o: Any) -> Any:
    if isinstance(o, float) and not math.isfinite(o):
        return None
    return str(o)


if __name__ == "__main__":
    main()
