"""The optimal load of a full-length pair (through
:func:`piezoflag.sweeps.run.optimize`) and the records of its seed sweep."""

from __future__ import annotations

import math
from typing import Any

from piezoflag.circuits.electrode import ElectrodePair
from piezoflag.circuits.registry import Circuit
from piezoflag.params.flag import FlagParams
from piezoflag.params.options import SolverOptions

__all__ = ["SWEEP_KEYS", "full_pair", "optimum_over_beta", "seed_records"]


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
