"""The compiled right-hand side of the coupled flag–circuit system.

:func:`deriv` assembles dX/dt from the term kernels, each kept beside its
physics: :mod:`.bending`, :mod:`.fluid` (LAEBT + drag), :mod:`.piezo` (the
electrode pairs) and :mod:`piezoflag.circuits.hybrid` (each pair's circuit).
The equations are those of :meth:`piezoflag.model.system.FlagSystem.rhs`
(docs/model.md (4.5)–(4.9), (5.15)), written with explicit loops and no
allocation. The model travels as one :class:`KernelModel`.

Flop-count notes (about half the flops of the direct transcription):

* one pass over Φ_kl(s) gives both Y_l = Σ_k q_kΦ_kl and, using the
  symmetry Φ_kl = Φ_lk, ẍ₂ᵛ = −Σ_{k≤l} (2 − δ_kl) q̇_k q̇_l Φ_kl;
* the whole mass matrix is one symmetric sum of two rank-n_quad products,
  𝕄 = (1+𝓜)I + ∫ Z_i Z_l − (𝓜 + 𝓜²) ∫ y'² φ_i φ_l with Z = Y + 𝓜 y' φ
  (which expands to ∫Y_iY_l + 𝓜∫y'(φ_iY_l + φ_lY_i) − 𝓜∫y'²φ_iφ_l): the
  solid and fluid inertias are assembled together, not term by term;
* every force is a projection of four node fields (on φ, Y, φ'', φ');
* the fluid power −(𝕄_f q̈ + 𝔽_f)·q̇ is evaluated at the nodes (ẏ, ÿ, ẋ₂,
  Σ q̈_l Y_l), never forming 𝕄_f.
"""

from __future__ import annotations

import math
from collections import namedtuple
from typing import Any

import numpy as np
from numpy.typing import NDArray

from piezoflag._jit import jit, jit_fast
from piezoflag.circuits.hybrid import C_HARV, C_KC, C_LOSS, flow, quadratic
from piezoflag.model.bending import cubic_node, linear
from piezoflag.model.fluid import drag_node, laebt_node
from piezoflag.model.layout import L_BASE, L_HARV, L_J, L_SWITCH, L_V
from piezoflag.model.piezo import electrode_rates, electrode_terms

__all__ = ["KernelModel", "deriv", "make_work", "solve_inplace"]

FloatArray = NDArray[np.float64]

#: Everything the compiled kernels read besides the state: model scalars
#: (1/U*², 𝓜, 𝓒, nonlinear flag, cubic-coupling flag), the basis at the
#: nodes, the modal tables, the electrode operators, the tip values, the
#: packed circuits (one :func:`piezoflag.circuits.hybrid.pack` row per pair)
#: and the state layout's offsets.
KernelModel = namedtuple(
    "KernelModel",
    (
        "scalars phi dphi ddphi w Phi B C lam4 end_slopes end_coef tip "
        "tip_slope circuits layout trig_coef"
    ),
)

# rows of the scratch array (see make_work)
_R0 = 13


def make_work(n_modes: int, n_quad: int, n_pairs: int, n_ends: int) -> FloatArray:
    """Scratch array for :func:`deriv`, shape (15 + 4N + max(P, 1), ·).

    Rows: 13 node fields, Y, Z, w·Z (N rows each), one more node field, 𝕄 (N
    rows, first N columns), one row of vectors (F, rhs, electrode end values)
    and D (P rows).
    """
    rows = 15 + 4 * n_modes + max(n_pairs, 1)
    cols = max(n_quad, 2 * n_modes + 3 * max(n_ends, 1))
    return np.zeros((rows, cols))


@jit
def solve_inplace(A: FloatArray, b: FloatArray, n: int) -> bool:  # pragma: no cover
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


@jit_fast
def _node_fields(q: Any, qd: Any, model: Any, work: Any) -> None:  # pragma: no cover
    """y', y'', ẏ, ẏ' at the nodes (rows 0–3 of ``work``)."""
    phi, dphi, ddphi = model.phi, model.dphi, model.ddphi
    n, nq = phi.shape
    yp, ypp, yd, ydp = work[0], work[1], work[2], work[3]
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


@jit_fast
def _inextensibility(
    q: Any, qd: Any, model: Any, work: Any
) -> None:  # pragma: no cover
    """Y_l (rows R0…R0+N), ẍ₂ᵛ (row 5) and ẋ₂ (row 4): one pass over Φ."""
    Phi = model.Phi
    n, nq = model.phi.shape
    xd2, xdd2v = work[4], work[5]
    Y = work[_R0 : _R0 + n]
    for ll in range(n):
        for m in range(nq):
            Y[ll, m] = 0.0
    for m in range(nq):
        xdd2v[m] = 0.0
    # Y_l = Σ_k q_k Φ_kl and ẍ₂ᵛ by the k ≤ l half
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


@jit_fast
def _linear_forces(
    q: Any, qd: Any, model: Any, F: Any, M: Any
) -> float:  # pragma: no cover
    """F = Λ⁴q/U*² + 𝓜(2Bq̇ + Cq), 𝕄 = (1+𝓜)I; returns the linear fluid power."""
    B, C, lam4 = model.B, model.C, model.lam4
    inv_u2 = model.scalars[0]
    mc = model.scalars[1]
    n = q.shape[0]
    lin_fluid_power = 0.0
    for i in range(n):
        s1 = 0.0
        s2 = 0.0
        for jj in range(n):
            s1 += B[i, jj] * qd[jj]
            s2 += C[i, jj] * q[jj]
        ff = mc * (2.0 * s1 + s2)
        lin_fluid_power += ff * qd[i]
        F[i] = linear(inv_u2, lam4[i], q[i]) + ff
        for jj in range(n):
            M[i, jj] = 0.0
        M[i, i] = 1.0 + mc
    return lin_fluid_power


@jit_fast
def _nonlinear_forces(
    model: Any, work: Any, F: Any, M: Any
) -> float:  # pragma: no cover
    """Cubic bending, LAEBT and solid inertia into F and 𝕄; returns the fluid power.

    Expects the node fields, Y, ẋ₂, ẍ₂ᵛ and the drag weights (row 6) in ``work``.
    """
    phi, dphi, ddphi, w = model.phi, model.dphi, model.ddphi, model.w
    inv_u2 = model.scalars[0]
    mc = model.scalars[1]
    n, nq = phi.shape
    yp, ypp, yd, ydp, xd2, xdd2v = work[0], work[1], work[2], work[3], work[4], work[5]
    c_phi, c_y, c_ddphi, c_dphi = work[6], work[7], work[8], work[9]
    Y = work[_R0 : _R0 + n]
    Z = work[_R0 + n : _R0 + 2 * n]
    Zw = work[_R0 + 2 * n : _R0 + 3 * n]
    ca2 = work[_R0 + 3 * n]  # (𝓜 + 𝓜²) w y'² at the nodes
    ma = work[11]  # 𝓜 y' at the nodes (row 11 is free until _mass_fluid_power)
    fluid_power_nodes = 0.0
    cmm = mc + mc * mc
    for m in range(nq):
        wm = w[m]
        a = yp[m]
        t_phi, t_y = laebt_node(mc, wm, a, ypp[m], yd[m], ydp[m], xd2[m], xdd2v[m])
        # fluid power at the nodes: Σ_i q̇_iφ_i = ẏ, Σ_i q̇_iY_i = −ẋ₂
        fluid_power_nodes += yd[m] * t_phi - xd2[m] * t_y
        c_phi[m] += t_phi
        # solid inertia Σ G q q̇ q̇ = ∫Y_i(−ẍ₂ᵛ)
        c_y[m] = t_y - wm * xdd2v[m]
        c_ddphi[m], c_dphi[m] = cubic_node(inv_u2, wm, a, ypp[m])
        ca2[m] = cmm * wm * a * a
        ma[m] = mc * a
    # Z = Y + 𝓜 y' φ and w·Z row by row (contiguous: the loop vectorises)
    for i in range(n):
        zi, zwi, yi, phii = Z[i], Zw[i], Y[i], phi[i]
        for m in range(nq):
            z = yi[m] + ma[m] * phii[m]
            zi[m] = z
            zwi[m] = w[m] * z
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
    return fluid_power_nodes


@jit_fast
def _mass_fluid_power(
    qd: Any, qdd: Any, model: Any, work: Any, nonlinear: bool
) -> float:  # pragma: no cover
    """−𝕄_f q̈ · q̇ with 𝕄_f = 𝓜I − 𝓜∫y'²φφ + 𝓜∫y'(φY + Yφ) (docs/model.md §7.2)."""
    phi, w = model.phi, model.w
    mc = model.scalars[1]
    n, nq = phi.shape
    qdqdd = 0.0
    for i in range(n):
        qdqdd += qd[i] * qdd[i]
    mf_power: float = mc * qdqdd
    if nonlinear:
        yp, yd, xd2 = work[0], work[2], work[4]
        pw, ydd, yqdd = work[10], work[11], work[12]
        Y = work[_R0 : _R0 + n]
        for m in range(nq):
            ydd[m] = 0.0
            yqdd[m] = 0.0
        for ll in range(n):
            r = qdd[ll]
            for m in range(nq):
                ydd[m] += r * phi[ll, m]
                yqdd[m] += r * Y[ll, m]
        for m in range(nq):
            a = yp[m]
            pw[m] = 0.0
            mf_power += (
                w[m]
                * mc
                * (-a * a * yd[m] * ydd[m] + a * (yd[m] * yqdd[m] - xd2[m] * ydd[m]))
            )
    return mf_power


@jit_fast
def deriv(
    x: FloatArray,
    mode: NDArray[np.int64],
    dx: FloatArray,
    aux: FloatArray,
    model: Any,
    work: FloatArray,
) -> bool:  # pragma: no cover - compiled
    """Fill ``dx`` = dX/dt and ``aux`` = (g, ġ, Δθ, Θ̇, Θ̈, Θ) per pair (Θ the
    trigger rotation, :mod:`.piezo`); return an ok flag.

    Parameters
    ----------
    x
        State, shape (n_state,).
    mode
        Each pair's circuit mode, shape (max(P, 1),).
    dx, aux
        Outputs, shapes (n_state,) and (6 max(P, 1),).
    model
        The :class:`KernelModel`.
    work
        Scratch array of :func:`make_work`.
    """
    phi, w = model.phi, model.w
    n, nq = phi.shape
    ctab = model.circuits
    lay = model.layout
    npair = ctab.shape[0]
    ne = model.end_slopes.shape[0]
    c_drag = model.scalars[2]
    nonlinear = model.scalars[3] > 0.5
    cubic = model.scalars[4] > 0.5
    iv = lay[L_V]
    ij = lay[L_J]
    base = lay[L_BASE]
    q = x[0:n]
    qd = x[n : 2 * n]
    yp, yd, c_phi = work[0], work[2], work[6]
    M = work[_R0 + 3 * n + 1 : _R0 + 4 * n + 1, 0:n]
    vec = work[_R0 + 4 * n + 1]
    F = vec[0:n]
    qdd = vec[n : 2 * n]
    ends = vec[2 * n : 2 * n + 3 * ne]
    D = work[_R0 + 4 * n + 2 : _R0 + 4 * n + 2 + npair, 0:n]

    _node_fields(q, qd, model, work)
    lin_fluid_power = _linear_forces(q, qd, model, F, M)
    # drag 𝓒∫φ_i|w|w (docs/model.md (4.8)), and its power −∫ẏ 𝓒|w|w
    drag_power = 0.0
    for m in range(nq):
        td = drag_node(c_drag, w[m], yd[m], yp[m])
        c_phi[m] = td
        drag_power += td * yd[m]
    fluid_power_nodes = 0.0
    if nonlinear:
        _inextensibility(q, qd, model, work)
        fluid_power_nodes = _nonlinear_forces(model, work, F, M)
    else:
        for i in range(n):
            s = 0.0
            for m in range(nq):
                s += phi[i, m] * c_phi[m]
            F[i] += s
    # electrodes: Δθ_p, D_p[φ_i], g_p; the moment −(α/U*) Σ_p v_p D_p[φ_i]
    electrode_terms(
        q, qd, model.end_slopes, model.end_coef, cubic, ends, D, aux, model.trig_coef
    )
    for i in range(n):
        s = 0.0
        for p in range(npair):
            s += ctab[p, C_KC] * x[iv + p] * D[p, i]
        F[i] -= s
    # 𝕄 q̈ = −𝔽
    for i in range(n):
        qdd[i] = -F[i]
    if not solve_inplace(M, qdd, n):
        return False
    for i in range(n):
        dx[i] = qd[i]
        dx[n + i] = qdd[i]
    electrode_rates(
        qdd, model.end_slopes, model.end_coef, cubic, ends, aux, model.trig_coef
    )
    # power given to the solid by the fluid, −(𝕄_f q̈ + 𝔽_f)·q̇, and by the drag
    mf_power = _mass_fluid_power(qd, qdd, model, work, nonlinear)
    dx[base] = -(mf_power + lin_fluid_power + drag_power + fluid_power_nodes)
    dx[base + 1] = -drag_power
    # circuits: dz/dt = F[mode] w and the harvested and dissipated powers, (5.15)
    for p in range(npair):
        row = ctab[p]
        md = mode[p]
        v = x[iv + p]
        jv = x[ij + p]
        g = aux[p]
        dv, dj = flow(row, md, v, jv, g)
        dx[iv + p] = dv
        dx[ij + p] = dj
        dx[lay[L_HARV] + p] = quadratic(row, C_HARV, md, v, jv, g)
        dx[lay[L_SWITCH] + p] = quadratic(row, C_LOSS, md, v, jv, g)
    return True
