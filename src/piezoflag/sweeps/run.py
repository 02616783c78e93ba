"""Parameter sweeps and optimum search on top of :func:`limit_cycle`.

:func:`sweep` runs a grid of limit-cycle points, described by a case file's
``[sweep]`` table or by keyword axes (:mod:`piezoflag.sweep_axes`), on every
local core, on a Dask cluster, or in this process, and returns an
:class:`xarray.Dataset`:

* dims: the swept parameters (zipped parameters share one dim) and ``pair``
  for the per-pair metrics;
* data variables: every metric of :class:`~piezoflag.limit_cycle.LimitCycle`
  (amplitude, frequency, omega, power, efficiency, switch_loss, power_fluid,
  power_drag, balance_residual, tip_slope_max, tip_angle_max, t_end,
  n_cycles, power_per_pair, switch_loss_per_pair, switches_per_period,
  inversion), the flags saturated/valid/blew_up/fluttering, ``status`` (a
  :class:`~piezoflag.integrate.Status` name, ``"ERROR"`` or
  ``"NOT_COMPUTED"``) and the bookkeeping variables done, compute_count, run
  and compute_time;
* attrs: the fixed parameters, solver options, sweep description and model
  conventions (JSON strings) and the package version.

With ``store=PATH`` every finished point is written to a Zarr store as it
finishes (:mod:`piezoflag.sweep_store`); running the same sweep again
computes only the missing points. :func:`optimize` maximises the efficiency
over one parameter with a coarse seed sweep and a bounded scalar search.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import os
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from piezoflag._version import __version__
from piezoflag.analysis.limit_cycle import CONVENTIONS, params_dict
from piezoflag.case.toml import Case, load_case
from piezoflag.circuits.electrode import ElectrodePair
from piezoflag.model.layout import StateLayout
from piezoflag.params.flag import FlagParams
from piezoflag.params.options import SolverOptions
from piezoflag.sweeps.driver import (
    DEFAULT_MAX_RETRIES,
    SweepIncomplete,
    check_retries,
    drive,
)
from piezoflag.sweeps.driver import next_x0 as _next_x0
from piezoflag.sweeps.executors import (
    check_backend_options,
    is_failed,
    make_backend,
    run_point,
)
from piezoflag.sweeps.spec import SweepSpec, apply_point, parse_sweep, validate_points
from piezoflag.sweeps.store import (
    STATUS_NAMES,
    STORE_FORMAT,
    StoreDamagedError,
    SweepStore,
    open_store,
)

__all__ = [
    "OptimumResult",
    "StoreDamagedError",
    "SweepIncomplete",
    "open_store",
    "optimize",
    "sweep",
]

CaseLike = Case | str | os.PathLike[str] | tuple[Any, ...]


# ---------------------------------------------------------------------------
# Inputs
# ---------------------------------------------------------------------------


def _base(
    case: CaseLike, solver: SolverOptions | None
) -> tuple[FlagParams, tuple[ElectrodePair, ...], SolverOptions, dict[str, Any], str]:
    if isinstance(case, str | os.PathLike):
        case = load_case(case)
    if isinstance(case, Case):
        return (
            case.flag,
            tuple(case.pairs),
            solver or case.solver,
            dict(case.sweep),
            f"{case.source} [sweep]",
        )
    if isinstance(case, tuple) and len(case) in (2, 3):
        flag, pairs = case[0], tuple(case[1])
        opts = solver or (case[2] if len(case) == 3 else SolverOptions())
        if not isinstance(flag, FlagParams) or not all(
            isinstance(p, ElectrodePair) for p in pairs
        ):
            raise TypeError(
                "case must be a Case, a case-file path, or (flag, pairs[, solver]) "
                f"with a FlagParams and ElectrodePair objects (got {case!r})."
            )
        if not isinstance(opts, SolverOptions):
            raise TypeError(f"solver must be a SolverOptions (got {opts!r}).")
        return flag, pairs, opts, {}, "sweep()"
    raise TypeError(
        "case must be a Case, a case-file path, or a tuple (flag, pairs[, solver]) "
        f"(got {type(case).__name__})."
    )


def _fingerprint(
    flag: FlagParams,
    pairs: tuple[ElectrodePair, ...],
    solver: SolverOptions,
    spec: SweepSpec,
) -> dict[str, Any]:
    """Everything that determines the results; swept entries are nulled."""
    params = params_dict(flag, pairs)
    sol = dataclasses.asdict(solver)
    for a in spec.axes:
        t = a.target
        if t[0] == "flag":
            params[t[1]] = None
            if t[1] == "n_modes" and flag.n_quad is None:
                params["n_quad"] = None
        elif t[0] == "solver":
            sol[t[1]] = None
        else:
            for k in range(len(pairs)) if t[1] is None else (t[1],):
                d = params["pairs"][k]
                d[t[2]] = None
                if t[2] in ("s_minus", "s_plus"):
                    d["segments"] = None
                if t[2] == "q_i":
                    d["inversion"] = None
                if t[2] == "circuit":
                    for key in list(d):
                        if key not in ("s_minus", "s_plus", "segments"):
                            d[key] = None
    return {
        "format": STORE_FORMAT,
        "version": __version__,
        "parameters": params,
        "solver": sol,
        "sweep": spec.to_dict(),
        "conventions": dict(CONVENTIONS),
        "n_pairs": len(pairs),
    }


def _n_state(flag: FlagParams, n_pairs: int, spec: SweepSpec) -> int:
    n = flag.n_modes
    for a in spec.axes:
        if a.target == ("flag", "n_modes"):
            n = max(n, *(int(v) for v in a.values))
    return StateLayout(n, n_pairs).n_state


# ---------------------------------------------------------------------------
# Driver
# ---------------------------------------------------------------------------


def _run(
    flag: FlagParams,
    pairs: tuple[ElectrodePair, ...],
    solver: SolverOptions,
    spec: SweepSpec,
    *,
    store: str | os.PathLike[str] | None,
    overwrite: bool,
    scheduler: str | None,
    dask_local: int | None,
    workers: int | None,
    progress: bool,
    where: str,
    label: str = "sweep",
    max_retries: int = DEFAULT_MAX_RETRIES,
) -> SweepStore:
    """Open (or create) the store and compute its missing points.

    The backend is started only when there is something to compute, and is
    torn down at once (workers killed) on an exception or Ctrl-C.
    """
    max_retries = check_retries(max_retries)
    validate_points(flag, pairs, solver, spec, where)
    # check the backend options before touching the store
    check_backend_options(scheduler=scheduler, dask_local=dask_local, workers=workers)
    st = SweepStore(
        store,
        spec=spec,
        fingerprint=_fingerprint(flag, pairs, solver, spec),
        n_pairs=len(pairs),
        n_state=_n_state(flag, len(pairs), spec),
        overwrite=overwrite,
    )
    try:
        drive(
            st,
            (flag, pairs, solver),
            spec,
            make=functools.partial(
                _backend,
                scheduler=scheduler,
                dask_local=dask_local,
                workers=workers,
                n_slots=spec.n_points,
            ),
            progress=progress,
            label=label,
            max_retries=max_retries,
        )
    finally:
        st.release()
    return st


def _backend(n_tasks: int, **kw: Any) -> Any:
    return make_backend(n_tasks=n_tasks, **kw)


def sweep(
    case: CaseLike,
    *,
    store: str | os.PathLike[str] | None = None,
    scheduler: str | None = None,
    dask_local: int | None = None,
    workers: int | None = None,
    progress: bool = True,
    overwrite: bool = False,
    solver: SolverOptions | None = None,
    max_points: int | None = None,
    max_retries: int = DEFAULT_MAX_RETRIES,
    **axes: Any,
) -> xr.Dataset:
    """Run a parameter sweep of limit cycles.

    Parameters
    ----------
    case
        A :class:`~piezoflag.case.Case`, the path of a TOML case file, or a
        tuple ``(flag, pairs)`` / ``(flag, pairs, solver)``. The case's
        ``[sweep]`` table gives the axes.
    store
        Zarr directory written point by point; an existing compatible store
        is resumed (only missing points are computed).
    scheduler
        Address of a Dask scheduler, ``tcp://HOST:PORT``.
    dask_local
        Start a Dask LocalCluster with this many workers.
    workers
        Local process-pool size; default every core; 1 computes in this
        process. Give at most one of scheduler, dask_local and workers.
    progress
        Show a progress bar (stderr) with ETA, points done and failed.
    overwrite
        Replace an existing store that cannot be resumed (made with other
        settings, or whose metadata was edited or lost).
    solver
        Solver options (default: the case's).
    max_points
        Largest grid accepted (default: the ``[sweep]`` table's
        ``max_points``, else 1e6).
    max_retries
        Times a point whose worker died is submitted again before it is
        given up (left not done; :class:`SweepIncomplete` is raised at the
        end).
    **axes
        Sweep axes, added to (and overriding) the case's ``[sweep]`` table:
        ``beta=[...]``, ``beta={"logspace": [0.1, 10, 25]}``,
        ``zip=[("beta", "alpha")]``, ``chain_length=8``,
        ``continuation=True``; dotted names by ``**{"pairs.1.beta": [...]}``.

    Returns
    -------
    xarray.Dataset
        Described in the module docstring.

    Raises
    ------
    ValueError, TypeError
        Malformed sweep, out-of-range values, too many points, incompatible
        or read-only store, another process writing the store.
    StoreDamagedError
        The store's fingerprint was edited, or its finished points belong to
        another fingerprint (a ``ValueError``; ``overwrite=True`` replaces
        it). Damaged points are not an error: they are computed again, with
        a :class:`~piezoflag.sweeps.store.StoreRepairWarning`.
    SweepIncomplete
        Some points were lost with their workers more than ``max_retries``
        times; everything else is stored, and a rerun retries them.

    Examples
    --------
    >>> from piezoflag import StandardCircuit
    >>> flag = FlagParams(u_star=14.5, m_star=0.67, h_star=0.3, n_modes=4)
    >>> pairs = (ElectrodePair(circuit=StandardCircuit(alpha=0.065, beta=1.0)),)
    >>> opts = SolverOptions(dt=0.02, t_max=300.0, saturation_tol=1e-4)
    >>> ds = sweep((flag, pairs, opts), beta=[0.5, 1.0, 2.0], workers=1,
    ...            progress=False)
    >>> ds.efficiency.dims, bool(ds.saturated.all())
    (('beta',), True)
    """
    flag, pairs, opts, table, where = _base(case, solver)
    table.update(axes)
    spec = parse_sweep(table, n_pairs=len(pairs), where=where, max_points=max_points)
    st = _run(
        flag,
        pairs,
        opts,
        spec,
        store=store,
        overwrite=overwrite,
        scheduler=scheduler,
        dask_local=dask_local,
        workers=workers,
        progress=progress,
        where=where,
        max_retries=max_retries,
    )
    return st.dataset()


# ---------------------------------------------------------------------------
# Optimum search
# ---------------------------------------------------------------------------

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
            "version": __version__,
        }


def _metrics(rec: Mapping[str, Any]) -> dict[str, Any]:
    out = {}
    for k, v in rec.items():
        if k in ("x_end", "compute_time"):
            continue
        if isinstance(v, tuple | list):
            v = [float(x) for x in v]
        elif isinstance(v, np.generic):
            v = v.item()
        out[k] = v
    return out


def _objective_value(rec: Mapping[str, Any]) -> float:
    eta = rec["efficiency"]
    if is_failed(rec) or not rec["fluttering"] or eta is None or not math.isfinite(eta):
        return 1.0  # worse than any efficiency (eta <= 1)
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
        bounds = (0.05, 50.0)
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
    x: float,
    x0: Any,
) -> dict[str, Any]:
    """Run the case at ``over`` = x from the state ``x0`` (a search point)."""
    spec = parse_sweep({over: [x]}, n_pairs=len(pairs), where=where)
    return run_point(*apply_point(flag, pairs, opts, spec, {name: x}), x0)


def _seed_points(
    st: Any, grid_vals: list[float], fwd: Callable[[float], float]
) -> tuple[list[tuple[float, dict[str, Any]]], list[float], int]:
    """The seed sweep's records keyed by the search variable, their objective
    values and the index of the best one."""
    known: list[tuple[float, dict[str, Any]]] = []
    for i, g in enumerate(grid_vals):
        rec = dict(st.record((i,)))
        rec["efficiency"] = float(st.mem["efficiency"][i])
        rec["status"] = _status_name(int(st.mem["status"][i]))
        known.append((fwd(g), rec))
    seeds = [_objective_value(r) for _, r in known]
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
        return _objective_value(rec)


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
    progress: bool = True,
    solver: SolverOptions | None = None,
    max_retries: int = DEFAULT_MAX_RETRIES,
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

    flag, pairs, opts, _, where = _base(case, solver)
    where = where.replace("[sweep]", "optimize")
    probe = parse_sweep({over: [1.0]}, n_pairs=len(pairs), where=where)
    axis = probe.axes[0]
    lo, hi, scale = _optimize_bounds(where, over, axis, bounds, n_seed, scale, xtol)
    fwd, inv = (math.log, math.exp) if scale == "log" else (_same, _same)
    grid = (
        np.geomspace(lo, hi, n_seed) if scale == "log" else np.linspace(lo, hi, n_seed)
    )
    grid_vals = [float(g) for g in grid]
    spec = parse_sweep(
        {over: grid_vals, "chain_length": 3}, n_pairs=len(pairs), where=where
    )
    st = _run(
        flag,
        pairs,
        opts,
        spec,
        store=store,
        overwrite=overwrite,
        scheduler=scheduler,
        dask_local=dask_local,
        workers=workers,
        progress=progress,
        where=where,
        label=f"seed {axis.name}",
        max_retries=max_retries,
    )
    key = {
        "over": axis.name,
        "bounds": [lo, hi],
        "scale": scale,
        "n_seed": n_seed,
        "xtol": float(xtol),
    }
    cached = st.get_meta("optimum")
    if cached is not None and cached.get("key") == key and "result" in cached:
        return _cached_optimum(cached["result"], n_seed, (lo, hi), scale, st)
    known, seeds, best = _seed_points(st, grid_vals, fwd)
    if seeds[best] >= 1.0:
        raise ValueError(
            f"{where}: no seed point over {axis.name} in [{lo}, {hi}] gave a "
            "fluttering, saturated cycle; widen or move the bounds."
        )
    saved = {} if cached is None or cached.get("key") != key else cached
    objective = _Refinement(
        evals=dict(saved.get("evaluations", {})),
        known=known,
        inv=inv,
        point=functools.partial(_one_point, flag, pairs, opts, over, axis.name, where),
        next_x0=lambda rec: _next_x0(spec, rec),
        save=lambda evals: st.set_meta("optimum", {"key": key, "evaluations": evals}),
    )
    evals, history = objective.evals, objective.history
    a = grid_vals[max(best - 1, 0)]
    b = grid_vals[min(best + 1, n_seed - 1)]
    res = minimize_scalar(
        objective,
        bounds=(fwd(a), fwd(b)),
        method="bounded",
        options={"xatol": float(xtol)},
    )
    x_opt = inv(float(res.x))
    rec = dict(evals[repr(x_opt)])
    if -res.fun > -seeds[best]:
        eta_max = float(-res.fun)
    else:  # the seed point itself is the best
        x_opt = grid_vals[best]
        eta_max = -seeds[best]
        rec = {k: v for k, v in st.dataset().isel({spec.dim_names[0]: best}).items()}
        rec = {k: _scalar(v.values) for k, v in rec.items() if k not in ("done",)}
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
    )
    st.set_meta("optimum", {"key": key, "evaluations": evals, "result": out.to_dict()})
    return out


def _status_name(code: int) -> str:
    return STATUS_NAMES[code] if code >= 0 else "NOT_COMPUTED"


def _scalar(v: np.ndarray) -> Any:
    return v.item() if v.ndim == 0 else v.tolist()


def default_store_path(case_path: str | os.PathLike[str]) -> Path:
    """``<case stem>.zarr`` in the current directory (CLI default)."""
    return Path.cwd() / f"{Path(case_path).stem}.zarr"
