"""``piezoflag continue [CASE.toml]``: a branch of periodic orbits into a
resumable store, and its bifurcation diagram (docs/orbits.md §3.4)."""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
from pathlib import Path
from typing import Any

from piezoflag.cli._common import (
    add_case_arguments,
    case_from_args,
    field_default,
    print_json,
    print_table,
)
from piezoflag.cli.run_cmd import DT_HELP

ORDER = 45

EPILOG = """\
The case file's [continuation] table can hold every option below (param,
from, to, method, step, min_step, max_step, max_points, corrector_iter,
min_amplitude, store, figure, switch); the command line overrides it:

  [continuation]
  param = "u_star"
  from = 12.7
  to = 16.0
  max_step = 0.1
  store = "u_star_continuation.zarr"   # relative to the current directory

The case's [orbit] table (method = "shooting" and the fields of OrbitOptions:
tol, max_iter, trivial_tol, ...) sets the Newton of each orbit.

The branch starts at --from (or, with no cycle there, at --to and runs back)
and each point is written to the store as it is found; re-running the same
command continues from the last stored point (or, if the branch is complete,
only redraws the figure). Labels: hopf (from the linear stability), fold,
period_doubling, neimark_sacker, branch_point, grazing, stall (the step fell
below its minimum with no fold: a non-smooth point). With --switch, the
period-2 branch of each period doubling is continued and stored as the group
period_doubling_<k> of the store.

The bifurcation diagram (A and eta against the parameter: stable solid,
unstable dashed, labels marked, the linear threshold dotted, switched
branches in colour) goes to <store stem>.png and .pdf beside the store, or
to --figure PATH (with a suffix: that file only); --no-figure skips it.

exit status:
  0    the branch reached the end of the range, the Hopf point or max_points
  2    bad input
  3    the continuation stopped early (step too small, no starting orbit)
"""


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add the ``continue`` subcommand."""
    p = sub.add_parser(
        "continue",
        help="continue periodic orbits in one parameter (bifurcation diagram)",
        description="Pseudo-arclength (or natural) continuation of the periodic "
        "orbit in one case parameter, with Floquet stability and bifurcation "
        "labels, into an xarray Zarr store, and its bifurcation diagram.",
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    from piezoflag.analysis.continuation import ContinuationOptions

    def default(name: str) -> Any:
        return field_default(ContinuationOptions, name)

    add_case_arguments(p)
    c = p.add_argument_group(
        "continuation (default: the case file's [continuation] table)"
    )
    c.add_argument("--param", help="case parameter to vary, e.g. u_star, beta")
    c.add_argument(
        "--from",
        dest="param_from",
        type=float,
        help="first value of the parameter (the branch starts here)",
    )
    c.add_argument(
        "--to", dest="param_to", type=float, help="last value of the parameter"
    )
    c.add_argument(
        "--store",
        help="output BRANCH.zarr, resumable (default: the table's store, else "
        "<case stem>.zarr in the current directory)",
    )
    c.add_argument(
        "--method",
        choices=("arclength", "natural"),
        help="pseudo-arclength (follows folds) or natural-parameter continuation "
        f"(default {default('method')})",
    )
    c.add_argument(
        "--step",
        type=float,
        help=f"first step, fraction of the range (default {default('step')})",
    )
    c.add_argument(
        "--max-step",
        type=float,
        help=f"largest step, fraction of the range (default {default('max_step')})",
    )
    c.add_argument(
        "--max-points",
        type=int,
        help=f"most orbits on the branch (default {default('max_points')})",
    )
    c.add_argument(
        "--switch",
        action="store_true",
        default=None,
        help="at each period doubling, start and continue the period-2 branch "
        "(stored beside the primary as the group period_doubling_<k>)",
    )
    f = c.add_mutually_exclusive_group()
    f.add_argument(
        "--figure",
        metavar="PATH",
        help="bifurcation diagram file (default <store stem>.png and .pdf)",
    )
    f.add_argument(
        "--no-figure",
        action="store_true",
        help="do not draw the bifurcation diagram",
    )
    p.add_argument("--dt", type=float, help=DT_HELP)
    p.add_argument("--json", action="store_true", help="print a JSON summary")
    p.set_defaults(func=run)


def _plan(args: argparse.Namespace, case: Any) -> Any:
    """The case's [continuation] table under the command line's options."""
    from piezoflag.sweeps.branch import parse_continuation
    from piezoflag.sweeps.run import default_store_path

    overrides = {
        "param": args.param,
        "from": args.param_from,
        "to": args.param_to,
        "store": args.store,
        "method": args.method,
        "step": args.step,
        "max_step": args.max_step,
        "max_points": args.max_points,
        "switch": args.switch,
        "figure": False if args.no_figure else args.figure,
    }
    where = f"{case.source} [continuation]"
    plan = parse_continuation(case.continuation, overrides, where)
    if plan.store is None:
        if not getattr(args, "case", None):
            raise ValueError(
                "continue needs a store: give --store BRANCH.zarr (or a case file "
                "whose [continuation] table has store = ...)."
            )
        plan = dataclasses.replace(plan, store=str(default_store_path(args.case)))
    return plan


def _figure_paths(plan: Any) -> tuple[Path, tuple[str, ...]]:
    """(stem, formats) of the diagram: --figure/figure, else beside the store."""
    if isinstance(plan.figure, str):
        p = Path(plan.figure)
        if p.suffix.lower() in (".png", ".pdf", ".svg"):
            return p.with_suffix(""), (p.suffix.lower()[1:],)
        return p, ("png", "pdf")
    store = Path(plan.store)
    stem = store.with_suffix("") if store.suffix == ".zarr" else store
    return stem, ("png", "pdf")


def draw(store: str, plan: Any) -> list[str]:
    """Draw the store's bifurcation diagram (and its switched branches)."""
    from piezoflag.plot.bifurcation import branch_diagram
    from piezoflag.plot.style import save_figure
    from piezoflag.sweeps.branch import read_branch

    ds = read_branch(store)
    groups = [
        w["group"]
        for w in json.loads(ds.attrs.get("switched", "[]"))
        if (Path(store) / w["group"]).is_dir()
    ]
    switched = [read_branch(store, g) for g in groups]
    stem, formats = _figure_paths(plan)
    stem.parent.mkdir(parents=True, exist_ok=True)
    fig = branch_diagram(ds, switched=switched)
    return [str(p) for p in save_figure(fig, stem, formats)]


def run(args: argparse.Namespace) -> int:
    """Execute ``piezoflag continue``."""
    from piezoflag.sweeps.branch import run_branch
    from piezoflag.sweeps.shooting import parse_orbit

    case = case_from_args(args)
    plan = _plan(args, case)
    solver = case.solver
    if args.dt is not None:
        solver = dataclasses.replace(solver, dt=args.dt)
    # the case's [orbit] table (method = "shooting" with OrbitOptions fields,
    # e.g. trivial_tol) sets each orbit's Newton; absent: the defaults
    orbit_options = parse_orbit(case.orbit, f"{case.source} [orbit]")
    ds = run_branch(
        plan.store,
        case.flag,
        case.pairs,
        plan.param,
        plan.start,
        plan.stop,
        options=solver,
        continuation=plan.options,
        orbit_options=orbit_options,
        switch=plan.switch,
    )
    figure: list[str] = []
    figure_note = ""
    if plan.figure is not False and ds.sizes.get("point", 0):
        try:
            figure = draw(plan.store, plan)
        except ImportError as exc:
            figure_note = (
                f"no figure: {exc}; install the plot extra "
                "(pip install 'piezoflag[plot]') or pass --no-figure"
            )
    summary = {
        "store": plan.store,
        "param": plan.param,
        "range": [plan.start, plan.stop],
        "status": ds.attrs["status"],
        "message": ds.attrs["message"],
        "points": int(ds.sizes["point"]),
        "stable_points": int(ds["stable"].values.astype(bool).sum()),
        "linear_threshold": float(ds.attrs.get("linear_threshold", math.nan)),
        "bifurcations": [
            {"kind": str(k), "value": float(v)}
            for k, v in zip(
                ds["bifurcation_kind"].values,
                ds["bifurcation_value"].values,
                strict=True,
            )
        ],
        "switched": json.loads(ds.attrs.get("switched", "[]")),
        "figure": figure,
        "version": ds.attrs["version"],
    }
    if args.json:
        print_json(summary)
    else:
        rows = [(k, summary[k]) for k in ("status", "points", "stable_points")]
        rows += [("linear_threshold", summary["linear_threshold"])]
        rows += [(b["kind"], b["value"]) for b in summary["bifurcations"]]
        rows += [(w["group"], w["status"]) for w in summary["switched"]]
        rows += [("figure", p) for p in figure]
        print_table(rows, title=f"piezoflag continue — {plan.param}")
        print(summary["message"])
    if figure_note:
        print(f"piezoflag continue: {figure_note}", file=sys.stderr)
    return 0 if summary["status"] in ("done", "hopf", "max_points") else 3
