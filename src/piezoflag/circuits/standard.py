"""The standard circuit: a resistive load across the electrode pair."""

from __future__ import annotations

from dataclasses import dataclass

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
