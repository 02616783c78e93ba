"""Cubic Hermite interpolation on a step and its root (event location).

Built from a signal's value and exact time derivative at both ends of the
step, it locates an event to O(h⁴) (an O(h) delay of a switch biases the
harvested power at first order, docs/model.md §6.3).
"""

from __future__ import annotations

from piezoflag._jit import jit

__all__ = ["hermite", "hermite_root"]


@jit
def hermite(
    h: float, f0: float, d0: float, f1: float, d1: float, tau: float
) -> tuple[float, float]:  # pragma: no cover - compiled
    """Cubic Hermite interpolant on [0, h] and its derivative at ``tau``."""
    s = tau / h
    h00 = (1 + 2 * s) * (1 - s) ** 2
    h10 = s * (1 - s) ** 2
    h01 = s * s * (3 - 2 * s)
    h11 = s * s * (s - 1)
    val = h00 * f0 + h10 * h * d0 + h01 * f1 + h11 * h * d1
    dh00 = 6 * s * s - 6 * s
    dh10 = 3 * s * s - 4 * s + 1
    dh01 = -6 * s * s + 6 * s
    dh11 = 3 * s * s - 2 * s
    der = (dh00 * f0 + dh10 * h * d0 + dh01 * f1 + dh11 * h * d1) / h
    return val, der


@jit
def hermite_root(
    h: float, f0: float, d0: float, f1: float, d1: float
) -> float:  # pragma: no cover - compiled
    """Root in [0, h] of the Hermite cubic, given f0·f1 < 0 (Illinois method)."""
    a = 0.0
    b = h
    fa = f0
    fb = f1
    for _ in range(60):
        c = b - fb * (b - a) / (fb - fa)
        if not (a < c < b):
            c = 0.5 * (a + b)
        fc, _d = hermite(h, f0, d0, f1, d1, c)
        if fc == 0.0:
            return c
        if (fc > 0) == (fb > 0):
            b = c
            fb = fc
            fa *= 0.5
        else:
            a = b
            fa = fb
            b = c
            fb = fc
        if abs(b - a) < 1e-15 * h:
            break
    return b
