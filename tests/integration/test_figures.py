"""Every figure of the seed paper in --quick mode, pinned numbers, claims report.

One module-scoped fixture runs ``piezoflag figure NAME --quick`` for every
figure (the CLI path users take) into one directory; ``reproduce --quick
--reuse`` then rebuilds the report from those files, so each figure is
computed once (about 4–5 min on 2 cores in total). The pinned numbers were
measured with this code at the QUICK preset (N = 10; Δt = 0.0294 without
switching, the Lawson step at Δt = 0.01 with SSHI; docs/speed.md "The whole
paper"); the tolerances are stated per test. The runs are deterministic (no
random numbers; fixed steps), so the tolerances cover only platform round-off,
tolerance-driven stopping (saturation_tol = 1e-5) and the optimiser's own
resolution.
"""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

import numpy as np
import pytest

from piezoflag.cli import main
from piezoflag.paper.claims import evaluate_claims
from piezoflag.paper.figures import FIGURES, load_figure_data

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def quick_dir(tmp_path_factory):
    # module scope: main() directly (the function-scoped ``cli`` runner cannot
    # serve a module fixture); each figure is computed once for every test
    out = tmp_path_factory.mktemp("figures_quick")
    # in CI the quick report of .ci/run already holds the figures' data: copy
    # it and redraw with --reuse (the data are checked to be of this
    # resolution and version, else recomputed)
    made = os.environ.get("PIEZOFLAG_REPORT_DIR")
    if made:  # every figure's data, the beyond-the-paper circuits figure too
        for src in Path(made).glob("fig*.nc"):
            shutil.copy(src, out / src.name)
    for name in FIGURES:
        assert main(["figure", name, "--quick", "--reuse", "--out", str(out)]) == 0
    return out


@pytest.mark.parametrize("name", list(FIGURES))
def test_figure_files_and_metadata(quick_dir, name):
    """PNG, PDF and netCDF exist; the data describe themselves."""
    for ext in ("png", "pdf", "nc"):
        f = quick_dir / f"fig{name}.{ext}"
        assert f.is_file() and f.stat().st_size > 1000, f
    ds = load_figure_data(quick_dir / f"fig{name}.nc")
    for key in ("parameters", "conventions", "piezoflag_version", "resolution"):
        assert key in ds.attrs
    assert json.loads(ds.attrs["resolution"])["name"] == "quick"
    params = json.loads(ds.attrs["parameters"])
    assert params["flag"]["u_star"] == 14.5 and params["flag"]["m_star"] == 0.67
    assert params["flag"]["h_star"] == 0.3 and params["flag"]["c_d"] == 1.8
    assert "valid" in ds and "saturated" in ds


def test_fig2_optima(quick_dir):
    """Fig. 2 (α = 0.065, Q_i = 1.9, Γ = 180), quick grid + Brent refinement.

    Measured: standard β_opt = 0.885, η_max = 1.577e-5; resolved SSHI
    β_opt = 3.03, η_max = 2.778e-5; ratio 1.761. Tolerances: β_opt ±8 % (the
    quick Brent tolerance is 0.04 in ln β and η is flat at the optimum),
    η_max ±1 % (second order in the β error), ratio ±1.5 %.
    """
    ds = load_figure_data(quick_dir / "fig2.nc")
    b = ds.opt_beta.sel(circuit=["standard", "sshi_rlc"]).values
    e = ds.opt_efficiency.sel(circuit=["standard", "sshi_rlc"]).values
    assert abs(b[0] / 0.885 - 1) < 0.08 and abs(b[1] / 3.03 - 1) < 0.08
    assert abs(e[0] / 1.577e-5 - 1) < 0.01 and abs(e[1] / 2.778e-5 - 1) < 0.01
    assert abs(e[1] / e[0] / 1.761 - 1) < 0.015
    # the standard optimum sits at the weak-coupling 1/ω (MODEL.md §6.4) to 3 %
    assert abs(b[0] / float(ds.weak_beta_opt.sel(circuit="standard")) - 1) < 0.03
    # every run is a regular answer, and none is inside the cubic model's
    # calibrated validity: A ≈ 0.7 at the paper's point (docs/full_model.md §7)
    assert not bool(ds.valid.any())


def test_fig3_amplitude_ratio_and_energy(quick_dir):
    """Fig. 3 at α = 0.5: A_SSHI/A_std = 1.0025 (β = 4 vs 0.9), ±0.003.

    Also the bookkeeping of the θ–v loop: −(α/U*)∮v dθ = P_e T + switch
    loss per cycle (MODEL.md (2.4)), to 1 % (trapezoid on the samples).
    """
    ds = load_figure_data(quick_dir / "fig3.nc")
    k = list(ds.run.values)
    a = ds.amplitude.values
    ratio = a[k.index("sshi_rlc_a0.5")] / a[k.index("standard_a0.5")]
    assert abs(ratio - 1.0025) < 0.003
    w = ds.piezo_work.values
    e = (ds.energy_harvested + ds.energy_switch).values
    np.testing.assert_allclose(w, e, rtol=0.01)


def test_fig4_optimal_electrode(quick_dir):
    """Fig. 4: optimal electrode at α = 0.05 (standard; no switch, so the SSHI
    trigger does not enter).

    Measured span [0.33, 0.83] (weak-coupling predictor [0.325, 0.825]);
    tolerance ±0.05 on each end (quadratic search to 0.0025 in s, but a flat
    optimum).
    The gain over the full electrode is pinned to 2.0 ± 0.1.
    """
    ds = load_figure_data(quick_dir / "fig4.nc")
    d = ds.sel(alpha=0.05, circuit="standard")
    sm, sp = (
        float(d.s_minus.sel(electrode="optimal")),
        float(d.s_plus.sel(electrode="optimal")),
    )
    assert abs(sm - 0.33) < 0.05 and abs(sp - 0.83) < 0.05
    g = float(
        d.efficiency.sel(electrode="optimal") / d.efficiency.sel(electrode="full")
    )
    assert abs(g - 2.0) < 0.1


def test_fig4_both_triggers(quick_dir):
    """Fig. 4: SSHI on the paper's tip trigger, and the own-pair rerun on the
    same optimal electrode (no new search), named in C7 and C10.

    Measured at QUICK: η_pair/η_tip = 1.424, 1.261, 1.011 at α = 0.05, 0.25,
    0.5 (FULL: 1.419 at α = 0.05, 1.300 and 1.297 at α = 0.2 and 0.3, 1.012
    at α = 0.5). At α = 0.5 the SSHI optimum is the edge chain's [0, 0.94],
    nearly the full electrode, where the two triggers are almost one signal
    (docs/speed.md "The whole paper"; with QUICK's Nelder-Mead search before
    issue #13's re-baseline it was an interior electrode, ratio 1.389).
    Δθ over [0.325, 0.825] lags θ(L) by 0.398 rad on the uncoupled cycle.
    Tolerance ±0.05 on the ratios (flat optima; the electrode search stops
    at 12 evaluations per α), 0.005 rad on the lag (a property of the
    uncoupled cycle alone).
    """
    ds = load_figure_data(quick_dir / "fig4.nc")
    params = json.loads(ds.attrs["parameters"])
    assert params["trigger"] == "tip" and params["pair_trigger"] == "pair"
    opt = ds.sel(circuit="sshi_rlc", electrode="optimal")
    np.testing.assert_array_equal(ds.pair_s_minus.values, opt.s_minus.values)
    np.testing.assert_array_equal(ds.pair_s_plus.values, opt.s_plus.values)
    r = ds.pair_efficiency.values / opt.efficiency.values
    assert np.all(r >= 0.999)  # its β search starts at the tip trigger's β
    np.testing.assert_allclose(r, [1.424, 1.261, 1.011], atol=0.05)
    np.testing.assert_allclose(ds.lag_predictor.values, 0.398, atol=0.005)
    claims = {c.id: c for c in evaluate_claims({"4": ds})}
    for cid in ("C7", "C10"):
        assert "own-pair trigger" in claims[cid].reason
        assert "extrema of theta(L)" in claims[cid].reason
    assert "0.398 rad" in claims["C7"].reason


def test_reproduce_report(quick_dir, cli):
    """``reproduce --quick --reuse`` writes the report and a 10-row claims table."""
    assert cli(["reproduce", "--quick", "--reuse", "--out", quick_dir]).code == 0
    md = (quick_dir / "report.md").read_text()
    rows = [ln for ln in md.splitlines() if ln.startswith("| C")]
    assert len(rows) == 10
    assert all(v in " ".join(rows) for v in ("reproduced",))
    html = (quick_dir / "report.html").read_text()
    # the paper's figures and the "Beyond the paper" circuits figure
    assert html.count("data:image/png;base64,") == len(FIGURES) + 1
    assert "Beyond the paper" in md
    claims = json.loads((quick_dir / "claims.json").read_text())["claims"]
    assert [c["id"] for c in claims] == [f"C{i}" for i in range(1, 11)]
    assert all(c["verdict"] != "not evaluated" for c in claims)
    verdict = {c["id"]: c["verdict"] for c in claims}
    # measured, stable verdicts (see the report for the numbers)
    assert verdict["C1"] == "partly reproduced" and verdict["C9"] == "reproduced"


def test_invalid_points_are_marked(quick_dir):
    """A run flagged invalid is drawn hollow grey with its own legend entry."""
    from piezoflag import plot

    ds = load_figure_data(quick_dir / "fig2.nc")
    ds["valid"][0, 0] = 0.0
    fig = plot.plot_fig2(ds)
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert any("outside cubic-model validity" in lab for lab in labels)
