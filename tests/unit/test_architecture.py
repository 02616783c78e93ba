"""Architecture fitness tests (issue #9): layers, cycles, a light import, sizes.

* the import-linter layers contract of ``pyproject.toml`` is kept;
* no import cycle between modules of the package;
* ``import piezoflag`` and ``piezoflag run``/``stability`` never load xarray,
  zarr, dask, pandas or matplotlib (the heavy names resolve lazily);
* no module over 800 lines, no function over 150, no compiled function with
  more than 10 parameters.
"""

from __future__ import annotations

import ast
import json
import subprocess
import sys
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[2] / "src" / "piezoflag"
HEAVY = ("xarray", "zarr", "dask", "distributed", "pandas", "matplotlib")
MAX_MODULE, MAX_FUNCTION, MAX_JIT_ARGS = 800, 150, 10


def _loaded_after(code: str) -> list[str]:
    """Top-level package names of the heavy modules loaded after ``code``."""
    probe = (
        "import sys, json\n"
        f"{code}\n"
        "print(json.dumps(sorted({m.split('.')[0] for m in sys.modules}"
        f" & {set(HEAVY)!r})))"
    )
    out = subprocess.run(
        [sys.executable, "-c", probe], capture_output=True, text=True, check=True
    )
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_layers_contract_kept() -> None:
    """``lint-imports`` reports the layers contract as kept."""
    exe = Path(sys.executable).with_name("lint-imports")
    if not exe.exists():  # pragma: no cover - the dev extra installs it
        pytest.skip("import-linter not installed")
    res = subprocess.run([str(exe)], capture_output=True, text=True, cwd=SRC.parents[1])
    assert res.returncode == 0, res.stdout + res.stderr
    assert "1 kept, 0 broken" in res.stdout


def test_no_import_cycles() -> None:
    """The module graph of piezoflag has no cycle (grimp, import-linter's engine)."""
    grimp = pytest.importorskip("grimp")
    graph = grimp.build_graph("piezoflag")
    mods = sorted(graph.modules)
    for a in mods:
        for b in graph.find_modules_directly_imported_by(a):
            if b == a or not b.startswith("piezoflag"):
                continue
            # a imports b; b must not reach a
            chain = graph.find_shortest_chain(importer=b, imported=a)
            assert chain is None, f"import cycle: {a} -> {' -> '.join(chain)}"


def test_import_is_light() -> None:
    """``import piezoflag`` loads numpy, scipy and numba only."""
    assert _loaded_after("import piezoflag") == []


@pytest.mark.parametrize(
    "argv",
    [
        ["run", "--alpha", "0.065", "--beta", "0.9", "--json", "--modes", "4"],
        ["stability", "--json", "--modes", "4"],
    ],
)
def test_run_and_stability_stay_light(argv: list[str]) -> None:
    """``piezoflag run`` and ``stability`` never import the heavy libraries."""
    code = (
        "import contextlib, io\nfrom piezoflag.cli import main\n"
        "with contextlib.redirect_stdout(io.StringIO()):\n"
        "    try:\n"
        f"        main({argv!r})\n"
        "    except SystemExit:\n"
        "        pass\n"
    )
    assert _loaded_after(code) == []


def _functions(tree: ast.AST) -> list[ast.FunctionDef]:
    return [n for n in ast.walk(tree) if isinstance(n, ast.FunctionDef)]


def _is_compiled(fn: ast.FunctionDef) -> bool:
    for d in fn.decorator_list:
        name = d.func if isinstance(d, ast.Call) else d
        if isinstance(name, ast.Name) and name.id in ("jit", "jit_fast", "njit"):
            return True
    return False


def test_sizes() -> None:
    """Modules ≤ 800 lines, functions ≤ 150 lines, compiled functions ≤ 10 args."""
    problems = []
    for f in sorted(SRC.rglob("*.py")):
        text = f.read_text()
        rel = f.relative_to(SRC)
        if text.count("\n") > MAX_MODULE:
            problems.append(f"{rel}: {text.count(chr(10))} lines")
        for fn in _functions(ast.parse(text)):
            n = (fn.end_lineno or fn.lineno) - fn.lineno + 1
            if n > MAX_FUNCTION:
                problems.append(f"{rel}:{fn.name}: {n} lines")
            nargs = len(fn.args.args) + len(fn.args.kwonlyargs)
            if _is_compiled(fn) and nargs > MAX_JIT_ARGS:
                problems.append(f"{rel}:{fn.name}: compiled with {nargs} parameters")
    assert not problems, "\n".join(problems)
