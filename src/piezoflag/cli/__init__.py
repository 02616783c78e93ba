"""Command-line interface: ``piezoflag <subcommand>``.

Each subcommand lives in its own module of this package and exposes
``register(subparsers) -> None``, which adds an ``argparse`` parser whose
``func`` default runs the command and returns an exit code.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

from .._version import __version__

__all__ = ["main"]

# Subcommand modules, in the order they appear in ``piezoflag --help``.
_COMMAND_MODULES: tuple[str, ...] = (
    "run_cmd",
    "stability_cmd",
    "convert_cmd",
    "circuit_cmd",
)


def build_parser() -> argparse.ArgumentParser:
    """Return the top-level parser with every subcommand registered."""
    parser = argparse.ArgumentParser(
        prog="piezoflag",
        description="Piezoelectric energy-harvesting flags: standard and SSHI "
        "circuits on a weakly nonlinear flutter model.",
    )
    parser.add_argument("--version", action="version", version=f"piezoflag {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in _COMMAND_MODULES:
        module = importlib.import_module(f"{__name__}.{name}")
        module.register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``piezoflag`` console script."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except (ValueError, TypeError, FileNotFoundError) as exc:
        # Bad input: one clear line, no traceback (house style).
        print(f"piezoflag {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
