"""``piezoflag run``: one limit cycle of the coupled flag."""

from __future__ import annotations

import argparse
import dataclasses
import math
import sys

from piezoflag.analysis.limit_cycle import LimitCycle, limit_cycle
from piezoflag.cli._common import (
    DEFAULT_CASE,
    add_case_arguments,
    case_from_args,
    field_default,
    print_json,
    print_table,
    shown,
    source_constant,
)
from piezoflag.cli.progress import LoopProgress, progress_for
from piezoflag.integrate._compiled import aot
from piezoflag.integrate.limits import DEFAULT_MAX_STEPS
from piezoflag.integrate.solution import Status
from piezoflag.integrate.timestep import DT_NO_SWITCH, DT_SWITCHING, LOWERED_FRACTION
from piezoflag.integrate.watch import watching
from piezoflag.params.options import SolverOptions

ORDER = 10

#: Exit codes of the commands that compute one answer (``run``, ``stability``).
EXIT_OK = 0  # a valid answer, "no flutter" (DECAYED) included
EXIT_BAD_INPUT = 2  # bad input (cli.main's handler)
EXIT_NO_ANSWER = 3  # the run gave no valid answer (see EPILOG)
EXIT_INTERRUPTED = 130  # Ctrl-C (cli.main's handler)

EPILOG = """\
exit status:
  0    an answer: the limit cycle saturated (periodic or statistically
       stationary) inside the model's range, or the oscillation decayed
       (DECAYED: the flag is stable, A = P_e = eta = 0); a cubic answer whose
       error against the full model is estimated above 5 % ("valid": false,
       e.g. the paper's point) is an answer too, with a warning on stderr
  2    bad input: an option or case value out of range, or t_max/dt above
       --max-steps
  3    no valid answer: physical blow-up (BLEW_UP), numerical instability
       (NUMERICAL_INSTABILITY: dt above the RK4 stability limit), singular
       mass matrix (SINGULAR), t_max reached before the cycle saturated
       (T_MAX), or a saturated cycle where the cubic model has broken down
       (tip slope > 0.8 or A > 1); the message says which and what to do
  130  interrupted (Ctrl-C)
"""


def exit_code(lc: LimitCycle) -> int:
    """The exit status of ``run`` for a result (see :data:`EPILOG`).

    Examples
    --------
    >>> from types import SimpleNamespace as NS
    >>> exit_code(NS(status=Status.DECAYED, saturated=False, in_model_range=False))
    0
    >>> exit_code(NS(status=Status.BLEW_UP, saturated=False, in_model_range=False))
    3
    """
    if lc.status is Status.DECAYED or (lc.saturated and lc.in_model_range):
        return EXIT_OK
    return EXIT_NO_ANSWER


def _count(text: str) -> int:
    """A whole number, also written as 1e9."""
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not (math.isfinite(value) and value == int(value)):
        raise argparse.ArgumentTypeError(f"not a whole number: {text!r}")
    return int(value)


#: The full model's BDF2 step, read from the source of
#: :mod:`piezoflag.integrate.bdf2`: ``run`` of the cubic model (the default)
#: never imports the BDF2 backend and its kernels.
DEFAULT_DT_FULL: float = source_constant("piezoflag.integrate.bdf2", "DEFAULT_DT_FULL")

#: What ``--dt`` defaults to: ``SolverOptions.dt = None``, the automatic rule of
#: :func:`piezoflag.integrate.timestep.default_time_step` (and of the full
#: model's BDF2 step, :data:`piezoflag.integrate.bdf2.DEFAULT_DT_FULL`).
DT_HELP = (
    f"time step (default: automatic: cubic model {shown(DT_NO_SWITCH)} with no "
    f"switching pair, {shown(DT_SWITCHING)} with SSHI pairs, never above "
    "0.6 x 2.8/omega_N of the highest mode (0.0294 at the paper's point) and "
    f"{shown(LOWERED_FRACTION)} x the RK4 limit of any faster time scale; full "
    f"model {shown(DEFAULT_DT_FULL)}, half that with switching pairs; an explicit "
    "step above the RK4 limit gives NUMERICAL_INSTABILITY)"
)


def defaults_line() -> str:
    """The operating point a bare command uses, from :data:`DEFAULT_CASE`.

    Examples
    --------
    >>> defaults_line()[:31]
    'Defaults: U*=14.5, M*=0.67, H*='
    """
    f = DEFAULT_CASE.flag
    pair = DEFAULT_CASE.pairs[0]
    c = pair.circuit
    return (
        f"Defaults: U*={shown(f.u_star)}, M*={shown(f.m_star)}, "
        f"H*={shown(f.h_star)}, C_d={shown(f.c_d)}, electrode "
        f"{shown(pair.s_minus)},{shown(pair.s_plus)}, alpha={shown(c.alpha)}, "
        f"beta={shown(c.beta)}, {c.kind} circuit, N={f.n_modes}."
    )


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add the ``run`` subcommand."""
    p = sub.add_parser(
        "run",
        help="simulate the flag to its limit cycle and print A, f, P_e, eta",
        description="Run from a small perturbation to the saturated limit cycle. "
        + defaults_line(),
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    add_case_arguments(p)
    p.add_argument("--dt", type=float, help=DT_HELP)
    t_max = field_default(SolverOptions, "t_max")
    p.add_argument(
        "--t-max", type=float, help=f"longest simulated time (default {shown(t_max)})"
    )
    sat = field_default(SolverOptions, "saturation_tol")
    p.add_argument(
        "--saturation-tol",
        type=float,
        help="relative cycle-to-cycle change of A and P_e below which "
        f"the limit cycle counts as saturated (default {shown(sat)}; 1e-7 for "
        "agreement with `piezoflag orbit` to 1e-6)",
    )
    p.add_argument(
        "--max-steps",
        type=_count,
        help=f"cap on the steps t_max/dt of the run (default {DEFAULT_MAX_STEPS:.0e})",
    )
    p.add_argument(
        "--device",
        help="SI device TOML ([device] table, as for `convert`): "
        "the flag and pair 0 come from it and results are also given in SI",
    )
    p.add_argument(
        "--validity",
        choices=("rule", "measured"),
        default="rule",
        help="how the cubic model's validity is judged: the rule calibrated on the "
        "validity map (rule, default) or a full-model run at the same point that "
        "reports the differences in A, f and eta (measured)",
    )
    p.add_argument(
        "--quiet",
        action="store_true",
        help="no progress bar (none is drawn either when stderr is not a terminal "
        "or with --json)",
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
            for k in ("u_star", "m_star", "h_star", "c_d", "alpha", "beta")
        ):
            raise ValueError(
                "--device sets the flag and the load; do not combine it "
                "with a case file or --u-star/--m-star/--h-star/--c-d/"
                "--alpha/--beta."
            )
        flag = device.flag_params(n_modes=args.n_modes or DEFAULT_CASE.flag.n_modes)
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
    if args.saturation_tol is not None:
        solver = dataclasses.replace(solver, saturation_tol=args.saturation_tol)
    with (
        progress_for(args) as bar,
        watching(
            LoopProgress(bar, f"run ({case.flag.model} model)") if bar.enabled else None
        ),
        aot.allowed(),  # one run: the ahead-of-time loop if it is fresh (§4)
    ):
        lc = limit_cycle(
            case.flag,
            case.pairs,
            solver,
            max_steps=args.max_steps,
            validity=args.validity,
        )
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
            ("fluttering", lc.fluttering),
            ("blew_up", lc.blew_up),
            ("numerical_failure", lc.numerical_failure),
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
            ("model", case.flag.model),
        ]
        val = d["validity"]
        if val.get("method") == "measured":
            rows += [
                ("full model: A", val["amplitude_full"]),
                ("full model: eta", val["efficiency_full"]),
                ("A_cubic/A_full - 1", val["rel_amplitude"]),
                ("f_cubic/f_full - 1", val["rel_frequency"]),
                ("eta_cubic/eta_full - 1", val["rel_efficiency"]),
            ]
        elif val.get("method") == "rule":
            rows.append(
                ("estimated A error vs full model", val["estimated_rel_amplitude"])
            )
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
        print_table(rows, title=f"piezoflag run — {lc.status.name}")
        print(lc.message)
    code = exit_code(lc)
    if code != EXIT_OK:
        print(f"piezoflag run: {lc.status.name}: {lc.message}", file=sys.stderr)
    return code
