"""SI devices: from the paper's Table 2 to the non-dimensional groups and back.

Groups ([SSHI16] §2.1, docs/model.md §1.2):

    U* = L U∞ √(μ/B),  M* = ρHL/μ,  H* = H/L,  α = χ √(L/(BC)),
    β = U∞ C/(L G) = R C U∞/L,  Γ = L/(U∞ √(L_e C)).

Scales back to SI (docs/model.md §1.1–2.3): time L/U∞, frequency U∞/L, power
μU∞³, voltage U∞ √(μ L/C), resistance R = β L/(U∞ C), inductance
L_e = (L/(U∞ Γ))²/C.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from piezoflag.circuits.electrode import ElectrodePair
from piezoflag.circuits.sshi import SSHICircuit
from piezoflag.circuits.sshi_rlc import SSHIRLCCircuit
from piezoflag.circuits.standard import StandardCircuit
from piezoflag.errors import check_range
from piezoflag.params.flag import FlagParams

__all__ = ["TABLE2", "Device"]


@dataclass(frozen=True, kw_only=True, slots=True)
class Device:
    """A piezoelectric flag harvester in SI units.

    Parameters
    ----------
    mu
        Lineic mass of the flag with its patches [kg m^-1].
    u_inf
        Flow velocity [m s^-1].
    length
        Flag length L [m].
    width
        Flag span H [m].
    bending_rigidity
        B, including the piezoelectric elements [N m^2].
    capacitance
        C of the harvesting pair [F].
    chi
        Electromechanical coupling coefficient χ [C].
    conductance
        Load conductance G [S]; give this or ``resistance``.
    resistance
        Load resistance R = 1/G [Ω].
    inductance
        Switch-branch inductance L_e [H] (SSHI only; ``None`` for none).
    q_i
        Electric quality factor of the inversion (SSHI only).
    rho_fluid
        Fluid density [kg m^-3], default 1.2 (air).
    c_d
        Drag coefficient, default 1.8.

    Examples
    --------
    >>> d = TABLE2
    >>> round(d.alpha, 4), round(d.u_star, 1), round(d.gamma_lc)
    (0.0649, 14.6, 146)
    """

    mu: float
    u_inf: float
    length: float
    width: float
    bending_rigidity: float
    capacitance: float
    chi: float
    conductance: float | None = None
    resistance: float | None = None
    inductance: float | None = None
    q_i: float | None = None
    rho_fluid: float = 1.2
    c_d: float = 1.8

    def __post_init__(self) -> None:
        for name in (
            "mu",
            "u_inf",
            "length",
            "width",
            "bending_rigidity",
            "capacitance",
            "rho_fluid",
        ):
            check_range(
                name,
                getattr(self, name),
                low=0.0,
                low_open=True,
                hint="SI units, see the Device docstring.",
            )
        check_range("chi", self.chi, low=0.0)
        check_range("c_d", self.c_d, low=0.0, high=10.0)
        if (self.conductance is None) == (self.resistance is None):
            raise ValueError(
                "give exactly one of conductance [S] or resistance [Ω] (got "
                f"conductance={self.conductance!r}, resistance={self.resistance!r})."
            )
        if self.conductance is not None:
            check_range("conductance", self.conductance, low=0.0, low_open=True)
        if self.resistance is not None:
            check_range("resistance", self.resistance, low=0.0, low_open=True)
        if self.inductance is not None:
            check_range("inductance", self.inductance, low=0.0, low_open=True)
        if self.q_i is not None:
            check_range("q_i", self.q_i, low=0.0, low_open=True)

    # -- groups -------------------------------------------------------------
    @property
    def load_conductance(self) -> float:
        """G [S]."""
        return (
            self.conductance if self.conductance is not None else 1.0 / self.resistance
        )  # type: ignore[operator]

    @property
    def u_star(self) -> float:
        """U* = L U∞ √(μ/B)."""
        return self.length * self.u_inf * math.sqrt(self.mu / self.bending_rigidity)

    @property
    def m_star(self) -> float:
        """M* = ρHL/μ."""
        return self.rho_fluid * self.width * self.length / self.mu

    @property
    def alpha(self) -> float:
        """α = χ √(L/(BC))."""
        return self.chi * math.sqrt(
            self.length / (self.bending_rigidity * self.capacitance)
        )

    @property
    def beta(self) -> float:
        """β = U∞ C/(L G)."""
        return self.u_inf * self.capacitance / (self.length * self.load_conductance)

    @property
    def gamma_lc(self) -> float:
        """Γ = L/(U∞ √(L_e C)); NaN without an inductance."""
        if self.inductance is None:
            return math.nan
        return self.length / (
            self.u_inf * math.sqrt(self.inductance * self.capacitance)
        )

    def flag_params(self, *, n_modes: int = 10) -> FlagParams:
        """The non-dimensional flag (SI inputs kept in ``dimensional``)."""
        return FlagParams.from_dimensional(
            mu=self.mu,
            u_inf=self.u_inf,
            length=self.length,
            width=self.width,
            bending_rigidity=self.bending_rigidity,
            rho_fluid=self.rho_fluid,
            c_d=self.c_d,
            n_modes=n_modes,
        )

    def pair(self, circuit: str = "standard") -> ElectrodePair:
        """The full-length harvesting pair on ``circuit`` (standard|sshi|sshi-rlc)."""
        if circuit == "standard":
            c: Any = StandardCircuit(alpha=self.alpha, beta=self.beta)
        elif circuit in ("sshi", "sshi-rlc"):
            if self.q_i is None:
                raise ValueError(f"circuit={circuit!r} needs q_i (got q_i=None).")
            if circuit == "sshi":
                c = SSHICircuit(alpha=self.alpha, beta=self.beta, q_i=self.q_i)
            else:
                if self.inductance is None:
                    raise ValueError(
                        "circuit='sshi-rlc' needs inductance [H] (got None)."
                    )
                c = SSHIRLCCircuit(
                    alpha=self.alpha, beta=self.beta, q_i=self.q_i, gamma=self.gamma_lc
                )
        else:
            raise ValueError(
                "circuit must be 'standard', 'sshi' or 'sshi-rlc' "
                f"(got circuit={circuit!r})."
            )
        return ElectrodePair(s_minus=0.0, s_plus=1.0, circuit=c)

    # -- scales back to SI --------------------------------------------------------
    def scales(self) -> dict[str, float]:
        """SI value of one non-dimensional unit of each quantity."""
        L, U, mu, C = self.length, self.u_inf, self.mu, self.capacitance
        return {
            "length_m": L,
            "time_s": L / U,
            "frequency_hz": U / L,
            "power_w": mu * U**3,
            "voltage_v": U * math.sqrt(mu * L / C),
            "energy_j": mu * U**2 * L,
        }

    def resistance_for(self, beta: float) -> float:
        """Load resistance R = β L/(U∞ C) [Ω] for a given β."""
        check_range("beta", beta, low=0.0, low_open=True)
        return beta * self.length / (self.u_inf * self.capacitance)

    def inductance_for(self, gamma: float) -> float:
        """Switch inductance L_e = (L/(U∞ Γ))²/C [H] for a given Γ."""
        check_range("gamma", gamma, low=0.0, low_open=True)
        return (self.length / (self.u_inf * gamma)) ** 2 / self.capacitance

    def to_dict(self) -> dict[str, Any]:
        """SI inputs and the derived groups."""
        si = {
            k: getattr(self, k)
            for k in (
                "mu",
                "u_inf",
                "length",
                "width",
                "bending_rigidity",
                "capacitance",
                "chi",
                "conductance",
                "resistance",
                "inductance",
                "q_i",
                "rho_fluid",
                "c_d",
            )
        }
        groups = {
            "u_star": self.u_star,
            "m_star": self.m_star,
            "h_star": self.width / self.length,
            "alpha": self.alpha,
            "beta": self.beta,
            "gamma": self.gamma_lc,
            "c_d": self.c_d,
        }
        return {"si": si, "nondimensional": groups, "scales": self.scales()}


#: The seed paper's Table 2 (measured experimental parameters), air at 1.2 kg/m³,
#: lowest load conductance of the stated range (1e-6 S).
TABLE2 = Device(
    mu=7e-3,
    u_inf=12.7,
    length=0.10,
    width=0.03,
    bending_rigidity=5.3e-5,
    capacitance=58e-9,
    chi=3.6e-7,
    conductance=1e-6,
    inductance=50e-3,
    q_i=1.9,
)
