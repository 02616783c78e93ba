"""Parameter mappings: T17 (mass ratios) and T18 (lineic vs per-patch α, β)
of MODEL.md §10."""

from __future__ import annotations

import math

import numpy as np
import pytest

from piezoflag import ElectrodePair, FlagParams, FlagSystem, StandardCircuit
from piezoflag.circuits.electrode import alpha_lineic, alpha_per_patch


@pytest.mark.spec("T17")
def test_t17_mass_ratio_mapping() -> None:
    """T17: (M*, H*, C_d) → 𝓜 = (π/4)M*H*, 𝓒 = ½C_dM* (1e-12)."""
    rng = np.random.default_rng(0)
    for m, h, cd in rng.uniform(0.1, 2.0, size=(10, 3)):
        f = FlagParams(u_star=10.0, m_star=m, h_star=h, c_d=cd)
        assert f.added_mass == pytest.approx(math.pi / 4 * m * h, rel=1e-12)
        assert f.drag == pytest.approx(0.5 * cd * m, rel=1e-12)


def _rk4(f, x, dt, n):
    out = [x]
    for _ in range(n):
        k1 = f(x)
        k2 = f(x + 0.5 * dt * k1)
        k3 = f(x + 0.5 * dt * k2)
        k4 = f(x + dt * k3)
        x = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        out.append(x)
    return np.array(out)


@pytest.mark.spec("T18")
def test_t18_lineic_vs_per_patch_convention() -> None:
    """T18 (MODEL.md §9.4): per-patch α_p = α/√ℓ with v_p = √ℓ v gives the same
    trajectories as the lineic convention (1e-10).

    The per-patch equations are written independently here (linear model):
    (1+𝓜)q̈ + 2𝓜Bq̇ + (Λ⁴/U*² + 𝓜C)q + drag − (α_p/U*) χ v_p = 0 and
    v̇_p + v_p/β + (α_p/U*) χ·q̇ = 0, χ = φ'(s⁺) − φ'(s⁻).
    """
    flag = FlagParams(
        u_star=12.0,
        m_star=0.67,
        h_star=0.3,
        n_modes=5,
        nonlinear=False,
        coupling="linear",
    )
    ell, alpha, beta = 0.4, 0.5, 0.8
    pair = ElectrodePair(
        s_minus=0.2, s_plus=0.6, circuit=StandardCircuit(alpha=alpha, beta=beta)
    )
    sysm = FlagSystem(flag, (pair,))
    b = sysm.basis
    chi = b.linear_coupling()[0]
    ap = alpha_per_patch(alpha, ell)
    assert alpha_lineic(ap, ell) == pytest.approx(alpha, rel=1e-15)
    n, Mc, Cc = 5, flag.added_mass, flag.drag

    def per_patch(x):
        q, qd, vp = x[:n], x[n : 2 * n], x[2 * n]
        w = qd @ b.phi + q @ b.dphi
        F = (
            b.lam4 * q / flag.u_star**2
            + Mc * (2 * b.B @ qd + b.C @ q)
            + Cc * b.phi @ (b.w * np.abs(w) * w)
            - ap / flag.u_star * chi * vp
        )
        return np.concatenate(
            [qd, -F / (1 + Mc), [-vp / beta - ap / flag.u_star * chi @ qd]]
        )

    def lineic(x):
        return sysm.rhs(0.0, x)[: 2 * n + 1]

    x0 = np.zeros(2 * n + 1)
    x0[0], x0[n + 1], x0[2 * n] = 0.1, 0.05, 0.02
    xl0 = x0.copy()
    xl0[2 * n] = x0[2 * n] / math.sqrt(ell)  # v = v_p/√ℓ

    def lineic_full(x):
        full = np.zeros(sysm.n_state)
        full[: 2 * n + 1] = x
        return lineic(full)

    tp = _rk4(per_patch, x0, 0.01, 300)
    tl = _rk4(lineic_full, xl0, 0.01, 300)
    np.testing.assert_allclose(tl[:, : 2 * n], tp[:, : 2 * n], atol=1e-10)
    np.testing.assert_allclose(tl[:, 2 * n] * math.sqrt(ell), tp[:, 2 * n], atol=1e-10)
