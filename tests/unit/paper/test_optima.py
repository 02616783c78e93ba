"""Convergence diagnosis of the Fig. 4 electrode optima (paper/optima.py) on a
small synthetic dataset shaped like figure_4's, and the scalar search of the
α-continuation (no run is computed)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import xarray as xr

from piezoflag.circuits.sshi import SSHICircuit
from piezoflag.circuits.standard import StandardCircuit
from piezoflag.paper.constants import FULL, QUICK, Resolution, resolution_options
from piezoflag.paper.optima import (
    _better,
    electrode_search_notes,
    parabolic_max,
    unconverged_electrodes,
)

PRED = (0.325, 0.825)  # the weak-coupling predictor's electrode (length 0.5)
PRED_BETA = {"standard": 0.888, "sshi_rlc": 3.16}


def fig4(optimal: dict[tuple[float, str], tuple[float, float, float]]) -> xr.Dataset:
    """Fig. 4 electrode variables; ``optimal[(alpha, circuit)] = (s-, s+, beta)``."""
    alphas, circuits = [0.05, 0.5], ["standard", "sshi_rlc"]
    shape = (len(alphas), len(circuits), 2)
    sm, sp, beta = np.zeros(shape), np.ones(shape), np.zeros(shape)
    for i, a in enumerate(alphas):
        for j, c in enumerate(circuits):
            beta[i, j, 0] = PRED_BETA[c]
            sm[i, j, 1], sp[i, j, 1], beta[i, j, 1] = optimal[(a, c)]
    pred = np.ones((len(alphas), len(circuits)))
    ds = xr.Dataset(
        {
            "s_minus": (("alpha", "circuit", "electrode"), sm),
            "s_plus": (("alpha", "circuit", "electrode"), sp),
            "beta": (("alpha", "circuit", "electrode"), beta),
            "pred_s_minus": (("alpha", "circuit"), PRED[0] * pred),
            "pred_s_plus": (("alpha", "circuit"), PRED[1] * pred),
            "pred_beta": (
                ("alpha", "circuit"),
                np.array([[PRED_BETA[c] for c in circuits]] * len(alphas)),
            ),
        },
        coords={"alpha": alphas, "circuit": circuits, "electrode": ["full", "optimal"]},
    )
    ds.attrs["parameters"] = json.dumps(
        {"electrode_search": {"grid": "predictor", "step": 0.1, "maxfev": 12}}
    )
    ds.attrs["resolution"] = json.dumps({"name": "quick"})
    return ds


#: one optimum of each kind: the predictor's start itself, a pure translation
#: (same length), a changed length, and the full electrode kept
MIXED = {
    (0.05, "standard"): (*PRED, PRED_BETA["standard"]),
    (0.05, "sshi_rlc"): (0.425, 0.925, 2.9),
    (0.5, "standard"): (0.45, 0.93, 0.86),
    (0.5, "sshi_rlc"): (0.0, 1.0, 1.9),
}


def test_unconverged_electrodes_flags_kept_lengths() -> None:
    """An optimum that keeps the predictor's length exactly (at the start, or
    only translated) is flagged, with ``at_start`` for the start itself; a
    changed length or the full-electrode fallback is not."""
    bad = unconverged_electrodes(fig4(MIXED))
    assert [(b["alpha"], b["circuit"], b["at_start"]) for b in bad] == [
        (0.05, "standard", True),
        (0.05, "sshi_rlc", False),
    ]
    assert all(abs(b["length"] - 0.5) < 1e-12 for b in bad)


def test_electrode_search_notes() -> None:
    """The notes give the search settings and, when flagged, say NOT
    CONVERGED with the count, the length kept and the cases; a search whose
    optima all changed length says so; a dataset without electrodes gives
    no note."""
    notes = electrode_search_notes(fig4(MIXED))
    assert notes[0] == (
        "Electrode search (quick resolution: grid 'predictor' (step 0.1), then at "
        "most 12 full-model evaluations of the Nelder-Mead refinement on "
        "(s-, s+, ln beta))."
    )
    assert notes[1].startswith(
        "NOT CONVERGED: 2 of the 4 optimal electrodes keep the predictor's length "
        "0.500 exactly (alpha=0.05 standard, alpha=0.05 sshi_rlc)"
    )
    assert "1 of them is the predictor's start itself" in notes[1]
    assert "lower bounds" in notes[1]
    moved = {k: (0.4, 0.95, 1.0) for k in MIXED}
    assert unconverged_electrodes(fig4(moved)) == []
    assert electrode_search_notes(fig4(moved))[1].startswith(
        "Every one of the 4 optimal electrodes changed its length"
    )
    assert electrode_search_notes(xr.Dataset({"eta": ("beta", np.zeros(3))})) == []
    assert unconverged_electrodes(xr.Dataset()) == []


def test_parabolic_max_smooth_and_failed_points() -> None:
    """:func:`parabolic_max` on ln score: a Gaussian score is an exact parabola
    in ln, so one jump lands on its maximum (5 evaluations); from a start
    1.2 away it widens the bracket first; a failed run (score 0) on one side
    is the worst point, not an error. Tolerance: the requested xatol."""
    calls: list[float] = []

    def gauss(u: float) -> float:
        calls.append(u)
        return math.exp(-2.0 * (u - 0.07) ** 2)

    u, n = parabolic_max(gauss, 0.0, 0.15, 0.01)
    assert abs(u - 0.07) < 0.01 and n == len(calls) <= 5
    u, n = parabolic_max(gauss, 1.27, 0.15, 0.01)
    assert abs(u - 0.07) < 0.01 and n <= 10

    def flat_top(u: float) -> float:  # quartic term: not a parabola in ln
        return 0.0 if u < -0.1 else math.exp(-((u - 0.2) ** 2) - (u - 0.2) ** 4)

    u, n = parabolic_max(flat_top, -0.05, 0.15, 0.01)
    assert abs(u - 0.2) < 0.01 and n <= 12


def _chain_rec(eta: float, n: int, s_minus: float) -> dict:
    return {
        "optimal": {"efficiency": eta, "n_evaluations": float(n), "s_minus": s_minus},
        "lag_run": 0.1 * s_minus,
    }


def test_better_of_the_two_electrode_chains() -> None:
    """Fig. 4 keeps, per alpha, the electrode chain's or the edge chain's
    optimum, whichever has the higher eta (docs/reproduce.md "Electrode
    optimisation"), and counts both searches' runs; a failed edge search
    (NaN) never wins, a tie keeps the continued chain. Exact (no run)."""
    e, edge = _chain_rec(1.0e-4, 20, 0.25), _chain_rec(1.05e-4, 17, 0.0)
    got = _better(e, edge)
    assert got["optimal"]["s_minus"] == 0.0 and got["lag_run"] == 0.0
    assert got["optimal"]["n_evaluations"] == 37.0
    assert _better(edge, e)["optimal"]["s_minus"] == 0.0
    assert _better(e, _chain_rec(math.nan, 5, 0.0))["optimal"]["s_minus"] == 0.25
    assert _better(e, _chain_rec(1.0e-4, 5, 0.0))["optimal"]["s_minus"] == 0.25
    assert _better(e, None) is e
    assert e["optimal"]["n_evaluations"] == 20.0  # the inputs are not changed


def test_resolution_presets_and_checks() -> None:
    """The presets run every point with the extrapolated approach from the
    mode start (which falls back to the perturbation start where it blows
    up, docs/speed.md §1; Fig. 1(d) keeps the perturbation start); FULL
    searches Fig. 4's electrodes by the alpha-continued quadratic search with
    the edge chain, QUICK by the same on a budget of 12 evaluations per alpha;
    bad settings are one-line ValueErrors."""
    for res in (FULL, QUICK):
        o = resolution_options(res)
        assert o.start == "mode" and o.extrapolate
        assert o.t_max == res.t_max
    o = resolution_options(Resolution(name="x"))
    assert o.start == "perturbation"
    # the full model's BDF2 loop has neither option: its runs keep the defaults
    o = resolution_options(Resolution(name="x", model="full", start="mode"))
    assert o.start == "perturbation" and not o.extrapolate
    assert (FULL.electrode_method, FULL.electrode_edge) == ("quadratic", True)
    # FULL's edge chain starts at alpha = 0.4, QUICK's at its first alpha (0.05:
    # its alpha = 0.25 search is the step to the edge optimum at 0.5)
    assert (FULL.electrode_edge_from, QUICK.electrode_edge_from) == (0.4, 0.0)
    assert "electrode_edge_from" not in QUICK.to_dict()
    assert (QUICK.electrode_method, QUICK.electrode_edge) == ("quadratic", True)
    assert QUICK.electrode_maxfev == 12
    for kw, msg in (
        ({"start": "zero"}, "start must be one of"),
        ({"electrode_method": "bfgs"}, "electrode_method must be one of"),
        ({"extrapolate": 1}, "extrapolate must be True or False"),
        ({"electrode_edge": "yes"}, "electrode_edge must be True or False"),
        ({"switched_dt": 0.0}, r"switched_dt must be in \(0, 0.2\]"),
        ({"switched_dt": 0.5}, r"switched_dt must be in \(0, 0.2\]"),
        ({"electrode_edge_from": -0.1}, r"electrode_edge_from must be in \[0, 10\]"),
    ):
        with pytest.raises(ValueError, match=msg):
            Resolution(name="x", **kw)


def test_resolution_scheme_only_for_switched_cubic_runs() -> None:
    """``Resolution.scheme`` reaches only the cubic model's switched runs: the
    Lawson step lengthens only the SSHI step (docs/speed.md §5), the full
    model refuses it, and the uncoupled flag and the standard load keep RK4
    (docs/speed.md "The whole paper"); a bad value is a one-line ValueError."""
    std = StandardCircuit(alpha=0.065, beta=1.0)
    sshi = SSHICircuit(alpha=0.065, beta=1.0, q_i=1.9, trigger="tip")
    lawson = Resolution(name="x", scheme="lawson")
    assert resolution_options(lawson, sshi).scheme == "lawson"
    assert resolution_options(lawson, std).scheme == "rk4"
    assert resolution_options(lawson).scheme == "rk4"
    full = Resolution(name="x", model="full", scheme="lawson")
    assert resolution_options(full, sshi).scheme == "rk4"
    assert resolution_options(Resolution(name="x"), sshi).scheme == "rk4"
    # the presets take the Lawson step at Δt = 0.01 for their switched runs
    # only (tests/validation/test_preset_accuracy.py: within 1e-4 of the
    # converged cycle at α = 0.5, where RK4 at 0.008 is 1.9e-3 off)
    for res in (FULL, QUICK):
        assert (res.scheme, res.switched_dt) == ("lawson", 0.01)
        o = resolution_options(res, sshi)
        assert (o.scheme, o.dt) == ("lawson", 0.01)
        o = resolution_options(res, std)
        assert (o.scheme, o.dt) == ("rk4", None)
        assert resolution_options(res).dt is None
    # the defaults leave the preset's description as before the fields existed
    assert "scheme" not in Resolution(name="x").to_dict()
    assert "switched_dt" not in Resolution(name="x").to_dict()
    assert lawson.to_dict()["scheme"] == "lawson"
    assert FULL.to_dict()["switched_dt"] == 0.01
    with pytest.raises(ValueError, match="scheme must be one of 'rk4', 'lawson'"):
        Resolution(name="x", scheme="euler")  # type: ignore[arg-type]
