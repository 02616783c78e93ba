"""Fluid terms (model/fluid.py): the compiled LAEBT and drag node kernels
equal their NumPy twins on random node fields, to 1e-12 relative."""

from __future__ import annotations

import numpy as np
import pytest

from piezoflag.model.fluid import drag_node, drag_numpy, laebt_node, laebt_numpy
from piezoflag.model.system import FlagSystem
from piezoflag.params.flag import FlagParams

RTOL = 1e-12


def _fields(n: int, scale: float, rng: np.random.Generator) -> tuple:
    sysm = FlagSystem(FlagParams(u_star=14.5, m_star=0.67, h_star=0.3, n_modes=n))
    q, qd = scale * rng.standard_normal(n), scale * rng.standard_normal(n)
    return sysm.basis, sysm.fields(q, qd)


@pytest.mark.parametrize("scale", [0.01, 0.3, 1.5])
def test_drag_node_matches_numpy(scale: float) -> None:
    rng = np.random.default_rng(0)
    b, fl = _fields(6, scale, rng)
    c = 0.5 * 1.8 * 0.67
    yd, yp = fl["yd"], fl["yp"]
    nodes = np.array([drag_node(c, b.w[m], yd[m], yp[m]) for m in range(b.s.size)])
    wv = yd + yp
    np.testing.assert_allclose(nodes, b.w * c * np.abs(wv) * wv, rtol=RTOL, atol=0)
    ref = drag_numpy(c, b.w, b.phi, yd, yp)
    np.testing.assert_allclose(
        b.phi @ nodes, ref, rtol=RTOL, atol=RTOL * np.abs(ref).max()
    )


def test_drag_opposes_the_relative_velocity() -> None:
    """|w|w: odd in w, quadratic in its magnitude, zero without motion."""
    assert drag_node(2.0, 0.5, 0.3, 0.1) == pytest.approx(0.16, rel=1e-15)
    assert drag_node(2.0, 0.5, -0.3, -0.1) == pytest.approx(-0.16, rel=1e-15)
    assert drag_node(2.0, 0.5, 0.3, -0.3) == 0.0


@pytest.mark.parametrize("scale", [0.01, 0.3, 1.5])
def test_laebt_node_matches_numpy(scale: float) -> None:
    """Σ_m (a_m φ_i(s_m) + b_m Y_i(s_m)) with laebt_node's weights (a_m, b_m) is
    laebt_numpy's cubic LAEBT force."""
    rng = np.random.default_rng(0)
    b, fl = _fields(6, scale, rng)
    mc = 0.25 * np.pi * 0.67 * 0.3
    names = ("yp", "ypp", "yd", "ydp", "xd2", "xdd2v")
    nodes = np.array(
        [laebt_node(mc, b.w[m], *(fl[k][m] for k in names)) for m in range(b.s.size)]
    )
    assert nodes.shape == (b.s.size, 2)
    got = b.phi @ nodes[:, 0] + fl["Y"] @ nodes[:, 1]
    ref = laebt_numpy(mc, b.w, b.phi, fl["Y"], fl)
    assert ref.shape == (6,)
    np.testing.assert_allclose(got, ref, rtol=RTOL, atol=RTOL * np.abs(ref).max())


def test_laebt_scales_with_added_mass() -> None:
    rng = np.random.default_rng(0)
    b, fl = _fields(4, 0.2, rng)
    f1 = laebt_numpy(1.0, b.w, b.phi, fl["Y"], fl)
    np.testing.assert_allclose(laebt_numpy(0.3, b.w, b.phi, fl["Y"], fl), 0.3 * f1)
    assert laebt_node(0.0, 1.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6) == (0.0, 0.0)
