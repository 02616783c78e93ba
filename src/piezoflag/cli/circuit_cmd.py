"""``piezoflag circuit``: a circuit under prescribed motion (no flag dynamics).

Runs :func:`piezoflag.prescribed.simulate_prescribed` for a sine or a sampled
(CSV) rotation and prints the harvested power, the power drawn from the
structure and the switch loss, next to the closed form of docs/model.md §5.5 where
one exists (standard load, or ideal SSHI with the θ trigger, under sine
motion).
"""

from __future__ import annotations

import argparse
import json
import math
from typing import Any

from piezoflag.circuits.motion import SampledMotion, SineMotion
from piezoflag.circuits.prescribed import (
    closed_form_power,
    power_scale,
    simulate_prescribed,
)
from piezoflag.circuits.registry import CIRCUIT_KINDS
from piezoflag.circuits.sshi import SSHICircuit, q_i_from_inversion
from piezoflag.circuits.sshi_rlc import SSHIRLCCircuit
from piezoflag.circuits.standard import StandardCircuit

__all__ = ["register", "run"]


def register(subparsers: Any) -> None:
    """Add the ``circuit`` subcommand to an ``argparse`` subparsers object."""
    p = subparsers.add_parser(
        "circuit",
        help="standard/SSHI circuit under prescribed motion (closed-form check)",
        description="Simulate a harvesting circuit driven by a prescribed "
        "rotation theta(t) of the electrode pair, to its periodic regime "
        "(docs/model.md §5.5, docs/model.md (5.1), (5.4), (5.5)).",
    )
    p.add_argument("--motion", choices=("sine", "csv"), default="sine")
    p.add_argument("--omega", type=float, help="angular frequency (sine motion)")
    p.add_argument("--theta0", type=float, help="amplitude [rad] (sine motion)")
    p.add_argument("--phase", type=float, default=0.0, help="phase [rad] (sine)")
    p.add_argument("--csv", metavar="FILE", help="CSV with columns t, theta")
    p.add_argument("--circuit", choices=tuple(CIRCUIT_KINDS), default="sshi")
    p.add_argument(
        "--q-i", type=float, default=1.9, help="inversion quality factor Q_i"
    )
    p.add_argument(
        "--inversion",
        type=float,
        default=None,
        help="inversion coefficient gamma (overrides --q-i)",
    )
    p.add_argument(
        "--gamma-lc",
        type=float,
        default=180.0,
        help="Gamma, angular frequency of the L C loop (sshi-rlc)",
    )
    p.add_argument("--beta", type=float, required=True, help="load beta = R C U/L")
    p.add_argument("--alpha", type=float, default=1.0, help="coupling alpha")
    p.add_argument("--u-star", type=float, default=1.0, help="reduced velocity U*")
    p.add_argument("--ell", type=float, default=1.0, help="electrode length")
    p.add_argument("--trigger", choices=("theta", "voltage"), default="theta")
    p.add_argument("--switch-delay", type=float, default=0.0)
    p.add_argument("--lockout", type=float, default=0.0)
    p.add_argument("--hysteresis", type=float, default=0.5)
    p.add_argument("--method", choices=("auto", "exact", "ode"), default="auto")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)


def _build(args: argparse.Namespace) -> tuple[Any, Any]:
    if args.motion == "sine":
        if args.omega is None or args.theta0 is None:
            raise ValueError(
                "--motion sine needs --omega and --theta0 "
                f"(got omega={args.omega}, theta0={args.theta0})."
            )
        motion: Any = SineMotion(theta0=args.theta0, omega=args.omega, phase=args.phase)
    else:
        if not args.csv:
            raise ValueError("--motion csv needs --csv FILE with columns t, theta.")
        motion = SampledMotion.from_csv(args.csv)
    sw = {
        "trigger": args.trigger,
        "switch_delay": args.switch_delay,
        "lockout": args.lockout,
        "hysteresis": args.hysteresis,
    }
    if args.circuit == "standard":
        circuit: Any = StandardCircuit(alpha=args.alpha, beta=args.beta)
    elif args.circuit == "sshi":
        circuit = SSHICircuit(
            alpha=args.alpha,
            beta=args.beta,
            q_i=args.q_i,
            inversion=args.inversion,
            **sw,
        )
    else:
        q_i = args.q_i if args.inversion is None else q_i_from_inversion(args.inversion)
        circuit = SSHIRLCCircuit(
            alpha=args.alpha, beta=args.beta, q_i=q_i, gamma=args.gamma_lc, **sw
        )
    return circuit, motion


def run(args: argparse.Namespace) -> int:
    """Run the command; return the exit code (0 on success)."""
    circuit, motion = _build(args)
    res = simulate_prescribed(
        circuit, motion, u_star=args.u_star, ell=args.ell, method=args.method
    )
    exact = closed_form_power(circuit, motion, u_star=args.u_star, ell=args.ell)
    inv = None if args.circuit == "standard" else circuit.gamma_inv
    out: dict[str, Any] = {
        "power": res.power,
        "power_in": res.power_in,
        "switch_loss": res.switch_loss,
        "energy_residual": res.energy_residual,
        "closed_form_power": exact,
        "relative_error": None if exact is None else res.power / exact - 1.0,
        "p_normalised": None,
        "inversion": inv,
        "switches_per_period": res.switches_per_period,
        "n_periods_run": res.n_periods_run,
        "converged": res.converged,
        "method": res.method,
        "parameters": {
            "circuit": args.circuit,
            "motion": args.motion,
            "omega": args.omega,
            "theta0": args.theta0,
            "phase": args.phase,
            "csv": args.csv,
            "alpha": args.alpha,
            "beta": args.beta,
            "u_star": args.u_star,
            "ell": args.ell,
            "q_i": getattr(circuit, "q_i", None),
            "gamma_lc": args.gamma_lc if args.circuit == "sshi-rlc" else None,
            "trigger": args.trigger,
            "switch_delay": args.switch_delay,
            "lockout": args.lockout,
            "hysteresis": args.hysteresis,
            "x": args.beta * args.omega if args.motion == "sine" else None,
        },
    }
    if isinstance(motion, SineMotion):
        scale = power_scale(circuit, motion, u_star=args.u_star, ell=args.ell)
        out["p_normalised"] = res.power / scale if scale > 0 else None
    if args.json:
        print(json.dumps(out, indent=2, allow_nan=True))
        return 0
    rows = [("circuit", args.circuit), ("motion", args.motion)]
    if inv is not None:
        rows.append(
            (
                "inversion gamma",
                f"{inv:.6f} (Q_i = {-math.pi / (2 * math.log(inv)):.4g})"
                if 0 < inv < 1
                else f"{inv:.6f}",
            )
        )
    rows += [
        ("harvested power P", f"{res.power:.10g}"),
        ("power from structure P_in", f"{res.power_in:.10g}"),
        ("switch loss", f"{res.switch_loss:.10g}"),
        ("energy residual", f"{res.energy_residual:.2e}"),
    ]
    if out["p_normalised"] is not None:
        rows.append(("p = P/(a^2 th0^2 w/(U*^2 l))", f"{out['p_normalised']:.10g}"))
    if exact is not None:
        rows += [
            ("closed form P", f"{exact:.10g}"),
            ("relative error", f"{out['relative_error']:.2e}"),
        ]
    rows += [
        ("switches per period", f"{res.switches_per_period:g}"),
        ("cycles simulated", str(res.n_periods_run)),
        ("converged", str(res.converged)),
    ]
    width = max(len(k) for k, _ in rows)
    for k, val in rows:
        print(f"{k:<{width}}  {val}")
    return 0
