"""``piezoflag compile``: the RK4 loop compiled ahead of time, for a fast ``run``.

``run`` then integrates with the installed module, without importing numba
(docs/speed.md, "Start-up"); a missing or stale module (another version,
source, NumPy, numba or CPU) falls back to the JIT.
"""

from __future__ import annotations

import argparse
import dataclasses
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from piezoflag.cli._common import add_case_arguments, case_from_args, print_json
from piezoflag.integrate._compiled import aot
from piezoflag.integrate.rk4 import loop_arguments
from piezoflag.integrate.timestep import default_time_step
from piezoflag.model.registry import build_system
from piezoflag.model.system import FlagSystem

ORDER = 95

#: Simulated time of each check run (events and cycles, in well under a second).
CHECK_T_MAX = 60.0


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add the ``compile`` subcommand."""
    p = sub.add_parser(
        "compile",
        help="compile the RK4 loop ahead of time, so that `run` starts without numba",
        description="Compile the time loop of `run` ahead of time (numba.pycc, "
        "for this CPU) and install it once its results equal the JIT's to the "
        "bit on a short run of the case below and of the same case with an "
        "SSHI circuit (standard if it has one). "
        f"Installed in ${aot.AOT_DIR_ENV}, default ~/.cache/piezoflag/aot; "
        f"{aot.AOT_ENV}=0 turns it off.",
    )
    add_case_arguments(p)
    p.add_argument("--dir", help="install there instead of the default directory")
    p.add_argument(
        "--status",
        action="store_true",
        help="compile nothing: say whether the module is fresh, missing, stale or "
        "disabled (exit status 0 if fresh, else 1)",
    )
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)


def _sample(case: Any) -> Callable[[], tuple[Any, ...]]:
    """Fresh loop arguments of a short run of ``case`` (cubic model only)."""
    system = build_system(case.flag, case.pairs)
    if not isinstance(system, FlagSystem):
        raise ValueError(
            f"model must be 'cubic' for compile (got model={case.flag.model!r}): "
            "the full model runs the BDF2 loop, which is not compiled ahead of time."
        )
    solver = case.solver
    t_max = min(solver.t_max, CHECK_T_MAX)
    solver = dataclasses.replace(solver, t_max=t_max, t_min=min(solver.t_min, t_max))
    step = dataclasses.replace(solver.step, dt=solver.dt or default_time_step(system))
    x0 = system.initial_state(solver.perturbation)
    return lambda: loop_arguments(system, step, solver.cycle, x0)


def run(args: argparse.Namespace) -> int:
    """Execute ``piezoflag compile``."""
    where = Path(args.dir) if args.dir else aot.cache_dir()
    if args.status:
        state, manifest = aot.status(where)
        d: dict[str, Any] = {"status": state, "directory": str(where)}
        if manifest is not None:
            d["file"] = manifest.get("file")
        if args.json:
            print_json(d)
        else:
            print(f"ahead-of-time loop in {where}: {state}")
        return 0 if state == "fresh" else 1
    # the case, and the same with the other of a plain and a switched circuit
    other = "standard" if args.circuit == "sshi" else "sshi"
    twin = argparse.Namespace(**{**vars(args), "circuit": other})
    samples = [_sample(case_from_args(args)), _sample(case_from_args(twin))]
    t0 = time.perf_counter()
    path = aot.build(samples, where)
    d = {"status": "fresh", "file": str(path), "build_s": time.perf_counter() - t0}
    if args.json:
        print_json(d)
    else:
        took = d["build_s"]
        print(f"installed {path} ({took:.0f} s; equal to the JIT to the bit on 2 runs)")
    return 0
