"""Bending of the inextensible plate (docs/model.md §2.4, (4.8)).

Linear part Λ⁴q/U*² and the cubic part of the O(y³) elastic force,
∫(φ_i'' y'' y'² + φ_i' y' y''²)/U*², as node coefficients of φ_i'' and φ_i'.
The compiled kernels are inlined into the right-hand side
(:mod:`piezoflag.model.rhs`); the NumPy versions serve the reference path.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from piezoflag._jit import jit_fast

__all__ = ["cubic_node", "cubic_numpy", "linear", "linear_numpy"]

FloatArray = NDArray[np.float64]


@jit_fast
def linear(inv_u2: float, lam4_i: float, q_i: float) -> float:  # pragma: no cover
    """Λ_i⁴ q_i / U*² (docs/model.md (4.8))."""
    return inv_u2 * lam4_i * q_i


@jit_fast
def cubic_node(
    inv_u2: float, w_m: float, yp: float, ypp: float
) -> tuple[float, float]:  # pragma: no cover - compiled
    """Node weights of φ_i'' and φ_i' in the cubic bending force ((4.8))."""
    return inv_u2 * w_m * ypp * yp * yp, inv_u2 * w_m * yp * ypp * ypp


def linear_numpy(inv_u2: float, lam4: FloatArray, q: FloatArray) -> FloatArray:
    """Λ⁴q/U*², shape (N,)."""
    return inv_u2 * lam4 * q


def cubic_numpy(
    inv_u2: float,
    w: FloatArray,
    dphi: FloatArray,
    ddphi: FloatArray,
    yp: FloatArray,
    ypp: FloatArray,
) -> FloatArray:
    """∫(φ_i'' y'' y'² + φ_i' y' y''²)/U*², shape (N,)."""
    return inv_u2 * (ddphi @ (w * ypp * yp**2) + dphi @ (w * yp * ypp**2))
