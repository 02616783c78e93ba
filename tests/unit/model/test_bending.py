"""Bending terms (model/bending.py): each compiled node kernel equals its NumPy
twin on random node fields, to 1e-12 relative (the kernels use reassociation
and FMA only, a few ulps)."""

from __future__ import annotations

import numpy as np

from piezoflag.model.bending import cubic_node, cubic_numpy, linear, linear_numpy
from piezoflag.model.galerkin import build_basis

RTOL = 1e-12


def test_linear_matches_numpy() -> None:
    rng = np.random.default_rng(0)
    b = build_basis(6, [])
    inv_u2 = 1.0 / 14.5**2
    for _ in range(5):
        q = rng.standard_normal(6)
        got = np.array([linear(inv_u2, b.lam4[i], q[i]) for i in range(6)])
        ref = linear_numpy(inv_u2, b.lam4, q)
        np.testing.assert_allclose(got, ref, rtol=RTOL)
        np.testing.assert_allclose(ref, b.lam**4 * q / 14.5**2, rtol=RTOL)


def test_cubic_node_matches_numpy() -> None:
    """Σ_m (a_m φ_i''(s_m) + b_m φ_i'(s_m)) with the node weights (a_m, b_m) of
    cubic_node is cubic_numpy's ∫(φ_i'' y'' y'² + φ_i' y' y''²)/U*²."""
    rng = np.random.default_rng(0)
    b = build_basis(6, [])
    inv_u2 = 1.0 / 14.5**2
    for scale in (0.01, 0.3, 2.0):
        q = scale * rng.standard_normal(6)
        yp, ypp = q @ b.dphi, q @ b.ddphi
        nodes = np.array(
            [cubic_node(inv_u2, b.w[m], yp[m], ypp[m]) for m in range(b.s.size)]
        )
        np.testing.assert_allclose(
            nodes[:, 0], inv_u2 * b.w * ypp * yp**2, rtol=RTOL, atol=0
        )
        np.testing.assert_allclose(
            nodes[:, 1], inv_u2 * b.w * yp * ypp**2, rtol=RTOL, atol=0
        )
        got = b.ddphi @ nodes[:, 0] + b.dphi @ nodes[:, 1]
        ref = cubic_numpy(inv_u2, b.w, b.dphi, b.ddphi, yp, ypp)
        assert ref.shape == (6,)
        np.testing.assert_allclose(got, ref, rtol=RTOL, atol=RTOL * np.abs(ref).max())


def test_cubic_is_odd_and_cubic() -> None:
    """The force is homogeneous of degree 3 in q."""
    rng = np.random.default_rng(0)
    b = build_basis(4, [])
    q = 0.1 * rng.standard_normal(4)

    def force(qq: np.ndarray) -> np.ndarray:
        return cubic_numpy(0.01, b.w, b.dphi, b.ddphi, qq @ b.dphi, qq @ b.ddphi)

    f = force(q)
    np.testing.assert_allclose(force(2.0 * q), 8.0 * f, rtol=1e-12)
    np.testing.assert_allclose(force(-q), -f, rtol=1e-12)
