"""Helpers of :mod:`piezoflag.paper.beyond` on cheap inputs (no coupled runs).

The search, ranking and reordering helpers are checked on closed-form
functions; the findings, the report section and the plot on a small
synthetic dataset whose numbers are known, so every finding can be checked
against them.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from piezoflag.paper import beyond
from piezoflag.paper.beyond import (
    compass_search,
    findings,
    make_circuit,
    rank_desc,
    reorderings,
    weak_beta,
)

xr = pytest.importorskip("xarray")


# --- compass search ---------------------------------------------------------


def test_compass_search_finds_quadratic_peak():
    """A smooth peak 0.7 away from the start: found to h0/2^k (tol 0.07)."""
    calls = []

    def f(x):
        calls.append(x)
        return -((x - 0.7) ** 2)

    x, fx, n = compass_search(f, 0.0, 0.5, 15)
    assert n == len(calls) == len(set(calls)) <= 15
    assert abs(x - 0.7) < 0.07
    assert fx == pytest.approx(-((x - 0.7) ** 2))


def test_compass_search_budget_three_is_start_and_neighbours():
    """n_evals = 3: exactly x0 and x0 ± h (the integration tests' budget)."""
    seen = []
    x, _, n = compass_search(lambda x: seen.append(x) or -abs(x - 1.0), 0.0, 1.0, 3)
    assert n == 3 and sorted(seen) == [-1.0, 0.0, 1.0] and x == 1.0


def test_compass_search_respects_bounds_and_nonfinite():
    """Points are clipped to the bounds; NaN values count as -inf."""
    seen = []

    def f(x):
        seen.append(x)
        return math.nan if x < 0.0 else x

    x, fx, _ = compass_search(f, 0.5, 1.0, 8, bounds=(-0.2, 1.0))
    assert all(-0.2 <= s <= 1.0 for s in seen)
    assert x == 1.0 and fx == 1.0


def test_compass_search_bad_input():
    with pytest.raises(ValueError, match="n_evals"):
        compass_search(lambda x: x, 0.0, 1.0, 0)
    with pytest.raises(ValueError, match="half_width"):
        compass_search(lambda x: x, 0.0, 0.0, 3)


# --- ranking ------------------------------------------------------------------


def test_rank_desc_and_reorderings():
    assert rank_desc([0.1, 0.3, math.nan, 0.2]).tolist() == [3, 1, 4, 2]
    names = ["a", "b", "c"]
    assert reorderings(names, [1, 2, 3], [1, 2, 3]) == []
    # c predicted last, measured first: it overtakes a and b
    assert reorderings(names, [2, 3, 1], [1, 2, 3]) == [("c", "a"), ("c", "b")]


# --- circuits -----------------------------------------------------------------


def test_make_circuit_uses_paper_conventions():
    for kind in ("sshi", "sshi-rlc", "sshi-dc", "sshi-series", "sece"):
        c = make_circuit(kind, 0.1, 2.0)
        assert c.trigger == "tip"
    assert make_circuit("sshi", 0.1, 2.0).q_i == 1.9
    assert make_circuit("sshi-rlc", 0.1, 2.0).gamma == 180.0
    assert make_circuit("rl-series", 0.1, 0.2, omega_0=1.1).omega_0 == 1.1
    with pytest.raises(ValueError, match="kind"):
        make_circuit("nope", 0.1, 1.0)


def test_weak_beta():
    """x_opt/ω; the tuned ideal coil falls back to RESONANT.md §6 loads."""
    w = 1.13
    assert weak_beta(make_circuit("standard", 0.1, 1.0), w) == pytest.approx(1 / w)
    for kind, b in beyond.RL_BETA_START.items():
        assert weak_beta(make_circuit(kind, 0.1, 1.0, omega_0=w), w) == b
    # detuned coil: a finite weak optimum is used as it is
    c = make_circuit("rl-series", 0.1, 1.0, omega_0=0.9)
    assert weak_beta(c, 1.0) == pytest.approx(c.optimal_x(omega=1.0))


# --- findings, report section, plot on a synthetic dataset --------------------


def _synthetic() -> xr.Dataset:
    circs, alphas, elecs = (
        ["standard", "standard-dc", "sece"],
        [0.065, 0.5],
        [
            "full",
            "optimal",
        ],
    )
    shape = (3, 2, 2)
    eta = np.empty(shape)
    # weak coupling: sece > standard > standard-dc; at 0.5 standard overtakes sece
    eta[:, 0, 0] = [1.0e-5, 0.5e-5, 2.0e-5]
    eta[:, 1, 0] = [9.0e-4, 4.0e-4, 8.0e-4]
    eta[:, :, 1] = 1.5 * eta[:, :, 0]
    pred = eta.copy()
    pred[:, 1, :] = [[1.0e-3] * 2, [5e-4] * 2, [2e-3] * 2]
    d = {
        "efficiency": eta,
        "pred_efficiency": pred,
        "beta": np.ones(shape),
        "omega_0": np.full(shape, np.nan),
        "valid": np.ones(shape),
        "saturated": np.ones(shape),
        "tip_slope_max": np.full(shape, 0.5),
        "n_evaluations": np.full(shape, 3.0),
    }
    d["rank"] = np.stack(
        [[rank_desc(eta[:, a, e]) for e in range(2)] for a in range(2)]
    ).transpose(2, 0, 1)
    d["pred_rank"] = np.stack(
        [[rank_desc(pred[:, a, e]) for e in range(2)] for a in range(2)]
    ).transpose(2, 0, 1)
    dims = ("circuit", "alpha", "electrode")
    ds = xr.Dataset(
        {k: (dims, v, {"units": "1", "long_name": k}) for k, v in d.items()},
        coords={"circuit": circs, "alpha": alphas, "electrode": elecs},
    )
    ds.attrs = {
        "resolution": json.dumps({"name": "quick", "n_modes": 4, "beta_evals": 3}),
        "parameters": json.dumps(
            {"electrodes": {"full": [0, 1], "optimal": [0.3, 0.8]}}
        ),
        "compute_seconds": 1.0,
        "piezoflag_version": "test",
    }
    return ds


def test_findings_numbers():
    rows = dict(findings(_synthetic()))
    win = rows["winner, alpha = 0.065, full"]
    assert "sece wins with eta = 2e-05" in win
    assert "4x standard-dc" in win and "2x standard" in win
    hi = rows["winner, alpha = 0.5, full"]
    assert "standard wins" in hi and "SECE gives eta = 0.0008" in hi
    assert "reorders 1 pair(s)" in rows["reordering, alpha = 0.5, full"]
    assert (
        "standard (0.0009, predicted 0.001) above sece"
        in (rows["reordering, alpha = 0.5, full"])
    )
    assert "= weak-coupling ranking" in rows["reordering, alpha = 0.065, full"]
    assert "standard 1.50" in rows["partial electrode, alpha = 0.065"]
    assert "quick-mode optima are coarse" in rows["cost"]


def test_markdown_section_renders_table():
    md = "\n".join(beyond.beyond_markdown({"dataset": _synthetic(), "paths": []}))
    assert "## Beyond the paper" in md and "| winner, alpha = 0.065, full |" in md
    assert beyond.beyond_markdown(None) == []
    h = "\n".join(beyond.beyond_html({"dataset": _synthetic(), "paths": []}))
    assert "<table>" in h and "sece wins" in h


def test_plot_circuits_on_given_axes():
    pytest.importorskip("matplotlib")
    from matplotlib.figure import Figure

    from piezoflag.plot import plot_circuits

    fig = Figure()
    axes = fig.subplots(1, 2)
    out = plot_circuits(_synthetic(), axes=axes)
    assert out is fig
    assert axes[0].get_xscale() == "log" and axes[0].get_yscale() == "log"
    # per circuit: line, valid markers, invalid markers, prediction
    assert len(axes[0].lines) == 4 * 3
