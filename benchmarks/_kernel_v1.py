"""Frozen copy of the compiled RHS as it was before the architecture refactor
(issue #9): one 300-line ``deriv`` with 17 positional arguments.

Kept only so that ``benchmarks/run_all.py`` can compare the right-hand side's
cost before and after the refactor in the same run. Not used by the package.
"""

# ruff: noqa

import math

import numpy as np
from numba import njit

# Columns of the pair table (see FlagSystem.pair_table).
(
    _KIND,
    _KC,
    _BETA,
    _GAMINV,
    _GAM,
    _ZETA,
    _TRIG,
    _DELAY,
    _LOCK,
    _HYST,
    _SUB,
    _ELL,
) = range(12)

# Cycle record columns.
CYC_T, CYC_YMAX, CYC_YMIN = 0, 1, 2  # then the accumulators, then switch counts


@njit(cache=True)
def _solve_inplace(A, b, n):  # pragma: no cover - compiled
    """Gaussian elimination with partial pivoting; returns False if singular."""
    for k in range(n):
        p = k
        amax = abs(A[k, k])
        for i in range(k + 1, n):
            if abs(A[i, k]) > amax:
                amax = abs(A[i, k])
                p = i
        if amax < 1e-300 or not math.isfinite(amax):
            return False
        if p != k:
            for jj in range(n):
                tmp = A[k, jj]
                A[k, jj] = A[p, jj]
                A[p, jj] = tmp
            tmp = b[k]
            b[k] = b[p]
            b[p] = tmp
        for i in range(k + 1, n):
            f = A[i, k] / A[k, k]
            if f != 0.0:
                for jj in range(k, n):
                    A[i, jj] -= f * A[k, jj]
                b[i] -= f * b[k]
    for k in range(n - 1, -1, -1):
        s = b[k]
        for jj in range(k + 1, n):
            s -= A[k, jj] * b[jj]
        b[k] = s / A[k, k]
    return True


# Reassociation and FMA contraction only (no nnan/ninf/arcp): lets the node
# reductions vectorise; results change at round-off level only.
_FAST = {"reassoc", "contract"}


@njit(cache=True, fastmath=_FAST)
def deriv(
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

    ``work`` is the scratch array of :func:`make_work`. Flop-count notes
    (issue #5; about half the flops of the direct transcription):

    * one pass over Φ_kl(s) gives both Y_l = Σ_k q_kΦ_kl and, using the
      symmetry Φ_kl = Φ_lk, ẍ₂ᵛ = −Σ_{k≤l} (2 − δ_kl) q̇_k q̇_l Φ_kl;
    * the whole mass matrix is one symmetric sum of two rank-n_quad products,
      𝕄 = (1+𝓜)I + ∫ Z_i Z_l − (𝓜 + 𝓜²) ∫ y'² φ_i φ_l with Z = Y + 𝓜 y' φ
      (which expands to ∫Y_iY_l + 𝓜∫y'(φ_iY_l + φ_lY_i) − 𝓜∫y'²φ_iφ_l);
    * every force is a projection of four node fields (on φ, Y, φ'', φ');
    * the fluid power −(𝕄_f q̈ + 𝔽_f)·q̇ is evaluated at the nodes (ẏ, ÿ, ẋ₂,
      Σ q̈_l Y_l), never forming 𝕄_f.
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
    c_phi = work[6]  # coefficient of φ_i (LAEBT + drag)
    c_y = work[7]  # coefficient of Y_i (LAEBT + solid inertia)
    c_ddphi = work[8]  # coefficient of φ_i'' (cubic bending)
    c_dphi = work[9]  # coefficient of φ_i' (cubic bending)
    pw = work[10]  # node weights of the fluid and drag powers
    ydd = work[11]  # ÿ at the nodes (after the solve)
    yqdd = work[12]  # Σ_l q̈_l Y_l at the nodes
    r0 = 13
    Y = work[r0 : r0 + n]
    Z = work[r0 + n : r0 + 2 * n]
    Zw = work[r0 + 2 * n : r0 + 3 * n]
    ca2 = work[r0 + 3 * n]  # (𝓜 + 𝓜²) w y'² at the nodes
    M = work[r0 + 3 * n + 1 : r0 + 4 * n + 1, 0:n]
    vec = work[r0 + 4 * n + 1]
    F = vec[0:n]
    rhs = vec[n : 2 * n]
    ype = vec[2 * n : 2 * n + ne]
    fac = vec[2 * n + ne : 2 * n + 2 * ne]
    ydpe = vec[2 * n + 2 * ne : 2 * n + 3 * ne]
    D = work[r0 + 4 * n + 2 : r0 + 4 * n + 2 + npair, 0:n]

    for m in range(nq):
        yp[m] = 0.0
        ypp[m] = 0.0
        yd[m] = 0.0
        ydp[m] = 0.0
    for k in range(n):
        qk = q[k]
        qdk = qd[k]
        for m in range(nq):
            yp[m] += qk * dphi[k, m]
            ypp[m] += qk * ddphi[k, m]
            yd[m] += qdk * phi[k, m]
            ydp[m] += qdk * dphi[k, m]

    # linear parts (docs/model.md (7.12)): Λ⁴q/U*² + 𝓜(2Bq̇ + Cq); 𝕄 = (1+𝓜)I
    lin_fluid_power = 0.0
    for i in range(n):
        s1 = 0.0
        s2 = 0.0
        for jj in range(n):
            s1 += B[i, jj] * qd[jj]
            s2 += C[i, jj] * q[jj]
        ff = Mc * (2.0 * s1 + s2)
        lin_fluid_power += ff * qd[i]
        F[i] = inv_u2 * lam4[i] * q[i] + ff
        for jj in range(n):
            M[i, jj] = 0.0
        M[i, i] = 1.0 + Mc

    # drag 𝓒∫φ_i|w|w (docs/model.md §2.4), and its power −∫ẏ 𝓒|w|w
    drag_power = 0.0
    for m in range(nq):
        wv = yd[m] + yp[m]
        td = w[m] * Cc * abs(wv) * wv
        c_phi[m] = td
        drag_power += td * yd[m]

    fluid_power_nodes = 0.0
    if nonlinear:
        for ll in range(n):
            for m in range(nq):
                Y[ll, m] = 0.0
        for m in range(nq):
            xdd2v[m] = 0.0
        # one pass over Φ: Y_l = Σ_k q_k Φ_kl and ẍ₂ᵛ by the k ≤ l half
        for k in range(n):
            qk = q[k]
            qdk = qd[k]
            for ll in range(n):
                pk = Phi[k, ll]
                yl = Y[ll]
                if ll > k:
                    ckl = -2.0 * qdk * qd[ll]
                    for m in range(nq):
                        p_ = pk[m]
                        yl[m] += qk * p_
                        xdd2v[m] += ckl * p_
                elif ll == k:
                    ckl = -qdk * qdk
                    for m in range(nq):
                        p_ = pk[m]
                        yl[m] += qk * p_
                        xdd2v[m] += ckl * p_
                else:
                    for m in range(nq):
                        yl[m] += qk * pk[m]
        # ẋ₂ = −Σ_l q̇_l Y_l
        for m in range(nq):
            xd2[m] = 0.0
        for ll in range(n):
            qdl = qd[ll]
            for m in range(nq):
                xd2[m] -= qdl * Y[ll, m]
        cmm = Mc + Mc * Mc
        for m in range(nq):
            wm = w[m]
            a = yp[m]
            bb = ypp[m]
            c_ = yd[m]
            d_ = ydp[m]
            r1 = 2.0 * d_ + bb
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
            t_phi = wm * Mc * (-0.5 * a * a * r1 + r3)
            t_y = wm * Mc * a * r1
            # fluid power at the nodes: Σ_i q̇_iφ_i = ẏ, Σ_i q̇_iY_i = −ẋ₂
            fluid_power_nodes += c_ * t_phi - xd2[m] * t_y
            c_phi[m] += t_phi
            # solid inertia Σ G q q̇ q̇ = ∫Y_i(−ẍ₂ᵛ)
            c_y[m] = t_y - wm * xdd2v[m]
            # bending, cubic part: ∫(φ_i'' y'' y'² + φ_i' y' y''²)/U*²
            c_ddphi[m] = inv_u2 * wm * bb * a * a
            c_dphi[m] = inv_u2 * wm * a * bb * bb
            ca2[m] = cmm * wm * a * a
            ma = Mc * a
            for i in range(n):
                z = Y[i, m] + ma * phi[i, m]
                Z[i, m] = z
                Zw[i, m] = wm * z
        for i in range(n):
            s = 0.0
            for m in range(nq):
                s += (
                    phi[i, m] * c_phi[m]
                    + Y[i, m] * c_y[m]
                    + ddphi[i, m] * c_ddphi[m]
                    + dphi[i, m] * c_dphi[m]
                )
            F[i] += s
        # 𝕄 = (1+𝓜)I + ∫ Z_i Z_l − (𝓜+𝓜²)∫ y'² φ_i φ_l   (symmetric)
        for i in range(n):
            zwi = Zw[i]
            phii = phi[i]
            for ll in range(i, n):
                zl = Z[ll]
                phil = phi[ll]
                s = 0.0
                for m in range(nq):
                    s += zwi[m] * zl[m] - ca2[m] * phii[m] * phil[m]
                M[i, ll] += s
                if ll != i:
                    M[ll, i] += s
    else:
        for i in range(n):
            s = 0.0
            for m in range(nq):
                s += phi[i, m] * c_phi[m]
            F[i] += s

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
        rhs[i] = -F[i]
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
    # power given to the solid by the fluid, −(𝕄_f q̈ + 𝔽_f)·q̇, and by the drag
    # alone, −𝔽_d·q̇; 𝕄_f = 𝓜I − 𝓜∫y'²φφ + 𝓜∫y'(φY + Yφ) (docs/model.md §7.2)
    qdqdd = 0.0
    for i in range(n):
        qdqdd += qd[i] * rhs[i]
    mf_power = Mc * qdqdd
    if nonlinear:
        for m in range(nq):
            ydd[m] = 0.0
            yqdd[m] = 0.0
        for ll in range(n):
            r = rhs[ll]
            for m in range(nq):
                ydd[m] += r * phi[ll, m]
                yqdd[m] += r * Y[ll, m]
        for m in range(nq):
            a = yp[m]
            pw[m] = 0.0
            mf_power += (
                w[m]
                * Mc
                * (-a * a * yd[m] * ydd[m] + a * (yd[m] * yqdd[m] - xd2[m] * ydd[m]))
            )
    dx[base] = -(mf_power + lin_fluid_power + drag_power + fluid_power_nodes)
    dx[base + 1] = -drag_power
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


def old_pair_table(system):
    """The pre-refactor (P, 12) pair table the frozen kernel reads."""
    tab = np.zeros((system.n_pairs, 12))
    for k, (p, c) in enumerate(zip(system.pairs, system.circuits)):
        circ = p.circuit
        tab[k, _KC] = c.coupling
        tab[k, _BETA] = circ.beta
        tab[k, _ELL] = p.length
        if hasattr(circ, "gamma") and hasattr(circ, "zeta"):
            tab[k, _GAM] = circ.gamma
            tab[k, _ZETA] = circ.zeta
    return tab


def old_kernel_arrays(system):
    """The pre-refactor positional model arrays of the frozen ``deriv``."""
    b = system.basis
    return (
        system.scalars(),
        b.phi,
        b.dphi,
        b.ddphi,
        b.w,
        b.Phi,
        b.B,
        b.C,
        b.lam4,
        b.end_slopes,
        b.end_coef,
        old_pair_table(system),
    )
