"""The standard circuit: a resistive load across the electrode pair."""

from __future__ import annotations

from dataclasses import dataclass

from numpy.typing import ArrayLike

from piezoflag.circuits.base import (
    FloatOrArray,
    as_x,
    check_alpha_beta,
    scalar_or_array,
)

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
