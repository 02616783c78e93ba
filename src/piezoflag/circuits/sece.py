"""Synchronous electric charge extraction, SECE (docs/circuits.md §4)."""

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
from piezoflag.circuits.hybrid import (
    GUARD_TRIGGER,
    HybridCircuit,
    Transition,
    jump_loss_form,
)
from piezoflag.circuits.switching import Trigger, check_switch_options, switch_law
from piezoflag.errors import check_range

__all__ = ["SECECircuit", "p_sece"]


def p_sece(x: ArrayLike) -> FloatOrArray:
    """Normalised SECE power, p = 2/π at every load (docs/circuits.md (4.2);
    Lefeuvre et al. 2005): each extraction empties ½ℓ(2kΘ)², twice a period.

    Examples
    --------
    >>> round(p_sece(0.3), 6) == round(2 / math.pi, 6)
    True
    """
    x = as_x(x)
    return scalar_or_array(np.full_like(np.asarray(x, dtype=float), 2.0 / math.pi))


@dataclass(frozen=True, kw_only=True, slots=True)
class SECECircuit:
    """SECE: open between triggers; at each trigger all the energy on the
    piezo capacitance is extracted (v → 0), ``efficiency`` of it harvested.

    Parameters
    ----------
    alpha
        Coupling α, in [0, 10].
    beta
        The load behind the converter, in (0, 1e6]. SECE's power does not
        depend on it (docs/circuits.md §4); it is kept so that every circuit
        has the same interface, and sweeping it changes nothing.
    efficiency
        Fraction of the extracted energy the converter delivers, in (0, 1];
        the rest is booked as dissipated (default 1).
    trigger, switch_delay, lockout, hysteresis
        The switching law, as in :class:`~piezoflag.circuits.sshi.SSHICircuit`.

    Examples
    --------
    >>> c = SECECircuit(alpha=1.0)
    >>> round(c.closed_form(omega=1.3, theta0=0.2), 9) == round(
    ...     2 / math.pi * 0.04 * 1.3, 9)
    True
    """

    alpha: float
    beta: float = 1.0
    efficiency: float = 1.0
    trigger: Trigger = "pair"
    switch_delay: float = 0.0
    lockout: float = 0.0
    hysteresis: float = 0.5

    kind = "sece"

    def __post_init__(self) -> None:
        check_alpha_beta(self.alpha, self.beta)
        eff = check_range(
            "efficiency",
            self.efficiency,
            low=0.0,
            high=1.0,
            low_open=True,
            hint="the converter's efficiency: harvested/extracted energy.",
        )
        check_switch_options(self)
        for name in ("alpha", "beta", "switch_delay", "lockout", "hysteresis"):
            object.__setattr__(self, name, float(getattr(self, name)))
        object.__setattr__(self, "efficiency", float(eff))

    def describe(self) -> dict[str, Any]:
        """Parameters beyond α and β, for result files."""
        return {
            "efficiency": self.efficiency,
            "trigger": self.trigger,
            "switch_delay": self.switch_delay,
            "lockout": self.lockout,
            "hysteresis": self.hysteresis,
        }

    def normalised_power(self, x: ArrayLike) -> FloatOrArray:
        """η_c · 2/π at every x (docs/circuits.md (4.2))."""
        return self.efficiency * p_sece(x)

    def optimal_x(self) -> float:
        """Any load is optimal; x = 1 is returned (docs/circuits.md §4)."""
        return 1.0

    def hybrid(self, *, u_star: float, ell: float) -> HybridCircuit:
        """One mode, ``open`` (dv/dt = −k g); at each trigger v → 0, harvesting
        η_c ½ℓv² and dissipating (1 − η_c) ½ℓv² (docs/circuits.md (4.1))."""
        k = self.alpha / (u_star * ell)
        flow = np.zeros((1, 2, 4))
        flow[0, 0, 2] = -k
        energy = np.diag([ell, 0.0])
        reset = np.array([[0.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
        harvest = np.zeros((3, 3))
        harvest[0, 0] = 0.5 * ell * self.efficiency
        extract = Transition(
            source=0,
            target=0,
            guard=GUARD_TRIGGER,
            reset=reset,
            jump_harvest=harvest,
            jump_loss=jump_loss_form(reset, energy, harvest),
        )
        return HybridCircuit(
            kind=self.kind,
            modes=("open",),
            coupling=self.alpha / u_star,
            ell=ell,
            flow=flow,
            harvest=np.zeros((1, 4, 4)),
            loss=np.zeros((1, 4, 4)),
            max_step=np.array([np.inf]),
            energy=energy,
            transitions=(extract,),
            switch=switch_law(self),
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
        """P = η_c (2/π) α²θ₀²ω/(U*²ℓ) under θ = θ₀ sin(ωt + φ), exact for the
        triggers without delay (the open voltage peaks with θ, so the voltage
        trigger is the same switch, docs/circuits.md (4.2)); ``None`` with a
        switch delay."""
        if self.switch_delay != 0.0:
            return None
        scale = self.alpha**2 * theta0**2 * omega / (u_star**2 * ell)
        return float(self.efficiency * 2.0 / math.pi * scale)
