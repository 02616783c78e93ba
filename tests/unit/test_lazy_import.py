"""A fast start (issue #13, item 4): what ``import piezoflag`` and ``run`` load.

* ``import piezoflag`` loads none of the heavy libraries, nor the SciPy
  submodules that only some commands need (``scipy.optimize``, ``integrate``,
  ``interpolate``): the sweep, store, figure and optimisation names resolve
  on first use (PEP 562 ``__getattr__``); nor numba, nor SciPy at all: the
  compiled kernels hand themselves to numba on their first call
  (:mod:`piezoflag._jit`), and numba's start-up is what loads
  ``scipy.linalg`` (the run on the ahead-of-time loop, which never calls
  numba, is checked in ``tests/unit/integrate/test_aot.py``);
* ``piezoflag run`` imports the module of its own subcommand only (the parser
  of :func:`piezoflag.cli.build_parser` given the ``argv``), and building its
  flag system and its kernel model loads no SciPy and no numba either (the
  clamped-free roots are found without ``scipy.optimize``);
* that parser is the full parser restricted to the subcommand: for every
  subcommand, the same help text (so the same options, defaults and
  hidden aliases).

No timing is asserted here (``benchmarks/startup.py`` measures it).
"""

from __future__ import annotations

import json
import subprocess
import sys
from typing import Any

import pytest

import piezoflag
from piezoflag.cli import build_parser, command_index, subcommands

#: Modules the start of ``piezoflag run`` must not load.
HEAVY = (
    "xarray",
    "zarr",
    "dask",
    "distributed",
    "pandas",
    "matplotlib",
    "rich",
    "h5netcdf",
    "netCDF4",
    "scipy.optimize",
    "scipy.integrate",
    "scipy.interpolate",
    "scipy.linalg",
    "numba",
    "llvmlite",
)

_PROBE = f"""
import json, sys
HEAVY = {HEAVY!r}
def heavy():
    return sorted(m for m in HEAVY if m in sys.modules)
import piezoflag
after_import = heavy()
from piezoflag.cli import build_parser
from piezoflag.cli._common import case_from_args
from piezoflag.model.registry import build_system
argv = ["run", "--json", "--n-modes", "4"]
args = build_parser(argv).parse_args(argv)
case = case_from_args(args)
build_system(case.flag, case.pairs).kernel_model()
commands = sorted(
    m for m in sys.modules if m.startswith("piezoflag.cli.") and m.endswith("_cmd")
)
print(json.dumps({{"import": after_import, "run": heavy(), "commands": commands}}))
"""


@pytest.fixture(scope="module")
def loaded() -> dict[str, Any]:
    """What a fresh interpreter loaded (one subprocess for the module's tests)."""
    out = subprocess.run(
        [sys.executable, "-c", _PROBE], capture_output=True, text=True, check=True
    )
    result: dict[str, Any] = json.loads(out.stdout.strip().splitlines()[-1])
    return result


def test_import_loads_no_heavy_module(loaded: dict[str, Any]) -> None:
    """``import piezoflag``: numpy only of the heavy libraries (no numba, no
    SciPy submodule)."""
    assert loaded["import"] == []


def test_run_imports_its_command_only(loaded: dict[str, Any]) -> None:
    """``piezoflag run``: its parser, case and flag system, no other command."""
    assert loaded["commands"] == ["piezoflag.cli.run_cmd"]
    assert loaded["run"] == []


def test_lazy_names_resolve() -> None:
    """Every name of ``__all__`` resolves and ``dir()`` lists exactly them."""
    assert sorted(dir(piezoflag)) == sorted(piezoflag.__all__)
    for name in piezoflag.__all__:  # the lazy ones import their module here
        assert getattr(piezoflag, name) is not None, name
    with pytest.raises(AttributeError, match="no attribute 'not_a_name'"):
        _ = piezoflag.not_a_name  # type: ignore[attr-defined]


def test_one_command_parser_is_the_full_one() -> None:
    """``build_parser(argv)`` registers the module of ``argv[0]`` only, and its
    subcommands' help is the full parser's, word for word."""
    full = subcommands(build_parser())
    index = command_index()
    assert set(index) == set(full)
    for name, module in index.items():
        only = subcommands(build_parser([name, "--help"]))
        assert name in only
        # the module registers these names; command_index maps them all to it
        assert {index[n] for n in only} == {module}
        assert only[name].format_help() == full[name].format_help(), name
    # help, a version request or an unknown command: the full parser
    for argv in (["--help"], ["--version"], ["no-such-command"], []):
        assert set(subcommands(build_parser(argv))) == set(full)


def test_kernels_become_their_dispatchers() -> None:
    """A compiled kernel called from Python gives its result (cubic Hermite of
    f(t) = t at the midpoint: value 0.5, slope 1, exact in binary), and then
    its module names the numba dispatcher itself (:mod:`piezoflag._jit`)."""
    from numba.core.dispatcher import Dispatcher

    from piezoflag._jit import compiled, numba_loaded
    from piezoflag.integrate._compiled import hermite as mod

    assert mod.hermite(1.0, 0.0, 1.0, 1.0, 1.0, 0.5) == (0.5, 1.0)
    assert numba_loaded()
    assert isinstance(mod.hermite, Dispatcher)
    assert compiled(mod.hermite) is mod.hermite
