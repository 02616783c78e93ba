"""The paper's claims (paper/claims.py): the Table 2 groups behind claim C9,
the grading vocabulary, and claims C1, C4, C7 and C10 on small synthetic
datasets shaped like the figures' (no figure is computed)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import xarray as xr

from piezoflag.circuits.sshi import sshi_max_power_ratio
from piezoflag.paper.claims import (
    C4_NEAR_RATIO,
    C4_WINDOW,
    VERDICTS,
    evaluate_claims,
    table2_groups,
)
from piezoflag.paper.metrics import prescribed_sshi_gain


def test_table2_groups():
    """C9: Table 2 → α = 0.0649, U* = 14.60, Γ = 146.2 (hand computation)."""
    g = table2_groups()
    assert abs(g["alpha"] - 0.06494) < 1e-4
    assert abs(g["u_star"] - 14.596) < 1e-2
    assert abs(g["gamma"] - 146.22) < 0.05


# ---------------------------------------------------------------------------
# Synthetic figure datasets (shapes and names as paper/figures.py writes them)
# ---------------------------------------------------------------------------

GAMMA = math.exp(-math.pi / 3.8)  # Q_i = 1.9
OMEGA = 1.1
PERIOD = 2 * math.pi / OMEGA


def _waveform(t: np.ndarray) -> np.ndarray:
    # 5 % third harmonic flattening the peaks, about as the paper's cycle
    return 0.8 * np.sin(OMEGA * t) + 0.04 * np.sin(3 * OMEGA * t)


def _fig2(ratio: float) -> xr.Dataset:
    """Fig. 2 optima with SSHI/standard max-efficiency ratio ``ratio``."""
    e_std = 1.5e-5
    fine = np.geomspace(0.1, 30.0, 40)
    weak = np.array([e_std, 1.917 * e_std, 1.917 * e_std])[:, None] * np.exp(
        -(np.log(fine / 1.0)[None, :] ** 2)
    )
    ds = xr.Dataset(
        {
            "opt_efficiency": (
                "circuit",
                [e_std, 0.997 * ratio * e_std, ratio * e_std],
            ),
            "opt_beta": ("circuit", [0.89, 3.0, 3.0]),
            "weak_efficiency": (("circuit", "beta_fine"), weak),
            "weak_beta_opt": ("circuit", [0.888, 3.16, 3.16]),
        },
        coords={"circuit": ["standard", "sshi", "sshi_rlc"], "beta_fine": fine},
    )
    ds.attrs["parameters"] = json.dumps({"sshi_rlc": {"inversion": GAMMA}})
    return ds


def _fig1d() -> xr.Dataset:
    """Fig. 1(d) series: three whole cycles of the flag-like waveform."""
    t = np.linspace(0.0, 3 * PERIOD, 1501)
    th = np.stack([_waveform(t), _waveform(t)])
    return xr.Dataset(
        {
            "t": (("circuit", "sample"), np.stack([t, t])),
            "theta": (("circuit", "sample"), th),
            "period": ("circuit", [PERIOD, PERIOD]),
        },
        coords={"circuit": ["standard", "sshi"]},
    )


def test_verdict_vocabulary_is_closed() -> None:
    """Every claim gets one of the documented grades; without figures only C9
    (Table 2) is evaluated."""
    claims = evaluate_claims({})
    assert [c.id for c in claims] == [f"C{k}" for k in range(1, 11)]
    assert all(c.verdict in VERDICTS for c in claims)
    assert {c.verdict for c in claims} == {"reproduced", "not evaluated"}
    assert list(VERDICTS) == [
        "reproduced",
        "partly reproduced",
        "differs",
        "not evaluated",
    ]


@pytest.mark.parametrize(
    ("ratio", "verdict"),
    [
        (1.76, "partly reproduced"),  # the model's +76 %
        (2.0, "reproduced"),
        (2.6, "partly reproduced"),
        (1.2, "differs"),
    ],
)
def test_c1_grades_the_size_of_the_gain(ratio: float, verdict: str) -> None:
    """C1 'increase of about 100 %': reproduced in [1.8, 2.2], partly in
    [1.5, 3.0], differs outside; the report says the measured gain next to
    the paper's."""
    (c1,) = [c for c in evaluate_claims({"2": _fig2(ratio)}) if c.id == "C1"]
    assert c1.verdict == verdict
    gain = round(100 * (ratio - 1))
    assert c1.reason.startswith(f"SSHI gives {gain:+d} %, the paper says about +100 % ")
    assert c1.measured["ratio (Gamma=180)"] == pytest.approx(ratio)
    assert c1.measured["SSHI gain [%]"] == pytest.approx(100 * (ratio - 1))


def test_c1_reason_is_measured_on_the_waveform() -> None:
    """The numbers behind C1's reason come from the datasets: the closed form
    for the dataset's inversion, the prescribed-motion gain of Fig. 1(d)'s
    waveform (all harmonics, and 1st + 3rd) and its third-harmonic ratio; the
    coupling-feedback share is the coupled ratio over that gain."""
    ds = {"2": _fig2(1.76), "1d": _fig1d()}
    (c1,) = [c for c in evaluate_claims(ds) if c.id == "C1"]
    d = ds["1d"].sel(circuit="standard")
    t, th = d.t.values, d.theta.values
    w_all = prescribed_sshi_gain(t, th, GAMMA, n_cycles=3)
    w13 = prescribed_sshi_gain(t, th, GAMMA, n_cycles=3, harmonics=(1, 3))
    m = c1.measured
    assert m["weak coupling, sinusoidal theta(L)"] == pytest.approx(
        sshi_max_power_ratio(GAMMA)
    )
    assert m["weak coupling, simulated theta(L)"] == pytest.approx(w_all)
    assert m["weak coupling, 1st + 3rd harmonics"] == pytest.approx(w13)
    assert m["|Theta_3/Theta_1|"] == pytest.approx(0.05, rel=1e-9)
    # a flattened waveform lowers the gain below the sinusoidal one
    assert w_all < m["weak coupling, sinusoidal theta(L)"] - 0.1
    assert f"is {w_all:.3f}, and {w13:.3f} with its 1st and 3rd" in c1.reason
    assert f"by {100 * (1.76 / w_all - 1):+.2f} %" in c1.reason
    assert c1.verdict == "partly reproduced"
    # without a waveform the reason keeps the closed form only
    (bare,) = [c for c in evaluate_claims({"2": _fig2(1.76)}) if c.id == "C1"]
    assert "weak coupling, simulated theta(L)" not in bare.measured
    assert "prescribed-motion" not in bare.reason


def _fig3(*, burst: bool, amp_sshi: float = 0.71) -> xr.Dataset:
    """Fig. 3 runs: standard and SSHI at alpha = 0.05 and 0.5, two cycles.

    The SSHI runs' voltage inverts at each extremum of theta(L); their
    theta_dot(L) carries a 23rd-harmonic part either as bursts decaying within
    0.02 T after each switch or spread evenly over the cycle.
    """
    n = 1200
    t = np.linspace(0.0, 2 * PERIOD, n + 1)
    shift = 0.25 * t[1]  # extrema between samples: unambiguous jump samples
    half = np.floor((t - PERIOD / 4 - shift) / (PERIOD / 2))
    since = t - PERIOD / 4 - shift - half * PERIOD / 2
    theta = 0.4 * np.sin(OMEGA * (t - shift))
    td0 = 0.4 * OMEGA * np.cos(OMEGA * (t - shift))
    hf = np.exp(-since / (0.02 * PERIOD)) if burst else np.full(t.shape, 0.2)
    td_sshi = td0 + 0.02 * hf * np.sin(23 * OMEGA * t)
    td_std = td0 + 1e-4 * np.sin(5 * OMEGA * t)
    v_sshi = (-1.0) ** half * (0.5 - 0.3 * since / PERIOD)
    v_std = -0.3 * np.cos(OMEGA * (t - shift))
    kinds = ["standard", "sshi_rlc", "standard", "sshi_rlc"]
    series = {
        "t": [t] * 4,
        "theta": [theta] * 4,
        "theta_dot": [td_std, td_sshi, td_std, td_sshi],
        "v": [v_std, v_sshi, v_std, v_sshi],
    }
    scalars = {
        "amplitude": [0.71, 0.71, 0.71, amp_sshi],
        "frequency": [1 / PERIOD] * 4,
        "hf_theta": [1e-4, 1e-4, 1e-4, 1e-3],
        "hf_theta_dot": [1e-3, 1e-3, 1e-3, 5e-2],
        "period": [PERIOD] * 4,
        "energy_harvested": [1e-5, 2e-5, 1e-3, 1.6e-3],
        "energy_switch": [0.0, 2e-5, 0.0, 2e-3],
        "piezo_work": [1e-5, 4e-5, 1e-3, 3.6e-3],
        "beta": [0.9, 4.0, 0.9, 4.0],
        "alpha": [0.05, 0.05, 0.5, 0.5],
    }
    return xr.Dataset(
        {k: (("run", "sample"), np.array(v)) for k, v in series.items()}
        | {k: ("run", np.array(v)) for k, v in scalars.items()},
        coords={
            "run": [f"{k}_{i}" for i, k in enumerate(kinds)],
            "kind": ("run", kinds),
        },
    )


def _c4(ds3: xr.Dataset):
    (c4,) = [c for c in evaluate_claims({"3": ds3}) if c.id == "C4"]
    return c4


def test_c4_measures_hf_content_where_it_is_claimed() -> None:
    """C4 'high-frequency components near the switching event': bursts right
    after the switches give a post-switch HF power density far above the rest
    of the cycle (criterion C4_NEAR_RATIO over C4_WINDOW T); the same HF energy
    spread evenly over the cycle gives about 1 and fails that part, although
    the global HF ratio is the same. The standard control is near 1."""
    key = f"HF after switch/elsewhere SSHI ({C4_WINDOW:g} T)"
    ctrl = f"HF after switch/elsewhere std (control) ({C4_WINDOW:g} T)"
    near = _c4(_fig3(burst=True))
    spread = _c4(_fig3(burst=False))
    assert near.measured[key] > 5 * C4_NEAR_RATIO
    assert spread.measured[key] == pytest.approx(1.0, abs=0.1)
    assert near.measured["HF ratio"] == spread.measured["HF ratio"] == 50.0
    assert near.measured[ctrl] == pytest.approx(1.0, abs=0.1)
    assert "near the switches reproduced" in near.reason
    assert "near the switches not reproduced" in spread.reason
    assert f"is {near.measured[key]:.2f}x that over the rest" in near.reason
    # no amplitude reduction in either: partly reproduced
    assert near.verdict == spread.verdict == "partly reproduced"
    # with an amplitude reduction as well, every part holds
    assert _c4(_fig3(burst=True, amp_sshi=0.6)).verdict == "reproduced"


def _fig4(*, converged: bool) -> xr.Dataset:
    """Fig. 4 at alpha = 0.05, 0.5: efficiencies (the optimal electrode
    doubles eta) and electrodes; unconverged: every optimum keeps the
    predictor's [0.325, 0.825] (length 0.5), one of them its beta too."""
    alphas, circuits = [0.05, 0.5], ["standard", "sshi_rlc"]
    eta_full = np.array([[1e-5, 1.7e-5], [1e-3, 1.4e-3]])
    eta = np.stack([eta_full, 2.0 * eta_full], axis=-1)
    geo = (0.4, 0.95) if converged else (0.325, 0.825)
    sm = np.stack([np.zeros((2, 2)), np.full((2, 2), geo[0])], axis=-1)
    sp = np.stack([np.ones((2, 2)), np.full((2, 2), geo[1])], axis=-1)
    beta = np.stack([np.full((2, 2), 0.9), np.full((2, 2), 0.85)], axis=-1)
    beta[0, 0, 1] = 0.888  # alpha = 0.05 standard: the predictor's start itself
    dims3, dims2 = ("alpha", "circuit", "electrode"), ("alpha", "circuit")
    return xr.Dataset(
        {
            "efficiency": (dims3, eta),
            "amplitude": (dims3, np.full((2, 2, 2), 0.7)),
            "s_minus": (dims3, sm),
            "s_plus": (dims3, sp),
            "beta": (dims3, beta),
            "sshi_gain": (("alpha", "electrode"), eta[:, 1, :] / eta[:, 0, :] - 1),
            "pred_efficiency": (dims2, 2.0 * eta_full),
            "pred_efficiency_full": (dims2, eta_full),
            "pred_s_minus": (dims2, np.full((2, 2), 0.325)),
            "pred_s_plus": (dims2, np.full((2, 2), 0.825)),
            "pred_beta": (dims2, np.full((2, 2), 0.888)),
        },
        coords={"alpha": alphas, "circuit": circuits, "electrode": ["full", "optimal"]},
    )


def test_c7_c10_state_an_unconverged_electrode_search() -> None:
    """When the optima keep the predictor's length, C7 and C10 say the search
    is not converged, with the count, and that the optimal-electrode numbers
    are lower bounds; a converged search adds nothing."""
    bad = {c.id: c for c in evaluate_claims({"4": _fig4(converged=False)})}
    good = {c.id: c for c in evaluate_claims({"4": _fig4(converged=True)})}
    for cid in ("C7", "C10"):
        assert (
            "The electrode search is not converged: 4 of the 4 optima keep the "
            "weak-coupling predictor's length exactly" in bad[cid].reason
        )
        assert "lower bounds" in bad[cid].reason
        assert "not converged" not in good[cid].reason
    assert bad["C7"].measured["optima keeping the predictor's length"] == "4 of 4"
    assert good["C7"].measured["optima keeping the predictor's length"] == "0 of 4"
    # the gain factor itself (2x) is graded the same either way
    assert bad["C10"].verdict == good["C10"].verdict == "reproduced"


def _with_own_pair(ds: xr.Dataset, ratio: float = 1.3) -> xr.Dataset:
    """Add the own-pair trigger variables of figure_4: the SSHI optimal
    electrode rerun with trigger="pair" is ``ratio`` x the tip trigger's η;
    the pair's Δθ lags θ(L) by 0.398 rad over the predictor's electrode."""
    tip = ds.efficiency.sel(circuit="sshi_rlc", electrode="optimal").values
    std = ds.efficiency.sel(circuit="standard", electrode="optimal").values
    n = ds.sizes["alpha"]
    out = ds.assign(
        pair_efficiency=("alpha", ratio * tip),
        pair_beta=("alpha", np.full(n, 3.1)),
        pair_valid=("alpha", np.ones(n)),
        pair_saturated=("alpha", np.ones(n)),
        pair_sshi_gain=("alpha", ratio * tip / std - 1.0),
        lag_predictor=("alpha", np.full(n, 0.398)),
        lag_uncoupled=("alpha", np.full(n, 0.35)),
        lag_coupled_tip=("alpha", np.full(n, 0.36)),
        lag_coupled_pair=("alpha", np.full(n, 0.36)),
    )
    out.attrs["parameters"] = json.dumps({"q_i": 1.9, "trigger": "tip"})
    return out


def test_c7_c10_report_both_triggers() -> None:
    """C7 and C10 give the paper's (tip) and the own-pair trigger's numbers,
    the measured lag against the issue's "about 0.4 rad", the sine cost of
    switching that early (27 % at 0.398 rad: "about a quarter") and the better
    trigger; the verdicts still grade the paper's trigger. A dataset without
    the own-pair variables (older files) gives the old text."""
    old = {c.id: c for c in evaluate_claims({"4": _fig4(converged=True)})}
    new = {
        c.id: c for c in evaluate_claims({"4": _with_own_pair(_fig4(converged=True))})
    }
    c7, c10 = new["C7"], new["C10"]
    assert "own-pair" not in old["C7"].reason + old["C10"].reason
    assert "extrema of theta(L)" in c7.reason and "own-pair trigger" in c7.reason
    assert "1.300-1.300x the tip trigger's" in c7.reason
    assert "the own-pair trigger is the better engineering choice" in c7.reason
    assert "lags theta(L) by 0.398 rad (confirms the issue's 'about 0.4 rad')" in (
        c7.reason
    )
    assert "early switch costs 27 % of the SSHI power" in c7.reason
    assert "confirms 'about a quarter'" in c7.reason
    assert c7.measured["eta_pair/eta_tip"] == pytest.approx([1.3, 1.3])
    assert c7.measured["beta_opt pair"] == [3.1, 3.1]
    assert "own-pair trigger the SSHI factor is 2.60-2.60" in c10.reason
    assert c10.measured["eta_opt/eta_full SSHI, own-pair trigger"] == pytest.approx(
        [2.6, 2.6]
    )
    assert c7.verdict == old["C7"].verdict and c10.verdict == old["C10"].verdict
    # a tip trigger that wins is named as such
    tip = {
        c.id: c
        for c in evaluate_claims({"4": _with_own_pair(_fig4(converged=True), 0.8)})
    }
    assert "the tip trigger is the better engineering choice" in tip["C7"].reason
