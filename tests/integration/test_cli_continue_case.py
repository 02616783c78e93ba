"""``piezoflag continue CASE.toml``: the case file's ``[continuation]`` table
drives the branch, the command line overrides it, and the bifurcation
diagram is drawn beside the store (issue #12 acceptance: "piezoflag continue
examples/<a U* continuation>.toml draws the bifurcation diagram")."""

from __future__ import annotations

import json

import numpy as np
import pytest

from piezoflag.sweeps.branch import read_branch

pytest.importorskip("matplotlib")

# The heavy flag without drag (examples/subcritical_u_star.toml, N = 4): its
# stable branch from just above U*_c = 8.968 turns at a fold of cycles at
# U* = 9.1155 (docs/orbits.md §5.2) within the first 4 arclength points.
CASE = """\
[flag]
u_star = 9.068
m_star = 1.5
h_star = 1.0
c_d = 0.0
n_modes = 4

[[pairs]]
circuit = "standard"
alpha = 0.0
beta = 1.0

[solver]
t_max = 2000.0

[continuation]
param = "u_star"
from = 9.068
to = 9.6
max_points = 4
store = "tiny.zarr"
"""


@pytest.mark.slow
def test_case_file_drives_continue_and_draws(cli, tmp_path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    case = tmp_path / "tiny.toml"
    case.write_text(CASE)
    r = cli(["continue", case, "--json"])
    assert r.code == 0, r.err
    d = json.loads(r.out)
    assert d["status"] == "max_points" and d["points"] == 4
    assert d["param"] == "u_star" and d["range"] == [9.068, 9.6]
    # the fold of cycles, located between the 3rd (stable) and 4th point
    folds = [b["value"] for b in d["bifurcations"] if b["kind"] == "fold"]
    assert len(folds) == 1 and folds[0] == pytest.approx(9.1155, abs=2e-3)
    # the store named by the table (relative to the current directory), the
    # figure beside it as <store stem>.png and .pdf
    assert d["store"] == "tiny.zarr"
    assert sorted(d["figure"]) == ["tiny.pdf", "tiny.png"]
    for name in ("tiny.png", "tiny.pdf"):
        assert (tmp_path / name).stat().st_size > 1000, name
    ds = read_branch(tmp_path / "tiny.zarr")
    assert ds["stable"].values.tolist() == [True, True, True, False]
    # the linear threshold of the case is stored with the branch and drawn
    uc = ds.attrs["linear_threshold"]
    assert uc == pytest.approx(8.9681, abs=1e-3)
    assert d["linear_threshold"] == pytest.approx(uc)
    from piezoflag.plot.bifurcation import branch_diagram

    fig = branch_diagram(ds)
    ax = fig.axes[0]
    assert {"-", "--", ":"} <= {ln.get_linestyle() for ln in ax.lines}
    assert "LP" in {t.get_text() for t in ax.texts}
    assert {t.get_text() for t in ax.get_legend().get_texts()} >= {
        "stable orbit",
        "unstable orbit",
        "LP: fold",
        f"linear threshold $U^*$ = {uc:.4g}",
    }
    assert ax.get_xlabel() == "$U^*$" and "amplitude" in ax.get_ylabel()
    # the command line over the table: more points, another figure file; the
    # branch resumes from its last stored point (the first points kept, the
    # last one re-solved as the resumed start, to Newton's tolerance)
    r = cli(["continue", case, "--max-points", "6", "--figure", "out/diagram.svg"])
    assert r.code == 0, r.err
    ds2 = read_branch(tmp_path / "tiny.zarr")
    assert ds2.sizes["point"] == 6 and not ds2["stable"].values[3:].any()
    a1, a2 = ds["amplitude"].values, ds2["amplitude"].values
    assert np.array_equal(a2[:3], a1[:3]) and a2[3] == pytest.approx(a1[3], rel=1e-8)
    assert list(ds2["bifurcation_kind"].values).count("fold") == 1
    assert ds2["bifurcation_point"].values.tolist() == [3]  # the point after it
    assert (tmp_path / "out" / "diagram.svg").stat().st_size > 1000
    # the same command again: the branch is complete, nothing is recomputed
    before = (tmp_path / "tiny.zarr").stat().st_mtime_ns
    r = cli(["continue", case, "--max-points", "6", "--no-figure", "--json"])
    assert r.code == 0, r.err
    assert json.loads(r.out)["figure"] == [] and json.loads(r.out)["points"] == 6
    assert (tmp_path / "tiny.zarr").stat().st_mtime_ns == before


@pytest.mark.parametrize(
    ("table", "needle"),
    [
        ('param = "u_star"\nfrom = 14.5\n', "missing to; give to = <number>"),
        ('param = "u_star"\nfrom = 14.5\nto = 14.5\n', "from and to must differ"),
        ('param = "u_star"\nfrom = 14.5\nto = 14\nmax_step = 2.0\n', "max_step <= 1"),
        ('param = "u_star"\nfrom = 14.5\nto = 14\nstride = 2\n', "unknown key"),
    ],
)
def test_bad_continuation_table(cli, tmp_path, table, needle) -> None:
    """One-line errors naming the file, the table and the key."""
    case = tmp_path / "bad.toml"
    case.write_text(f"[continuation]\n{table}")
    r = cli(["continue", case, "--store", tmp_path / "b.zarr"])
    assert r.code == 2
    assert needle in r.err and "bad.toml [continuation]" in r.err
