"""Shared configuration and helpers of the benchmark suite (issue #5).

Every benchmark reports an error next to its time. The error of a limit-cycle
point is the relative error of the efficiency η (and of A) against a
*converged reference*: RK4 at dt = 0.005 (4th order: about 6e-6 from dt → 0),
n_quad = 120, saturation to 3e-7 (the cycle-to-cycle noise floor is ~1e-7),
with the stationarity test off, computed once and cached in
``benchmarks/reference_fig2.json`` (``run_all.py --refresh-reference``).
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import resource
import time
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np

from piezoflag.analysis.limit_cycle import LimitCycle, limit_cycle
from piezoflag.case.toml import PAPER_FLAG
from piezoflag.circuits.electrode import ElectrodePair
from piezoflag.circuits.sshi import SSHICircuit
from piezoflag.circuits.standard import StandardCircuit
from piezoflag.params.flag import FlagParams
from piezoflag.params.options import SolverOptions

HERE = Path(__file__).resolve().parent
REFERENCE_FILE = HERE / "reference_fig2.json"

#: Fig. 2 of the seed paper: α = 0.065, Q_i = 1.9, at the paper's operating
#: point (U* = 14.5, M* = 0.67, H* = 0.3, C_d = 1.8), N = 10; 25 β per circuit,
#: log-spaced as in ``piezoflag.figures.figure_2``.
ALPHA = 0.065
Q_I = 1.9
BETAS = tuple(float(b) for b in np.geomspace(0.1, 30.0, 25))
KINDS = ("standard", "sshi")
FLAG = PAPER_FLAG  # N = 10, n_quad = None → 120
#: Matched-accuracy criterion of the issue: η within 1e-4 relative.
ETA_TOL = 1e-4
#: The per-point benchmarks of issue #13 (indices into BETAS): the SciPy rtol
#: scan runs on the first point of each circuit (β = 0.849 standard, near its
#: optimum 0.9; β = 3.53 SSHI, near its optimum 4), the full run adds the second.
POINT_INDICES = {"standard": (9, 15), "sshi": (15, 9)}
POINT_INDEX = {k: v[0] for k, v in POINT_INDICES.items()}

REFERENCE_OPTIONS = SolverOptions(
    dt=0.005, saturation_tol=3e-7, stationary_window=0, t_max=3000.0
)


def circuit(kind: str, beta: float) -> StandardCircuit | SSHICircuit:
    """The Fig. 2 circuit of ``kind`` at load ``beta``."""
    if kind == "standard":
        return StandardCircuit(alpha=ALPHA, beta=beta)
    return SSHICircuit(alpha=ALPHA, beta=beta, q_i=Q_I)


def pairs(kind: str, beta: float) -> tuple[ElectrodePair, ...]:
    """One full-length pair with the Fig. 2 circuit."""
    return (ElectrodePair(circuit=circuit(kind, beta)),)


def flag_with(n_quad: int | None = None, n_modes: int | None = None) -> FlagParams:
    """The paper flag with optional quadrature/mode overrides."""
    kw: dict[str, Any] = {}
    if n_quad is not None:
        kw["n_quad"] = n_quad
    if n_modes is not None:
        kw["n_modes"] = n_modes
    return dataclasses.replace(FLAG, **kw)


# ---------------------------------------------------------------------------
# Running chains of points (continuation) in this process or in workers
# ---------------------------------------------------------------------------


@dataclasses.dataclass(frozen=True)
class Chain:
    """A run of β points of one circuit, solved in order.

    ``continuation=True`` starts each point from the previous point's final
    state (``limit_cycle(..., x0=prev.solution.x_end)``).
    """

    kind: str
    betas: tuple[float, ...]
    options: SolverOptions
    n_quad: int | None = None
    continuation: bool = True


def run_chain(chain: Chain) -> list[dict[str, float]]:
    """Solve a chain; return per-point metrics and compute time."""
    flag = flag_with(chain.n_quad)
    out: list[dict[str, float]] = []
    x0 = None
    for b in chain.betas:
        t0, c0 = time.perf_counter(), time.process_time()
        lc = limit_cycle(flag, pairs(chain.kind, b), chain.options, x0)
        el, cpu = time.perf_counter() - t0, time.process_time() - c0
        out.append(summary(lc, b, el) | {"cpu": cpu})
        if chain.continuation and lc.fluttering and not lc.blew_up:
            x0 = lc.solution.x_end
    return out


def summary(lc: LimitCycle, beta: float, seconds: float) -> dict[str, float]:
    """Scalars of one point (no arrays: memory stays flat over a sweep)."""
    sol = lc.solution
    n_steps = sol.t_end / sol.options.dt
    return {
        "beta": beta,
        "eta": lc.efficiency,
        "amplitude": lc.amplitude,
        "frequency": lc.frequency,
        "status": lc.status.name,
        "t_end": lc.t_end,
        "n_steps": n_steps,
        "n_events": float(len(sol.events)),
        "seconds": seconds,
    }


def run_chains(chains: Sequence[Chain], workers: int) -> tuple[list[list[dict]], float]:
    """Run chains on ``workers`` processes (1: in this process); wall seconds."""
    t0 = time.perf_counter()
    if workers == 1:
        res = [run_chain(c) for c in chains]
    else:
        # longest chains first: better balance of the pool
        order = sorted(range(len(chains)), key=lambda i: -chain_cost(chains[i]))
        with ProcessPoolExecutor(max_workers=workers) as ex:
            futs = {i: ex.submit(run_chain, chains[i]) for i in order}
            res = [futs[i].result() for i in range(len(chains))]
    return res, time.perf_counter() - t0


def chain_cost(chain: Chain) -> float:
    """Rough relative cost: points / dt (continued points are cheaper)."""
    n = len(chain.betas)
    first = 6.0 if chain.continuation else 1.0
    return (first + (n - 1)) / chain.options.dt * (chain.n_quad or 120)


def split(kind: str, betas: Sequence[float], length: int, **kw: Any) -> list[Chain]:
    """Consecutive blocks of at most ``length`` points (like the sweep engine)."""
    return [
        Chain(kind=kind, betas=tuple(betas[i : i + length]), **kw)
        for i in range(0, len(betas), length)
    ]


def warm_pool(workers: int) -> None:
    """Start and compile in the workers once, so pool timings exclude start-up."""
    tiny = SolverOptions(t_max=1.0, t_min=0.5)
    chains = [Chain("sshi", (1.0,), tiny, 60)] * workers
    with ProcessPoolExecutor(max_workers=workers) as ex:
        list(ex.map(run_chain, chains))


# ---------------------------------------------------------------------------
# Reference and errors
# ---------------------------------------------------------------------------


def load_reference(refresh: bool = False, workers: int = 2) -> dict[str, list[float]]:
    """η and A of the converged reference at every Fig. 2 point (cached)."""
    if REFERENCE_FILE.exists() and not refresh:
        data = json.loads(REFERENCE_FILE.read_text())
        if data.get("betas") == list(BETAS):
            return data
    chains = [Chain(k, BETAS, REFERENCE_OPTIONS, 120) for k in KINDS]
    res, wall = run_chains(chains, workers)
    data: dict[str, Any] = {
        "betas": list(BETAS),
        "options": dataclasses.asdict(REFERENCE_OPTIONS),
        "wall_seconds": wall,
    }
    for k, r in zip(KINDS, res, strict=True):
        data[f"{k}_eta"] = [p["eta"] for p in r]
        data[f"{k}_amplitude"] = [p["amplitude"] for p in r]
        data[f"{k}_status"] = [p["status"] for p in r]
    REFERENCE_FILE.write_text(json.dumps(data, indent=1))
    return data


def eta_errors(kind: str, points: Sequence[dict], ref: dict) -> list[float]:
    """|η − η_ref|/η_ref of ``points`` (matched by β)."""
    idx = {round(b, 12): i for i, b in enumerate(ref["betas"])}
    errs = []
    for p in points:
        r = ref[f"{kind}_eta"][idx[round(p["beta"], 12)]]
        errs.append(
            abs(p["eta"] - r) / abs(r) if r and math.isfinite(p["eta"]) else math.inf
        )
    return errs


# ---------------------------------------------------------------------------
# Timing helpers
# ---------------------------------------------------------------------------


def best_of(fn: Callable[[], Any], repeat: int = 5) -> float:
    """Minimum wall time of ``repeat`` calls (robust to other load)."""
    best = math.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def _spin(n: int) -> int:
    s = 0
    for i in range(n):
        s += i * i
    return s


def available_parallelism(n: int = 10_000_000) -> float:
    """Speed-up of 2 processes over 1 on a pure-Python busy loop (control).

    On an idle 2-core machine this is ≈ 2; other jobs on the machine lower it,
    and then no 2-worker measurement can reach 1.7x either.
    """
    t0 = time.perf_counter()
    _spin(n)
    _spin(n)
    t1 = time.perf_counter() - t0
    with ProcessPoolExecutor(max_workers=2) as ex:
        list(ex.map(_spin, [10, 10]))
        t0 = time.perf_counter()
        list(ex.map(_spin, [n, n]))
        t2 = time.perf_counter() - t0
    return t1 / t2


def load_average() -> str:
    """1-minute load average (other jobs distort timings on 2 cores)."""
    try:
        return f"{os.getloadavg()[0]:.2f}"
    except OSError:
        return "n/a"


def peak_rss_mb() -> float:
    """Peak resident set size of this process [MB]."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def rhs_flops(n: int, nq: int, nonlinear: bool = True) -> int:
    """Floating-point operations of one compiled RHS (current kernel).

    Counted from the loops of :func:`piezoflag.kernels.deriv` (an FMA counts
    2): node fields 8Nn_q; one pass over Φ 2N²n_q + N(N+1)n_q; ẋ₂ 2Nn_q;
    node terms ≈ 45n_q + 4Nn_q; forces 8Nn_q; mass N(N+1)/2 · 5n_q; power
    4Nn_q + 12n_q; linear parts 4N²; solve ≈ (2/3)N³ + 2N².
    """
    f = 8 * n * nq + 4 * n * n + (2 / 3) * n**3 + 2 * n * n + 8 * nq
    if nonlinear:
        f += 2 * n * n * nq + n * (n + 1) * nq + 2 * n * nq
        f += 45 * nq + 4 * n * nq + 8 * n * nq + n * (n + 1) / 2 * 5 * nq
        f += 4 * n * nq + 12 * nq
    else:
        f += 2 * n * nq
    return int(f)
