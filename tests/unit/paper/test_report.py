"""The claims report (paper/report.py): the markdown table, the grades, the
validity rule with the largest tip slope reached, the list of invalid or
unsaturated runs, the electrode-search notes, and report.md/report.html written
from a hand-made claims list and tiny datasets (no figure is computed)."""

from __future__ import annotations

import base64
import html
import json

import numpy as np
import xarray as xr

from piezoflag._version import __version__
from piezoflag.analysis.limit_cycle import CONVENTIONS, VALID_MAX_TIP_SLOPE
from piezoflag.paper.claims import VERDICTS, Claim
from piezoflag.paper.report import (
    SPEC_MAX_TIP_SLOPE,
    _flag_summary,
    _md_table,
    _search_notes,
    _slope_summary,
    write_report,
)

CLAIMS = [
    Claim(
        id="C1",
        statement="SSHI beats the standard load",
        criterion="eta_sshi > eta_std",
        measured={"eta_std": 0.0123456, "eta_sshi": 0.02, "note": "a|b"},
        verdict="reproduced",
        reason="the gain is 62 %",
    ),
    Claim(
        id="C2",
        statement="gain < 2 & <b>bold</b>",
        criterion="ratio in [1.5, 2.5]",
        measured={"ratio": float("nan"), "grid": [1.0, 2.5]},
        verdict="differs",
        reason="no optimum found",
    ),
    Claim(id="C3", statement="not run", criterion="-"),
]

META = {
    "resolution": "quick",
    "total_seconds": 12.4,
    "figure_seconds": {"2": 3.2, "4": 5.0},
    "reused": {"2": False, "4": True},
}


def _dataset(valid: np.ndarray, saturated: np.ndarray):
    beta = np.array([0.5, 1.0, 2.0])
    alpha = np.array([0.05, 0.5])
    return xr.Dataset(
        {
            "valid": (("beta", "alpha"), valid.astype(float)),
            "saturated": (("beta", "alpha"), saturated.astype(float)),
        },
        coords={"beta": beta, "alpha": alpha},
    )


def test_md_table() -> None:
    lines = _md_table(CLAIMS).split("\n")
    assert lines[0] == "| # | claim (paper) | piezoflag measured | verdict |"
    assert lines[1] == "|---|---|---|---|"
    assert len(lines) == 2 + len(CLAIMS)
    assert lines[2] == (
        "| C1 | SSHI beats the standard load | eta_std = 0.01235; eta_sshi = 0.02; "
        "note = a/b | **reproduced** |"
    )
    assert lines[3] == (
        "| C2 | gain < 2 & <b>bold</b> | ratio = nan; grid = [1, 2.5] | **differs** |"
    )
    assert lines[4] == "| C3 | not run |  | **not evaluated** |"
    # a '|' inside the measured text would break the row: each row has 5 bars
    assert all(ln.count("|") == 5 for ln in lines)


def test_flag_summary_lists_bad_runs() -> None:
    valid = np.array([[1, 0], [1, 1], [0, 1]])
    sat = np.array([[1, 0], [0, 1], [0, 1]])
    lines = _flag_summary("2", _dataset(valid, sat))
    assert lines == [
        "Fig. 2: 2 run(s) outside the cubic model's validity or blown up: "
        "(beta=0.5, alpha=0.5), (beta=2.0, alpha=0.05)",
        # invalid runs are not listed again as unsaturated
        "Fig. 2: 1 run(s) not saturated at t_max: (beta=1.0, alpha=0.05)",
    ]


def test_flag_summary_clean_missing_and_long() -> None:
    ones = np.ones((3, 2))
    assert _flag_summary("4", _dataset(ones, ones)) == []
    assert _flag_summary("4", xr.Dataset({"eta": ("beta", np.zeros(3))})) == []
    ds = xr.Dataset({"valid": ("beta", np.zeros(10))}, coords={"beta": np.arange(10.0)})
    (line,) = _flag_summary("5", ds)
    assert line.startswith("Fig. 5: 10 run(s) outside")
    assert line.count("(beta=") == 8 and line.endswith(" ...")


def test_write_report(tmp_path) -> None:
    valid = np.array([[1, 0], [1, 1], [1, 1]])
    datasets = {
        "2": _dataset(valid, np.ones((3, 2))),
        "4": _dataset(np.ones((3, 2)), np.ones((3, 2))),
    }
    png = b"\x89PNG\r\n\x1a\n-not-really-an-image"
    (tmp_path / "fig2.png").write_bytes(png)  # only figure 2 has its image
    md_path, html_path = write_report(tmp_path, datasets, CLAIMS, META)
    assert (md_path, html_path) == (tmp_path / "report.md", tmp_path / "report.html")
    md = md_path.read_text(encoding="utf-8")
    assert f"piezoflag {__version__}, resolution **quick**" in md
    assert "figure data computed in 8 s; this reproduce run took 12 s in all" in md
    assert "Verdicts: reproduced: 1, differs: 1, not evaluated: 1." in md
    assert _md_table(CLAIMS) in md
    assert (
        "**C1** (reproduced). the gain is 62 %  \n*Criterion:* eta_sshi > eta_std" in md
    )
    assert (
        "- Fig. 2: 1 run(s) outside the cubic model's validity or blown up: "
        "(beta=0.5, alpha=0.5)" in md
    )
    assert "![Figure 2](fig2.png)" in md and "![Figure 4](fig4.png)" in md
    assert "Data: `fig2.nc` (3 s)." in md
    assert "Data: `fig4.nc` (5 s, reused)." in md
    assert json.dumps(CONVENTIONS, indent=2) in md

    page = html_path.read_text(encoding="utf-8")
    assert page.startswith("<!DOCTYPE html>") and page.endswith("</body></html>")
    assert "gain &lt; 2 &amp; &lt;b&gt;bold&lt;/b&gt;" in page  # escaped
    assert "<b>bold</b>" not in page
    assert "<td class='reproduced'><b>reproduced</b>" in page
    assert "<td class='differs'><b>differs</b>" in page
    assert "<td class='not'><b>not evaluated</b>" in page
    b64 = base64.b64encode(png).decode("ascii")
    assert page.count("data:image/png;base64,") == 1 and b64 in page
    assert "<h3>Figure 4</h3>" not in page  # no image, no section
    assert page.count("<li>") == 1


def test_write_report_all_valid(tmp_path) -> None:
    ones = np.ones((3, 2))
    md_path, html_path = write_report(
        tmp_path, {"2": _dataset(ones, ones)}, CLAIMS[:1], META
    )
    md = md_path.read_text(encoding="utf-8")
    assert "every run is valid" not in md
    assert (
        "- no run is flagged by the rule used: every run passes it (and has not "
        "blown up) and is saturated." in md
    )
    assert "Validity rule used: the cubic model's error against the" in md
    assert "No dataset of this report stores the tip slope of its runs." in md
    assert "Verdicts: reproduced: 1." in md
    assert "<li>none flagged by the rule used</li>" in html_path.read_text(
        encoding="utf-8"
    )


def _slopes() -> dict[str, xr.Dataset]:
    """Tip slopes as the figures store them: Fig. 3 per run, Fig. 4 per
    (alpha, circuit, electrode); one NaN (a failed run) is not counted."""
    fig3 = xr.Dataset(
        {"tip_slope_max": ("run", [0.55, 0.68, 0.72, np.nan])},
        coords={"run": ["std_a0.05", "sshi_a0.05", "std_a0.5", "sshi_a0.5"]},
    )
    fig4 = xr.Dataset(
        {
            "tip_slope_max": (
                ("alpha", "circuit", "electrode"),
                np.array([[[0.72, 0.70], [0.73, 0.71]], [[0.73, 0.75], [0.74, 0.6]]]),
            )
        },
        coords={
            "alpha": [0.05, 0.5],
            "circuit": ["standard", "sshi_rlc"],
            "electrode": ["full", "optimal"],
        },
    )
    return {"3": fig3, "4": fig4}


def test_slope_summary_states_rule_spec_and_maximum() -> None:
    """The report states the limit used (0.8), the spec's range (0.6) and the
    largest tip slope reached with its run, and counts the runs above 0.6
    (which pass the rule but are outside the spec's stated range)."""
    assert (VALID_MAX_TIP_SLOPE, SPEC_MAX_TIP_SLOPE) == (0.8, 0.6)
    rule, top = _slope_summary(_slopes())
    # the rule calibrated on the validity map (issue #11), then the spec's range
    assert rule.startswith("Validity rule used: the cubic model's error against ")
    assert "peak-to-peak A is at most 0.113" in rule
    assert "ended the range at a tip slope of about 0.6" in rule
    assert top == (
        "Largest tip slope across the 11 runs of this report: 0.750, at Fig. 4 "
        "(alpha=0.5, circuit=standard, electrode=optimal); 9 of 11 runs have a tip "
        "slope above 0.6, outside the spec's stated range."
    )


def test_write_report_validity_grades_and_electrode_search(tmp_path) -> None:
    """report.md and report.html carry the grade legend, the validity rule with
    the largest tip slope, and the electrode-search notes of Fig. 4."""
    datasets = _slopes()
    d4 = datasets["4"]
    dims3, dims2 = d4.tip_slope_max.dims, ("alpha", "circuit")
    # optimal electrodes: the predictor's [0.325, 0.825] kept at alpha = 0.05
    # (both circuits), a new length at alpha = 0.5
    sm = np.array([[[0.0, 0.325]] * 2, [[0.0, 0.45]] * 2])
    sp = np.array([[[1.0, 0.825]] * 2, [[1.0, 0.93]] * 2])
    datasets["4"] = d4.assign(
        s_minus=(dims3, sm),
        s_plus=(dims3, sp),
        beta=(dims3, np.full((2, 2, 2), 0.9)),
        pred_s_minus=(dims2, np.full((2, 2), 0.325)),
        pred_s_plus=(dims2, np.full((2, 2), 0.825)),
        pred_beta=(dims2, np.full((2, 2), 0.888)),
    )
    md_path, html_path = write_report(tmp_path, datasets, CLAIMS, META)
    md = md_path.read_text(encoding="utf-8")
    page = html_path.read_text(encoding="utf-8")
    for verdict, meaning in VERDICTS.items():
        assert f"*{verdict}*: {meaning}" in md
        assert html.escape(f"{verdict}: {meaning}") in page
    assert "Largest tip slope across the 11 runs of this report: 0.750" in md
    assert "Largest tip slope across the 11 runs of this report: 0.750" in page
    assert "## Electrode search" in md and "<h2>Electrode search</h2>" in page
    assert "- NOT CONVERGED: 2 of the 4 optimal electrodes" in md
    assert "<li>NOT CONVERGED: 2 of the 4 optimal electrodes" in page


def test_search_notes_name_the_model_when_both_have_fig4() -> None:
    """With ``reproduce --model full`` the electrode-search notes of both
    models' Fig. 4 are listed, each line prefixed with its model (an
    unconverged full-model optimum weakens the full-model column of C7/C10);
    with the cubic figures alone the lines are as before, unprefixed."""
    d4 = _slopes()["4"]
    dims3, dims2 = d4.tip_slope_max.dims, ("alpha", "circuit")
    fig4 = d4.assign(
        s_minus=(dims3, np.array([[[0.0, 0.325]] * 2, [[0.0, 0.45]] * 2])),
        s_plus=(dims3, np.array([[[1.0, 0.825]] * 2, [[1.0, 0.93]] * 2])),
        beta=(dims3, np.full((2, 2, 2), 0.9)),
        pred_s_minus=(dims2, np.full((2, 2), 0.325)),
        pred_s_plus=(dims2, np.full((2, 2), 0.825)),
        pred_beta=(dims2, np.full((2, 2), 0.888)),
    )
    alone = _search_notes({"4": fig4}, {})
    assert alone and not any(ln.startswith(("Cubic", "Full")) for ln in alone)
    both = _search_notes({"4": fig4}, {"4": fig4})
    assert len(both) == 2 * len(alone)
    assert both[: len(alone)] == [f"Cubic model: {ln}" for ln in alone]
    assert both[len(alone) :] == [f"Full model: {ln}" for ln in alone]
    assert _search_notes({"2": d4}, {}) == []
