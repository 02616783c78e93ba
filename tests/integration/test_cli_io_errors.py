"""Real file-system failures end to end (issue #15 item 8): a tiny sweep
store, then outputs that cannot be written. Each is one line on stderr naming
the path, exit 2, no traceback; the errors are raised by the real libraries
(netCDF4, open(), the store's lock), not simulated."""

from __future__ import annotations

import contextlib
import io
import os
from pathlib import Path

import pytest

from piezoflag.cli import main

SWEEP = """\
[flag]
n_modes = 2
[solver]
dt = 0.02
t_max = 2.0
t_min = 0.0
[sweep]
beta = [0.5, 1.0]
"""


@pytest.fixture(scope="module")
def store(tmp_path_factory) -> Path:
    d = tmp_path_factory.mktemp("io")
    case = d / "sweep.toml"
    case.write_text(SWEEP)
    err = io.StringIO()
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(err):
        rc = main(
            [
                "sweep",
                str(case),
                "--store",
                str(d / "s.zarr"),
                "--workers",
                "1",
                "--quiet",
            ]
        )
    # the tiny case ends at t_max (not saturated): every point "failed", which
    # the sweep reports with exit 3; the store is complete all the same
    assert rc in (0, 3), err.getvalue()
    assert (d / "s.zarr").is_dir()
    return d / "s.zarr"


def _one_line(r, path: str) -> str:
    assert r.code == 2, (r.code, r.err)
    assert "Traceback" not in r.err
    lines = r.err.strip().splitlines()
    assert len(lines) == 1, r.err
    assert path in lines[0], lines[0]
    return lines[0]


def test_export_netcdf_into_a_folder(cli, store, tmp_path) -> None:
    line = _one_line(
        cli(["export", str(store), "--netcdf", str(tmp_path)]), str(tmp_path)
    )
    assert "is a folder, not a file; give a file name" in line


def test_export_csv_into_a_folder(cli, store, tmp_path) -> None:
    line = _one_line(cli(["export", str(store), "--csv", str(tmp_path)]), str(tmp_path))
    assert "is a folder, not a file; give a file name" in line


def test_export_under_a_file(cli, store, tmp_path) -> None:
    afile = tmp_path / "afile"
    afile.write_text("")
    out = str(afile / "x.csv")
    _one_line(cli(["export", str(store), "--csv", out]), str(afile))


def test_sweep_store_under_a_file(cli, tmp_path) -> None:
    """``--store afile/sub.zarr``: used to be a FileExistsError traceback."""
    case = tmp_path / "sweep.toml"
    case.write_text(SWEEP)
    afile = tmp_path / "afile"
    afile.write_text("")
    r = cli(
        [
            "sweep",
            str(case),
            "--store",
            str(afile / "sub.zarr"),
            "--workers",
            "1",
            "--quiet",
        ]
    )
    _one_line(r, str(afile))


@pytest.mark.skipif(
    not os.path.isdir("/sys"), reason="needs a folder nobody may create files in"
)
@pytest.mark.parametrize("opt", ["--csv", "--netcdf"])
def test_export_where_writing_is_denied(cli, store, opt) -> None:
    line = _one_line(cli(["export", str(store), opt, "/sys/x.out"]), "/sys/x.out")
    assert "permission denied" in line


@pytest.mark.skipif(not os.path.isdir("/sys"), reason="Linux /sys")
def test_sweep_store_where_writing_is_denied(cli, tmp_path) -> None:
    """A read-only parent folder of the store."""
    case = tmp_path / "sweep.toml"
    case.write_text(SWEEP)
    r = cli(["sweep", str(case), "--store", "/sys/x.zarr", "--workers", "1", "--quiet"])
    _one_line(r, "/sys/")
