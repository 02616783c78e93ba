"""The optimal load of a full-length pair (through
:func:`piezoflag.sweeps.optimize.optimize`), the records of its seed sweep, Fig. 4's
optima along α by continuation (:func:`full_pair_chain`, :func:`electrode_chain`,
docs/reproduce.md "Electrode optimisation"), and the convergence diagnosis of the
Fig. 4 electrode optima."""

from __future__ import annotations

import dataclasses
import json
import math
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from piezoflag.circuits.electrode import ElectrodePair
from piezoflag.circuits.registry import Circuit
from piezoflag.params.flag import FlagParams
from piezoflag.params.options import SolverOptions

if TYPE_CHECKING:  # annotations only: the analysis modules are imported on use
    from piezoflag.analysis.limit_cycle import LimitCycle
    from piezoflag.paper.constants import Resolution

__all__ = [
    "SWEEP_KEYS",
    "beta_optima",
    "electrode_chain",
    "electrode_search_notes",
    "fig4_optima",
    "full_pair",
    "full_pair_chain",
    "optimum_over_beta",
    "parabolic_max",
    "seed_records",
    "unconverged_electrodes",
]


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
    best seed point. On one worker the seed sweep is one continuation chain
    (one start from scratch per curve, docs/speed.md "The whole paper"); on
    more, chains of 3 share the workers.

    Returns
    -------
    best : dict
        Metrics at the optimum (floats; flags 0/1) with ``beta``.
    seed : xarray.Dataset
        The seed sweep (dims ``beta``, ``pair``).
    """
    from piezoflag.sweeps.optimize import optimize

    r = optimize(
        (flag, full_pair(circuit), options),
        "beta",
        bounds,
        n_seed=n_seed,
        scale="log",
        xtol=xatol,
        workers=workers,
        progress=False,
        chain_length=n_seed if workers == 1 else 3,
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


def _task_beta_optimum(
    flag: FlagParams,
    circuit: Circuit,
    bounds: tuple[float, float],
    options: SolverOptions,
    n_seed: int,
    xatol: float,
) -> tuple[list[dict[str, float]], dict[str, float]]:
    """One curve of Figs. 2 and 5 (in a worker process): the seed records and
    the optimum of :func:`optimum_over_beta`, its seed sweep in this process
    (the curves, not their points, are what the figures spread over the
    workers: the refinement of each optimum is serial, docs/speed.md "The
    whole paper"). The sweep's continuation chains do not depend on the
    worker count, so neither do the results."""
    best, seed = optimum_over_beta(
        flag, circuit, bounds, options, n_seed=n_seed, xatol=xatol, workers=1
    )
    return seed_records(seed), best


def beta_optima(
    flag: FlagParams,
    circuits: Sequence[Circuit],
    bounds: tuple[float, float],
    res: Resolution,
    n_seed: int,
) -> list[tuple[list[dict[str, float]], dict[str, float]]]:
    """:func:`_task_beta_optimum` for every circuit, in parallel (at most
    ``res.jobs`` workers, one curve each), the switched circuits first (a
    standard point costs about a quarter of an SSHI one: the longest tasks
    start first). Each curve's seed sweep is one continuation chain in its
    worker, so the results do not depend on the worker count (before issue
    #13's third round, with more workers than circuits, each seed sweep ran
    in chains of 3 on all workers: one start from scratch per 3 points,
    docs/speed.md "Third pass"). Returns the results in the
    order of ``circuits``."""
    from piezoflag.paper.constants import resolution_options
    from piezoflag.paper.datasets import pmap

    order = sorted(range(len(circuits)), key=lambda i: not _switched(circuits[i]))
    done = pmap(
        _task_beta_optimum,
        [
            (flag, circuits[i], bounds, resolution_options(res, circuits[i]),
             n_seed, res.beta_xatol)
            for i in order
        ],
        res.jobs,
    )  # fmt: skip
    out: list[Any] = [None] * len(circuits)
    for i, d in zip(order, done, strict=True):
        out[i] = d
    return out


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


#: Fig. 4 variables of the optimal and the predicted electrodes.
_ELECTRODE_VARS = (
    "s_minus",
    "s_plus",
    "beta",
    "pred_s_minus",
    "pred_s_plus",
    "pred_beta",
)


def _has_electrodes(ds4: Any) -> bool:
    """Whether ``ds4`` holds Fig. 4's optimal and predicted electrodes."""
    return all(v in ds4 for v in _ELECTRODE_VARS) and all(
        d in ds4.dims for d in ("alpha", "circuit", "electrode")
    )


def unconverged_electrodes(ds4: Any) -> list[dict[str, Any]]:
    """Fig. 4 electrode optima that show the search did not converge.

    The search (:func:`~piezoflag.analysis.electrode.optimize_electrode`)
    starts from the weak-coupling predictor's electrode and β (Fig. 4 since
    issue #13: at the first α; each next α from the previous optimum) and
    refines (s⁻, s⁺, ln β). An optimum whose length s⁺ − s⁻ is still the
    predictor's (to 1e-6) never accepted a change of length, so the length was
    not optimised. One equal to the start itself (geometry and β) was not
    improved at all. Optima that fell back to the full-length electrode are
    not listed. This is a symptom, read from the dataset alone: it cannot say
    how far from the converged optimum a flagged one is.

    Returns
    -------
    list of dict
        ``alpha``, ``circuit``, ``length``, ``at_start`` (bool) per case;
        empty for a dataset without the electrode optima.
    """
    if not _has_electrodes(ds4):
        return []
    out = []
    for a in ds4.alpha.values:
        for c in ds4.circuit.values:
            d = ds4.sel(alpha=a, circuit=c)
            o = d.sel(electrode="optimal")
            sm, sp, b = float(o.s_minus), float(o.s_plus), float(o.beta)
            if sm <= 0.0 and sp >= 1.0:
                continue
            pm, pp, pb = float(d.pred_s_minus), float(d.pred_s_plus), float(d.pred_beta)
            if abs((sp - sm) - (pp - pm)) > 1e-6:
                continue
            at_start = (
                abs(sm - pm) <= 1e-9
                and abs(sp - pp) <= 1e-9
                and abs(b / pb - 1) <= 1e-9
            )
            out.append(
                {
                    "alpha": float(a),
                    "circuit": str(c),
                    "length": sp - sm,
                    "at_start": at_start,
                }
            )
    return out


def electrode_search_notes(ds4: Any) -> list[str]:
    """Report lines on the convergence of the Fig. 4 electrode optima.

    The search settings (from the dataset's parameters), and the optima of
    :func:`unconverged_electrodes` with what that means for claims C7 and C10.
    Empty for a dataset without the electrode optima.
    """
    if not _has_electrodes(ds4):
        return []
    try:
        cfg = json.loads(ds4.attrs["parameters"])["electrode_search"]
        res = json.loads(ds4.attrs["resolution"])["name"]
        how = (
            "COBYQA quadratic trust-region refinement on (4 s-, 4 s+, ln beta), "
            "final radius 0.01"
            if cfg.get("method") == "quadratic"
            else "Nelder-Mead refinement on (s-, s+, ln beta)"
        )
        setting = (
            f"{res} resolution: grid '{cfg['grid']}' (step {cfg['step']:g}), then "
            f"at most {cfg['maxfev']} full-model evaluations of the {how}"
            + (
                "; each alpha after the first starts from the previous alpha's "
                "optimum and final state"
                if cfg.get("continuation") == "alpha"
                else ""
            )
            + (
                "; for SSHI a second search per alpha"
                + (f" >= {cfg['edge_from']:g}" if cfg.get("edge_from") else "")
                + " starts on the bound s- = 0 at the previous optimum's s+ and "
                "beta, the better optimum is kept"
                if cfg.get("edge")
                else ""
            )
        )
    except (KeyError, TypeError, ValueError):
        setting = "search settings not recorded in the dataset"
    bad = unconverged_electrodes(ds4)
    n = int(np.prod([ds4.sizes[k] for k in ("alpha", "circuit")]))
    lines = [f"Electrode search ({setting})."]
    if not bad:
        lines.append(
            f"Every one of the {n} optimal electrodes changed its length from the "
            "weak-coupling predictor's start (or fell back to the full electrode)."
        )
        return lines
    lengths = sorted({round(b["length"], 3) for b in bad})
    starts = [b for b in bad if b["at_start"]]
    cases = ", ".join(f"alpha={b['alpha']:g} {b['circuit']}" for b in bad)
    lines.append(
        f"NOT CONVERGED: {len(bad)} of the {n} optimal electrodes keep the "
        f"predictor's length {', '.join(f'{x:.3f}' for x in lengths)} exactly "
        f"({cases}): the search never accepted a change of length"
        + (
            f"; {len(starts)} of them {'is' if len(starts) == 1 else 'are'} the "
            "predictor's start itself (geometry and beta unchanged: "
            + ", ".join(f"alpha={b['alpha']:g} {b['circuit']}" for b in starts)
            + ")"
            if starts
            else ""
        )
        + ". Their efficiencies, and the eta_opt/eta_full gains of C7 and C10, are "
        "lower bounds of the converged optimum."
    )
    return lines


# ---------------------------------------------------------------------------
# Fig. 4: the optima along α by continuation
# ---------------------------------------------------------------------------


def parabolic_max(
    score: Callable[[float], float],
    u0: float,
    step: float,
    xatol: float,
    max_evals: int = 16,
) -> tuple[float, int]:
    """Maximum of a smooth positive ``score(u)`` near ``u0`` by successive
    parabolic interpolation of ln score.

    Evaluates u0 ± step and u0, widens the bracket (doubling the step) while
    the best point is at its edge, then jumps to the vertex of the parabola
    through the best point and its two neighbours until the vertex is within
    ``xatol`` of the best point (near a smooth maximum ln score ≈ c − ½k(u −
    u*)², so the parabola is close to exact and 1–3 jumps suffice). A point
    scoring ≤ 0 (a failed run) counts as the worst.

    Returns
    -------
    u : float
        The best point evaluated.
    n : int
        Evaluations.

    Examples
    --------
    >>> u, n = parabolic_max(lambda u: math.exp(-(u - 0.3) ** 2), 0.0, 0.2, 1e-3)
    >>> round(u, 3), n <= 8
    (0.3, True)
    """
    vals: dict[float, float] = {}

    def f(u: float) -> float:
        if u not in vals:
            s = score(u)
            vals[u] = math.log(s) if s > 0 and math.isfinite(s) else -math.inf
        return vals[u]

    for u in (u0, u0 - step, u0 + step):
        f(u)
    while len(vals) < max_evals:
        us = sorted(vals)
        i = max(range(len(us)), key=lambda k: vals[us[k]])
        if i in (0, len(us) - 1):  # the maximum is not bracketed: widen
            step *= 2.0
            f(us[i] + (step if i else -step))
            continue
        a, b, c = us[i - 1], us[i], us[i + 1]
        fa, fb, fc = vals[a], vals[b], vals[c]
        if not math.isfinite(fa) or not math.isfinite(fc):  # bisect to a finite side
            f(0.5 * (a + b) if not math.isfinite(fa) else 0.5 * (b + c))
            continue
        den = (b - a) * (fb - fc) - (b - c) * (fb - fa)
        if den == 0.0:
            break
        v = b - 0.5 * ((b - a) ** 2 * (fb - fc) - (b - c) ** 2 * (fb - fa)) / den
        if abs(v - b) < xatol:
            break  # the best point is within xatol of the parabola's vertex
        v = min(max(v, a + 0.5 * xatol), c - 0.5 * xatol)
        if min(abs(v - u) for u in vals) < 0.5 * xatol:
            break
        f(v)
    best = max(vals, key=lambda u: vals[u])
    return best, len(vals)


def _ok(lc: LimitCycle) -> bool:
    """A regular answer (the figures' rule: ranked whatever its validity)."""
    return (
        lc.fluttering
        and not lc.blew_up
        and not lc.numerical_failure
        and math.isfinite(lc.efficiency)
    )


def _guess(us: list[float], alphas: Sequence[float], k: int) -> float:
    """ln β at α_k extrapolated linearly in α from the two previous optima."""
    if len(us) < 2 or alphas[k - 1] == alphas[k - 2]:
        return us[-1]  # one optimum: start there
    slope = (us[-1] - us[-2]) / (alphas[k - 1] - alphas[k - 2])
    return us[-1] + slope * (alphas[k] - alphas[k - 1])


def full_pair_chain(
    flag: FlagParams,
    circuits: Sequence[Circuit],
    beta0: float,
    options: SolverOptions,
    xatol: float,
    x0: NDArray[np.float64] | None = None,
) -> list[dict[str, Any]]:
    """Optimal load of the full-length pair for each circuit of ``circuits``
    (the same circuit at increasing α) by continuation along α.

    At each α the search (:func:`parabolic_max` on ln β, tolerance
    ``xatol``) starts at the previous optima's ln β extrapolated in α
    (``beta0`` at the first), and every run from the final state of the last
    regular run (``x0`` at the first). Returns per α the record of
    :func:`~piezoflag.paper.metrics.summarize` with ``beta``, ``s_minus`` = 0,
    ``s_plus`` = 1, ``n_evaluations``, and ``x_end`` (final state).
    """
    from piezoflag.analysis.limit_cycle import limit_cycle
    from piezoflag.paper.metrics import summarize

    alphas = [c.alpha for c in circuits]
    out: list[dict[str, Any]] = []
    us: list[float] = []
    state = [x0]
    for k, circ in enumerate(circuits):
        runs: dict[float, LimitCycle] = {}

        def score(
            u: float, circ: Circuit = circ, runs: dict[float, LimitCycle] = runs
        ) -> float:
            c = dataclasses.replace(circ, beta=math.exp(u))
            lc = limit_cycle(flag, full_pair(c), options, x0=state[0])
            runs[u] = lc
            if _ok(lc):
                state[0] = lc.solution.x_end
                return float(lc.efficiency)
            return 0.0

        u0 = _guess(us, alphas, k) if us else math.log(beta0)
        u, n = parabolic_max(score, u0, 0.15, xatol)
        us.append(u)
        lc = runs[u]
        if _ok(lc):  # the next α starts from this optimum's cycle
            state[0] = lc.solution.x_end
        rec: dict[str, Any] = summarize(lc)
        rec.update(beta=math.exp(u), s_minus=0.0, s_plus=1.0, n_evaluations=float(n))
        rec["x_end"] = lc.solution.x_end
        out.append(rec)
    return out


def electrode_chain(
    flag: FlagParams,
    circuits: Sequence[Circuit],
    base: LimitCycle,
    options: SolverOptions,
    *,
    grid: str,
    grid_step: float,
    maxfev: int,
    method: str,
    edge: bool = False,
) -> list[dict[str, Any]]:
    """Optimal electrode and load for each circuit of ``circuits`` (the same
    circuit at increasing α) by continuation along α.

    The first α's search starts from the weak-coupling predictor on the
    uncoupled cycle ``base`` (ranked on ``grid``); with ``method =
    "quadratic"`` each next α's from the previous optimum (s⁻, s⁺, β) and its
    final state (with ``"nelder-mead"``, the search before issue #13, every α
    starts from the predictor and the grid). With ``edge`` (quadratic only)
    every search starts on the bound s⁻ = 0 instead, at the previous
    optimum's s⁺ and β (the predictor's at the first α): the *edge chain*
    that finds the tip-triggered SSHI optimum at s⁻ ≈ 0 of strong coupling,
    which the continued search from the interior one misses
    (docs/reproduce.md, "Electrode optimisation"). Each search is
    :func:`~piezoflag.analysis.electrode.optimize_electrode` with ``method``
    and at most ``maxfev`` refinement evaluations. Returns per α ``optimal``
    (the record with ``beta``, ``s_minus``, ``s_plus``, ``n_evaluations``),
    ``prediction`` (the predictor's electrode, β and η), ``lag_run`` (the
    phase lag of Δθ behind θ(L) on the optimum) and ``x_end``.
    """
    from piezoflag.analysis.electrode import optimize_electrode, predict_electrode
    from piezoflag.paper.metrics import summarize
    from piezoflag.paper.own_pair import phase_lag

    out: list[dict[str, Any]] = []
    start: tuple[float, float, float] | None = None
    x0: NDArray[np.float64] | None = None
    for circ in circuits:
        pred = predict_electrode(flag, circ, base=base)
        if edge:  # on the bound s⁻ = 0, at the last optimum's s⁺ and β
            sp, b = (pred.s_plus, pred.beta) if start is None else start[1:]
            start = (0.0, sp, b)
        opt = optimize_electrode(
            flag,
            circ,
            grid=grid,
            grid_step=grid_step,
            maxfev=maxfev,
            options=options,
            prediction=pred,
            method=method,
            start=start,
            x0=x0,
        )
        if method == "quadratic":  # continuation: the next α starts here
            start = (opt.s_minus, opt.s_plus, opt.beta[0])
            x0 = opt.result.solution.x_end
        best: dict[str, Any] = summarize(opt.result)
        best.update(
            beta=opt.beta[0],
            s_minus=opt.s_minus,
            s_plus=opt.s_plus,
            n_evaluations=float(opt.n_evaluations),
        )
        out.append(
            {
                "optimal": best,
                "prediction": {
                    "s_minus": pred.s_minus,
                    "s_plus": pred.s_plus,
                    "beta": pred.beta,
                    "efficiency": pred.efficiency,
                    "efficiency_full": pred.efficiency_full,
                },
                "lag_run": phase_lag(opt.result, opt.s_minus, opt.s_plus),
                "x_end": opt.result.solution.x_end,
            }
        )
    return out


def _task_fig4_chain(
    flag: FlagParams,
    circuits: list[Circuit],
    what: str,
    uncoupled: LimitCycle,
    res: Resolution,
) -> list[dict[str, Any]]:
    """One continuation chain along α of Fig. 4 (in a worker process):
    ``what`` = ``"full"`` (the full-length pair's optimal β),
    ``"electrode"`` (the optimal electrode and β) or ``"edge"`` (the same
    from the bound s⁻ = 0 at every α, :func:`electrode_chain` ``edge``)."""
    from piezoflag.analysis.electrode import coupled_start, predict_electrode
    from piezoflag.paper.constants import resolution_options

    opts = resolution_options(res, circuits[0])  # one circuit kind per chain
    if what == "full":
        pred = predict_electrode(flag, circuits[0], base=uncoupled)
        x0 = coupled_start(uncoupled, flag, 1)
        return full_pair_chain(flag, circuits, pred.beta, opts, res.beta_xatol, x0)
    return electrode_chain(
        flag,
        circuits,
        uncoupled,
        opts,
        grid=res.electrode_grid,
        grid_step=res.electrode_step,
        maxfev=res.electrode_maxfev,
        method=res.electrode_method,
        edge=what == "edge",
    )


def _task_own_pair(
    flag: FlagParams, circuit: Any, best: dict[str, Any], res: Resolution
) -> tuple[dict[str, float], float]:
    """The own-pair rerun of one SSHI optimum, from its final state."""
    from piezoflag.paper.own_pair import own_pair_optimum

    rec = {k: v for k, v in best.items() if k != "x_end"}
    return own_pair_optimum(flag, circuit, rec, res, x0=best.get("x_end"))


def _better(e: dict[str, Any], edge: dict[str, Any] | None) -> dict[str, Any]:
    """The electrode chain's or the edge chain's optimum at one α, whichever
    has the higher η (``n_evaluations``: both searches')."""
    if edge is None:
        return e
    n = e["optimal"]["n_evaluations"] + edge["optimal"]["n_evaluations"]
    eta, eta_edge = e["optimal"]["efficiency"], edge["optimal"]["efficiency"]
    win = edge if math.isfinite(eta_edge) and not eta_edge <= eta else e
    out = dict(win)
    out["optimal"] = dict(win["optimal"], n_evaluations=n)
    return out


def _merge(full: dict[str, Any], e: dict[str, Any], kind: str) -> dict[str, Any]:
    """One (α, circuit) of Fig. 4: the full pair, the electrode optimum (the
    full electrode where it is better), the predictor and the counts."""
    best, lag_run = dict(e["optimal"]), e["lag_run"]
    best["x_end"] = e["x_end"]
    if math.isfinite(full["efficiency"]) and full["efficiency"] > best["efficiency"]:
        best = dict(full)  # the full electrode is better: keep it
        lag_run = 0.0  # Δθ of the full pair is θ(L) itself
    return {
        "full": full,
        "optimal": best,
        "prediction": e["prediction"],
        "kind": kind,
        "lag_run": lag_run,
        "n_evaluations": [full["n_evaluations"], e["optimal"]["n_evaluations"]],
    }


def fig4_optima(
    flag: FlagParams,
    chains: dict[str, list[Circuit]],
    uncoupled: LimitCycle,
    res: Resolution,
) -> list[dict[str, Any]]:
    """Fig. 4's optima per (α, circuit kind), in that order, by continuation.

    ``chains[kind]`` is the circuit at each α of ``res.alphas_fig4``. The
    chains along α (:func:`electrode_chain` and :func:`full_pair_chain` per
    kind, and with ``res.electrode_edge`` the switched kinds' edge chain,
    whose optimum replaces the electrode chain's where its η is higher) run
    in parallel (``res.jobs`` workers, the costliest first: the SSHI
    searches, then the standard one, then the full-pair chains);
    then the own-pair reruns of the switched circuits' optima
    (:func:`~piezoflag.paper.own_pair.own_pair_optimum`), in parallel, each
    from its tip-trigger optimum's final state. Every chain starts on the one
    ``uncoupled`` cycle (docs/reproduce.md, "Electrode optimisation").

    Returns
    -------
    list of dict
        ``full``, ``optimal``, ``prediction``, ``n_evaluations`` (full-pair
        search, electrode search), and for SSHI ``own_pair`` and ``lag``.
    """
    from piezoflag.paper.datasets import pmap
    from piezoflag.paper.own_pair import phase_lag

    kinds = list(chains)
    # without continuation each α's electrode search is its own task (the
    # searches are independent, so they balance over the workers)
    cut = res.electrode_method != "quadratic"
    edge = res.electrode_edge and not cut
    tasks: dict[tuple[str, str, int], list[Circuit]] = {}
    # the longest first (2 workers: the two SSHI searches run side by side,
    # the short chains fill in; docs/speed.md "The whole paper")
    for k in sorted(kinds, key=_is_switched, reverse=True):
        for i, c in enumerate(chains[k] if cut else chains[k][:1]):
            tasks[(k, "electrode", i)] = [c] if cut else chains[k]
        # the edge chain finds the tip-triggered SSHI optimum at s⁻ ≈ 0; for
        # the standard load it never beat the interior chain by more than
        # 1.4e-5 (and at α = 0.5 ended 41 % lower): not run. It starts at the
        # first α ≥ res.electrode_edge_from (below, both chains end on one
        # optimum), its first search from the predictor's s⁺ and β
        first = next(
            (i for i, c in enumerate(chains[k]) if c.alpha >= res.electrode_edge_from),
            None,
        )
        if edge and _is_switched(k) and first is not None:
            tasks[(k, "edge", first)] = chains[k][first:]
    for k in sorted(kinds, key=_is_switched, reverse=True):
        tasks[(k, "full", 0)] = chains[k]
    done = pmap(
        _task_fig4_chain,
        [(flag, c, w, uncoupled, res) for (_, w, _), c in tasks.items()],
        res.jobs,
    )
    got: dict[tuple[str, str], dict[int, dict[str, Any]]] = {}
    for (k, w, i0), d in zip(tasks, done, strict=True):  # i0: the chain's first α
        got.setdefault((k, w), {}).update((i0 + j, r) for j, r in enumerate(d))
    out = [
        _merge(
            dict(got[(k, "full")][i]),
            _better(got[(k, "electrode")][i], got.get((k, "edge"), {}).get(i)),
            k,
        )
        for i in range(len(res.alphas_fig4))
        for k in kinds
    ]
    sw = [(i, o) for i, o in enumerate(out) if _is_switched(o["kind"])]
    own = pmap(
        _task_own_pair,
        [(flag, chains[o["kind"]][i // len(kinds)], o["optimal"], res) for i, o in sw],
        res.jobs,
    )
    for (_, o), (rec, lag_own) in zip(sw, own, strict=True):
        best, pr = o["optimal"], o["prediction"]
        o["own_pair"] = rec
        o["lag"] = {
            "predictor": phase_lag(uncoupled, pr["s_minus"], pr["s_plus"]),
            "uncoupled": phase_lag(uncoupled, best["s_minus"], best["s_plus"]),
            "coupled_tip": o["lag_run"],
            "coupled_pair": lag_own,
        }
    return out


def _switched(circuit: Circuit) -> bool:
    """A circuit with a switch law (:func:`~piezoflag.paper.constants.
    resolution_options`' rule: it takes the preset's switched step)."""
    return bool(circuit.hybrid(u_star=1.0, ell=1.0).is_switched)


def _is_switched(kind: str) -> bool:
    """An SSHI kind of Fig. 4 (switched at the tip; rerun on its own pair)."""
    return kind.startswith("sshi")
