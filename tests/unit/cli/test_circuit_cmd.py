"""``piezoflag circuit`` through its own register() (CIRCUITS.md §2 closed forms).

Tolerance 1e-6 relative on the power (the simulation reaches ~1e-15).
"""

from __future__ import annotations

import argparse
import json

import pytest

from piezoflag.circuits.sshi import inversion_from_q_i, p_sshi
from piezoflag.circuits.standard import p_standard
from piezoflag.cli import circuit_cmd


def _run(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str]:
    parser = argparse.ArgumentParser(prog="piezoflag")
    sub = parser.add_subparsers(dest="command")
    circuit_cmd.register(sub)
    args = parser.parse_args(argv)
    code = args.func(args)
    return code, capsys.readouterr().out


def test_sshi_json_matches_closed_form(capsys: pytest.CaptureFixture[str]) -> None:
    """CIRCUITS.md §2.2 at the Q_i = 1.9 optimum: p = 0.47927714."""
    code, out = _run(
        [
            "circuit",
            "--motion",
            "sine",
            "--omega",
            "2",
            "--theta0",
            "0.5",
            "--circuit",
            "sshi",
            "--q-i",
            "1.9",
            "--beta",
            "1.779167",
            "--json",
        ],
        capsys,
    )
    assert code == 0
    d = json.loads(out)
    exact = 0.25 * 2.0 * p_sshi(3.558334, inversion_from_q_i(1.9))
    assert d["power"] == pytest.approx(exact, rel=1e-6)
    assert d["closed_form_power"] == pytest.approx(exact, rel=1e-12)
    assert abs(d["relative_error"]) < 1e-6
    assert d["inversion"] == pytest.approx(0.437475, abs=5e-7)
    assert d["p_normalised"] == pytest.approx(0.47927714, abs=5e-9)
    assert d["switches_per_period"] == 2
    assert d["parameters"]["beta"] == 1.779167
    assert d["power_in"] == pytest.approx(d["power"] + d["switch_loss"], rel=1e-9)


def test_standard_scaling_json(capsys: pytest.CaptureFixture[str]) -> None:
    """MODEL.md (6.2): P = alpha^2 theta0^2 omega p(x)/(U*^2 ell)."""
    code, out = _run(
        [
            "circuit",
            "--omega",
            "3",
            "--theta0",
            "0.2",
            "--circuit",
            "standard",
            "--beta",
            "0.5",
            "--alpha",
            "0.1",
            "--u-star",
            "4",
            "--json",
        ],
        capsys,
    )
    d = json.loads(out)
    assert code == 0 and d["inversion"] is None
    assert d["power"] == pytest.approx(0.01 * 0.04 * 3 / 16 * p_standard(1.5), rel=1e-6)


def test_rlc_and_inversion_options(capsys: pytest.CaptureFixture[str]) -> None:
    """sshi-rlc has no closed form; --inversion overrides --q-i (CIRCUITS.md §2.4)."""
    _, out = _run(
        [
            "circuit",
            "--omega",
            "1",
            "--theta0",
            "1",
            "--circuit",
            "sshi-rlc",
            "--inversion",
            "0.437475353845194",
            "--gamma-lc",
            "50",
            "--beta",
            "3.558334",
            "--json",
        ],
        capsys,
    )
    d = json.loads(out)
    assert d["closed_form_power"] is None and d["relative_error"] is None
    assert d["power"] == pytest.approx(0.48404909, rel=1e-6)


def test_table_and_csv(tmp_path, capsys: pytest.CaptureFixture[str]) -> None:
    """The readable table, and a CSV motion (no closed form reported)."""
    code, out = _run(
        ["circuit", "--omega", "1", "--theta0", "1", "--beta", "1"], capsys
    )
    assert code == 0 and "harvested power P" in out and "relative error" in out
    f = tmp_path / "m.csv"
    f.write_text("t,theta\n" + "".join(f"{0.05 * k},{0.0}\n" for k in range(20)))
    with pytest.raises(ValueError, match="too short"):
        _run(["circuit", "--motion", "csv", "--csv", str(f), "--beta", "1"], capsys)
    with pytest.raises(ValueError, match="--csv"):
        _run(["circuit", "--motion", "csv", "--beta", "1"], capsys)
    with pytest.raises(ValueError, match="omega"):
        _run(["circuit", "--theta0", "1", "--beta", "1"], capsys)
