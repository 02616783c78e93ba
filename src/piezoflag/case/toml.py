"""Case files: a TOML description of one flag with its electrodes and solver.

Format (every table optional; defaults are the seed paper's operating point,
U* = 14.5, M* = 0.67, H* = 0.3, C_d = 1.8, one full-length pair)::

    [flag]
    u_star = 14.5
    m_star = 0.67
    h_star = 0.3
    c_d = 1.8
    n_modes = 10

    [[pairs]]            # repeat for several pairs
    s_minus = 0.0
    s_plus = 1.0
    circuit = "sshi"     # "standard" | "sshi" | "sshi-rlc"
    alpha = 0.065
    beta = 3.0
    q_i = 1.9            # sshi, sshi-rlc
    gamma = 180.0        # sshi-rlc only (Γ)

    [solver]
    dt = 0.01
    t_max = 1500.0

A ``[sweep]`` table is read by :mod:`piezoflag.sweep`. Unknown keys, wrong
types and out-of-range values raise ``ValueError`` or ``TypeError`` naming the
file, the table, the key, the value and what is expected.

Two rules beyond the ranges of each parameter:

* ``pairs = []`` is refused: leave ``pairs`` out for the default full-length
  pair; a flag that harvests nothing is a pair with ``alpha = 0``.
* Two pairs whose electrodes cover a common stretch of the flag are refused
  (their patches would be the same material). Pairs that only touch, such as
  [0, 0.5] and [0.5, 1], are fine. For stacked patch layers, write the
  top-level key ``allow_overlapping_pairs = true`` before the first table.
"""

from __future__ import annotations

import dataclasses
import os
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from piezoflag.circuits.electrode import ElectrodePair, check_pairs_disjoint
from piezoflag.circuits.registry import CIRCUIT_KINDS
from piezoflag.circuits.standard import StandardCircuit
from piezoflag.params.flag import FlagParams
from piezoflag.params.options import SolverOptions
from piezoflag.params.validate import check_bool

__all__ = ["PAPER_FLAG", "Case", "load_case", "parse_case", "read_toml"]

#: The seed paper's operating point (docs/model.md §1.6 table).
PAPER_FLAG = FlagParams(u_star=14.5, m_star=0.67, h_star=0.3, c_d=1.8, n_modes=10)

_PAIR_GEOMETRY = ("s_minus", "s_plus", "segments")
#: The tables of a case file, and its top-level keys.
_TABLES = ("flag", "pairs", "solver", "sweep", "orbit", "continuation", "meta")
_TOP_KEYS = ("allow_overlapping_pairs",)


def _fields(cls: type) -> set[str]:
    return {f.name for f in dataclasses.fields(cls) if f.init}


def _required(cls: type) -> list[str]:
    return sorted(
        f.name
        for f in dataclasses.fields(cls)
        if f.init
        and f.default is dataclasses.MISSING
        and f.default_factory is dataclasses.MISSING
    )


def _kind(value: Any) -> str:
    return type(value).__name__


@dataclass(frozen=True, kw_only=True)
class Case:
    """A parsed case: flag, electrode pairs, solver options, raw sweep table.

    Parameters
    ----------
    flag, pairs, solver
        The flag, at least one electrode pair, the solver options.
    sweep
        The raw ``[sweep]`` table (read by :mod:`piezoflag.sweeps`).
    orbit
        The raw ``[orbit]`` table: how a sweep computes its points
        (``method = "shooting"`` and Newton's options; read and checked by
        :func:`piezoflag.sweeps.shooting.parse_orbit`).
    continuation
        The raw ``[continuation]`` table of ``piezoflag continue`` (read and
        checked by :func:`piezoflag.sweeps.branch.parse_continuation`).
    source
        Where the case came from (a file name), for messages.
    allow_overlapping_pairs
        Accept pairs whose electrodes cover a common stretch of the flag
        (stacked patch layers); refused by default.
    """

    flag: FlagParams = PAPER_FLAG
    pairs: tuple[ElectrodePair, ...] = (
        ElectrodePair(circuit=StandardCircuit(alpha=0.065, beta=0.9)),
    )
    solver: SolverOptions = field(default_factory=SolverOptions)
    sweep: dict[str, Any] = field(default_factory=dict)
    orbit: dict[str, Any] = field(default_factory=dict)
    continuation: dict[str, Any] = field(default_factory=dict)
    source: str = "<defaults>"
    allow_overlapping_pairs: bool = False

    def __post_init__(self) -> None:
        if not isinstance(self.flag, FlagParams):
            raise TypeError(f"flag must be a FlagParams (got {_kind(self.flag)}).")
        if not isinstance(self.solver, SolverOptions):
            raise TypeError(
                f"solver must be a SolverOptions (got {_kind(self.solver)})."
            )
        if not isinstance(self.sweep, dict):
            raise TypeError(f"sweep must be a dict (got {_kind(self.sweep)}).")
        if not isinstance(self.orbit, dict):
            raise TypeError(f"orbit must be a dict (got {_kind(self.orbit)}).")
        if not isinstance(self.continuation, dict):
            raise TypeError(
                f"continuation must be a dict (got {_kind(self.continuation)})."
            )
        given: object = self.pairs  # as given: the type is checked here
        if isinstance(given, ElectrodePair) or not isinstance(given, tuple | list):
            raise TypeError(
                f"pairs must be a tuple of ElectrodePair (got {_kind(self.pairs)})."
            )
        pairs = tuple(self.pairs)
        for k, p in enumerate(pairs):
            if not isinstance(p, ElectrodePair):
                raise TypeError(
                    f"pairs[{k}] must be an ElectrodePair (got {_kind(p)})."
                )
        if not pairs:
            raise ValueError(
                "pairs must hold at least one electrode pair (got none); leave "
                "pairs out for the default full-length pair, or give a pair with "
                "alpha = 0 for a flag that harvests nothing."
            )
        allow = check_bool("allow_overlapping_pairs", self.allow_overlapping_pairs)
        if not allow:
            check_pairs_disjoint(pairs)
        object.__setattr__(self, "pairs", pairs)
        object.__setattr__(self, "allow_overlapping_pairs", allow)


def _table(data: dict[str, Any], name: str, source: str) -> dict[str, Any]:
    """``data[name]`` as a table (``{}`` if absent), or a clear error."""
    tab = data.get(name, {})
    if not isinstance(tab, dict):
        raise ValueError(
            f"{source}: {name} must be a table [{name}] of key = value lines (got "
            f"{name}={tab!r} of type {_kind(tab)})."
        )
    return tab


def _check_keys(table: dict[str, Any], allowed: set[str], where: str) -> None:
    for k in table:
        if k in _TOP_KEYS:
            raise ValueError(
                f"{where}: {k} is a top-level key; write {k} = true before the "
                "first [table] of the file."
            )
        if k not in allowed:
            raise ValueError(
                f"{where}: unknown key {k!r}; valid keys are "
                f"{', '.join(sorted(allowed))}."
            )


def _build(
    cls: type,
    table: dict[str, Any],
    where: str,
    skip: tuple[str, ...] = (),
    *,
    check_keys: bool = True,
) -> Any:
    allowed = _fields(cls) - {"dimensional"}
    kw = {k: v for k, v in table.items() if k not in skip}
    if check_keys:
        _check_keys(kw, allowed, where)
    missing = [k for k in _required(cls) if k not in kw]
    if missing:
        raise ValueError(
            f"{where}: missing key(s) {', '.join(missing)}; give "
            f"{' and '.join(f'{k} = <number>' for k in missing)}."
        )
    try:
        return cls(**kw)
    except (ValueError, TypeError) as exc:
        raise type(exc)(f"{where}: {exc}") from None


def pair_from_table(table: dict[str, Any], where: str) -> ElectrodePair:
    """Build one :class:`ElectrodePair` from a ``[[pairs]]`` table."""
    if not isinstance(table, dict):
        raise ValueError(
            f"{where} must be a table of key = value lines (got {table!r} of type "
            f"{_kind(table)}); write [[pairs]] followed by alpha = ..., beta = ..."
        )
    kind = table.get("circuit", "standard")
    if not isinstance(kind, str) or kind not in CIRCUIT_KINDS:
        extra = "" if isinstance(kind, str) else f" of type {_kind(kind)}"
        raise ValueError(
            f"{where}: circuit must be one of {', '.join(map(repr, CIRCUIT_KINDS))} "
            f"(got circuit={kind!r}{extra})."
        )
    cls = CIRCUIT_KINDS[kind]
    _check_keys(
        table,
        _fields(cls) | {*_PAIR_GEOMETRY, "circuit"},
        f"{where} (circuit {kind!r})",
    )
    ctab = {k: v for k, v in table.items() if k not in (*_PAIR_GEOMETRY, "circuit")}
    circuit = _build(cls, ctab, f"{where} (circuit {kind!r})", check_keys=False)
    geo = {k: table[k] for k in _PAIR_GEOMETRY if k in table}
    try:
        return ElectrodePair(circuit=circuit, **geo)
    except (ValueError, TypeError) as exc:
        raise type(exc)(f"{where}: {exc}") from None


def parse_case(data: dict[str, Any], source: str = "<dict>") -> Case:
    """Build a :class:`Case` from a parsed TOML mapping.

    Examples
    --------
    >>> c = parse_case({"pairs": [{"circuit": "sshi", "alpha": 0.065, "beta": 3.0}]})
    >>> c.pairs[0].circuit.kind, c.flag.u_star
    ('sshi', 14.5)
    >>> parse_case({"flag": {"beta": 1.0}})  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ValueError: <dict> [flag]: unknown key 'beta'; valid keys are basis, c_d, ...
    """
    if not isinstance(data, dict):
        raise TypeError(f"{source}: a case must be a table (got {_kind(data)}).")
    for k, v in data.items():
        if k in _TABLES or k in _TOP_KEYS:
            continue
        what = f"table [{k}]" if isinstance(v, dict) else f"key {k!r}"
        raise ValueError(
            f"{source}: unknown {what}; valid tables are "
            f"{', '.join(sorted(_TABLES))} (and the top-level key "
            f"{', '.join(_TOP_KEYS)})."
        )
    flag_tab = _table(data, "flag", source)
    _check_keys(flag_tab, _fields(FlagParams) - {"dimensional"}, f"{source} [flag]")
    base = dataclasses.asdict(PAPER_FLAG)
    base.pop("dimensional")
    base.update(flag_tab)
    flag = _build(FlagParams, base, f"{source} [flag]")
    pairs_tab = data.get("pairs")
    if pairs_tab is None:
        pairs = Case().pairs
    else:
        if not isinstance(pairs_tab, list):
            raise ValueError(
                f"{source}: pairs must be an array of tables, one [[pairs]] header "
                f"per pair (got pairs={pairs_tab!r} of type {_kind(pairs_tab)})."
            )
        if not pairs_tab:
            raise ValueError(
                f"{source}: pairs = [] holds no electrode pair; leave pairs out for "
                "the default full-length pair, or give one [[pairs]] table with "
                "alpha = 0 for a flag that harvests nothing."
            )
        pairs = tuple(
            pair_from_table(t, f"{source} [[pairs]] #{k + 1}")
            for k, t in enumerate(pairs_tab)
        )
    solver = _build(SolverOptions, _table(data, "solver", source), f"{source} [solver]")
    sweep = _table(data, "sweep", source)
    orbit = _table(data, "orbit", source)
    continuation = _table(data, "continuation", source)
    _table(data, "meta", source)
    try:
        allow = check_bool(
            "allow_overlapping_pairs", data.get("allow_overlapping_pairs", False)
        )
        return Case(
            flag=flag,
            pairs=pairs,
            solver=solver,
            sweep=dict(sweep),
            orbit=dict(orbit),
            continuation=dict(continuation),
            source=source,
            allow_overlapping_pairs=allow,
        )
    except (ValueError, TypeError) as exc:
        raise type(exc)(f"{source}: {exc}") from None


def load_case(path: str | os.PathLike[str]) -> Case:
    """Read a TOML case file.

    Raises
    ------
    FileNotFoundError
        If the file does not exist.
    IsADirectoryError
        If the path is a folder.
    OSError
        If the file cannot be read (permissions); the message names the file.
    ValueError
        If it is not UTF-8 text, not valid TOML, or holds invalid parameters.
    """
    return parse_case(read_toml(path, "case"), str(path))


def read_toml(path: str | os.PathLike[str], what: str = "case") -> dict[str, Any]:
    """Parse a TOML file with clear errors, each naming the file.

    Parameters
    ----------
    path
        File to read.
    what
        What the file is, for the messages ("case", "device", ...).

    Raises
    ------
    FileNotFoundError, IsADirectoryError, OSError
        Missing file, a folder, or an unreadable file (one-line message).
    ValueError
        Not UTF-8 text, or malformed TOML (with line and column).
    """
    p = Path(path)
    if p.is_dir():
        raise IsADirectoryError(
            f"{what} file {str(p)!r} is a folder, not a file; give the path of a "
            f"TOML {what} file."
        )
    if not p.exists():
        parent = p.parent
        where = (
            f" (its folder {str(parent)!r} does not exist either)"
            if str(parent) not in ("", ".") and not parent.exists()
            else ""
        )
        raise FileNotFoundError(
            f"{what} file {str(p)!r} does not exist{where}; check the path."
        )
    try:
        raw = p.read_bytes()
    except OSError as exc:
        reason = exc.strerror or str(exc)
        raise type(exc)(
            f"cannot read {what} file {str(p)!r}: {reason}; check that the file "
            "is readable by you."
        ) from None
    try:
        text = raw.decode("utf-8-sig")  # a leading byte-order mark is harmless
    except UnicodeDecodeError as exc:
        bad = raw[exc.start : exc.start + 1].hex()
        line = raw[: exc.start].count(b"\n") + 1
        raise ValueError(
            f"{p}: not UTF-8 text (byte 0x{bad} on line {line}, at offset "
            f"{exc.start}); a TOML {what} file must be UTF-8 text; re-save it as "
            "UTF-8."
        ) from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"{p}: malformed TOML: {exc}") from None
