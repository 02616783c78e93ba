"""``piezoflag stability``: linear flutter threshold or leading eigenvalue."""

from __future__ import annotations

import argparse

from piezoflag.cli._common import (
    add_case_arguments,
    case_from_args,
    print_json,
    print_table,
)
from piezoflag.model.stability import critical_velocity, leading_mode

ORDER = 20


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add the ``stability`` subcommand."""
    p = sub.add_parser(
        "stability",
        help="critical velocity U*_c (or the leading eigenvalue at --u-star)",
        description="Linear stability (docs/model.md §7.6–§7.7), switches open. "
        "Without "
        "--u-star: scan U* from low values and refine the first crossing "
        "(prints u_star_c, omega_c). With --u-star: the leading eigenvalue.",
    )
    add_case_arguments(p, circuit=False)
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Execute ``piezoflag stability``."""
    case = case_from_args(args)
    pairs = case.pairs
    base = {
        "m_star": case.flag.m_star,
        "h_star": case.flag.h_star,
        "n_modes": case.flag.n_modes,
        "alpha": pairs[0].circuit.alpha if pairs else 0.0,
        "beta": pairs[0].circuit.beta if pairs else None,
        "electrode": [pairs[0].s_minus, pairs[0].s_plus] if pairs else None,
    }
    if args.u_star is not None:
        m = leading_mode(case.flag, pairs)
        out = {"u_star": case.flag.u_star, **m.to_dict(), **base}
    else:
        th = critical_velocity(case.flag, pairs)
        out = {**th.to_dict(), **base}
    if args.json:
        print_json(out)
    else:
        print_table(list(out.items()), title="piezoflag stability")
    return 0
