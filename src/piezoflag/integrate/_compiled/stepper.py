"""The classical fourth-order Runge–Kutta step on the compiled right-hand side."""

from __future__ import annotations

from collections import namedtuple
from typing import Any

from piezoflag._jit import jit
from piezoflag.model.rhs import deriv

__all__ = ["Scratch", "rk4_step"]

#: Stage buffers of the RK4 step: k2, k3, k4, the stage state and the stage
#: auxiliary outputs (unused), plus the right-hand side's scratch array.
Scratch = namedtuple("Scratch", "k2 k3 k4 xt aux work")


@jit
def rk4_step(
    x: Any, k1: Any, h: float, mode: Any, out: Any, model: Any, scratch: Any
) -> bool:  # pragma: no cover - compiled
    """``out`` = x advanced by h, given k1 = f(x); False on a singular mass matrix."""
    n = x.size
    k2, k3, k4, xt, aux, work = (
        scratch.k2,
        scratch.k3,
        scratch.k4,
        scratch.xt,
        scratch.aux,
        scratch.work,
    )
    for i in range(n):
        xt[i] = x[i] + 0.5 * h * k1[i]
    if not deriv(xt, mode, k2, aux, model, work):
        return False
    for i in range(n):
        xt[i] = x[i] + 0.5 * h * k2[i]
    if not deriv(xt, mode, k3, aux, model, work):
        return False
    for i in range(n):
        xt[i] = x[i] + h * k3[i]
    if not deriv(xt, mode, k4, aux, model, work):
        return False
    for i in range(n):
        out[i] = x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
    return True
