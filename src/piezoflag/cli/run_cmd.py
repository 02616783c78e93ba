"""``piezoflag run``: one limit cycle of the coupled flag."""

from __future__ import annotations

import argparse
import dataclasses

from piezoflag.analysis.limit_cycle import limit_cycle
from piezoflag.cli._common import (
    add_case_arguments,
    case_from_args,
    print_json,
    print_table,
)

ORDER = 10


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add the ``run`` subcommand."""
    p = sub.add_parser(
        "run",
        help="simulate the flag to its limit cycle and print A, f, P_e, eta",
        description="Run from a small perturbation to the saturated limit cycle. "
        "Defaults: U*=14.5, M*=0.67, H*=0.3, C_d=1.8, electrode 0,1, alpha=0.065, "
        "beta=0.9, standard circuit, N=10.",
    )
    add_case_arguments(p)
    p.add_argument("--dt", type=float, help="time step (default 0.01)")
    p.add_argument("--t-max", type=float, help="longest simulated time (default 1500)")
    p.add_argument(
        "--device",
        help="SI device TOML ([device] table, as for `convert`): "
        "the flag and pair 0 come from it and results are also given in SI",
    )
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Execute ``piezoflag run``."""
    device = None
    if args.device:
        from piezoflag.analysis.si import to_si
        from piezoflag.cli.convert_cmd import load_device

        device = load_device(args.device)
        if args.case or any(
            getattr(args, k) is not None
            for k in ("u_star", "m_star", "h_star", "cd", "alpha", "beta")
        ):
            raise ValueError(
                "--device sets the flag and the load; do not combine it "
                "with a case file or --u-star/--m-star/--h-star/--cd/"
                "--alpha/--beta."
            )
        flag = device.flag_params(n_modes=args.modes or 10)
        case = case_from_args(args)
        pair = device.pair(args.circuit or "standard")
        case = dataclasses.replace(case, flag=flag, pairs=(pair,))
    else:
        case = case_from_args(args)
    solver = case.solver
    if args.dt is not None:
        solver = dataclasses.replace(solver, dt=args.dt)
    if args.t_max is not None:
        solver = dataclasses.replace(
            solver, t_max=args.t_max, t_min=min(solver.t_min, args.t_max)
        )
    lc = limit_cycle(case.flag, case.pairs, solver)
    d = lc.to_dict()
    si = None
    if device is not None:
        si = to_si(lc, device)
        d["si"] = si
        d["device"] = device.to_dict()["si"]
    if args.json:
        print_json(d)
    else:
        c = case.pairs[0].circuit
        rows = [
            ("circuit", c.kind),
            ("alpha", c.alpha),
            ("beta", c.beta),
            ("status", d["status"]),
            ("saturated", lc.saturated),
            ("valid", lc.valid),
            ("blew_up", lc.blew_up),
            ("amplitude A (peak-to-peak, L)", lc.amplitude),
            ("frequency f (U/L)", lc.frequency),
            ("harvested power P_e", lc.power),
            ("efficiency eta", lc.efficiency),
            ("switch loss", lc.switch_loss),
            (
                "switches per period",
                ", ".join(f"{x:g}" for x in lc.switches_per_period),
            ),
            ("power from the fluid", lc.power_fluid),
            ("  of which drag", lc.power_drag),
            ("energy balance residual", lc.balance_residual),
            ("max tip slope", lc.tip_slope_max),
        ]
        if si is not None:
            rows += [
                ("harvested power [mW]", si["power_mw"]),
                ("switch loss [W]", si["switch_loss_w"]),
                ("frequency [Hz]", si["frequency_hz"]),
                ("amplitude [m]", si["amplitude_m"]),
                ("peak voltage [V]", si.get("voltage_peak_v", float("nan"))),
                ("load resistance [ohm]", si.get("resistance_ohm", float("nan"))),
            ]
            if "inductance_h" in si:
                rows.append(("switch inductance [H]", si["inductance_h"]))
        print_table(rows, title=f"piezoflag run — {lc.message}")
    return 0 if lc.saturated or not lc.fluttering else 1
