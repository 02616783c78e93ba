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
import os
from pathlib import Path
from typing import Any

import xarray as xr

from piezoflag._version import __version__
from piezoflag.analysis.feedback import (
    ProgressCallback,
    check_progress,
)
from piezoflag.analysis.limit_cycle import CONVENTIONS, params_dict
from piezoflag.analysis.orbits import OrbitOptions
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
    warn_doubtful_points,
)
from piezoflag.sweeps.executors import (
    check_backend_options,
    make_backend,
)
from piezoflag.sweeps.shooting import METHODS, parse_orbit
from piezoflag.sweeps.spec import SweepSpec, parse_sweep, validate_points
from piezoflag.sweeps.store import (
    STORE_FORMAT,
    StoreDamagedError,
    SweepStore,
    open_store,
)

__all__ = [
    "StoreDamagedError",
    "SweepIncomplete",
    "open_store",
    "sweep",
]

CaseLike = Case | str | os.PathLike[str] | tuple[Any, ...]


# ---------------------------------------------------------------------------
# Inputs
# ---------------------------------------------------------------------------


def resolve_case(
    case: CaseLike, solver: SolverOptions | None
) -> tuple[FlagParams, tuple[ElectrodePair, ...], SolverOptions, dict[str, Any], str]:
    """(flag, pairs, solver, [sweep] table, where) of any case-like input."""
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


def resolve_orbit(
    case: CaseLike, method: str | None, orbit_options: OrbitOptions | None
) -> OrbitOptions | None:
    """Newton's options of a sweep by shooting, ``None`` for time marching.

    ``method`` (``"marching"``/``"shooting"``) and ``orbit_options`` override
    the case's ``[orbit]`` table (:func:`~piezoflag.sweeps.shooting.parse_orbit`).
    """
    if isinstance(case, str | os.PathLike):
        case = load_case(case)
    table = dict(case.orbit) if isinstance(case, Case) else {}
    where = f"{case.source} [orbit]" if isinstance(case, Case) else "sweep()"
    if method is not None:
        if method not in METHODS:
            raise ValueError(
                f"method must be 'marching' or 'shooting' (got method={method!r})."
            )
        table["method"] = method
        if method == "marching":
            table = {"method": "marching"}
    if orbit_options is not None:
        if not isinstance(orbit_options, OrbitOptions):
            raise TypeError(
                "orbit_options must be an OrbitOptions "
                f"(got {type(orbit_options).__name__})."
            )
        if table.get("method", "marching") != "shooting":
            raise ValueError(
                "orbit_options only apply to method='shooting' "
                f"(got method={table.get('method', 'marching')!r})."
            )
        return orbit_options
    return parse_orbit(table, where)


#: SolverOptions fields added after stores were first written (issue #13):
#: at their defaults they stay out of the fingerprint, so a store written
#: before them still matches and resumes; any other value is recorded.
_LATER_SOLVER_DEFAULTS: dict[str, Any] = {
    "start": "perturbation",
    "extrapolate": False,
    "scheme": "rk4",
    "saturation_rule": "matches",
}


def _fingerprint(
    flag: FlagParams,
    pairs: tuple[ElectrodePair, ...],
    solver: SolverOptions,
    spec: SweepSpec,
) -> dict[str, Any]:
    """Everything that determines the results; swept entries are nulled."""
    params = params_dict(flag, pairs)
    sol = dataclasses.asdict(solver)
    for key, default in _LATER_SOLVER_DEFAULTS.items():
        if sol.get(key) == default:
            del sol[key]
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


def _n_state(
    flag: FlagParams, n_pairs: int, spec: SweepSpec, n_parts: int | None = None
) -> int:
    """The longest state vector of the sweep's points (x_end is stored padded).

    The full model's state holds 2 (N + 1) values per subdomain, with up to
    2 n_parts + 1 subdomains (split at every electrode end)."""
    n = flag.n_modes
    nodes = flag.n_nodes
    full = flag.model == "full"
    for a in spec.axes:
        if a.target == ("flag", "n_modes"):
            n = max(n, *(int(v) for v in a.values))
        if a.target == ("flag", "n_nodes"):
            nodes = max(nodes, *(int(v) for v in a.values))
        if a.target == ("flag", "model"):
            full = full or "full" in a.values
    if full:
        parts = n_parts if n_parts is not None else n_pairs
        n = max(n, (nodes + 1) * (2 * parts + 1))
    return StateLayout(n, n_pairs).n_state


# ---------------------------------------------------------------------------
# Driver
# ---------------------------------------------------------------------------


def run_sweep(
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
    progress: ProgressCallback | None,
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
        n_state=_n_state(
            flag, len(pairs), spec, sum(len(p.parts) for p in pairs)
        ),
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
    progress: ProgressCallback | bool | None = None,
    overwrite: bool = False,
    solver: SolverOptions | None = None,
    max_points: int | None = None,
    max_retries: int = DEFAULT_MAX_RETRIES,
    method: str | None = None,
    orbit_options: OrbitOptions | None = None,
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
        A callback that receives a
        :class:`~piezoflag.analysis.feedback.ProgressUpdate` (points done,
        failed, invalid) as each point finishes; ``None``/``False``: nothing.
        The command line draws it as a bar
        (:class:`piezoflag.cli.progress.ProgressBar`).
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
    method
        ``"marching"`` (each point a time-marched limit cycle) or
        ``"shooting"`` (each point a periodic orbit continued from its
        neighbour's, with its Floquet data; a point where shooting fails is
        time-marched and flagged ``fallback``; docs/sweeps.md "Sweeps by
        shooting"). Default: the case's ``[orbit] method``, else marching.
    orbit_options
        Newton's options of the shooting (default: the case's ``[orbit]``
        table, else :class:`~piezoflag.analysis.orbits.OrbitOptions()`).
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

    Warns
    -----
    ResultWarning
        Once per call, counting the points outside the model's validity and
        the failed ones (:func:`~piezoflag.analysis.feedback.summary_of_points`).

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
    if isinstance(case, str | os.PathLike):
        case = load_case(case)
    flag, pairs, opts, table, where = resolve_case(case, solver)
    table.update(axes)
    spec = parse_sweep(table, n_pairs=len(pairs), where=where, max_points=max_points)
    orbit = resolve_orbit(case, method, orbit_options)
    if orbit is not None:
        spec = dataclasses.replace(spec, orbit=orbit)
    st = run_sweep(
        flag,
        pairs,
        opts,
        spec,
        store=store,
        overwrite=overwrite,
        scheduler=scheduler,
        dask_local=dask_local,
        workers=workers,
        progress=check_progress(progress),
        where=where,
        max_retries=max_retries,
    )
    ds = st.dataset()
    warn_doubtful_points(ds, "sweep", stacklevel=2)
    return ds


# ---------------------------------------------------------------------------
# Optimum search
# ---------------------------------------------------------------------------

def default_store_path(case_path: str | os.PathLike[str]) -> Path:
    """``<case stem>.zarr`` in the current directory (CLI default)."""
    return Path.cwd() / f"{Path(case_path).stem}.zarr"
