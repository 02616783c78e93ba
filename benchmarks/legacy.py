"""The issue-#5 sections of the benchmark suite, kept for ``run_all.py --only``.

RHS evaluation (numba now, before the refactor and the first kernel, against
NumPy), one limit-cycle point at default and tuned options, the levers (time
step, quadrature nodes, saturation tolerance), the Fig. 2 sweep lever by lever
(L0-L5), cold/warm start-up, the peak RSS of a 1000-point sweep and the flop
estimate. Moved here unchanged from ``run_all.py`` when issue #13 replaced
the old SciPy baseline (rtol 1e-8, extrapolated) by ``per_point.py``.
"""

# Report lines are long f-strings; wrapping them hurts more than it helps.
# ruff: noqa: E501

from __future__ import annotations

import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import _common as C
import numpy as np
from _kernel_v0 import deriv_v0
from _kernel_v1 import deriv as deriv_v1
from _kernel_v1 import old_kernel_arrays
from numba import njit

from piezoflag.analysis.limit_cycle import limit_cycle
from piezoflag.model.rhs import deriv, make_work
from piezoflag.model.system import FlagSystem
from piezoflag.params.options import SolverOptions

RESULTS: dict[str, Any] = {}
VERDICTS: list[str] = []


def section(title: str) -> None:
    """Print a section header with the current load average."""
    print(f"\n=== {title}  (load avg {C.load_average()}) ===", flush=True)


def verdict(name: str, ok: bool, detail: str) -> None:
    """Record and print a PASS/FAIL line."""
    line = f"{'PASS' if ok else 'FAIL'}  {name}: {detail}"
    VERDICTS.append(line)
    print(line, flush=True)


# ---------------------------------------------------------------------------
# 1. RHS
# ---------------------------------------------------------------------------


def _loop_factory(fun):
    """A compiled loop of n calls of an old-signature RHS (17 positional args)."""

    @njit
    def loop(
        n, x, closed, dx, aux, sc, phi, dphi, ddphi, w, Phi, B, Cm, lam4, es, ec, pp, wk
    ):
        s = 0.0
        for _ in range(n):
            x[0] += 1e-13  # defeat hoisting
            fun(
                x,
                closed,
                dx,
                aux,
                sc,
                phi,
                dphi,
                ddphi,
                w,
                Phi,
                B,
                Cm,
                lam4,
                es,
                ec,
                pp,
                wk,
            )
            s += dx[0]
        return s

    return loop


@njit
def _loop_packed(n, x, mode, dx, aux, model, wk):
    """A compiled loop of n calls of the refactored RHS (one packed model)."""
    s = 0.0
    for _ in range(n):
        x[0] += 1e-13  # defeat hoisting
        deriv(x, mode, dx, aux, model, wk)
        s += dx[0]
    return s


def bench_rhs() -> None:
    """One RHS evaluation: compiled now, before the refactor (#9) and first
    version (#5), against NumPy, side by side in one run."""
    section("RHS evaluation (SSHI pair, random states; best of 5)")
    loop_v1 = _loop_factory(deriv_v1)
    loop_v0 = _loop_factory(deriv_v0)
    rng = np.random.default_rng(0)
    rows = []
    for n_modes, nq in ((8, None), (10, None), (10, 60)):
        sysm = FlagSystem(C.flag_with(nq, n_modes), C.pairs("sshi", 4.0))
        b = sysm.basis
        x = 0.1 * rng.standard_normal(sysm.n_state)
        nqq = b.w.size
        common = old_kernel_arrays(sysm)
        cl = np.zeros(1, np.bool_)
        w_new = make_work(n_modes, nqq, 1, b.end_slopes.shape[0])
        w_old = np.zeros((9 + 4 * n_modes + 2, max(nqq, 4 * n_modes + 3)))
        times: dict[str, float] = {}
        reps = 2000
        packed = (
            x.copy(),
            np.zeros(1, np.int64),
            np.zeros(sysm.n_state),
            np.zeros(6),  # (g, ġ, Δθ, Θ̇, Θ̈, Θ) of the one pair: deriv writes all six
            sysm.kernel_model(),
            w_new,
        )
        runs = {
            "numba": lambda a=packed, r=reps: _loop_packed(r, *a),
        }
        for name, loop, wk in (
            ("numba_v1", loop_v1, w_new.copy()),
            ("numba_v0", loop_v0, w_old),
        ):
            args = (x.copy(), cl, np.zeros(sysm.n_state), np.zeros(3), *common, wk)
            runs[name] = lambda a=args, lp=loop, r=reps: lp(r, *a)
        for fn in runs.values():  # compile and warm up
            fn()
        # interleaved rounds, best of each: no kernel gets a warmer machine
        for _ in range(3):
            for name, fn in runs.items():
                t = C.best_of(fn) / reps
                times[name] = min(times.get(name, np.inf), t)
        times["numpy"] = (
            C.best_of(lambda s=sysm, xx=x: [s.rhs(0.0, xx) for _ in range(50)]) / 50
        )
        errs = []
        for _ in range(20):
            xr = 0.2 * rng.standard_normal(sysm.n_state)
            ref = sysm.rhs(0.0, xr)
            got, _aux = sysm.compiled_rhs(xr)
            errs.append(np.max(np.abs(got - ref)) / np.max(np.abs(ref)))
        fl = C.rhs_flops(n_modes, nqq)
        row = {
            "n_modes": n_modes,
            "n_quad": nqq,
            "numba_us": times["numba"] * 1e6,
            "numba_v0_us": times["numba_v0"] * 1e6,
            "numba_v1_us": times["numba_v1"] * 1e6,
            "numpy_us": times["numpy"] * 1e6,
            "max_rel_diff": float(max(errs)),
            "flops": fl,
            "gflops": fl / times["numba"] / 1e9,
        }
        rows.append(row)
        print(
            f"N={n_modes:2d} n_q={nqq:3d}: numba {row['numba_us']:6.2f} us "
            f"(before the refactor {row['numba_v1_us']:6.2f} us, "
            f"ratio now/before {row['numba_us'] / row['numba_v1_us']:.3f}; "
            f"first kernel {row['numba_v0_us']:6.2f} us, x{row['numba_v0_us'] / row['numba_us']:.2f})"
            f"  numpy {row['numpy_us']:7.1f} us (x{row['numpy_us'] / row['numba_us']:.0f})"
            f"  |numba-numpy|/|rhs| {row['max_rel_diff']:.1e}"
            f"  {fl / 1e3:.0f} kflop -> {row['gflops']:.1f} GFlop/s",
            flush=True,
        )
    RESULTS["rhs"] = rows


# ---------------------------------------------------------------------------
# 2. One limit-cycle point
# ---------------------------------------------------------------------------

POINT_BETA = {"standard": 0.9, "sshi": 4.0}


def bench_point(tuned: dict[str, SolverOptions], nq_tuned: int) -> None:
    """One point from scratch, default and tuned options; error vs reference."""
    section("One limit-cycle point from scratch (s/point; eta error vs reference)")
    rows = []
    for n_modes in (8, 10):
        for kind in C.KINDS:
            beta = POINT_BETA[kind]
            prs = C.pairs(kind, beta)
            ref = limit_cycle(C.flag_with(120, n_modes), prs, C.REFERENCE_OPTIONS)
            for label, flag, opts in (
                ("default", C.flag_with(None, n_modes), SolverOptions()),
                ("tuned", C.flag_with(nq_tuned, n_modes), tuned[kind]),
            ):
                limit_cycle(flag, prs, SolverOptions(t_max=1.0, t_min=0.5))  # compile
                t0 = time.perf_counter()
                lc = limit_cycle(flag, prs, opts)
                el = time.perf_counter() - t0
                err = abs(lc.efficiency - ref.efficiency) / ref.efficiency
                erra = abs(lc.amplitude - ref.amplitude) / ref.amplitude
                row = {
                    "n_modes": n_modes,
                    "kind": kind,
                    "beta": beta,
                    "options": label,
                    "dt": lc.solution.options.dt,
                    "n_quad": flag.quad_nodes,
                    "seconds": el,
                    "t_end": lc.t_end,
                    "eta_err": err,
                    "amp_err": erra,
                    "status": lc.status.name,
                }
                rows.append(row)
                dt_txt = f"{opts.dt:g}" if opts.dt is not None else "auto"
                print(
                    f"N={n_modes:2d} {kind:8s} beta={beta:4.1f} {label:7s} dt={dt_txt:<6}"
                    f" n_q={flag.quad_nodes:3d}: {el:6.2f} s (t_end {lc.t_end:6.1f})"
                    f"  eta err {err:.1e}  A err {erra:.1e}  {lc.status.name}",
                    flush=True,
                )
    RESULTS["point"] = rows


# ---------------------------------------------------------------------------
# 3. Levers
# ---------------------------------------------------------------------------


def _probe(
    kind: str, opts: SolverOptions, nq: int | None, ref: dict, idx: list[int]
) -> tuple[float, float]:
    """Max η error and mean s/point over probe points solved from scratch."""
    chains = [C.Chain(kind, (C.BETAS[i],), opts, nq, continuation=False) for i in idx]
    res, _ = C.run_chains(chains, 1)
    pts = [r[0] for r in res]
    return max(C.eta_errors(kind, pts, ref)), float(np.mean([p["cpu"] for p in pts]))


def bench_levers(ref: dict, quick: bool) -> dict[str, SolverOptions]:
    """Time step, quadrature nodes and saturation tolerance: error vs time."""
    idx = [0, 12, 24] if quick else [0, 6, 12, 18, 24]
    section(
        f"Levers on {len(idx)} Fig. 2 points per circuit, from scratch "
        "(max eta error / mean s per point)"
    )
    out: dict[str, Any] = {"probe_betas": [C.BETAS[i] for i in idx]}
    chosen: dict[str, SolverOptions] = {}
    lam_n = float(FlagSystem(C.FLAG).basis.lam[-1])
    omega_n = lam_n**2 / (C.FLAG.u_star * math.sqrt(1.0 + C.FLAG.added_mass))
    dt_stab = 2.8 / omega_n
    print(f"RK4 stability limit 2.8/omega_N = {dt_stab:.4f} (omega_N = {omega_n:.1f})")
    out["dt_stability"] = dt_stab
    dts = (0.04, 0.03, 0.02, 0.015, 0.0125, 0.01, 0.008, 0.0065)
    for kind in C.KINDS:
        rows = []
        for dt in dts:
            e, s = _probe(kind, SolverOptions(dt=dt), 60, ref, idx)
            rows.append({"dt": dt, "max_eta_err": e, "cpu_per_point": s})
            print(
                f"dt     {kind:8s} dt={dt:<7g} n_q=60 : err {e:.1e}  {s:5.2f} CPU s/pt",
                flush=True,
            )
        out[f"dt_{kind}"] = rows
        # largest dt within 0.7 of the error budget on the probes (margin for
        # the points between them) and within 0.75 of the RK4 stability limit
        # 2.8/ω_N, ω_N = λ_N²/(U*√(1+𝓜)) (docs/model.md §6.2)
        ok = [
            r["dt"]
            for r in rows
            if r["max_eta_err"] <= 0.7 * C.ETA_TOL and r["dt"] <= 0.75 * dt_stab
        ]
        chosen[kind] = SolverOptions(dt=max(ok) if ok else min(dts))
        print(f"  -> chosen dt for {kind}: {chosen[kind].dt}", flush=True)
    for nq in (40, 50, 60, 80, 120):
        es, ss = [], []
        for kind in C.KINDS:
            e, s = _probe(kind, chosen[kind], nq, ref, idx)
            es.append(e)
            ss.append(s)
        out.setdefault("n_quad", []).append(
            {"n_quad": nq, "max_eta_err": max(es), "cpu_per_point": float(np.mean(ss))}
        )
        print(
            f"n_quad n_q={nq:3d} (chosen dt): err {max(es):.1e}  {np.mean(ss):5.2f} CPU s/pt",
            flush=True,
        )
    for tol in (1e-4, 3e-5, 1e-5, 1e-6):
        es, ss = [], []
        for kind in C.KINDS:
            o = SolverOptions(dt=chosen[kind].dt, saturation_tol=tol)
            e, s = _probe(kind, o, 60, ref, idx)
            es.append(e)
            ss.append(s)
        out.setdefault("saturation_tol", []).append(
            {
                "saturation_tol": tol,
                "max_eta_err": max(es),
                "cpu_per_point": float(np.mean(ss)),
            }
        )
        print(
            f"sat    tol={tol:<7g} (chosen dt, n_q=60): err {max(es):.1e}  "
            f"{np.mean(ss):5.2f} CPU s/pt",
            flush=True,
        )
    RESULTS["levers"] = out
    return chosen


# ---------------------------------------------------------------------------
# 4. Fig. 2 sweep, workers, baseline
# ---------------------------------------------------------------------------


def fig2_chains(
    opts: dict[str, SolverOptions],
    nq: int | None,
    length: int,
    continuation: bool = True,
) -> list[C.Chain]:
    """The 50 Fig. 2 points as chains of at most ``length``."""
    out = []
    for kind in C.KINDS:
        out += C.split(
            kind,
            C.BETAS,
            length,
            options=opts[kind],
            n_quad=nq,
            continuation=continuation,
        )
    return out


def _report_sweep(
    label: str, chains: list[C.Chain], res: list, wall: float, ref: dict
) -> dict[str, Any]:
    errs, n, steps, cpu = [], 0, 0.0, 0.0
    for ch, r in zip(chains, res, strict=True):
        errs += C.eta_errors(ch.kind, r, ref)
        n += len(r)
        steps += sum(p["n_steps"] for p in r)
        cpu += sum(p["cpu"] for p in r)
    row = {
        "label": label,
        "points": n,
        "wall": wall,
        "cpu": cpu,
        "max_eta_err": max(errs),
        "s_per_point": wall / n,
        "steps_per_point": steps / n,
    }
    print(
        f"{label:52s}: {n:2d} pts {wall:6.1f} s wall, {cpu:6.1f} s CPU ({cpu / n:5.2f} "
        f"CPU s/pt, {steps / n:6.0f} steps/pt)  max eta err {max(errs):.1e}",
        flush=True,
    )
    return row


def bench_fig2(
    ref: dict, tuned: dict[str, SolverOptions], nq: int, quick: bool
) -> dict:
    """Fig. 2 sweep: lever by lever, then 1 vs 2 workers, then the baseline."""
    section("Fig. 2 sweep: 2 x 25 beta, N = 10 (levers cumulative)")
    rows = []
    # L0 is the package's *first* defaults (dt = 0.01, n_quad = 12 N = 120);
    # the current defaults (automatic dt, n_quad = 6 N) are L5 below.
    default = {k: SolverOptions(dt=0.01) for k in C.KINDS}
    if not quick:
        ch = fig2_chains(default, 120, 25, continuation=False)
        res, wall = C.run_chains(ch, 1)
        rows.append(
            _report_sweep(
                "L0 defaults, each point from scratch, 1 core", ch, res, wall, ref
            )
        )
    ch = fig2_chains(default, 120, 25)
    res, wall = C.run_chains(ch, 1)
    rows.append(
        _report_sweep("L1 + continuation (x0 = neighbour's x_end)", ch, res, wall, ref)
    )
    ch = fig2_chains(default, nq, 25)
    res, wall = C.run_chains(ch, 1)
    rows.append(_report_sweep(f"L2 + n_quad = {nq}", ch, res, wall, ref))
    ch = fig2_chains(tuned, nq, 25)
    res, wall = C.run_chains(ch, 1)
    rows.append(
        _report_sweep(
            f"L3 + dt by accuracy (std {tuned['standard'].dt}, SSHI {tuned['sshi'].dt})",
            ch,
            res,
            wall,
            ref,
        )
    )
    # workers: the same work on 1 and 2 processes (chains of 13: 4 chains)
    C.warm_pool(2)
    ch = fig2_chains(tuned, nq, 13)
    res1, wall1 = C.run_chains(ch, 1)
    r1 = _report_sweep("L4 chains of 13, 1 worker", ch, res1, wall1, ref)
    res2, wall2 = C.run_chains(ch, 2)
    r2 = _report_sweep("L4 chains of 13, 2 workers (processes)", ch, res2, wall2, ref)
    rows += [r1, r2]
    # L5: the package's own sweep engine with its *default* options (automatic
    # dt, default n_quad, default chains with continuation): what a user gets.
    e1 = _engine_sweep(1, ref)
    e2 = _engine_sweep(2, ref)
    rows += [e1, e2]
    RESULTS["fig2"] = rows
    wall1, wall2 = e1["wall"], e2["wall"]
    verdict(
        "Fig. 2 sweep (50 points) <= 20 s wall on 2 cores (piezoflag.sweep, defaults)",
        wall2 <= 20.0,
        f"{wall2:.1f} s, max eta err {e2['max_eta_err']:.1e}",
    )
    speed = wall1 / wall2
    control = C.available_parallelism()
    print(
        f"control: 2 processes vs 1 on a pure-Python busy loop: x{control:.2f} "
        "(≈2 on an idle 2-core machine)",
        flush=True,
    )
    RESULTS["parallelism_control"] = control
    verdict(
        "2 workers >= 1.7x the throughput of 1",
        speed >= 1.7,
        f"x{speed:.2f} (machine control x{control:.2f}: "
        f"{'idle' if control > 1.8 else 'other jobs hold the cores, not conclusive'})",
    )
    RESULTS["workers_speedup"] = speed
    return {
        "wall_2": wall2,
        "wall_1": wall1,
        "best": e2,
        "err": max(e1["max_eta_err"], e2["max_eta_err"]),
    }


def _engine_sweep(workers: int, ref: dict) -> dict[str, Any]:
    """The 50 Fig. 2 points through ``piezoflag.sweep`` with default options."""
    from piezoflag.sweeps.run import sweep

    t0 = time.perf_counter()
    errs: list[float] = []
    n = 0
    for kind in C.KINDS:
        ds = sweep(
            (C.flag_with(), C.pairs(kind, 1.0), SolverOptions()),
            beta=list(C.BETAS),
            workers=workers,
            progress=False,
        )
        pts = [
            {"beta": float(b), "eta": float(e)}
            for b, e in zip(ds.beta.values, ds.efficiency.values, strict=True)
        ]
        errs += C.eta_errors(kind, pts, ref)
        n += len(pts)
    wall = time.perf_counter() - t0
    label = f"L5 piezoflag.sweep, default options, {workers} worker(s)"
    print(
        f"{label:52s}: {n:2d} pts {wall:6.1f} s wall  max eta err {max(errs):.1e}",
        flush=True,
    )
    return {
        "label": label,
        "points": n,
        "wall": wall,
        "max_eta_err": max(errs),
        "s_per_point": wall / n,
    }


# ---------------------------------------------------------------------------
# 5. Start-up and memory (fresh subprocesses)
# ---------------------------------------------------------------------------

STARTUP = """
import time; t0 = time.perf_counter()
import piezoflag
from piezoflag.analysis.limit_cycle import limit_cycle
from piezoflag.params.flag import FlagParams
from piezoflag.circuits.electrode import ElectrodePair
from piezoflag.circuits.sshi import SSHICircuit
from piezoflag.params.options import SolverOptions
t1 = time.perf_counter()
limit_cycle(FlagParams(u_star=14.5, m_star=0.67, h_star=0.3, n_modes=10),
            [ElectrodePair(circuit=SSHICircuit(alpha=0.065, beta=4.0))],
            SolverOptions(t_max=1.0, t_min=0.5))
t2 = time.perf_counter()
print(t1 - t0, t2 - t1)
"""


def _subprocess(code: str, env: dict[str, str]) -> tuple[float, str]:
    t0 = time.perf_counter()
    out = subprocess.run(
        [sys.executable, "-c", code],
        env=env,
        capture_output=True,
        text=True,
        check=True,
    )
    return time.perf_counter() - t0, out.stdout.strip()


def bench_startup() -> None:
    """First-call latency with an empty numba cache, and with a warm one."""
    section("Start-up latency (fresh interpreter: import + first SSHI simulate)")
    with tempfile.TemporaryDirectory() as d:
        env = dict(os.environ, NUMBA_CACHE_DIR=d)
        cold, out_c = _subprocess(STARTUP, env)
        warm, out_w = _subprocess(STARTUP, env)
    ic, sc = (float(v) for v in out_c.split())
    iw, sw = (float(v) for v in out_w.split())
    print(
        f"cold (empty NUMBA_CACHE_DIR): {cold:5.2f} s wall (import {ic:.2f} s, "
        f"first run incl. compilation {sc:.2f} s)"
    )
    print(
        f"warm (cache filled)         : {warm:5.2f} s wall (import {iw:.2f} s, "
        f"first run {sw:.2f} s)",
        flush=True,
    )
    RESULTS["startup"] = {
        "cold": cold,
        "cold_import": ic,
        "cold_run": sc,
        "warm": warm,
        "warm_import": iw,
        "warm_run": sw,
    }
    verdict(
        "warm start-up <= 3 s",
        warm <= 3.0,
        f"{warm:.2f} s (import piezoflag {iw:.2f} s, first simulate {sw:.2f} s)",
    )


def bench_rss() -> None:
    """Peak RSS of a 1000-point sweep in a fresh subprocess."""
    section(
        "Peak RSS of a 1000-point sweep (N = 4, dt = 0.02, continuation, 1 process)"
    )
    here = str(Path(__file__).resolve().parent)
    code = f"""
import resource, sys, time
sys.path.insert(0, {here!r})
import numpy as np
import _common as C
from piezoflag.analysis.limit_cycle import limit_cycle
from piezoflag.params.options import SolverOptions
def hwm():
    for line in open("/proc/self/status"):
        if line.startswith("VmHWM:"):
            return float(line.split()[1]) / 1024
    return float("nan")
flag = C.flag_with(48, 4)
opts = SolverOptions(dt=0.02, t_max=300.0, t_min=10.0, saturation_tol=1e-4)
betas = np.geomspace(0.1, 30.0, 1000)
h0 = hwm()
t0 = time.perf_counter(); x0 = None; etas = []
for b in betas:
    lc = limit_cycle(flag, C.pairs("sshi", float(b)), opts, x0)
    x0 = lc.solution.x_end
    etas.append(lc.efficiency)
t1 = time.perf_counter()
ru = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
print(h0, hwm(), ru, t1 - t0, int(np.isfinite(etas).sum()))
"""
    # Launched from a small shell, not forked from this (large) process: Linux
    # keeps ru_maxrss across fork + exec, so getrusage in a child forked from a
    # 400 MB parent reports >= 400 MB. VmHWM (/proc) is per address space.
    out = subprocess.run(
        ["/bin/sh", "-c", f'exec "{sys.executable}" -c "$0"', code],
        capture_output=True,
        text=True,
        check=True,
        env=dict(os.environ),
    ).stdout.strip()
    h0, h1, ru, secs, nfin = out.split()
    r1f = float(h1)
    print(
        f"peak RSS (VmHWM) {r1f:.0f} MB (after imports {float(h0):.0f} MB; "
        f"getrusage ru_maxrss {float(ru):.0f} MB); 1000 points in {float(secs):.1f} s; "
        f"{nfin} finite eta",
        flush=True,
    )
    RESULTS["rss"] = {
        "peak_mb": r1f,
        "after_import_mb": float(h0),
        "ru_maxrss_mb": float(ru),
        "seconds": float(secs),
    }
    verdict("1000-point sweep < 300 MB RSS", r1f < 300.0, f"{r1f:.0f} MB")


# ---------------------------------------------------------------------------
# 6. Flop-rate estimate
# ---------------------------------------------------------------------------


def flop_estimate() -> None:
    """Flops per RHS x RHS evaluations per point vs measured seconds per point."""
    section("Flop estimate: flops/RHS x evaluations/point vs measured s/point")
    for row in RESULTS.get("point", []):
        nq = row["n_quad"]
        fl = C.rhs_flops(row["n_modes"], nq)
        evals = 4 * row["t_end"] / row["dt"]  # RK4, FSAL-like reuse of k1
        pred = fl * evals
        gf = pred / row["seconds"] / 1e9
        print(
            f"N={row['n_modes']:2d} {row['kind']:8s} {row['options']:7s}: "
            f"{fl / 1e3:5.0f} kflop x {evals / 1e3:6.1f} k evals = {pred / 1e9:5.2f} Gflop "
            f"in {row['seconds']:5.2f} s -> {gf:4.1f} GFlop/s",
            flush=True,
        )
