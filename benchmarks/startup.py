"""Start-up of ``piezoflag``: where a warm ``piezoflag run --json`` spends its time.

Issue #13, item 4: ``piezoflag run --json`` as a whole process in ≤ 0.5 s warm
with a peak RSS ≤ 130 MB, and ``import piezoflag`` within 1.5× of
``import numpy, numba``. Each case below is a fresh interpreter (the numba
cache and the ``.pyc`` files filled by one warm-up run first), timed from
outside (wall clock, and the child's own user + system CPU time and peak
resident set from ``wait4``), best of ``--repeats``, the cases interleaved
round by round so that they share the machine's load (printed beside them):

============== ==============================================================
python         ``python -c pass``: the interpreter and ``site``
numpy_numba    ``import numpy, numba``: the reference of the import target
numba_floor    one trivial cached ``@njit`` function loaded and called: the
               least any program that calls a cached numba kernel pays (the
               numba target initialises on the first call, and imports
               ``scipy.linalg`` for its BLAS bindings)
import         ``import piezoflag``
run_json_jit   ``piezoflag run --json`` (the console script) on the JIT
               (``PIEZOFLAG_AOT=0``)
run_json       ``piezoflag run --json`` on the loop compiled ahead of time
               (``piezoflag compile``, run first if the module is not fresh;
               its build is not timed)
============== ==============================================================

A last child runs ``run --json`` in-process (as ``run_json``) and reports its
stages (``time.process_time``), the heavy modules it loaded, whether it
imported numba and, if it did, the numba dispatchers it called with their
cache hits and misses (a miss is a recompilation). The stdout of every
``run --json`` repeat, JIT and ahead of time, is hashed: they must agree
(``identical``), and with ``--reference FILE`` agree with FILE bit for bit.

Run ``python benchmarks/startup.py`` (``--repeats 5``, ``--json OUT``);
:func:`main` returns the numbers as a dict for the benchmark suite.
"""

# Report lines are long f-strings; wrapping them hurts more than it helps.
# ruff: noqa: E501

from __future__ import annotations

import argparse
import json
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import textwrap
from pathlib import Path
from typing import Any

#: Targets of issue #13, item 4.
TARGET_RUN_WALL_S = 0.5
TARGET_RUN_RSS_MB = 130.0
TARGET_IMPORT_RATIO = 1.5

#: Modules the ``run`` path must not load (the lazy imports guard them).
HEAVY = (
    "xarray",
    "zarr",
    "dask",
    "distributed",
    "matplotlib",
    "rich",
    "netCDF4",
    "h5netcdf",
    "scipy.optimize",
    "scipy.integrate",
    "scipy.interpolate",
    "scipy.linalg",
    "numba",
)

_FLOOR_MODULE = """\
import numba


@numba.njit(cache=True)
def f(x):
    return x + 1.0
"""

#: The in-process breakdown of one ``run --json`` (a child of its own).
_BREAKDOWN = textwrap.dedent(
    """\
    import contextlib, io, json, sys, time
    t0 = time.process_time()
    stages = {}
    def lap(name):
        global t0
        t = time.process_time()
        stages[name] = t - t0
        t0 = t
    import numpy
    lap("import numpy")
    import piezoflag
    lap("import piezoflag (own modules)")
    from piezoflag.cli import build_parser
    argv = ["run", "--json"]
    try:
        parser = build_parser(argv)
    except TypeError:  # an older piezoflag: its parser registers every command
        parser = build_parser()
    args = parser.parse_args(argv)
    lap("CLI parser (run only)")
    with contextlib.redirect_stdout(io.StringIO()):
        code = args.func(args)
    lap("run: system, loop (ahead of time, or JIT load), integration, analysis")
    used = []
    if "numba" in sys.modules:
        from numba.core.dispatcher import Dispatcher
        import gc
        for d in gc.get_objects():
            if isinstance(d, Dispatcher) and (d.stats.cache_hits or d.stats.cache_misses):
                used.append({
                    "function": d.py_func.__module__ + "." + d.py_func.__qualname__,
                    "cache_hits": sum(d.stats.cache_hits.values()),
                    "cache_misses": sum(d.stats.cache_misses.values()),
                })
    heavy = [m for m in HEAVY if m in sys.modules]
    print(json.dumps({"stages_cpu_s": stages, "exit_code": code,
                      "numba_imported": "numba" in sys.modules,
                      "dispatchers_called": used, "heavy_modules_loaded": heavy,
                      "modules_loaded": len(sys.modules)}))
    """
)


def _env() -> tuple[dict[str, str], str]:
    """The children's environment: ``.pyc`` files on (a warm start reads them)."""
    env = dict(os.environ)
    note = "pyc caches used"
    if env.pop("PYTHONDONTWRITEBYTECODE", None):
        note = "pyc caches used (PYTHONDONTWRITEBYTECODE dropped for the children)"
    return env, note


#: Runs every case and reports each sample as one JSON line. It is a small
#: process of its own (no NumPy): a child's peak RSS (``wait4``'s
#: ``ru_maxrss``) counts the pages it shares with its parent before ``exec``,
#: so measuring from this benchmark's own (large) process would inflate it.
_LAUNCHER = textwrap.dedent(
    """\
    import hashlib, json, os, subprocess, sys, tempfile, time
    job = json.loads(sys.stdin.read())
    def measure(case):
        cmd, extra = case
        with tempfile.TemporaryFile() as out, tempfile.TemporaryFile() as err:
            t0 = time.perf_counter()
            proc = subprocess.Popen(cmd, stdout=out, stderr=err, env=dict(job["env"], **extra))
            _pid, status, usage = os.wait4(proc.pid, 0)
            wall = time.perf_counter() - t0
            proc.returncode = os.waitstatus_to_exitcode(status)
            out.seek(0)
            err.seek(0)
            stdout = out.read()
            stderr = err.read().decode(errors="replace")[-2000:]
        return {"wall_s": wall, "cpu_s": usage.ru_utime + usage.ru_stime,
                "rss_mb": usage.ru_maxrss / 1024.0, "returncode": proc.returncode,
                "sha256": hashlib.sha256(stdout).hexdigest(),
                "stdout": stdout.decode(errors="replace"), "stderr": stderr}
    for cmd in job["cmds"].values():  # warm-up: numba cache, .pyc files
        measure(cmd)
    for _ in range(job["repeats"]):
        for name, cmd in job["cmds"].items():
            sample = measure(cmd)
            sample["case"] = name
            print(json.dumps(sample), flush=True)
    """
)


def _commands(floor_dir: str) -> dict[str, tuple[list[str], dict[str, str]]]:
    """Each case's command line and the environment it adds."""
    py = sys.executable
    script = shutil.which("piezoflag", path=os.path.dirname(py))
    run = [script] if script else [py, "-m", "piezoflag"]
    floor = f"import sys; sys.path.insert(0, {floor_dir!r}); import floor_mod; floor_mod.f(1.0)"
    return {
        "python": ([py, "-c", "pass"], {}),
        "numpy_numba": ([py, "-c", "import numpy, numba"], {}),
        "numba_floor": ([py, "-c", floor], {}),
        "import": ([py, "-c", "import piezoflag"], {}),
        "run_json_jit": ([*run, "run", "--json"], {"PIEZOFLAG_AOT": "0"}),
        "run_json": ([*run, "run", "--json"], {}),
    }


def _ensure_compiled(env: dict[str, str]) -> dict[str, Any]:
    """``piezoflag compile`` unless the ahead-of-time module is fresh (not timed
    with the cases: it is the once-per-environment build)."""
    from piezoflag.integrate._compiled import aot

    state, _manifest = aot.status()
    report: dict[str, Any] = {"status_before": state, "directory": str(aot.cache_dir())}
    if state in ("missing", "stale"):
        r = subprocess.run(
            [sys.executable, "-m", "piezoflag", "compile", "--json"],
            env=env,
            capture_output=True,
            text=True,
            check=False,
        )
        report["compile"] = (
            json.loads(r.stdout) if r.returncode == 0 else {"error": r.stderr[-2000:]}
        )
    return report


def _summary(samples: list[dict[str, Any]]) -> dict[str, Any]:
    return {
        "wall_best_s": min(s["wall_s"] for s in samples),
        "cpu_best_s": min(s["cpu_s"] for s in samples),
        "rss_mb": min(s["rss_mb"] for s in samples),
        "walls_s": [round(s["wall_s"], 4) for s in samples],
        "cpus_s": [round(s["cpu_s"], 4) for s in samples],
        "returncodes": sorted({s["returncode"] for s in samples}),
    }


def _breakdown(env: dict[str, str]) -> dict[str, Any]:
    code = f"HEAVY = {HEAVY!r}\n" + _BREAKDOWN
    r = subprocess.run(
        [sys.executable, "-c", code],
        env=env,
        capture_output=True,
        text=True,
        check=False,
    )
    try:
        return dict(json.loads(r.stdout.strip().splitlines()[-1]))
    except (ValueError, IndexError):
        return {"error": r.stderr[-2000:]}


def main(repeats: int = 5, reference: str | None = None) -> dict[str, Any]:
    """Measure every case (best of ``repeats`` fresh processes); return a dict.

    ``reference``: a file holding the expected stdout of ``run --json``
    (compared byte for byte). The dict holds the cases, the ratios, the
    targets with ``pass``, the in-process breakdown and the machine's load.
    """
    from piezoflag import __version__

    env, pyc_note = _env()
    compiled = _ensure_compiled(env)
    with tempfile.TemporaryDirectory() as floor_dir:
        Path(floor_dir, "floor_mod.py").write_text(_FLOOR_MODULE, encoding="utf-8")
        cmds = _commands(floor_dir)
        load_before = os.getloadavg()
        job = json.dumps({"cmds": cmds, "env": env, "repeats": repeats})
        launched = subprocess.run(
            [sys.executable, "-S", "-c", _LAUNCHER],
            input=job,
            capture_output=True,
            text=True,
            check=True,
        )
        load_after = os.getloadavg()
    samples: dict[str, list[dict[str, Any]]] = {k: [] for k in cmds}
    for line in launched.stdout.splitlines():
        sample = json.loads(line)
        samples[sample["case"]].append(sample)
    cases = {k: _summary(v) for k, v in samples.items()}
    runs = samples["run_json"] + samples["run_json_jit"]
    digests = sorted({s["sha256"] for s in runs})
    run_out = samples["run_json"][-1]["stdout"]
    same_as_reference = None
    if reference is not None:
        same_as_reference = Path(reference).read_text(encoding="utf-8") == run_out
    run, imp, ref = cases["run_json"], cases["import"], cases["numpy_numba"]
    jit = cases["run_json_jit"]
    floor = cases["numba_floor"]
    ratios = {
        "import_over_numpy_numba_wall": imp["wall_best_s"] / ref["wall_best_s"],
        "import_over_numpy_numba_cpu": imp["cpu_best_s"] / ref["cpu_best_s"],
        "run_over_numba_floor_wall": run["wall_best_s"] / floor["wall_best_s"],
        "run_over_numba_floor_cpu": run["cpu_best_s"] / floor["cpu_best_s"],
        "run_over_run_jit_wall": run["wall_best_s"] / jit["wall_best_s"],
        "run_over_run_jit_cpu": run["cpu_best_s"] / jit["cpu_best_s"],
    }
    targets = [
        {
            "name": "run --json wall <= 0.5 s",
            "value": run["wall_best_s"],
            "target": TARGET_RUN_WALL_S,
            "pass": run["wall_best_s"] <= TARGET_RUN_WALL_S,
            "floor": floor["wall_best_s"],
        },
        {
            "name": "run --json peak RSS <= 130 MB",
            "value": run["rss_mb"],
            "target": TARGET_RUN_RSS_MB,
            "pass": run["rss_mb"] <= TARGET_RUN_RSS_MB,
            "floor": floor["rss_mb"],
        },
        {
            "name": "import piezoflag <= 1.5x import numpy, numba (wall)",
            "value": ratios["import_over_numpy_numba_wall"],
            "target": TARGET_IMPORT_RATIO,
            "pass": ratios["import_over_numpy_numba_wall"] <= TARGET_IMPORT_RATIO,
            "floor": 1.0,
        },
    ]
    return {
        "benchmark": "startup",
        "piezoflag_version": __version__,
        "python": platform.python_version(),
        "machine": f"{platform.machine()}, {os.cpu_count()} CPUs",
        "numba_cache_dir": os.environ.get("NUMBA_CACHE_DIR", "(source __pycache__)"),
        "pyc": pyc_note,
        "repeats": repeats,
        "aot": compiled,
        "load_average_before": load_before,
        "load_average_after": load_after,
        "cases": cases,
        "ratios": ratios,
        "targets": targets,
        "run_json": {
            "sha256": digests,
            "identical": len(digests) == 1,
            "same_as_reference": same_as_reference,
        },
        "breakdown": _breakdown(env),
        "conventions": "wall: best of repeats, fresh processes, warm caches; cpu: the child's user + system time; rss_mb: the child's peak resident set (wait4 ru_maxrss), the least over repeats",
    }


def _print(r: dict[str, Any]) -> None:
    lb, la = r["load_average_before"], r["load_average_after"]
    print(
        f"piezoflag {r['piezoflag_version']}, Python {r['python']}, {r['machine']}; {r['pyc']}; load average {lb[0]:.2f} -> {la[0]:.2f}"
    )
    a = r["aot"]
    built = a.get("compile")
    print(
        f"ahead-of-time loop in {a['directory']}: {a['status_before']}"
        + (f"; compiled first: {built}" if built else "")
    )
    print(f"{'case':14s} {'wall best':>10s} {'cpu best':>9s} {'peak RSS':>9s}")
    for name, c in r["cases"].items():
        print(
            f"{name:14s} {c['wall_best_s']:9.3f}s {c['cpu_best_s']:8.3f}s {c['rss_mb']:7.1f}MB"
        )
    for name, v in r["ratios"].items():
        print(f"{name:34s} {v:6.2f}")
    b = r["breakdown"]
    for stage, t in b.get("stages_cpu_s", {}).items():
        print(f"  {stage:56s} {t:6.3f} s cpu")
    for d in b.get("dispatchers_called", []):
        print(
            f"  numba: {d['function']}: {d['cache_hits']} cache hit(s), {d['cache_misses']} miss(es)"
        )
    print(
        f"  heavy modules loaded by run: {b.get('heavy_modules_loaded', b.get('error'))}; numba imported: {b.get('numba_imported')}"
    )
    j = r["run_json"]
    print(
        f"run --json stdout identical across repeats: {j['identical']}; same as reference: {j['same_as_reference']}"
    )
    for t in r["targets"]:
        verdict = "PASS" if t["pass"] else "FAIL"
        print(
            f"{verdict}  {t['name']}: {t['value']:.3f} (target {t['target']}, numba floor {t['floor']:.3f})"
        )


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--repeats", type=int, default=5, help="fresh processes per case (default 5)"
    )
    parser.add_argument(
        "--reference",
        help="expected stdout of `piezoflag run --json`, compared byte for byte",
    )
    parser.add_argument("--json", help="also write the results to this file")
    ns = parser.parse_args()
    result = main(ns.repeats, ns.reference)
    _print(result)
    if ns.json:
        Path(ns.json).write_text(json.dumps(result, indent=2) + "\n", encoding="utf-8")
