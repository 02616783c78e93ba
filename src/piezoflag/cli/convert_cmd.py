"""``piezoflag convert``: an SI device (TOML) to the non-dimensional groups."""

from __future__ import annotations

import argparse
from pathlib import Path

from piezoflag.case.device import Device
from piezoflag.case.toml import read_toml
from piezoflag.cli._common import print_json, print_table

ORDER = 30


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add the ``convert`` subcommand."""
    p = sub.add_parser(
        "convert",
        help="map an SI device file to U*, M*, H*, alpha, beta, Gamma",
        description="DEVICE.toml holds a [device] table with the SI quantities of "
        "the paper's Table 2: mu, u_inf, length, width, bending_rigidity, "
        "capacitance, chi, conductance or resistance, inductance, q_i, rho_fluid.",
    )
    p.add_argument("device", help="TOML file with a [device] table")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)


def load_device(path: str | Path) -> Device:
    """Read a :class:`Device` from the ``[device]`` table of a TOML file."""
    p = Path(path)
    data = read_toml(p, "device")
    tab = data.get("device", data)
    allowed = set(Device.__dataclass_fields__)
    unknown = set(tab) - allowed
    if unknown:
        raise ValueError(
            f"{p} [device]: unknown key(s) {', '.join(sorted(unknown))}; valid keys "
            f"are {', '.join(sorted(allowed))}."
        )
    try:
        return Device(**tab)
    except TypeError as exc:
        raise ValueError(f"{p} [device]: {exc}") from None
    except ValueError as exc:
        raise ValueError(f"{p} [device]: {exc}") from None


def run(args: argparse.Namespace) -> int:
    """Execute ``piezoflag convert``."""
    dev = load_device(args.device)
    d = dev.to_dict()
    if args.json:
        print_json(d)
    else:
        rows = [(f"{k} [SI]", v) for k, v in d["si"].items() if v is not None]
        rows += [(k, v) for k, v in d["nondimensional"].items()]
        rows += [(f"unit of {k}", v) for k, v in d["scales"].items()]
        print_table(rows, title=f"piezoflag convert — {args.device}")
    return 0
