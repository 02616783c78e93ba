"""Compilation settings shared by every compiled kernel (stdlib and numba only).

``FASTMATH`` allows reassociation and FMA contraction only (no ``nnan``,
``ninf`` or ``arcp``): it lets the node reductions vectorise and changes
results at round-off level only. Every kernel that is inlined into the
right-hand side uses the same flags, so that the fused loops keep them.
"""

from __future__ import annotations

from typing import Any

from numba import njit

__all__ = ["FASTMATH", "jit", "jit_fast"]

FASTMATH = frozenset({"reassoc", "contract"})


def jit(func: Any) -> Any:
    """``numba.njit(cache=True)``."""
    return njit(cache=True)(func)


def jit_fast(func: Any) -> Any:
    """``numba.njit(cache=True, fastmath=FASTMATH)``, for the right-hand side."""
    return njit(cache=True, fastmath=set(FASTMATH))(func)
