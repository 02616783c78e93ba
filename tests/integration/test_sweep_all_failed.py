"""A sweep whose points all failed exits non-zero and reports no "best
efficiency" (issue #15, item 10); otherwise the best is taken among valid,
fluttering points only."""

from __future__ import annotations

from pathlib import Path

CASE = """
[flag]
u_star = 60.0
m_star = 0.67
h_star = 0.3
n_modes = 4

[[pairs]]
circuit = "standard"
alpha = 0.065
beta = 0.9

[solver]
dt = 0.02
t_max = 40.0
t_min = 1.0

[sweep]
beta = [0.5, 1.0]
"""


def test_all_failed_sweep_exits_3_without_a_best(cli, tmp_path: Path) -> None:
    """U* = 60 blows up at every point: exit 3, one error line, no best η."""
    case = tmp_path / "case.toml"
    case.write_text(CASE)
    res = cli(["sweep", str(case), "--store", str(tmp_path / "s.zarr"), "--quiet"])
    assert res.code == 3, (res.out, res.err)
    assert "best efficiency" not in res.out
    assert "all 2 points failed" in res.err
    assert len(res.err.strip().splitlines()) == 1
