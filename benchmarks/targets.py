"""Whole-process targets of issue #13 (items 3 and 4), in fresh subprocesses.

* ``piezoflag run --json`` (defaults: standard load β = 0.9, N = 10) as a whole
  process, warm (the numba cache filled by one run before): best of 5 wall
  times, target ≤ 0.5 s; its peak RSS (GNU ``time``'s maximum resident set of
  the process, a fresh ``exec``: nothing inherited from this benchmark's
  large process), target ≤ 130 MB; its η beside the time (against the
  reference run with ``--dt 0.005 --saturation-tol 3e-7``);
* ``import piezoflag`` against ``import numpy, numba``: the import statement
  timed inside fresh interpreters, best of 5 each, interleaved; target ≤ 1.5×;
* ``piezoflag reproduce --out TMP --no-beyond --workers 2`` at full
  resolution (no ``--quick``: every figure of the paper at the resolution of
  ``piezoflag.paper``), target ≤ 60 s on 2 cores; the claims' verdicts are
  printed beside the time (``claims.json``).
"""

# ruff: noqa: E501

from __future__ import annotations

import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import _common as C
from startup import _ensure_compiled, _env

BIN = Path(sys.executable).parent
PIEZOFLAG = str(BIN / "piezoflag")
GNU_TIME = shutil.which("time", path="/usr/bin:/bin")


def _run(
    cmd: list[str], timeout: float = 600.0, extra: dict[str, str] | None = None
) -> tuple[float, subprocess.CompletedProcess[str]]:
    """Run ``cmd`` in the children's environment of :func:`startup._env`: the
    ``.pyc`` caches on, as a warm start of a normal install reads them (this
    machine sets ``PYTHONDONTWRITEBYTECODE=1``, under which the editable
    install's ~70 modules would be compiled from source in every process,
    0.06–0.12 s: the final run of 2026-12-22 12:01 measured that, 0.52 s)."""
    t0 = time.perf_counter()
    env = _env()[0] | (extra or {})
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=env)
    return time.perf_counter() - t0, p


def _best_wall(cmd: list[str], repeats: int, extra: dict[str, str] | None) -> float:
    return min(_run(cmd, extra=extra)[0] for _ in range(repeats))


def _eta(stdout: str) -> float:
    try:
        return float(json.loads(stdout)["efficiency"])
    except (ValueError, KeyError, TypeError):
        return math.nan


def bench_run_json(verdict: Any, repeats: int = 5) -> dict[str, Any]:
    """``piezoflag run --json``: warm wall time (best of ``repeats``), peak RSS,
    on the ahead-of-time loop (``piezoflag compile`` first unless its module is
    fresh: docs/speed.md §4), with the JIT's (``PIEZOFLAG_AOT=0``) beside."""
    env, pyc_note = _env()
    aot = _ensure_compiled(env)
    print(
        f"  ahead-of-time loop: {aot.get('status_before')} before this section; {pyc_note}",
        flush=True,
    )
    warm_up, p = _run([PIEZOFLAG, "run", "--json"])  # fills the numba cache
    if p.returncode != 0:
        verdict(
            "piezoflag run --json <= 0.5 s warm",
            False,
            f"exit {p.returncode}: {p.stderr.strip()[-200:]}",
        )
        return {"error": p.stderr[-2000:]}
    times = []
    for _ in range(repeats):
        t, p = _run([PIEZOFLAG, "run", "--json"])
        times.append(t)
    eta = _eta(p.stdout)
    _t, pref = _run(
        [PIEZOFLAG, "run", "--json", "--dt", "0.005", "--saturation-tol", "3e-7"]
    )
    eta_ref = _eta(pref.stdout)
    err = abs(eta / eta_ref - 1.0) if eta_ref else math.nan
    rss = math.nan
    if GNU_TIME:
        _t, pr = _run([GNU_TIME, "-f", "MAXRSS_KB %M", PIEZOFLAG, "run", "--json"])
        for line in pr.stderr.splitlines():
            if line.startswith("MAXRSS_KB"):
                rss = float(line.split()[1]) / 1024.0
    best = min(times)
    jit = {"PIEZOFLAG_AOT": "0"}
    _run([PIEZOFLAG, "run", "--json"], extra=jit)
    jit_best = _best_wall([PIEZOFLAG, "run", "--json"], repeats, jit)
    jit_rss = math.nan
    if GNU_TIME:
        _t, pj = _run(
            [GNU_TIME, "-f", "MAXRSS_KB %M", PIEZOFLAG, "run", "--json"], extra=jit
        )
        for line in pj.stderr.splitlines():
            if line.startswith("MAXRSS_KB"):
                jit_rss = float(line.split()[1]) / 1024.0
    out = {
        "aot": aot,
        "bytecode": pyc_note,
        "jit_best_wall": jit_best,
        "jit_peak_rss_mb": jit_rss,
        "first_wall": warm_up,
        "walls": times,
        "best_wall": best,
        "eta": eta,
        "eta_ref_dt_0.005": eta_ref,
        "eta_err": err,
        "peak_rss_mb": rss,
        "rss_method": "GNU time %M (max RSS of the exec'd process)"
        if GNU_TIME
        else "n/a",
        "load": C.load_average(),
    }
    print(
        f"  piezoflag run --json: best {best:.2f} s of {repeats} warm runs "
        f"({', '.join(f'{t:.2f}' for t in times)}; first {warm_up:.2f} s), eta {eta:.5f} "
        f"(err {err:.1e} vs dt 0.005), peak RSS {rss:.0f} MB  (load {out['load']}); "
        f"the JIT (PIEZOFLAG_AOT=0): {jit_best:.2f} s, {jit_rss:.0f} MB",
        flush=True,
    )
    verdict(
        "piezoflag run --json <= 0.5 s warm (whole process)",
        best <= 0.5,
        f"{best:.2f} s, eta err {err:.1e}",
    )
    verdict("piezoflag run --json peak RSS <= 130 MB", rss <= 130.0, f"{rss:.0f} MB")
    return out


IMPORT_CODE = "import time; t0 = time.perf_counter(); import {mods}; print(time.perf_counter() - t0)"


def bench_import(verdict: Any, repeats: int = 5) -> dict[str, Any]:
    """``import piezoflag`` vs ``import numpy, numba``, fresh interpreters."""
    res: dict[str, list[float]] = {"piezoflag": [], "numpy, numba": []}
    for _ in range(repeats):  # interleaved: no side gets a quieter machine
        for mods in res:
            _t, p = _run([sys.executable, "-c", IMPORT_CODE.format(mods=mods)])
            res[mods].append(float(p.stdout.strip()))
    a, b = min(res["piezoflag"]), min(res["numpy, numba"])
    out = {
        "import_piezoflag": res["piezoflag"],
        "import_numpy_numba": res["numpy, numba"],
        "best_piezoflag": a,
        "best_numpy_numba": b,
        "ratio": a / b,
        "load": C.load_average(),
    }
    print(
        f"  import piezoflag {a:.3f} s, import numpy, numba {b:.3f} s (best of {repeats}): "
        f"x{a / b:.2f}  (load {out['load']})",
        flush=True,
    )
    verdict(
        "import piezoflag <= 1.5x import numpy, numba",
        a / b <= 1.5,
        f"x{a / b:.2f} ({a:.2f} s vs {b:.2f} s)",
    )
    return out


def bench_reproduce(verdict: Any, timeout: float = 900.0) -> dict[str, Any]:
    """``piezoflag reproduce`` at full resolution, 2 workers, as a subprocess."""
    with tempfile.TemporaryDirectory(prefix="pf_bench_repro_") as d:
        cmd = [
            PIEZOFLAG,
            "reproduce",
            "--out",
            d,
            "--no-beyond",
            "--workers",
            "2",
            "--quiet",
        ]
        c0 = os.times()
        try:
            wall, p = _run(cmd, timeout)
        except subprocess.TimeoutExpired:
            verdict(
                "piezoflag reproduce (full resolution) <= 60 s on 2 cores",
                False,
                f"timed out after {timeout:.0f} s",
            )
            return {"timeout": timeout}
        claims: dict[str, Any] = {}
        cj = Path(d) / "claims.json"
        if cj.exists():
            claims = json.loads(cj.read_text())
    c1 = os.times()
    # CPU s of the command and its workers (all reaped when it returns): on
    # a shared machine the wall time is not the command's own, CPU s / 2 is
    # the 2-core wall it would take alone with perfect balance (a lower bound)
    cpu = (c1.children_user - c0.children_user) + (
        c1.children_system - c0.children_system
    )
    verdicts = _claim_verdicts(claims)
    out = {
        "command": " ".join(cmd[1:]),
        "wall": wall,
        "cpu": cpu,
        "projected_2core_wall": cpu / 2.0,
        "returncode": p.returncode,
        "claims": verdicts,
        "figure_seconds": claims.get("seconds"),
        "load": C.load_average(),
        "stderr_tail": p.stderr[-1500:],
    }
    summary = (
        ", ".join(f"{k} {v}" for k, v in sorted(verdicts.items())) or "no claims.json"
    )
    print(
        f"  reproduce: {wall:.1f} s wall, {cpu:.1f} CPU s (/2 = {cpu / 2:.1f} s), exit {p.returncode}; claims: {summary}  (load {out['load']})",
        flush=True,
    )
    verdict(
        "piezoflag reproduce (full resolution) <= 60 s on 2 cores",
        wall <= 60.0 and p.returncode == 0,
        f"{wall:.1f} s ({cpu:.1f} CPU s), exit {p.returncode}, claims {summary}",
    )
    return out


def _claim_verdicts(claims: Any) -> dict[str, int]:
    """Count of each claim verdict in ``claims.json`` (whatever its nesting)."""
    counts: dict[str, int] = {}
    items = claims.get("claims", claims) if isinstance(claims, dict) else claims
    seq = (
        items.values()
        if isinstance(items, dict)
        else items
        if isinstance(items, list)
        else []
    )
    for c in seq:
        if isinstance(c, dict):
            v = c.get("verdict", c.get("status"))
            if isinstance(v, str):
                counts[v] = counts.get(v, 0) + 1
    return counts
