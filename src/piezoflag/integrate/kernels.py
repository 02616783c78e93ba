"""Compiled hot path: right-hand side and the RK4 time loop with switching.

The equations are those of :meth:`piezoflag.system.FlagSystem.rhs` (MODEL.md
§5.3, §5.5), written with explicit loops and no allocation inside the time
loop. The loop is a fixed-step classical RK4 on a uniform grid of step ``dt``;
steps are split at every switching event (diffrax's ``made_jump`` idea: the
stage derivative is recomputed after each jump) and sub-stepped while a
resolved switch is closed (≈ π/Γ long).

Event location uses cubic Hermite interpolation of the trigger signal on the
step, built from its value and exact time derivative at both ends, so switch
times are located to O(dt⁴) (CIRCUITS.md §3.1: an O(dt) delay biases the power
at first order).

Status codes returned by :func:`integrate`: see ``STATUS_*`` below.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from piezoflag.integrate.solution import (
    STATUS_BLEW_UP,
    STATUS_DECAYED,
    STATUS_SATURATED,
    STATUS_SINGULAR,
    STATUS_STATIONARY,
    STATUS_TMAX,
)

#: Longest cycle multiplicity (period-m cycles) the saturation test looks for.
MAX_PERIOD = 4


@njit(cache=True)
def _cycle_stats(cyc, k, npair):  # pragma: no cover - compiled
    """A and P_e of the cycle ending at up-crossing k (k ≥ 1)."""
    T = cyc[k, 0] - cyc[k - 1, 0]
    A = cyc[k, 1] - cyc[k, 2]
    pe = 0.0
    for p in range(npair):
        pe += (cyc[k, 5 + p] - cyc[k - 1, 5 + p]) / T
    return A, pe


@njit(cache=True)
def _cycles_match(cyc, k, m, npair, tol):  # pragma: no cover - compiled
    """Cycle k equals cycle k − m in A and P_e to relative ``tol``."""
    A1, p1 = _cycle_stats(cyc, k, npair)
    A0, p0 = _cycle_stats(cyc, k - m, npair)
    okA = abs(A1 - A0) <= tol * abs(A1)
    okP = abs(p1 - p0) <= tol * abs(p1) or (p1 == 0.0 and p0 == 0.0)
    return okA and okP


@njit(cache=True)
def _windows_match(cyc, k, W, npair, tol):  # pragma: no cover - compiled
    """Mean A and P_e over cycles (k−W, k] and (k−2W, k−W] agree to ``tol``."""
    a1 = 0.0
    a0 = 0.0
    p1 = 0.0
    p0 = 0.0
    for i in range(W):
        A, pe = _cycle_stats(cyc, k - i, npair)
        a1 += A
        p1 += pe
        A, pe = _cycle_stats(cyc, k - W - i, npair)
        a0 += A
        p0 += pe
    okA = abs(a1 - a0) <= tol * abs(a1)
    okP = abs(p1 - p0) <= tol * abs(p1) or (p1 == 0.0 and p0 == 0.0)
    return okA and okP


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

    # linear parts (MODEL.md (6.1)): Λ⁴q/U*² + 𝓜(2Bq̇ + Cq); 𝕄 = (1+𝓜)I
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

    # drag 𝓒∫φ_i|w|w (MODEL.md §4.2), and its power −∫ẏ 𝓒|w|w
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
            # LAEBT: 𝓜∫φ_i(−½y'²R̃₁ + R̃₃) + 𝓜∫Y_i y'R̃₁   (MODEL.md (5.2))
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

    # electrodes: Δθ_p, D_p[φ_i] (MODEL.md (4.3))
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
    # alone, −𝔽_d·q̇; 𝕄_f = 𝓜I − 𝓜∫y'²φφ + 𝓜∫y'(φY + Yφ) (MODEL.md §7.2)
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
        # MODEL.md (2.4), (5.5)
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


def make_work(n_modes: int, n_quad: int, n_pairs: int, n_ends: int) -> np.ndarray:
    """Scratch array for :func:`deriv`, shape (15 + 4N + max(P, 1), ·).

    Rows: 13 node fields, Y, Z, w·Z (N rows each), one more node field, 𝕄 (N
    rows, first N columns), one row of vectors (F, rhs, electrode end values)
    and D (P rows).
    """
    rows = 15 + 4 * n_modes + max(n_pairs, 1)
    cols = max(n_quad, 2 * n_modes + 3 * max(n_ends, 1))
    return np.zeros((rows, cols))


def eval_rhs(system, x, closed=None):
    """dX/dt from the compiled :func:`deriv`, for tests and benchmarks.

    Parameters
    ----------
    system : FlagSystem
        The system (duck-typed: only its basis, scalars and pair table are read).
    x : ndarray, shape (n_state,)
        State.
    closed : array_like of bool, shape (P,), optional
        Closed resolved switches.

    Returns
    -------
    dx : ndarray, shape (n_state,)
    aux : ndarray, shape (3 max(P, 1),)
        g_p, ġ_p, Δθ_p per pair.
    """
    b = system.basis
    npair = system.n_pairs
    cl = np.zeros(max(npair, 1), dtype=np.bool_)
    if closed is not None and npair:
        cl[:npair] = np.asarray(closed, dtype=np.bool_)
    work = make_work(system.n_modes, b.w.size, npair, b.end_slopes.shape[0])
    dx = np.zeros(system.n_state)
    aux = np.zeros(3 * max(npair, 1))
    ok = deriv(
        np.asarray(x, dtype=np.float64), cl, dx, aux, *system.kernel_arrays(), work
    )
    if not ok:
        raise np.linalg.LinAlgError("singular mass matrix in the compiled RHS")
    return dx, aux


@njit(cache=True)
def _hermite(h, f0, d0, f1, d1, tau):  # pragma: no cover - compiled
    """Cubic Hermite interpolant on [0, h] and its derivative at ``tau``."""
    s = tau / h
    h00 = (1 + 2 * s) * (1 - s) ** 2
    h10 = s * (1 - s) ** 2
    h01 = s * s * (3 - 2 * s)
    h11 = s * s * (s - 1)
    val = h00 * f0 + h10 * h * d0 + h01 * f1 + h11 * h * d1
    dh00 = 6 * s * s - 6 * s
    dh10 = 3 * s * s - 4 * s + 1
    dh01 = -6 * s * s + 6 * s
    dh11 = 3 * s * s - 2 * s
    der = (dh00 * f0 + dh10 * h * d0 + dh01 * f1 + dh11 * h * d1) / h
    return val, der


@njit(cache=True)
def _hermite_root(h, f0, d0, f1, d1):  # pragma: no cover - compiled
    """Root in [0, h] of the Hermite cubic, given f0·f1 < 0 (Illinois method)."""
    a = 0.0
    b = h
    fa = f0
    fb = f1
    for _ in range(60):
        c = b - fb * (b - a) / (fb - fa)
        if not (a < c < b):
            c = 0.5 * (a + b)
        fc, _d = _hermite(h, f0, d0, f1, d1, c)
        if fc == 0.0:
            return c
        if (fc > 0) == (fb > 0):
            b = c
            fb = fc
            fa *= 0.5
        else:
            a = b
            fa = fb
            b = c
            fb = fc
        if abs(b - a) < 1e-15 * h:
            break
    return b


@njit(cache=True)
def _rk4(
    x,
    k1,
    h,
    closed,
    out,
    k2,
    k3,
    k4,
    xt,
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
    es,
    ec,
    pp,
    work,
):  # pragma: no cover - compiled
    n = x.size
    for i in range(n):
        xt[i] = x[i] + 0.5 * h * k1[i]
    if not deriv(
        xt, closed, k2, aux, sc, phi, dphi, ddphi, w, Phi, B, C, lam4, es, ec, pp, work
    ):
        return False
    for i in range(n):
        xt[i] = x[i] + 0.5 * h * k2[i]
    if not deriv(
        xt, closed, k3, aux, sc, phi, dphi, ddphi, w, Phi, B, C, lam4, es, ec, pp, work
    ):
        return False
    for i in range(n):
        xt[i] = x[i] + h * k3[i]
    if not deriv(
        xt, closed, k4, aux, sc, phi, dphi, ddphi, w, Phi, B, C, lam4, es, ec, pp, work
    ):
        return False
    for i in range(n):
        out[i] = x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
    return True


@njit(cache=True)
def integrate(
    x0,
    t0,
    dt,
    t_max,
    t_min,
    stride,
    sat_tol,
    sat_cycles,
    blowup,
    sc,
    phi,
    dphi,
    ddphi,
    w,
    Phi,
    B,
    C,
    lam4,
    es,
    ec,
    pp,
    tip,
    rec,
    rec_t,
    cyc,
    ev,
    max_events,
    stat_tol=1e-3,
    stat_window=0,
):  # pragma: no cover - compiled
    """Integrate from ``x0`` until saturation, blow-up, decay or ``t_max``.

    Parameters
    ----------
    rec, rec_t
        Output samples on the uniform grid (every ``stride`` steps):
        ``rec[k]`` is the full state, ``rec_t[k]`` its time.
    cyc
        Per-cycle records at each up-crossing of y(1, t): time, max and min of
        y(1) over the cycle ending there, interpolated accumulators, switch
        counts per pair.
    ev
        Switch log rows: time, pair, v before, v after, energy lost, kind
        (0 ideal jump, 1 closure start, 2 closure end).

    Returns
    -------
    tuple
        (status, n_rec, n_cyc, n_ev, t_end, x_end, period_m): ``period_m`` is
        the multiplicity m of a saturated period-m cycle (0 if none).
    """
    n = x0.size
    nm = phi.shape[0]
    npair = pp.shape[0]
    base = 2 * nm + 2 * npair
    n_acc = n - base
    work = np.zeros(
        (
            15 + 4 * nm + max(npair, 1),
            max(phi.shape[1], 2 * nm + 3 * max(es.shape[0], 1)),
        )
    )
    x = x0.copy()
    xn = np.empty(n)
    k1 = np.empty(n)
    k1n = np.empty(n)
    k2 = np.empty(n)
    k3 = np.empty(n)
    k4 = np.empty(n)
    xt = np.empty(n)
    aux = np.zeros(3 * max(npair, 1))
    auxn = np.zeros(3 * max(npair, 1))
    auxs = np.zeros(3 * max(npair, 1))
    closed = np.zeros(max(npair, 1), dtype=np.bool_)
    last_type = np.zeros(max(npair, 1))
    last_t = np.full(max(npair, 1), -1e300)
    last_val = np.zeros(max(npair, 1))
    last_swing = np.zeros(max(npair, 1))
    sched = np.full(max(npair, 1), np.inf)
    jsign = np.zeros(max(npair, 1))
    e_close = np.zeros(max(npair, 1))
    v_close = np.zeros(max(npair, 1))
    nsw = np.zeros(max(npair, 1))
    cand_t = np.zeros(max(npair, 1))
    cand_kind = np.zeros(max(npair, 1), dtype=np.int64)
    cand_typ = np.zeros(max(npair, 1))
    cand_val = np.zeros(max(npair, 1))
    a_first = -1.0

    t = t0
    if not deriv(
        x, closed, k1, aux, sc, phi, dphi, ddphi, w, Phi, B, C, lam4, es, ec, pp, work
    ):
        return STATUS_SINGULAR, 0, 0, 0, t, x, 0
    grid_next = min(t0 + dt, t_max)
    n_steps = 0
    n_rec = 0
    rec[0, :] = x
    rec_t[0] = t
    n_rec = 1
    n_cyc = 0
    n_ev = 0
    conv_m = np.zeros(MAX_PERIOD + 1, dtype=np.int64)
    period_m = 0
    stationary = False
    ymax = -1e300
    ymin = 1e300
    status = STATUS_TMAX
    max_rec = rec.shape[0]
    max_cyc = cyc.shape[0]

    while t < t_max - 1e-12 * dt:
        h = grid_next - t
        any_closed = False
        for p in range(npair):
            if closed[p]:
                any_closed = True
                om_d = pp[p, _GAM] * math.sqrt(1.0 - pp[p, _ZETA] ** 2)
                hc = math.pi / om_d / pp[p, _SUB]
                if hc < h:
                    h = hc
        if not _rk4(
            x,
            k1,
            h,
            closed,
            xn,
            k2,
            k3,
            k4,
            xt,
            auxs,
            sc,
            phi,
            dphi,
            ddphi,
            w,
            Phi,
            B,
            C,
            lam4,
            es,
            ec,
            pp,
            work,
        ):
            status = STATUS_SINGULAR
            break
        if not deriv(
            xn,
            closed,
            k1n,
            auxn,
            sc,
            phi,
            dphi,
            ddphi,
            w,
            Phi,
            B,
            C,
            lam4,
            es,
            ec,
            pp,
            work,
        ):
            status = STATUS_SINGULAR
            break

        # ---- events inside (t, t + h] -----------------------------------------
        t_ev = h + 1.0
        for p in range(npair):
            cand_kind[p] = 0
            kind = int(pp[p, _KIND])
            if kind == 0:
                continue
            # resolved switch opening: j returns to zero
            if closed[p]:
                jo = x[2 * nm + npair + p]
                jn = xn[2 * nm + npair + p]
                if jsign[p] == 0.0:
                    if jn != 0.0:
                        jsign[p] = 1.0 if jn > 0 else -1.0
                elif jn * jsign[p] <= 0.0:
                    tau = _hermite_root(
                        h, jo, k1[2 * nm + npair + p], jn, k1n[2 * nm + npair + p]
                    )
                    cand_t[p] = tau
                    cand_kind[p] = 3
                    if tau < t_ev:
                        t_ev = tau
                continue
            # scheduled (delayed) switch
            if sched[p] <= t + h:
                tau = max(sched[p] - t, 0.0)
                cand_t[p] = tau
                cand_kind[p] = 2
                if tau < t_ev:
                    t_ev = tau
                continue
            # trigger: extremum of Δθ_p (zero of g) or of v_p (zero of v̇)
            if pp[p, _TRIG] < 0.5:
                s0 = aux[p]
                d0 = aux[npair + p]
                s1 = auxn[p]
                d1 = auxn[npair + p]
            else:
                s0 = k1[2 * nm + p]
                s1 = k1n[2 * nm + p]
                d0 = -s0 / pp[p, _BETA] - pp[p, _KC] / pp[p, _ELL] * aux[npair + p]
                d1 = -s1 / pp[p, _BETA] - pp[p, _KC] / pp[p, _ELL] * auxn[npair + p]
            if s0 * s1 < 0.0 or (s1 == 0.0 and s0 != 0.0):
                typ = 1.0 if s0 > 0.0 else -1.0  # +1 maximum, −1 minimum
                tau = _hermite_root(h, s0, d0, s1, d1) if s1 != 0.0 else h
                # signal value at the extremum, by Hermite on (value, derivative)
                if pp[p, _TRIG] < 0.5:
                    val, _dd = _hermite(
                        h, aux[2 * npair + p], s0, auxn[2 * npair + p], s1, tau
                    )
                else:
                    val, _dd = _hermite(h, x[2 * nm + p], s0, xn[2 * nm + p], s1, tau)
                accept = typ != last_type[p]
                if accept and t + tau - last_t[p] < pp[p, _LOCK]:
                    accept = False
                if accept and last_type[p] != 0.0:
                    if (val - last_val[p]) * typ < pp[p, _HYST] * last_swing[p]:
                        accept = False
                if accept:
                    cand_t[p] = tau
                    cand_kind[p] = 1
                    cand_typ[p] = typ
                    cand_val[p] = val
                    if tau < t_ev:
                        t_ev = tau

        if t_ev <= h:
            # split the step at the earliest event
            if t_ev > 1e-14 * h:
                if not _rk4(
                    x,
                    k1,
                    t_ev,
                    closed,
                    xn,
                    k2,
                    k3,
                    k4,
                    xt,
                    auxs,
                    sc,
                    phi,
                    dphi,
                    ddphi,
                    w,
                    Phi,
                    B,
                    C,
                    lam4,
                    es,
                    ec,
                    pp,
                    work,
                ):
                    status = STATUS_SINGULAR
                    break
            else:
                for i in range(n):
                    xn[i] = x[i]
                t_ev = 0.0
            h = t_ev
            for p in range(npair):
                if cand_kind[p] == 0 or cand_t[p] > t_ev + 1e-13 * dt:
                    continue
                iv = 2 * nm + p
                if cand_kind[p] == 3:
                    # open the resolved switch at the current zero
                    xn[2 * nm + npair + p] = 0.0
                    closed[p] = False
                    jsign[p] = 0.0
                    if n_ev < max_events:
                        ev[n_ev, 0] = t + t_ev
                        ev[n_ev, 1] = p
                        ev[n_ev, 2] = v_close[p]
                        ev[n_ev, 3] = xn[iv]
                        ev[n_ev, 4] = xn[base + 2 + npair + p] - e_close[p]
                        ev[n_ev, 5] = 2
                    n_ev += 1
                    continue
                if cand_kind[p] == 1:
                    # commit the accepted extremum (alternation/hysteresis state)
                    if last_type[p] != 0.0:
                        last_swing[p] = abs(cand_val[p] - last_val[p])
                    last_type[p] = cand_typ[p]
                    last_val[p] = cand_val[p]
                    last_t[p] = t + t_ev
                    if pp[p, _DELAY] > 0.0:
                        sched[p] = t + t_ev + pp[p, _DELAY]
                        continue
                sched[p] = np.inf
                nsw[p] += 1.0
                if int(pp[p, _KIND]) == 1:
                    vb = xn[iv]
                    gi = pp[p, _GAMINV]
                    loss = 0.5 * pp[p, _ELL] * (1.0 - gi * gi) * vb * vb
                    xn[iv] = -gi * vb  # MODEL.md (5.4)
                    xn[base + 2 + npair + p] += loss
                    if n_ev < max_events:
                        ev[n_ev, 0] = t + t_ev
                        ev[n_ev, 1] = p
                        ev[n_ev, 2] = vb
                        ev[n_ev, 3] = xn[iv]
                        ev[n_ev, 4] = loss
                        ev[n_ev, 5] = 0
                    n_ev += 1
                else:
                    closed[p] = True
                    jsign[p] = 0.0
                    xn[2 * nm + npair + p] = 0.0
                    v_close[p] = xn[iv]
                    e_close[p] = xn[base + 2 + npair + p]
            if not deriv(
                xn,
                closed,
                k1n,
                auxn,
                sc,
                phi,
                dphi,
                ddphi,
                w,
                Phi,
                B,
                C,
                lam4,
                es,
                ec,
                pp,
                work,
            ):
                status = STATUS_SINGULAR
                break

        # ---- cycle bookkeeping on y(1, t) -------------------------------------
        y0 = 0.0
        yd0 = 0.0
        y1 = 0.0
        yd1 = 0.0
        for k in range(nm):
            y0 += tip[k] * x[k]
            yd0 += tip[k] * x[nm + k]
            y1 += tip[k] * xn[k]
            yd1 += tip[k] * xn[nm + k]
        if h > 0.0:
            # extremum inside the step (zero of ẏ(1)), refined by Hermite
            if yd0 * yd1 < 0.0:
                ydd0 = 0.0
                ydd1 = 0.0
                for k in range(nm):
                    ydd0 += tip[k] * k1[nm + k]
                    ydd1 += tip[k] * k1n[nm + k]
                te = _hermite_root(h, yd0, ydd0, yd1, ydd1)
                ye, _dd = _hermite(h, y0, yd0, y1, yd1, te)
                if ye > ymax:
                    ymax = ye
                if ye < ymin:
                    ymin = ye
            if y1 > ymax:
                ymax = y1
            if y1 < ymin:
                ymin = y1
            if y0 < 0.0 and y1 >= 0.0:
                tu = _hermite_root(h, y0, yd0, y1, yd1) if y1 > 0.0 else h
                if n_cyc < max_cyc:
                    cyc[n_cyc, CYC_T] = t + tu
                    cyc[n_cyc, CYC_YMAX] = ymax
                    cyc[n_cyc, CYC_YMIN] = ymin
                    for a in range(n_acc):
                        val, _dd = _hermite(
                            h,
                            x[base + a],
                            k1[base + a],
                            xn[base + a],
                            k1n[base + a],
                            tu,
                        )
                        cyc[n_cyc, 3 + a] = val
                    for p in range(npair):
                        cyc[n_cyc, 3 + n_acc + p] = nsw[p]
                    # saturation: cycle k repeats cycle k − m (m = 1 … MAX_PERIOD:
                    # period-m cycles occur at strong SSHI coupling), in A and P_e
                    if n_cyc >= 2:
                        A1 = cyc[n_cyc, 1] - cyc[n_cyc, 2]
                        A0 = cyc[n_cyc - 1, 1] - cyc[n_cyc - 1, 2]
                        for m in range(1, MAX_PERIOD + 1):
                            if n_cyc >= m + 1:
                                if _cycles_match(cyc, n_cyc, m, npair, sat_tol):
                                    conv_m[m] += 1
                                else:
                                    conv_m[m] = 0
                                if conv_m[m] >= sat_cycles * m and period_m == 0:
                                    period_m = m
                        if a_first < 0.0:
                            a_first = A1
                        elif A1 < 1e-4 * a_first and A1 < A0:
                            status = STATUS_DECAYED
                        # statistically stationary (quasi-periodic or chaotic)
                        enough = n_cyc >= 2 * stat_window + 1
                        if period_m == 0 and stat_window > 0 and enough:
                            if _windows_match(cyc, n_cyc, stat_window, npair, stat_tol):
                                stationary = True
                    n_cyc += 1
                ymax = -1e300
                ymin = 1e300

        # ---- accept the step ----------------------------------------------------
        for i in range(n):
            x[i] = xn[i]
            k1[i] = k1n[i]
        for i in range(aux.size):
            aux[i] = auxn[i]
        t += h
        bad = False
        for i in range(2 * nm):
            if not math.isfinite(x[i]) or abs(x[i]) > blowup:
                bad = True
        if bad or not math.isfinite(y1) or abs(y1) > blowup:
            status = STATUS_BLEW_UP
            break
        if abs(grid_next - t) <= 1e-9 * dt:
            t = grid_next
            n_steps += 1
            # the last step is shortened so that the run ends exactly at t_max
            on_grid = abs(t - (t0 + n_steps * dt)) <= 1e-9 * dt
            grid_next = min(t0 + (n_steps + 1) * dt, t_max)
            if on_grid and n_steps % stride == 0 and n_rec < max_rec:
                rec[n_rec, :] = x
                rec_t[n_rec] = t
                n_rec += 1
        if status == STATUS_DECAYED:
            break
        if (period_m > 0 or stationary) and t >= t_min:
            any_closed = False
            for p in range(npair):
                if closed[p] or sched[p] < np.inf:
                    any_closed = True
            if not any_closed:
                status = STATUS_SATURATED if period_m > 0 else STATUS_STATIONARY
                break
    return status, n_rec, n_cyc, n_ev, t, x, period_m
