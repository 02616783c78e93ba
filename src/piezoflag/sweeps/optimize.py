"""The load (or any scalar) optimiser on top of :func:`piezoflag.sweeps.run.sweep`:
a seed sweep stored like any sweep, then a bounded scalar search whose points
are stored too, so that a second call with the same settings is answered from
the store (docs/sweeps.md, "optimize").
"""

from __future__ import annotations

import dataclasses
import functools
import math
import os
import warnings
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import xarray as xr

from piezoflag._version import __version__
from piezoflag.analysis.feedback import (
    ProgressCallback,
    ResultWarning,
    check_progress,
)
from piezoflag.analysis.orbits import OrbitOptions
from piezoflag.circuits.electrode import ElectrodePair
from piezoflag.params.flag import FlagParams
from piezoflag.params.options import SolverOptions
from piezoflag.sweeps.driver import (
    DEFAULT_MAX_RETRIES,
    start_of,
)
from piezoflag.sweeps.executors import (
    is_failed,
    run_point,
)
from piezoflag.sweeps.run import CaseLike, resolve_case, resolve_orbit, run_sweep
from piezoflag.sweeps.shooting import run_point_shooting
from piezoflag.sweeps.spec import apply_point, parse_sweep
from piezoflag.sweeps.store import (
    STATUS_NAMES,
)

__all__ = ["OptimumResult", "optimize"]

#: The search interval of ``over="beta"`` when no bounds are given.
BETA_BOUNDS = (0.05, 50.0)

_NON_CONTINUOUS = (
    "n_modes",
    "n_quad",
    "substeps",
    "circuit",
    "trigger",
    "coupling",
    "nonlinear",
    "record_stride",
    "saturation_cycles",
    "average_cycles",
    "backend",
)


@dataclass(frozen=True, kw_only=True, slots=True)
class OptimumResult:
    """Maximum efficiency over one parameter.

    Attributes
    ----------
    parameter : str
        The optimised parameter (canonical sweep name).
    x_opt : float
        Its optimal value.
    eta_max : float
        Efficiency η at ``x_opt``.
    metrics : dict
        Every stored limit-cycle metric at the optimum (amplitude, frequency,
        omega, power, ..., saturated, valid, status).
    n_evaluations : int
        Limit cycles of the refinement (the seed sweep excluded).
    n_seed : int
        Points of the coarse seed sweep.
    bounds : tuple of float
        Search interval.
    scale : str
        ``"log"`` or ``"linear"``: the variable of the scalar search.
    history : tuple of (float, float)
        ``(x, eta)`` of every refinement evaluation, in order.
    cached : bool
        The result was read from the store, not recomputed.
    seed : xarray.Dataset
        The seed sweep.
    valid : bool
        The optimum is inside the cubic model's validity range (False: a
        :class:`~piezoflag.analysis.feedback.ResultWarning` was given).
    valid_only : bool
        The search ranked only valid points.
    """

    parameter: str
    x_opt: float
    eta_max: float
    metrics: dict[str, Any]
    n_evaluations: int
    n_seed: int
    bounds: tuple[float, float]
    scale: str
    history: tuple[tuple[float, float], ...]
    cached: bool = False
    seed: xr.Dataset | None = field(default=None, repr=False, compare=False)
    valid: bool = True
    valid_only: bool = False

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary."""
        return {
            "parameter": self.parameter,
            "x_opt": self.x_opt,
            "eta_max": self.eta_max,
            "metrics": self.metrics,
            "n_evaluations": self.n_evaluations,
            "n_seed": self.n_seed,
            "bounds": list(self.bounds),
            "scale": self.scale,
            "history": [list(h) for h in self.history],
            "valid": self.valid,
            "valid_only": self.valid_only,
            "version": __version__,
        }


def _metrics(rec: Mapping[str, Any]) -> dict[str, Any]:
    out = {}
    for k, v in rec.items():
        if k in ("x_end", "compute_time"):
            continue
        if isinstance(v, tuple | list | np.ndarray):  # ndarray: Floquet moduli
            v = [float(x) for x in v]
        elif isinstance(v, np.generic):
            v = v.item()
        out[k] = v
    return out


def _objective_value(rec: Mapping[str, Any], valid_only: bool = False) -> float:
    eta = rec["efficiency"]
    if is_failed(rec) or not rec["fluttering"] or eta is None or not math.isfinite(eta):
        return 1.0  # worse than any efficiency (eta <= 1)
    if valid_only and not rec["valid"]:
        return 1.0  # excluded by the caller's choice
    return -float(eta)


def _optimize_bounds(
    where: str,
    over: str,
    axis: Any,
    bounds: tuple[float, float] | None,
    n_seed: int,
    scale: str,
    xtol: float,
) -> tuple[float, float, str]:
    """Validate the arguments of :func:`optimize`; return (lo, hi, scale)."""
    if axis.target[-1] in _NON_CONTINUOUS:
        raise ValueError(
            f"{where}: over={over!r} is not a continuous parameter; optimise a real "
            "one such as beta, alpha, q_i, gamma, s_plus or u_star."
        )
    if bounds is None:
        if axis.target[-1] != "beta":
            raise ValueError(
                f"{where}: bounds are required for over={over!r} (e.g. --bounds 0.1 1)."
            )
        bounds = BETA_BOUNDS
    if len(bounds) != 2 or not all(isinstance(b, int | float) for b in bounds):
        raise TypeError(f"bounds must be two numbers (got bounds={bounds!r}).")
    lo, hi = float(bounds[0]), float(bounds[1])
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise ValueError(
            f"bounds must satisfy lo < hi, finite (got bounds={bounds!r})."
        )
    if isinstance(n_seed, bool) or not isinstance(n_seed, int) or n_seed < 3:
        raise ValueError(f"n_seed must be an integer >= 3 (got n_seed={n_seed!r}).")
    if scale == "auto":
        scale = "log" if lo > 0 and hi / lo >= 10 else "linear"
    if scale not in ("log", "linear"):
        raise ValueError(f"scale must be 'log', 'linear' or 'auto' (got {scale!r}).")
    if scale == "log" and lo <= 0:
        raise ValueError(f"scale='log' needs positive bounds (got bounds={bounds!r}).")
    if not (isinstance(xtol, int | float) and xtol > 0):
        raise ValueError(f"xtol must be > 0 (got xtol={xtol!r}).")

    return lo, hi, scale


def _cached_optimum(
    r: dict[str, Any], n_seed: int, bounds: tuple[float, float], scale: str, st: Any
) -> OptimumResult:
    """The optimum stored in the store's metadata by an earlier identical call."""
    return OptimumResult(
        parameter=r["parameter"],
        x_opt=r["x_opt"],
        eta_max=r["eta_max"],
        metrics=r["metrics"],
        n_evaluations=r["n_evaluations"],
        n_seed=n_seed,
        bounds=bounds,
        scale=scale,
        history=tuple(tuple(h) for h in r["history"]),
        cached=True,
        seed=st.dataset(),
        valid=bool(r["metrics"].get("valid", True)),
        valid_only=bool(r.get("valid_only", False)),
    )


def _same(x: float) -> float:
    return x


def _one_point(
    flag: FlagParams,
    pairs: tuple[ElectrodePair, ...],
    opts: SolverOptions,
    over: str,
    name: str,
    where: str,
    orbit: OrbitOptions | None,
    x: float,
    x0: Any,
) -> dict[str, Any]:
    """Run the case at ``over`` = x from ``x0`` (a search point): the
    neighbour's state (marching) or orbit seed (shooting, ``orbit`` given)."""
    spec = parse_sweep({over: [x]}, n_pairs=len(pairs), where=where)
    point = apply_point(flag, pairs, opts, spec, {name: x})
    if orbit is None:
        return run_point(*point, x0)
    return run_point_shooting(*point, x0, orbit)


def _seed_points(
    st: Any, grid_vals: list[float], fwd: Callable[[float], float], valid_only: bool
) -> tuple[list[tuple[float, dict[str, Any]]], list[float], int]:
    """The seed sweep's records keyed by the search variable, their objective
    values and the index of the best one."""
    known: list[tuple[float, dict[str, Any]]] = []
    for i, g in enumerate(grid_vals):
        rec = dict(st.record((i,)))
        rec["efficiency"] = float(st.mem["efficiency"][i])
        rec["valid"] = bool(st.mem["valid"][i])
        rec["status"] = _status_name(int(st.mem["status"][i]))
        known.append((fwd(g), rec))
    seeds = [_objective_value(r, valid_only) for _, r in known]
    return known, seeds, int(np.argmin(seeds))


@dataclasses.dataclass
class _Refinement:
    """The objective of the bounded search: −η at a search value u, each new
    point continued from the nearest one computed and cached in ``evals``."""

    evals: dict[str, dict[str, Any]]
    known: list[tuple[float, dict[str, Any]]]
    inv: Callable[[float], float]
    point: Callable[[float, Any], dict[str, Any]]
    next_x0: Callable[[Mapping[str, Any]], Any]
    save: Callable[[dict[str, dict[str, Any]]], None]
    history: list[tuple[float, float]] = dataclasses.field(default_factory=list)
    count: int = 0
    valid_only: bool = False

    def __call__(self, u: float) -> float:
        x = self.inv(float(u))
        k = repr(x)
        if k in self.evals:
            rec = dict(self.evals[k])
            rec["x_end"] = None if rec["x_end"] is None else np.asarray(rec["x_end"])
        else:
            near = min(self.known, key=lambda t: abs(t[0] - u))[1]
            rec = self.point(x, self.next_x0(near))
            stored = _metrics(rec)
            stored["x_end"] = None if rec["x_end"] is None else rec["x_end"].tolist()
            self.evals[k] = stored
            self.save(self.evals)
        self.known.append((float(u), rec))
        self.count += 1
        self.history.append((x, float(rec["efficiency"])))
        return _objective_value(rec, self.valid_only)


def optimize(
    case: CaseLike,
    over: str = "beta",
    bounds: tuple[float, float] | None = None,
    *,
    n_seed: int = 9,
    scale: str = "auto",
    xtol: float = 1e-3,
    store: str | os.PathLike[str] | None = None,
    overwrite: bool = False,
    scheduler: str | None = None,
    dask_local: int | None = None,
    workers: int | None = None,
    progress: ProgressCallback | bool | None = None,
    solver: SolverOptions | None = None,
    max_retries: int = DEFAULT_MAX_RETRIES,
    valid_only: bool = False,
    method: str | None = None,
    orbit_options: OrbitOptions | None = None,
    chain_length: int = 3,
) -> OptimumResult:
    """Maximise the efficiency η over one parameter.

    A coarse seed sweep of ``n_seed`` points over ``bounds`` (run like
    :func:`sweep`, in parallel, stored in ``store``) picks the best grid
    point; then a bounded scalar search (``scipy.optimize.minimize_scalar``,
    method ``"bounded"``) between its two neighbours, on log x or on x,
    refines it. Each refinement point starts from the final state of the
    nearest point already computed (continuation). With ``store``, each
    evaluation and the result are cached in the store's metadata; a rerun
    returns the cached optimum, and an interrupted search resumes.

    Parameters
    ----------
    case
        As in :func:`sweep` (its ``[sweep]`` table is ignored).
    over
        Parameter name as in a ``[sweep]`` table (``beta``, ``alpha``,
        ``q_i``, ``s_plus``, ``u_star``, ``pairs.1.beta``, ...).
    bounds
        Search interval; default (0.05, 50) for ``beta``, required otherwise.
    n_seed
        Points of the seed sweep (>= 3).
    scale
        ``"log"``, ``"linear"`` or ``"auto"`` (log when the bounds are
        positive and span a factor 10 or more).
    xtol
        Absolute tolerance of the search variable (log x or x).
    store, overwrite, scheduler, dask_local, workers, progress, solver, max_retries
        As in :func:`sweep`.
    valid_only
        ``True``: rank only points inside the cubic model's validity range
        (the optimum is valid, or a ``ValueError`` says none was found);
        ``False`` (default): rank every fluttering point, and flag an invalid
        optimum (``OptimumResult.valid``) with a
        :class:`~piezoflag.analysis.feedback.ResultWarning`.
    method, orbit_options
        As in :func:`sweep`: ``"shooting"`` computes the seed sweep and every
        search point as a periodic orbit continued from the nearest point
        computed (a failed or unstable orbit falls back to time marching).
    chain_length
        Seed points per continuation chain (≥ 1, default 3; workers share the
        chains): ``n_seed`` on one worker starts from scratch once only.

    Returns
    -------
    OptimumResult

    Examples
    --------
    >>> from piezoflag import StandardCircuit
    >>> flag = FlagParams(u_star=14.5, m_star=0.67, h_star=0.3, n_modes=4)
    >>> pairs = (ElectrodePair(circuit=StandardCircuit(alpha=0.065, beta=1.0)),)
    >>> opts = SolverOptions(dt=0.02, t_max=300.0, saturation_tol=1e-4)
    >>> r = optimize((flag, pairs, opts), "beta", (0.2, 5.0), n_seed=5,
    ...              xtol=0.02, workers=1, progress=False)
    >>> 0.2 < r.x_opt < 5.0, r.eta_max > 0
    (True, True)
    """
    from scipy.optimize import minimize_scalar

    if not isinstance(valid_only, bool):
        raise TypeError(f"valid_only must be True or False (got {valid_only!r}).")
    flag, pairs, opts, _, where = resolve_case(case, solver)
    where = where.replace("[sweep]", "optimize")
    probe = parse_sweep({over: [1.0]}, n_pairs=len(pairs), where=where)
    axis = probe.axes[0]
    lo, hi, scale = _optimize_bounds(where, over, axis, bounds, n_seed, scale, xtol)
    fwd, inv = (math.log, math.exp) if scale == "log" else (_same, _same)
    grid_vals = _seed_grid(lo, hi, n_seed, scale)
    spec = parse_sweep(
        {over: grid_vals, "chain_length": chain_length}, n_pairs=len(pairs), where=where
    )
    if (orbit := resolve_orbit(case, method, orbit_options)) is not None:
        spec = dataclasses.replace(spec, orbit=orbit)
    st = run_sweep(
        flag, pairs, opts, spec, store=store, overwrite=overwrite, where=where,
        scheduler=scheduler, dask_local=dask_local, workers=workers,
        progress=check_progress(progress), label=f"seed {axis.name}",
        max_retries=max_retries,
    )  # fmt: skip
    key = _search_key(axis.name, lo, hi, scale, n_seed, xtol, valid_only)
    cached = st.get_meta("optimum")
    if cached is not None and cached.get("key") == key and "result" in cached:
        out = _cached_optimum(cached["result"], n_seed, (lo, hi), scale, st)
        _warn_invalid_optimum(out)
        return out
    known, seeds, best = _seed_points(st, grid_vals, fwd, valid_only)
    if seeds[best] >= 1.0:
        raise ValueError(_no_seed(where, axis.name, lo, hi, valid_only))
    saved = {} if cached is None or cached.get("key") != key else cached
    objective = _Refinement(
        evals=dict(saved.get("evaluations", {})),
        known=known,
        inv=inv,
        point=functools.partial(
            _one_point, flag, pairs, opts, over, axis.name, where, orbit
        ),
        next_x0=lambda rec: start_of(spec, rec),
        save=lambda evals: st.set_meta("optimum", {"key": key, "evaluations": evals}),
        valid_only=valid_only,
    )
    evals, history = objective.evals, objective.history
    # the bracket: the best seed point's neighbours
    a, b = grid_vals[max(best - 1, 0)], grid_vals[min(best + 1, n_seed - 1)]
    bracket = (fwd(a), fwd(b))
    res = minimize_scalar(
        objective, bounds=bracket, method="bounded", options={"xatol": float(xtol)}
    )
    x_opt, eta_max, rec = _pick_optimum(
        res, evals, inv, seeds, best, grid_vals, st.dataset(), spec.dim_names[0]
    )
    metrics = {k: v for k, v in rec.items() if k != "x_end"}
    out = OptimumResult(
        parameter=axis.name,
        x_opt=x_opt,
        eta_max=eta_max,
        metrics=_metrics(metrics),
        n_evaluations=objective.count,
        n_seed=n_seed,
        bounds=(lo, hi),
        scale=scale,
        history=tuple(history),
        seed=st.dataset(),
        valid=bool(metrics.get("valid", False)),
        valid_only=valid_only,
    )
    st.set_meta("optimum", {"key": key, "evaluations": evals, "result": out.to_dict()})
    _warn_invalid_optimum(out)
    return out


def _search_key(
    over: str,
    lo: float,
    hi: float,
    scale: str,
    n_seed: int,
    xtol: float,
    valid_only: bool,
) -> dict[str, Any]:
    """The settings a stored optimum must match to be reused."""
    key: dict[str, Any] = {
        "over": over,
        "bounds": [lo, hi],
        "scale": scale,
        "n_seed": n_seed,
        "xtol": float(xtol),
    }
    if valid_only:  # absent otherwise: the key of earlier stores still matches
        key["valid_only"] = True
    return key


def _no_seed(where: str, over: str, lo: float, hi: float, valid_only: bool) -> str:
    """The one-line error when no seed point is usable."""
    return (
        f"{where}: no seed point over {over} in [{lo}, {hi}] gave a "
        "fluttering, saturated"
        + (", valid" if valid_only else "")
        + " cycle; widen or move the bounds"
        + (" (or drop valid_only / --valid-only)." if valid_only else ".")
    )


def _seed_grid(lo: float, hi: float, n_seed: int, scale: str) -> list[float]:
    """The seed sweep's values: log- or linearly spaced over [lo, hi]."""
    grid = (
        np.geomspace(lo, hi, n_seed) if scale == "log" else np.linspace(lo, hi, n_seed)
    )
    return [float(g) for g in grid]


def _pick_optimum(
    res: Any,
    evals: dict[str, Any],
    inv: Callable[[float], float],
    seeds: Any,
    best: int,
    grid_vals: list[float],
    seed: Any,
    dim: str,
) -> tuple[float, float, dict[str, Any]]:
    """(x_opt, η_max, record) of the scalar search ``res``, or of the best
    seed point when the search found nothing better."""
    x_opt = inv(float(res.x))
    if -res.fun > -seeds[best]:
        return x_opt, float(-res.fun), dict(evals[repr(x_opt)])
    rec = {k: v for k, v in seed.isel({dim: best}).items()}
    rec = {k: _scalar(v.values) for k, v in rec.items() if k not in ("done",)}
    return grid_vals[best], -seeds[best], rec


def _warn_invalid_optimum(out: OptimumResult) -> None:
    """Flag an optimum outside the validity range (never silently)."""
    if out.valid:
        return
    m = out.metrics
    warnings.warn(
        f"optimize: the optimum {out.parameter} = {out.x_opt:.6g} (eta = "
        f"{out.eta_max:.6g}) is outside the model's validity (peak-to-peak A "
        f"{m.get('amplitude', math.nan):.3f}, max tip slope "
        f"{m.get('tip_slope_max', math.nan):.3f}; piezoflag.analysis.validity); "
        "pass valid_only=True (--valid-only) to search only valid points.",
        ResultWarning,
        stacklevel=3,
    )


def _status_name(code: int) -> str:
    return STATUS_NAMES[code] if code >= 0 else "NOT_COMPUTED"


def _scalar(v: np.ndarray) -> Any:
    return v.item() if v.ndim == 0 else v.tolist()
