"""Building blocks of :mod:`piezoflag.figures`: presets, point metrics, helpers.

* :class:`Resolution` and the :data:`FULL` / :data:`QUICK` presets;
* per-run metrics: :func:`summarize` (amplitude, frequency, η, validity flags,
  high-frequency content :func:`spectral_fraction`);
* :func:`optimum_over_beta`, the optimal load of one full-length pair via
  :func:`piezoflag.sweep.optimize`;
* the process-pool map and the dataset attributes (parameters, resolution,
  :data:`~piezoflag.limit_cycle.CONVENTIONS`, version).
"""

from __future__ import annotations

import dataclasses
import json
import math
import multiprocessing as mp
import os
import time
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from typing import Any

import numpy as np

from piezoflag._version import __version__
from piezoflag.analysis.limit_cycle import CONVENTIONS, LimitCycle
from piezoflag.case.toml import PAPER_FLAG
from piezoflag.circuits.electrode import ElectrodePair
from piezoflag.circuits.registry import Circuit
from piezoflag.params.flag import FlagParams
from piezoflag.params.options import SolverOptions

__all__ = [
    "ALPHA_EXP",
    "BETA_OPEN",
    "FULL",
    "GAMMA_LC",
    "QUICK",
    "Q_I",
    "Resolution",
    "optimum_over_beta",
    "spectral_fraction",
    "summarize",
]

#: Paper values ([SSHI16] §2.2, §3): α of the experiment, Q_i, Γ.
ALPHA_EXP, Q_I, GAMMA_LC = 0.065, 1.9, 180.0
#: "Open circuit" load of Fig. 1(d).
BETA_OPEN = 1.0e4


@dataclass(frozen=True, kw_only=True)
class Resolution:
    """Grid and solver preset of the figures.

    Attributes
    ----------
    name
        ``"quick"`` (CI) or ``"full"`` (publication).
    n_modes
        Galerkin modes N. Both presets keep N = 10: at α = 0.5 the SSHI cycle
        does not saturate with N = 6 or 8 (measured: T_MAX at t = 1500, η 11 %
        off), so a smaller N would be slower *and* wrong.
    t_max
        Longest run of one point.
    n_beta_fig2, n_beta_fig5
        Points of the β grids.
    alphas_fig4, q_values_fig5
        α grid of Fig. 4 and Q_i values of Fig. 5.
    electrode_grid, electrode_step, electrode_maxfev
        :func:`~piezoflag.electrode.optimize_electrode` settings.
    beta_xatol
        Tolerance on ln β of the optimal-load searches.
    jobs
        Worker processes (``None``: all cores).
    """

    name: str
    n_modes: int = 10
    t_max: float = 1500.0
    n_beta_fig2: int = 31
    n_beta_fig5: int = 24
    alphas_fig4: tuple[float, ...] = (0.05, 0.1, 0.2, 0.3, 0.4, 0.5)
    q_values_fig5: tuple[float, ...] = (0.5, 1.0, 1.9, 3.0, 5.0, 10.0)
    electrode_grid: str = "full"
    electrode_step: float = 0.1
    electrode_maxfev: int = 60
    beta_xatol: float = 0.01
    jobs: int | None = None

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready description."""
        return dataclasses.asdict(self)


FULL = Resolution(name="full")
QUICK = Resolution(
    name="quick",
    t_max=800.0,
    n_beta_fig2=9,
    n_beta_fig5=7,
    alphas_fig4=(0.05, 0.25, 0.5),
    q_values_fig5=(1.0, 1.9, 5.0),
    electrode_grid="predictor",
    electrode_maxfev=12,
    beta_xatol=0.04,
)


def resolution_flag(res: Resolution) -> FlagParams:
    return dataclasses.replace(PAPER_FLAG, n_modes=res.n_modes)


def resolution_options(res: Resolution) -> SolverOptions:
    return SolverOptions(t_max=res.t_max)


# ---------------------------------------------------------------------------
# Point metrics
# ---------------------------------------------------------------------------


def last_cycles_window(
    lc: LimitCycle, n_cycles: int | None = None
) -> tuple[np.ndarray, int]:
    """Boolean mask of the samples in the last whole cycles, and their number."""
    sol = lc.solution
    cyc = sol.cycles
    k = n_cycles if n_cycles is not None else sol.options.average_cycles
    k = min(k, len(cyc) - 2)
    if k < 1:
        return np.zeros(sol.t.shape, bool), 0
    return (sol.t >= cyc[-1 - k, 0]) & (sol.t <= cyc[-1, 0]), k


def spectral_fraction(
    lc: LimitCycle, *, signal: str = "theta", above: float = 3.0
) -> float:
    """Fraction of the signal's energy above ``above`` × the flapping frequency.

    The signal (``"theta"`` = θ(L, t) or ``"theta_dot"`` = θ̇(L, t)) is taken
    over whole final cycles, so the harmonics n f fall on FFT bins; the
    fraction Σ_{f > above·f₀}|X|² / Σ_{f > 0}|X|² excludes the harmonic at
    exactly ``above`` f₀ (for 3: from the 4th harmonic up). Used for claim C4
    (high-frequency content near the switches).

    Returns
    -------
    float
        In [0, 1]; NaN if fewer than one whole cycle was recorded.
    """
    win, k = last_cycles_window(lc)
    if k < 1:
        return math.nan
    sig = lc.solution.tip_angle if signal == "theta" else lc.solution.tip_angle_rate
    x = sig[win] - np.mean(sig[win])
    spec = np.abs(np.fft.rfft(x)) ** 2
    idx = np.arange(spec.size)
    total = spec[1:].sum()
    return float(spec[idx > above * k + 0.5].sum() / total) if total > 0 else math.nan


def summarize(lc: LimitCycle) -> dict[str, float]:
    """Scalar metrics and flags of one run (floats; flags as 0/1)."""
    return {
        "amplitude": lc.amplitude,
        "frequency": lc.frequency,
        "efficiency": lc.efficiency,
        "power": lc.power,
        "switch_loss": lc.switch_loss,
        "power_fluid": lc.power_fluid,
        "tip_slope_max": lc.tip_slope_max,
        "hf_theta": spectral_fraction(lc, signal="theta"),
        "hf_theta_dot": spectral_fraction(lc, signal="theta_dot"),
        "valid": float(lc.valid and not lc.blew_up and lc.fluttering),
        "saturated": float(lc.saturated),
        "blew_up": float(lc.blew_up),
    }


def full_pair(circuit: Circuit) -> tuple[ElectrodePair, ...]:
    return (ElectrodePair(s_minus=0.0, s_plus=1.0, circuit=circuit),)


SWEEP_KEYS = (
    "efficiency",
    "amplitude",
    "frequency",
    "power",
    "switch_loss",
    "tip_slope_max",
    "valid",
    "saturated",
    "blew_up",
)


def optimum_over_beta(
    flag: FlagParams,
    circuit: Circuit,
    bounds: tuple[float, float],
    options: SolverOptions,
    *,
    n_seed: int,
    xatol: float,
    workers: int | None = 1,
) -> tuple[dict[str, float], Any]:
    """Optimal load of one full-length pair with :func:`piezoflag.sweep.optimize`.

    A seed sweep of ``n_seed`` log-spaced β over ``bounds`` and a bounded
    scalar search on ln β (tolerance ``xatol``) between the neighbours of the
    best seed point.

    Returns
    -------
    best : dict
        Metrics at the optimum (floats; flags 0/1) with ``beta``.
    seed : xarray.Dataset
        The seed sweep (dims ``beta``, ``pair``).
    """
    from piezoflag.sweeps.run import optimize

    r = optimize(
        (flag, full_pair(circuit), options),
        "beta",
        bounds,
        n_seed=n_seed,
        scale="log",
        xtol=xatol,
        workers=workers,
        progress=False,
    )
    m = r.metrics
    best = {
        k: float(m.get(k, math.nan)) if m.get(k) is not None else math.nan
        for k in SWEEP_KEYS
    }
    best["valid"] = float(
        bool(m.get("valid"))
        and not m.get("blew_up")
        and bool(m.get("fluttering", True))
    )
    best.update(
        beta=float(r.x_opt),
        hf_theta=math.nan,
        hf_theta_dot=math.nan,
        n_evaluations=float(r.n_evaluations + r.n_seed),
    )
    return best, r.seed


def seed_records(seed: Any) -> list[dict[str, float]]:
    """Per-β records of a seed sweep (flags as 0/1; invalid = not valid or failed)."""
    out = []
    for i in range(seed.sizes["beta"]):
        d = seed.isel(beta=i)
        rec = {k: float(d[k].values) for k in SWEEP_KEYS}
        rec["valid"] = float(
            bool(d.valid) and not bool(d.blew_up) and bool(d.fluttering)
        )
        rec.update(beta=float(d.beta), hf_theta=math.nan, hf_theta_dot=math.nan)
        out.append(rec)
    return out


# ---------------------------------------------------------------------------
# Parallel map and dataset helpers
# ---------------------------------------------------------------------------


def pmap(
    fn: Callable[..., Any], tasks: list[tuple[Any, ...]], jobs: int | None
) -> list[Any]:
    """Run ``fn(*task)`` for every task, in worker processes when useful."""
    n = jobs if jobs is not None else (os.cpu_count() or 1)
    n = min(n, len(tasks))
    if n <= 1:
        return [fn(*t) for t in tasks]
    ctx = mp.get_context("fork") if "fork" in mp.get_all_start_methods() else None
    with ProcessPoolExecutor(max_workers=n, mp_context=ctx) as pool:
        futs = [pool.submit(fn, *t) for t in tasks]
        return [f.result() for f in futs]


def dataset_attrs(
    name: str, title: str, res: Resolution, params: dict[str, Any], t0: float
) -> dict[str, Any]:
    return {
        "figure": name,
        "title": title,
        "source": "Pineirua, Michelin, Vasic & Doare, Smart Mater. Struct. 25 "
        "085004 (2016) [SSHI16]",
        "resolution": json.dumps(res.to_dict()),
        "parameters": json.dumps(params),
        "conventions": json.dumps(CONVENTIONS),
        "piezoflag_version": __version__,
        "compute_seconds": round(time.perf_counter() - t0, 2),
        "validity_note": "valid=0 marks runs beyond the cubic model's range "
        "(tip slope > 0.8 or A > 1), blow-ups and non-fluttering runs",
    }


def records_to_vars(
    recs: list[list[dict[str, float]]], dims: tuple[str, str], keys: Sequence[str]
) -> dict[str, Any]:
    return {k: (dims, np.array([[r[k] for r in row] for row in recs])) for k in keys}


RECORD_KEYS = (
    "efficiency",
    "amplitude",
    "frequency",
    "power",
    "switch_loss",
    "tip_slope_max",
    "hf_theta",
    "hf_theta_dot",
    "valid",
    "saturated",
    "blew_up",
)


def import_xarray() -> Any:
    import xarray as xr

    return xr
