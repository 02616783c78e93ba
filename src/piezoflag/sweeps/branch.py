"""A branch of periodic orbits as an xarray dataset, in a resumable store.

:func:`branch_dataset` turns a :class:`~piezoflag.analysis.continuation.Branch`
into a self-describing dataset (dim ``point``: the parameter, A, f, P_e, η,
T, stability, the Floquet multipliers, the orbit's state and discrete state;
dim ``bifurcation``: kind, located value, point index; CF ``units`` and
``long_name`` on every variable; parameters, conventions and the package
version in the attributes). :func:`run_branch` continues a branch into a Zarr
store, rewriting it after every point (written to a temporary directory and
renamed into place, so a kill leaves the previous store whole); re-running it
continues from the last stored point (docs/orbits.md §3.4).
:func:`parse_continuation` reads a case file's ``[continuation]`` table (what
``piezoflag continue CASE.toml`` runs: the parameter, its range, the method
and step control, the store and the figure), with the command line's options
over it.
"""

from __future__ import annotations

import dataclasses
import functools
import json
import math
import os
import shutil
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from piezoflag._version import __version__
from piezoflag.analysis.continuation import (
    Branch,
    BranchPoint,
    ContinuationOptions,
    continue_orbits,
    get_parameter,
    set_parameter,
)
from piezoflag.analysis.limit_cycle import CONVENTIONS, params_dict
from piezoflag.analysis.orbits import OrbitOptions, PeriodicOrbit
from piezoflag.circuits.electrode import ElectrodePair
from piezoflag.integrate.variational import Discrete
from piezoflag.model.system import FlagSystem
from piezoflag.params.flag import FlagParams
from piezoflag.params.options import SolverOptions

__all__ = [
    "BRANCH_FORMAT",
    "ContinuationPlan",
    "branch_dataset",
    "linear_threshold",
    "parse_continuation",
    "read_branch",
    "run_branch",
]

#: Format tag of a branch store (attrs["format"]).
BRANCH_FORMAT = "piezoflag-branch-1"

_METRICS = {
    "amplitude": ("peak-to-peak excursion of y(1, t)", "L"),
    "frequency": ("flapping frequency", "U_inf/L"),
    "power": ("harvested power P_e", "mu U_inf^3"),
    "efficiency": ("efficiency eta = P_e / (1/2 M* A)", "1"),
    "switch_loss": ("mean power lost in the switches", "mu U_inf^3"),
    "tip_slope_max": ("max |y'(1)| over the period", "1"),
}


#: Keys of a ``[continuation]`` table besides ContinuationOptions' fields.
_PLAN_KEYS = ("param", "from", "to", "store", "figure", "switch")
_OPTION_KEYS = tuple(f.name for f in dataclasses.fields(ContinuationOptions) if f.init)


@dataclass(frozen=True, kw_only=True, slots=True)
class ContinuationPlan:
    """What ``piezoflag continue`` runs: a parsed ``[continuation]`` table.

    Parameters
    ----------
    param
        The case parameter continued (``u_star``, ``beta``, …; docs/orbits.md
        §3.1).
    start, stop
        The range: the branch starts at ``start`` (TOML key ``from``) and runs
        towards ``stop`` (``to``).
    store
        The branch store (``.zarr``); ``None``: the caller's default.
    figure
        Where the diagram goes: a path (with a suffix: that file; without:
        ``.png`` and ``.pdf``), ``None`` for ``<store stem>.png/.pdf`` beside
        the store, ``False`` for none.
    switch
        Switch to the period-2 branch at each period doubling (§3.6).
    options
        Method and step control.
    """

    param: str
    start: float
    stop: float
    store: str | None = None
    figure: str | bool | None = None
    switch: bool = False
    options: ContinuationOptions = dataclasses.field(
        default_factory=ContinuationOptions
    )


def _number(table: Mapping[str, Any], key: str, where: str) -> float:
    v = table[key]
    if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
        raise ValueError(f"{where}: {key} must be a finite number (got {key}={v!r}).")
    return float(v)


def parse_continuation(
    table: Mapping[str, Any] | None,
    overrides: Mapping[str, Any] | None = None,
    where: str = "[continuation]",
) -> ContinuationPlan:
    """A :class:`ContinuationPlan` from a ``[continuation]`` table, each key
    replaced by ``overrides[key]`` where that is not ``None`` (the command
    line over the file).

    Keys: ``param``, ``from``, ``to`` (required, from either), ``store``,
    ``figure`` (a path, or ``false``), ``switch`` and the fields of
    :class:`~piezoflag.analysis.continuation.ContinuationOptions`
    (``method``, ``step``, ``min_step``, ``max_step``, ``max_points``,
    ``corrector_iter``, ``min_amplitude``). A ``step`` above ``max_step`` is
    lowered to it.

    Examples
    --------
    >>> plan = parse_continuation({"param": "u_star", "from": 12.7, "to": 16.0,
    ...     "max_step": 0.1}, {"to": 15.0})
    >>> plan.stop, plan.options.max_step, plan.figure is None
    (15.0, 0.1, True)
    >>> parse_continuation({"param": "u_star", "from": 12.7})
    Traceback (most recent call last):
    ...
    ValueError: [continuation]: missing to; give to = <number> in the case file or --to.
    """
    if table is None:
        table = {}
    if not isinstance(table, Mapping):
        raise TypeError(f"{where} must be a table (got {type(table).__name__}).")
    unknown = sorted(set(table) - set(_PLAN_KEYS) - set(_OPTION_KEYS))
    if unknown:
        raise ValueError(
            f"{where}: unknown key(s) {', '.join(map(repr, unknown))}; valid keys: "
            f"{', '.join(_PLAN_KEYS + _OPTION_KEYS)}."
        )
    merged = dict(table)
    for k, v in (overrides or {}).items():
        if v is not None:
            merged[k] = v
    for key, opt in (("param", "--param"), ("from", "--from"), ("to", "--to")):
        if key not in merged:
            hint = f"{key} = <name>" if key == "param" else f"{key} = <number>"
            raise ValueError(
                f"{where}: missing {key}; give {hint} in the case file or {opt}."
            )
    param = merged["param"]
    if not isinstance(param, str) or not param:
        raise ValueError(f"{where}: param must be a parameter name (got {param!r}).")
    start, stop = _number(merged, "from", where), _number(merged, "to", where)
    if start == stop:
        raise ValueError(
            f"{where}: from and to must differ (got from = to = {start!r})."
        )
    store = merged.get("store")
    if store is not None and (not isinstance(store, str) or not store):
        raise ValueError(f"{where}: store must be a path (got store={store!r}).")
    figure = merged.get("figure")
    if figure is True:
        figure = None
    if (
        figure is not None
        and figure is not False
        and (not isinstance(figure, str) or not figure)
    ):
        raise ValueError(
            f"{where}: figure must be a path or false (got figure={figure!r})."
        )
    switch = merged.get("switch", False)
    if not isinstance(switch, bool):
        raise ValueError(f"{where}: switch must be true or false (got {switch!r}).")
    opts = {k: merged[k] for k in _OPTION_KEYS if k in merged}
    if "step" in opts:
        top = opts.get("max_step", ContinuationOptions().max_step)
        if isinstance(top, int | float) and isinstance(opts["step"], int | float):
            opts["step"] = min(opts["step"], top)
    try:
        co = ContinuationOptions(**opts)
    except (ValueError, TypeError) as exc:
        raise type(exc)(f"{where}: {exc}") from None
    return ContinuationPlan(
        param=param,
        start=start,
        stop=stop,
        store=store,
        figure=figure,
        switch=switch,
        options=co,
    )


def linear_threshold(
    flag: FlagParams, pairs: tuple[ElectrodePair, ...], param: str
) -> float:
    """The linear flutter threshold U*_c of the case (docs/model.md §7.6) when
    ``param`` is ``u_star``; NaN otherwise (the continuation's ``hopf``
    label then locates the threshold in that parameter) or when the flag has
    no threshold in the scan.

    Examples
    --------
    >>> flag = FlagParams(u_star=14.5, m_star=0.67, h_star=0.3, n_modes=4)
    >>> 12.5 < linear_threshold(flag, (), "u_star") < 12.7
    True
    """
    if param != "u_star":
        return math.nan
    from piezoflag.errors import PiezoflagError
    from piezoflag.model.stability import critical_velocity

    try:
        return float(critical_velocity(flag, pairs).u_star_c)
    except PiezoflagError:
        return math.nan


def _point_row(p: BranchPoint) -> dict[str, Any]:
    o = p.orbit
    lc = o.cycle
    row: dict[str, Any] = {
        name: float(getattr(lc, name)) if lc is not None else math.nan
        for name in _METRICS
    }
    row.update(
        period=o.period,
        stable=o.stable,
        newton_residual=o.newton_residual,
        max_multiplier=o.max_multiplier,
        trivial_multiplier_error=abs(o.trivial_multiplier - 1.0),
        growth_rate=p.growth_rate,
        dlambda_ds=p.dlambda_ds,
        multiplicity=o.multiplicity,
        dt=o.dt,
    )
    return row


def branch_dataset(
    branch: Branch,
    options: SolverOptions | None = None,
    *,
    threshold: float = math.nan,
) -> Any:
    """The branch as an ``xarray.Dataset`` (see the module docstring);
    ``threshold`` (:func:`linear_threshold`) is stored as
    ``attrs["linear_threshold"]`` (NaN: the located ``hopf`` label's value,
    if the branch has one).

    Examples
    --------
    >>> from piezoflag.analysis.continuation import Branch
    >>> flag = FlagParams(u_star=14.5, m_star=0.67, h_star=0.3, n_modes=4)
    >>> ds = branch_dataset(Branch(param="u_star", method="natural", points=(),
    ...     bifurcations=(), status="no_start", message="", flag=flag))
    >>> ds.sizes["point"], ds.attrs["param"]
    (0, 'u_star')
    """
    import xarray as xr

    pts = branch.points
    n = len(pts)
    rows = [_point_row(p) for p in pts]
    sysm = FlagSystem(branch.flag, branch.pairs)
    n_state = sysm.n_state
    p1 = max(sysm.n_pairs, 1)
    n_mu = max((p.orbit.floquet.size for p in pts), default=0)
    mu = np.full((n, n_mu), complex(math.nan, math.nan))
    x0 = np.full((n, n_state), math.nan)
    mode = np.zeros((n, p1), dtype=np.int64)
    pr = np.zeros((n, p1, Discrete.fresh(0).pr.shape[1]))
    sw = np.zeros((n, p1, Discrete.fresh(0).sw.shape[1]))
    for k, p in enumerate(pts):
        f = p.orbit.floquet
        mu[k, : f.size] = f
        x0[k] = p.orbit.x0
        mode[k] = p.orbit.discrete.mode
        pr[k] = p.orbit.discrete.pr
        sw[k] = p.orbit.discrete.sw
    pname = branch.param
    data: dict[str, Any] = {}
    for name, (long, units) in _METRICS.items():
        data[name] = (
            "point",
            [r[name] for r in rows],
            {"long_name": long, "units": units},
        )
    extra = {
        "period": ("period T of the orbit", "L/U_inf"),
        "stable": ("every non-trivial Floquet multiplier inside |mu| = 1", "1"),
        "newton_residual": ("max |x(T) - x(0)| and |y(1)| at the section", "1"),
        "max_multiplier": ("largest modulus of the non-trivial multipliers", "1"),
        "trivial_multiplier_error": ("|mu_trivial - 1|", "1"),
        "growth_rate": ("leading linear growth rate of the rest state", "U_inf/L"),
        "dlambda_ds": ("parameter component of the unit branch tangent", "1"),
        "multiplicity": ("up-crossings of y(1) per period", "1"),
        "dt": ("time step of the shooting", "L/U_inf"),
    }
    for name, (long, units) in extra.items():
        data[name] = (
            "point",
            [r[name] for r in rows],
            {"long_name": long, "units": units},
        )
    data["floquet_re"] = (
        ("point", "multiplier"),
        mu.real,
        {
            "long_name": "Floquet multipliers, real part (decreasing modulus)",
            "units": "1",
        },
    )
    data["floquet_im"] = (
        ("point", "multiplier"),
        mu.imag,
        {"long_name": "Floquet multipliers, imaginary part", "units": "1"},
    )
    data["x0"] = (
        ("point", "state"),
        x0,
        {"long_name": "orbit state at the section y(1) = 0 rising", "units": "1"},
    )
    data["mode"] = (
        ("point", "pair"),
        mode,
        {"long_name": "circuit mode at the section", "units": "1"},
    )
    data["pair_state"] = (
        ("point", "pair", "pr_col"),
        pr,
        {"long_name": "event runtime columns at the section", "units": "1"},
    )
    data["law_state"] = (
        ("point", "pair", "sw_col"),
        sw,
        {
            "long_name": "switching-law memory at the section (inf: no switch "
            "scheduled; -1e300: no extremum yet)",
            "units": "1",
        },
    )
    bifs = branch.bifurcations
    data["bifurcation_kind"] = (
        "bifurcation",
        [b.kind for b in bifs],
        {"long_name": "bifurcation label", "units": "1"},
    )
    data["bifurcation_value"] = (
        "bifurcation",
        [b.value for b in bifs],
        {"long_name": f"located {pname} of the bifurcation", "units": "1"},
    )
    data["bifurcation_point"] = (
        "bifurcation",
        [b.index for b in bifs],
        {"long_name": "index of the branch point after it", "units": "1"},
    )
    coords = {
        pname: (
            "point",
            [p.value for p in pts],
            {"long_name": f"continuation parameter {pname}", "units": "1"},
        )
    }
    attrs = {
        "format": BRANCH_FORMAT,
        "param": pname,
        "method": branch.method,
        "status": branch.status,
        "message": branch.message,
        "parameters": json.dumps(params_dict(branch.flag, branch.pairs)),
        "solver": json.dumps({} if options is None else {"dt": options.dt}),
        "conventions": json.dumps(CONVENTIONS),
        "phase_condition": "y(1) = 0 with dy(1)/dt > 0",
        "label": branch.label,
        "parent": branch.parent,
        "linear_threshold": float(threshold),
        "version": __version__,
    }
    return _with_threshold(xr.Dataset(data, coords=coords, attrs=attrs))


def _with_threshold(ds: Any) -> Any:
    """``attrs["linear_threshold"]`` from the ``hopf`` label where none was
    computed (a parameter other than U*)."""
    thr = float(ds.attrs.get("linear_threshold", math.nan))
    if not math.isfinite(thr) and "bifurcation_kind" in ds:
        hopf = [
            float(v)
            for k, v in zip(
                ds["bifurcation_kind"].values,
                ds["bifurcation_value"].values,
                strict=True,
            )
            if str(k) == "hopf"
        ]
        if hopf:
            ds.attrs["linear_threshold"] = hopf[0]
    return ds


def read_branch(path: str | os.PathLike[str], group: str | None = None) -> Any:
    """Open a branch store written by :func:`run_branch` (loaded in memory):
    the primary branch, or with ``group`` a branch switched from it (its
    ``attrs["switched"]`` lists them, e.g. ``"period_doubling_1"``)."""
    import xarray as xr

    p = Path(path)
    if not p.exists():
        raise ValueError(f"no branch store at {os.fspath(p)!r}.")
    if group is not None and not (p / group).is_dir():
        raise ValueError(f"no switched branch {group!r} in {os.fspath(p)!r}.")
    ds = xr.open_zarr(p, group=group, consolidated=False).load()
    if ds.attrs.get("format") != BRANCH_FORMAT:
        raise ValueError(f"{os.fspath(p)!r} is not a piezoflag branch store.")
    return ds


def _write(ds: Any, path: Path) -> None:
    """Write to a temporary sibling, then rename into place."""
    tmp = path.with_name(path.name + ".tmp")
    if tmp.exists():
        shutil.rmtree(tmp)
    ds.to_zarr(tmp, mode="w", consolidated=False)
    old = path.with_name(path.name + ".old")
    if path.exists():
        os.replace(path, old)
    os.replace(tmp, path)
    if old.exists():
        shutil.rmtree(old)


def _resume_guess(
    ds: Any, flag: FlagParams, pairs: tuple[ElectrodePair, ...], param: str
) -> tuple[float, PeriodicOrbit] | None:
    """The last stored point as (value, guess orbit), or None if empty."""
    if ds.sizes.get("point", 0) == 0:
        return None
    k = ds.sizes["point"] - 1
    value = float(ds[param].values[k])
    f, p = set_parameter(flag, pairs, param, value)
    sysm = FlagSystem(f, p)
    disc = Discrete(
        mode=ds["mode"].values[k].astype(np.int64),
        pr=ds["pair_state"].values[k].copy(),
        sw=ds["law_state"].values[k].copy(),
    )
    guess = PeriodicOrbit.from_state(
        sysm,
        ds["x0"].values[k],
        float(ds["period"].values[k]),
        int(ds["multiplicity"].values[k]),
        disc,
    )
    return value, guess


def _appended(prev_ds: Any, ds: Any) -> Any:
    """``ds`` (the branch resumed from ``prev_ds``'s last point) after the
    stored points of ``prev_ds`` but its last, with both bifurcation lists."""
    import xarray as xr

    if prev_ds is None or not prev_ds.sizes.get("point", 0):
        return ds

    def split(d: Any) -> tuple[Any, Any]:
        bif = [v for v in d.data_vars if "bifurcation" in d[v].dims]
        return d.drop_vars(bif), d[bif]

    n_old = prev_ds.sizes["point"] - 1
    old_pts, old_bif = split(prev_ds.isel(point=slice(0, n_old)))
    new_pts, new_bif = split(ds)
    # the resumed branch counts its points from the last stored one
    k = new_bif["bifurcation_point"]
    new_bif = new_bif.assign(bifurcation_point=k.copy(data=k.values + n_old))
    pts = xr.concat(
        [old_pts, new_pts],
        dim="point",
        data_vars="all",
        coords="minimal",
        join="outer",
        fill_value=np.nan,
    )
    bif = xr.concat([old_bif, new_bif], dim="bifurcation")
    merged = xr.merge([pts, bif], combine_attrs="override")
    merged.attrs.update(ds.attrs)
    return _with_threshold(merged)


def run_branch(
    store: str | os.PathLike[str],
    flag: FlagParams,
    pairs: tuple[ElectrodePair, ...],
    param: str,
    start: float,
    stop: float,
    *,
    options: SolverOptions | None = None,
    continuation: ContinuationOptions | None = None,
    orbit_options: OrbitOptions | None = None,
    switch: bool = False,
) -> Any:
    """Continue the branch into ``store`` (a ``.zarr`` directory); resumable.

    A store that exists must hold the same case and parameter: the branch
    continues from its last point towards ``stop`` and the new points are
    appended. Without one, the branch starts at ``start``; if there is no
    cycle there (e.g. U* below the flutter threshold), it starts at ``stop``
    and runs back towards ``start``.

    With ``switch``, at each period doubling found the period-2T branch is
    started (:func:`~piezoflag.analysis.branch_switching.switch_period_doubling`)
    and continued towards the end of the range where the period-T orbit is
    unstable; it is stored beside the primary branch as the Zarr group
    ``period_doubling_<k>`` (read it with ``read_branch(store, group)``;
    the primary's ``attrs["switched"]`` lists the groups and their status).

    Returns
    -------
    xarray.Dataset
        The whole branch, as stored.
    """
    path = Path(store)
    get_parameter(flag, pairs, param)
    requested = json.dumps([float(start), float(stop)])
    prev_ds = None
    guess: PeriodicOrbit | None = None
    prev_points: tuple[BranchPoint, ...] = ()
    if path.exists():
        prev_ds = read_branch(path)
        want = json.dumps(params_dict(flag, pairs))
        same = prev_ds.attrs.get("parameters") == want
        if not same or prev_ds.attrs.get("param") != param:
            raise ValueError(
                f"{os.fspath(path)!r} holds another case or parameter (param="
                f"{prev_ds.attrs.get('param')!r}); give a new --store or delete it."
            )
        res = _resume_guess(prev_ds, flag, pairs, param)
        if res is not None:
            last, guess = res
            # the same range again: towards the end it was running to (the
            # far end when it started there: no orbit at `start`)
            same = prev_ds.attrs.get("range") == requested
            target = float(prev_ds.attrs.get("target", stop)) if same else stop
            finished = prev_ds.attrs.get("status") in ("done", "hopf")
            if finished and (same or abs(last - stop) <= 1e-7 * abs(stop)):
                return prev_ds
            # max_points counts the whole branch: the stored points, then the
            # new ones after the last stored point (re-solved as the start)
            co = continuation or ContinuationOptions()
            left = co.max_points - prev_ds.sizes["point"] + 1
            if left < 2:
                return prev_ds
            continuation = dataclasses.replace(co, max_points=left)
            start, stop = last, target
        else:
            prev_ds = None
    span_attrs: dict[str, Any] = {"range": requested, "target": stop}
    threshold = linear_threshold(flag, tuple(pairs), param)
    f0, p0 = set_parameter(flag, pairs, param, start)
    written: list[BranchPoint] = list(prev_points)

    def save(branch: Branch) -> Any:
        ds = _appended(prev_ds, branch_dataset(branch, options, threshold=threshold))
        ds.attrs.update(span_attrs)
        _write(ds, path)
        return ds

    def on_point(point: BranchPoint) -> None:
        written.append(point)
        save(
            Branch(
                param=param,
                method="running",
                points=tuple(written),
                bifurcations=(),
                status="running",
                message="in progress",
                flag=flag,
                pairs=tuple(pairs),
            )
        )

    run = functools.partial(
        continue_orbits,
        options=options,
        continuation=continuation,
        orbit_options=orbit_options,
        callback=on_point,
    )
    branch = run(f0, p0, param, start, stop, guess=guess)
    if branch.status == "no_start" and guess is None:
        written.clear()  # no orbit at the start: from the other end
        span_attrs["target"] = start
        f1, p1 = set_parameter(flag, pairs, param, stop)
        branch = run(f1, p1, param, stop, start)
    branch = Branch(
        param=param,
        method=branch.method,
        points=branch.points,
        bifurcations=branch.bifurcations,
        status=branch.status,
        message=branch.message,
        flag=flag,
        pairs=tuple(pairs),
    )
    ds = save(branch)
    if switch:
        ds = _switch_all(
            path,
            ds,
            branch,
            (start, stop),
            (options, continuation, orbit_options),
            threshold,
        )
    return ds


def _switch_all(
    path: Path,
    ds: Any,
    branch: Branch,
    ends: tuple[float, float],
    settings: tuple[
        SolverOptions | None, ContinuationOptions | None, OrbitOptions | None
    ],
    threshold: float,
) -> Any:
    """Switch at every period doubling of ``branch``; write each switched
    branch as a group of the store and list them in the primary's attrs."""
    from piezoflag.analysis.branch_switching import switch_period_doubling

    options, continuation, orbit_options = settings

    done: list[dict[str, Any]] = []
    pds = [b for b in branch.bifurcations if b.kind == "period_doubling"]
    for k, bif in enumerate(pds, start=1):
        a, b = branch.points[bif.index - 1], branch.points[bif.index]
        unstable = b if not b.orbit.stable else a
        # the period-2T orbits exist (supercritical doubling) where the
        # period-T orbit is unstable: continue towards that end of the range
        side = 1.0 if unstable.value > bif.value else -1.0
        stop = max(ends) if side > 0 else min(ends)
        label = f"period_doubling_{k}"
        res = switch_period_doubling(
            branch,
            bif,
            stop,
            options=options,
            continuation=continuation,
            orbit_options=orbit_options,
            label=label,
        )
        entry = {
            "group": label,
            "status": res.status,
            "value": res.value_pd,
            "message": res.message,
        }
        if res.branch is not None:
            sub = branch_dataset(res.branch, options, threshold=threshold)
            sub.to_zarr(path, group=label, mode="w", consolidated=False)
        done.append(entry)
    ds.attrs["switched"] = json.dumps(done)
    # the primary's attributes only (its arrays are already in place)
    import zarr

    root = zarr.open_group(str(path), mode="a")
    root.attrs["switched"] = ds.attrs["switched"]
    return ds
