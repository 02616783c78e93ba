"""Case files (case/toml.py): malformed [flag]/[[pairs]] tables fail with one
clear message naming the table, key and constraint."""

from __future__ import annotations

import pytest

from piezoflag import parse_case


def test_malformed_case_tables() -> None:
    with pytest.raises(ValueError, match=r"\[flag\]: unknown key 'beta'"):
        parse_case({"flag": {"beta": 1.0}})
    with pytest.raises(ValueError, match="unknown table"):
        parse_case({"flags": {}})
    with pytest.raises(ValueError, match=r"circuit must be one of"):
        parse_case({"pairs": [{"circuit": "sshx", "alpha": 0.1, "beta": 1}]})
    with pytest.raises(ValueError, match=r"#1 \(circuit 'standard'\): beta must be"):
        parse_case({"pairs": [{"alpha": 0.1, "beta": -1}]})
