"""The seed paper's claims, measured on the figure datasets.

Each claim C1–C10 of [SSHI16] is evaluated from the datasets of
:mod:`piezoflag.figures` (or, for C9, from the paper's Table 2) and gets one of
the verdicts of :data:`VERDICTS`, with the measured numbers and the reason. The
acceptance criteria are fixed here, in :data:`CRITERIA`, from the paper's own
wording ("about 2×", "≈ 0.9", ...), independently of what the model gives: the
model is never tuned to a claim.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from piezoflag.paper.metrics import (
    extremum_onsets,
    harmonic_amplitudes,
    post_switch_hf_ratio,
    prescribed_sshi_gain,
    switch_onsets,
)
from piezoflag.paper.optima import unconverged_electrodes

__all__ = [
    "CRITERIA",
    "LAG_ABOUT",
    "SINE_COST_ABOUT",
    "VERDICTS",
    "Claim",
    "early_switch_power_ratio",
    "evaluate_claims",
    "table2_groups",
]

#: The verdicts, in report order, and what each means. Every claim gets one.
VERDICTS: dict[str, str] = {
    "reproduced": "every part of the criterion holds",
    "partly reproduced": "the effect is there but its size is outside the "
    "criterion's band (C1), or some parts of a compound claim hold and others "
    "do not (C4, C7)",
    "differs": "the criterion fails",
    "not evaluated": "the figure data behind the claim was not computed",
}

#: Window after each switch (in flapping periods) and the HF power-density ratio
#: above which the high-frequency content of C4 counts as "near the switches".
C4_WINDOW, C4_NEAR_RATIO = 0.05, 1.5

#: The issue's own-pair trigger estimates checked against the measurement:
#: "Δθ over [0.325, 0.825] lags θ(L) by about 0.4 rad" and "a 0.4 rad early
#: switch costs about a quarter of the SSHI power under a sine"; "about" is
#: read as these bands.
LAG_ABOUT, SINE_COST_ABOUT = (0.3, 0.5), (0.2, 0.3)

#: Acceptance criteria of the verdicts, with the paper's wording they encode.
CRITERIA: dict[str, str] = {
    "C1": "'increase of about 100 %': reproduced if the SSHI/standard "
    "max-efficiency ratio is in [1.8, 2.2] (a gain of +80 to +120 %), partly "
    "reproduced if it is in [1.5, 3.0] (within a factor 2 of the claimed gain)",
    "C2": "SSHI beta_opt > standard beta_opt, and standard beta_opt within 15 % of 0.9",
    "C3": "'dynamics unchanged' at alpha = 0.05: |A_SSHI/A_std - 1| and "
    "|f_SSHI/f_std - 1| below 1 %",
    "C4": "at alpha = 0.5, 'reduction of the flapping amplitude': A_SSHI/A_std < 0.98 "
    "(at the paper's beta and at each circuit's optimal beta); 'high-frequency "
    "components': energy of d theta(L)/dt above 3f at least 2x the standard one; "
    "'near the switching event': the power density of that high-passed signal "
    f"in the {C4_WINDOW:g} T after each switch at least {C4_NEAR_RATIO:g}x its "
    "density over the rest of the cycle (Fig. 3 series; the standard run, "
    "without switches, is measured at its theta(L) extrema as a control)",
    "C5": "energy per cycle P_e T larger at alpha = 0.5 than at alpha = 0.05, "
    "both circuits",
    "C6": "relative SSHI gain at the largest alpha below that at the smallest, and "
    "never rising by more than 2 percentage points from one alpha to the next",
    "C7": "optimal electrode raises eta for both circuits at every alpha (> 5 %), and "
    "raises the SSHI relative gain by 5-15 percentage points (mean over alpha)",
    "C8": "eta_max and beta_opt increase monotonically with Q_i",
    "C9": "Table 2 gives |alpha - 0.065| <= 0.007 (the paper's uncertainty), "
    "U* within 2 % of 14.5, Gamma in [140, 160] ('Gamma ~ 150')",
    "C10": "'increased by a factor 2': eta_opt/eta_full in [1.6, 2.4] for both "
    "circuits at every alpha",
}

_STATEMENTS: dict[str, str] = {
    "C1": "SSHI maximum efficiency is about 2x the standard one at alpha = 0.065, "
    "Q_i = 1.9 (Fig. 2, Sec. 3.1)",
    "C2": "SSHI optimal beta is higher than the standard one; standard beta_opt ~ 0.9 "
    "(Fig. 2, Fig. 3 caption)",
    "C3": "At weak coupling the flag dynamics are unchanged by the circuit (Fig. 3a)",
    "C4": "At alpha = 0.5, SSHI reduces the flapping amplitude and adds high-frequency "
    "components near the switches (Fig. 3c)",
    "C5": "Harvested energy per cycle is larger at strong coupling (Fig. 3b,d)",
    "C6": "The relative SSHI gain decreases with alpha (Fig. 4b)",
    "C7": "The optimal electrode raises eta for both circuits and the SSHI relative "
    "gain by about 10 % (Fig. 4)",
    "C8": "eta_max and beta_opt rise with Q_i (Fig. 5)",
    "C9": "Table 2 maps to alpha ~ 0.065, U* ~ 14.5, Gamma ~ 150 (Sec. 2.4)",
    "C10": "The optimal electrode gives about 2x eta (Conclusion)",
}


@dataclass(frozen=True, kw_only=True)
class Claim:
    """One claim, its measured numbers and its verdict."""

    id: str
    statement: str
    criterion: str
    measured: dict[str, Any] = field(default_factory=dict)
    verdict: str = "not evaluated"
    reason: str = ""

    def measured_text(self) -> str:
        """The measured numbers as ``key = value`` text."""
        return "; ".join(f"{k} = {_fmt(v)}" for k, v in self.measured.items())


def _fmt(v: Any) -> str:
    if isinstance(v, float):
        if not math.isfinite(v):
            return "nan"
        return f"{v:.4g}"
    if isinstance(v, list | tuple):
        return "[" + ", ".join(_fmt(x) for x in v) + "]"
    return str(v)


def table2_groups() -> dict[str, float]:
    """Non-dimensional groups from Table 2 of [SSHI16] (SI values).

    μ = 7e-3 kg/m, U∞ = 12.7 m/s, L = 0.1 m, H = 0.03 m, B = 5.3e-5 N m²,
    C = 58 nF, χ = 3.6e-7 C, L_e = 50 mH; α = χ√(L/(BC)),
    U* = L U∞ √(μ/B), Γ = L/(U∞√(L_e C)), M* = ρHL/μ (ρ = 1.2 kg/m³, air).

    Examples
    --------
    >>> g = table2_groups()
    >>> round(g["alpha"], 4), round(g["u_star"], 2), round(g["gamma"], 1)
    (0.0649, 14.6, 146.2)
    """
    mu, u, length, width, b = 7e-3, 12.7, 0.1, 0.03, 5.3e-5
    c, chi, le, rho = 58e-9, 3.6e-7, 50e-3, 1.2
    return {
        "alpha": chi * math.sqrt(length / (b * c)),
        "u_star": length * u * math.sqrt(mu / b),
        "gamma": length / (u * math.sqrt(le * c)),
        "m_star_air": rho * width * length / mu,
        "h_star": width / length,
    }


def _f(x: Any) -> float:
    return float(np.asarray(x))


def _claim(
    cid: str,
    measured: dict[str, Any],
    ok: bool | None,
    reason: str,
    partly: bool = False,
) -> Claim:
    verdict = (
        "not evaluated"
        if ok is None
        else "reproduced"
        if ok
        else "partly reproduced"
        if partly
        else "differs"
    )
    return Claim(
        id=cid,
        statement=_STATEMENTS[cid],
        criterion=CRITERIA[cid],
        measured=measured,
        verdict=verdict,
        reason=reason,
    )


def _waveform(datasets: dict[str, Any]) -> tuple[str, Any, Any, int] | None:
    """θ(L, t) of a standard run at weak coupling, for the prescribed-motion gain.

    Fig. 1(d)'s open-circuit run (α = 0.065, no current) is the closest to the
    uncoupled cycle of Fig. 2; Fig. 3's α = 0.05 run is the fallback.
    """
    if "1d" in datasets:
        d = datasets["1d"].sel(circuit="standard")
        label = "Fig. 1d, standard, open circuit, alpha = 0.065"
    elif "3" in datasets:
        d = _run(datasets["3"], "standard", 0.05)
        label = f"Fig. 3, standard, alpha = 0.05, beta = {_f(d.beta):g}"
    else:
        return None
    t, th = np.asarray(d.t.values, float), np.asarray(d.theta.values, float)
    return label, t, th, round((t[-1] - t[0]) / _f(d.period))


def _inversion(ds: Any) -> float:
    """γ of the Fig. 2 SSHI runs, from the dataset's parameters."""
    from piezoflag.circuits.sshi import inversion_from_q_i
    from piezoflag.paper.constants import Q_I

    try:
        return float(json.loads(ds.attrs["parameters"])["sshi_rlc"]["inversion"])
    except (KeyError, TypeError, ValueError):
        return inversion_from_q_i(Q_I)


def _c1(ds: Any, wave: tuple[str, Any, Any, int] | None) -> Claim:
    """C1, with the gap to the sinusoidal closed form split into its causes."""
    from piezoflag.circuits.sshi import sshi_max_power_ratio

    e = {str(c): _f(ds.opt_efficiency.sel(circuit=c)) for c in ds.circuit.values}
    ratio = e["sshi_rlc"] / e["standard"]
    gamma = _inversion(ds)
    closed = sshi_max_power_ratio(gamma)
    meas: dict[str, Any] = {
        "eta_max standard": e["standard"],
        "eta_max SSHI (Gamma=180)": e["sshi_rlc"],
        "ratio (Gamma=180)": ratio,
        "SSHI gain [%]": 100 * (ratio - 1),
        "ratio (ideal inversion)": e["sshi"] / e["standard"],
        "weak coupling, sinusoidal theta(L)": closed,
    }
    # each optimum against the weak-coupling closed form on the uncoupled
    # cycle's first harmonic (Fig. 2's dotted curves)
    weak = {
        c: _f(ds.opt_efficiency.sel(circuit=c))
        / float(np.max(ds.weak_efficiency.sel(circuit=c).values))
        for c in ("standard", "sshi_rlc")
    }
    meas["eta_max/closed form, standard and SSHI"] = [
        weak["standard"],
        weak["sshi_rlc"],
    ]
    why = (
        f"The closed form for a sinusoidal theta(L) gives {closed:.3f} "
        f"({100 * (closed - 1):+.0f} %). Against their closed forms on the "
        "uncoupled cycle's first harmonic (Fig. 2, dotted), the standard optimum "
        f"is at {weak['standard']:.3f} and the SSHI one at {weak['sshi_rlc']:.3f}."
    )
    if wave is not None:
        label, t, th, k = wave
        try:
            w_all = prescribed_sshi_gain(t, th, gamma, n_cycles=k)
            w13 = prescribed_sshi_gain(t, th, gamma, n_cycles=k, harmonics=(1, 3))
        except ValueError as err:  # not two extrema per cycle: no SSHI gain
            wave = None
            why += f" The prescribed-motion gain was not computed ({err})"
    if wave is not None:
        h1, h3 = harmonic_amplitudes(t, th, n_cycles=k, orders=(1, 3))
        meas |= {
            "weak coupling, simulated theta(L)": w_all,
            "weak coupling, 1st + 3rd harmonics": w13,
            "|Theta_3/Theta_1|": h3 / h1,
        }
        share = (closed - w_all) / (closed - ratio) if closed != ratio else math.nan
        why += (
            " The prescribed-motion (weak-coupling) gain on the simulated "
            f"theta(L, t) itself ({label}) is {w_all:.3f}, and {w13:.3f} with its "
            f"1st and 3rd harmonics only (|Theta_3/Theta_1| = {h3 / h1:.3f}): the "
            "non-sinusoidal waveform of the large-amplitude cycle, mainly its third "
            f"harmonic, accounts for {100 * share:.0f} % of the gap to "
            f"{closed:.3f}; the coupling feedback (coupled ratio over the "
            f"prescribed-motion one) changes it by {100 * (ratio / w_all - 1):+.2f} %."
        )
    ok = 1.8 <= ratio <= 2.2
    return _claim(
        "C1",
        meas,
        ok,
        f"SSHI gives {100 * (ratio - 1):+.0f} %, the paper says about +100 % "
        f"(eta_max ratio {ratio:.3f}). " + why,
        partly=1.5 <= ratio <= 3.0,
    )


def _c2(ds: Any) -> Claim:
    b = {str(c): _f(ds.opt_beta.sel(circuit=c)) for c in ds.circuit.values}
    ok2 = b["sshi_rlc"] > b["standard"] and abs(b["standard"] / 0.9 - 1) <= 0.15
    return _claim(
        "C2",
        {
            "beta_opt standard": b["standard"],
            "beta_opt SSHI (Gamma=180)": b["sshi_rlc"],
            "beta_opt SSHI ideal": b["sshi"],
            "weak-coupling 1/omega, x_opt/omega": [
                _f(ds.weak_beta_opt.sel(circuit="standard")),
                _f(ds.weak_beta_opt.sel(circuit="sshi")),
            ],
        },
        ok2,
        f"standard optimum {b['standard']:.3f} vs paper 0.9; SSHI optimum "
        f"{b['sshi_rlc']:.3f} (the paper's Fig. 3 uses beta = 4 for SSHI).",
    )


def _run(ds3: Any, kind: str, alpha: float) -> Any:
    m = (ds3.kind == kind) & (np.abs(ds3.alpha - alpha) < 1e-9)
    return ds3.isel(run=int(np.flatnonzero(m.values)[0]))


def _c3_c5(ds3: Any, ds4: Any | None) -> list[Claim]:
    s05, r05 = _run(ds3, "standard", 0.05), _run(ds3, "sshi_rlc", 0.05)
    s5, r5 = _run(ds3, "standard", 0.5), _run(ds3, "sshi_rlc", 0.5)
    da = _f(r05.amplitude / s05.amplitude) - 1
    df = _f(r05.frequency / s05.frequency) - 1
    ok3 = abs(da) < 0.01 and abs(df) < 0.01
    c3 = _claim(
        "C3",
        {"A_SSHI/A_std - 1": da, "f_SSHI/f_std - 1": df},
        ok3,
        "at alpha = 0.05 (paper's beta: 0.9 standard, 4 SSHI) amplitude and "
        f"frequency differ by {100 * da:.2f} % and {100 * df:.2f} %.",
    )
    c4 = _c4(s5, r5, ds4)
    e = {
        k: _f(d.energy_harvested)
        for k, d in (
            ("std 0.05", s05),
            ("SSHI 0.05", r05),
            ("std 0.5", s5),
            ("SSHI 0.5", r5),
        )
    }
    ok5 = e["std 0.5"] > e["std 0.05"] and e["SSHI 0.5"] > e["SSHI 0.05"]
    e |= {
        "piezo work/cycle SSHI 0.5": _f(r5.piezo_work),
        "switch loss/cycle SSHI 0.5": _f(r5.energy_switch),
    }
    c5 = _claim(
        "C5",
        e,
        ok5,
        f"P_e T grows {e['std 0.5'] / e['std 0.05']:.0f}x (standard) and "
        f"{e['SSHI 0.5'] / e['SSHI 0.05']:.0f}x (SSHI) from alpha 0.05 to 0.5. "
        "The theta-v loop area times alpha/U* is the piezoelectric work, i.e. "
        "harvested energy plus switch loss (equal to P_e T only for the standard "
        "load).",
    )
    return [c3, c4, c5]


def _hf_after(d: Any, onsets: Any, window: float) -> float:
    """:func:`post_switch_hf_ratio` of θ̇(L) of one Fig. 3 run."""
    t, x = np.asarray(d.t.values, float), np.asarray(d.theta_dot.values, float)
    k = round((t[-1] - t[0]) / _f(d.period))
    return post_switch_hf_ratio(t, x, onsets, n_cycles=k, window=window)


def _c4(s5: Any, r5: Any, ds4: Any | None) -> Claim:
    """C4 at α = 0.5: amplitude, HF content, and HF content near the switches.

    "Near the switches": the SSHI run's switches are its voltage jumps; the
    standard run, without switches, is measured after its θ(L) extrema (where
    SSHI switches) as a control. The SSHI ratio is also given for half and
    twice the criterion's window, since it depends on the window.
    """
    ar = _f(r5.amplitude / s5.amplitude)
    hf = _f(r5.hf_theta_dot / s5.hf_theta_dot)
    on = switch_onsets(np.asarray(r5.v.values))
    near = {w: _hf_after(r5, on, w) for w in (C4_WINDOW / 2, C4_WINDOW, 2 * C4_WINDOW)}
    ctrl = _hf_after(s5, extremum_onsets(np.asarray(s5.theta_dot.values)), C4_WINDOW)
    meas: dict[str, Any] = {
        "A_SSHI/A_std (beta 4 / 0.9)": ar,
        "HF(theta_dot) SSHI": _f(r5.hf_theta_dot),
        "HF(theta_dot) std": _f(s5.hf_theta_dot),
        "HF ratio": hf,
        "HF(theta) ratio": _f(r5.hf_theta / s5.hf_theta),
    }
    meas |= {f"HF after switch/elsewhere SSHI ({w:g} T)": r for w, r in near.items()}
    meas[f"HF after switch/elsewhere std (control) ({C4_WINDOW:g} T)"] = ctrl
    ar_opt = math.nan
    if ds4 is not None and np.any(np.abs(ds4.alpha.values - 0.5) < 1e-9):
        d = ds4.sel(alpha=0.5, electrode="full")
        ar_opt = _f(
            d.amplitude.sel(circuit="sshi_rlc") / d.amplitude.sel(circuit="standard")
        )
        meas["A_SSHI/A_std (each at its optimal beta)"] = ar_opt
        meas["beta_opt std, SSHI"] = [
            _f(d.beta.sel(circuit="standard")),
            _f(d.beta.sel(circuit="sshi_rlc")),
        ]
    amp_ok = ar < 0.98 and (math.isnan(ar_opt) or ar_opt < 0.98)
    hf_ok = hf >= 2.0
    near_ok = hf_ok and near[C4_WINDOW] >= C4_NEAR_RATIO
    others = ", ".join(
        f"{r:.2f} over {w:g} T" for w, r in near.items() if w != C4_WINDOW
    )
    parts = [amp_ok, hf_ok, near_ok]
    return _claim(
        "C4",
        meas,
        all(parts),
        f"high-frequency content {'reproduced' if hf_ok else 'not reproduced'} "
        f"(energy of theta_dot(L) above 3f is {hf:.1f}x the standard one); "
        f"near the switches {'reproduced' if near_ok else 'not reproduced'}: its "
        f"power density in the {C4_WINDOW:g} T after each switch is "
        f"{near[C4_WINDOW]:.2f}x that over the rest of the cycle ({others}; the "
        f"standard run at the same phase, without switches: {ctrl:.2f}); "
        f"amplitude reduction {'reproduced' if amp_ok else 'not reproduced'}: "
        f"A_SSHI/A_std = {ar:.4f}"
        + (
            f" at the paper's beta, {ar_opt:.4f} at the optimal betas"
            if math.isfinite(ar_opt)
            else ""
        )
        + (
            ""
            if amp_ok
            else ": the switching torque does not reduce the saturated amplitude "
            f"in this model (A changes by {100 * abs(ar - 1):.2f} % between "
            "circuits at alpha = 0.5)"
        )
        + ".",
        partly=any(parts),
    )


def early_switch_power_ratio(phase: float, inversion: float) -> float:
    """Ideal-SSHI power when every switch comes ``phase`` rad early, over on time.

    Under a prescribed sine θ = sin(ωt) (v' = −v/β − θ', docs/model.md §5.5),
    inversions v → −γ v at ωt_s = π/2 − ``phase`` (mod π) instead of at the
    extrema of θ; each power is maximised over the load β. Between switches
    v = v_p + c e^{−(t−t_s)/β} with v_p the resistive periodic response and,
    by half-wave antisymmetry, c = −(1 + γ) v_p(t_s)/(1 − γ e^{−π/(ωβ)});
    ⟨v²⟩/β is integrated on 4001 points of the half period (trapezoid,
    relative error < 1e-8 on these smooth segments).

    Parameters
    ----------
    phase
        Switch advance [rad] (< 0: late).
    inversion
        γ in (0, 1).

    Returns
    -------
    float
        max_β P(phase) / max_β P(0).

    Examples
    --------
    >>> round(early_switch_power_ratio(0.0, 0.4375), 6)
    1.0
    >>> round(early_switch_power_ratio(0.4, math.exp(-math.pi / 3.8)), 3)
    0.728
    """
    from scipy.optimize import minimize_scalar

    g = float(inversion)

    def power(phi: float, beta: float) -> float:
        amp = -1.0 / (1j + 1.0 / beta)  # v_p = Re(amp e^{it}) for θ' = cos t

        def vp(t: Any) -> Any:
            return np.real(amp * np.exp(1j * t))

        ts = 0.5 * math.pi - phi
        c = -(1.0 + g) * vp(ts) / (1.0 - g * math.exp(-math.pi / beta))
        t = np.linspace(ts, ts + math.pi, 4001)
        v = vp(t) + c * np.exp(-(t - ts) / beta)
        return float(np.trapezoid(v**2, t) / (math.pi * beta))

    def best(phi: float) -> float:
        r = minimize_scalar(
            lambda u: -power(phi, math.exp(u)),
            bounds=(-3.0, 5.0),
            method="bounded",
            options={"xatol": 1e-8},
        )
        return -float(r.fun)

    return best(float(phase)) / best(0.0)


def _own_pair(ds4: Any) -> tuple[dict[str, Any], str, list[float]]:
    """Measured numbers and text of the own-pair trigger beside the paper's.

    Empty when the dataset predates the ``pair_*`` variables of Fig. 4.
    """
    if "pair_efficiency" not in ds4:
        return {}, "", []
    from piezoflag.circuits.sshi import inversion_from_q_i

    params = json.loads(ds4.attrs.get("parameters", "{}"))
    q_i = float(params.get("q_i", 1.9))
    tip = ds4.sel(circuit="sshi_rlc", electrode="optimal")
    eta_tip = [float(x) for x in tip.efficiency.values]
    eta_pair = [float(x) for x in ds4.pair_efficiency.values]
    full = [float(x) for x in ds4.efficiency.sel(circuit="sshi_rlc", electrode="full")]
    ratio = [p / t for p, t in zip(eta_pair, eta_tip, strict=True)]
    lag_u = [float(x) for x in ds4.lag_uncoupled.values]
    lag_p = [float(x) for x in ds4.lag_predictor.values]
    lag_c = [float(x) for x in ds4.lag_coupled_tip.values]
    sine = [early_switch_power_ratio(x, inversion_from_q_i(q_i)) for x in lag_u]
    keep = [1.0 / r for r in ratio]
    # the estimates are stated for the predictor's electrode
    pred = (float(ds4.pred_s_minus[0, -1]), float(ds4.pred_s_plus[0, -1]))
    sine_p = early_switch_power_ratio(lag_p[0], inversion_from_q_i(q_i))
    lag_ok = LAG_ABOUT[0] <= lag_p[0] <= LAG_ABOUT[1]
    sine_ok = SINE_COST_ABOUT[0] <= 1 - sine_p <= SINE_COST_ABOUT[1]
    # a trigger wins if it is never worse (to 0.1 %, the β search's resolution)
    # and better by more than 1 % somewhere
    better = (
        "own-pair"
        if min(ratio) >= 0.999 and max(ratio) > 1.01
        else "tip"
        if max(ratio) <= 1.001 and min(ratio) < 0.99
        else None
    )
    meas = {
        "eta SSHI optimal electrode, tip trigger (paper)": eta_tip,
        "eta SSHI optimal electrode, own-pair trigger": eta_pair,
        "beta_opt tip": [float(x) for x in tip.beta.values],
        "beta_opt pair": [float(x) for x in ds4.pair_beta.values],
        "eta_pair/eta_tip": ratio,
        "lag of dtheta_pair behind theta(L), uncoupled, predictor electrode "
        "[rad]": lag_p,
        "same, optimal electrode [rad]": lag_u,
        "same, coupled tip-trigger run [rad]": lag_c,
        "sine: P(switch early by the predictor lag)/P(on time)": sine_p,
        "sine: same, optimal-electrode lags": sine,
    }
    a = [float(x) for x in ds4.alpha.values]
    text = (
        " Trigger: the paper's (extrema of theta(L), [SSHI16] Sec. 2.2) gives the "
        f"SSHI optimal-electrode eta {_fmt(eta_tip)}; the own-pair trigger "
        f"(extrema of its own dtheta) on the same electrode, at its own optimal "
        f"beta, gives {_fmt(eta_pair)} (alpha = {_fmt(a)}; a lower bound for "
        "that trigger: the electrode is the tip trigger's optimum, not searched "
        "again), "
        f"{min(ratio):.3f}-{max(ratio):.3f}x the tip trigger's (the tip trigger "
        f"keeps {100 * min(keep):.0f}-{100 * max(keep):.0f} % of the own-pair "
        "SSHI power)"
        + (
            f" and the {better} trigger is the better engineering choice, measured"
            if better
            else " and neither trigger wins at every alpha"
        )
        + f". On the uncoupled cycle dtheta over the predictor's electrode "
        f"[{pred[0]:.3f}, {pred[1]:.3f}] lags theta(L) by {lag_p[0]:.3f} rad "
        f"({'confirms' if lag_ok else 'refutes'} the issue's 'about 0.4 rad'), and "
        f"over the optimal electrodes by {min(lag_u):.3f}-{max(lag_u):.3f} rad "
        f"({min(lag_c):.3f}-{max(lag_c):.3f} rad on the coupled tip-trigger runs); "
        f"under a sine a {lag_p[0]:.3f} rad early switch costs "
        f"{100 * (1 - sine_p):.0f} % of the SSHI power at the optimal load "
        f"({'confirms' if sine_ok else 'refutes'} 'about a quarter'), and an "
        f"early switch by the optimal electrodes' lags "
        f"{100 * (1 - max(sine)):.0f}-{100 * (1 - min(sine)):.0f} %."
    )
    return meas, text, [p / f for p, f in zip(eta_pair, full, strict=True)]


def _c6_c7_c10(ds4: Any) -> list[Claim]:
    a = [float(x) for x in ds4.alpha.values]
    g_full = [float(x) for x in ds4.sshi_gain.sel(electrode="full").values]
    g_opt = [float(x) for x in ds4.sshi_gain.sel(electrode="optimal").values]
    rises = np.diff(g_full)
    ok6 = g_full[-1] < g_full[0] and bool(np.all(rises < 0.02))
    c6 = _claim(
        "C6",
        {
            "alpha": a,
            "gain full electrode [%]": [100 * g for g in g_full],
            "gain optimal electrode [%]": [100 * g for g in g_opt],
        },
        ok6,
        f"relative SSHI gain falls from {100 * g_full[0]:.1f} % at alpha = {a[0]:g} "
        f"to {100 * g_full[-1]:.1f} % at alpha = {a[-1]:g}.",
    )
    eta = ds4.efficiency
    rat = {
        str(c): [
            float(x)
            for x in (
                eta.sel(circuit=c, electrode="optimal")
                / eta.sel(circuit=c, electrode="full")
            ).values
        ]
        for c in ds4.circuit.values
    }
    improved = all(r > 1.05 for v in rat.values() for r in v)
    dgain = float(np.mean(np.array(g_opt) - np.array(g_full)))
    ok7 = improved and 0.05 <= dgain <= 0.15
    geo = [
        [
            float(ds4.s_minus.sel(alpha=x, circuit=c, electrode="optimal")),
            float(ds4.s_plus.sel(alpha=x, circuit=c, electrode="optimal")),
        ]
        for x in a
        for c in ds4.circuit.values
    ]
    own_meas, own_text, rat_pair = _own_pair(ds4)
    dgain_pair = (
        float(np.mean(ds4.pair_sshi_gain.values - np.array(g_full)))
        if own_text
        else math.nan
    )
    bad = unconverged_electrodes(ds4)
    n_opt = ds4.sizes["alpha"] * ds4.sizes["circuit"]
    unconv = (
        f" The electrode search is not converged: {len(bad)} of the {n_opt} optima "
        "keep the weak-coupling predictor's length exactly (see 'Electrode "
        "search'), so the optimal-electrode efficiencies are lower bounds"
        if bad
        else ""
    )
    c7 = _claim(
        "C7",
        {
            "optima keeping the predictor's length": f"{len(bad)} of {n_opt}",
            "eta_opt/eta_full standard": rat["standard"],
            "eta_opt/eta_full SSHI": rat["sshi_rlc"],
            "gain change [points]": 100 * dgain,
            "gain change per alpha [points]": [
                100 * (o - f) for o, f in zip(g_opt, g_full, strict=True)
            ],
            "optimal [s-, s+] (alpha x circuit)": geo,
        }
        | own_meas,
        ok7,
        f"optimal electrode {'raises' if improved else 'does not always raise'} "
        f"eta for both circuits; the SSHI relative gain changes by {100 * dgain:+.1f} "
        "points on average (per-alpha values scatter, see measured; the electrode "
        "search is local at strong coupling). At weak coupling the predictor "
        "(MODEL 6.4) gives the same optimal electrode and the same gain factor "
        "for both circuits, so the relative SSHI gain is expected to stay nearly "
        "unchanged; the predictor assumes switches at the pair's own extrema, so "
        "with the tip trigger that expectation holds for the full electrode only."
        + (unconv and unconv + " and the gain change is uncertain in both directions.")
        + (
            own_text
            and own_text
            + " With the own-pair trigger the SSHI relative gain changes by "
            f"{100 * dgain_pair:+.1f} points on average (paper's trigger: "
            f"{100 * dgain:+.1f})."
        ),
        partly=improved,
    )
    allr = [r for v in rat.values() for r in v]
    ok10 = all(1.6 <= r <= 2.4 for r in allr)
    pg = [
        float(x)
        for x in (ds4.pred_efficiency / ds4.pred_efficiency_full)
        .sel(circuit="standard")
        .values
    ]
    c10 = _claim(
        "C10",
        {
            "eta_opt/eta_full standard": rat["standard"],
            "eta_opt/eta_full SSHI": rat["sshi_rlc"],
            "weak-coupling predicted gain": pg,
        }
        | ({"eta_opt/eta_full SSHI, own-pair trigger": rat_pair} if rat_pair else {}),
        ok10,
        f"measured gain factors {min(allr):.2f}-{max(allr):.2f} "
        f"(weak-coupling predictor {pg[0]:.2f}) with the paper's trigger "
        "(extrema of theta(L))"
        + (
            f"; with the own-pair trigger the SSHI factor is "
            f"{min(rat_pair):.2f}-{max(rat_pair):.2f} (the verdict grades the "
            "paper's trigger; see C7 for the comparison)"
            if rat_pair
            else ""
        )
        + "."
        + (unconv and unconv + ", and so are these gain factors."),
    )
    return [c6, c7, c10]


def _c8(ds5: Any) -> Claim:
    q = [float(x) for x in ds5.q_i.values]
    e = [float(x) for x in ds5.opt_efficiency.values]
    b = [float(x) for x in ds5.opt_beta.values]
    ok = bool(np.all(np.diff(e) > 0) and np.all(np.diff(b) > 0))
    return _claim(
        "C8",
        {
            "Q_i": q,
            "eta_max": e,
            "beta_opt": b,
            "weak-coupling x_opt/omega": [float(x) for x in ds5.weak_beta_opt.values],
        },
        ok,
        "eta_max and beta_opt "
        + ("both rise" if ok else "do not both rise")
        + f" with Q_i over {q[0]:g}-{q[-1]:g} (alpha = 0.25, Gamma = 180).",
    )


def _c9() -> Claim:
    g = table2_groups()
    ok = (
        abs(g["alpha"] - 0.065) <= 0.007
        and abs(g["u_star"] / 14.5 - 1) <= 0.02
        and 140 <= g["gamma"] <= 160
    )
    return _claim(
        "C9",
        g,
        ok,
        f"alpha = {g['alpha']:.4f}, U* = {g['u_star']:.2f}, Gamma = "
        f"{g['gamma']:.1f}; aside: M* = rho H L/mu with air (rho = 1.2) is "
        f"{g['m_star_air']:.3f}, not the 0.67 used by the paper (that needs "
        "rho ~ 1.56 kg/m^3); the simulations use the paper's M* = 0.67.",
    )


def evaluate_claims(datasets: dict[str, Any]) -> list[Claim]:
    """Evaluate C1–C10 from the figure datasets (keys ``"2"``, ``"3"``, ...).

    Claims whose figure is missing get the verdict ``not evaluated``.

    Returns
    -------
    list of Claim
        In order C1 … C10.
    """
    out: dict[str, Claim] = {"C9": _c9()}
    if "2" in datasets:
        out["C1"] = _c1(datasets["2"], _waveform(datasets))
        out["C2"] = _c2(datasets["2"])
    if "3" in datasets:
        out |= {c.id: c for c in _c3_c5(datasets["3"], datasets.get("4"))}
    if "4" in datasets:
        out |= {c.id: c for c in _c6_c7_c10(datasets["4"])}
    if "5" in datasets:
        out["C8"] = _c8(datasets["5"])
    ids = [f"C{k}" for k in range(1, 11)]
    return [out.get(i, _claim(i, {}, None, "figure data not computed")) for i in ids]
