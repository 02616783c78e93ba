"""Clamped-free mode shapes (model/modes.py): the free-end conditions."""

from __future__ import annotations

import numpy as np

from piezoflag import clamped_free_roots, mode_shapes


def test_free_end_conditions() -> None:
    """φ''(1) = φ'''(1) = 0 for the free end (relative to λ², λ³)."""
    lam = clamped_free_roots(8)
    d = mode_shapes(np.array([1.0]), 8, 3)
    np.testing.assert_allclose(d[2, :, 0] / lam**2, 0, atol=1e-11)
    np.testing.assert_allclose(d[3, :, 0] / lam**3, 0, atol=1e-11)
