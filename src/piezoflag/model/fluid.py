"""The fluid load: large-amplitude elongated-body theory and resistive drag
(docs/model.md §2.2, §2.4, (2.10), (4.8)–(4.9)).

* linear LAEBT part 𝓜(2Bq̇ + Cq);
* cubic LAEBT part 𝓜∫φ_i(−½y'²R̃₁ + R̃₃) + 𝓜∫Y_i y'R̃₁, with
  R̃₁ = 2ẏ' + y'' and R̃₃ of (4.9);
* drag 𝓒∫φ_i|w|w with the relative normal velocity w = ẏ + y'.

Node kernels are inlined into the compiled right-hand side; the NumPy
versions serve the reference path. Symbols at a node: ``yp`` = y',
``ypp`` = y'', ``yd`` = ẏ, ``ydp`` = ẏ', ``xd2`` = ẋ₂, ``xdd2v`` = ẍ₂ᵛ.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from piezoflag._jit import jit_fast

__all__ = ["drag_node", "drag_numpy", "laebt_node", "laebt_numpy"]

FloatArray = NDArray[np.float64]


@jit_fast
def drag_node(
    c_drag: float, w_m: float, yd: float, yp: float
) -> float:  # pragma: no cover
    """Node weight of φ_i in the drag force, w_m 𝓒 |w| w ((2.10), (4.8))."""
    wv = yd + yp
    return w_m * c_drag * abs(wv) * wv


@jit_fast
def laebt_node(
    mc: float,
    w_m: float,
    yp: float,
    ypp: float,
    yd: float,
    ydp: float,
    xd2: float,
    xdd2v: float,
) -> tuple[float, float]:  # pragma: no cover - compiled
    """Node weights of φ_i and Y_i in the cubic LAEBT force ((4.8)–(4.9))."""
    r1 = 2.0 * ydp + ypp
    r3 = (
        -yp * xdd2v
        - 2.0 * ydp * xd2
        - 2.0 * yd * yp * ydp
        - 3.0 * yd * yp * ypp
        - 0.5 * yd * yd * ypp
        - yp * yp * ypp
        - 2.0 * xd2 * ypp
    )
    return w_m * mc * (-0.5 * yp * yp * r1 + r3), w_m * mc * yp * r1


def drag_numpy(
    c_drag: float, w: FloatArray, phi: FloatArray, yd: FloatArray, yp: FloatArray
) -> FloatArray:
    """𝓒∫φ_i|w|w, shape (N,)."""
    wv = yd + yp
    return c_drag * (phi @ (w * np.abs(wv) * wv))


def laebt_numpy(
    mc: float,
    w: FloatArray,
    phi: FloatArray,
    Y: FloatArray,
    fields: dict[str, FloatArray],
) -> FloatArray:
    """The cubic LAEBT force, shape (N,), from the node fields of
    :meth:`piezoflag.model.system.FlagSystem.fields`."""
    yp, ypp, yd, ydp = fields["yp"], fields["ypp"], fields["yd"], fields["ydp"]
    xd2, xdd2v = fields["xd2"], fields["xdd2v"]
    r1 = 2.0 * ydp + ypp
    r3 = (
        -yp * xdd2v
        - 2.0 * ydp * xd2
        - 2.0 * yd * yp * ydp
        - 3.0 * yd * yp * ypp
        - 0.5 * yd**2 * ypp
        - yp**2 * ypp
        - 2.0 * xd2 * ypp
    )
    return mc * (phi @ (w * (-0.5 * yp**2 * r1 + r3)) + Y @ (w * yp * r1))
