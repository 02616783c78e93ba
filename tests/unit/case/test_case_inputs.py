"""Case files (case/toml.py), issue #15 items 10 and 11: nothing is silently
replaced or accepted, and every message names the file, the table, the key,
the value and what is expected, for wrong types in every place (a list where
a number goes, a number where a table or a list goes, strings, booleans,
nested tables)."""

from __future__ import annotations

import os
import re
from pathlib import Path

import pytest

from piezoflag import load_case, parse_case
from piezoflag.case.toml import Case, read_toml
from piezoflag.circuits.electrode import ElectrodePair, check_pairs_disjoint
from piezoflag.circuits.standard import StandardCircuit

AB = "alpha = 0.1\nbeta = 1.0\n"
C = StandardCircuit(alpha=0.1, beta=1.0)


def _load(tmp_path: Path, text: str) -> Case:
    f = tmp_path / "case.toml"
    f.write_text(text, encoding="utf-8")
    return load_case(f)


# -- item 10: pairs = [] and overlapping pairs ---------------------------------
def test_empty_pairs_is_refused_not_replaced(tmp_path) -> None:
    """``pairs = []`` used to become the default pair; it is refused with what
    to write instead."""
    with pytest.raises(ValueError) as e:
        _load(tmp_path, "pairs = []\n")
    msg = str(e.value)
    assert "case.toml: pairs = [] holds no electrode pair" in msg
    assert "leave pairs out" in msg and "alpha = 0" in msg
    with pytest.raises(ValueError, match="at least one electrode pair"):
        Case(pairs=())


@pytest.mark.parametrize(
    ("geometry", "common"),
    [
        (("", ""), "[0, 1]"),  # identical full-length pairs
        (("s_plus = 0.6\n", "s_minus = 0.4\n"), "[0.4, 0.6]"),
        (
            ("segments = [[0.0, 0.3, 1], [0.5, 0.8, -1]]\n", "s_minus = 0.7\n"),
            "[0.7, 0.8]",
        ),
    ],
    ids=["identical", "overlapping", "segment-overlap"],
)
def test_overlapping_pairs_are_refused(tmp_path, geometry, common) -> None:
    a, b = geometry
    text = f"[[pairs]]\n{AB}{a}[[pairs]]\n{AB}{b}"
    with pytest.raises(ValueError) as e:
        _load(tmp_path, text)
    msg = str(e.value)
    assert msg.startswith(f"{tmp_path / 'case.toml'}: pairs #1")
    assert f"overlap on s in {common}" in msg
    assert "allow_overlapping_pairs = true" in msg
    # the opt-in for stacked patch layers
    case = _load(tmp_path, "allow_overlapping_pairs = true\n" + text)
    assert case.allow_overlapping_pairs and len(case.pairs) == 2


def test_touching_pairs_are_fine() -> None:
    left = ElectrodePair(s_plus=0.5, circuit=C)
    right = ElectrodePair(s_minus=0.5, circuit=C)
    check_pairs_disjoint([left, right])
    assert len(Case(pairs=(left, right)).pairs) == 2


def test_opt_in_key_in_a_table_says_where_it_goes(tmp_path) -> None:
    with pytest.raises(ValueError, match=r"\[flag\]: allow_overlapping_pairs is a top"):
        _load(tmp_path, "[flag]\nallow_overlapping_pairs = true\n")
    with pytest.raises(TypeError, match="allow_overlapping_pairs must be True or F"):
        _load(tmp_path, "allow_overlapping_pairs = 1\n")


# -- item 11: wrong types in every place -----------------------------------------
WRONG_TYPES = [
    # (TOML text, substrings of the message besides the file name)
    ("flag = 3\n", ["flag must be a table [flag]", "got flag=3 of type int"]),
    ("[[flag]]\nu_star = 3\n", ["flag must be a table [flag]", "of type list"]),
    ("solver = [1]\n", ["solver must be a table [solver]", "got solver=[1]"]),
    ("sweep = 'beta'\n", ["sweep must be a table [sweep]", "of type str"]),
    ("meta = 3\n", ["meta must be a table [meta]", "got meta=3"]),
    ("pairs = 3\n", ["pairs must be an array of tables", "got pairs=3 of type int"]),
    ("pairs = [3]\n", ["[[pairs]] #1 must be a table", "got 3 of type int"]),
    ("pairs = [[1, 2]]\n", ["[[pairs]] #1 must be a table", "of type list"]),
    (
        "[[pairs]]\ncircuit = ['sshi']\n",
        ["circuit must be one of 'standard'", "got circuit=['sshi'] of type list"],
    ),
    ("[[pairs]]\ncircuit = {}\n", ["circuit must be one of", "of type dict"]),
    ("[[pairs]]\ncircuit = true\n", ["circuit must be one of", "of type bool"]),
    (
        f"[[pairs]]\n{AB}segments = 3\n",
        ["segments must be a list of (s0, s1, sign)", "got segments=3 of type int"],
    ),
    (f"[[pairs]]\n{AB}segments = [3]\n", ["segments[0] must be (s0, s1, sign)"]),
    (f"[[pairs]]\n{AB}segments = 'ab'\n", ["segments must be a list", "of type str"]),
    (
        f"[[pairs]]\n{AB}segments = [{{a = 1}}]\n",
        ["segments[0] must be (s0, s1, sign)", "{'a': 1}"],
    ),
    (
        f"[[pairs]]\n{AB}segments = [[0, 0.5, 'a']]\n",
        ["segments[0].sign must be a real number", "'a' of type str"],
    ),
    (f"[[pairs]]\n{AB}s_minus = [0]\n", ["s_minus must be a real number", "[0]"]),
    (f"[[pairs]]\n{AB}s_plus = true\n", ["s_plus must be a real number", "bool"]),
    ("[[pairs]]\nalpha = [0.1]\nbeta = 1\n", ["alpha must be a real number", "list"]),
    ("[[pairs]]\nalpha = 0.1\nbeta = {a = 1}\n", ["beta must be a real number"]),
    ("[[pairs]]\n", ["missing key(s) alpha, beta", "alpha = <number>"]),
    (
        f"[[pairs]]\n{AB}q_i = 2\n",
        ["unknown key 'q_i'", "circuit, s_minus, s_plus, segments"],
    ),
    (
        f"[[pairs]]\ncircuit = 'sshi'\n{AB}trigger = [1]\n",
        ["trigger must be one of 'pair', 'tip', 'voltage'", "[1] of type list"],
    ),
    (
        f"[[pairs]]\ncircuit = 'sshi-rlc'\n{AB}substeps = 6.5\n",
        ["substeps must be an integer", "6.5 of type float"],
    ),
    ("[flag]\nu_star = [14.5]\n", ["[flag]: u_star must be a real number", "list"]),
    ("[flag]\nu_star = '14.5'\n", ["u_star must be a real number", "'14.5' of type"]),
    ("[flag]\nm_star = true\n", ["m_star must be a real number", "bool"]),
    ("[flag]\nh_star = {x = 1}\n", ["h_star must be a real number", "dict"]),
    ("[flag]\nn_modes = 4.0\n", ["n_modes must be an integer in [1, 20]", "float"]),
    ("[flag]\nn_modes = [4]\n", ["n_modes must be an integer", "[4] of type list"]),
    ("[flag]\nnonlinear = 'yes'\n", ["nonlinear must be True or False", "'yes'"]),
    ("[flag]\ncoupling = 1\n", ["coupling must be one of 'cubic'", "of type int"]),
    ("[flag]\nbeta = 1\n", ["[flag]: unknown key 'beta'", "valid keys are basis, c_d"]),
    ("[solver]\nt_max = 'long'\n", ["[solver]: t_max must be a real number"]),
    ("[solver]\ndt = [0.01]\n", ["[solver]: dt must be a real number", "list"]),
    ("[solver]\nbackend = {a = 1}\n", ["backend must be one of 'numba'", "dict"]),
    ("[solver]\nrecord_stride = true\n", ["record_stride must be an integer"]),
    ("[solver]\nt_max = 10.0\nt_min = 20.0\n", ["t_min must be in [0, 10]"]),
    ("foo = 1\n", ["unknown key 'foo'", "tables are continuation, flag, meta, orbit"]),
    ("[foo]\n", ["unknown table [foo]", "valid tables are continuation, flag"]),
]


@pytest.mark.parametrize(("text", "needles"), WRONG_TYPES)
def test_wrong_types_name_file_key_value(tmp_path, text, needles) -> None:
    with pytest.raises((ValueError, TypeError)) as e:
        _load(tmp_path, text)
    msg = str(e.value)
    assert msg.startswith(str(tmp_path / "case.toml")), msg
    assert "\n" not in msg
    for n in needles:
        assert n in msg, msg
    for cryptic in ("is not iterable", "unhashable", "__init__()", "sequence element"):
        assert cryptic not in msg


def test_parse_case_needs_a_table() -> None:
    with pytest.raises(TypeError, match="a case must be a table"):
        parse_case([1, 2], "x.toml")  # type: ignore[arg-type]


# -- item 11: the file itself ----------------------------------------------------
def test_a_folder_is_not_reported_missing(tmp_path) -> None:
    with pytest.raises(IsADirectoryError) as e:
        read_toml(tmp_path, "case")
    assert f"case file {str(tmp_path)!r} is a folder, not a file" in str(e.value)
    assert "does not exist" not in str(e.value)


def test_missing_file_and_missing_folder(tmp_path) -> None:
    with pytest.raises(FileNotFoundError, match=r"case file .* does not exist; check"):
        read_toml(tmp_path / "x.toml")
    with pytest.raises(FileNotFoundError, match=r"its folder .*nodir.* does not exist"):
        read_toml(tmp_path / "nodir" / "x.toml")


def test_decode_error_names_the_file(tmp_path) -> None:
    f = tmp_path / "latin1.toml"
    f.write_bytes("[flag]\n# café\n".encode("latin-1"))
    with pytest.raises(ValueError) as e:
        load_case(f)
    msg = str(e.value)
    assert msg.startswith(f"{f}: not UTF-8 text (byte 0xe9 on line 2, at offset 12)")
    assert "re-save it as UTF-8" in msg


def test_byte_order_mark_is_accepted(tmp_path) -> None:
    f = tmp_path / "bom.toml"
    f.write_bytes("\ufeff[flag]\nu_star = 12.0\n".encode())
    assert load_case(f).flag.u_star == 12.0


def test_unreadable_file_names_the_file(tmp_path, monkeypatch) -> None:
    f = tmp_path / "secret.toml"
    f.write_text("[flag]\n")

    def denied(self):
        raise PermissionError(13, "Permission denied", str(self))

    monkeypatch.setattr(Path, "read_bytes", denied)
    with pytest.raises(PermissionError) as e:
        load_case(f)
    assert str(e.value) == (
        f"cannot read case file {str(f)!r}: Permission denied; check that the file "
        "is readable by you."
    )


@pytest.mark.skipif(
    not hasattr(os, "geteuid") or os.geteuid() == 0, reason="root reads any file"
)
def test_unreadable_file_for_real(tmp_path) -> None:  # pragma: no cover - non-root
    f = tmp_path / "secret.toml"
    f.write_text("[flag]\n")
    f.chmod(0)
    with pytest.raises(PermissionError, match="cannot read case file"):
        load_case(f)


@pytest.mark.parametrize(
    ("geometry", "needle"),
    [
        ("s_minus = 0.0\ns_plus = 5e-324\n", "s_plus - s_minus >= 1e-09"),
        ("segments = [[0.5, 0.5000000000001, 1]]\n", "s1 - s0 >= 1e-09"),
    ],
)
def test_electrode_too_short_to_couple(tmp_path, geometry, needle) -> None:
    """A subnormal electrode length made α/(U* ℓ) overflow: the run failed with
    'Array must not contain infs or NaNs'."""
    with pytest.raises(ValueError, match=re.escape(needle)):
        _load(tmp_path, f"[[pairs]]\n{AB}{geometry}")
