"""T1, T2 of MODEL.md §10: clamped-free roots and the modal basis (§5.1)."""

from __future__ import annotations

import numpy as np
import pytest

from piezoflag import build_basis, clamped_free_roots, mode_shapes

# MODEL.md §5.1 [C]: λ_1 … λ_12.
LAMBDA_REF = np.array(
    [
        1.875104069,
        4.694091133,
        7.854757438,
        10.995540735,
        14.137168391,
        17.278759532,
        20.420352251,
        23.561944902,
        26.703537556,
        29.845130209,
        32.986722863,
        36.128315516,
    ]
)


@pytest.mark.spec("T1")
def test_t1_roots() -> None:
    """T1: λ_n to 1e-8 (the reference values are printed to 1e-9)."""
    lam = clamped_free_roots(12)
    np.testing.assert_allclose(lam, LAMBDA_REF, atol=1e-8, rtol=0)
    # they really are roots of 1 + cos λ cosh λ (relative to cosh λ)
    np.testing.assert_allclose(np.cos(lam) + 1 / np.cosh(lam), 0, atol=1e-14)


@pytest.mark.spec("T2")
def test_t2_orthonormality_and_stiffness() -> None:
    """T2: ∫φφ = δ, ∫φ''φ'' = λ⁴δ, B + Bᵀ = φ(1)φ(1)ᵀ, φ_n(1) = 2(−1)^{n+1} (1e-10)."""
    b = build_basis(20, [], n_quad=600)
    np.testing.assert_allclose((b.phi * b.w) @ b.phi.T, np.eye(20), atol=1e-10)
    K = (b.ddphi * b.w) @ b.ddphi.T
    np.testing.assert_allclose(K / b.lam4[:, None], np.eye(20), atol=1e-10)
    tip = b.tip
    np.testing.assert_allclose(tip, 2.0 * (-1.0) ** np.arange(20), atol=1e-10)
    np.testing.assert_allclose(b.B + b.B.T, np.outer(tip, tip), atol=1e-9)


def test_tip_slopes_and_curvature_at_root() -> None:
    """MODEL.md §5.1: φ_n'(1) and φ_n''(0) = 2 λ_n²."""
    d = mode_shapes(np.array([0.0, 1.0]), 4, 2)
    np.testing.assert_allclose(
        d[1, :, 1], [2.75301097, -9.56155682, 15.69733209, -21.99181934], atol=1e-7
    )
    np.testing.assert_allclose(d[2, :, 0], 2 * clamped_free_roots(4) ** 2, rtol=1e-12)
    np.testing.assert_allclose(d[0, :, 0], 0, atol=1e-13)  # clamped: φ(0) = 0
    np.testing.assert_allclose(d[1, :, 0], 0, atol=1e-12)  # and φ'(0) = 0
