"""Clamped-free beam eigenmodes (the Galerkin basis), docs/model.md §4.1.

φ_n(s) = cosh λ_n s − cos λ_n s − σ_n (sinh λ_n s − sin λ_n s), with
σ_n = (cosh λ_n + cos λ_n)/(sinh λ_n + sin λ_n) and 1 + cos λ_n cosh λ_n = 0,
normalised so that ∫_0^1 φ_n² ds = 1 (then φ_n(1) = 2(−1)^{n+1}).

The hyperbolic part is evaluated in the overflow-free form of docs/model.md §4.1:
cosh x − σ sinh x = ½[(1−σ)eˣ + (1+σ)e⁻ˣ] with 1 − σ computed without
cancellation, so that orthonormality holds to ~1e-14 for N = 20.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

__all__ = ["clamped_free_roots", "gauss_legendre", "mode_shapes"]

FloatArray = NDArray[np.float64]


def clamped_free_roots(n_modes: int) -> FloatArray:
    """Roots λ_1 … λ_N of 1 + cos λ cosh λ = 0.

    Solved as cos λ + 1/cosh λ = 0 (no overflow), bracketed in
    [(n − ½)π ± 1] ([1, 2.5] for n = 1), docs/model.md §4.1.

    Parameters
    ----------
    n_modes
        Number N of roots.

    Returns
    -------
    ndarray, shape (n_modes,)
        The roots, increasing.

    Examples
    --------
    >>> np.round(clamped_free_roots(3), 9)
    array([1.87510407, 4.69409113, 7.85475744])
    """
    from scipy.optimize import brentq  # lazy: keep import light

    def f(lam: float) -> float:
        return math.cos(lam) + 1.0 / math.cosh(lam)

    roots = np.empty(n_modes)
    for n in range(1, n_modes + 1):
        if n == 1:
            a, b = 1.0, 2.5
        else:
            c = (n - 0.5) * math.pi
            a, b = c - 1.0, c + 1.0
        roots[n - 1] = brentq(f, a, b, xtol=1e-15, rtol=1e-15, maxiter=200)
    return roots


def _one_minus_sigma(lam: float) -> float:
    # 1 − σ = (sinh λ + sin λ − cosh λ − cos λ)/(sinh λ + sin λ)
    #       = (−e^{−λ} + sin λ − cos λ)/(sinh λ + sin λ)        (docs/model.md §4.1)
    return (-math.exp(-lam) + math.sin(lam) - math.cos(lam)) / (
        math.sinh(lam) + math.sin(lam)
    )


def mode_shapes(
    s: NDArray[np.float64] | float, n_modes: int, max_derivative: int = 2
) -> FloatArray:
    """Mode shapes φ_n and their derivatives at points ``s`` ∈ [0, 1].

    Parameters
    ----------
    s
        Evaluation points, shape (n_points,) or scalar.
    n_modes
        Number N of modes.
    max_derivative
        Highest derivative order k returned (0 … 4).

    Returns
    -------
    ndarray, shape (max_derivative + 1, n_modes, n_points)
        ``out[k, n, i]`` = d^k φ_{n+1}/ds^k (s_i).

    Notes
    -----
    The trigonometric part's k-th derivative is
    λ^k [−cos(x + kπ/2) + σ sin(x + kπ/2)] (docs/model.md §4.1); the hyperbolic
    part alternates between the even and odd stable forms.

    Examples
    --------
    >>> phi = mode_shapes(np.array([1.0]), 4, 0)
    >>> np.round(phi[0, :, 0], 10)
    array([ 2., -2.,  2., -2.])
    """
    s_arr = np.atleast_1d(np.asarray(s, dtype=float))
    lam = clamped_free_roots(n_modes)
    out = np.empty((max_derivative + 1, n_modes, s_arr.size))
    for n, ln in enumerate(lam):
        oms = _one_minus_sigma(ln)
        sigma = 1.0 - oms
        ops = 1.0 + sigma
        x = ln * s_arr
        # e^{x−λ}·e^{λ} is large; keep it as e^x but multiplied by (1−σ) ~ e^{−λ}.
        ep = np.exp(x)
        em = np.exp(-x)
        even = 0.5 * (oms * ep + ops * em)  # cosh x − σ sinh x
        odd = 0.5 * (oms * ep - ops * em)  # sinh x − σ cosh x
        for k in range(max_derivative + 1):
            hyp = even if k % 2 == 0 else odd
            ph = x + 0.5 * k * math.pi
            trig = -np.cos(ph) + sigma * np.sin(ph)
            out[k, n] = ln**k * (hyp + trig)
    return out


def gauss_legendre(
    n: int, a: float = 0.0, b: float = 1.0
) -> tuple[FloatArray, FloatArray]:
    """Gauss–Legendre nodes and weights on [a, b].

    Examples
    --------
    >>> x, w = gauss_legendre(5)
    >>> round(float(w.sum()), 14), round(float((w * x**8).sum()), 14)
    (1.0, 0.11111111111111)
    """
    x, w = np.polynomial.legendre.leggauss(n)
    half = 0.5 * (b - a)
    return a + half * (x + 1.0), half * w
