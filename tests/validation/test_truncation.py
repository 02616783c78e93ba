"""T6 of MODEL.md §10 (§8.1-4): the O(ε⁵) truncation error of the cubic model.

A random modal state (q, q̇, q̈) is scaled by ε. The cubic generalised forces
of the model (reactive LAEBT and bending) are compared with the virtual work
of the *exact* forces, evaluated with exact inextensible kinematics
(x' = √(1 − y'²)) on a fine grid. Consistent O(ε³) truncation means
exact − cubic = O(ε⁵): the error ratio per halving of ε is 32 (± 4). Any sign
or factor error in R₃ (MODEL.md (4.1)) destroys this scaling.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import cumulative_simpson, simpson

from piezoflag import FlagParams, FlagSystem, mode_shapes

N = 4
S = np.linspace(0.0, 1.0, 8001)


def _cumint(f: np.ndarray) -> np.ndarray:
    return cumulative_simpson(f, x=S, initial=0.0)


def _exact_forces(q, qd, qdd):
    d = mode_shapes(S, N, 2)
    phi, dphi, ddphi = d
    yp, ypp = q @ dphi, q @ ddphi
    yd, ydp = qd @ phi, qd @ dphi
    ydd, yddp = qdd @ phi, qdd @ dphi
    xp = np.sqrt(1.0 - yp**2)
    xpp = -yp * ypp / xp
    # ẋ' = −y'ẏ'/x', ẍ' = −(ẏ'² + y'ÿ')/x' − (y'ẏ')²/x'³   (exact)
    xdp = -yp * ydp / xp
    xddp = -(ydp**2 + yp * yddp) / xp - (yp * ydp) ** 2 / xp**3
    xd, xdd = _cumint(xdp), _cumint(xddp)
    # u = ṙ − e_x ; n = (−y', x'), τ = (x', y')
    un = -yp * (xd - 1.0) + xp * yd
    ut = (xd - 1.0) * xp + yd * yp
    dun_t = -ydp * (xd - 1.0) - yp * xdd + xdp * yd + xp * ydd
    dun_s = -ypp * (xd - 1.0) - yp * xdp + xpp * yd + xp * ydp
    dut_s = xdp * xp + (xd - 1.0) * xpp + ydp * yp + yd * ypp
    kappa = ypp / xp
    Fn = -(dun_t - (dun_s * ut + un * dut_s) + 0.5 * kappa * un**2)  # 𝓜 = 1
    fx, fy = -Fn * yp, Fn * xp
    # virtual work: δy = φ_i, δx = −∫(y'/x')φ_i'  →  ∫f_yφ_i − ∫(y'/x')φ_i'∫_s^1 f_x
    tail_fx = simpson(fx, x=S) - _cumint(fx)
    reactive = np.array(
        [simpson(fy * phi[i] - (yp / xp) * dphi[i] * tail_fx, x=S) for i in range(N)]
    )
    # bending: ∫ κ δκ, δκ = (φ'/x')' = φ''/x' + φ' y' y''/x'³   (U* = 1)
    dkap = ddphi / xp + dphi * yp * ypp / xp**3
    bending = np.array([simpson(kappa * dkap[i], x=S) for i in range(N)])
    return -reactive, bending  # as left-hand-side generalised forces


def _model_forces(sysm: FlagSystem, q, qd, qdd, linear: bool = False):
    b = sysm.basis
    if linear:
        react = qdd + 2 * b.B @ qd + b.C @ q
        bend = b.lam4 * q
        return react, bend
    v = np.zeros(0)
    _M, _F, Mf, Ff, _Fd = sysm.mass_and_forces(q, qd, v)
    react = (Mf @ qdd + Ff) / sysm.flag.added_mass
    # bending alone: a vacuum, α = 0 system with U* = 1 and no solid inertia terms
    fb = FlagSystem(FlagParams(u_star=1.0, m_star=0.0, h_star=0.3, c_d=0.0, n_modes=N))
    _M2, F2, _a, _b, _c = fb.mass_and_forces(q, np.zeros(N), v)
    return react, F2  # with q̇ = 0 the vacuum forcing is the bending force only


@pytest.mark.spec("T6")
def test_t6_truncation_order() -> None:
    rng = np.random.default_rng(0)
    q0, qd0, qdd0 = (rng.normal(size=N) / np.arange(1, N + 1) ** 2 for _ in range(3))
    # 𝓜 = 1 (M* H* = 4/π), no drag: the reactive term alone
    flag = FlagParams(
        u_star=1.0, m_star=4 / np.pi / 0.5, h_star=0.5, c_d=0.0, n_modes=N, n_quad=200
    )
    sysm = FlagSystem(flag)
    eps = [0.2, 0.1, 0.05, 0.025]
    err_cubic = {"reactive": [], "bending": []}
    err_lin = {"reactive": [], "bending": []}
    for e in eps:
        q, qd, qdd = e * q0, e * qd0, e * qdd0
        ex_r, ex_b = _exact_forces(q, qd, qdd)
        cu_r, cu_b = _model_forces(sysm, q, qd, qdd)
        li_r, li_b = _model_forces(sysm, q, qd, qdd, linear=True)
        err_cubic["reactive"].append(np.linalg.norm(ex_r - cu_r))
        err_cubic["bending"].append(np.linalg.norm(ex_b - cu_b))
        err_lin["reactive"].append(np.linalg.norm(ex_r - li_r))
        err_lin["bending"].append(np.linalg.norm(ex_b - li_b))
    for term in ("reactive", "bending"):
        rc = np.array(err_cubic[term][:-1]) / np.array(err_cubic[term][1:])
        rl = np.array(err_lin[term][:-1]) / np.array(err_lin[term][1:])
        # exact − linear ~ ε³ (ratio 8), exact − cubic ~ ε⁵ (ratio 32 ± 4)
        np.testing.assert_allclose(rl[-1], 8.0, atol=1.0)
        np.testing.assert_allclose(rc[-2:], 32.0, atol=4.0)
