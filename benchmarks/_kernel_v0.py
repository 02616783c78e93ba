"""Frozen copy of the first compiled RHS (before the flop-count work of issue #5).

Kept only so that ``benchmarks/run_all.py`` can measure the RHS lever A/B on
the same machine and load. Not used by the package.
"""

# ruff: noqa

import math

import numpy as np
from numba import njit

from _kernel_v1 import _BETA, _ELL, _GAM, _KC, _ZETA, _solve_inplace


@njit(cache=True)
def deriv_v0(
    x,
    closed,
    dx,
    aux,
    sc,
    phi,
    dphi,
    ddphi,
    w,
    Phi,
    B,
    C,
    lam4,
    end_slopes,
    end_coef,
    pp,
    work,
):  # pragma: no cover - compiled
    """Fill ``dx`` = dX/dt and ``aux`` = (g, ġ, Δθ) per pair; return ok flag.

    ``work`` is a scratch array of shape (≥ 9 + 2N, n_quad) plus matrices held
    in its first rows; see :func:`make_work`.
    """
    n = phi.shape[0]
    nq = phi.shape[1]
    npair = pp.shape[0]
    ne = end_slopes.shape[0]
    inv_u2 = sc[0]
    Mc = sc[1]
    Cc = sc[2]
    nonlinear = sc[3] > 0.5
    cubic = sc[4] > 0.5
    q = x[0:n]
    qd = x[n : 2 * n]
    v = x[2 * n : 2 * n + npair]
    jcur = x[2 * n + npair : 2 * n + 2 * npair]

    yp = work[0]
    ypp = work[1]
    yd = work[2]
    ydp = work[3]
    xd2 = work[4]
    xdd2v = work[5]
    r1t = work[6]
    tmp1 = work[7]
    tmp2 = work[8]
    Y = work[9 : 9 + n]
    Vv = work[9 + n : 9 + 2 * n]
    M = work[9 + 2 * n : 9 + 3 * n, 0:n]
    Mf = work[9 + 3 * n : 9 + 4 * n, 0:n]
    vec = work[9 + 4 * n]
    F = vec[0:n]
    Ff = vec[n : 2 * n]
    Fd = vec[2 * n : 3 * n]
    rhs = vec[3 * n : 4 * n]
    ype = vec[4 * n : 4 * n + ne]
    fac = vec[4 * n + ne : 4 * n + 2 * ne]
    ydpe = vec[4 * n + 2 * ne : 4 * n + 3 * ne]
    D = work[9 + 4 * n + 1 : 9 + 4 * n + 1 + npair, 0:n]

    for m in range(nq):
        a0 = 0.0
        a1 = 0.0
        a2 = 0.0
        a3 = 0.0
        for k in range(n):
            a0 += q[k] * dphi[k, m]
            a1 += q[k] * ddphi[k, m]
            a2 += qd[k] * phi[k, m]
            a3 += qd[k] * dphi[k, m]
        yp[m] = a0
        ypp[m] = a1
        yd[m] = a2
        ydp[m] = a3

    # linear parts (docs/model.md (7.12)) and drag 𝓒∫φ_i|w|w
    for i in range(n):
        for jj in range(n):
            M[i, jj] = 0.0
            Mf[i, jj] = 0.0
        M[i, i] = 1.0
        Mf[i, i] = Mc
        s1 = 0.0
        s2 = 0.0
        for jj in range(n):
            s1 += B[i, jj] * qd[jj]
            s2 += C[i, jj] * q[jj]
        F[i] = inv_u2 * lam4[i] * q[i]
        Ff[i] = Mc * (2.0 * s1 + s2)
    for m in range(nq):
        wv = yd[m] + yp[m]
        tmp1[m] = w[m] * Cc * abs(wv) * wv
    for i in range(n):
        s = 0.0
        for m in range(nq):
            s += phi[i, m] * tmp1[m]
        Fd[i] = s

    if nonlinear:
        for l in range(n):
            for m in range(nq):
                Y[l, m] = 0.0
                Vv[l, m] = 0.0
        for k in range(n):
            qk = q[k]
            qdk = qd[k]
            for l in range(n):
                for m in range(nq):
                    pk = Phi[k, l, m]
                    Y[l, m] += qk * pk
                    Vv[l, m] += qdk * pk
        for m in range(nq):
            s1 = 0.0
            s2 = 0.0
            for l in range(n):
                s1 += qd[l] * Y[l, m]
                s2 += qd[l] * Vv[l, m]
            xd2[m] = -s1
            xdd2v[m] = -s2
        for m in range(nq):
            wm = w[m]
            a = yp[m]
            bb = ypp[m]
            c_ = yd[m]
            d_ = ydp[m]
            r1 = 2.0 * d_ + bb
            r1t[m] = r1
            r3 = (
                -a * xdd2v[m]
                - 2.0 * d_ * xd2[m]
                - 2.0 * c_ * a * d_
                - 3.0 * c_ * a * bb
                - 0.5 * c_ * c_ * bb
                - a * a * bb
                - 2.0 * xd2[m] * bb
            )
            # LAEBT: 𝓜∫φ_i(−½y'²R̃₁ + R̃₃) + 𝓜∫Y_i y'R̃₁   (docs/model.md (4.8))
            tmp1[m] = wm * Mc * (-0.5 * a * a * r1 + r3)
            tmp2[m] = wm * Mc * a * r1
        for i in range(n):
            s = 0.0
            sb = 0.0
            ss = 0.0
            for m in range(nq):
                s += phi[i, m] * tmp1[m] + Y[i, m] * tmp2[m]
                sb += w[m] * (
                    ddphi[i, m] * ypp[m] * yp[m] * yp[m]
                    + dphi[i, m] * yp[m] * ypp[m] * ypp[m]
                )
                ss += w[m] * Y[i, m] * (-xdd2v[m])
            Ff[i] += s
            F[i] += ss + inv_u2 * sb
        # mass matrices: solid ∫Y_iY_l; fluid −𝓜∫φφy'² + 𝓜∫y'(φ_iY_l + φ_lY_i)
        for i in range(n):
            for l in range(i, n):
                s_s = 0.0
                s_f = 0.0
                for m in range(nq):
                    wm = w[m]
                    a = yp[m]
                    s_s += wm * Y[i, m] * Y[l, m]
                    s_f += wm * (
                        -Mc * a * a * phi[i, m] * phi[l, m]
                        + Mc * a * (phi[i, m] * Y[l, m] + phi[l, m] * Y[i, m])
                    )
                M[i, l] += s_s
                Mf[i, l] += s_f
                if l != i:
                    M[l, i] += s_s
                    Mf[l, i] += s_f
    for i in range(n):
        Ff[i] += Fd[i]

    # electrodes: Δθ_p, D_p[φ_i] (docs/model.md (3.5))
    for e in range(ne):
        a = 0.0
        c_ = 0.0
        for k in range(n):
            a += end_slopes[e, k] * q[k]
            c_ += end_slopes[e, k] * qd[k]
        ype[e] = a
        ydpe[e] = c_
        fac[e] = 1.0 + 0.5 * a * a if cubic else 1.0
    for p in range(npair):
        dth = 0.0
        g = 0.0
        for k in range(n):
            D[p, k] = 0.0
        for e in range(ne):
            cpe = end_coef[p, e]
            if cpe != 0.0:
                a = ype[e]
                dth += cpe * (a + a * a * a / 6.0 if cubic else a)
                g += cpe * fac[e] * ydpe[e]
                for k in range(n):
                    D[p, k] += cpe * fac[e] * end_slopes[e, k]
        aux[p] = g
        aux[2 * npair + p] = dth
    for i in range(n):
        s = 0.0
        for p in range(npair):
            s += pp[p, _KC] * v[p] * D[p, i]
        F[i] -= s  # −(α/U*) Σ_p v_p D_p[φ_i]

    # 𝕄 q̈ = −𝔽
    for i in range(n):
        rhs[i] = -(F[i] + Ff[i])
        for jj in range(n):
            M[i, jj] += Mf[i, jj]
    ok = _solve_inplace(M, rhs, n)
    if not ok:
        return False
    for i in range(n):
        dx[i] = qd[i]
        dx[n + i] = rhs[i]
    # ġ_p = Σ_e c_pe [(1 + ½y'²) ÿ'_e + y'_e ẏ'_e²]   (cubic)
    for p in range(npair):
        gd = 0.0
        for e in range(ne):
            cpe = end_coef[p, e]
            if cpe != 0.0:
                a = 0.0
                for k in range(n):
                    a += end_slopes[e, k] * rhs[k]
                if cubic:
                    gd += cpe * (fac[e] * a + ype[e] * ydpe[e] * ydpe[e])
                else:
                    gd += cpe * a
        aux[npair + p] = gd
    base = 2 * n + 2 * npair
    # power given to the solid by the fluid, −(M_f q̈ + F_f)·q̇, and by the drag alone, −F_d·q̇
    pf = 0.0
    pd = 0.0
    for i in range(n):
        s = Ff[i]
        for jj in range(n):
            s += Mf[i, jj] * rhs[jj]
        pf -= s * qd[i]
        pd -= Fd[i] * qd[i]
    dx[base] = pf
    dx[base + 1] = pd
    for p in range(npair):
        ell = pp[p, _ELL]
        beta = pp[p, _BETA]
        jp = jcur[p] if closed[p] else 0.0
        # docs/model.md (5.1), (5.5)
        dx[2 * n + p] = -v[p] / beta - pp[p, _KC] / ell * aux[p] - jp
        if closed[p]:
            gam = pp[p, _GAM]
            zeta = pp[p, _ZETA]
            dx[2 * n + npair + p] = gam * gam * v[p] - 2.0 * zeta * gam * jp
            dx[base + 2 + npair + p] = 2.0 * zeta * ell * jp * jp / gam
        else:
            dx[2 * n + npair + p] = 0.0
            dx[base + 2 + npair + p] = 0.0
        dx[base + 2 + p] = ell * v[p] * v[p] / beta
    return True
