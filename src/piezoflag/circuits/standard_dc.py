"""The standard rectified (DC) interface: a diode bridge onto a storage
capacitor with the load across it (docs/circuits.md §1, §2.1)."""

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
from piezoflag.circuits.bridge import bridge, check_bridge
from piezoflag.circuits.hybrid import HybridCircuit
from piezoflag.errors import check_range

__all__ = ["StandardDCCircuit", "p_standard_dc"]


def _drop_ratio(delta: ArrayLike) -> Any:
    return check_range(
        "drop_ratio",
        delta,
        low=0.0,
        hint="drop_ratio = V_d/(k Theta), the diode drop over the open-circuit "
        "voltage amplitude.",
    )


def p_standard_dc(x: ArrayLike, drop_ratio: float = 0.0) -> FloatOrArray:
    """Normalised power of the standard DC interface, c_store → ∞.

    docs/circuits.md (2.1): with δ = V_d/(kΘ) (the drop over the open-circuit
    amplitude), V_s/(kΘ) = x(2 − 4δ)/(π + 2x) and p = x (2 − 4δ)²/(π + 2x)²
    (0 once δ ≥ ½: the bridge never conducts). At δ = 0 this is the classic
    4x/(π + 2x)² (Guyomar et al. 2005; CIRCUITS.md §1.2), maximal at x = π/2
    with p = 1/(2π).

    Parameters
    ----------
    x
        β ω > 0.
    drop_ratio
        δ ≥ 0.

    Examples
    --------
    >>> round(p_standard_dc(math.pi / 2), 6), round(1 / (2 * math.pi), 6)
    (0.159155, 0.159155)
    """
    x = as_x(x)
    d = _drop_ratio(drop_ratio)
    lead = max(2.0 - 4.0 * d, 0.0)
    return scalar_or_array(x * lead**2 / (math.pi + 2.0 * x) ** 2)


@dataclass(frozen=True, kw_only=True, slots=True)
class StandardDCCircuit:
    """Full-wave diode bridge onto a storage capacitor, with the load across it.

    The bridge conducts only while |v| ≥ V_s + 2V_d (docs/circuits.md §1);
    the harvested power is the mean of ℓ V_s²/β.

    Parameters
    ----------
    alpha
        Coupling α, in [0, 10].
    beta
        Load time constant β = R C U∞/L of the load across the storage,
        relative to the pair's capacitance, in (0, 1e6].
    c_store
        Storage capacitance relative to the pair's, in [1, 1e8]; default 100
        (ripple ≈ π/(c x) of V_s; the closed forms are its c → ∞ limit, which
        finite c approaches like 1/c, docs/circuits.md §2.4).
    diode_drop
        Forward drop V_d of each diode, ≥ 0 (default 0: ideal diodes).

    Examples
    --------
    >>> c = StandardDCCircuit(alpha=1.0, beta=1.1, c_store=1e4)
    >>> round(c.closed_form(omega=1.3, theta0=0.2), 6)
    0.008343
    """

    alpha: float
    beta: float
    c_store: float = 100.0
    diode_drop: float = 0.0

    kind = "standard-dc"

    def __post_init__(self) -> None:
        check_alpha_beta(self.alpha, self.beta)
        check_bridge(self)
        for name in ("alpha", "beta"):
            object.__setattr__(self, name, float(getattr(self, name)))

    def describe(self) -> dict[str, Any]:
        """Parameters beyond α and β, for result files."""
        return {"c_store": self.c_store, "diode_drop": self.diode_drop}

    def normalised_power(self, x: ArrayLike) -> FloatOrArray:
        """Weak-coupling p(x) at c_store → ∞ and V_d → 0 (the drop scales with
        the amplitude: :meth:`closed_form` includes it)."""
        return p_standard_dc(x)

    def optimal_x(self) -> float:
        """x = π/2 (docs/circuits.md (2.1))."""
        return math.pi / 2.0

    def hybrid(self, *, u_star: float, ell: float) -> HybridCircuit:
        """The bridge automaton of docs/circuits.md (1.1)–(1.3)."""
        k = self.alpha / (u_star * ell)
        b = bridge(
            beta=self.beta,
            c_store=self.c_store,
            diode_drop=self.diode_drop,
            k=k,
            ell=ell,
        )
        return HybridCircuit(
            kind=self.kind,
            modes=b.modes,
            coupling=self.alpha / u_star,
            ell=ell,
            flow=b.flow,
            harvest=b.harvest,
            loss=b.loss,
            max_step=np.full(3, np.inf),
            energy=b.energy,
            transitions=b.transitions,
            storage=True,
        )

    def closed_form(
        self,
        *,
        omega: float,
        theta0: float,
        u_star: float = 1.0,
        ell: float = 1.0,
        exact: bool = False,
    ) -> float | None:
        """Harvested power under θ = θ₀ sin(ωt + φ) in the c_store → ∞ limit,
        with the diode drop (docs/circuits.md (2.1)): P = α²θ₀²ω p(βω, δ)/(U*²ℓ),
        δ = V_d U* ℓ/(α θ₀). ``None`` with ``exact=True`` (finite storage has
        no closed form; the error is O(1/c_store))."""
        if exact:
            return None
        k_theta = self.alpha * theta0 / (u_star * ell)
        delta = self.diode_drop / k_theta if k_theta > 0 else math.inf
        scale = self.alpha**2 * theta0**2 * omega / (u_star**2 * ell)
        if not math.isfinite(delta):
            return 0.0
        return float(scale * p_standard_dc(self.beta * omega, delta))

    def storage_voltage(
        self, *, omega: float, theta0: float, u_star: float = 1.0, ell: float = 1.0
    ) -> float:
        """V_s of the periodic state in the c_store → ∞ limit (charge balance,
        docs/circuits.md (2.1)): a good initial storage voltage for a run."""
        k_theta = self.alpha * theta0 / (u_star * ell)
        x = self.beta * omega
        return max(
            x * (2.0 * k_theta - 4.0 * self.diode_drop) / (math.pi + 2.0 * x), 0.0
        )
