"""Optimum search: β_opt of the standard circuit against the weak-coupling law.

MODEL.md §6.4 (eq. 6.2): under weak coupling the harvested power, hence η, is
maximal at β_opt = 1/ω, with ω the flapping angular frequency of the cycle.
At the paper's α = 0.065 the coupling is weak (P_e/P_fluid ~ 1e-3), so the
coupled optimum must sit within a few percent of 1/ω at the optimum; we
allow 3 %. The η(β) curve is flat at its maximum (relative curvature ~ 1/4
in log β), so the search tolerance xtol = 1e-3 on log β resolves β_opt to
well under 1 %.
"""

from __future__ import annotations

import json

import pytest

from piezoflag.circuits.electrode import ElectrodePair
from piezoflag.circuits.standard import StandardCircuit
from piezoflag.cli import main
from piezoflag.params.flag import FlagParams
from piezoflag.params.options import SolverOptions
from piezoflag.sweeps.run import optimize

FLAG = FlagParams(u_star=14.5, m_star=0.67, h_star=0.3, n_modes=4)
PAIRS = (ElectrodePair(circuit=StandardCircuit(alpha=0.065, beta=1.0)),)
OPTS = SolverOptions(dt=0.02, t_max=300.0, saturation_tol=1e-5)


@pytest.mark.slow
def test_beta_opt_is_one_over_omega(tmp_path):
    store = tmp_path / "opt.zarr"
    r = optimize(
        (FLAG, PAIRS, OPTS), "beta", (0.1, 10.0), store=store, workers=2, progress=False
    )
    w = r.metrics["omega"]
    assert r.metrics["saturated"] and r.metrics["valid"]
    assert r.x_opt * w == pytest.approx(1.0, rel=0.03), (r.x_opt, 1 / w)
    assert r.eta_max == max(eta for _, eta in r.history)
    assert r.n_evaluations == len(r.history) > 3
    # cached in the store: a rerun computes nothing
    again = optimize(
        (FLAG, PAIRS, OPTS), "beta", (0.1, 10.0), store=store, workers=2, progress=False
    )
    assert again.cached and again.x_opt == r.x_opt and again.eta_max == r.eta_max


def test_optimize_other_parameter_and_cli(tmp_path, capsys):
    case = tmp_path / "c.toml"
    case.write_text("""
[flag]
n_modes = 4
[[pairs]]
alpha = 0.065
beta = 0.9
[solver]
dt = 0.02
t_max = 300.0
saturation_tol = 1e-4
""")
    code = main(
        [
            "optimize",
            str(case),
            "--over",
            "s_plus",
            "--bounds",
            "0.4",
            "1.0",
            "--seed-points",
            "4",
            "--xtol",
            "0.02",
            "--workers",
            "2",
            "--json",
        ]
    )
    assert code == 0
    out = json.loads(capsys.readouterr().out)
    assert out["parameter"] == "s_plus" and 0.4 <= out["x_opt"] <= 1.0
    assert out["eta_max"] > 0 and out["metrics"]["fluttering"]
    # bad input: one clear line
    assert main(["optimize", str(case), "--over", "alpha"]) == 2
    assert "bounds are required" in capsys.readouterr().err
    assert main(["optimize", str(case), "--over", "n_modes", "--bounds", "4", "6"]) == 2
    assert "not a continuous parameter" in capsys.readouterr().err
    assert main(["optimize", str(case), "--over", "beta", "--bounds", "2", "1"]) == 2
    assert "lo < hi" in capsys.readouterr().err
