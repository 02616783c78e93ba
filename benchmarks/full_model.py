"""The full model: convergence in N and Δt with fitted orders, and its cost
against the cubic model at matched accuracy (issue #11, item 5).

Run: ``python benchmarks/full_model.py [--cost-only]`` (writes
``benchmarks/results/full_model.json``; a few minutes on one core).

* Convergence: the seed point without a circuit (U* = 14.5, M* = 0.67,
  H* = 0.3, C_d = 1.8) and with α = 0.5, β = 1 (the strong-coupling row of
  FULL_MODEL.md F7). A, f and η against a reference at N = 32, Δt = 0.00125;
  orders fitted on the three finest points.
* Cost: one limit-cycle point from scratch on one core, full model at its
  defaults (N = 24, Δt = 0.01), against the cubic model at its defaults
  (N = 10, automatic Δt). "Matched accuracy" is each model's error against its
  own converged reference, reported next to the time; the two models differ in
  *physics* by far more (58 % in A at this point), which is the point of #11.
"""

from __future__ import annotations

import dataclasses
import json
import os
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

os.environ.setdefault("OMP_NUM_THREADS", "1")

from piezoflag import (
    ElectrodePair,
    FlagParams,
    SolverOptions,
    SSHICircuit,
    StandardCircuit,
    limit_cycle,
)

HERE = Path(__file__).resolve().parent
FLAG = FlagParams(u_star=14.5, m_star=0.67, h_star=0.3, c_d=1.8, model="full")
CASES = {
    "no circuit": (),
    "alpha=0.5 beta=1": (ElectrodePair(circuit=StandardCircuit(alpha=0.5, beta=1.0)),),
}


def point(
    flag: FlagParams, pairs: tuple, dt: float | None, tight: bool = True
) -> dict[str, Any]:
    """A, f, η and the time of one limit-cycle point (``tight``: saturation
    to 1e-7, for the convergence study; else the package's defaults).

    ``seconds`` is the CPU time of this process (``time.process_time``: the
    point runs on one thread, so on a shared machine this is the honest cost),
    ``wall_seconds`` the elapsed time."""
    opts = (
        SolverOptions(dt=dt, saturation_tol=1e-7, stationary_window=0)
        if tight
        else SolverOptions(dt=dt)
    )
    t0, c0 = time.perf_counter(), time.process_time()
    lc = limit_cycle(flag, pairs, opts)
    cpu = time.process_time() - c0
    return {
        "A": lc.amplitude,
        "f": lc.frequency,
        "eta": lc.efficiency,
        "seconds": cpu,
        "wall_seconds": time.perf_counter() - t0,
        "status": lc.status.name,
    }


def order(h: list[float], err: list[float]) -> float:
    """Slope of log err against log h over the points given."""
    return float(np.polyfit(np.log(h), np.log(np.abs(err)), 1)[0])


def convergence(pairs: tuple) -> dict[str, Any]:
    ref = point(dataclasses.replace(FLAG, n_nodes=32), pairs, 0.00125)
    out: dict[str, Any] = {"reference": ref, "N": {}, "dt": {}}
    Ns = [8, 12, 16, 20, 24]
    for n in Ns:
        out["N"][n] = point(dataclasses.replace(FLAG, n_nodes=n), pairs, 0.00125)
    dts = [0.02, 0.01, 0.005, 0.0025]
    for dt in dts:
        out["dt"][dt] = point(dataclasses.replace(FLAG, n_nodes=32), pairs, dt)
    for key in ("A", "eta"):
        if ref[key] is None or not np.isfinite(ref[key]) or ref[key] == 0:
            continue
        e = [out["dt"][d][key] / ref[key] - 1 for d in dts]
        out[f"dt_order_{key}"] = order(dts[1:], e[1:])
        out[f"N_error_{key}"] = [out["N"][n][key] / ref[key] - 1 for n in Ns]
    return out


def cost() -> dict[str, Any]:
    """Per point, one core, from scratch: full (defaults) vs cubic (defaults),
    for the standard load and SSHI at the paper's point (best of 3, after a
    compiling run)."""
    res: dict[str, Any] = {}
    circuits = {
        "standard": StandardCircuit(alpha=0.065, beta=0.9),
        "sshi": SSHICircuit(alpha=0.065, beta=3.0, q_i=1.9),
    }
    cubic = dataclasses.replace(FLAG, model="cubic")
    for kind, circuit in circuits.items():
        pairs = (ElectrodePair(circuit=circuit),)
        for tight in (False, True):
            sat = "tight saturation 1e-7" if tight else "default options"
            tag = f"{kind}, {sat}"
            models = (("full N=24", FLAG), ("cubic N=10", cubic))
            for name, flag in models:
                point(flag, pairs, None, tight)  # compile
                runs = [point(flag, pairs, None, tight) for _ in range(3)]
                res[f"{name}, {tag}"] = min(runs, key=lambda r: r["seconds"])
            res[f"ratio full/cubic, {tag}"] = (
                res[f"full N=24, {tag}"]["seconds"]
                / res[f"cubic N=10, {tag}"]["seconds"]
            )
    return res


def main(argv: list[str]) -> None:
    """``--cost-only``: rerun the cost section only, keeping the recorded
    convergence study."""
    path = HERE / "results" / "full_model.json"
    if "--cost-only" in argv and path.is_file():
        out = json.loads(path.read_text())
    else:
        out = {name: convergence(p) for name, p in CASES.items()}
    out["cost"] = cost()
    out["machine"] = f"{os.cpu_count()} cores, {sys.platform}"
    out["defaults"] = (
        "full: N = 24, dt = 0.01 (0.005 with SSHI); cubic: N = 10, dt automatic"
    )
    path.write_text(json.dumps(out, indent=1, default=float))
    print(json.dumps(out["cost"], indent=1, default=float))


if __name__ == "__main__":
    main(sys.argv[1:])
