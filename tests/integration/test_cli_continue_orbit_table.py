"""``piezoflag continue CASE.toml`` reads the case's ``[orbit]`` table into the
Newton options of each orbit (docs/orbits.md §3.7; used by
``examples/period_doubling_u_star.toml`` to relax ``trivial_tol``): a bad
value there is a one-line error naming the file, the table and the field,
before any orbit is computed."""

from __future__ import annotations

CASE = """\
[flag]
u_star = 14.5
m_star = 0.67
h_star = 0.3
n_modes = 4

[[pairs]]
circuit = "standard"
alpha = 0.065
beta = 0.9

[orbit]
method = "shooting"
{line}

[continuation]
param = "u_star"
from = 14.5
to = 14.0
"""


def test_bad_orbit_table_is_one_line_error(cli, tmp_path) -> None:
    for line, word in (
        ("trivial_tol = 0.5", "trivial_tol"),
        ("tolerance = 1", "tolerance"),
    ):
        case = tmp_path / "c.toml"
        case.write_text(CASE.format(line=line))
        r = cli(["continue", case, "--store", tmp_path / "b.zarr", "--no-figure"])
        assert r.code == 2
        assert word in r.err and "[orbit]" in r.err and "c.toml" in r.err
        assert "Traceback" not in r.err and len(r.err.strip().splitlines()) == 1
        assert not (tmp_path / "b.zarr").exists()
