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
types and out-of-range values raise ``ValueError`` naming the file, the table
and the key.
"""

from __future__ import annotations

import dataclasses
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from piezoflag.circuits.electrode import ElectrodePair
from piezoflag.circuits.registry import CIRCUIT_KINDS
from piezoflag.circuits.standard import StandardCircuit
from piezoflag.params.flag import FlagParams
from piezoflag.params.options import SolverOptions

__all__ = ["PAPER_FLAG", "Case", "load_case", "parse_case", "read_toml"]

#: The seed paper's operating point (docs/model.md §1.6 table).
PAPER_FLAG = FlagParams(u_star=14.5, m_star=0.67, h_star=0.3, c_d=1.8, n_modes=10)

_PAIR_GEOMETRY = ("s_minus", "s_plus", "segments")


def _fields(cls: type) -> set[str]:
    return {f.name for f in dataclasses.fields(cls) if f.init}


@dataclass(frozen=True, kw_only=True)
class Case:
    """A parsed case: flag, electrode pairs, solver options, raw sweep table."""

    flag: FlagParams = PAPER_FLAG
    pairs: tuple[ElectrodePair, ...] = (
        ElectrodePair(circuit=StandardCircuit(alpha=0.065, beta=0.9)),
    )
    solver: SolverOptions = field(default_factory=SolverOptions)
    sweep: dict[str, Any] = field(default_factory=dict)
    source: str = "<defaults>"


def _build(
    cls: type, table: dict[str, Any], where: str, skip: tuple[str, ...] = ()
) -> Any:
    allowed = _fields(cls) - {"dimensional"}
    kw = {}
    for k, v in table.items():
        if k in skip:
            continue
        if k not in allowed:
            raise ValueError(
                f"{where}: unknown key {k!r}; valid keys are "
                f"{', '.join(sorted(allowed))}."
            )
        kw[k] = v
    try:
        return cls(**kw)
    except (ValueError, TypeError) as exc:
        raise type(exc)(f"{where}: {exc}") from None


def pair_from_table(table: dict[str, Any], where: str) -> ElectrodePair:
    """Build one :class:`ElectrodePair` from a ``[[pairs]]`` table."""
    if not isinstance(table, dict):
        raise ValueError(f"{where} must be a table (got {table!r}).")
    kind = table.get("circuit", "standard")
    if kind not in CIRCUIT_KINDS:
        raise ValueError(
            f"{where}: circuit must be one of {', '.join(map(repr, CIRCUIT_KINDS))} "
            f"(got circuit={kind!r})."
        )
    cls = CIRCUIT_KINDS[kind]
    ctab = {k: v for k, v in table.items() if k not in (*_PAIR_GEOMETRY, "circuit")}
    circuit = _build(cls, ctab, f"{where} (circuit {kind!r})")
    geo = {k: table[k] for k in _PAIR_GEOMETRY if k in table}
    if "segments" in geo:
        geo["segments"] = tuple(tuple(s) for s in geo["segments"])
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
    ValueError: <dict> [flag]: unknown key 'beta'; valid keys are c_d, ...
    """
    known = {"flag", "pairs", "solver", "sweep", "meta"}
    for k in data:
        if k not in known:
            raise ValueError(
                f"{source}: unknown table [{k}]; valid tables are "
                f"{', '.join(sorted(known))}."
            )
    flag_tab = dict(data.get("flag", {}))
    if not isinstance(flag_tab, dict):
        raise ValueError(f"{source}: [flag] must be a table.")
    base = dataclasses.asdict(PAPER_FLAG)
    base.pop("dimensional")
    base.update(flag_tab)
    flag = _build(FlagParams, base, f"{source} [flag]")
    pairs_tab = data.get("pairs")
    if pairs_tab is None:
        pairs = Case().pairs
    else:
        if not isinstance(pairs_tab, list):
            raise ValueError(f"{source}: pairs must be an array of tables [[pairs]].")
        pairs = tuple(
            pair_from_table(t, f"{source} [[pairs]] #{k + 1}")
            for k, t in enumerate(pairs_tab)
        )
    solver = _build(SolverOptions, dict(data.get("solver", {})), f"{source} [solver]")
    sweep = data.get("sweep", {})
    if not isinstance(sweep, dict):
        raise ValueError(f"{source}: [sweep] must be a table.")
    return Case(flag=flag, pairs=pairs, solver=solver, sweep=dict(sweep), source=source)


def load_case(path: str | Path) -> Case:
    """Read a TOML case file.

    Raises
    ------
    FileNotFoundError
        If the file does not exist.
    ValueError
        If it is not valid TOML or holds invalid parameters.
    """
    return parse_case(read_toml(path, "case"), str(path))


def read_toml(path: str | Path, what: str = "case") -> dict[str, Any]:
    """Parse a TOML file with clear errors (missing file, malformed TOML).

    Parameters
    ----------
    path
        File to read.
    what
        What the file is, for the messages ("case", "device", ...).
    """
    p = Path(path)
    if not p.is_file():
        raise FileNotFoundError(f"{what} file {str(p)!r} does not exist.")
    try:
        return tomllib.loads(p.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"{p}: malformed TOML: {exc}") from None
