"""The claims report (paper/report.py): the markdown table, the list of
invalid or unsaturated runs, and report.md/report.html written from a
hand-made claims list and tiny datasets (no figure is computed)."""

from __future__ import annotations

import base64
import json

import numpy as np
import xarray as xr

from piezoflag._version import __version__
from piezoflag.analysis.limit_cycle import CONVENTIONS
from piezoflag.paper.claims import Claim
from piezoflag.paper.report import _flag_summary, _md_table, write_report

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
    assert "- none: every run is valid and saturated." in md
    assert "Verdicts: reproduced: 1." in md
    assert "<li>none</li>" in html_path.read_text(encoding="utf-8")
