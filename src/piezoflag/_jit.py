"""Compilation settings shared by every compiled kernel (stdlib and numba only).

``FASTMATH`` allows reassociation and FMA contraction only (no ``nnan``,
``ninf`` or ``arcp``): it lets the node reductions vectorise and changes
results at round-off level only. Every kernel that is inlined into the
right-hand side uses the same flags, so that the fused loops keep them.

numba is imported on the first call of a compiled kernel, not when a module
defining one is imported (docs/speed.md, "Start-up"): the decorators return a
:class:`LazyKernel`, and the first call turns every one of them into its
``numba.njit`` dispatcher (the same options, so the same machine code and the
same cache files) and rebinds the module globals that named the placeholders,
so that numba, compiling a caller, finds the callee's dispatcher. A process
that never calls a kernel from Python, e.g. ``piezoflag run`` on the
ahead-of-time compiled loop (:mod:`piezoflag.integrate._compiled.aot`), never
imports numba nor the SciPy BLAS bindings numba's start-up loads.
"""

from __future__ import annotations

import functools
import sys
import threading
from collections.abc import Callable
from typing import Any, TypeVar, cast

__all__ = [
    "FASTMATH",
    "LazyKernel",
    "compiled",
    "jit",
    "jit_fast",
    "jit_nogil",
    "numba_loaded",
]

FASTMATH = frozenset({"reassoc", "contract"})

# A numba dispatcher is called with the Python function's arguments and returns
# what it returns: typed as the function itself, so that callers stay checked.
_Func = TypeVar("_Func", bound=Callable[..., Any])

#: Every placeholder made before numba was imported, in definition order.
_PENDING: list[LazyKernel] = []
_LOCK = threading.Lock()
#: ``numba.njit`` once imported (None before).
_NJIT: list[Any] = []


class LazyKernel:
    """A compiled kernel before numba is imported: calls, attributes (and
    numba's ``typeof``, through ``_numba_type_``) go to its dispatcher, made
    on first use."""

    def __init__(self, func: Callable[..., Any], options: dict[str, Any]) -> None:
        functools.update_wrapper(self, func)
        self.py_func = func
        self.options = options
        self.dispatcher: Any = None

    def __call__(self, *args: Any, **kwargs: Any) -> Any:
        return compiled(self)(*args, **kwargs)

    def __getattr__(self, name: str) -> Any:
        # only reached for names the placeholder lacks (signatures, stats, ...)
        if name in ("py_func", "options", "dispatcher") or name.startswith("__"):
            raise AttributeError(name)
        return getattr(compiled(self), name)

    def __repr__(self) -> str:
        return f"<LazyKernel {self.py_func.__module__}.{self.py_func.__qualname__}>"


def numba_loaded() -> bool:
    """Whether the kernels have been handed to numba (numba imported)."""
    return bool(_NJIT)


def _materialize() -> None:
    """Import numba, make every pending dispatcher and rebind the globals of
    the loaded ``piezoflag`` modules that name a placeholder."""
    with _LOCK:
        if _NJIT:
            return
        from numba import njit

        for kernel in _PENDING:
            kernel.dispatcher = njit(**kernel.options)(kernel.py_func)
        _PENDING.clear()
        for name, module in list(sys.modules.items()):
            if module is None or name.split(".")[0] != "piezoflag":
                continue
            space = vars(module)
            for key, value in list(space.items()):
                if isinstance(value, LazyKernel):
                    space[key] = value.dispatcher
        _NJIT.append(njit)


def compiled(kernel: Any) -> Any:
    """The numba dispatcher of a kernel (a placeholder or a dispatcher)."""
    if isinstance(kernel, LazyKernel):
        if kernel.dispatcher is None:
            _materialize()
        return kernel.dispatcher
    return kernel


def _decorate(func: _Func, options: dict[str, Any]) -> _Func:
    with _LOCK:
        if not _NJIT:
            kernel = LazyKernel(func, options)
            _PENDING.append(kernel)
            return cast(_Func, kernel)
    return cast(_Func, _NJIT[0](**options)(func))


def jit(func: _Func) -> _Func:
    """``numba.njit(cache=True)``."""
    return _decorate(func, {"cache": True})


def jit_nogil(func: _Func) -> _Func:
    """``numba.njit(cache=True, nogil=True)``, for the top-level time loops,
    which :mod:`piezoflag.integrate.watch` may run in a worker thread (the same
    machine code: only the GIL is released for the call)."""
    return _decorate(func, {"cache": True, "nogil": True})


def jit_fast(func: _Func) -> _Func:
    """``numba.njit(cache=True, fastmath=FASTMATH)``, for the right-hand side."""
    return _decorate(func, {"cache": True, "fastmath": set(FASTMATH)})
