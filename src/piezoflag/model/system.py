"""The coupled flag + circuits system: state layout and right-hand side.

State vector (MODEL.md §5.3)::

    X = ( q (N) | q̇ (N) | v (P) | j (P) | E_fluid, E_drag | E_harv (P) | E_switch (P) )

with q the modal amplitudes, v_p the pair voltages, j_p the switch-branch
currents of resolved SSHI pairs (zero while a switch is open), and running
integrals of the powers (fluid → solid, drag dissipation, harvested per pair,
switch losses per pair) that the time integrator carries along, so that mean
powers over whole cycles are exact to the integrator's order.

This module holds the plain NumPy implementation of the equations, used to
cross-check the compiled kernel (:mod:`piezoflag.kernels`) and as the
benchmark baseline. Symbols at the quadrature nodes: ``yp`` = y', ``ypp`` = y'',
``yd`` = ẏ, ``ydp`` = ẏ', ``xd2`` = ẋ₂, ``xdd2v`` = ẍ₂ᵛ, ``Y`` = Y_i(s).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from piezoflag.circuits.electrode import ElectrodePair
from piezoflag.circuits.sshi import SSHICircuit
from piezoflag.circuits.sshi_rlc import SSHIRLCCircuit
from piezoflag.model.galerkin import GalerkinBasis, build_basis
from piezoflag.params.flag import FlagParams

__all__ = ["FlagSystem"]

FloatArray = NDArray[np.float64]

KIND_CODES = {"standard": 0, "sshi": 1, "sshi-rlc": 2}
TRIGGER_CODES = {"theta": 0, "voltage": 1}


@dataclass(frozen=True, eq=False)
class FlagSystem:
    """A flag with its electrode pairs, ready to integrate.

    Parameters
    ----------
    flag
        Flag parameters.
    pairs
        Electrode pairs, each with its own circuit (may be empty).

    Examples
    --------
    >>> from piezoflag.params import FlagParams, ElectrodePair, StandardCircuit
    >>> sys_ = FlagSystem(FlagParams(u_star=14.5, m_star=0.67, h_star=0.3, n_modes=4),
    ...     (ElectrodePair(circuit=StandardCircuit(alpha=0.1, beta=1.0)),))
    >>> sys_.n_state
    14
    """

    flag: FlagParams
    pairs: tuple[ElectrodePair, ...] = ()
    basis: GalerkinBasis = field(init=False)

    def __post_init__(self) -> None:
        if not isinstance(self.flag, FlagParams):
            raise TypeError(
                f"flag must be a FlagParams (got {type(self.flag).__name__})."
            )
        pairs = tuple(self.pairs)
        for k, p in enumerate(pairs):
            if not isinstance(p, ElectrodePair):
                raise TypeError(
                    f"pairs[{k}] must be an ElectrodePair (got {type(p).__name__})."
                )
        object.__setattr__(self, "pairs", pairs)
        object.__setattr__(
            self, "basis", build_basis(self.flag.n_modes, pairs, self.flag.quad_nodes)
        )

    # -- layout -----------------------------------------------------------------
    @property
    def n_modes(self) -> int:
        """N."""
        return self.flag.n_modes

    @property
    def n_pairs(self) -> int:
        """Number P of electrode pairs."""
        return len(self.pairs)

    @property
    def n_state(self) -> int:
        """Length of the full state vector including the energy integrals."""
        return 2 * self.n_modes + 4 * self.n_pairs + 2

    def slices(self) -> dict[str, slice]:
        """Named slices of the state vector."""
        n, p = self.n_modes, self.n_pairs
        return {
            "q": slice(0, n),
            "qd": slice(n, 2 * n),
            "v": slice(2 * n, 2 * n + p),
            "j": slice(2 * n + p, 2 * n + 2 * p),
            "e_fluid": slice(2 * n + 2 * p, 2 * n + 2 * p + 1),
            "e_drag": slice(2 * n + 2 * p + 1, 2 * n + 2 * p + 2),
            "e_harv": slice(2 * n + 2 * p + 2, 2 * n + 3 * p + 2),
            "e_switch": slice(2 * n + 3 * p + 2, 2 * n + 4 * p + 2),
        }

    def initial_state(self, perturbation: float = 1e-3) -> FloatArray:
        """q₁(0) = ``perturbation``, everything else 0 (MODEL.md §5.4)."""
        x = np.zeros(self.n_state)
        x[0] = perturbation
        return x

    # -- packed arrays for the compiled kernel -----------------------------------
    def pair_table(self) -> FloatArray:
        """Per-pair numeric parameters, shape (P, 12), as the kernel reads them.

        Columns: kind, α/U*, β, γ, Γ, ζ, trigger, switch_delay, lockout,
        hysteresis, substeps, ℓ.
        """
        tab = np.zeros((self.n_pairs, 12))
        for k, p in enumerate(self.pairs):
            c = p.circuit
            tab[k, 0] = KIND_CODES[c.kind]
            tab[k, 1] = c.alpha / self.flag.u_star
            tab[k, 2] = c.beta
            if isinstance(c, SSHICircuit | SSHIRLCCircuit):
                tab[k, 3] = c.gamma_inv
                tab[k, 6] = TRIGGER_CODES[c.trigger]
                tab[k, 7] = c.switch_delay
                tab[k, 8] = c.lockout
                tab[k, 9] = c.hysteresis
            if isinstance(c, SSHIRLCCircuit):
                tab[k, 4] = c.gamma
                tab[k, 5] = c.zeta
                tab[k, 10] = c.substeps
            tab[k, 11] = p.length
        return tab

    def scalars(self) -> FloatArray:
        """Model scalars: 1/U*², 𝓜, 𝓒, nonlinear flag, cubic-coupling flag."""
        f = self.flag
        return np.array(
            [
                1.0 / f.u_star**2,
                f.added_mass,
                f.drag,
                1.0 if f.nonlinear else 0.0,
                1.0 if f.coupling == "cubic" else 0.0,
            ]
        )

    def kernel_arrays(self) -> tuple[FloatArray, ...]:
        """The model arrays of :func:`piezoflag.kernels.deriv`, in its order.

        ``(scalars, φ, φ', φ'', w, Φ, B, C, λ⁴, end_slopes, end_coef,
        pair_table)``: everything the compiled right-hand side reads besides
        the state, built once per integration.
        """
        b = self.basis
        return (
            self.scalars(),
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
            self.pair_table(),
        )

    # -- NumPy reference implementation ----------------------------------------
    def _fields(self, q: FloatArray, qd: FloatArray) -> dict[str, FloatArray]:
        b = self.basis
        yp = q @ b.dphi
        ypp = q @ b.ddphi
        yd = qd @ b.phi
        ydp = qd @ b.dphi
        # Y_l(s) = Σ_k q_k Φ_kl(s);  V_l(s) = Σ_k q̇_k Φ_kl(s)   (MODEL.md §5.2)
        Y = np.einsum("k,klm->lm", q, b.Phi)
        V = np.einsum("k,klm->lm", qd, b.Phi)
        xd2 = -(qd @ Y)  # ẋ₂ = −Σ q_k q̇_l Φ_kl
        xdd2v = -(qd @ V)  # ẍ₂ᵛ = −Σ q̇_k q̇_l Φ_kl
        return dict(yp=yp, ypp=ypp, yd=yd, ydp=ydp, Y=Y, xd2=xd2, xdd2v=xdd2v)

    def electrode_terms(self, q: FloatArray, qd: FloatArray) -> dict[str, FloatArray]:
        """Δθ_p, D_p[φ_i] and g_p = dΔθ_p/dt (MODEL.md (4.3)).

        Returns
        -------
        dict
            ``dtheta`` (P,), ``D`` (P, N), ``g`` (P,).
        """
        b = self.basis
        ype = b.end_slopes @ q  # y'(s_e)
        if self.flag.coupling == "cubic":
            th = ype + ype**3 / 6.0
            fac = 1.0 + 0.5 * ype**2
        else:
            th = ype
            fac = np.ones_like(ype)
        dtheta = b.end_coef @ th
        D = b.end_coef @ (fac[:, None] * b.end_slopes)
        return {"dtheta": dtheta, "D": D, "g": D @ qd}

    def mass_and_forces(
        self, q: FloatArray, qd: FloatArray, v: FloatArray
    ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]:
        """𝕄(q), 𝔽(q, q̇, v) of MODEL.md (5.1)–(5.2), split for bookkeeping.

        Returns
        -------
        M : ndarray, shape (N, N)
            Total mass matrix.
        F : ndarray, shape (N,)
            Total forcing, 𝕄 q̈ = −𝔽.
        M_fluid : ndarray, shape (N, N)
            Fluid part of 𝕄.
        F_fluid : ndarray, shape (N,)
            Fluid part of 𝔽 (reactive + drag).
        F_drag : ndarray, shape (N,)
            Drag part of 𝔽.
        """
        f, b = self.flag, self.basis
        n = self.n_modes
        Mc, Cc, inv_u2 = f.added_mass, f.drag, 1.0 / f.u_star**2
        w = b.w
        fl = self._fields(q, qd)
        yp, ypp, yd, ydp = fl["yp"], fl["ypp"], fl["yd"], fl["ydp"]
        wv = yd + yp
        # Linear parts: (1+𝓜)q̈ + 𝓜(2Bq̇ + Cq) + Λ⁴q/U*²   (MODEL.md (6.1))
        M_solid = np.eye(n)
        M_fluid = Mc * np.eye(n)
        F_solid = inv_u2 * b.lam4 * q
        F_fluid = Mc * (2.0 * b.B @ qd + b.C @ q)
        F_drag = Cc * (b.phi @ (w * np.abs(wv) * wv))  # 𝓒∫φ_i|w|w
        if f.nonlinear:
            Y, xd2, xdd2v = fl["Y"], fl["xd2"], fl["xdd2v"]
            # solid inertia: Σ G_ijkl q_j q_k = ∫Y_iY_l ; Σ G q q̇ q̇ = ∫Y_i(−ẍ₂ᵛ)
            M_solid = M_solid + (Y * w) @ Y.T
            F_solid = F_solid + Y @ (w * (-xdd2v))
            # bending, cubic part: ∫(φ_i'' y'' y'² + φ_i' y' y''²)/U*²
            F_solid = F_solid + inv_u2 * (
                b.ddphi @ (w * ypp * yp**2) + b.dphi @ (w * yp * ypp**2)
            )
            # LAEBT mass: −𝓜∫φ_iφ_l y'² + 𝓜∫y'(φ_iY_l + φ_lY_i)
            Ayp = (b.phi * (w * yp)) @ Y.T
            M_fluid = (
                M_fluid - Mc * (b.phi * (w * yp**2)) @ b.phi.T + Mc * (Ayp + Ayp.T)
            )
            R1t = 2.0 * ydp + ypp
            R3t = (
                -yp * xdd2v
                - 2.0 * ydp * xd2
                - 2.0 * yd * yp * ydp
                - 3.0 * yd * yp * ypp
                - 0.5 * yd**2 * ypp
                - yp**2 * ypp
                - 2.0 * xd2 * ypp
            )
            F_fluid = F_fluid + Mc * (
                b.phi @ (w * (-0.5 * yp**2 * R1t + R3t)) + Y @ (w * yp * R1t)
            )
        F_fluid = F_fluid + F_drag
        el = self.electrode_terms(q, qd)
        tab = self.pair_table()
        F_piezo = -(tab[:, 1] * v) @ el["D"] if self.n_pairs else np.zeros(n)
        return M_solid + M_fluid, F_solid + F_fluid + F_piezo, M_fluid, F_fluid, F_drag

    def rhs(
        self,
        t: float,
        x: FloatArray,
        closed: Sequence[bool] | NDArray[np.bool_] | None = None,
    ) -> FloatArray:
        """dX/dt for the full state (NumPy reference implementation).

        Parameters
        ----------
        t
            Time (the system is autonomous; kept for ODE-solver signatures).
        x
            State, shape (n_state,).
        closed
            Which resolved-SSHI switches are closed, shape (P,); default none.

        Returns
        -------
        ndarray, shape (n_state,)
        """
        sl = self.slices()
        q, qd, v, j = x[sl["q"]], x[sl["qd"]], x[sl["v"]], x[sl["j"]]
        M, F, M_fluid, F_fluid, F_drag = self.mass_and_forces(q, qd, v)
        qdd = np.linalg.solve(M, -F)
        tab = self.pair_table()
        el = self.electrode_terms(q, qd)
        dx = np.zeros_like(x)
        dx[sl["q"]] = qd
        dx[sl["qd"]] = qdd
        if self.n_pairs:
            ell, kc, beta = tab[:, 11], tab[:, 1], tab[:, 2]
            cl = (
                np.zeros(self.n_pairs, bool)
                if closed is None
                else np.asarray(closed, bool)
            )
            jj = np.where(cl, j, 0.0)
            # MODEL.md (2.4)/(5.5): v̇ = −v/β − (α/(U*ℓ)) dΔθ/dt − j
            dx[sl["v"]] = -v / beta - kc / ell * el["g"] - jj
            gam, zeta = tab[:, 4], tab[:, 5]
            dx[sl["j"]] = np.where(cl, gam**2 * v - 2.0 * zeta * gam * jj, 0.0)
            dx[sl["e_harv"]] = ell * v**2 / beta
            safe_g = np.where(gam > 0, gam, 1.0)
            dx[sl["e_switch"]] = np.where(cl, 2.0 * zeta * ell * jj**2 / safe_g, 0.0)
        # power given by the fluid to the solid: −(M_fluid q̈ + F_fluid)·q̇
        dx[sl["e_fluid"]] = -(M_fluid @ qdd + F_fluid) @ qd
        dx[sl["e_drag"]] = -(F_drag @ qd)
        return dx

    def energy(self, x: FloatArray) -> dict[str, float]:
        """Stored energies of the truncated system (MODEL.md §8.1-2).

        Returns
        -------
        dict
            ``kinetic`` ½Σq̇² + ½∫ẋ₂², ``elastic`` (1/(2U*²))∫y''²(1+y'²)
            (cubic model; linear model drops the y'² and ẋ₂ terms),
            ``electric`` ½Σℓ_p v_p² + ½Σℓ_p j_p²/Γ_p², and ``total``.
        """
        sl = self.slices()
        q, qd, v, j = x[sl["q"]], x[sl["qd"]], x[sl["v"]], x[sl["j"]]
        b, f = self.basis, self.flag
        fl = self._fields(q, qd)
        kin = 0.5 * qd @ qd
        ela = 0.5 / f.u_star**2 * float(b.lam4 @ q**2)
        if f.nonlinear:
            kin += 0.5 * float(b.w @ fl["xd2"] ** 2)
            ela += 0.5 / f.u_star**2 * float(b.w @ (fl["ypp"] ** 2 * fl["yp"] ** 2))
        tab = self.pair_table()
        ele = 0.0
        if self.n_pairs:
            ell, gam = tab[:, 11], tab[:, 4]
            ele = 0.5 * float(ell @ v**2)
            mask = gam > 0
            ele += 0.5 * float(np.sum(ell[mask] * j[mask] ** 2 / gam[mask] ** 2))
        return {
            "kinetic": kin,
            "elastic": ela,
            "electric": ele,
            "total": kin + ela + ele,
        }

    def tip(self, x: FloatArray) -> tuple[float, float]:
        """Trailing-edge deflection y(1) and angle θ(1) = y' + y'³/6."""
        q = x[: self.n_modes]
        yp1 = float(self.basis.tip_slope @ q)
        th = yp1 + yp1**3 / 6.0 if self.flag.nonlinear else yp1
        return float(self.basis.tip @ q), th
