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
from piezoflag.circuits.bridge import SWITCH_CARD, check_netlist_args, switch_pulse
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

    def netlist(
        self,
        *,
        omega: float,
        theta0: float,
        u_star: float = 1.0,
        ell: float = 1.0,
        n_periods: int = 2,
        gamma: float | None = None,
        ron: float | None = None,
        method: str = "trap",
    ) -> str:
        """ngspice netlist under θ = θ₀ sin(ωt) (docs/circuits.md §6).

        The extraction of an ideal SECE converter, synchronously switched: at
        each extremum of θ (+ ``switch_delay``) the switch S1 joins the open
        piezo (C = ℓ) to L = 1/(ℓΓ²) (Γ = ``gamma``, default 100 ω) for the
        quarter period π/(2Γ), which moves ½ℓv² onto the coil (v → 0, current
        ℓΓ|v|); as S1 opens, S2 closes the coil onto the load R_o = 10 Z
        (Z = 1/(ℓΓ), the loop's impedance) for 30 L/R_o, which receives the
        coil's energy. The diodes of a flyback's output are replaced by this
        synchronous switch: a SPICE diode that must take the full coil
        current within one step mis-integrates the battery current
        (measured errors of 2–100 % with the steep cards), and the energy
        budget of the extraction is the same. ``ron`` (default 1e-4 Z, so
        that the switches lose ≈ 1e-4 of the energy) is each switch's
        resistance. ``.meas tran eh`` is the energy R_o receives over the
        last period (two extractions), so P = eh ω/(2π). The netlist models
        ``efficiency`` = 1. ``method``: ngspice's integrator; at Γ = 100 ω and
        ~800 steps per loop half period the extracted energy is −4.7e-4 from
        the ideal jump's with ``"trap"`` and −9.3e-4 with ``"gear"`` (BDF2
        damps the coil loop; the floor does not fall with the step).

        Examples
        --------
        >>> SECECircuit(alpha=1.0).netlist(omega=1.0, theta0=1.0)[-5:]
        '.end\\n'
        """
        if self.trigger == "voltage":
            raise ValueError(
                "netlist models the rotation triggers only (got trigger="
                f"{self.trigger!r}); a voltage-peak detector is not in the netlist."
            )
        omega, ell = float(omega), float(ell)
        check_netlist_args(n_periods, gamma, low=2)
        if method not in ("trap", "gear"):
            raise ValueError(
                f"method must be 'trap' or 'gear' (got method={method!r})."
            )
        big_gamma = 100.0 * omega if gamma is None else float(gamma)
        z_loop = 1.0 / (ell * big_gamma)
        ron = 1e-4 * z_loop if ron is None else float(ron)
        r_out = 10.0 * z_loop
        tau = 1.0 / (ell * big_gamma**2) / r_out
        period = 2.0 * math.pi / omega
        t_stop = n_periods * period
        k_theta = self.alpha * theta0 / (u_star * ell)
        edge = 1e-4 * math.pi / big_gamma
        quarter = math.pi / (2.0 * big_gamma)
        amp = float(self.alpha / u_star * theta0 * omega)
        # gear (BDF2) damps the coil loop numerically like (Γ h)²: ~800 steps
        # per loop half period keep that below 1e-3 of the energy
        tmax = math.pi / big_gamma / 800.0
        window = f"from={t_stop - period!r} to={t_stop!r}"
        close = switch_pulse(
            omega=omega, delay=self.switch_delay, width=quarter - edge, edge=edge
        )
        dump = switch_pulse(
            omega=omega,
            delay=self.switch_delay + quarter - edge,
            width=30.0 * tau,
            edge=edge,
            name="dump",
        )
        # v(0) = -k theta0: emptied at the minimum of theta at t = -pi/(2 omega)
        return f"""* SECE: synchronous extraction through a coil, prescribed theta
B1 0 v I=-{amp!r}*cos({omega!r}*time)
C1 v 0 {ell!r}
S1 v m ctrl 0 swmod
L1 m 0 {1.0 / (ell * big_gamma**2)!r}
S2 m o dump 0 swmod
Ro o 0 {r_out!r}
{close}{dump}{SWITCH_CARD.format(ron=ron)}
.ic v(v)={-k_theta!r}
.options method={method}
.tran {tmax!r} {t_stop!r} 0 {tmax!r} uic
.meas tran eh integ par('v(o)*v(o)/{r_out!r}') {window}
.end
"""
