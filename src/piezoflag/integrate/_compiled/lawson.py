"""The Lawson (integrating-factor) RK4 step: the flag's linear structural part
exactly, the rest by the classical RK4 (docs/speed.md §5).

The state splits as x' = A x + N(x), A the linear structural operator on
(q, q̇) (:func:`piezoflag.model.stability.linear_system` without the circuits:
bending stiffness, linear fluid stiffness and damping) and N(x) = f(x) − A x
everything else (the nonlinear terms, the circuit coupling, the circuits,
the energy integrals). With E = e^{Ah}, E₂ = e^{Ah/2} the step is the
classical RK4 on v = e^{−At} x:

    a = N(x)
    b = N(E₂ (x + h/2 a))
    c = N(E₂ x + h/2 b)
    d = N(E x + h E₂ c)
    x(t + h) = E x + h/6 (E a + 2 E₂ (b + c) + d)

fourth order for any A, four right-hand sides per step like RK4, and exact
for the linear part: the ringing of the high modes that each switch excites
is carried without RK4's amplitude loss |R(iωh)| < 1 and phase lag.
"""

from __future__ import annotations

from collections import namedtuple
from typing import Any

import numpy as np

from piezoflag._jit import jit
from piezoflag.model.rhs import deriv

__all__ = ["Lawson", "lawson_step", "new_lawson", "propagators"]

#: The linear block ``a`` (nb × nb, nb = 2N),
#: the propagators ``e`` = e^{A h}, ``e2`` = e^{A h/2} of the current step,
#: ``cache[slot]`` = (e, e2) of two step lengths ``h_last[:2]`` (−1: none;
#: ``h_last[2]`` the slot in ``e``, ``e2``), stage vectors ``na`` … ``tmp``
#: and nb × nb work matrices ``m1``, ``m2``.
Lawson = namedtuple("Lawson", "a e e2 cache h_last na ex e2x tmp m1 m2")

#: Relative mismatch of step lengths that share a propagator: grid steps
#: t_{n+1} − t_n differ from dt at round-off (~1e-12 relative at t ~ 100);
#: the propagator's change, ‖A‖h × 1e-10 ≲ 2e-10, is far below the step's
#: truncation error.
H_MATCH = 1e-10

#: Taylor degree of the scaled exponential: with ‖A h/2^s‖₁ ≤ 1/2 the
#: remainder is below 0.5¹⁴/14! ≈ 7e-16.
TAYLOR_DEGREE = 13


def new_lawson(a: np.ndarray, n: int) -> Any:
    """Buffers of the Lawson step for the linear block ``a`` and state size n."""
    nb = a.shape[0]
    mats = [np.zeros((nb, nb)) for _ in range(4)]
    vecs = [np.zeros(n) for _ in range(4)]
    return Lawson(
        np.ascontiguousarray(a, dtype=np.float64),
        mats[0],
        mats[1],
        np.zeros((2, 2, nb, nb)),
        np.array([-1.0, -1.0, -1.0]),
        vecs[0],
        vecs[1],
        vecs[2],
        vecs[3],
        mats[2],
        mats[3],
    )


@jit
def _matmul(a: Any, b: Any, out: Any) -> None:  # pragma: no cover - compiled
    """out = a b (out distinct from a and b). Row i of out accumulates
    a[i, k] × row k of b over k = 0, 1, …: each entry's sum in the same
    order as the dot product Σ_k a[i, k] b[k, j] (the same bits, without
    fastmath), with a contiguous inner loop that vectorises."""
    nb = a.shape[0]
    for i in range(nb):
        oi = out[i]
        for j in range(nb):
            oi[j] = 0.0
        for k in range(nb):
            aik = a[i, k]
            bk = b[k]
            for j in range(nb):
                oi[j] += aik * bk[j]


@jit
def _expm(a: Any, h: float, out: Any, term: Any, tmp: Any) -> None:  # pragma: no cover
    """out = e^{a h}: Taylor series of degree TAYLOR_DEGREE on a h / 2^s,
    squared s times (s from the 1-norm)."""
    nb = a.shape[0]
    norm = 0.0
    for j in range(nb):
        col = 0.0
        for i in range(nb):
            col += abs(a[i, j])
        norm = max(norm, col)
    norm *= abs(h)
    s = 0
    while norm > 0.5:
        norm *= 0.5
        s += 1
    hs = h / 2.0**s
    for i in range(nb):
        for j in range(nb):
            out[i, j] = 1.0 if i == j else 0.0
            term[i, j] = out[i, j]
    for k in range(1, TAYLOR_DEGREE + 1):
        _matmul(term, a, tmp)
        c = hs / k
        for i in range(nb):
            for j in range(nb):
                term[i, j] = tmp[i, j] * c
                out[i, j] += term[i, j]
    for _ in range(s):
        _matmul(out, out, tmp)
        out[:, :] = tmp


@jit
def propagators(lw: Any, h: float) -> None:  # pragma: no cover - compiled
    """lw.e = e^{A h} and lw.e2 = e^{A h/2}, from one of the two cached step
    lengths where h matches it to :data:`H_MATCH` (the grid step dt, whose
    length t_{n+1} − t_n varies at round-off, and the last other length),
    else computed and cached in the slot of the other lengths."""
    for slot in range(2):
        hs = lw.h_last[slot]
        if abs(h - hs) <= H_MATCH * hs:
            if lw.h_last[2] != slot:
                lw.e[:, :] = lw.cache[slot, 0]
                lw.e2[:, :] = lw.cache[slot, 1]
                lw.h_last[2] = slot
            return
    slot = 0 if lw.h_last[0] < 0.0 else 1
    _expm(lw.a, 0.5 * h, lw.e2, lw.m1, lw.m2)
    _matmul(lw.e2, lw.e2, lw.e)
    lw.cache[slot, 0] = lw.e
    lw.cache[slot, 1] = lw.e2
    lw.h_last[slot] = h
    lw.h_last[2] = slot


@jit
def _apply(m: Any, v: Any, out: Any) -> None:  # pragma: no cover - compiled
    """out = m v on the linear block, out = v on the other entries."""
    nb = m.shape[0]
    for i in range(nb):
        s = 0.0
        for k in range(nb):
            s += m[i, k] * v[k]
        out[i] = s
    for i in range(nb, v.size):
        out[i] = v[i]


@jit
def _remove_linear(a: Any, x: Any, f: Any) -> None:  # pragma: no cover - compiled
    """f ← f − A x on the linear block: N(x) from f(x)."""
    nb = a.shape[0]
    for i in range(nb):
        s = 0.0
        for k in range(nb):
            s += a[i, k] * x[k]
        f[i] -= s


@jit
def lawson_step(
    x: Any, k1: Any, h: float, mode: Any, out: Any, model: Any, scratch: Any, lw: Any
) -> bool:  # pragma: no cover - compiled
    """``out`` = x advanced by h with the Lawson RK4 step, given k1 = f(x);
    False on a singular mass matrix."""
    n = x.size
    b, c, d, xt, aux, work = (
        scratch.k2,
        scratch.k3,
        scratch.k4,
        scratch.xt,
        scratch.aux,
        scratch.work,
    )
    na, ex, e2x, tmp = lw.na, lw.ex, lw.e2x, lw.tmp
    propagators(lw, h)
    for i in range(n):
        na[i] = k1[i]
    _remove_linear(lw.a, x, na)
    for i in range(n):
        tmp[i] = x[i] + 0.5 * h * na[i]
    _apply(lw.e2, tmp, xt)
    if not deriv(xt, mode, b, aux, model, work):
        return False
    _remove_linear(lw.a, xt, b)
    _apply(lw.e2, x, e2x)
    for i in range(n):
        xt[i] = e2x[i] + 0.5 * h * b[i]
    if not deriv(xt, mode, c, aux, model, work):
        return False
    _remove_linear(lw.a, xt, c)
    _apply(lw.e, x, ex)
    _apply(lw.e2, c, tmp)
    for i in range(n):
        xt[i] = ex[i] + h * tmp[i]
    if not deriv(xt, mode, d, aux, model, work):
        return False
    _remove_linear(lw.a, xt, d)
    # out = E x + h/6 (E a + 2 E₂ (b + c) + d)
    for i in range(n):
        tmp[i] = b[i] + c[i]
    _apply(lw.e2, tmp, xt)
    _apply(lw.e, na, tmp)
    for i in range(n):
        out[i] = ex[i] + h / 6.0 * (tmp[i] + 2.0 * xt[i] + d[i])
    return True
