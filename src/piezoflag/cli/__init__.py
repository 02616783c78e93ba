"""Command-line interface: ``piezoflag <subcommand>``.

Each subcommand lives in its own module ``*_cmd.py`` of this package and
exposes ``register(subparsers) -> None``, which adds an ``argparse`` parser
whose ``func`` default runs the command and returns an exit code, plus an
integer ``ORDER`` (position in ``piezoflag --help``). Modules are discovered
automatically, so adding a command touches no shared file.
"""

from __future__ import annotations

import argparse
import importlib
import pkgutil
import sys
from collections.abc import Sequence

from piezoflag._version import __version__

__all__ = ["main"]


def _command_modules() -> list[object]:
    mods = [
        importlib.import_module(f"{__name__}.{m.name}")
        for m in pkgutil.iter_modules(__path__)
        if m.name.endswith("_cmd")
    ]
    return sorted(mods, key=lambda m: (getattr(m, "ORDER", 100), m.__name__))


def build_parser() -> argparse.ArgumentParser:
    """Return the top-level parser with every subcommand registered."""
    parser = argparse.ArgumentParser(
        prog="piezoflag",
        description="Piezoelectric energy-harvesting flags: standard and SSHI "
        "circuits on a weakly nonlinear flutter model.",
    )
    parser.add_argument(
        "--version", action="version", version=f"piezoflag {__version__}"
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for module in _command_modules():
        module.register(sub)  # type: ignore[attr-defined]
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
    except BrokenPipeError:  # output piped into `head` and the like
        return 0
    except KeyboardInterrupt:
        # Ctrl-C: finished sweep points are already in the store
        print(
            f"piezoflag {args.command}: interrupted; rerun the same command to "
            "resume (a sweep store keeps every finished point).",
            file=sys.stderr,
        )
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
