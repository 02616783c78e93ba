"""The [sweep] description: axes, zip, dotted names, chains, clear errors.

Pure parsing and parameter plumbing (no integration), so every test is fast.
"""

from __future__ import annotations

import tomllib

import numpy as np
import pytest

from piezoflag.case.toml import parse_case
from piezoflag.sweeps.run import sweep
from piezoflag.sweeps.spec import apply_point, parse_sweep, validate_points

TWO_PAIRS = """
[[pairs]]
s_minus = 0.0
s_plus = 0.5
alpha = 0.1
beta = 1.0
[[pairs]]
s_minus = 0.5
s_plus = 1.0
circuit = "sshi"
alpha = 0.1
beta = 2.0
"""


def _case(text: str):
    return parse_case(tomllib.loads(text), "case.toml")


def test_list_linspace_logspace_endpoints():
    s = parse_sweep(
        {
            "u_star": [12, 14.5],
            "alpha": {"linspace": [0.0, 0.2, 3]},
            "beta": {"logspace": [0.1, 10, 5]},
        },
        n_pairs=1,
    )
    assert s.dim_names == ("u_star", "alpha", "beta")
    assert s.shape == (2, 3, 5)
    by = s.axis_map
    # logspace takes endpoints, not exponents
    assert by["beta"].values[0] == pytest.approx(0.1)
    assert by["beta"].values[-1] == pytest.approx(10.0)
    np.testing.assert_allclose(by["beta"].values, np.geomspace(0.1, 10, 5))
    assert by["alpha"].values == (0.0, 0.1, 0.2)
    assert by["beta"].target == ("pair", 0, "beta")
    assert by["u_star"].target == ("flag", "u_star")


def test_zip_list_and_subtable_share_one_dim():
    s = parse_sweep(
        {"beta": [1.0, 2.0], "q_i": [1.5, 1.9], "zip": ["beta", "q_i"]}, n_pairs=1
    )
    assert s.dims == (("beta", "q_i"),) and s.shape == (2,)
    t = tomllib.loads("""
[sweep]
u_star = [13.0, 14.5]
[sweep.zip]
beta = [1.0, 2.0, 3.0]
alpha = [0.1, 0.2, 0.3]
""")["sweep"]
    s2 = parse_sweep(t, n_pairs=1)
    assert s2.dims == (("u_star",), ("beta", "alpha"))
    assert s2.point((1, 2)) == {"u_star": 14.5, "beta": 3.0, "alpha": 0.3}


def test_dotted_pair_names_from_toml():
    case = _case(
        TWO_PAIRS
        + """
[sweep]
pairs.1.beta = [1.0, 4.0]
pairs.all.alpha = [0.05, 0.1]
flag.m_star = [0.5]
solver.dt = [0.02]
"""
    )
    s = parse_sweep(case.sweep, n_pairs=2)
    assert [a.name for a in s.axes] == [
        "pairs.1.beta",
        "pairs.all.alpha",
        "m_star",
        "solver.dt",
    ]
    f, p, o = apply_point(case.flag, case.pairs, case.solver, s, s.point((1, 0, 0, 0)))
    assert p[1].circuit.beta == 4.0 and p[0].circuit.beta == 1.0
    assert p[0].circuit.alpha == p[1].circuit.alpha == 0.05
    assert f.m_star == 0.5 and o.dt == 0.02


def test_circuit_kind_axis_keeps_common_fields():
    case = _case("""
[[pairs]]
circuit = "sshi-rlc"
alpha = 0.065
beta = 4.0
q_i = 1.9
gamma = 180.0
""")
    s = parse_sweep({"circuit": ["sshi", "sshi-rlc"], "beta": [1.0, 2.0]}, n_pairs=1)
    validate_points(case.flag, case.pairs, case.solver, s)
    _, p, _ = apply_point(case.flag, case.pairs, case.solver, s, s.point((0, 1)))
    assert p[0].circuit.kind == "sshi" and p[0].circuit.q_i == 1.9
    assert p[0].circuit.beta == 2.0


def test_chains_fixed_by_spec_along_last_dim():
    s = parse_sweep(
        {
            "u_star": [13.0, 14.5],
            "beta": list(np.linspace(0.5, 2, 7)),
            "chain_length": 3,
        },
        n_pairs=1,
    )
    chains = s.chains()
    assert [len(c) for c in chains] == [3, 3, 1, 3, 3, 1]
    assert chains[1] == [(0, 3), (0, 4), (0, 5)]
    assert s.chunk_shape == (1, 3)
    # n_modes along the chain changes the state size: no continuation
    s2 = parse_sweep({"n_modes": [4, 5]}, n_pairs=1)
    assert not s2.uses_continuation and s.uses_continuation


@pytest.mark.parametrize(
    ("table", "exc", "match"),
    [
        ({"bta": [1.0]}, ValueError, "unknown sweep parameter 'bta'"),
        ({"beta": []}, ValueError, "empty list"),
        ({"beta": "1.0"}, TypeError, "expected a list"),
        ({"beta": {"logspace": [0, 10, 5]}}, ValueError, "positive endpoints"),
        ({"beta": {"linspace": [1, 2]}}, ValueError, r"\[start, stop, n\]"),
        ({"beta": {"linspace": [1, 2, 2.5]}}, ValueError, "integer >= 1"),
        ({"beta": {"range": [1, 2, 3]}}, ValueError, "exactly one of"),
        ({"beta": [1.0, 1.0]}, ValueError, "repeated"),
        (
            {"beta": [1.0, 2.0], "alpha": [0.1], "zip": ["beta", "alpha"]},
            ValueError,
            "equal lengths",
        ),
        ({"beta": [1.0], "zip": ["beta", "gamma"]}, ValueError, "not swept"),
        ({"beta": [1.0], "chain_length": 0}, ValueError, "chain_length"),
        ({"beta": [1.0], "continuation": "yes"}, TypeError, "continuation"),
        ({"chain_length": 4}, ValueError, "no parameter to sweep"),
        ({"pairs.3.beta": [1.0]}, ValueError, "names pair '3'"),
    ],
)
def test_malformed_tables(table, exc, match):
    with pytest.raises(exc, match=match):
        parse_sweep(table, n_pairs=1)


def test_bare_name_ambiguous_with_two_pairs():
    with pytest.raises(ValueError, match=r"ambiguous with 2 electrode pairs.*pairs\.K"):
        parse_sweep({"beta": [1.0]}, n_pairs=2)


@pytest.mark.parametrize(
    ("axes", "exc", "match"),
    [
        ({"beta": [1.0, -0.5]}, ValueError, r"beta=-0\.5.*beta must be in \(0"),
        ({"beta": [1.0, "x"]}, TypeError, "beta must be a real number"),
        ({"n_modes": [4.5]}, TypeError, "n_modes must be an integer"),
        ({"q_i": [1.9]}, ValueError, "does not apply to a 'standard' circuit"),
        ({"s_minus": [0.2, 0.9], "s_plus": [0.5, 1.0]}, ValueError, "s_minus < s_plus"),
    ],
)
def test_bad_values_fail_before_any_run(paper_flag_tiny, std_pair, axes, exc, match):
    pairs = (std_pair,)
    with pytest.raises(exc, match=match):
        sweep((paper_flag_tiny, pairs), workers=1, progress=False, **axes)
