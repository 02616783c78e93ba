"""The RK4 time loop compiled ahead of time: ``run`` without numba (docs/speed.md,
"Start-up").

:func:`build` hands the very Python function of the compiled loop
(:func:`piezoflag.integrate._compiled.loop.integrate`, with its callees) to
``numba.pycc``, for the argument types of
:func:`piezoflag.integrate.rk4.loop_arguments` and this machine's CPU (as the
JIT compiles), into an extension module in :func:`cache_dir`. It installs the
module only if its results equal the JIT's to the bit on the sample runs it
is given. :func:`loop_for` returns that module's loop when it is present,
fresh and built for the arguments' types, and ``None`` otherwise (the caller
then uses the JIT). Importing the module needs NumPy only.

Fresh means the same fingerprint: the package version, Python, NumPy, numba
and llvmlite, the CPU, and the bytes of every ``piezoflag`` module the loop
imports, transitively (found by reading their ``import`` statements, so that
a new callee module is covered once the file importing it changes).
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import importlib.machinery
import importlib.util
import json
import os
import platform
import sys
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from piezoflag._version import __version__

__all__ = [
    "AOT_DIR_ENV",
    "AOT_ENV",
    "ROOT_MODULE",
    "allowed",
    "arg_key",
    "build",
    "cache_dir",
    "fingerprint",
    "loop_for",
    "status",
]

#: The compiled loop's module and function.
ROOT_MODULE = "piezoflag.integrate._compiled.loop"
_EXPORT = "integrate"
#: Where the module is kept (default: ``$XDG_CACHE_HOME/piezoflag/aot``).
AOT_DIR_ENV = "PIEZOFLAG_AOT_DIR"
#: ``PIEZOFLAG_AOT=0`` in the environment: never use the module (JIT only).
AOT_ENV = "PIEZOFLAG_AOT"
_MANIFEST = "loop.json"


def cache_dir() -> Path:
    """The directory of the ahead-of-time module (``$PIEZOFLAG_AOT_DIR``, else
    ``$XDG_CACHE_HOME/piezoflag/aot``, else ``~/.cache/piezoflag/aot``)."""
    explicit = os.environ.get(AOT_DIR_ENV)
    if explicit:
        return Path(explicit)
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "piezoflag" / "aot"


def _module_file(name: str) -> Path | None:
    """The source file of module ``name`` (None: not a module, e.g. a name
    imported from one)."""
    module = sys.modules.get(name)
    origin = getattr(module, "__file__", None)
    if origin is None:
        try:
            spec = importlib.util.find_spec(name)
        except (ImportError, AttributeError, ValueError):
            spec = None
        origin = spec.origin if spec is not None else None
    return Path(origin) if origin and origin.endswith(".py") else None


def _imports(path: Path) -> set[str]:
    """The ``piezoflag`` modules a source file imports (``from a import b``
    gives ``a``, and ``a.b`` when that is a module)."""
    import ast  # build time only: a run reads the manifest's list

    names: set[str] = set()
    for node in ast.walk(ast.parse(path.read_bytes())):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module)
            names.update(f"{node.module}.{a.name}" for a in node.names)
        elif isinstance(node, ast.Import):
            names.update(a.name for a in node.names)
    return {n for n in names if n.split(".")[0] == "piezoflag"}


def _closure(root: str) -> list[str]:
    """``root`` and every ``piezoflag`` module it imports, transitively."""
    seen: set[str] = set()
    todo = [root]
    while todo:
        name = todo.pop()
        if name in seen:
            continue
        path = _module_file(name)
        if path is None:
            continue  # a name imported from a module, not a module
        seen.add(name)
        todo.extend(_imports(path) - seen)
    return sorted(seen)


def _cpu() -> str:
    """The CPU the module is compiled for (its model and instruction sets)."""
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            lines = [ln for ln in f if ln.startswith(("model name", "flags"))]
        return "".join(sorted(set(lines)))
    except OSError:
        return platform.processor()


def _library_tag(name: str) -> str:
    """The version file of an installed library, read without importing it."""
    spec = importlib.util.find_spec(name)
    if spec is None or spec.origin is None:
        return "absent"
    version_file = Path(spec.origin).with_name("_version.py")
    try:
        return hashlib.sha256(version_file.read_bytes()).hexdigest()
    except OSError:
        return "absent"


def fingerprint(modules: Sequence[str]) -> str:
    """The key of a module compiled from ``modules`` in this environment."""
    h = hashlib.sha256()
    parts = [
        __version__,
        sys.version,
        platform.machine(),
        np.__version__,
        _library_tag("numba"),
        _library_tag("llvmlite"),
        _cpu(),
    ]
    for part in parts:
        h.update(part.encode() + b"\0")
    for name in modules:
        path = _module_file(name)
        h.update(name.encode() + b"\0")
        h.update(path.read_bytes() if path is not None else b"(missing)")
    return h.hexdigest()


def arg_key(value: Any) -> Any:
    """A JSON-able key of the numba types of the loop's arguments: dtype,
    dimensions, layout (as numba's ``typeof``), writeability and alignment of
    every array, namedtuple names."""
    if isinstance(value, np.ndarray):
        layout = (
            "C"
            if value.flags.c_contiguous
            else "F"
            if value.flags.f_contiguous
            else "A"
        )
        return [
            value.dtype.str,
            value.ndim,
            layout,
            value.flags.writeable,
            value.flags.aligned,
        ]
    if isinstance(value, tuple):
        return [type(value).__name__, [arg_key(v) for v in value]]
    if value is None:  # the plain RK4 step's absent Lawson state
        return "none"
    if isinstance(value, bool | np.bool_):
        return "bool"
    if isinstance(value, int | np.integer):
        return "int64"
    if isinstance(value, float | np.floating):
        return "float64"
    raise TypeError(f"no ahead-of-time type for {type(value).__name__}")


def _read_manifest(directory: Path) -> dict[str, Any] | None:
    try:
        manifest: dict[str, Any] = json.loads(
            (directory / _MANIFEST).read_text(encoding="utf-8")
        )
    except (OSError, ValueError):
        return None
    return manifest


def status(directory: Path | None = None) -> tuple[str, dict[str, Any] | None]:
    """("fresh" | "missing" | "stale" | "disabled", the manifest)."""
    if os.environ.get(AOT_ENV) == "0":
        return "disabled", None
    where = directory if directory is not None else cache_dir()
    manifest = _read_manifest(where)
    if manifest is None or not (where / manifest.get("file", "")).is_file():
        return "missing", manifest
    if manifest.get("fingerprint") != fingerprint(manifest.get("modules", [])):
        return "stale", manifest
    return "fresh", manifest


def _import_extension(path: Path, name: str) -> Any:
    loader = importlib.machinery.ExtensionFileLoader(name, str(path))
    spec = importlib.util.spec_from_file_location(name, path, loader=loader)
    assert spec is not None
    module = importlib.util.module_from_spec(spec)
    loader.exec_module(module)
    return module


@functools.cache
def _load(directory: str) -> tuple[Callable[..., Any], Any] | None:
    """The fresh module's loop and its argument key, or None."""
    state, manifest = status(Path(directory))
    if state != "fresh" or manifest is None:
        return None
    try:
        module = _import_extension(Path(directory) / manifest["file"], manifest["name"])
    except (ImportError, OSError):
        return None
    return getattr(module, _EXPORT), manifest["arg_key"]


#: Whether runs may use the module now: only inside :func:`allowed`, which
#: the ``run`` command opens around its one run. The AOT loop equals a fresh
#: process's JIT to the bit, but the JIT's last digit can depend on what the
#: process called before (docs/speed.md §4), so a library session keeps the
#: JIT for every run and runs of different paths (threads, progress bars,
#: Dask, resumes) stay equal to the bit with a module installed.
_allowed = False


@contextlib.contextmanager
def allowed() -> Iterator[None]:
    """Let plain runs inside the block use a fresh module (``piezoflag run``).

    Scoped, not a process-wide switch: an in-process ``main(["run", ...])``
    (tests, notebooks) gives the flag back on exit, even on an error, so later
    library runs of the same process keep the JIT.
    """
    global _allowed
    before = _allowed
    _allowed = True
    try:
        yield
    finally:
        _allowed = before


def loop_for(args: tuple[Any, ...]) -> Callable[..., Any] | None:
    """The ahead-of-time loop for these arguments, or None (outside
    :func:`allowed`, absent, stale, disabled, or built for other argument
    types): then use the JIT."""
    if not _allowed or os.environ.get(AOT_ENV) == "0":
        return None
    loaded = _load(str(cache_dir()))
    if loaded is None:
        return None
    func, key = loaded
    return func if arg_key(args) == key else None


def _same(a: Any, b: Any) -> bool:
    """Equal to the bit (arrays by their bytes, tuples item by item)."""
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        a, b = np.asarray(a), np.asarray(b)
        return bool(
            a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()
        )
    if isinstance(a, tuple):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    return bool(np.asarray(a).tobytes() == np.asarray(b).tobytes())


def build(
    samples: Sequence[Callable[[], tuple[Any, ...]]],
    directory: Path | None = None,
) -> Path:
    """Compile the loop ahead of time and install it in ``directory``.

    Parameters
    ----------
    samples
        Factories of the loop's arguments (fresh buffers each call,
        :func:`piezoflag.integrate.rk4.loop_arguments`): the first gives the
        argument types; every one is run by the JIT and by the new module,
        whose results and buffers must agree to the bit.
    directory
        Default :func:`cache_dir`.

    Returns
    -------
    Path
        The installed extension module.

    Raises
    ------
    RuntimeError
        If the module differs from the JIT on a sample (nothing installed).
    """
    import shutil
    import tempfile
    import warnings

    # numba.typeof and numba.pycc carry no annotations
    typeof: Any = importlib.import_module("numba").typeof
    with warnings.catch_warnings():  # pending deprecation: still the only AOT
        warnings.simplefilter("ignore")
        pycc: Any = importlib.import_module("numba.pycc")

    from piezoflag._jit import compiled
    from piezoflag.integrate._compiled import loop

    where = directory if directory is not None else cache_dir()
    jit_loop = compiled(loop.integrate)
    first = samples[0]()
    argtypes = tuple(typeof(a) for a in first)
    jit_loop.compile(argtypes)
    signature = jit_loop.overloads[argtypes].signature
    modules = _closure(ROOT_MODULE)
    key = fingerprint(modules)
    name = f"_piezoflag_loop_{key[:16]}"
    with tempfile.TemporaryDirectory(prefix="piezoflag-aot-") as tmp:
        cc = pycc.CC(name)
        cc.output_dir = tmp
        cc.target_cpu = "host"  # the JIT's target: same instructions, same bits
        cc.export(_EXPORT, signature)(jit_loop.py_func)
        cc.compile()
        (built,) = Path(tmp).glob(f"{name}*")
        aot_loop = getattr(_import_extension(built, name), _EXPORT)
        for k, make in enumerate(samples):
            a, b = make(), make()
            ra, rb = jit_loop(*a), aot_loop(*b)
            if not (_same(ra, rb) and _same(a, b)):
                raise RuntimeError(
                    f"the ahead-of-time loop differs from the JIT on sample {k}: "
                    "not installed (the JIT stays in use)"
                )
        where.mkdir(parents=True, exist_ok=True)
        for old in where.glob("_piezoflag_loop_*"):
            old.unlink()
        target = where / built.name
        shutil.copy2(built, target)
    manifest = {
        "name": name,
        "file": target.name,
        "fingerprint": key,
        "modules": modules,
        "arg_key": arg_key(first),
        "signature": str(signature),
        "piezoflag": __version__,
    }
    staged = where / (_MANIFEST + ".tmp")
    staged.write_text(json.dumps(manifest, indent=1) + "\n", encoding="utf-8")
    os.replace(staged, where / _MANIFEST)
    _load.cache_clear()
    return target
