"""Property-based test of the input rules (issue #15): generated case files,
device files and command lines for ``run``, ``stability``, ``convert`` and
``circuit``.

Every input either runs (exit 0, or the command's own "no answer" code), or is
refused with exit 2 and ONE line on stderr, ``piezoflag CMD: error: ...``,
that names a parameter; never a traceback. The generators know which values
they made bad (out of range, open-interval ends, NaN/inf, wrong types, unknown
keys, missing keys, tables of the wrong type, overlapping pairs, M* = 0 for
``run``, options the chosen circuit does not read), so the test also checks
the two silent failures: a bad input accepted, or a valid one refused.

The default budget (100 examples per test, fixed seed) runs in about 7 s, so
the test is not marked slow; ``PIEZOFLAG_PROPERTY_EXAMPLES=3000`` searches
deeper with fresh random examples. Runs stay fast: ``--t-max`` of at most 3
flow times, N = 2-4 modes (20 at the boundary), and valid values drawn from
sub-ranges that integrate quickly; boundary values are the closed ends of each
range.
"""

from __future__ import annotations

import contextlib
import io
import itertools
import json
import math
import os
import re
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from piezoflag.cli import main

#: Examples per test: a small fixed budget by default (the suite stays fast and
#: deterministic); PIEZOFLAG_PROPERTY_EXAMPLES=5000 searches deeper, with new
#: random examples on every run.
_DEEP = int(os.environ.get("PIEZOFLAG_PROPERTY_EXAMPLES", "0") or 0)
SETTINGS = settings(
    max_examples=_DEEP or 100,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
    derandomize=not _DEEP,  # the same examples on every run: a failure reproduces
    database=None,
)

#: Exit codes of an input that ran (``run``: 3 when the cycle gave no valid
#: answer, 1 from older versions; ``stability``: 3 when no threshold is found).
RAN = {"run": {0, 1, 3}, "stability": {0, 1, 3}, "convert": {0}, "circuit": {0}}

WRONG_TYPES = st.sampled_from(["x", "", True, False, [1.0], [], {"a": 1.0}, {}])


# -- value specifications --------------------------------------------------------------
@dataclass(frozen=True)
class Real:
    """A real in [low, high] (ends open as told); ``fast`` bounds the valid
    values drawn, ``ends`` lists the closed ends used as boundary values."""

    low: float | None
    high: float | None
    low_open: bool = False
    high_open: bool = False
    fast: tuple[float, float] | None = None

    def valid(self) -> st.SearchStrategy[Any]:
        if self.fast is not None:
            lo, hi = self.fast
        else:
            lo = self.low if self.low is not None else -1e6
            hi = self.high if self.high is not None else 1e6
        inner = st.floats(
            lo,
            hi,
            exclude_min=self.low_open and lo == self.low,
            exclude_max=self.high_open and hi == self.high,
        )
        ends = [
            e
            for e, o in ((self.low, self.low_open), (self.high, self.high_open))
            if e is not None and not o and (self.fast is None or lo <= e <= hi)
        ]
        if ends:
            return st.one_of(inner, inner, inner, st.sampled_from(ends))
        return inner

    def fault(self) -> st.SearchStrategy[Any]:
        bad: list[Any] = [math.nan, math.inf, -math.inf]
        if self.low is not None:
            bad += [self.low - 1.0, self.low - abs(self.low) - 1e-3]
            if self.low_open:
                bad.append(self.low)
        if self.high is not None:
            bad += [self.high * 2 + 1.0]
            if self.high_open:
                bad.append(self.high)
        return st.one_of(st.sampled_from(bad), WRONG_TYPES)


@dataclass(frozen=True)
class Int:
    low: int
    high: int
    fast_high: int | None = None
    fault_low: int | None = None  # largest integer that is always too small

    def valid(self) -> st.SearchStrategy[Any]:
        hi = self.fast_high if self.fast_high is not None else self.high
        ends = [self.low] + ([self.high] if hi == self.high else [])
        return st.one_of(st.integers(self.low, hi), st.sampled_from(ends))

    def fault(self) -> st.SearchStrategy[Any]:
        below = self.fault_low if self.fault_low is not None else self.low - 1
        return st.one_of(
            st.sampled_from([below, self.high + 1, float(self.low) + 0.5, 2.0]),
            WRONG_TYPES,
        )


@dataclass(frozen=True)
class Bool:
    def valid(self) -> st.SearchStrategy[Any]:
        return st.booleans()

    def fault(self) -> st.SearchStrategy[Any]:
        return st.sampled_from([0, 1, "true", "yes", [True], {"v": True}, 1.0])


@dataclass(frozen=True)
class Choice:
    options: tuple[str, ...]

    def valid(self) -> st.SearchStrategy[Any]:
        return st.sampled_from(self.options)

    def fault(self) -> st.SearchStrategy[Any]:
        return st.sampled_from(
            ["nope", self.options[0].upper(), 1, 0.5, [self.options[0]], {}]
        )


Spec = Real | Int | Bool | Choice

# -- the case schema (docs: case/toml.py) ----------------------------------------------
FLAG: dict[str, Spec] = {
    "u_star": Real(0.0, 200.0, low_open=True, fast=(1.0, 200.0)),
    "m_star": Real(0.0, 100.0),
    "h_star": Real(0.0, 2.0, low_open=True, fast=(0.01, 2.0)),
    "c_d": Real(0.0, 10.0),
    "n_modes": Int(1, 20),
    "nonlinear": Bool(),
    "coupling": Choice(("cubic", "linear")),
    # really [4 N, 2000]: valid draws are >= 80 = 4 x 20, faults <= 3 < 4 x 1
    "n_quad": Int(80, 2000, fast_high=240, fault_low=3),
}
SOLVER: dict[str, Spec] = {
    "dt": Real(0.0, 0.2, low_open=True, fast=(0.005, 0.2)),
    "t_max": Real(0.0, 1e7, low_open=True, fast=(1.0, 1e7)),
    "t_min": Real(0.0, None, fast=(0.0, 60.0)),  # and <= t_max: see _solver_faults
    "saturation_tol": Real(0.0, 1.0, low_open=True, fast=(1e-12, 1.0)),
    "saturation_cycles": Int(1, 1000),
    "stationary_tol": Real(0.0, 1.0, low_open=True, fast=(1e-12, 1.0)),
    "stationary_window": Int(0, 10000),
    "average_cycles": Int(1, 1000),
    "perturbation": Real(0.0, 1.0, low_open=True, fast=(1e-9, 1.0)),
    "record_stride": Int(1, 10**6, fast_high=50),
    "blowup_amplitude": Real(0.0, None, low_open=True, fast=(1e-3, 1e6)),
    "backend": Choice(("numba", "scipy")),
    "rtol": Real(1e-14, 1e-2, fast=(1e-9, 1e-2)),
}
_SWITCH: dict[str, Spec] = {
    "trigger": Choice(("pair", "tip", "voltage", "theta")),
    "switch_delay": Real(0.0, 1e3, fast=(0.0, 1.0)),
    "lockout": Real(0.0, 1e3, fast=(0.0, 1.0)),
    "hysteresis": Real(0.0, 1.0, high_open=True),
}
_LOAD: dict[str, Spec] = {
    "alpha": Real(0.0, 10.0),
    "beta": Real(0.0, 1e6, low_open=True, fast=(1e-2, 1e6)),
}
_Q_I = Real(0.0, 1e4, low_open=True, fast=(1e-2, 1e4))
CIRCUIT_KEYS: dict[str, dict[str, Spec]] = {
    "standard": _LOAD,
    "sshi": {
        **_LOAD,
        "q_i": _Q_I,
        "inversion": Real(0.0, 1.0, high_open=True),
        **_SWITCH,
    },
    "sshi-rlc": {
        **_LOAD,
        "q_i": _Q_I,
        "gamma": Real(1.0, 1e5),
        "substeps": Int(4, 100000, fast_high=128),
        **_SWITCH,
    },
}
ALL_PAIR_KEYS = {k: s for keys in CIRCUIT_KEYS.values() for k, s in keys.items()}


# -- TOML writer (no TOML writer is installed) -----------------------------------------
def _key(k: str) -> str:
    return k if re.fullmatch(r"[A-Za-z0-9_-]+", k) else json.dumps(k)


def _value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{_key(k)} = {_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(v)  # pragma: no cover


def to_toml(doc: dict[str, Any]) -> str:
    """Top-level scalars first, then [tables], then [[arrays of tables]]."""
    head, tables, arrays = [], [], []
    for k, v in doc.items():
        if isinstance(v, dict):
            body = "".join(f"{_key(a)} = {_value(b)}\n" for a, b in v.items())
            tables.append(f"[{_key(k)}]\n{body}")
        elif isinstance(v, list) and v and all(isinstance(t, dict) for t in v):
            for t in v:
                body = "".join(f"{_key(a)} = {_value(b)}\n" for a, b in t.items())
                arrays.append(f"[[{_key(k)}]]\n{body}")
        else:
            head.append(f"{_key(k)} = {_value(v)}\n")
    return "".join(head) + "\n".join(tables + arrays)


# -- running the CLI in-process --------------------------------------------------------
@dataclass
class Outcome:
    code: int
    out: str
    err: str


def run_cli(argv: list[str]) -> Outcome:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main(argv)
        except SystemExit as exc:  # argparse
            code = exc.code if isinstance(exc.code, int) else 1
    return Outcome(code, out.getvalue(), err.getvalue())


def check(cmd: str, r: Outcome, faults: set[str], argv: list[str], text: str = ""):
    """The property: runs, or one line naming a parameter, exit 2."""
    where = f"\nargv: {argv}\nfaults: {sorted(faults)}\n{text}\nstderr: {r.err}"
    assert "Traceback" not in r.err, where
    if r.code == 2:
        lines = r.err.strip().splitlines()
        assert len(lines) == 1, "not one line" + where
        line = lines[0]
        assert line.startswith(f"piezoflag {cmd}: error: "), where
        assert faults, "a valid input was refused" + where
        assert any(f in line for f in faults), "names no bad parameter" + where
    else:
        assert r.code in RAN[cmd], f"exit {r.code}" + where
        assert not faults, "a bad input was accepted" + where


class Files:
    """Unique file names in one folder (hypothesis reuses the test function)."""

    def __init__(self, folder: Path) -> None:
        self.folder, self.n = folder, itertools.count()

    def write(self, text: str, suffix: str = ".toml") -> str:
        p = self.folder / f"f{next(self.n)}{suffix}"
        p.write_text(text, encoding="utf-8")
        return str(p)


@pytest.fixture(scope="module")
def files(tmp_path_factory) -> Files:
    return Files(tmp_path_factory.mktemp("property"))


# -- case documents --------------------------------------------------------------------
@st.composite
def _table(draw, schema: dict[str, Spec]) -> dict[str, Any]:
    if not schema:
        return {}
    keys = draw(st.lists(st.sampled_from(sorted(schema)), unique=True, max_size=5))
    return {k: draw(schema[k].valid()) for k in keys}


@st.composite
def _geometries(draw, n: int) -> list[dict[str, Any]]:
    """n disjoint electrode geometries (the default full span when n = 1)."""
    if n == 1 and draw(st.booleans()):
        return [{}]
    cuts = sorted(
        draw(st.lists(st.floats(0.0, 1.0), min_size=2 * n, max_size=2 * n, unique=True))
    )
    out = []
    for k in range(n):
        a, b = cuts[2 * k], cuts[2 * k + 1]
        if b - a < 1e-9:  # too short to split or to be told apart from a touch
            out.append({"s_minus": a, "s_plus": b})
        elif draw(st.booleans()):
            out.append({"s_minus": a, "s_plus": b})
        else:
            m = 0.5 * (a + b)
            s1, s2 = draw(st.sampled_from([1, -1])), draw(st.sampled_from([1, -1]))
            out.append({"segments": [[a, m, s1], [m, b, s2]]})
    return out


def _parts(g: dict[str, Any]) -> list[tuple[float, float]]:
    if "segments" in g:
        return [(s[0], s[1]) for s in g["segments"]]
    return [(g.get("s_minus", 0.0), g.get("s_plus", 1.0))]


def _overlap(a: dict[str, Any], b: dict[str, Any]) -> bool:
    # the library's rule: longer than 1e-12 or than half the shorter part
    return any(
        min(a1, b1) - max(a0, b0) > min(1e-12, 0.5 * min(a1 - a0, b1 - b0))
        for a0, a1 in _parts(a)
        for b0, b1 in _parts(b)
    )


@st.composite
def _pairs(draw) -> list[dict[str, Any]]:
    n = draw(st.integers(1, 3))
    pairs = []
    for geo in draw(_geometries(n)):
        kind = draw(st.sampled_from(sorted(CIRCUIT_KEYS)))
        keys = CIRCUIT_KEYS[kind]
        t: dict[str, Any] = (
            {} if kind == "standard" and draw(st.booleans()) else {"circuit": kind}
        )
        t["alpha"] = draw(keys["alpha"].valid())
        t["beta"] = draw(keys["beta"].valid())
        t.update(draw(_table({k: s for k, s in keys.items() if k not in t})))
        t.update(geo)
        pairs.append(t)
    return pairs


def _pair_tables(doc: dict[str, Any]) -> list[dict[str, Any]] | None:
    """The [[pairs]] tables, if ``pairs`` is a non-empty list of tables."""
    p = doc.get("pairs")
    if isinstance(p, list) and p and all(isinstance(t, dict) for t in p):
        return p
    return None


def _fault_value(draw, doc, faults) -> None:
    """A bad value for a key of [flag], [solver] or a [[pairs]] table."""
    where = draw(st.sampled_from(["flag", "solver", "pairs"]))
    pairs = _pair_tables(doc)
    if where == "pairs" and pairs:
        t = draw(st.sampled_from(pairs))
        key = draw(
            st.sampled_from(
                sorted({*ALL_PAIR_KEYS, "s_minus", "s_plus", "segments", "circuit"})
            )
        )
        kind = t.get("circuit", "standard")
        if key in ("s_minus", "s_plus"):
            t.pop("segments", None)
            t[key] = draw(Real(0.0, 1.0).fault())
        elif key == "segments":
            t["segments"] = draw(
                st.sampled_from(
                    [
                        3,
                        "ab",
                        [],
                        [3],
                        [[0.0, 1.0]],
                        [[0.2, 0.1, 1]],
                        [[0.0, 0.5, 0.5]],
                        [[0.0, 0.6, 1], [0.5, 1.0, -1]],
                        [[0.0, 1.5, 1]],
                        [{"a": 1}],
                    ]
                )
            )
        elif key == "circuit":
            t["circuit"] = draw(Choice(tuple(CIRCUIT_KEYS)).fault())
        elif key in CIRCUIT_KEYS.get(kind, {}):
            t[key] = draw(CIRCUIT_KEYS[kind][key].fault())
        else:  # a key of another circuit: unknown here, whatever its value
            t[key] = draw(ALL_PAIR_KEYS[key].valid())
        faults.add(key)
    elif where in ("flag", "solver"):
        schema = FLAG if where == "flag" else SOLVER
        if not isinstance(doc.get(where, {}), dict):
            return
        key = draw(st.sampled_from(sorted(schema)))
        doc.setdefault(where, {})[key] = draw(schema[key].fault())
        faults.add(key)


def _fault_structure(draw, doc, faults) -> None:
    kind = draw(
        st.sampled_from(
            [
                "unknown_key",
                "unknown_table",
                "table_type",
                "missing",
                "order",
                "overlap",
                "top_key_in_table",
                "top_key_type",
            ]
        )
    )
    pairs = _pair_tables(doc)
    if kind == "unknown_key":
        name = draw(st.sampled_from(["bogus", "U_star", "beta_", "speed"]))
        target = draw(st.sampled_from(["flag", "solver", "pairs"]))
        if target == "pairs" and pairs:
            draw(st.sampled_from(pairs))[name] = 1.0
        elif target != "pairs" and isinstance(doc.get(target, {}), dict):
            doc.setdefault(target, {})[name] = 1.0
        else:
            return
        faults.add(name)
    elif kind == "unknown_table":
        doc["extras"] = {"a": 1}
        faults.add("extras")
    elif kind == "table_type":
        name = draw(st.sampled_from(["flag", "solver", "sweep", "meta", "pairs"]))
        bad = [3, "x", True, [1, 2]] + ([[], [3], [[1.0]]] if name == "pairs" else [])
        doc[name] = draw(st.sampled_from(bad))
        faults.add(name)
    elif kind == "missing" and pairs:
        key = draw(st.sampled_from(["alpha", "beta"]))
        draw(st.sampled_from(pairs)).pop(key, None)
        faults.add(key)
    elif kind == "order" and pairs:
        t = draw(st.sampled_from(pairs))
        t.pop("segments", None)
        a = draw(st.floats(0.0, 1.0))
        t["s_minus"], t["s_plus"] = a, draw(st.floats(0.0, a))
        faults.update({"s_minus", "s_plus"})
    elif kind == "overlap" and pairs:
        t = dict(pairs[0])  # an identical second pair
        pairs.append(t)
        if doc.get("allow_overlapping_pairs") is not True:
            faults.add("pairs")
    elif kind == "top_key_in_table" and isinstance(doc.get("flag", {}), dict):
        doc.setdefault("flag", {})["allow_overlapping_pairs"] = True
        faults.add("allow_overlapping_pairs")
    elif kind == "top_key_type":
        doc["allow_overlapping_pairs"] = draw(Bool().fault())
        faults.add("allow_overlapping_pairs")


@st.composite
def case_documents(draw) -> tuple[dict[str, Any], set[str]]:
    doc: dict[str, Any] = {}
    if draw(st.booleans()):
        doc["allow_overlapping_pairs"] = draw(st.booleans())
    if draw(st.booleans()):
        doc["flag"] = draw(_table(FLAG))
    if draw(st.integers(0, 3)):
        doc["pairs"] = draw(_pairs())
    if draw(st.booleans()):
        doc["solver"] = draw(_table(SOLVER))
    if draw(st.integers(0, 4)) == 0:
        doc["sweep"] = {"beta": [0.5, 1.0]}
    if draw(st.integers(0, 4)) == 0:
        doc["meta"] = {"note": "generated"}
    faults: set[str] = set()
    n = draw(st.sampled_from([0, 0, 1, 1, 2]))
    for _ in range(n):
        if draw(st.booleans()):
            _fault_value(draw, doc, faults)
        else:
            _fault_structure(draw, doc, faults)
    return doc, faults


def _relations(doc: dict[str, Any], faults: set[str], cmd: str) -> set[str]:
    """Faults of combinations of valid values (the generators' own values)."""
    out = set(faults)
    sol = doc.get("solver", {})
    if isinstance(sol, dict) and not {"t_max", "t_min"} & faults:
        if sol.get("t_min", 40.0) > sol.get("t_max", 1500.0):
            out.add("t_min")
    flag = doc.get("flag", {})
    if cmd == "run" and isinstance(flag, dict) and flag.get("m_star", 0.67) == 0.0:
        out.add("m_star")
    pairs = _pair_tables(doc)
    geometry_ok = not faults & {"s_minus", "s_plus", "segments", "pairs"}
    if pairs and geometry_ok:
        if any(b - a < 1e-9 for t in pairs for a, b in _parts(t)):  # too short
            out.update({"s_minus", "s_plus", "segments"})
        elif doc.get("allow_overlapping_pairs") is not True and any(
            _overlap(a, b) for a, b in itertools.combinations(pairs, 2)
        ):
            out.add("pairs")
    return out


@SETTINGS
@given(
    case=case_documents(),
    cmd=st.sampled_from(["run", "run", "stability"]),
    modes=st.integers(2, 4),
    t_max=st.floats(0.5, 3.0),
    json_out=st.booleans(),
    u_star=st.one_of(st.none(), st.floats(5.0, 30.0)),
)
def test_case_files(files, case, cmd, modes, t_max, json_out, u_star) -> None:
    """Generated case files through ``run`` and ``stability``."""
    doc, faults = case
    text = to_toml(doc)
    path = files.write(text)
    argv = [cmd, path, "--modes", str(modes)]
    if cmd == "run":
        argv += ["--t-max", repr(t_max)]
    elif u_star is not None:
        argv += ["--u-star", repr(u_star)]
    if json_out:
        argv.append("--json")
    check(cmd, run_cli(argv), _relations(doc, faults, cmd), argv, text)


def test_toml_writer_round_trips() -> None:
    doc = {
        "allow_overlapping_pairs": True,
        "flag": {"u_star": 1e-05, "x y": [1, "a"]},
        "pairs": [{"alpha": 0.1, "beta": 2.0, "segments": [[0.0, 0.5, -1]]}],
        "meta": {"t": {"a": True}},
    }
    assert tomllib.loads(to_toml(doc)) == doc


# -- command lines of run and stability ------------------------------------------------
#: option -> (parameter name in messages, spec); argparse types are float/int
CASE_OPTIONS: dict[str, tuple[str, Spec]] = {
    "--u-star": ("u_star", FLAG["u_star"]),
    "--m-star": ("m_star", FLAG["m_star"]),
    "--h-star": ("h_star", FLAG["h_star"]),
    "--cd": ("c_d", FLAG["c_d"]),
    "--alpha": ("alpha", _LOAD["alpha"]),
    "--beta": ("beta", _LOAD["beta"]),
}
CIRCUIT_OPTIONS: dict[str, tuple[str, Spec, tuple[str, ...]]] = {
    "--q-i": ("q_i", _Q_I, ("sshi", "sshi-rlc")),
    "--inversion": ("inversion", Real(0.0, 1.0, high_open=True), ("sshi",)),
    "--gamma-lc": ("gamma", Real(1.0, 1e5), ("sshi-rlc",)),
    "--switch-delay": ("switch_delay", _SWITCH["switch_delay"], ("sshi", "sshi-rlc")),
    "--lockout": ("lockout", _SWITCH["lockout"], ("sshi", "sshi-rlc")),
}
NOT_A_NUMBER = st.sampled_from(["abc", "", "1,2", "0x"])


def _arg(v: Any) -> str:
    return repr(v) if isinstance(v, float) else str(v)


@st.composite
def _number_option(draw, spec: Spec, bad: bool) -> tuple[str, bool]:
    """(argument text, whether it parses as the option's type)."""
    if not bad:
        return _arg(draw(spec.valid())), True
    v = draw(st.one_of(spec.fault(), NOT_A_NUMBER))
    if isinstance(v, bool | list | dict) or isinstance(v, str):
        return (v if isinstance(v, str) else "abc"), False
    if isinstance(spec, Int) and isinstance(v, float):
        return _arg(v), False  # "2.5" is not an int for argparse
    return _arg(v), True


@st.composite
def case_command_lines(draw) -> tuple[list[str], set[str], str]:
    cmd = draw(st.sampled_from(["run", "run", "stability"]))
    argv, faults = [cmd], set()
    n_bad = draw(st.sampled_from([0, 0, 1, 1, 2]))
    options = draw(
        st.lists(st.sampled_from(sorted(CASE_OPTIONS)), unique=True, max_size=4)
    )
    bad = set(draw(st.permutations(options))[:n_bad]) if options else set()
    for opt in options:
        name, spec = CASE_OPTIONS[opt]
        text, parses = draw(_number_option(spec, opt in bad))
        argv += [opt, text]
        if opt in bad:
            faults.add(opt if not parses else name)
            faults.add(opt)
        elif cmd == "run" and name == "m_star" and float(text) == 0.0:
            faults.add("m_star")
    # N: 2-4, or the boundary 20, or bad
    if draw(st.integers(0, 5)) == 0:
        text, parses = draw(_number_option(FLAG["n_modes"], True))
        argv += ["--modes", text]
        faults.update({"--modes", "n_modes"})
    else:
        argv += ["--modes", str(draw(st.sampled_from([2, 3, 4, 4, 20])))]
    if draw(st.booleans()):
        argv.append("--linear")
    if draw(st.integers(0, 2)) == 0:  # --electrode
        form = draw(st.sampled_from(["ok", "ok", "order", "range", "text"]))
        if form == "ok":
            a = draw(st.floats(0.0, 0.9))
            argv += ["--electrode", f"{a!r},{draw(st.floats(a + 0.05, 1.0))!r}"]
        else:
            argv += [
                "--electrode",
                {
                    "order": "0.7,0.2",
                    "range": "0,1.5",
                    "text": draw(st.sampled_from(["a,b", "0.5", "1,2,3"])),
                }[form],
            ]
            faults.update({"--electrode", "s_minus", "s_plus"})
    if cmd == "run":
        kind = draw(st.sampled_from([None, "standard", "sshi", "sshi-rlc"]))
        if kind:
            argv += ["--circuit", kind]
        final = kind or "standard"
        for opt in draw(
            st.lists(st.sampled_from(sorted(CIRCUIT_OPTIONS)), unique=True, max_size=2)
        ):
            name, spec, kinds = CIRCUIT_OPTIONS[opt]
            bad_value = draw(st.integers(0, 3)) == 0
            text, parses = draw(_number_option(spec, bad_value))
            argv += [opt, text]
            if bad_value:
                faults.update({opt, name})
            elif final not in kinds:
                faults.add(opt)
        if draw(st.integers(0, 3)) == 0:
            argv += ["--trigger", draw(st.sampled_from(["pair", "tip", "voltage"]))]
            if final == "standard":
                faults.add("--trigger")
        if draw(st.booleans()):
            argv += ["--dt", _arg(draw(SOLVER["dt"].valid()))]
        if draw(st.integers(0, 5)) == 0:
            argv += [
                "--t-max",
                _arg(
                    draw(SOLVER["t_max"].fault().filter(lambda v: isinstance(v, float)))
                ),
            ]
            faults.update({"t_max", "--t-max"})
        else:
            argv += ["--t-max", _arg(draw(st.floats(0.5, 3.0)))]
    if draw(st.booleans()):
        argv.append("--json")
    return argv, faults, cmd


@SETTINGS
@given(line=case_command_lines())
def test_case_command_lines(line) -> None:
    """Generated ``run`` and ``stability`` command lines (no case file)."""
    argv, faults, cmd = line
    check(cmd, run_cli(argv), faults, argv)


# -- device files: convert and run --device --------------------------------------------
DEVICE = {
    "mu": 7e-3,
    "u_inf": 12.7,
    "length": 0.10,
    "width": 0.03,
    "bending_rigidity": 5.3e-5,
    "capacitance": 58e-9,
    "chi": 3.6e-7,
    "conductance": 1e-6,
    "inductance": 50e-3,
    "q_i": 1.9,
    "rho_fluid": 1.2,
    "c_d": 1.8,
}
REQUIRED = ("mu", "u_inf", "length", "width", "bending_rigidity", "capacitance", "chi")


def _device_faults(d: dict[str, Any]) -> set[str]:
    """What ``Device`` must refuse, in its order: SI values, then groups."""
    si = {k: v for k, v in d.items() if v is not None}
    bad = set()
    for k, v in si.items():
        ok = isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)
        if not ok or (k not in ("chi", "c_d") and v <= 0) or (k == "chi" and v < 0):
            bad.add(k)
        if k == "c_d" and ok and not 0 <= v <= 10:
            bad.add(k)
    if ("conductance" in si) == ("resistance" in si):
        bad |= {"conductance", "resistance"}
    if bad:
        return bad
    L, U, mu, B = si["length"], si["u_inf"], si["mu"], si["bending_rigidity"]
    C, W, rho, chi = si["capacitance"], si["width"], si.get("rho_fluid", 1.2), si["chi"]
    G = si["conductance"] if "conductance" in si else 1.0 / si["resistance"]
    groups = {
        "u_star": (L * U * math.sqrt(mu / B), 0.0 < L * U * math.sqrt(mu / B) <= 200.0),
        "m_star": (rho * W * L / mu, rho * W * L / mu <= 100.0),
        "h_star": (W / L, 0.0 < W / L <= 2.0),
        "alpha": (chi * math.sqrt(L / (B * C)), chi * math.sqrt(L / (B * C)) <= 10.0),
        "beta": (U * C / (L * G), 0.0 < U * C / (L * G) <= 1e6),
    }
    bad = {k for k, (_, ok) in groups.items() if not ok}
    if "q_i" in si and si["q_i"] > 1e4:
        bad.add("q_i")
    if "inductance" in si:
        g = L / (U * math.sqrt(si["inductance"] * C))
        if not (1.0 - 1e-12 <= g <= 1e5 * (1 + 1e-12)):
            bad.add("gamma")
    return bad


@st.composite
def device_documents(draw) -> tuple[dict[str, Any], set[str]]:
    d: dict[str, Any] = {}
    for k, v in DEVICE.items():
        if k in ("inductance", "q_i", "rho_fluid", "c_d") and draw(st.booleans()):
            continue
        spread = draw(st.sampled_from([0.0, 0.3, 3.0]))  # log10 of the spread
        d[k] = v * 10 ** draw(st.floats(-spread, spread)) if spread else v
    if draw(st.booleans()):  # resistance instead of conductance
        d["resistance"] = 1.0 / d.pop("conductance")
    faults: set[str] = set()
    kind = draw(
        st.sampled_from(
            ["none", "none", "value", "missing", "unknown", "both", "table"]
        )
    )
    if kind == "value":
        k = draw(st.sampled_from(sorted(d)))
        d[k] = draw(st.sampled_from([0.0, -1.0, math.nan, math.inf, "x", True, [1.0]]))
    elif kind == "missing":
        k = draw(st.sampled_from(REQUIRED))
        d.pop(k)
        faults.add(k)
    elif kind == "unknown":
        d["volts"] = 3.0
        faults.add("volts")
    elif kind == "both":
        d["conductance"], d["resistance"] = 1e-6, 1e6
    if kind == "table":
        return {"device": draw(st.sampled_from([3, "x", [1.0]]))}, {"device"}
    if not faults:
        faults = _device_faults(d)
    return {"device": d}, faults


@SETTINGS
@given(dev=device_documents(), json_out=st.booleans())
def test_device_files(files, dev, json_out) -> None:
    """``convert`` and ``run --device`` accept and refuse the same devices."""
    doc, faults = dev
    text = to_toml(doc)
    path = files.write(text)
    argv = ["convert", path] + (["--json"] if json_out else [])
    conv = run_cli(argv)
    check("convert", conv, faults, argv, text)
    if faults:  # the same refusal, word for word, from run --device
        argv = ["run", "--device", path, "--modes", "2", "--t-max", "1"]
        r = run_cli(argv)
        check("run", r, faults, argv, text)
        assert r.err.split("error: ", 1)[1] == conv.err.split("error: ", 1)[1]


# -- circuit command lines -------------------------------------------------------------
CIRCUIT_CMD: dict[str, tuple[str, Spec, tuple[str, ...] | None]] = {
    # option: (parameter, spec, circuits that read it or None for all)
    "--alpha": ("alpha", _LOAD["alpha"], None),
    "--u-star": ("u_star", Real(0.0, 1e4, low_open=True, fast=(0.1, 1e4)), None),
    "--ell": ("ell", Real(0.0, 1.0, low_open=True, fast=(0.01, 1.0)), None),
    "--q-i": ("q_i", _Q_I, ("sshi", "sshi-rlc")),
    "--gamma-lc": ("gamma", Real(1.0, 1e5, fast=(1.0, 1e4)), ("sshi-rlc",)),
    "--switch-delay": (
        "switch_delay",
        Real(0.0, 1e3, fast=(0.0, 0.1)),
        ("sshi", "sshi-rlc"),
    ),
    "--lockout": ("lockout", Real(0.0, 1e3, fast=(0.0, 0.1)), ("sshi", "sshi-rlc")),
    "--hysteresis": ("hysteresis", _SWITCH["hysteresis"], ("sshi", "sshi-rlc")),
}


@st.composite
def circuit_command_lines(draw) -> tuple[list[str], set[str]]:
    kind = draw(st.sampled_from(["standard", "sshi", "sshi-rlc"]))
    argv, faults = ["circuit", "--circuit", kind], set()
    n_bad = draw(st.sampled_from([0, 0, 1, 2]))
    beta_bad = n_bad and draw(st.booleans())
    text, _ = draw(
        _number_option(Real(0.0, 1e6, low_open=True, fast=(0.05, 50.0)), bool(beta_bad))
    )
    argv += ["--beta", text]
    if beta_bad:
        faults.update({"beta", "--beta"})
    omega = Real(0.0, 1e4, low_open=True, fast=(0.2, 20.0))
    theta0 = Real(0.0, 100.0, low_open=True, fast=(0.01, 100.0))
    for opt, spec in (("--omega", omega), ("--theta0", theta0)):
        bad = n_bad and draw(st.integers(0, 3)) == 0
        text, _ = draw(_number_option(spec, bool(bad)))
        argv += [opt, text]
        if bad:
            faults.update({opt, opt[2:]})
    for opt in draw(
        st.lists(st.sampled_from(sorted(CIRCUIT_CMD)), unique=True, max_size=3)
    ):
        name, spec, kinds = CIRCUIT_CMD[opt]
        bad = n_bad and draw(st.integers(0, 2)) == 0
        text, _ = draw(_number_option(spec, bool(bad)))
        argv += [opt, text]
        if bad:
            faults.update({opt, name})
        elif kinds is not None and kind not in kinds:
            faults.add(opt)
    if draw(st.integers(0, 3)) == 0:
        inv = draw(st.floats(0.05, 0.95))
        argv += ["--inversion", repr(inv)]
        if kind == "standard" or "--q-i" in argv:
            faults.add("--inversion")
    if draw(st.integers(0, 3)) == 0:
        argv += ["--trigger", draw(st.sampled_from(["pair", "tip", "voltage"]))]
        if kind == "standard":
            faults.add("--trigger")
    if draw(st.integers(0, 5)) == 0:  # an option of the other motion
        argv += ["--csv", "t.csv"]
        faults.add("--csv")
    if draw(st.booleans()):
        argv.append("--json")
    return argv, faults


@SETTINGS
@given(line=circuit_command_lines())
def test_circuit_command_lines(line) -> None:
    """Generated ``circuit`` command lines (sine motion)."""
    argv, faults = line
    check("circuit", run_cli(argv), faults, argv)
