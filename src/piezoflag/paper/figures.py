"""Data of the seed paper's figures, computed with piezoflag.

Each ``figure_*`` function returns an :class:`xarray.Dataset` that describes
itself: the parameters, the resolution preset, :data:`~piezoflag.limit_cycle.
CONVENTIONS` and the version are stored as attributes, and every point carries
its validity flags (``valid``, ``saturated``, ``blew_up``) so that runs beyond
the cubic model's range are never plotted as if they were good.
:func:`make_figure` computes a figure, writes ``fig<NAME>.nc`` and renders
``fig<NAME>.png``/``.pdf`` through :mod:`piezoflag.plot`.

Figures ([SSHI16] = ``shared/papers/sshi_piezoelectric_flags.tex``; paper
operating point U* = 14.5, M* = 0.67, H* = 0.3, C_d = 1.8, one full-length
pair unless stated):

``1d``  v(t) and θ(L, t), standard and SSHI, open circuit (β = 1e4), α = 0.065.
``2``   η(β), standard / ideal SSHI / resolved SSHI (Γ = 180), α = 0.065,
        Q_i = 1.9, with each optimum and the weak-coupling closed forms.
``3``   phase portraits (θ(L), θ̇(L)) and voltage cycles (θ(L), v) at
        α = 0.05 and 0.5 (β = 0.9 standard, β = 4 SSHI, Q_i = 1.9, Γ = 180).
``4``   η at the optimal β vs α, full-length and optimal electrode, and the
        relative SSHI gain.
``5``   SSHI η(β) for several Q_i at α = 0.25, Γ = 180; η_max and β_opt(Q_i).

The β scans and optimal loads of Figs. 2 and 5 use :func:`piezoflag.sweep.optimize`
(seed sweep + bounded search on ln β); Fig. 4 continues its optima along α
(:func:`piezoflag.paper.optima.fig4_optima`, with
:func:`piezoflag.electrode.optimize_electrode` for the electrode).
"""

from __future__ import annotations

import dataclasses
import json
import math
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from piezoflag._version import __version__
from piezoflag.analysis.electrode import (
    ElectrodePrediction,
    optimal_x,
    predict_electrode,
)
from piezoflag.analysis.feedback import (
    ProgressCallback,
    check_progress,
    report,
    reporting,
    results_quiet,
)
from piezoflag.analysis.limit_cycle import LimitCycle, limit_cycle, params_dict
from piezoflag.circuits.registry import Circuit
from piezoflag.circuits.sshi import SSHICircuit, p_sshi
from piezoflag.circuits.sshi_rlc import SSHIRLCCircuit
from piezoflag.circuits.standard import StandardCircuit, p_standard
from piezoflag.paper.constants import (
    BETA_OPEN,
    FULL,
    GAMMA_LC,
    PAPER_BASE,
    PAPER_TRIGGER,
    Q_I,
    QUICK,
    FigureBase,
    Resolution,
    resolution_options,
)
from piezoflag.paper.datasets import (
    RECORD_KEYS,
    dataset_attrs,
    finish_dataset,
    import_xarray,
    pmap,
    records_to_vars,
    warn_invalid_runs,
)
from piezoflag.paper.metrics import last_cycles_window, spectral_fraction, summarize
from piezoflag.paper.optima import (
    beta_optima,
    fig4_optima,
    full_pair,
    optimum_over_beta,
)
from piezoflag.paper.own_pair import (
    OWN_PAIR_TRIGGER,
    PAIR_BETA_FACTOR,
    phase_lag,
)
from piezoflag.params.flag import FlagParams
from piezoflag.params.options import SolverOptions

__all__ = [
    "EXTRA_FIGURES",
    "FIGURES",
    "FULL",
    "OWN_PAIR_TRIGGER",
    "PAIR_BETA_FACTOR",
    "PAPER_BASE",
    "QUICK",
    "FigureBase",
    "Resolution",
    "figure_1d",
    "figure_2",
    "figure_3",
    "figure_4",
    "figure_5",
    "load_figure_data",
    "make_figure",
    "optimum_over_beta",
    "phase_lag",
    "spectral_fraction",
    "summarize",
]


def _base(base: FigureBase | None) -> FigureBase:
    if base is None:
        return PAPER_BASE
    if not isinstance(base, FigureBase):
        raise TypeError(
            f"base must be a FigureBase or None (got {type(base).__name__}); build "
            "one with FigureBase.from_case or FigureBase.from_device."
        )
    return base


def _record_base(ds: Any, base: FigureBase) -> None:
    """The base parameters and their source in the data's attributes."""
    ds.attrs["base"] = json.dumps(base.to_dict())
    ds.attrs["case_source"] = base.source


# ---------------------------------------------------------------------------
# Figure 1(d): open-circuit time series
# ---------------------------------------------------------------------------


def _series(lc: LimitCycle, n_cycles: int, n_samples: int) -> dict[str, np.ndarray]:
    """Last ``n_cycles`` whole cycles resampled on ``n_samples`` points."""
    sol = lc.solution
    cyc = sol.cycles
    k = max(1, min(n_cycles, len(cyc) - 2))
    t0, t1 = cyc[-1 - k, 0], cyc[-1, 0]
    t = np.linspace(t0, t1, n_samples)
    out = {"t": t - t0}
    for key, arr in (
        ("theta", sol.tip_angle),
        ("theta_dot", sol.tip_angle_rate),
        ("v", sol.voltage[:, 0]),
        ("y_tip", sol.tip_deflection),
    ):
        out[key] = np.interp(t, sol.t, arr)
    return out


def _task_series(
    flag: FlagParams,
    circuit: Circuit,
    options: SolverOptions,
    n_cycles: int,
    n_samples: int,
) -> tuple[dict[str, float], dict[str, Any]]:
    lc = limit_cycle(flag, full_pair(circuit), options)
    rec = summarize(lc)
    ser = _series(lc, n_cycles, n_samples)
    # energy per cycle (claim C5): P_e T, piezo work −(α/U*)∮v dθ (docs/model.md (5.1))
    win, k = last_cycles_window(lc)
    th, v = lc.solution.tip_angle[win], lc.solution.voltage[win, 0]
    loop = float(np.sum(0.5 * (v[1:] + v[:-1]) * np.diff(th)) / max(k, 1))
    period = 1.0 / lc.frequency if lc.frequency > 0 else math.nan
    rec.update(
        period=period,
        energy_harvested=lc.power * period,
        energy_switch=lc.switch_loss * period,
        loop_integral=loop,
        piezo_work=-circuit.alpha / flag.u_star * loop,
        beta=circuit.beta,
        alpha=circuit.alpha,
    )
    return rec, ser


def _open_circuit_options(res: Resolution, circuit: Circuit) -> SolverOptions:
    """Fig. 1(d)'s options: the preset's, from the perturbation start."""
    return dataclasses.replace(resolution_options(res, circuit), start="perturbation")


def figure_1d(res: Resolution = FULL, *, base: FigureBase | None = None) -> Any:
    """Fig. 1(d): v(t) and θ(L,t), standard and SSHI in open circuit.

    Open circuit is β = 1e4 (≫ 1/ω); α = 0.065; SSHI inverts at the extrema
    of θ(L) with γ = exp(−π/(2 Q_i)), Q_i = 1.9 (ideal inversion). ``base``
    gives the flag, α and Q_i instead (default: the paper's).

    The runs start from the small perturbation whatever ``res.start``: the
    open-circuit capacitor keeps the DC voltage that the start's transient
    leaves (its time constant β ≫ t_max): from the mode start it shifted
    the standard run's v(t) by 1.8 % of its range, from the perturbation
    start by 4e-5 of the old runs (measured at FULL; docs/speed.md "The
    whole paper").
    """
    t0 = time.perf_counter()
    b = _base(base)
    flag = b.flag_at(res)
    circs: dict[str, Circuit] = {
        "standard": StandardCircuit(alpha=b.alpha, beta=BETA_OPEN),
        "sshi": SSHICircuit(
            alpha=b.alpha, beta=BETA_OPEN, q_i=b.q_i, trigger=PAPER_TRIGGER
        ),
    }
    tasks = [(flag, c, _open_circuit_options(res, c), 3, 1500) for c in circs.values()]
    out = pmap(_task_series, tasks, res.jobs)
    xr = import_xarray()
    names = list(circs)
    ds = xr.Dataset(
        {
            k: (("circuit", "sample"), np.array([o[1][k] for o in out]))
            for k in ("t", "theta", "theta_dot", "v", "y_tip")
        }
        | {
            k: ("circuit", np.array([o[0][k] for o in out]))
            for k in (*RECORD_KEYS, "period", "energy_harvested", "energy_switch")
        },
        coords={"circuit": names},
    )
    params = {"flag": params_dict(flag, ())} | {
        n: params_dict(flag, full_pair(c))["pairs"][0] for n, c in circs.items()
    }
    ds.attrs = dataset_attrs(
        "1d", "Open-circuit voltage and trailing-edge angle", res, params, t0
    )
    _record_base(ds, b)
    return finish_dataset(ds, time_coords=("t",))


# ---------------------------------------------------------------------------
# Figure 2: efficiency vs load, alpha = 0.065
# ---------------------------------------------------------------------------


def _uncoupled(flag: FlagParams, options: SolverOptions) -> LimitCycle:
    return limit_cycle(flag, (), options)


def _weak_curve(
    pred: ElectrodePrediction, flag: FlagParams, circuit: Circuit, betas: np.ndarray
) -> np.ndarray:
    """Weak-coupling η(β) of the full electrode (docs/model.md (7.8), (6.3))."""
    x = betas * pred.omega
    if isinstance(circuit, SSHICircuit | SSHIRLCCircuit):
        p = np.asarray(p_sshi(x, circuit.gamma_inv), dtype=float)
    else:  # the standard load (the only other circuit of Fig. 2)
        p = np.asarray(p_standard(x), dtype=float)
    power = circuit.alpha**2 * pred.omega * pred.objective_full * p / flag.u_star**2
    return np.asarray(2.0 * power / (flag.m_star * pred.amplitude), dtype=float)


def figure_2(res: Resolution = FULL, *, base: FigureBase | None = None) -> Any:
    """Fig. 2: η(β) for standard, ideal SSHI and resolved SSHI (Γ = 180).

    α = 0.065, Q_i = 1.9. Each curve's optimum is refined by a bounded Brent
    search on ln β between the neighbours of the best grid point; the
    weak-coupling closed forms on the uncoupled cycle are stored alongside.
    ``base`` gives the flag, α, Q_i and Γ instead (default: the paper's); the
    β range [0.1, 30] stays the paper's.
    """
    t0 = time.perf_counter()
    b = _base(base)
    flag, opts = b.flag_at(res), resolution_options(res)
    a, q = b.alpha, b.q_i
    circs: dict[str, Circuit] = {
        "standard": StandardCircuit(alpha=a, beta=1.0),
        "sshi": SSHICircuit(alpha=a, beta=1.0, q_i=q, trigger=PAPER_TRIGGER),
        "sshi_rlc": SSHIRLCCircuit(
            alpha=a, beta=1.0, q_i=q, gamma=b.gamma, trigger=PAPER_TRIGGER
        ),
    }
    out = beta_optima(flag, list(circs.values()), (0.1, 30.0), res, res.n_beta_fig2)
    pred = predict_electrode(flag, circs["standard"], base=_uncoupled(flag, opts))
    fine = np.geomspace(0.1, 30.0, 200)
    xr = import_xarray()
    data = records_to_vars([o[0] for o in out], ("circuit", "beta"), RECORD_KEYS)
    betas = np.array([r["beta"] for r in out[0][0]])
    for k in ("beta", "efficiency", "amplitude", "frequency", "valid"):
        data[f"opt_{k}"] = ("circuit", np.array([o[1][k] for o in out]))
    data["weak_efficiency"] = (
        ("circuit", "beta_fine"),
        np.array([_weak_curve(pred, flag, c, fine) for c in circs.values()]),
    )
    data["weak_beta_opt"] = (
        "circuit",
        np.array([optimal_x(c) / pred.omega for c in circs.values()]),
    )
    ds = xr.Dataset(
        data, coords={"circuit": list(circs), "beta": betas, "beta_fine": fine}
    )
    params = {"flag": params_dict(flag, ())} | {
        n: params_dict(flag, full_pair(c))["pairs"][0] for n, c in circs.items()
    }
    params["uncoupled"] = {
        "omega": pred.omega,
        "amplitude": pred.amplitude,
        "theta_tip_harmonic": float(np.sqrt(pred.objective_full)),
    }
    title = f"Efficiency vs load, alpha = {a:g}"
    ds.attrs = dataset_attrs("2", title, res, params, t0)
    _record_base(ds, b)
    report(done=len(circs) + 1, total=len(circs) + 1)
    return finish_dataset(ds)


# ---------------------------------------------------------------------------
# Figure 3: phase portraits and voltage cycles
# ---------------------------------------------------------------------------

FIG3_RUNS = (
    ("standard", 0.05, 0.9),
    ("sshi_rlc", 0.05, 4.0),
    ("standard", 0.5, 0.9),
    ("sshi_rlc", 0.5, 4.0),
)


def _circuit(
    kind: str,
    alpha: float,
    beta: float,
    q_i: float = Q_I,
    gamma: float = GAMMA_LC,
) -> Circuit:
    """The figures' circuits; the SSHI ones switch on :data:`PAPER_TRIGGER`."""
    if kind == "standard":
        return StandardCircuit(alpha=alpha, beta=beta)
    if kind == "sshi":
        return SSHICircuit(alpha=alpha, beta=beta, q_i=q_i, trigger=PAPER_TRIGGER)
    return SSHIRLCCircuit(
        alpha=alpha, beta=beta, q_i=q_i, gamma=gamma, trigger=PAPER_TRIGGER
    )


def figure_3(res: Resolution = FULL, *, base: FigureBase | None = None) -> Any:
    """Fig. 3: (θ(L), θ̇(L)) and (θ(L), v) cycles at α = 0.05 and 0.5.

    β = 0.9 (standard) and β = 4 (SSHI, Q_i = 1.9, Γ = 180), as in the
    paper. Per cycle: harvested energy E_h = P_e T, switch loss P_s T, the
    loop integral ∮v dθ(L) and the piezoelectric work W = −(α/U*)∮v dθ
    (docs/model.md (5.1): W = E_h + switch loss per cycle). The θ–v loop area is
    therefore the energy that leaves the flag, not the harvested energy.
    ``base`` gives the flag, Q_i and Γ instead (default: the paper's); α and
    β of the four runs stay the paper's.
    """
    t0 = time.perf_counter()
    bb = _base(base)
    flag = bb.flag_at(res)
    circs = [_circuit(k, a, b, bb.q_i, bb.gamma) for k, a, b in FIG3_RUNS]
    out = pmap(
        _task_series,
        [(flag, c, resolution_options(res, c), 2, 1200) for c in circs],
        res.jobs,
    )
    xr = import_xarray()
    labels = [f"{k}_a{a:g}" for k, a, _ in FIG3_RUNS]
    keys = (
        *RECORD_KEYS,
        "period",
        "energy_harvested",
        "energy_switch",
        "loop_integral",
        "piezo_work",
        "beta",
        "alpha",
    )
    ds = xr.Dataset(
        {
            k: (("run", "sample"), np.array([o[1][k] for o in out]))
            for k in ("t", "theta", "theta_dot", "v", "y_tip")
        }
        | {k: ("run", np.array([o[0][k] for o in out])) for k in keys},
        coords={"run": labels, "kind": ("run", [k for k, _, _ in FIG3_RUNS])},
    )
    params = {"flag": params_dict(flag, ())} | {
        lab: params_dict(flag, full_pair(c))["pairs"][0]
        for lab, c in zip(labels, circs, strict=True)
    }
    ds.attrs = dataset_attrs("3", "Phase portraits and voltage cycles", res, params, t0)
    _record_base(ds, bb)
    return finish_dataset(ds, time_coords=("t",))


# ---------------------------------------------------------------------------
# Figure 4: efficiency vs coupling, full-length and optimal electrode
# ---------------------------------------------------------------------------


def _fig4_runs(
    flag: FlagParams, base: FigureBase, res: Resolution, uncoupled: LimitCycle
) -> list[dict[str, Any]]:
    """Fig. 4's optima per (α, circuit), by continuation along α
    (:func:`~piezoflag.paper.optima.fig4_optima`)."""
    chains = {
        k: [_circuit(k, a, 1.0, base.q_i, base.gamma) for a in res.alphas_fig4]
        for k in ("standard", "sshi_rlc")
    }
    return fig4_optima(flag, chains, uncoupled, res)


def figure_4(res: Resolution = FULL, *, base: FigureBase | None = None) -> Any:
    """Fig. 4: η at the optimal β vs α; full-length and optimal electrode.

    For each α and circuit (standard; SSHI with Q_i = 1.9, Γ = 180, switched
    at the extrema of θ(L) as in the paper, :data:`PAPER_TRIGGER`) the load
    is optimised for the full-length pair (parabolic search on ln β), and the
    electrode [s⁻, s⁺] jointly with β by
    :func:`~piezoflag.electrode.optimize_electrode` (at FULL the quadratic
    trust region from two starts per α: the previous α's optimum and the
    bound s⁻ = 0), both by continuation along α from the weak-coupling
    predictor's start (:func:`_fig4_runs`; docs/reproduce.md, "Electrode
    optimisation").
    Panel (b) is η_SSHI/η_std − 1.

    Beside it, the SSHI optimal electrode is rerun with the own-pair trigger
    (extrema of its own Δθ, :data:`OWN_PAIR_TRIGGER`) at its own optimal β
    (:func:`own_pair_optimum`; the electrode is the tip trigger's, not
    searched again): variables ``pair_*`` over ``alpha``, with
    ``pair_sshi_gain`` against the standard optimal electrode, and the lag of
    Δθ behind θ(L) (:func:`phase_lag`) on the uncoupled cycle, over the
    weak-coupling predictor's electrode (``lag_predictor``) and over the
    optimal one (``lag_uncoupled``), and on the two coupled runs
    (``lag_coupled_tip``, ``lag_coupled_pair``).

    ``base`` gives the flag, Q_i and Γ instead (default: the paper's); the α
    axis stays the paper's.
    """
    t0 = time.perf_counter()
    b = _base(base)
    flag, opts = b.flag_at(res), resolution_options(res)
    uncoupled = _uncoupled(flag, opts)
    kinds = ("standard", "sshi_rlc")
    out = _fig4_runs(flag, b, res, uncoupled)
    na, nk = len(res.alphas_fig4), len(kinds)
    xr = import_xarray()
    data: dict[str, Any] = {}
    keys = (*RECORD_KEYS, "beta", "s_minus", "s_plus")
    for k in keys:
        arr = np.array([[o[e][k] for e in ("full", "optimal")] for o in out])
        data[k] = (("alpha", "circuit", "electrode"), arr.reshape(na, nk, 2))
    # limit cycles of each search (the full pair's β; the electrode's, even
    # where the full electrode won)
    data["n_evaluations"] = (
        ("alpha", "circuit", "electrode"),
        np.array([o["n_evaluations"] for o in out], dtype=float).reshape(na, nk, 2),
    )
    for k in ("s_minus", "s_plus", "beta", "efficiency", "efficiency_full"):
        data[f"pred_{k}"] = (
            ("alpha", "circuit"),
            np.array([o["prediction"][k] for o in out]).reshape(na, nk),
        )
    eta = data["efficiency"][1]
    data["sshi_gain"] = (("alpha", "electrode"), eta[:, 1, :] / eta[:, 0, :] - 1.0)
    own = [o for o in out if "own_pair" in o]  # the SSHI tasks, in alpha order
    for k in (*keys, "n_evaluations"):
        data[f"pair_{k}"] = ("alpha", np.array([o["own_pair"][k] for o in own]))
    data["pair_sshi_gain"] = (
        "alpha",
        data["pair_efficiency"][1] / eta[:, 0, 1] - 1.0,
    )
    for k in ("predictor", "uncoupled", "coupled_tip", "coupled_pair"):
        data[f"lag_{k}"] = ("alpha", np.array([o["lag"][k] for o in own]))
    ds = xr.Dataset(
        data,
        coords={
            "alpha": list(res.alphas_fig4),
            "circuit": list(kinds),
            "electrode": ["full", "optimal"],
        },
    )
    params = {
        "flag": params_dict(flag, ()),
        "q_i": b.q_i,
        "gamma": b.gamma,
        "trigger": PAPER_TRIGGER,
        "pair_trigger": OWN_PAIR_TRIGGER,
        "pair_beta_factor": PAIR_BETA_FACTOR,
        "electrode_search": {
            "grid": res.electrode_grid,
            "step": res.electrode_step,
            "maxfev": res.electrode_maxfev,
            "method": res.electrode_method,
            "continuation": "alpha" if res.electrode_method == "quadratic" else "none",
            "edge": res.electrode_edge and res.electrode_method == "quadratic",
            "edge_from": res.electrode_edge_from,
        },
    }
    ds.attrs = dataset_attrs(
        "4", "Efficiency vs coupling; optimal electrode", res, params, t0
    )
    _record_base(ds, b)
    return finish_dataset(ds)


# ---------------------------------------------------------------------------
# Figure 5: SSHI efficiency vs load for several Q_i
# ---------------------------------------------------------------------------


def figure_5(res: Resolution = FULL, *, base: FigureBase | None = None) -> Any:
    """Fig. 5: SSHI η(β) for several Q_i at α = 0.25, Γ = 180.

    Stores η_max and β_opt per Q_i (refined as in Fig. 2) and the
    weak-coupling optimum β = x_opt(γ)/ω of docs/model.md §5.5.4. ``base``
    gives the flag, α (``alpha_fig5``) and Γ instead (default: the paper's);
    the β range and the Q_i axis stay the paper's.
    """
    t0 = time.perf_counter()
    b = _base(base)
    flag, opts = b.flag_at(res), resolution_options(res)
    alpha = b.alpha_fig5
    circs = [
        SSHIRLCCircuit(
            alpha=alpha, beta=1.0, q_i=q, gamma=b.gamma, trigger=PAPER_TRIGGER
        )
        for q in res.q_values_fig5
    ]
    out = beta_optima(flag, circs, (0.3, 60.0), res, res.n_beta_fig5)
    pred = predict_electrode(flag, circs[0], base=_uncoupled(flag, opts))
    xr = import_xarray()
    data = records_to_vars([o[0] for o in out], ("q_i", "beta"), RECORD_KEYS)
    betas = np.array([r["beta"] for r in out[0][0]])
    for k in ("beta", "efficiency", "amplitude", "frequency", "valid"):
        data[f"opt_{k}"] = ("q_i", np.array([o[1][k] for o in out]))
    data["weak_beta_opt"] = (
        "q_i",
        np.array([optimal_x(c) / pred.omega for c in circs]),
    )
    ds = xr.Dataset(data, coords={"q_i": list(res.q_values_fig5), "beta": betas})
    params = {
        "flag": params_dict(flag, ()),
        "alpha": alpha,
        "gamma": b.gamma,
        "circuit": "sshi-rlc",
        "uncoupled_omega": pred.omega,
    }
    ds.attrs = dataset_attrs(
        "5", "SSHI efficiency vs load for several Q_i", res, params, t0
    )
    _record_base(ds, b)
    report(done=len(circs) + 1, total=len(circs) + 1)
    return finish_dataset(ds)


# ---------------------------------------------------------------------------
# Registry and driver
# ---------------------------------------------------------------------------

#: The paper's figures: ``FIGURES[name](res, base=...)`` returns the dataset.
FIGURES: dict[str, Callable[..., Any]] = {
    "1d": figure_1d,
    "2": figure_2,
    "3": figure_3,
    "4": figure_4,
    "5": figure_5,
}


def _figure_bifurcation(res: Resolution) -> Any:
    # imported on use: the continuation is not needed by the paper's figures
    from piezoflag.paper.bifurcation import figure_bifurcation

    return figure_bifurcation(res)


#: Figures beyond the paper drawn by :func:`make_figure` (not part of
#: ``reproduce``, whose figures are the paper's, :data:`FIGURES`); they take
#: no :class:`FigureBase`.
EXTRA_FIGURES: dict[str, Callable[[Resolution], Any]] = {
    "bifurcation": _figure_bifurcation,
}


def load_figure_data(path: str | Path) -> Any:
    """Read a figure's netCDF file back (flags as booleans; older files hold
    them as 0/1 floats)."""
    xr = import_xarray()
    with xr.open_dataset(path) as ds:
        return ds.load()


def _write_netcdf(ds: Any, path: Path) -> None:
    for eng in ("h5netcdf", "netcdf4", "scipy"):
        try:
            ds.to_netcdf(path, engine=eng)
            return
        except (ImportError, ValueError):
            continue
    raise RuntimeError(f"no netCDF engine could write {path}")  # pragma: no cover


def _reusable(old: Any, res: Resolution, base: FigureBase) -> bool:
    """True if the stored data ``old`` were made at ``res`` with ``base`` by
    this version (files without a ``base`` attribute predate own-case
    figures: they hold the paper's values)."""
    want = {k: v for k, v in res.to_dict().items() if k != "jobs"}
    have = {
        k: tuple(v) if isinstance(v, list) else v
        for k, v in json.loads(old.attrs.get("resolution", "{}")).items()
        if k != "jobs"
    }
    stored = json.loads(old.attrs.get("base", json.dumps(PAPER_BASE.to_dict())))
    return (
        have == want
        and stored == json.loads(json.dumps(base.to_dict()))
        and old.attrs.get("piezoflag_version") == __version__
    )


def make_figure(
    name: str,
    out: str | Path = "figures_out",
    *,
    quick: bool = False,
    jobs: int | None = None,
    reuse: bool = False,
    formats: Sequence[str] = ("png", "pdf"),
    progress: ProgressCallback | None = None,
    model: str = "cubic",
    base: FigureBase | None = None,
    resolution: Resolution | None = None,
) -> dict[str, Any]:
    """Compute (or reuse) one figure's data, write it and render it.

    Parameters
    ----------
    name
        One of :data:`FIGURES` (``"1d"``, ``"2"``, ``"3"``, ``"4"``, ``"5"``)
        or :data:`EXTRA_FIGURES`.
    out
        Output directory (created).
    quick
        Use the :data:`QUICK` preset instead of :data:`FULL`.
    jobs
        Worker processes (default: all cores).
    reuse
        Load ``fig<NAME>.nc`` if it exists with the same resolution, base
        parameters and version instead of recomputing.
    formats
        Image formats written by :mod:`piezoflag.plot`.
    progress
        Receives a :class:`~piezoflag.analysis.feedback.ProgressUpdate` as
        the figure's runs finish (label ``"figure NAME"``).
    model
        ``"cubic"`` (the paper's model) or ``"full"`` (the exact flag,
        docs/full_model.md; files ``fig<NAME>-full.*``).
    base
        The flag and circuit values of the figure (:class:`FigureBase`, e.g.
        ``FigureBase.from_case(load_case("my.toml"))``); ``None``: the
        paper's. An own base names the files ``fig<NAME>-<case stem>.*``.
    resolution
        A preset of your own (:class:`Resolution`) instead of ``quick``'s
        choice; ``jobs`` and ``model`` still apply.

    Returns
    -------
    dict
        ``dataset``, ``paths`` (list of written files), ``reused`` (bool).

    Raises
    ------
    ValueError
        For an unknown figure name or model, or a base on a figure that
        takes none.
    """
    known = {**FIGURES, **EXTRA_FIGURES}
    if name not in known:
        raise ValueError(f"unknown figure {name!r}; choose one of {', '.join(known)}.")
    if model not in ("cubic", "full"):
        raise ValueError(f"model must be 'cubic' or 'full' (got model={model!r}).")
    b = _base(base)
    if name not in FIGURES and not b.is_paper:
        raise ValueError(
            f"figure {name!r} takes no case or device (got base from {b.source!r}); "
            f"own-flag figures are {', '.join(FIGURES)} and circuits."
        )
    if resolution is not None and not isinstance(resolution, Resolution):
        raise TypeError(
            f"resolution must be a Resolution or None (got "
            f"{type(resolution).__name__})."
        )
    preset = resolution if resolution is not None else (QUICK if quick else FULL)
    res = dataclasses.replace(preset, jobs=jobs, model=model)
    outdir = Path(out)
    outdir.mkdir(parents=True, exist_ok=True)
    stem = f"fig{name}" + ("" if model == "cubic" else "-full") + b.stem
    nc = outdir / f"{stem}.nc"
    ds, reused = None, False
    if reuse and nc.is_file():
        old = load_figure_data(nc)
        if _reusable(old, res, b):
            ds, reused = old, True
    if ds is None:
        # one summary of the figure's doubtful runs instead of one per run
        with reporting(check_progress(progress), f"figure {name}"), results_quiet():
            ds = FIGURES[name](res, base=b) if name in FIGURES else known[name](res)
        _write_netcdf(ds, nc)
    warn_invalid_runs(ds, f"figure {name}")
    from piezoflag import plot

    paths = [nc, *plot.render(name, ds, outdir / stem, formats=formats)]
    return {"dataset": ds, "paths": paths, "reused": reused}
