"""``reproduce``: every figure of the seed paper plus a claims report.

:func:`reproduce` runs :func:`piezoflag.figures.make_figure` for each figure,
evaluates the claims with :func:`piezoflag.claims.evaluate_claims` and writes
``report.md`` (relative image links) and ``report.html`` (images inline as
base64), with the claims table, the resolution, the runtimes, the validity
rule and the largest tip slope reached, a list of every run outside the model's
validity or not saturated, and the convergence notes of the electrode search.
"""

from __future__ import annotations

import base64
import html
import json
import time
from pathlib import Path
from typing import Any

import numpy as np

from piezoflag._version import __version__
from piezoflag.analysis.limit_cycle import (
    CONVENTIONS,
    VALID_MAX_AMPLITUDE,
    VALID_MAX_TIP_SLOPE,
)
from piezoflag.paper.beyond import beyond_html, beyond_markdown, make_circuits_figure
from piezoflag.paper.claims import VERDICTS, Claim, evaluate_claims
from piezoflag.paper.figures import FIGURES, make_figure
from piezoflag.paper.optima import electrode_search_notes

__all__ = ["SPEC_MAX_TIP_SLOPE", "reproduce", "write_report"]

#: Tip slope at which the spec (spec/MODEL.md §8.3) ends the cubic model's
#: range ("tip slope ≳ 0.6, or A approaching L"). The validity flag of the runs
#: uses :data:`~piezoflag.analysis.limit_cycle.VALID_MAX_TIP_SLOPE` instead, so
#: the report states both and the largest slope reached.
SPEC_MAX_TIP_SLOPE = 0.6

_CAPTIONS = {
    "1d": "Fig. 1(d): v(t) and theta(L,t) for standard and SSHI loads in open circuit "
    "(beta = 1e4), alpha = 0.065.",
    "2": "Fig. 2: efficiency vs beta, alpha = 0.065, Q_i = 1.9, Gamma = 180 "
    "(resolved switch) and ideal inversion; stars: refined optima; dotted: "
    "weak-coupling closed forms.",
    "3": "Fig. 3: phase portraits (theta(L), theta_dot(L)) and voltage cycles "
    "(theta(L), v), alpha = 0.05 and 0.5, beta = 0.9 (standard) and 4 (SSHI).",
    "4": "Fig. 4: (a) efficiency at the optimal beta vs alpha, full-length and optimal "
    "electrode; (b) relative SSHI gain. SSHI switches at the extrema of theta(L), "
    "the paper's trigger ([SSHI16] Sec. 2.2); blue dotted triangles: the own-pair "
    "trigger (extrema of the pair's own dtheta) on the same optimal electrode, at "
    "its own optimal beta (see C7).",
    "5": "Fig. 5: SSHI efficiency vs beta for several Q_i, alpha = 0.25, Gamma = 180; "
    "(b) eta_max and beta_opt vs Q_i.",
}


def _flag_summary(name: str, ds: Any) -> list[str]:
    """Lines naming the runs that are invalid or not saturated."""
    lines = []
    for var, what in (
        ("valid", "outside the cubic model's validity or blown up"),
        ("saturated", "not saturated at t_max"),
    ):
        if var not in ds:
            continue
        bad = ds[var] < 0.5
        if var == "saturated" and "valid" in ds:
            bad = bad & (ds["valid"] > 0.5)
        n = int(bad.sum())
        if n:
            idx = np.argwhere(bad.values)
            dims = ds[var].dims
            where = ", ".join(
                "("
                + ", ".join(
                    f"{d}={ds[d].values[i]}" for d, i in zip(dims, ix, strict=True)
                )
                + ")"
                for ix in idx[:8]
            )
            lines.append(
                f"Fig. {name}: {n} run(s) {what}: {where}" + (" ..." if n > 8 else "")
            )
    return lines


def _coords(ds: Any, var: str, ix: tuple[int, ...]) -> str:
    """``(dim=value, ...)`` of one point of ``ds[var]``."""
    dims = ds[var].dims
    return (
        "("
        + ", ".join(
            f"{d}={ds[d].values[i]}" if d in ds.coords else f"{d}={i}"
            for d, i in zip(dims, ix, strict=True)
        )
        + ")"
    )


def _slope_summary(datasets: dict[str, Any]) -> list[str]:
    """The validity rule used, the spec's range and the largest tip slope reached.

    Every run of every dataset that stores ``tip_slope_max`` counts (the β
    scans, the optima, the time-series runs).
    """
    lines = [
        f"Validity rule used: max tip slope |y'(1)| <= {VALID_MAX_TIP_SLOPE:g} and "
        f"peak-to-peak A <= {VALID_MAX_AMPLITUDE:g} (VALID_MAX_TIP_SLOPE, "
        "VALID_MAX_AMPLITUDE in piezoflag.analysis.limit_cycle). The spec "
        "(MODEL.md §8.3) ends the cubic model's range at a tip slope of about "
        f"{SPEC_MAX_TIP_SLOPE:g}: runs above {SPEC_MAX_TIP_SLOPE:g} pass the rule "
        "used but are outside the spec's stated range."
    ]
    best: tuple[float, str] | None = None
    n_all = n_above = 0
    for name, ds in datasets.items():
        if "tip_slope_max" not in ds:
            continue
        vals = np.asarray(ds["tip_slope_max"].values, dtype=float)
        fin = np.isfinite(vals)
        n_all += int(fin.sum())
        n_above += int((vals[fin] > SPEC_MAX_TIP_SLOPE).sum())
        if not fin.any():
            continue
        ix = np.unravel_index(int(np.nanargmax(vals)), vals.shape)
        where = f"Fig. {name} {_coords(ds, 'tip_slope_max', tuple(map(int, ix)))}"
        if best is None or vals[ix] > best[0]:
            best = (float(vals[ix]), where)
    if best is None:
        lines.append("No dataset of this report stores the tip slope of its runs.")
        return lines
    lines.append(
        f"Largest tip slope across the {n_all} runs of this report: {best[0]:.3f}, "
        f"at {best[1]}; {n_above} of {n_all} runs have a tip slope above "
        f"{SPEC_MAX_TIP_SLOPE:g}, outside the spec's stated range."
    )
    return lines


def _md_table(claims: list[Claim]) -> str:
    rows = ["| # | claim (paper) | piezoflag measured | verdict |", "|---|---|---|---|"]
    for c in claims:
        m = c.measured_text().replace("|", "/")
        rows.append(f"| {c.id} | {c.statement} | {m} | **{c.verdict}** |")
    return "\n".join(rows)


def write_report(
    out: str | Path, datasets: dict[str, Any], claims: list[Claim], meta: dict[str, Any]
) -> tuple[Path, Path]:
    """Write ``report.md`` and ``report.html`` into ``out``.

    Returns
    -------
    (Path, Path)
        The two files.
    """
    outdir = Path(out)
    counts = {v: sum(c.verdict == v for c in claims) for v in VERDICTS}
    flags = [ln for n, ds in datasets.items() for ln in _flag_summary(n, ds)]
    slopes = _slope_summary(datasets)
    search = electrode_search_notes(datasets["4"]) if "4" in datasets else []
    legend = "; ".join(f"*{v}*: {m}" for v, m in VERDICTS.items())
    md = [
        "# piezoflag reproduction of Piñeirua et al. (2016), "
        "*Synchronized switch harvesting applied to piezoelectric flags*",
        "",
        f"piezoflag {__version__}, resolution **{meta['resolution']}**; figure data "
        f"computed in {sum(meta['figure_seconds'].values()):.0f} s; this reproduce run "
        f"took {meta['total_seconds']:.0f} s in all. Paper operating point "
        "U* = 14.5, M* = 0.67, H* = 0.3, C_d = 1.8, N = 10 modes, "
        "full-length electrode unless stated.",
        "",
        "Verdicts: " + ", ".join(f"{v}: {n}" for v, n in counts.items() if n) + ".",
        "",
        f"Grades: {legend}.",
        "",
        "## Claims",
        "",
        _md_table(claims),
        "",
        "## Details and criteria",
        "",
    ]
    for c in claims:
        md += [
            f"**{c.id}** ({c.verdict}). {c.reason}  ",
            f"*Criterion:* {c.criterion}",
            "",
        ]
    md += ["## Runs outside the model's validity", ""]
    md += [f"{ln}  " for ln in slopes[:-1]] + [slopes[-1], ""]
    md += [f"- {ln}" for ln in flags] or [
        "- no run is flagged by the rule used: every run passes it (and has not "
        "blown up) and is saturated."
    ]
    if search:
        md += ["", "## Electrode search", ""] + [f"- {ln}" for ln in search]
    md += ["", "## Figures", ""]
    for name in datasets:
        sec = meta["figure_seconds"].get(name, float("nan"))
        md += [
            f"### Figure {name}",
            "",
            f"![Figure {name}](fig{name}.png)",
            "",
            f"{_CAPTIONS.get(name, '')} Data: `fig{name}.nc` ({sec:.0f} s"
            f"{', reused' if meta['reused'].get(name) else ''}).",
            "",
        ]
    md += beyond_markdown(meta.get("beyond"))  # piezoflag.paper.beyond
    md += ["## Conventions", "", "```", json.dumps(CONVENTIONS, indent=2), "```", ""]
    md_path = outdir / "report.md"
    md_path.write_text("\n".join(md), encoding="utf-8")

    esc = html.escape
    h = [
        "<!DOCTYPE html><html><head><meta charset='utf-8'>",
        "<title>piezoflag reproduction report</title><style>"
        "body{font-family:sans-serif;max-width:1100px;margin:auto}"
        "table{border-collapse:collapse}td,th{border:1px solid #999;padding:4px;"
        "font-size:13px;vertical-align:top}.reproduced{color:#070}"
        ".differs{color:#a00}.partly{color:#a60}</style></head><body>",
        f"<h1>piezoflag reproduction of Piñeirua et al. (2016)</h1><p>piezoflag "
        f"{esc(__version__)}, resolution <b>{esc(meta['resolution'])}</b>, total "
        f"{meta['total_seconds']:.0f} s.</p>",
        "<h2>Claims</h2><table><tr><th>#</th><th>claim (paper)</th>"
        "<th>piezoflag measured</th><th>verdict</th><th>reason</th></tr>",
    ]
    for c in claims:
        cls = c.verdict.split()[0]
        h.append(
            f"<tr><td>{c.id}</td><td>{esc(c.statement)}</td>"
            f"<td>{esc(c.measured_text())}</td><td class='{cls}'><b>{esc(c.verdict)}"
            f"</b></td><td>{esc(c.reason)}<br><i>criterion: {esc(c.criterion)}</i>"
            "</td></tr>"
        )
    h.append("</table><p>" + esc(legend.replace("*", "")) + ".</p>")
    h.append("<h2>Runs outside the model's validity</h2>")
    h += [f"<p>{esc(ln)}</p>" for ln in slopes]
    h.append("<ul>")
    h += [f"<li>{esc(ln)}</li>" for ln in flags] or [
        "<li>none flagged by the rule used</li>"
    ]
    h.append("</ul>")
    if search:
        h.append("<h2>Electrode search</h2><ul>")
        h += [f"<li>{esc(ln)}</li>" for ln in search]
        h.append("</ul>")
    h.append("<h2>Figures</h2>")
    for name in datasets:
        png = outdir / f"fig{name}.png"
        if png.is_file():
            b64 = base64.b64encode(png.read_bytes()).decode("ascii")
            h.append(
                f"<h3>Figure {name}</h3><img style='max-width:100%' "
                f"src='data:image/png;base64,{b64}'><p>{esc(_CAPTIONS.get(name, ''))}"
                "</p>"
            )
    h += beyond_html(meta.get("beyond"))  # piezoflag.paper.beyond
    h.append("</body></html>")
    html_path = outdir / "report.html"
    html_path.write_text("\n".join(h), encoding="utf-8")
    return md_path, html_path


def reproduce(
    out: str | Path,
    *,
    quick: bool = False,
    jobs: int | None = None,
    reuse: bool = False,
    figures: tuple[str, ...] | None = None,
    beyond: bool = True,
) -> dict[str, Any]:
    """Compute every figure, evaluate the claims, write the report.

    Parameters
    ----------
    out
        Output directory.
    quick
        Coarse CI preset.
    jobs
        Worker processes.
    reuse
        Reuse existing ``fig*.nc`` of the same resolution and version.
    figures
        Subset of figure names (default: all).
    beyond
        Also compute figure ``circuits`` and the "Beyond the paper" section
        (:mod:`piezoflag.paper.beyond`; default on).

    Returns
    -------
    dict
        ``claims`` (list of Claim), ``paths`` (report.md, report.html),
        ``datasets``, ``seconds`` (per figure and total).
    """
    t0 = time.perf_counter()
    names = figures if figures is not None else tuple(FIGURES)
    datasets, secs, reused = {}, {}, {}
    for name in names:
        t1 = time.perf_counter()
        r = make_figure(name, out, quick=quick, jobs=jobs, reuse=reuse)
        datasets[name] = r["dataset"]
        reused[name] = r["reused"]
        # a reused figure reports the compute time stored with its data
        secs[name] = (
            float(r["dataset"].attrs.get("compute_seconds", float("nan")))
            if r["reused"]
            else time.perf_counter() - t1
        )
    extra = (
        make_circuits_figure(out, quick=quick, jobs=jobs, reuse=reuse)
        if beyond
        else None
    )
    claims = evaluate_claims(datasets)
    meta = {
        "beyond": extra,
        "resolution": "quick" if quick else "full",
        "total_seconds": time.perf_counter() - t0,
        "figure_seconds": secs,
        "reused": reused,
    }
    if extra is not None:
        secs["circuits"] = extra["seconds"]
    paths = write_report(out, datasets, claims, meta)
    claims_json = Path(out) / "claims.json"
    claims_json.write_text(
        json.dumps(
            {
                "version": __version__,
                "resolution": meta["resolution"],
                "seconds": {**secs, "total": meta["total_seconds"]},
                "claims": [
                    {
                        "id": c.id,
                        "statement": c.statement,
                        "criterion": c.criterion,
                        "measured": c.measured,
                        "verdict": c.verdict,
                        "reason": c.reason,
                    }
                    for c in claims
                ],
            },
            indent=2,
            default=float,
        ),
        encoding="utf-8",
    )
    return {
        "claims": claims,
        "paths": [*paths, claims_json],
        "datasets": datasets,
        "seconds": {**secs, "total": meta["total_seconds"]},
    }
