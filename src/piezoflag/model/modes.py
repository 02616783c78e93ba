"""Clamped-free beam eigenmodes (the Galerkin basis), docs/model.md §4.1.

φ_n(s) = cosh λ_n s − cos λ_n s − σ_n (sinh λ_n s − sin λ_n s), with
σ_n = (cosh λ_n + cos λ_n)/(sinh λ_n + sin λ_n) and 1 + cos λ_n cosh λ_n = 0,
normalised so that ∫_0^1 φ_n² ds = 1 (then φ_n(1) = 2(−1)^{n+1}).

The hyperbolic part is evaluated in the overflow-free form of docs/model.md §4.1:
cosh x − σ sinh x = ½[(1−σ)eˣ + (1+σ)e⁻ˣ] with 1 − σ computed without
cancellation, so that orthonormality holds to ~1e-14 for N = 20.

The enriched basis (``FlagParams(basis="enriched")``, docs/model.md §4.4)
keeps N − 1 modes and replaces φ_N by the static shape s²/2 orthonormalised
against them, ψ = (s²/2 − Σ_k c_k φ_k)/ν, whose curvature ψ''(1) = 1/ν ≠ 0
lets the basis carry the tip moment of an electrode that reaches s = 1
(:func:`enrichment`, :func:`basis_shapes`).
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "basis_shapes",
    "clamped_free_roots",
    "enrichment",
    "gauss_legendre",
    "mode_shapes",
]

FloatArray = NDArray[np.float64]


def clamped_free_roots(n_modes: int) -> FloatArray:
    """Roots λ_1 … λ_N of 1 + cos λ cosh λ = 0.

    Solved as f(λ) = cos λ + 1/cosh λ = 0 (no overflow), bracketed in
    [(n − ½)π ± 1] ([1, 2.5] for n = 1), docs/model.md §4.1, by Newton's
    method from (n − ½)π (the bracket's midpoint for n = 1), kept inside
    the bracket (:func:`_bracketed_newton`).

    Parameters
    ----------
    n_modes
        Number N of roots.

    Returns
    -------
    ndarray, shape (n_modes,)
        The roots, increasing, each the double nearest the exact root.

    Notes
    -----
    Newton ends on the correctly rounded root (checked against
    extended-precision roots for N ≤ 40), where SciPy's ``brentq`` (used
    before, with ``xtol = rtol = 1e-15``) stopped up to one unit in the last
    place away for 9 of the first 40 roots (λ_11, λ_16, λ_18, λ_20, …); the
    first ten roots are the same bits. It also keeps ``scipy.optimize`` off
    the path of every run (0.2 s of CPU time and 21 MB of peak memory of a
    warm ``piezoflag run``, benchmarks/startup.py).

    Examples
    --------
    >>> np.round(clamped_free_roots(3), 9)
    array([1.87510407, 4.69409113, 7.85475744])
    """
    if isinstance(n_modes, bool) or not isinstance(n_modes, int | np.integer):
        raise TypeError(f"n_modes must be an int (got n_modes={n_modes!r}).")
    if n_modes < 0:
        raise ValueError(f"n_modes must be >= 0 (got n_modes={n_modes}).")
    return np.array(_roots(int(n_modes)), dtype=float).reshape(-1)


@lru_cache(maxsize=64)  # a basis build asks for the same roots once per node
def _roots(n_modes: int) -> tuple[float, ...]:
    roots = []
    for n in range(1, n_modes + 1):
        if n == 1:
            a, b = 1.0, 2.5
            guess = 0.5 * (a + b)
        else:
            guess = (n - 0.5) * math.pi
            a, b = guess - 1.0, guess + 1.0
        roots.append(_bracketed_newton(guess, a, b))
    return tuple(roots)


def _f_root(lam: float) -> float:
    # docs/model.md §4.1: 1 + cos λ cosh λ = 0 divided by cosh λ
    return math.cos(lam) + 1.0 / math.cosh(lam)


def _bracketed_newton(x: float, a: float, b: float) -> float:
    """The root of :func:`_f_root` in [a, b] (a sign change) from ``x``.

    Newton steps that would leave the bracket bisect it instead; each new
    point narrows it. Ends when a step no longer moves x (or x swaps with
    its neighbour: then the one with the smaller |f|).
    """
    fa = _f_root(a)
    prev = math.nan
    for _ in range(100):
        fx = _f_root(x)
        if fx == 0.0:
            return x
        if (fx < 0.0) == (fa < 0.0):
            a, fa = x, fx
        else:
            b = x
        # f' = −sin λ − tanh λ / cosh λ
        step = fx / (-math.sin(x) - math.tanh(x) / math.cosh(x))
        nxt = x - step
        if not min(a, b) <= nxt <= max(a, b):
            nxt = 0.5 * (a + b)
        if nxt == x:
            return x
        if nxt == prev:  # a two-cycle between neighbouring doubles
            return x if abs(fx) <= abs(_f_root(nxt)) else nxt
        prev, x = x, nxt
    return x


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


def _static_shape(s: FloatArray, max_derivative: int) -> FloatArray:
    """p = s²/2 and its derivatives s, 1, 0, 0: shape (max_derivative + 1, n)."""
    out = np.zeros((max_derivative + 1, s.size))
    out[0] = 0.5 * s * s
    if max_derivative >= 1:
        out[1] = s
    if max_derivative >= 2:
        out[2] = 1.0
    return out


@lru_cache(maxsize=32)
def _enrichment(n_modes: int) -> tuple[tuple[float, ...], float, float]:
    n_keep = n_modes - 1
    lam = clamped_free_roots(n_keep) if n_keep else np.zeros(0)
    # c_k = ∫(s²/2)φ_k = φ_k'(1)/λ_k⁴ in closed form: integrate by parts four
    # times with φ'''' = λ⁴φ; of the boundary terms only p''(1)φ_k'(1) survives
    # (docs/model.md (4.10))
    slope1 = mode_shapes(np.array([1.0]), n_keep, 1)[1, :, 0] if n_keep else lam
    coef = slope1 / lam**4
    # a second Gram–Schmidt pass on a fixed fine rule (independent of n_quad)
    # removes the round-off of the subtraction, which cancels ~N^{-5/2} of s²/2
    s, w = gauss_legendre(max(200, 12 * n_modes))
    sh = mode_shapes(s, n_keep, 2) if n_keep else np.zeros((3, 0, s.size))
    psi = 0.5 * s * s - coef @ sh[0]
    d = (sh[0] * w) @ psi
    coef = coef + d
    psi = psi - d @ sh[0]
    norm = float(np.sqrt(w @ (psi * psi)))
    # K_ψψ = ∫ψ''²; the products ∫φ_k''ψ'' = λ_k⁴∫φ_kψ vanish (docs/model.md (4.11))
    ddpsi = (1.0 - coef @ sh[2]) / norm
    return tuple(float(c) for c in coef), norm, float(w @ (ddpsi * ddpsi))


def enrichment(n_modes: int) -> tuple[FloatArray, float, float]:
    """Coefficients of the enriched basis's static shape (docs/model.md §4.4).

    ψ = (s²/2 − Σ_{k<N} c_k φ_k)/ν, orthonormal to the first N − 1
    clamped-free modes in L²(0, 1).

    Parameters
    ----------
    n_modes
        Size N of the enriched basis (N − 1 modes plus ψ), N ≥ 1.

    Returns
    -------
    coef : ndarray, shape (n_modes - 1,)
        c_k = ∫(s²/2)φ_k = φ_k'(1)/λ_k⁴.
    norm : float
        ν = ‖s²/2 − Σ c_k φ_k‖, so that ψ''(1) = 1/ν.
    stiffness : float
        K_NN = ∫ψ''², the last diagonal entry of the (still diagonal) bending
        stiffness.

    Examples
    --------
    >>> coef, norm, stiffness = enrichment(3)
    >>> np.round(coef, 6), round(norm, 6), round(stiffness, 1)
    (array([ 0.222693, -0.019693]), 0.004475, 9919.3)
    """
    if isinstance(n_modes, bool) or not isinstance(n_modes, int | np.integer):
        raise TypeError(f"n_modes must be an int (got n_modes={n_modes!r}).")
    if n_modes < 1:
        raise ValueError(f"n_modes must be >= 1 (got n_modes={n_modes}).")
    coef, norm, stiffness = _enrichment(int(n_modes))
    return np.array(coef, dtype=float), norm, stiffness


def basis_shapes(
    s: NDArray[np.float64] | float,
    n_modes: int,
    basis: str = "modes",
    max_derivative: int = 2,
) -> FloatArray:
    """The Galerkin basis functions and their derivatives at points ``s``.

    Parameters
    ----------
    s
        Evaluation points, shape (n_points,) or scalar.
    n_modes
        Size N of the basis.
    basis
        ``"modes"``: the N clamped-free modes (exactly :func:`mode_shapes`);
        ``"enriched"``: φ_1 … φ_{N−1} and the static shape ψ of
        :func:`enrichment` last (docs/model.md §4.4).
    max_derivative
        Highest derivative order k returned (0 … 4).

    Returns
    -------
    ndarray, shape (max_derivative + 1, n_modes, n_points)
        ``out[k, n, i]`` = d^k/ds^k of basis function n + 1 at s_i.

    Examples
    --------
    >>> d2 = basis_shapes(np.array([1.0]), 4, "enriched")[2, :, 0]
    >>> bool(np.abs(d2[:3]).max() < 1e-9), round(float(d2[3]), 3)
    (True, 575.591)
    """
    if basis == "modes":
        return mode_shapes(s, n_modes, max_derivative)
    if basis != "enriched":
        raise ValueError(f"basis must be 'modes' or 'enriched' (got basis={basis!r}).")
    s_arr = np.atleast_1d(np.asarray(s, dtype=float))
    coef, norm, _ = enrichment(n_modes)
    n_keep = n_modes - 1
    modes = (
        mode_shapes(s_arr, n_keep, max_derivative)
        if n_keep
        else np.zeros((max_derivative + 1, 0, s_arr.size))
    )
    extra = (_static_shape(s_arr, max_derivative) - coef @ modes) / norm
    return np.concatenate([modes, extra[:, None, :]], axis=1)
