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
from piezoflag.analysis.feedback import (
    ProgressCallback,
    check_progress,
    report,
    reporting,
    results_quiet,
)
from piezoflag.analysis.limit_cycle import (
    CONVENTIONS,
    limit_cycle,
)
from piezoflag.analysis.validity import VALIDITY_TOL, amplitude_limit
from piezoflag.paper.beyond import beyond_html, beyond_markdown, make_circuits_figure
from piezoflag.paper.claims import VERDICTS, Claim, evaluate_claims
from piezoflag.paper.comparison import compare_claims, survival_summary
from piezoflag.paper.figures import FIGURES, make_figure
from piezoflag.paper.optima import electrode_search_notes

__all__ = ["SPEC_MAX_TIP_SLOPE", "reproduce", "write_report"]

#: Tip slope at which the spec (spec/MODEL.md §8.3) ends the cubic model's
#: range ("tip slope ≳ 0.6, or A approaching L"). The validity flag of the runs
#: uses the rule calibrated on the validity map instead
#: (:mod:`piezoflag.analysis.validity`); the report states both and the largest
#: slope reached.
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
        "Validity rule used: the cubic model's error against the geometrically "
        "exact flag, calibrated on the validity map (piezoflag.analysis.validity, "
        f"docs/full_model.md §7): a run is valid if its peak-to-peak A is at most "
        f"{amplitude_limit():.3f}, where the estimated error in A reaches "
        f"{VALIDITY_TOL:.0%}. At the paper's point (A = 0.71) the cubic A is 58 % "
        "and eta 86 % too large; `reproduce --model full` gives every claim under "
        "both models. The spec (MODEL.md §8.3) ended the range at a tip slope of "
        f"about {SPEC_MAX_TIP_SLOPE:g}; the former rule of this package at 0.8."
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


def _full_model_markdown(meta: dict[str, Any]) -> list[str]:
    """The claims under both models (``reproduce --model full``)."""
    full = meta.get("full_claims")
    if full is None:
        return []
    rows = compare_claims(meta["claims_cubic"], full)
    md = [
        "## The claims under the full model",
        "",
        "Each claim evaluated on the figures recomputed with the geometrically "
        "exact flag (docs/full_model.md), beside its verdict with the paper's "
        "cubic model. " + survival_summary(rows),
        "",
        "| # | claim | cubic model (paper) | full model | survives |",
        "|---|---|---|---|---|",
    ]
    for r in rows:
        c, f = r["cubic"], r["full"]
        md.append(
            f"| {r['id']} | {r['statement']} | **{c['verdict']}**: "
            f"{c['measured'].replace('|', '/')} | **{f['verdict']}**: "
            f"{f['measured'].replace('|', '/')} | {r['survives']} |"
        )
    md += [
        "",
        "Full-model figures: "
        + ", ".join(
            f"![Figure {n} (full model)](fig{n}-full.png)"
            for n in meta["full_datasets"]
        ),
        "",
    ]
    return md


def _full_model_html(meta: dict[str, Any]) -> list[str]:
    """The HTML of :func:`_full_model_markdown`."""
    full = meta.get("full_claims")
    if full is None:
        return []
    esc = html.escape
    rows = compare_claims(meta["claims_cubic"], full)
    h = [
        "<h2>The claims under the full model</h2><p>"
        + esc(survival_summary(rows))
        + "</p><table><tr><th>#</th><th>claim</th><th>cubic model (paper)</th>"
        "<th>full model</th><th>survives</th></tr>"
    ]
    for r in rows:
        c, f = r["cubic"], r["full"]
        h.append(
            f"<tr><td>{r['id']}</td><td>{esc(r['statement'])}</td>"
            f"<td><b>{esc(c['verdict'])}</b>: {esc(c['measured'])}</td>"
            f"<td><b>{esc(f['verdict'])}</b>: {esc(f['measured'])}</td>"
            f"<td>{esc(r['survives'])}</td></tr>"
        )
    h.append("</table>")
    for n in meta["full_datasets"]:
        png = Path(meta["out"]) / f"fig{n}-full.png"
        if png.is_file():
            b64 = base64.b64encode(png.read_bytes()).decode("ascii")
            h.append(
                f"<h3>Figure {n}, full model</h3><img style='max-width:100%' "
                f"src='data:image/png;base64,{b64}'>"
            )
    return h


def _search_notes(datasets: dict[str, Any], full: dict[str, Any]) -> list[str]:
    """The electrode-search notes of Fig. 4, for each model that computed it.

    With ``reproduce --model full`` both models have a Fig. 4 (``full`` holds
    the full model's datasets), and each line says which model's search it
    describes: an unconverged optimum of the full model weakens the full-model
    column of C7 and C10 just as a cubic one weakens the paper's.
    """
    both = "4" in datasets and "4" in full
    out: list[str] = []
    for sets, label in ((datasets, "Cubic model"), (full, "Full model")):
        if "4" in sets:
            notes = electrode_search_notes(sets["4"])
            out += [f"{label}: {ln}" if both else ln for ln in notes]
    return out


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
    search = _search_notes(datasets, meta.get("full_datasets") or {})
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
    md += _full_model_markdown(meta)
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
    h += _full_model_html(meta)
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


#: The figure that runs beside the others on a machine with 2 or more
#: workers: its SSHI electrode chain along α is one sequential search (about
#: 65 CPU s of the paper's 210), so the other figures run in a second lane
#: meanwhile (docs/speed.md "Third pass").
LONG_FIGURE = "4"


def _lane_names(names: tuple[str, ...], jobs: int | None) -> tuple[str, ...]:
    """The figures of the second lane: all but :data:`LONG_FIGURE` when it is
    among ``names`` with others, with 2 or more workers and where processes
    fork (elsewhere every figure runs in turn, as before)."""
    import multiprocessing as mp
    import os

    n = jobs if jobs is not None else (os.cpu_count() or 1)
    if n < 2 or LONG_FIGURE not in names or len(names) < 2:
        return ()
    if "fork" not in mp.get_all_start_methods():
        return ()
    return tuple(nm for nm in names if nm != LONG_FIGURE)


def _warm_kernels(quick: bool) -> None:
    """Compile the loops every figure runs (the RK4 loop of the standard load,
    the Lawson loop of the switched circuits), or load them from numba's
    cache, in this process before it forks: the lane and Fig. 4's workers
    then inherit them instead of each compiling its own. On a fresh install
    that is one compilation instead of three at once on 2 cores (measured
    in CI: Fig. 1(d) 98 s and Fig. 4 148 s in the lanes, against 52–60 s and
    33–45 s one after the other). Each run stops at t = 0.1."""
    import dataclasses

    from piezoflag.circuits.electrode import ElectrodePair
    from piezoflag.circuits.sshi_rlc import SSHIRLCCircuit
    from piezoflag.circuits.standard import StandardCircuit
    from piezoflag.paper.constants import (
        FULL,
        QUICK,
        resolution_flag,
        resolution_options,
    )

    res = QUICK if quick else FULL
    flag = resolution_flag(res)
    for circuit in (
        StandardCircuit(alpha=0.065, beta=1.0),
        SSHIRLCCircuit(alpha=0.065, beta=3.0, q_i=1.9, gamma=180.0),
    ):
        opts = resolution_options(res, circuit)
        with results_quiet():
            limit_cycle(
                flag,
                (ElectrodePair(circuit=circuit),),
                dataclasses.replace(opts, t_max=0.1, t_min=0.0),
            )


def _lane(
    names: tuple[str, ...], out: str | Path, quick: bool, reuse: bool, queue: Any
) -> None:  # pragma: no cover - runs in the lane's process
    """The second lane (a forked process): ``names`` in turn, on one worker
    each (their curves run in this process: the results are the same to the
    bit on any number of workers, docs/speed.md "The whole paper"); each
    result, or the first error, goes to ``queue``. Its runs report no
    progress (one bar is drawn, :data:`LONG_FIGURE`'s); the whole
    reproduction's count of figures still includes them."""
    try:
        for name in names:
            t1 = time.perf_counter()
            r = make_figure(name, out, quick=quick, jobs=1, reuse=reuse, progress=None)
            r["dataset"] = r["dataset"].load()
            queue.put((name, r, time.perf_counter() - t1))
    except BaseException as exc:  # the parent re-raises it
        import pickle

        try:
            pickle.dumps(exc)
        except Exception:
            exc = RuntimeError(f"{type(exc).__name__}: {exc}")
        queue.put((None, exc, 0.0))


def _start_lane(
    names: tuple[str, ...], out: str | Path, quick: bool, reuse: bool
) -> tuple[Any, Any]:
    """Fork the lane's process; returns (process, queue)."""
    import multiprocessing as mp

    ctx = mp.get_context("fork")
    queue = ctx.Queue()
    proc = ctx.Process(
        target=_lane, args=(names, out, quick, reuse, queue), daemon=False
    )
    proc.start()
    return proc, queue


def _join_lane(child: tuple[Any, Any] | None, n: int) -> list[tuple[str, Any, float]]:
    """The lane's ``n`` results (re-raising its error), once it has ended."""
    if child is None:
        return []
    proc, queue = child
    got: list[tuple[str, Any, float]] = []
    try:
        while len(got) < n:
            name, r, sec = queue.get()
            if name is None:
                raise r
            got.append((name, r, sec))
    finally:
        proc.join()
    return got


def _keep(
    name: str,
    r: dict[str, Any],
    seconds: float,
    datasets: dict[str, Any],
    secs: dict[str, float],
    reused: dict[str, bool],
) -> None:
    """File one figure's result (a reused figure reports the compute time
    stored with its data)."""
    datasets[name] = r["dataset"]
    reused[name] = r["reused"]
    secs[name] = (
        float(r["dataset"].attrs.get("compute_seconds", float("nan")))
        if r["reused"]
        else seconds
    )


def _compute_figures(
    names: tuple[str, ...],
    out: str | Path,
    *,
    quick: bool,
    jobs: int | None,
    reuse: bool,
    progress: ProgressCallback | None,
    n_steps: int,
) -> tuple[dict[str, Any], dict[str, float], dict[str, bool]]:
    """Every figure of ``names``: the datasets, seconds and reuse flags, in
    the order of ``names`` (``n_steps``: the whole reproduction's count of
    figures, for its progress). With 2 or more workers Fig. 4 runs here while the
    lane's process computes the others (:func:`_lane_names`), the loops
    compiled first (:func:`_warm_kernels`)."""
    datasets: dict[str, Any] = {}
    secs: dict[str, float] = {}
    reused: dict[str, bool] = {}
    lane = _lane_names(names, jobs)
    if lane:
        _warm_kernels(quick)
    child = _start_lane(lane, out, quick, reuse) if lane else None
    try:
        for i, name in enumerate(n for n in names if n not in lane):
            t1 = time.perf_counter()
            r = make_figure(
                name, out, quick=quick, jobs=jobs, reuse=reuse, progress=progress
            )
            with reporting(progress, "reproduce"):
                report(done=i + 1, total=n_steps, unit="figures")
            _keep(name, r, time.perf_counter() - t1, datasets, secs, reused)
    except BaseException:  # the lane's work is of no use without this one's
        if child is not None:
            child[0].terminate()
            child[0].join()
        raise
    for name, r, sec in _join_lane(child, len(lane)):
        _keep(name, r, sec, datasets, secs, reused)
    # the order of ``names``, whichever lane computed each figure
    return (
        {n: datasets[n] for n in names},
        {n: secs[n] for n in names},
        {n: reused[n] for n in names},
    )


def reproduce(
    out: str | Path,
    *,
    quick: bool = False,
    jobs: int | None = None,
    reuse: bool = False,
    figures: tuple[str, ...] | None = None,
    beyond: bool = True,
    progress: ProgressCallback | None = None,
    model: str = "cubic",
) -> dict[str, Any]:
    """Compute every figure, evaluate the claims, write the report.

    Parameters
    ----------
    out
        Output directory.
    quick
        Coarse CI preset.
    jobs
        Worker processes (``None``: all cores). With 2 or more (and Fig. 4
        among ``figures`` with others), Fig. 4 runs on them while a forked
        process computes the other figures on one worker each; the results
        are the same to the bit as one figure after the other (docs/speed.md
        "Third pass").
    reuse
        Reuse existing ``fig*.nc`` of the same resolution and version.
    figures
        Subset of figure names (default: all).
    beyond
        Also compute figure ``circuits`` and the "Beyond the paper" section
        (:mod:`piezoflag.paper.beyond`; default on).
    progress
        Receives the :class:`~piezoflag.analysis.feedback.ProgressUpdate` of
        each figure's runs (label ``"figure NAME"``) and of the whole
        reproduction (label ``"reproduce"``, in figures).
    model
        ``"full"`` also regenerates the figures with the exact flag
        (docs/full_model.md; files ``fig<NAME>-full.*``), evaluates the claims
        on them and adds the two-column comparison (cubic, the paper's model,
        against full) to the report (:mod:`piezoflag.paper.comparison`).

    Returns
    -------
    dict
        ``claims`` (list of Claim), ``paths`` (report.md, report.html),
        ``datasets``, ``seconds`` (per figure and total).
    """
    t0 = time.perf_counter()
    progress = check_progress(progress)
    names = figures if figures is not None else tuple(FIGURES)
    n_steps = len(names) + int(beyond)
    with reporting(progress, "reproduce"):
        report(done=0, total=n_steps, unit="figures")
    datasets, secs, reused = _compute_figures(
        names, out, quick=quick, jobs=jobs, reuse=reuse, progress=progress,
        n_steps=n_steps,
    )  # fmt: skip
    with reporting(progress, "reproduce"):
        report(done=len(names), total=n_steps, unit="figures")
    extra = None
    if beyond:
        with reporting(progress, "figure circuits"), results_quiet():
            extra = make_circuits_figure(out, quick=quick, jobs=jobs, reuse=reuse)
        with reporting(progress, "reproduce"):
            report(done=n_steps, total=n_steps, unit="figures")
    claims = evaluate_claims(datasets)
    full_claims = None
    full_sets: dict[str, Any] = {}
    if model == "full":
        for name in names:
            t1 = time.perf_counter()
            r = make_figure(
                name,
                out,
                quick=quick,
                jobs=jobs,
                reuse=reuse,
                progress=progress,
                model="full",
            )
            full_sets[name] = r["dataset"]
            secs[f"{name}-full"] = time.perf_counter() - t1
        full_claims = evaluate_claims(full_sets)
    meta = {
        "out": str(out),
        "claims_cubic": claims,
        "full_claims": full_claims,
        "full_datasets": full_sets,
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

    def as_json(cs: list[Claim]) -> list[dict[str, Any]]:
        return [
            {
                "id": c.id,
                "statement": c.statement,
                "criterion": c.criterion,
                "measured": c.measured,
                "verdict": c.verdict,
                "reason": c.reason,
            }
            for c in cs
        ]

    claims_json.write_text(
        json.dumps(
            {
                "version": __version__,
                "resolution": meta["resolution"],
                "seconds": {**secs, "total": meta["total_seconds"]},
                "claims": as_json(claims),
                **(
                    {
                        "claims_full_model": as_json(full_claims),
                        "comparison": compare_claims(claims, full_claims),
                    }
                    if full_claims is not None
                    else {}
                ),
            },
            indent=2,
            default=float,
        ),
        encoding="utf-8",
    )
    return {
        "claims": claims,
        "claims_full_model": full_claims,
        "paths": [*paths, claims_json],
        "datasets": datasets,
        "seconds": {**secs, "total": meta["total_seconds"]},
    }
