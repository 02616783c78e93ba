"""The seed paper's claims, measured on the figure datasets.

Each claim C1–C10 of [SSHI16] is evaluated from the datasets of
:mod:`piezoflag.figures` (or, for C9, from the paper's Table 2) and gets a
verdict: ``reproduced``, ``partly reproduced`` or ``differs``, with the
measured numbers and the reason. The acceptance criteria are fixed here, in
:data:`CRITERIA`, from the paper's own wording ("about 2×", "≈ 0.9", ...),
before and independently of what the model gives: the model is never tuned to
a claim.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = ["CRITERIA", "Claim", "evaluate_claims", "table2_groups"]

#: Acceptance criteria of the verdicts, with the paper's wording they encode.
CRITERIA: dict[str, str] = {
    "C1": "'increase of about 100 %': SSHI/standard max-efficiency ratio in [1.6, 2.4]",
    "C2": "SSHI beta_opt > standard beta_opt, and standard beta_opt within 15 % of 0.9",
    "C3": "'dynamics unchanged' at alpha = 0.05: |A_SSHI/A_std - 1| and "
    "|f_SSHI/f_std - 1| below 1 %",
    "C4": "at alpha = 0.5, 'reduction of the flapping amplitude': A_SSHI/A_std < 0.98 "
    "(at the paper's beta and at each circuit's optimal beta); 'high-frequency "
    "components': energy of d theta(L)/dt above 3f at least 2x the standard one",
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


def _c1_c2(ds: Any) -> list[Claim]:
    e = {str(c): _f(ds.opt_efficiency.sel(circuit=c)) for c in ds.circuit.values}
    b = {str(c): _f(ds.opt_beta.sel(circuit=c)) for c in ds.circuit.values}
    ratio = e["sshi_rlc"] / e["standard"]
    ratio_ideal = e["sshi"] / e["standard"]
    from piezoflag.circuits.sshi import sshi_max_power_ratio

    weak = sshi_max_power_ratio(math.exp(-math.pi / 3.8))
    ok1 = 1.6 <= ratio <= 2.4
    c1 = _claim(
        "C1",
        {
            "eta_max standard": e["standard"],
            "eta_max SSHI (Gamma=180)": e["sshi_rlc"],
            "ratio (Gamma=180)": ratio,
            "ratio (ideal inversion)": ratio_ideal,
            "weak-coupling closed form": weak,
        },
        ok1,
        f"measured ratio {ratio:.3f} ({'inside' if ok1 else 'outside'} [1.6, 2.4]). "
        f"The closed form for a sinusoidal Delta theta gives {weak:.3f}; the standard "
        "optimum matches its closed form (Fig. 2), the SSHI one falls below it. The "
        "gap is the non-sinusoidal waveform of the large-amplitude cycle (A = 0.71), "
        "not the coupling: the coupled SSHI/standard power ratio equals that of the "
        "prescribed-motion circuit driven by the simulated theta(L, t) itself to "
        "0.2 % (at beta = 3: 3.24, against 3.52 for a sine), and near threshold "
        "(U* = 13, A = 0.18) it matches the sinusoidal closed form to 0.9 % "
        "(tests/validation/test_coupled_circuits.py::test_weak_coupling_sshi_gain).",
    )
    ok2 = b["sshi_rlc"] > b["standard"] and abs(b["standard"] / 0.9 - 1) <= 0.15
    c2 = _claim(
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
    return [c1, c2]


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
    ar = _f(r5.amplitude / s5.amplitude)
    hf = _f(r5.hf_theta_dot / s5.hf_theta_dot)
    meas: dict[str, Any] = {
        "A_SSHI/A_std (beta 4 / 0.9)": ar,
        "HF(theta_dot) SSHI": _f(r5.hf_theta_dot),
        "HF(theta_dot) std": _f(s5.hf_theta_dot),
        "HF ratio": hf,
        "HF(theta) ratio": _f(r5.hf_theta / s5.hf_theta),
    }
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
    c4 = _claim(
        "C4",
        meas,
        amp_ok and hf_ok,
        f"high-frequency content {'reproduced' if hf_ok else 'not reproduced'} "
        f"(energy of theta_dot(L) above 3f is {hf:.1f}x the standard one, visible "
        f"near the switches in Fig. 3c); amplitude reduction "
        f"{'reproduced' if amp_ok else 'not reproduced'}: A_SSHI/A_std = {ar:.4f}"
        + (
            f" at the paper's beta, {ar_opt:.4f} at the optimal betas"
            if math.isfinite(ar_opt)
            else ""
        )
        + ": the switching torque does not reduce the saturated amplitude in "
        "this model (A changes by well under 1 % between circuits at alpha = 0.5).",
        partly=hf_ok or amp_ok,
    )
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
    c7 = _claim(
        "C7",
        {
            "eta_opt/eta_full standard": rat["standard"],
            "eta_opt/eta_full SSHI": rat["sshi_rlc"],
            "gain change [points]": 100 * dgain,
            "gain change per alpha [points]": [
                100 * (o - f) for o, f in zip(g_opt, g_full, strict=True)
            ],
            "optimal [s-, s+] (alpha x circuit)": geo,
        },
        ok7,
        f"optimal electrode {'raises' if improved else 'does not always raise'} "
        f"eta for both circuits; the SSHI relative gain changes by {100 * dgain:+.1f} "
        "points on average (per-alpha values scatter, see measured; the electrode "
        "search is local at strong coupling). At weak coupling the predictor "
        "(MODEL 6.4) gives the same optimal electrode and the same gain factor "
        "for both circuits, so the relative SSHI gain is expected to stay nearly "
        "unchanged.",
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
        },
        ok10,
        f"measured gain factors {min(allr):.2f}-{max(allr):.2f} "
        f"(weak-coupling predictor {pg[0]:.2f}).",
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
        out |= {c.id: c for c in _c1_c2(datasets["2"])}
    if "3" in datasets:
        out |= {c.id: c for c in _c3_c5(datasets["3"], datasets.get("4"))}
    if "4" in datasets:
        out |= {c.id: c for c in _c6_c7_c10(datasets["4"])}
    if "5" in datasets:
        out["C8"] = _c8(datasets["5"])
    ids = [f"C{k}" for k in range(1, 11)]
    return [out.get(i, _claim(i, {}, None, "figure data not computed")) for i in ids]
