"""The core subcommands, run as a user would (in-process through main())."""

from __future__ import annotations

import json

import pytest

from piezoflag.cli import main


def _json(capsys, argv):
    rc = main(argv)
    out = capsys.readouterr().out
    return rc, json.loads(out)


def test_stability_paper_point(capsys) -> None:
    """Acceptance (issue 2): the threshold at M* = 0.67, H* = 0.3 is below 14.5."""
    rc, d = _json(
        capsys, ["stability", "--m-star", "0.67", "--h-star", "0.3", "--json"]
    )
    assert rc == 0
    assert 12.0 < d["u_star_c"] < 14.5
    assert d["omega_c"] > 0


def test_stability_eigenvalue(capsys) -> None:
    rc, d = _json(capsys, ["stability", "--u-star", "14.5", "--modes", "6", "--json"])
    assert rc == 0 and d["growth_rate"] > 0


def test_run_json_small(capsys) -> None:
    rc, d = _json(
        capsys, ["run", "--alpha", "0.065", "--beta", "0.9", "--modes", "6", "--json"]
    )
    assert rc == 0
    for key in (
        "amplitude",
        "frequency",
        "power",
        "efficiency",
        "saturated",
        "valid",
        "blew_up",
        "parameters",
        "switch_loss",
        "switches_per_period",
        "inversion",
    ):
        assert key in d
    assert d["saturated"] and d["valid"] and not d["blew_up"]
    assert d["parameters"]["pairs"][0]["beta"] == 0.9


def test_run_sshi_json(capsys) -> None:
    """Acceptance (issue 3): an SSHI run saturates with two switches per period."""
    rc, d = _json(
        capsys,
        [
            "run",
            "--circuit",
            "sshi",
            "--q-i",
            "1.9",
            "--alpha",
            "0.065",
            "--beta",
            "3",
            "--modes",
            "6",
            "--json",
        ],
    )
    assert rc == 0 and d["saturated"]
    assert d["switches_per_period"] == [2.0]
    assert d["inversion"][0] == pytest.approx(0.437475, abs=1e-6)
    assert d["switch_loss"] > 0


def test_run_table(capsys) -> None:
    assert main(["run", "--modes", "4", "--t-max", "200"]) in (0, 1)
    assert "amplitude" in capsys.readouterr().out


def test_convert(capsys, tmp_path) -> None:
    f = tmp_path / "dev.toml"
    f.write_text(
        "[device]\nmu = 7e-3\nu_inf = 12.7\nlength = 0.1\nwidth = 0.03\n"
        "bending_rigidity = 5.3e-5\ncapacitance = 58e-9\nchi = 3.6e-7\n"
        "conductance = 1e-6\ninductance = 50e-3\nq_i = 1.9\n"
    )
    rc, d = _json(capsys, ["convert", str(f), "--json"])
    assert rc == 0
    assert d["nondimensional"]["alpha"] == pytest.approx(0.0649, abs=1e-4)


@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (["run", "--beta", "-1"], "beta must be in (0, 1e+06] (got beta=-1.0)"),
        (["run", "--electrode", "0,1.5"], "s_plus must be in [0, 1] (got s_plus=1.5)"),
        (["run", "--electrode", "a,b"], "--electrode must be two numbers"),
        (["run", "--u-star", "nan"], "u_star must be finite"),
        (["run", "--gamma-lc", "100"], "--gamma-lc needs --circuit sshi-rlc"),
        (["run", "nonexistent.toml"], "does not exist"),
    ],
)
def test_bad_input_is_one_clear_line(capsys, argv, needle) -> None:
    rc = main(argv)
    err = capsys.readouterr().err
    assert rc == 2
    assert needle in err
    assert "Traceback" not in err


def test_malformed_case_file(capsys, tmp_path) -> None:
    f = tmp_path / "bad.toml"
    f.write_text("[flag\nu_star = 3")
    assert main(["run", str(f)]) == 2
    assert "malformed TOML" in capsys.readouterr().err
    f.write_text("[flag]\nu_star = 'fast'\n")
    assert main(["run", str(f)]) == 2
    assert "u_star must be a real number" in capsys.readouterr().err


def test_run_device_gives_si_results(capsys) -> None:
    """`run --device` maps Table 2 to groups and answers in mW, Hz, Ω, H."""
    rc, d = _json(
        capsys,
        [
            "run",
            "--device",
            "examples/table2_device.toml",
            "--circuit",
            "sshi-rlc",
            "--modes",
            "6",
            "--json",
        ],
    )
    assert rc == 0
    si, p = d["si"], d["parameters"]
    assert p["u_star"] == pytest.approx(14.595, abs=1e-3)
    assert p["pairs"][0]["gamma"] == pytest.approx(146.2, abs=0.1)
    assert si["resistance_ohm"] == pytest.approx(1e6, rel=1e-12)
    assert si["inductance_h"] == pytest.approx(0.05, rel=1e-12)
    # P = μU∞³ P̃ (MODEL.md §2.3), f = (U∞/L) f̃
    assert si["power_mw"] == pytest.approx(d["power"] * 7e-3 * 12.7**3 * 1e3, rel=1e-12)
    assert si["frequency_hz"] == pytest.approx(d["frequency"] * 127.0, rel=1e-12)
    assert si["voltage_peak_v"] > 0
    rc = main(["run", "--device", "examples/table2_device.toml", "--beta", "2"])
    assert rc == 2
