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
from piezoflag.circuits.bridge import (
    bridge,
    bridge_deck,
    check_bridge,
    ideal_storage_voltage,
)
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
    xs = as_x(x)
    d = _drop_ratio(drop_ratio)
    lead = max(2.0 - 4.0 * d, 0.0)
    return scalar_or_array(xs * lead**2 / (math.pi + 2.0 * xs) ** 2)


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
    0.008258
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

    def netlist(
        self,
        *,
        omega: float,
        theta0: float,
        u_star: float = 1.0,
        ell: float = 1.0,
        n_periods: int = 40,
        storage_v0: float | None = None,
        diode: str = "ideal",
    ) -> str:
        """ngspice netlist under θ = θ₀ sin(ωt) (docs/circuits.md §6).

        The piezo (current source −(α/U*) θ̇ into C = ℓ) feeds a bridge of
        four SPICE diodes onto C = c_store ℓ with R = β/ℓ across it
        (:func:`~piezoflag.circuits.bridge.bridge_deck`). ``diode``: ``"ideal"``
        (forward drop ≈ 5e-5), ``"realistic"`` (the 1N4148 junction) or a card
        ``"D(...)"`` (:data:`~piezoflag.circuits.bridge.DIODE_CARDS`). The storage
        starts at ``storage_v0`` (default :meth:`storage_voltage`, the c → ∞
        charge balance; the finite-c state is O(1/c) away and settles in a few
        c β); ``.meas tran vsq`` is ⟨V_s²⟩ over the last 2 of ``n_periods``
        periods and P = ℓ vsq/β. The model's ``diode_drop`` is not used: the
        card is the diode.

        Examples
        --------
        >>> c = StandardDCCircuit(alpha=1.0, beta=1.5, c_store=30.0)
        >>> c.netlist(omega=1.0, theta0=1.0).endswith(".end\\n")
        True
        """
        omega, ell = float(omega), float(ell)
        if storage_v0 is None:
            storage_v0 = ideal_storage_voltage(self, omega, theta0, u_star, ell)
        return bridge_deck(
            title="* standard DC: diode bridge onto a storage, prescribed theta",
            amp=float(self.alpha / u_star * theta0 * omega),
            omega=omega,
            ell=ell,
            beta=self.beta,
            c_store=self.c_store,
            storage_v0=float(storage_v0),
            piezo_v0=self._piezo_v0(omega, theta0, u_star, ell, float(storage_v0)),
            diode=diode,
            n_periods=n_periods,
            tmax=2.0 * math.pi / omega / 2000.0,
        )

    def _piezo_v0(
        self, omega: float, theta0: float, u_star: float, ell: float, vs0: float
    ) -> float:
        """v at t = 0 of the c → ∞ periodic state with ideal diodes and the
        storage at ``vs0`` (docs/circuits.md §6): the netlist's ``.ic``."""
        k_theta = self.alpha * theta0 / (u_star * ell)
        return float(vs0 - k_theta)
