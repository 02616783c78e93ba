"""Piezoelectric coupling of the electrode pairs (docs/model.md §3, (3.5)–(3.6)).

For pair p with signed end points e (coefficients c_pe):

* Δθ_p = Σ_e c_pe θ(s_e), with θ = y' + y'³/6 (``coupling="cubic"``) or y';
* D_p[φ_i] = Σ_e c_pe (1 + ½y'_e²) φ_i'(s_e), the derivative of Δθ_p;
* g_p = dΔθ_p/dt = Σ_i D_p[φ_i] q̇_i and
  ġ_p = Σ_e c_pe [(1 + ½y'_e²) ÿ'_e + y'_e ẏ'_e²];
* the moment on the flag, −(α/U*) Σ_p v_p D_p[φ_i];
* each pair's trigger rotation Θ_p = Σ_e t_pe θ(s_e) (the pair's own Δθ_p, or
  θ(1) for the seed paper's tip trigger, docs/model.md §5.4), with its rate and
  acceleration, for the switching law only.

``aux`` holds six blocks of P values: (g, ġ, Δθ) of the pairs, then
(Θ̇, Θ̈, Θ) of their trigger signals.

The compiled kernels fill caller-owned arrays (no allocation); the NumPy
function serves the reference path.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from piezoflag._jit import jit_fast

__all__ = ["electrode_numpy", "electrode_rates", "electrode_terms"]

FloatArray = NDArray[np.float64]


@jit_fast
def electrode_terms(
    q: FloatArray,
    qd: FloatArray,
    end_slopes: FloatArray,
    end_coef: FloatArray,
    cubic: bool,
    ends: FloatArray,
    D: FloatArray,
    aux: FloatArray,
    trig_coef: FloatArray,
) -> None:  # pragma: no cover - compiled
    """Fill the end values ``ends`` (y'_e, factor, ẏ'_e), D_p and g_p, Δθ_p,
    and the trigger signals' Θ̇_p, Θ_p.

    ``ends`` has shape (3 n_ends,); ``aux`` the six blocks of the module
    docstring, P values each.
    """
    n = q.shape[0]
    ne = end_slopes.shape[0]
    npair = end_coef.shape[0]
    for e in range(ne):
        a = 0.0
        c_ = 0.0
        for k in range(n):
            a += end_slopes[e, k] * q[k]
            c_ += end_slopes[e, k] * qd[k]
        ends[e] = a
        ends[2 * ne + e] = c_
        ends[ne + e] = 1.0 + 0.5 * a * a if cubic else 1.0
    for p in range(npair):
        dth = 0.0
        g = 0.0
        for k in range(n):
            D[p, k] = 0.0
        for e in range(ne):
            cpe = end_coef[p, e]
            if cpe != 0.0:
                a = ends[e]
                fac = ends[ne + e]
                dth += cpe * (a + a * a * a / 6.0 if cubic else a)
                g += cpe * fac * ends[2 * ne + e]
                for k in range(n):
                    D[p, k] += cpe * fac * end_slopes[e, k]
        aux[p] = g
        aux[2 * npair + p] = dth
    # the trigger rotations: the same sums with the trigger's coefficients
    for p in range(npair):
        dth = 0.0
        g = 0.0
        for e in range(ne):
            cpe = trig_coef[p, e]
            if cpe != 0.0:
                a = ends[e]
                dth += cpe * (a + a * a * a / 6.0 if cubic else a)
                g += cpe * ends[ne + e] * ends[2 * ne + e]
        aux[3 * npair + p] = g
        aux[5 * npair + p] = dth


@jit_fast
def electrode_rates(
    qdd: FloatArray,
    end_slopes: FloatArray,
    end_coef: FloatArray,
    cubic: bool,
    ends: FloatArray,
    aux: FloatArray,
    trig_coef: FloatArray,
) -> None:  # pragma: no cover - compiled
    """Fill ġ_p into ``aux[P:2P]`` and Θ̈_p into ``aux[4P:5P]`` from q̈ and the
    end values of the step."""
    npair = end_coef.shape[0]
    _rates(qdd, end_slopes, end_coef, cubic, ends, aux, npair)
    _rates(qdd, end_slopes, trig_coef, cubic, ends, aux, 4 * npair)


@jit_fast
def _rates(
    qdd: FloatArray,
    end_slopes: FloatArray,
    coef: FloatArray,
    cubic: bool,
    ends: FloatArray,
    aux: FloatArray,
    at: int,
) -> None:  # pragma: no cover - compiled
    """d/dt of Σ_e c_pe (1 + ½y'_e²) ẏ'_e for each row of ``coef``, into
    ``aux[at:at + P]``."""
    n = qdd.shape[0]
    ne = end_slopes.shape[0]
    npair = coef.shape[0]
    for p in range(npair):
        gd = 0.0
        for e in range(ne):
            cpe = coef[p, e]
            if cpe != 0.0:
                a = 0.0
                for k in range(n):
                    a += end_slopes[e, k] * qdd[k]
                if cubic:
                    ype = ends[e]
                    ydpe = ends[2 * ne + e]
                    gd += cpe * (ends[ne + e] * a + ype * ydpe * ydpe)
                else:
                    gd += cpe * a
        aux[at + p] = gd


def electrode_numpy(
    end_slopes: FloatArray,
    end_coef: FloatArray,
    cubic: bool,
    q: FloatArray,
    qd: FloatArray,
) -> dict[str, FloatArray]:
    """Δθ_p, D_p[φ_i] and g_p (NumPy): ``dtheta`` (P,), ``D`` (P, N), ``g`` (P,).

    Called with a pair's trigger coefficients instead of ``end_coef``, it gives
    the trigger rotation Θ_p and its rate (``dtheta``, ``g``)."""
    ype = end_slopes @ q
    if cubic:
        th = ype + ype**3 / 6.0
        fac = 1.0 + 0.5 * ype**2
    else:
        th = ype
        fac = np.ones_like(ype)
    dtheta = end_coef @ th
    D = end_coef @ (fac[:, None] * end_slopes)
    return {"dtheta": dtheta, "D": D, "g": D @ qd}
