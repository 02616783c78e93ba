"""The RK4 loop compiled ahead of time (docs/speed.md, "Start-up"; issue #13,
item 4): :mod:`piezoflag.integrate._compiled.aot`.

* ``piezoflag run --json`` on the installed module prints the JIT's output
  byte for byte (tolerance: none, the module compiles the same function for
  the same CPU) and imports neither numba nor SciPy;
* a missing, stale, disabled or other-typed module is not used (the JIT runs),
  nor is it in another thread or under a progress watcher;
* only the ``run`` command's scoped :func:`aot.allowed` lets a run use it: a
  library session keeps the JIT, also after an in-process ``main(["run"])``.

One module is built for the whole file (about 15-40 s: numba.pycc and gcc).
"""

from __future__ import annotations

import contextlib
import dataclasses
import io
import json
import os
import subprocess
import sys
import threading
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from piezoflag.cli import main
from piezoflag.cli._common import DEFAULT_CASE
from piezoflag.integrate._compiled import aot
from piezoflag.integrate.rk4 import loop_arguments
from piezoflag.integrate.simulate import simulate
from piezoflag.integrate.watch import watching
from piezoflag.model.system import FlagSystem
from piezoflag.params.options import SolverOptions

#: A small run to its limit cycle: N = 4 modes, an SSHI pair (events).
ARGV = ["run", "--json", "--n-modes", "4", "--circuit", "sshi"]

_PROBE = f"""
import contextlib, io, json, sys
from piezoflag.cli import main
from piezoflag.cli._common import DEFAULT_CASE
out = io.StringIO()
with contextlib.redirect_stdout(out):
    code = main({ARGV!r})
loaded = sorted(m for m in sys.modules if m.split(".")[0] in ("numba", "llvmlite")
                or m.startswith("scipy"))
print(json.dumps({{"stdout": out.getvalue(), "code": code, "loaded": loaded}}))
"""


def _args(t_max: float = 10.0) -> tuple[Any, ...]:
    system = FlagSystem(dataclasses.replace(DEFAULT_CASE.flag, n_modes=2))
    opts = SolverOptions(t_max=t_max, t_min=min(1.0, t_max), dt=0.02)
    return loop_arguments(system, opts.step, opts.cycle, system.initial_state(1e-3))


@pytest.fixture(scope="module")
def aot_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A directory holding a module built by ``piezoflag compile`` (checked by
    it against the JIT on a short standard and a short SSHI run, N = 2)."""
    where = tmp_path_factory.mktemp("aot")
    # a fresh process, as the JIT reference of the check (see _probe)
    argv = ["compile", "--dir", str(where), "--n-modes", "2", "--json"]
    r = subprocess.run(
        [sys.executable, "-m", "piezoflag", *argv], capture_output=True, text=True
    )
    assert r.returncode == 0, r.stderr
    assert Path(json.loads(r.stdout)["file"]).parent == where
    return where


def _probe(env: dict[str, str]) -> dict[str, Any]:
    """``run`` in a fresh interpreter: its stdout and the compiled libraries
    it loaded. Both runs are fresh processes: within one process the JIT's
    bits can depend on which kernels were called from Python before (see
    docs/speed.md §4), so an in-process run is no reference."""
    r = subprocess.run(
        [sys.executable, "-c", _PROBE], env=env, capture_output=True, text=True
    )
    assert r.returncode == 0, r.stderr
    result: dict[str, Any] = json.loads(r.stdout.strip().splitlines()[-1])
    return result


def test_aot_run_equals_jit_and_loads_no_numba(aot_dir: Path) -> None:
    """The whole ``run --json`` output, byte for byte, from a process that
    imports neither numba nor SciPy."""
    env = dict(os.environ, **{aot.AOT_DIR_ENV: str(aot_dir)})
    env.pop(aot.AOT_ENV, None)
    ahead = _probe(env)
    jit = _probe(dict(env, **{aot.AOT_ENV: "0"}))
    assert ahead["loaded"] == []
    assert "numba" in jit["loaded"]
    assert ahead["stdout"] == jit["stdout"]
    assert json.loads(ahead["stdout"])["status"] == "SATURATED"


def test_fresh_module_is_used_for_its_types_only(
    aot_dir: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Fresh: used for arguments of its types; a read-only or non-contiguous
    array, another dtype or ``PIEZOFLAG_AOT=0``: not used."""
    monkeypatch.setenv(aot.AOT_DIR_ENV, str(aot_dir))
    monkeypatch.delenv(aot.AOT_ENV, raising=False)
    assert aot.status(aot_dir)[0] == "fresh"
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        main(["compile", "--status", "--json", "--dir", str(aot_dir)])
    assert json.loads(out.getvalue())["status"] == "fresh"
    args = _args()
    assert aot.loop_for(args) is None  # a library session keeps the JIT
    monkeypatch.setattr(aot, "_allowed", True)  # as inside `piezoflag run`
    assert aot.loop_for(args) is not None
    frozen = args[2].phi.copy()
    frozen.setflags(write=False)
    assert aot.loop_for((*args[:2], args[2]._replace(phi=frozen), *args[3:])) is None
    strided = np.zeros(2 * args[0].size)[::2]
    assert aot.loop_for((strided, *args[1:])) is None
    as_int = args[3]._replace(dt=1)
    assert aot.loop_for((*args[:3], as_int, *args[4:])) is None
    monkeypatch.setenv(aot.AOT_ENV, "0")
    assert aot.status(aot_dir)[0] == "disabled"
    assert aot.loop_for(args) is None


def test_stale_or_missing_module_falls_back(
    aot_dir: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Another fingerprint (a changed source, version, library or CPU) or no
    module: ``loop_for`` gives None and ``simulate`` runs the JIT."""
    monkeypatch.delenv(aot.AOT_ENV, raising=False)
    stale = tmp_path / "stale"
    stale.mkdir()
    manifest = json.loads((aot_dir / "loop.json").read_text(encoding="utf-8"))
    (stale / manifest["file"]).write_bytes((aot_dir / manifest["file"]).read_bytes())
    changed = dict(manifest, modules=[*manifest["modules"], "piezoflag.params"])
    (stale / "loop.json").write_text(json.dumps(changed), encoding="utf-8")
    assert aot.status(stale)[0] == "stale"
    monkeypatch.setattr(aot, "_allowed", True)  # as inside `piezoflag run`
    monkeypatch.setenv(aot.AOT_DIR_ENV, str(stale))
    assert aot.loop_for(_args()) is None
    empty = tmp_path / "empty"
    monkeypatch.setenv(aot.AOT_DIR_ENV, str(empty))
    assert aot.status(empty)[0] == "missing"
    assert aot.loop_for(_args()) is None
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        code = main(["compile", "--status", "--dir", str(stale)])
    assert (code, out.getvalue().split()[-1]) == (1, "stale")


def test_fingerprint_covers_the_loop_sources() -> None:
    """The key reads every module the loop's functions come from."""
    modules = aot._closure(aot.ROOT_MODULE)
    for name in (
        "piezoflag.integrate._compiled.loop",
        "piezoflag.integrate._compiled.events",
        "piezoflag.integrate._compiled.stepper",
        "piezoflag.model.rhs",
        "piezoflag.circuits.switching",
        "piezoflag._jit",
    ):
        assert name in modules
    assert aot.fingerprint(modules) != aot.fingerprint(modules[:-1])


def test_threads_and_watched_runs_use_the_jit(
    aot_dir: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The AOT call holds the GIL: a run in another thread or under a progress
    watcher keeps the JIT's ``nogil`` loop; only the main thread's plain run
    asks for the module."""
    monkeypatch.setenv(aot.AOT_DIR_ENV, str(aot_dir))
    monkeypatch.delenv(aot.AOT_ENV, raising=False)
    asked: list[str] = []
    real = aot.loop_for

    def spy(args: tuple[Any, ...]) -> Any:
        asked.append(threading.current_thread().name)
        return real(args)

    monkeypatch.setattr(aot, "loop_for", spy)
    system = FlagSystem(dataclasses.replace(DEFAULT_CASE.flag, n_modes=2))
    opts = SolverOptions(t_max=5.0, t_min=1.0, dt=0.02)
    plain = simulate(system, opts)
    box: dict[str, Any] = {}
    worker = threading.Thread(target=lambda: box.update(sol=simulate(system, opts)))
    worker.start()
    worker.join()
    with watching(lambda t, t_max: None):
        seen = simulate(system, opts)
    assert asked == [threading.main_thread().name]
    assert plain.status.name == box["sol"].status.name == seen.status.name == "T_MAX"


def test_only_the_run_command_opens_the_module(
    aot_dir: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """An in-process ``main(["run", ...])`` takes the module inside its scope
    and gives the flag back on exit, on success and on a bad-input error, so
    a later library run in the same process keeps the JIT (the process-wide
    switch of an earlier try leaked so: CI dry run, 2026-12-22)."""
    monkeypatch.setenv(aot.AOT_DIR_ENV, str(aot_dir))
    monkeypatch.delenv(aot.AOT_ENV, raising=False)
    used: list[bool] = []
    real = aot.loop_for

    def spy(args: tuple[Any, ...]) -> Any:
        kernel = real(args)
        used.append(kernel is not None)
        return kernel

    monkeypatch.setattr(aot, "loop_for", spy)
    argv = ["run", "--json", "--n-modes", "2", "--t-max", "5", "--dt", "0.02"]
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        main(argv)  # exit 1: t_max 5 ends the run before saturation
    assert json.loads(out.getvalue())["status"] == "T_MAX"
    assert used == [True] and not aot._allowed
    with contextlib.redirect_stdout(io.StringIO()), aot.allowed():
        assert aot._allowed
        with pytest.raises(RuntimeError), aot.allowed():
            raise RuntimeError("inside")
        assert aot._allowed  # nested scopes restore the outer one
    assert not aot._allowed
    system = FlagSystem(dataclasses.replace(DEFAULT_CASE.flag, n_modes=2))
    simulate(system, SolverOptions(t_max=5.0, t_min=1.0, dt=0.02))
    assert used == [True, False]
