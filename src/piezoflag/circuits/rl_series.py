"""The resonant series R–L load.

After Xia, Michelin & Doaré (Phys. Rev. Applied 3, 014009, 2015): a resistor
R and a coil L (series loss r) in series across the pair close a loop with its
capacitance C_p (docs/resonant.md (R1.2)). In MODEL's charge
Q = ℓv + (α/U*)Δθ_p the loop obeys (R2.3),
Q̈/ω0² + (β + ρ) Q̇ + Q = (α/U*) Δθ_p, and v = (Q − (α/U*)Δθ_p)/ℓ.

State of the automaton (docs/resonant.md §2.3): v, which the mechanics sees
(the pair's moment is −(α/U*) v D_p), and the loop current divided by ℓ,
j = −Q̇/ℓ. With g = dΔθ_p/dt and k = α/(U*ℓ), (R2.3) becomes the affine flow
(R2.6)::

    dv/dt = −j − k g ,   dj/dt = ω0² (v − (β + ρ) j)

Names: ``v`` the pair's voltage, ``j`` the loop current over ℓ, ``omega_0`` =
ω0, ``rho`` = ρ, ``q_l`` = Q_L = 1/(ω0ρ), ``x`` = βω, ``r`` = ω0/ω.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from piezoflag.circuits.base import FloatOrArray, as_x, scalar_or_array
from piezoflag.circuits.hybrid import HybridCircuit
from piezoflag.circuits.rl_parallel import (
    check_resonant,
    check_tuning,
    netlist_timing,
    quality_factor,
    tuning_ratio,
)

__all__ = ["RLSeriesCircuit", "p_rl_series", "rl_series_optimum"]


@dataclass(frozen=True, kw_only=True, slots=True)
class RLSeriesCircuit:
    """Resistor and coil in series across an electrode pair (resonant load).

    docs/resonant.md (R2.6): dv/dt = −j − (α/(U*ℓ)) dΔθ/dt and
    dj/dt = ω0² (v − (β + ρ) j), j = −Q̇/ℓ the loop current over ℓ. The
    resistor harvests (β/ℓ)Q̇² = βℓj², the coil loses (ρ/ℓ)Q̇² = ρℓj² and the
    circuit stores ½ℓv² + ½Q̇²/(ω0²ℓ) = ½ℓv² + ½ℓj²/ω0² (R2.4). As ω0 → ∞
    the coil is a short and the load is the standard one at β + ρ
    (docs/resonant.md §2.5).

    Parameters
    ----------
    alpha
        Coupling α, as in :class:`~piezoflag.circuits.standard.StandardCircuit`.
        Range [0, 10].
    beta
        Load tuning β = R C_p U∞/L. Range (0, 1e6].
    omega_0
        Electrical angular frequency ω0 = L/(U∞√(L_p C_p)) in flow units
        (RESONANT.md §2). Range (0, 1e4]; default 1.
    rho
        Coil series loss ρ = r C_p U∞/L. Range [0, 1e6]; default 0 (ideal coil).

    Examples
    --------
    >>> c = RLSeriesCircuit(alpha=1.0, beta=0.3, omega_0=0.9)
    >>> round(c.closed_form(omega=1.0, theta0=1.0), 10)  # (R3.2): r = 0.9, x = 0.3
    1.0343251111
    >>> RLSeriesCircuit(alpha=0.1, beta=0.1, omega_0=1.0, rho=0.1).q_l
    10.0
    """

    alpha: float
    beta: float
    omega_0: float = 1.0
    rho: float = 0.0

    kind = "rl-series"

    def __post_init__(self) -> None:
        check_resonant(self)

    @property
    def q_l(self) -> float:
        """Coil quality factor Q_L = 1/(ω0 ρ) (inf for an ideal coil)."""
        return quality_factor(self.omega_0, self.rho)

    def describe(self) -> dict[str, Any]:
        """Parameters beyond α and β, for result files."""
        return {"omega_0": self.omega_0, "rho": self.rho}

    def normalised_power(
        self, x: ArrayLike, *, omega: float | None = None
    ) -> FloatOrArray:
        """Normalised power p(x) at drive frequency ``omega`` (docs/resonant.md
        (R3.2), lossy form (R3.8)); x = βω, r = ω0/ω.

        ``omega`` is required (a ``TypeError`` says so without it): a resonant
        load has no ω-free p(x).

        Examples
        --------
        >>> c = RLSeriesCircuit(alpha=0.1, beta=1.0, omega_0=0.9)
        >>> round(c.normalised_power(0.3, omega=1.0), 10)
        1.0343251111
        """
        r = tuning_ratio(self.omega_0, omega, self.kind, "normalised_power")
        return p_rl_series(x, r, self.q_l)

    def optimal_x(self, *, omega: float | None = None) -> float:
        """The x = βω that maximises :meth:`normalised_power` at ``omega``
        (docs/resonant.md (R3.4), (R3.9)); 0 for an ideal coil tuned to ω (r = 1).

        Examples
        --------
        >>> round(RLSeriesCircuit(alpha=0.1, beta=1.0, omega_0=0.9).optimal_x(
        ...     omega=1.0), 6)
        0.234568
        """
        r = tuning_ratio(self.omega_0, omega, self.kind, "optimal_x")
        return rl_series_optimum(r, self.q_l)[0]

    def hybrid(self, *, u_star: float, ell: float) -> HybridCircuit:
        """This circuit's automaton on a pair of length ``ell`` (docs/resonant.md
        (R2.6), (R2.4)): one mode, no transitions, z = (v, j), j = −Q̇/ℓ."""
        kc = self.alpha / u_star
        w0sq = self.omega_0**2
        flow = np.zeros((1, 2, 4))
        flow[0, 0, 1] = -1.0
        flow[0, 0, 2] = -(kc / ell)
        flow[0, 1, 0] = w0sq
        flow[0, 1, 1] = -w0sq * (self.beta + self.rho)
        harvest = np.zeros((1, 4, 4))
        harvest[0, 1, 1] = self.beta * ell
        loss = np.zeros((1, 4, 4))
        loss[0, 1, 1] = self.rho * ell
        return HybridCircuit(
            kind=self.kind,
            modes=("resonant",),
            coupling=kc,
            ell=ell,
            flow=flow,
            harvest=harvest,
            loss=loss,
            max_step=np.array([np.inf]),
            energy=np.diag([ell, ell / w0sq]),
        )

    def closed_form(
        self,
        *,
        omega: float,
        theta0: float,
        u_star: float = 1.0,
        ell: float = 1.0,
        exact: bool = False,
    ) -> float:
        """Harvested power under θ = θ₀ sin(ωt + φ): P_R = α²θ₀²ω p/(U*²ℓ)
        with p of (R3.2) (ideal coil) or its lossy form (R3.8), the exact
        periodic state (``exact`` is accepted for the common interface).

        Examples
        --------
        >>> c = RLSeriesCircuit(alpha=1.0, beta=0.1, omega_0=1.0, rho=0.1)
        >>> round(c.closed_form(omega=1.0, theta0=1.0), 12)  # (R3.5): Q_L/8
        1.25
        """
        scale = self.alpha**2 * theta0**2 * omega / (u_star**2 * ell)
        return float(scale * self.normalised_power(self.beta * omega, omega=omega))

    def netlist(
        self,
        *,
        omega: float,
        theta0: float,
        u_star: float = 1.0,
        ell: float = 1.0,
        n_periods: int | None = None,
    ) -> str:
        """ngspice netlist of this load under θ = θ₀ sin(ωt), from rest
        (docs/resonant.md §6).

        A current source −(α/U*) θ̇ feeds C = ℓ, across which the loop
        R = β/ℓ, L = 1/(ℓω0²), r = ρ/ℓ closes, so that v and j = i/ℓ obey
        (R2.6). ``n_periods`` (None: from the circuit's slowest decay rate)
        periods are run; ``.meas tran vsq`` is ⟨v_R²⟩ over the last 2, v_R the
        voltage across R, and P_R = vsq/R = ℓ vsq/β.
        """
        omega, ell = float(omega), float(ell)
        flow = self.hybrid(u_star=u_star, ell=ell).flow[0]
        period, t_stop, tmax = netlist_timing(flow, omega, n_periods)
        amp = float(self.alpha / u_star * theta0 * omega)
        # an ideal coil has no series resistor (a 0-ohm element is singular)
        coil = (
            f"L1 a b {1.0 / (ell * self.omega_0**2)!r}\nRr b 0 {self.rho / ell!r}"
            if self.rho > 0.0
            else f"L1 a 0 {1.0 / (ell * self.omega_0**2)!r}"
        )
        return f"""* series R-L load, prescribed theta = theta0 sin(omega t)
B1 0 v I=-{amp!r}*cos({omega!r}*time)
C1 v 0 {ell!r}
R1 v a {float(self.beta / ell)!r}
{coil}
.options method=gear
.tran {tmax!r} {t_stop!r} 0 {tmax!r} uic
.meas tran vsq avg par('(v(v)-v(a))*(v(v)-v(a))') from={t_stop - 2 * period!r} \
to={t_stop!r}
.end
"""


def p_rl_series(x: ArrayLike, r: ArrayLike, q_l: float = math.inf) -> FloatOrArray:
    """Normalised power of the series R–L load under a prescribed sine.

    docs/resonant.md (R3.8): p = β/(2ω|Z|²) with the loop's impedance
    Z = 1/(iω) + β + ρ + iω/ω0². In x = βω, r = ω0/ω (ωρ = 1/(r Q_L))::

        p = x / (2 [(x + 1/(r Q_L))² + (1 − r⁻²)²])

    which is (R3.2) for an ideal coil.

    Parameters
    ----------
    x
        β ω > 0, scalar or array.
    r
        ω0/ω > 0, scalar or array broadcasting with ``x``.
    q_l
        Coil quality factor Q_L = 1/(ω0 ρ) in (0, inf]; default inf (ideal).

    Returns
    -------
    float or ndarray
        p, P_R = (α²Θ²ω/(U*²ℓ)) p.

    Examples
    --------
    >>> round(p_rl_series(0.3, 0.9), 10)
    1.0343251111
    >>> round(p_rl_series(0.1, 1.0, q_l=10.0), 12)
    1.25
    """
    xv = as_x(x)
    rv, q = check_tuning(r, q_l)
    p = xv / (2.0 * ((xv + 1.0 / (rv * q)) ** 2 + (1.0 - 1.0 / (rv * rv)) ** 2))
    return scalar_or_array(p)


def rl_series_optimum(r: float, q_l: float = math.inf) -> tuple[float, float]:
    """Optimum over β at fixed ω0 and ω of the series R–L load (docs/resonant.md
    (R3.9)).

    With z0 = a + ib = 1/(r Q_L) + i(r⁻² − 1) (the coil and capacitor
    impedance times ω), p = x/(2[(x + a)² + b²]), maximal at x = |z0|::

        x_opt = |z0| ,   p_max = 1/(4(|z0| + a))

    For an ideal coil (R3.4): x_opt = |1 − r⁻²|, G = 4 p_max = r²/|r² − 1|.
    At r = 1, (R3.5): p_max = Q_L/8 exactly at β = ρ. An ideal coil at r = 1
    gives (0, inf).

    Parameters
    ----------
    r
        ω0/ω > 0.
    q_l
        Q_L in (0, inf].

    Returns
    -------
    x_opt, p_max : float

    Examples
    --------
    >>> [round(v, 6) for v in rl_series_optimum(0.9)]
    [0.234568, 1.065789]
    >>> [round(v, 12) for v in rl_series_optimum(1.0, q_l=10.0)]
    [0.1, 1.25]
    """
    rv, q = check_tuning(float(r), q_l)
    a = 1.0 / (rv * q)
    mod = math.hypot(a, 1.0 / (rv * rv) - 1.0)
    if mod == 0.0:
        return 0.0, math.inf
    return mod, 1.0 / (4.0 * (mod + a))
