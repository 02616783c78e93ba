"""The standard circuit: a resistive load across the electrode pair."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from piezoflag.circuits.base import (
    FloatOrArray,
    as_x,
    check_alpha_beta,
    scalar_or_array,
)
from piezoflag.circuits.hybrid import HybridCircuit

__all__ = ["StandardCircuit", "p_standard"]


@dataclass(frozen=True, kw_only=True, slots=True)
class StandardCircuit:
    """Resistive ("standard") load across an electrode pair.

    MODEL.md (2.4): dv/dt + v/β + (α/(U* ℓ)) dΔθ/dt = 0.

    Parameters
    ----------
    alpha
        Coupling α = χ/√(B c) (lineic convention, MODEL.md §9.4; equal to the
        seed's χ√(L/(BC)) for a full-length pair). Range [0, 10].
    beta
        Load tuning β = R C U∞/L with C the pair's capacitance. Range (0, 1e6].

    Examples
    --------
    >>> StandardCircuit(alpha=0.065, beta=0.9).kind
    'standard'
    """

    alpha: float
    beta: float

    kind = "standard"

    def __post_init__(self) -> None:
        check_alpha_beta(self.alpha, self.beta)
        object.__setattr__(self, "alpha", float(self.alpha))
        object.__setattr__(self, "beta", float(self.beta))

    def describe(self) -> dict[str, Any]:
        """Parameters beyond α and β, for result files (none)."""
        return {}

    def normalised_power(self, x: ArrayLike) -> FloatOrArray:
        """Weak-coupling normalised power p(x), x = βω (docs/model.md (5.7))."""
        return p_standard(x)

    def optimal_x(self) -> float:
        """The x = βω that maximises :meth:`normalised_power`: 1."""
        return 1.0

    def hybrid(self, *, u_star: float, ell: float) -> HybridCircuit:
        """This circuit's automaton on a pair of length ``ell`` (docs/model.md (5.1)).

        One mode: dv/dt = −v/β − (α/(U* ℓ)) g; harvested power ℓ v²/β.
        """
        kc = self.alpha / u_star
        flow = np.zeros((1, 2, 4))
        flow[0, 0, 0] = -1.0 / self.beta
        flow[0, 0, 2] = -(kc / ell)
        harvest = np.zeros((1, 4, 4))
        harvest[0, 0, 0] = ell / self.beta
        return HybridCircuit(
            kind=self.kind,
            modes=("load",),
            coupling=kc,
            ell=ell,
            flow=flow,
            harvest=harvest,
            loss=np.zeros((1, 4, 4)),
            max_step=np.array([np.inf]),
            energy=np.diag([ell, 0.0]),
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
        """Harvested power under θ = θ₀ sin(ωt + φ) (docs/model.md (5.7), (5.8)):
        P = α² θ₀² ω p_std(βω)/(U*² ℓ), the exact periodic state (``exact`` is
        accepted for the common interface).

        Examples
        --------
        >>> StandardCircuit(alpha=1.0, beta=1.0).closed_form(omega=1.0, theta0=1.0)
        0.25
        """
        scale = self.alpha**2 * theta0**2 * omega / (u_star**2 * ell)
        return float(scale * p_standard(self.beta * omega))

    def netlist(
        self,
        *,
        omega: float,
        theta0: float,
        u_star: float = 1.0,
        ell: float = 1.0,
        n_periods: int = 12,
    ) -> str:
        """ngspice netlist of this load under θ = θ₀ sin(ωt).

        A current source −(α/U*) θ̇ feeds C = ℓ in parallel with R = β/ℓ, so v
        obeys (5.1); ``.meas tran vsq`` is ⟨v²⟩ over the last 2 of ``n_periods``
        periods (long enough for the RC transient to die out) and P = ℓ vsq/β.
        """
        omega, ell = float(omega), float(ell)
        period = 2 * math.pi / omega
        t_stop = n_periods * period
        tmax = period / 2000
        amp = float(self.alpha / u_star * theta0 * omega)
        return f"""* standard load, prescribed theta = theta0 sin(omega t)
B1 0 v I=-{amp!r}*cos({omega!r}*time)
C1 v 0 {ell!r}
R1 v 0 {float(self.beta / ell)!r}
.options method=gear
.tran {tmax!r} {t_stop!r} 0 {tmax!r}
.meas tran vsq avg par('v(v)*v(v)') from={t_stop - 2 * period!r} to={t_stop!r}
.end
"""


def p_standard(x: ArrayLike) -> FloatOrArray:
    """Normalised power of the standard resistive (AC) load.

    CIRCUITS.md §2.1: ``p = x / (2 (1 + x²))``, with ``x = β ω`` and
    ``p = P/(α² θ₀² ω)``; maximal (1/4) at x = 1.

    Parameters
    ----------
    x
        β ω > 0, scalar or array.

    Returns
    -------
    float or ndarray
        p, same shape as ``x``.

    Examples
    --------
    >>> p_standard(1.0)
    0.25
    """
    x = as_x(x)
    return scalar_or_array(x / (2.0 * (1.0 + x * x)))
