"""The Galerkin basis (model/galerkin.py): shapes, the signed electrode
operators, ℓ_p, tip values, the symmetry of Φ_kl and the linear coupling."""

from __future__ import annotations

import numpy as np
import pytest

from piezoflag.circuits.electrode import ElectrodePair
from piezoflag.circuits.standard import StandardCircuit
from piezoflag.model.galerkin import GalerkinBasis, build_basis
from piezoflag.model.modes import clamped_free_roots, mode_shapes

LOAD = StandardCircuit(alpha=0.1, beta=1.0)


def _span(a: float, b: float) -> ElectrodePair:
    return ElectrodePair(s_minus=a, s_plus=b, circuit=LOAD)


def _segs(*segs: tuple[float, float, float]) -> ElectrodePair:
    return ElectrodePair(segments=segs, circuit=LOAD)


def _slope(s: float, n: int) -> np.ndarray:
    return mode_shapes(np.array([s]), n, 1)[1, :, 0]


def _coef_by_position(b: GalerkinBasis, positions: list[float]) -> list[dict]:
    """{s_e: c_pe} per pair, each end identified by its slopes φ'(s_e)."""
    where = {}
    for e, row in enumerate(b.end_slopes):
        hits = [
            s for s in positions if np.allclose(row, _slope(s, b.n_modes), atol=1e-12)
        ]
        assert len(hits) == 1, (e, hits)
        where[e] = hits[0]
    return [{where[e]: c for e, c in enumerate(row) if c != 0.0} for row in b.end_coef]


def test_shapes() -> None:
    n, nq = 5, 60
    pairs = [_span(0.0, 0.5), _segs((0.1, 0.4, 1.0), (0.6, 0.9, -1.0))]
    b = build_basis(n, pairs, n_quad=nq)
    assert b.n_modes == n
    assert b.s.shape == b.w.shape == (nq,)
    for name in ("phi", "dphi", "ddphi"):
        assert getattr(b, name).shape == (n, nq), name
    assert b.lam.shape == b.tip.shape == b.tip_slope.shape == (n,)
    assert b.B.shape == b.C.shape == (n, n)
    assert b.Phi.shape == (n, n, nq)
    # ends: 0, 0.5 (pair 0) and 0.1, 0.4, 0.6, 0.9 (pair 1)
    assert b.end_slopes.shape == (6, n)
    assert b.end_coef.shape == (2, 6)
    assert b.ell.shape == (2,)
    assert b.linear_coupling().shape == (2, n)
    assert b.inertia_tensor().shape == (n, n, n, n)
    np.testing.assert_allclose(b.lam4, b.lam**4, rtol=1e-15)
    np.testing.assert_allclose(b.lam, clamped_free_roots(n), rtol=1e-15)


def test_default_quadrature_and_no_pairs() -> None:
    b = build_basis(4, [])
    assert b.s.size == 80  # max(80, 12 N)
    assert build_basis(8, []).s.size == 96
    assert np.all((b.s > 0) & (b.s < 1)) and b.w.sum() == pytest.approx(1.0, abs=1e-14)
    assert b.end_slopes.shape == (0, 4)
    assert b.end_coef.shape == (0, 0)
    assert b.ell.shape == (0,)
    assert b.linear_coupling().shape == (0, 4)


def test_end_coef_of_a_span() -> None:
    """Δθ = θ(s⁺) − θ(s⁻): +1 at s⁺, −1 at s⁻."""
    b = build_basis(4, [_span(0.2, 0.7)])
    assert _coef_by_position(b, [0.2, 0.7]) == [{0.7: 1.0, 0.2: -1.0}]


def test_end_coef_of_signed_segments() -> None:
    """+1 segment: (+ at s1, − at s0); −1 segment: (− at s1, + at s0); a shared
    end point is one end with the summed coefficient."""
    b = build_basis(4, [_segs((0.1, 0.4, 1.0), (0.6, 0.9, -1.0))])
    assert _coef_by_position(b, [0.1, 0.4, 0.6, 0.9]) == [
        {0.4: 1.0, 0.1: -1.0, 0.9: -1.0, 0.6: 1.0}
    ]
    b = build_basis(4, [_segs((0.1, 0.4, 1.0), (0.4, 0.7, -1.0))])
    assert b.end_slopes.shape[0] == 3
    assert _coef_by_position(b, [0.1, 0.4, 0.7]) == [{0.4: 2.0, 0.1: -1.0, 0.7: -1.0}]
    b = build_basis(4, [_segs((0.1, 0.4, 1.0), (0.4, 0.7, 1.0))])
    # the inner end cancels: the pair acts as one span [0.1, 0.7]
    assert _coef_by_position(b, [0.1, 0.4, 0.7]) == [{0.7: 1.0, 0.1: -1.0}]


def test_pairs_share_end_points() -> None:
    b = build_basis(4, [_span(0.0, 0.5), _span(0.5, 1.0)])
    assert b.end_slopes.shape[0] == 3
    assert _coef_by_position(b, [0.0, 0.5, 1.0]) == [
        {0.5: 1.0, 0.0: -1.0},
        {1.0: 1.0, 0.5: -1.0},
    ]
    # every pair's coefficients sum to zero (each segment has two ends)
    np.testing.assert_allclose(b.end_coef.sum(axis=1), 0.0, atol=0)


def test_ell_of_pairs() -> None:
    b = build_basis(
        3,
        [
            _span(0.0, 1.0),
            _span(0.25, 0.5),
            _segs((0.1, 0.4, 1.0), (0.6, 0.9, -1.0)),
        ],
    )
    np.testing.assert_allclose(b.ell, [1.0, 0.25, 0.6], rtol=1e-14)


def test_tip_values() -> None:
    """φ_n(1) = 2(−1)^{n+1}; tip_slope = φ_n'(1)."""
    n = 12
    b = build_basis(n, [])
    k = np.arange(1, n + 1)
    np.testing.assert_allclose(b.tip, 2.0 * (-1.0) ** (k + 1), rtol=0, atol=1e-12)
    np.testing.assert_allclose(b.tip_slope, _slope(1.0, n), rtol=1e-14)


def test_phi_symmetric_and_cumulative() -> None:
    b = build_basis(6, [])
    scale = np.abs(b.Phi).max()
    np.testing.assert_allclose(
        b.Phi, np.transpose(b.Phi, (1, 0, 2)), rtol=0, atol=1e-13 * scale
    )
    # Φ_kk(s) = ∫_0^s φ_k'² is positive and grows with s
    diag = np.einsum("kkm->km", b.Phi)
    assert np.all(diag > 0) and np.all(np.diff(diag, axis=1) > 0)
    # one node against an independent fine rule on [0, s_m]
    m = b.s.size // 2
    x, w = np.polynomial.legendre.leggauss(200)
    x, w = 0.5 * b.s[m] * (x + 1.0), 0.5 * b.s[m] * w
    d = mode_shapes(x, 6, 1)[1]
    np.testing.assert_allclose(
        b.Phi[:, :, m], (d * w) @ d.T, rtol=0, atol=1e-10 * scale
    )


def test_inertia_tensor_symmetries() -> None:
    g = build_basis(3, []).inertia_tensor()
    np.testing.assert_allclose(g, g.transpose(2, 3, 0, 1), rtol=1e-13, atol=1e-12)
    np.testing.assert_allclose(g, g.transpose(1, 0, 2, 3), rtol=1e-13, atol=1e-12)


def test_linear_coupling() -> None:
    """χ_p = end_coef @ end_slopes, i.e. φ'(s⁺) − φ'(s⁻) for a span."""
    n = 5
    pairs = [_span(0.2, 0.7), _segs((0.1, 0.4, 1.0), (0.6, 0.9, -1.0))]
    b = build_basis(n, pairs)
    chi = b.linear_coupling()
    np.testing.assert_allclose(chi, b.end_coef @ b.end_slopes, rtol=1e-15)
    np.testing.assert_allclose(chi[0], _slope(0.7, n) - _slope(0.2, n), rtol=1e-12)
    seg = _slope(0.4, n) - _slope(0.1, n) - _slope(0.9, n) + _slope(0.6, n)
    np.testing.assert_allclose(chi[1], seg, rtol=1e-12, atol=1e-12)
    # a span from the clamp: φ'(0) = 0, so χ = φ'(s⁺)
    full = build_basis(n, [_span(0.0, 1.0)]).linear_coupling()
    np.testing.assert_allclose(full[0], b.tip_slope, rtol=1e-12)


def test_B_and_C_are_the_modal_integrals() -> None:
    b = build_basis(4, [])
    np.testing.assert_allclose(b.B, (b.phi * b.w) @ b.dphi.T, rtol=1e-15)
    np.testing.assert_allclose(b.C, (b.phi * b.w) @ b.ddphi.T, rtol=1e-15)
    # B + Bᵀ = φ(1)φ(1)ᵀ (integration by parts, φ(0) = 0)
    np.testing.assert_allclose(b.B + b.B.T, np.outer(b.tip, b.tip), atol=1e-10)
