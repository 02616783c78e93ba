"""Clamped-free mode shapes (model/modes.py): the free-end conditions."""

from __future__ import annotations

import numpy as np
import pytest

from piezoflag import clamped_free_roots, mode_shapes


def test_free_end_conditions() -> None:
    """φ''(1) = φ'''(1) = 0 for the free end (relative to λ², λ³)."""
    lam = clamped_free_roots(8)
    d = mode_shapes(np.array([1.0]), 8, 3)
    np.testing.assert_allclose(d[2, :, 0] / lam**2, 0, atol=1e-11)
    np.testing.assert_allclose(d[3, :, 0] / lam**3, 0, atol=1e-11)


def test_roots_correctly_rounded() -> None:
    """Each λ_n is the double nearest the exact root of 1 + cos λ cosh λ = 0:
    the root refined by Newton in extended precision (x87 long double, 64-bit
    mantissa) lies within half a unit in the last place of it (N = 20; SciPy's
    brentq, used before, was 0.74 ulp off for λ_11)."""
    ld = np.longdouble
    if np.finfo(ld).nmant <= np.finfo(np.float64).nmant:  # pragma: no cover
        pytest.skip("no extended-precision long double on this platform")
    lam = clamped_free_roots(20)
    x = lam.astype(ld)
    for _ in range(3):
        x = x - (np.cos(x) + 1 / np.cosh(x)) / (-np.sin(x) - np.tanh(x) / np.cosh(x))
    ulps = np.abs((lam.astype(ld) - x) / np.spacing(lam).astype(ld))
    assert float(ulps.max()) <= 0.5
