"""Galerkin discretisation: modal integrals and electrode operators.

Everything the projected system (docs/model.md §4.3) needs that depends only on the
basis (the N clamped-free modes, or N − 1 modes and the static shape ψ of the
enriched basis, docs/model.md §4.4) and the electrode geometry, precomputed once:

* quadrature nodes s_m, weights w_m, mode values φ, φ', φ'' at the nodes;
* B_ij = ∫φ_iφ_j', C_ij = ∫φ_iφ_j'', λ_i⁴ (docs/model.md §4.2); the bending
  stiffness K_ij = ∫φ_i''φ_j'' stays diagonal for the enriched basis too
  (docs/model.md (4.11)), with K_NN = ∫ψ''²;
* Φ_kl(s_m) = ∫_0^{s_m} φ_k'φ_l' with its own Gauss rule on [0, s_m];
* the inertia tensor G_ijkl = ∫Φ_ijΦ_kl (tests only: at run time the solid
  inertia is evaluated as ∫Y_iY_l, which is the same contraction);
* electrode end points: Δθ_p = Σ_e c_pe θ(s_e) for the signed polarization
  function of each pair (docs/model.md §3.1, (4.3)).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from piezoflag.circuits.electrode import ElectrodePair
from piezoflag.model.modes import (
    basis_shapes,
    clamped_free_roots,
    enrichment,
    gauss_legendre,
)

__all__ = ["GalerkinBasis", "build_basis"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class GalerkinBasis:
    """Precomputed modal integrals and electrode operators.

    Attributes
    ----------
    n_modes : int
        N, the number of basis functions.
    s, w : ndarray, shape (n_quad,)
        Gauss–Legendre nodes and weights on [0, 1].
    phi, dphi, ddphi : ndarray, shape (n_modes, n_quad)
        φ, φ', φ'' at the nodes.
    lam : ndarray, shape (n_modes,)
        λ_n; for the enriched basis the last entry is (∫ψ''²)^{1/4}, so that
        ``lam4`` is the stiffness diagonal for both kinds.
    B, C : ndarray, shape (n_modes, n_modes)
        ∫φ_iφ_j' and ∫φ_iφ_j''.
    Phi : ndarray, shape (n_modes, n_modes, n_quad)
        Φ_kl(s_m).
    tip : ndarray, shape (n_modes,)
        φ_n(1) (= 2(−1)^{n+1} for a mode).
    tip_slope : ndarray, shape (n_modes,)
        φ_n'(1).
    end_slopes : ndarray, shape (n_ends, n_modes)
        φ_n'(s_e) at every electrode end point.
    end_coef : ndarray, shape (n_pairs, n_ends)
        Signed coefficients c_pe of Δθ_p = Σ_e c_pe θ(s_e).
    trig_coef : ndarray, shape (n_pairs, n_ends)
        Coefficients of each pair's trigger rotation Σ_e t_pe θ(s_e): the
        pair's own ``end_coef`` row (trigger ``"pair"``, and ``"voltage"``,
        which does not read it) or θ(1) (trigger ``"tip"``; θ(0) = 0 at the
        clamp), docs/model.md §5.4.
    ell : ndarray, shape (n_pairs,)
        Electrode lengths ℓ_p.
    kind : str
        ``"modes"`` or ``"enriched"`` (docs/model.md §4.4).
    """

    n_modes: int
    s: FloatArray
    w: FloatArray
    phi: FloatArray
    dphi: FloatArray
    ddphi: FloatArray
    lam: FloatArray
    B: FloatArray
    C: FloatArray
    Phi: FloatArray
    tip: FloatArray
    tip_slope: FloatArray
    end_slopes: FloatArray
    end_coef: FloatArray
    ell: FloatArray
    trig_coef: FloatArray
    kind: str = "modes"

    @property
    def lam4(self) -> FloatArray:
        """λ_n⁴, the diagonal of the bending stiffness K = ∫φ''φ'' (diagonal for
        both kinds of basis, docs/model.md (4.11))."""
        return self.lam**4

    def shapes(self, s: FloatArray | float, max_derivative: int = 2) -> FloatArray:
        """The basis functions and derivatives at any ``s`` ∈ [0, 1].

        Returns
        -------
        ndarray, shape (max_derivative + 1, n_modes, n_points)
            As :func:`piezoflag.model.modes.basis_shapes`: use it to rebuild
            y(s) = q · φ(s) (never :func:`~piezoflag.model.modes.mode_shapes`
            directly, which ignores the enriched shape).

        Examples
        --------
        >>> b = build_basis(3, [], basis="enriched")
        >>> b.shapes(np.array([1.0]), 1)[0, :, 0].round(6)
        array([ 2.      , -2.      ,  3.402868])
        """
        return basis_shapes(s, self.n_modes, self.kind, max_derivative)

    def stiffness(self) -> FloatArray:
        """K_ij = ∫φ_i''φ_j'' by quadrature, shape (N, N) (tests: ≈ diag(λ⁴))."""
        return (self.ddphi * self.w) @ self.ddphi.T

    def inertia_tensor(self) -> FloatArray:
        """G_ijkl = ∫_0^1 Φ_ij Φ_kl ds, shape (N, N, N, N) (docs/model.md §4.2)."""
        g: FloatArray = np.einsum("ijm,klm,m->ijkl", self.Phi, self.Phi, self.w)
        return g

    def linear_coupling(self) -> FloatArray:
        """χ_{p,i} = Σ_e c_pe φ_i'(s_e), shape (n_pairs, N) (docs/model.md (7.12))."""
        return self.end_coef @ self.end_slopes


def _cumulative_slope_products(
    n_modes: int, s_nodes: FloatArray, n_sub: int, kind: str
) -> FloatArray:
    """Φ_kl(s_m) = ∫_0^{s_m} φ_k'φ_l' ds with an n_sub-point Gauss rule per node."""
    xg, wg = np.polynomial.legendre.leggauss(n_sub)
    out = np.empty((n_modes, n_modes, s_nodes.size))
    # every node's sub-rule in one basis evaluation (one root solve, not one
    # per node: 0.043 -> 0.012 CPU s per system at N = 10, docs/speed.md §3)
    x_all = (0.5 * s_nodes[:, None] * (xg + 1.0)).ravel()
    d_all = basis_shapes(x_all, n_modes, kind, 1)[1]
    for m, sm in enumerate(s_nodes):
        wt = 0.5 * sm * wg
        d = d_all[:, m * n_sub : (m + 1) * n_sub]
        out[:, :, m] = (d * wt) @ d.T
    return out


def build_basis(
    n_modes: int,
    pairs: Sequence[ElectrodePair],
    n_quad: int | None = None,
    n_sub: int = 80,
    basis: str = "modes",
) -> GalerkinBasis:
    """Precompute the Galerkin basis for N functions and the given electrode pairs.

    Parameters
    ----------
    n_modes
        Number N of basis functions: N clamped-free modes, or N − 1 modes and
        the static shape ψ (``basis="enriched"``).
    pairs
        Electrode pairs (only their geometry is used here).
    n_quad
        Gauss–Legendre nodes on [0, 1]; default ``max(80, 12 N)``.
    n_sub
        Gauss points per node for Φ_kl (docs/model.md §4.2: about 80 is plenty).
    basis
        ``"modes"`` (the paper's) or ``"enriched"`` (docs/model.md §4.4).

    Returns
    -------
    GalerkinBasis

    Examples
    --------
    >>> b = build_basis(4, [])
    >>> np.round(b.B[0, :2], 6)
    array([ 2.      , -4.759461])
    >>> e = build_basis(4, [], basis="enriched")
    >>> K = e.stiffness()  # ∫φ_i''φ_j'': still diagonal (docs/model.md (4.11))
    >>> bool(np.allclose(K, np.diag(e.lam4), rtol=0, atol=1e-10 * K.max()))
    True
    """
    nq = n_quad if n_quad is not None else max(80, 12 * n_modes)
    s, w = gauss_legendre(nq)
    shapes = basis_shapes(s, n_modes, basis, 2)
    phi, dphi, ddphi = shapes[0], shapes[1], shapes[2]
    if basis == "modes":
        lam = clamped_free_roots(n_modes)
    else:
        # K_NN = ∫ψ''² written as λ_N⁴ so that every λ⁴ reader sees the stiffness
        k_psi = enrichment(n_modes)[2]
        lam = np.append(clamped_free_roots(n_modes - 1), k_psi**0.25)
    B = (phi * w) @ dphi.T
    C = (phi * w) @ ddphi.T
    Phi = _cumulative_slope_products(
        n_modes, s, min(n_sub, max(40, 4 * n_modes + 20)), basis
    )
    tipv = basis_shapes(np.array([1.0]), n_modes, basis, 1)
    ends: list[float] = []
    coef_rows: list[dict[int, float]] = []
    for pair in pairs:
        row: dict[int, float] = {}
        for s0, s1, sign in pair.parts:
            for pos, c in ((s1, sign), (s0, -sign)):
                if pos in ends:
                    e = ends.index(pos)
                else:
                    ends.append(pos)
                    e = len(ends) - 1
                row[e] = row.get(e, 0.0) + c
        coef_rows.append(row)
    trig_rows: list[dict[int, float]] = []
    for pair, row in zip(pairs, coef_rows, strict=True):
        if getattr(pair.circuit, "trigger", None) == "tip":
            if 1.0 not in ends:
                ends.append(1.0)
            row = {ends.index(1.0): 1.0}
        trig_rows.append(row)
    n_ends = len(ends)
    end_coef = np.zeros((len(pairs), n_ends))
    trig_coef = np.zeros((len(pairs), n_ends))
    for p, (row, trow) in enumerate(zip(coef_rows, trig_rows, strict=True)):
        for e, c in row.items():
            end_coef[p, e] = c
        for e, c in trow.items():
            trig_coef[p, e] = c
    end_slopes = (
        basis_shapes(np.array(ends), n_modes, basis, 1)[1].T
        if n_ends
        else np.zeros((0, n_modes))
    )
    ell = np.array([p.length for p in pairs], dtype=float)
    return GalerkinBasis(
        n_modes=n_modes,
        s=s,
        w=w,
        phi=phi,
        dphi=dphi,
        ddphi=ddphi,
        lam=lam,
        B=B,
        C=C,
        Phi=Phi,
        tip=tipv[0, :, 0].copy(),
        tip_slope=tipv[1, :, 0].copy(),
        end_slopes=np.ascontiguousarray(end_slopes),
        end_coef=end_coef,
        ell=ell,
        trig_coef=trig_coef,
        kind=basis,
    )
