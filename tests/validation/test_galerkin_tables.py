"""T3 of MODEL.md §10: modal integrals against the reference values of §5.2.

The reference values match the classical cantilevered-pipe tables
(Païdoussis: c₁₁ = 0.8582, c₁₂ = −11.7432). Tolerance 1e-5 relative, the
printed precision.
"""

from __future__ import annotations

import numpy as np
import pytest

from piezoflag import build_basis, mode_shapes

pytestmark = pytest.mark.spec("T3")

B_REF = np.array(
    [
        [2.000000, -4.759461, 3.784337, -4.119810],
        [0.759461, 2.000000, -6.222186, 3.383376],
        [0.215663, 2.222186, 2.000000, -8.168400],
        [0.119810, 0.616624, 4.168400, 2.000000],
    ]
)
C_REF = np.array(
    [
        [0.858244, -11.743238, 27.453149, -37.390250],
        [1.873853, -13.294285, -9.042220, 30.401167],
        [1.564506, 3.229331, -45.904227, -8.335369],
        [1.087366, 5.540642, 4.253605, -98.918210],
    ]
)


def test_t3_B_C() -> None:
    b = build_basis(6, [], n_quad=600)
    np.testing.assert_allclose(b.B[:4, :4], B_REF, atol=2e-6)
    np.testing.assert_allclose(b.C[:4, :4], C_REF, atol=2e-6, rtol=1e-6)


def test_t3_inertia_tensor() -> None:
    b = build_basis(6, [], n_quad=600)
    G = b.inertia_tensor()
    np.testing.assert_allclose(
        [G[0, 0, 0, 0], G[0, 0, 1, 1], G[0, 1, 0, 1], G[1, 1, 1, 1]],
        [4.596773, 25.174158, 6.117368, 144.725566],
        rtol=1e-6,
    )
    # symmetries i<->j, k<->l, (ij)<->(kl)
    np.testing.assert_allclose(G, G.transpose(1, 0, 2, 3), atol=1e-12)
    np.testing.assert_allclose(G, G.transpose(2, 3, 0, 1), atol=1e-12)


def test_t3_phi11_at_tip() -> None:
    """Φ_11(1) = ∫_0^1 φ₁'² = 4.647778."""
    x, w = np.polynomial.legendre.leggauss(200)
    s = 0.5 * (x + 1)
    d = mode_shapes(s, 1, 1)[1, 0]
    assert abs(0.5 * np.sum(w * d * d) - 4.647778) < 1e-6
