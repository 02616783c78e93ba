"""``piezoflag figure circuits`` and the report's "Beyond the paper" section,
end to end on a tiny preset (N = 4, two α, three circuits, 3 load evaluations
per search), so that the dataset, the plot, the CLI and the findings table are
exercised in well under a minute. The numbers of such a coarse run are not
pinned: only their presence, finiteness and self-description are checked.
"""

from __future__ import annotations

import json
import math
import re

import pytest

from piezoflag.paper import beyond

pytestmark = pytest.mark.slow

xr = pytest.importorskip("xarray")
pytest.importorskip("matplotlib")

TINY = beyond.BeyondSettings(
    name="quick",
    n_modes=4,
    t_max=500.0,
    alphas=(0.065, 0.3),
    circuits=("standard", "sece", "rl-series"),
    beta_evals=3,
    rl_rounds=1,
    omega_evals=3,
    jobs=1,
)


@pytest.fixture(scope="module")
def tiny_dir(tmp_path_factory):
    mp = pytest.MonkeyPatch()
    mp.setattr(beyond, "BEYOND_QUICK", TINY)  # what --quick reads
    from piezoflag.cli import main

    out = tmp_path_factory.mktemp("circuits")
    try:
        assert main(["figure", "circuits", "--quick", "--out", str(out)]) == 0
        # --reuse: the report reads the figcircuits.nc just written
        argv = ["reproduce", "--quick", "--reuse", "--only", "circuits", "--out"]
        assert main([*argv, str(out)]) == 0
    finally:
        mp.undo()
    return out


def test_files_exist(tiny_dir):
    for ext in ("png", "pdf", "nc"):
        p = tiny_dir / f"figcircuits.{ext}"
        assert p.is_file() and p.stat().st_size > 0


def test_dataset_describes_itself(tiny_dir):
    with xr.open_dataset(tiny_dir / "figcircuits.nc") as ds:
        ds = ds.load()
    assert list(ds.circuit.values) == list(TINY.circuits)
    assert ds.sizes == {"circuit": 3, "alpha": 2, "electrode": 2}
    for name, var in ds.data_vars.items():
        assert "units" in var.attrs and var.attrs["long_name"], name
    res = json.loads(ds.attrs["resolution"])
    assert res["n_modes"] == 4 and res["beta_evals"] == 3
    assert ds.attrs["piezoflag_version"]
    assert json.loads(ds.attrs["parameters"])["trigger"] == "tip"
    eta = ds.efficiency.values
    assert (eta > 0).all() and (ds.pred_efficiency.values > 0).all()
    # SECE: one run; others spend at most their budget
    assert (ds.n_evaluations.sel(circuit="sece").values == 1).all()
    assert (ds.n_evaluations.sel(circuit="standard").values <= 3).all()
    assert not math.isnan(float(ds.omega_0.sel(circuit="rl-series")[0, 0]))
    assert sorted(ds["rank"].values[:, 0, 0].tolist()) == [1, 2, 3]


def test_report_section_has_numbers(tiny_dir):
    md = (tiny_dir / "report.md").read_text(encoding="utf-8")
    assert "## Beyond the paper" in md and "figcircuits.png" in md
    rows = [ln for ln in md.splitlines() if ln.startswith("| winner")]
    assert rows and all(re.search(r"eta = \d", r) for r in rows)
    assert (tiny_dir / "figcircuits.png").is_file()
    html = (tiny_dir / "report.html").read_text(encoding="utf-8")
    assert "Beyond the paper" in html and "data:image/png;base64" in html
