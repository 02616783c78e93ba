"""Command-line interface: ``piezoflag <subcommand>``.

Each subcommand lives in its own module ``*_cmd.py`` of this package and
exposes ``register(subparsers) -> None``, which adds an ``argparse`` parser
whose ``func`` default runs the command and returns an exit code, plus an
integer ``ORDER`` (position in ``piezoflag --help``). Modules are discovered
automatically, so adding a command touches no shared file. A command line
that names its subcommand imports that subcommand's module only (found in the
sources by :func:`command_index`), so that ``piezoflag run`` never loads the
optimisers, stores and plotting of the other commands.

Errors (house style): one line on stderr, ``piezoflag COMMAND: error: ...``,
naming the parameter (or the file and key, or the path) and what to do, and no
traceback. Exit codes:

* 0: done; 1: a command's own "not quite" outcome (e.g. ``run``: the cycle did
  not saturate);
* 2: bad input: wrong options, out-of-range parameters, bad or unreadable
  files, unwritable outputs, an unreachable scheduler (``ValueError``,
  ``TypeError``, ``OSError`` and its subclasses, ``PiezoflagError``);
* 70: an internal error (a bug: please report it with the traceback);
* 130: interrupted (Ctrl-C), after one line saying how to resume.

``PIEZOFLAG_DEBUG=1`` in the environment prints the traceback before the line.

Vocabulary (one for every subcommand): an option is named after the parameter
it sets, the field of its dataclass with ``_`` → ``-`` (``n_modes`` →
``--n-modes``, ``c_d`` → ``--c-d``), and process counts are ``--workers``
everywhere. Older spellings (:data:`DEPRECATED_ALIASES`) still parse, to the
same destination, but are hidden from ``--help``; they print no note, so that
a script using them sees the same output as before.
"""

from __future__ import annotations

import argparse
import contextlib
import copy
import errno
import importlib
import logging
import os
import pkgutil
import re
import signal
import sys
import traceback
from collections.abc import Iterator, Sequence
from pathlib import Path
from types import ModuleType
from typing import Any, NoReturn

from piezoflag._version import __version__
from piezoflag.cli.progress import one_line_warnings
from piezoflag.errors import PiezoflagError

__all__ = [
    "DEBUG_ENV",
    "DEPRECATED_ALIASES",
    "EXIT_INTERNAL",
    "aliases",
    "build_parser",
    "command_index",
    "describe_error",
    "main",
    "subcommands",
]

#: Environment variable that asks for tracebacks (``PIEZOFLAG_DEBUG=1``).
DEBUG_ENV = "PIEZOFLAG_DEBUG"
#: Exit code of an internal error (sysexits.h EX_SOFTWARE).
EXIT_INTERNAL = 70
#: Loggers of the parallel back-ends, silenced once the user pressed Ctrl-C
#: (their shutdown chatter is not an error of the run).
_NOISY_LOGGERS = ("distributed", "tornado", "asyncio", "bokeh")


#: Older option spellings -> the canonical one. Each alias is given in the same
#: ``add_argument`` call as its canonical name (same destination, same type),
#: and hidden from ``--help`` by :class:`_HiddenAliases`.
DEPRECATED_ALIASES: dict[str, str] = {
    "--modes": "--n-modes",
    "--cd": "--c-d",
    "--nodes": "--n-nodes",
    "--jobs": "--workers",
    "--gamma-lc": "--gamma",
    "--pairs": "--n-pairs",
    "--seed-points": "--n-seed",
}


def aliases(option: str) -> tuple[str, ...]:
    """The hidden older spellings of the canonical ``option``.

    Examples
    --------
    >>> aliases("--n-modes"), aliases("--u-star")
    (('--modes',), ())
    """
    return tuple(old for old, new in DEPRECATED_ALIASES.items() if new == option)


class _HiddenAliases(argparse.HelpFormatter):
    """Leaves the deprecated spellings out of ``--help`` (they still parse)."""

    def _format_action_invocation(self, action: argparse.Action) -> str:
        shown = [o for o in action.option_strings if o not in DEPRECATED_ALIASES]
        if shown == action.option_strings:
            return super()._format_action_invocation(action)
        visible = copy.copy(action)
        visible.option_strings = shown
        return super()._format_action_invocation(visible)


def _hiding(formatter: Any) -> Any:
    """``formatter`` with the deprecated spellings hidden."""
    if isinstance(formatter, type) and issubclass(formatter, _HiddenAliases):
        return formatter
    return type(f"Hidden{formatter.__name__}", (_HiddenAliases, formatter), {})


def subcommands(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    """The subcommand parsers of ``parser`` (name → parser).

    Examples
    --------
    >>> "run" in subcommands(build_parser())
    True
    """
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            return dict(action.choices)
    return {}


class _Parser(argparse.ArgumentParser):
    """An ``ArgumentParser`` whose usage errors are one line (exit 2)."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message}; see '{self.prog} --help'.\n")


#: ``sub.add_parser("name", ...)`` in a command module's source: the names of
#: the subcommands it registers, read without importing it.
_ADD_PARSER = re.compile(r"""\.add_parser\(\s*["']([A-Za-z0-9_-]+)["']""")


def _command_module_names() -> list[str]:
    return [m.name for m in pkgutil.iter_modules(__path__) if m.name.endswith("_cmd")]


def _command_modules(names: Sequence[str] | None = None) -> list[ModuleType]:
    names = _command_module_names() if names is None else names
    mods = [importlib.import_module(f"{__name__}.{name}") for name in names]
    return sorted(mods, key=lambda m: (getattr(m, "ORDER", 100), m.__name__))


def command_index() -> dict[str, str]:
    """Subcommand name → the module that registers it, from the sources.

    Each ``*_cmd.py`` module's source is scanned for ``add_parser("name"``
    (a regular expression, no import), so that ``piezoflag run`` imports the
    ``run`` module only and never the heavy modules of the other commands
    (SciPy's optimisers, xarray, matplotlib). A module whose source cannot be
    read contributes nothing; its commands then go through the full parser.

    Examples
    --------
    >>> index = command_index()
    >>> index["run"], index["optimize-electrode"]
    ('run_cmd', 'electrode_cmd')
    """
    index: dict[str, str] = {}
    for name in _command_module_names():
        try:
            text = (Path(__path__[0]) / f"{name}.py").read_text(encoding="utf-8")
        except OSError:
            continue
        for command in _ADD_PARSER.findall(text):
            index.setdefault(command, name)
    return index


def _command_of(argv: Sequence[str]) -> str | None:
    """The module of the subcommand ``argv`` names, or None (help, an error).

    The top-level parser has no option that takes a value, so the subcommand
    is ``argv[0]`` unless ``argv`` starts with an option (``--help``,
    ``--version``), in which case the full parser answers.
    """
    if not argv or argv[0].startswith("-"):
        return None
    return command_index().get(argv[0])


def build_parser(argv: Sequence[str] | None = None) -> argparse.ArgumentParser:
    """Return the top-level parser.

    With no ``argv`` every subcommand is registered (``--help`` lists them
    all). With the ``argv`` that will be parsed, and a known subcommand first
    in it, only the module of that subcommand is imported and registered:
    the parse, and the help of that subcommand, are the same.

    Examples
    --------
    >>> sorted(subcommands(build_parser(["convert", "--help"])))
    ['convert']
    """
    parser = _Parser(
        prog="piezoflag",
        description="Piezoelectric energy-harvesting flags: standard and SSHI "
        "circuits on a weakly nonlinear flutter model.",
        epilog=f"Errors are one line; set {DEBUG_ENV}=1 for a traceback.",
    )
    parser.add_argument(
        "--version", action="version", version=f"piezoflag {__version__}"
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    module = None if argv is None else _command_of(argv)
    for mod in _command_modules(None if module is None else [module]):
        mod.register(sub)
    for sp in (parser, *subcommands(parser).values()):
        sp.formatter_class = _hiding(sp.formatter_class)
    return parser


def _debug() -> bool:
    return os.environ.get(DEBUG_ENV, "").strip().lower() not in ("", "0", "false", "no")


def _one_line(text: str) -> str:
    return " ".join(str(text).split())


def _first_file_on_path(path: str) -> str | None:
    """The first existing ancestor of ``path`` that is a file (not a folder)."""
    p = Path(path)
    for q in (*reversed(p.parents), p):
        if str(q) in ("", "."):
            continue
        if q.exists() and not q.is_dir():
            return str(q)
        if not q.exists():
            return None
    return None


def _scheduler_hint(args: argparse.Namespace | None, text: str) -> str | None:
    sched = getattr(args, "scheduler", None) if args is not None else None
    low = text.lower()
    if sched and ("connect" in low or "timed out" in low or "timeout" in low):
        return (
            f"cannot reach the Dask scheduler --scheduler {sched} ({text}); check "
            "that the scheduler is running and that this machine can reach its "
            "address and port, or drop --scheduler to run on local workers."
        )
    return None


def _os_error(exc: OSError, args: argparse.Namespace | None) -> str:
    """One line for a file-system or network error: the path and what to do."""
    path = exc.filename
    if path is None:  # a message of our own, or a network error
        text = _one_line(str(exc)) or type(exc).__name__
        hint = _scheduler_hint(args, text)
        if hint:
            return hint
        if isinstance(exc, TimeoutError):
            return f"{text} (timed out); check the network and retry."
        return text
    p = os.fsdecode(path) if isinstance(path, bytes | os.PathLike) else str(path)
    reason = exc.strerror or type(exc).__name__
    code = exc.errno
    if isinstance(exc, NotADirectoryError | FileExistsError) or code in (
        errno.ENOTDIR,
        errno.EEXIST,
    ):
        blocker = _first_file_on_path(p)
        if blocker is not None:
            return (
                f"cannot use {p!r}: {blocker!r} is a file, not a folder; choose a "
                "path whose folders are folders (or move that file away)."
            )
        return (
            f"cannot create {p!r}: it already exists ({reason}); choose another path."
        )
    if isinstance(exc, IsADirectoryError) or code == errno.EISDIR:
        return (
            f"{p!r} is a folder, not a file; give a file name, e.g. "
            f"{os.path.join(p, 'out')!r}."
        )
    if isinstance(exc, PermissionError) or code in (errno.EACCES, errno.EPERM):
        if os.path.isdir(p) and os.access(p, os.W_OK):
            # e.g. netCDF asked to create a file where a folder is
            return (
                f"{p!r} is a folder, not a file; give a file name, e.g. "
                f"{os.path.join(p, 'out')!r}."
            )
        return (
            f"permission denied: {p!r}; check that you may read (inputs) or write "
            "(outputs, and their folder) there, or choose another path."
        )
    if code == errno.EROFS:
        return f"{p!r} is on a read-only file system; choose a writable path."
    if code == errno.ENOSPC:
        return (
            f"no space left on the device holding {p!r}; free space or choose "
            "another path."
        )
    if isinstance(exc, FileNotFoundError) or code == errno.ENOENT:
        parent = os.path.dirname(p)
        if parent and not os.path.isdir(parent):
            return (
                f"{p!r} does not exist: its folder {parent!r} is missing; check "
                "the path."
            )
        return f"{p!r} does not exist; check the path."
    other = f" -> {os.fsdecode(exc.filename2)!r}" if exc.filename2 else ""
    return f"{reason}: {p!r}{other}; check the path and its permissions."


def describe_error(
    exc: BaseException, args: argparse.Namespace | None = None
) -> tuple[int, str]:
    """The exit code and the one-line message for an exception of a command.

    Examples
    --------
    >>> describe_error(ValueError("beta must be in (0, 1e+06] (got beta=-1.0)."))
    (2, 'beta must be in (0, 1e+06] (got beta=-1.0).')
    >>> describe_error(IsADirectoryError(21, "Is a directory", "out"))
    (2, "'out' is a folder, not a file; give a file name, e.g. 'out/out'.")
    """
    if isinstance(exc, UnicodeDecodeError):  # a ValueError: test it first
        bad = exc.object[exc.start : exc.start + 1].hex()
        return 2, (
            f"cannot read a file as {exc.encoding} text (byte 0x{bad} at offset "
            f"{exc.start}: {exc.reason}); save it as UTF-8 text."
        )
    if isinstance(exc, OSError):
        return 2, _os_error(exc, args)
    if isinstance(exc, ValueError | TypeError | PiezoflagError):
        text = _one_line(str(exc)) or type(exc).__name__
        return 2, _scheduler_hint(args, text) or text
    return EXIT_INTERNAL, (
        f"internal error: {type(exc).__name__}: {_one_line(str(exc))} (a bug; rerun "
        f"with {DEBUG_ENV}=1 for the traceback and report it)."
    )


@contextlib.contextmanager
def _quiet_interrupts() -> Iterator[None]:
    """On Ctrl-C, silence the back-ends' loggers, then raise KeyboardInterrupt.

    Shutting down a process pool or a Dask cluster after Ctrl-C makes their
    loggers report the torn connections; those reports are not errors of the
    run, so they are muted while the command unwinds (and restored after).
    """
    levels = {n: logging.getLogger(n).level for n in _NOISY_LOGGERS}

    def on_sigint(signum: int, frame: Any) -> None:
        for n in _NOISY_LOGGERS:
            logging.getLogger(n).setLevel(logging.CRITICAL + 1)
        raise KeyboardInterrupt

    try:
        previous = signal.signal(signal.SIGINT, on_sigint)
    except ValueError:  # not the main thread: leave signals alone
        previous = None
    try:
        yield
    finally:
        if previous is not None:
            signal.signal(signal.SIGINT, previous)
        for n, level in levels.items():
            logging.getLogger(n).setLevel(level)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``piezoflag`` console script."""
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = build_parser(argv)
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    prefix = f"piezoflag {args.command}"
    try:
        with _quiet_interrupts(), one_line_warnings(prefix):
            return int(args.func(args) or 0)
    except BrokenPipeError:  # output piped into `head` and the like
        with contextlib.suppress(Exception):  # no "Exception ignored" at exit
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except KeyboardInterrupt:
        if _debug():
            traceback.print_exc()
        resume = (
            "; rerun the same command to resume (the store keeps every finished point)"
            if args.command in ("sweep", "optimize")
            else ""
        )
        with contextlib.suppress(Exception, KeyboardInterrupt):
            print(f"{prefix}: interrupted{resume}.", file=sys.stderr)
        return 130
    except Exception as exc:
        code, line = describe_error(exc, args)
        if _debug():
            traceback.print_exc()
        print(f"{prefix}: error: {line}", file=sys.stderr)
        return code


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
