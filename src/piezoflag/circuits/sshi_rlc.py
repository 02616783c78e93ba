"""Parallel SSHI with the inductive switch branch resolved in time."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from piezoflag.circuits.base import FloatOrArray, check_alpha_beta
from piezoflag.circuits.hybrid import (
    GUARD_RETURN,
    GUARD_TRIGGER,
    HybridCircuit,
    Transition,
)
from piezoflag.circuits.sshi import (
    SSHICircuit,
    inversion_from_q_i,
    p_sshi,
    sshi_optimum,
)
from piezoflag.circuits.switching import Trigger, check_switch_options, switch_law
from piezoflag.errors import check_range
from piezoflag.params.validate import check_int

__all__ = ["SSHIRLCCircuit"]


@dataclass(frozen=True, kw_only=True, slots=True)
class SSHIRLCCircuit:
    """Parallel SSHI whose inductive switch branch is resolved in time.

    While the switch is closed (MODEL.md (5.5), CIRCUITS.md §2.4):
    dv/dt = −v/β − (α/(U*ℓ)) dΔθ/dt − j and dj/dt = Γ² v − 2ζΓ j, with the
    series loss ζ = 1/√(1 + 4 Q_i²) that makes the isolated loop invert by
    exactly γ = exp(−π/(2Q_i)) (MODEL.md Decisions). The switch closes at the
    same trigger as :class:`SSHICircuit` and opens when j returns to zero.

    Parameters
    ----------
    alpha, beta, q_i, trigger, switch_delay, lockout, hysteresis
        As in :class:`SSHICircuit`.
    gamma
        Γ = L/(U∞ √(L_e C)), the non-dimensional angular frequency of the
        L_e C loop ([SSHI16] §2.1). Range [1, 1e5]; the seed uses 180.
    substeps
        RK4 sub-steps per closure (≈ π/Γ long); default 64.

    Examples
    --------
    >>> c = SSHIRLCCircuit(alpha=0.065, beta=3.0, q_i=1.9, gamma=180.0)
    >>> round(c.zeta, 6)
    0.254493
    """

    alpha: float
    beta: float
    q_i: float = 1.9
    gamma: float = 180.0
    trigger: Trigger = "pair"
    switch_delay: float = 0.0
    lockout: float = 0.0
    hysteresis: float = 0.5
    substeps: int = 64

    kind = "sshi-rlc"

    def __post_init__(self) -> None:
        check_alpha_beta(self.alpha, self.beta)
        q_i = check_range("q_i", self.q_i, low=0.0, high=1e4, low_open=True)
        gamma = check_range(
            "gamma",
            self.gamma,
            low=1.0,
            high=1e5,
            hint="Gamma = L/(U∞ sqrt(L_e C)); the resolved switch needs Gamma >> 1.",
        )
        check_switch_options(self)
        substeps = check_int("substeps", self.substeps, 4, 100000)
        # store plain Python numbers (a NumPy scalar would break JSON output)
        for name in ("alpha", "beta", "switch_delay", "lockout", "hysteresis"):
            object.__setattr__(self, name, float(getattr(self, name)))
        object.__setattr__(self, "q_i", q_i)
        object.__setattr__(self, "gamma", gamma)
        object.__setattr__(self, "substeps", substeps)

    @property
    def zeta(self) -> float:
        """Damping ratio ζ = 1/√(1 + 4 Q_i²) of the switch loop."""
        return 1.0 / math.sqrt(1.0 + 4.0 * self.q_i**2)

    @property
    def gamma_inv(self) -> float:
        """Inversion coefficient of the isolated loop, exp(−π/(2Q_i))."""
        return inversion_from_q_i(self.q_i)

    def describe(self) -> dict[str, Any]:
        """Parameters beyond α and β, for result files."""
        # the ideal circuit's description (same keys, same order), plus Γ
        ideal = SSHICircuit(
            alpha=self.alpha,
            beta=self.beta,
            q_i=self.q_i,
            trigger=self.trigger,
            switch_delay=self.switch_delay,
            lockout=self.lockout,
            hysteresis=self.hysteresis,
        )
        return {**ideal.describe(), "gamma": self.gamma, "substeps": self.substeps}

    def normalised_power(self, x: ArrayLike) -> FloatOrArray:
        """Weak-coupling normalised power at the ideal-inversion limit Γ → ∞,
        p_sshi(x, γ) (docs/model.md §5.5.5: the resolved switch exceeds it by
        ≈ 0.55 ω/Γ)."""
        return p_sshi(x, self.gamma_inv)

    def optimal_x(self) -> float:
        """The x = βω that maximises :meth:`normalised_power`."""
        return sshi_optimum(self.gamma_inv)[0]

    def hybrid(self, *, u_star: float, ell: float) -> HybridCircuit:
        """The automaton (docs/model.md (5.5)): mode ``open`` is the standard
        load; the trigger closes the switch (j = 0); while closed
        dv/dt = −v/β − (α/(U*ℓ)) g − j and dj/dt = Γ² v − 2ζΓ j, dissipating
        ℓ (2ζ/Γ) j²; the switch opens when j returns to zero. Closed steps are
        limited to π/(Γ√(1 − ζ²))/``substeps``.
        """
        kc = self.alpha / u_star
        gam, zeta = self.gamma, self.zeta
        flow = np.zeros((2, 2, 4))
        for m in (0, 1):
            flow[m, 0, 0] = -1.0 / self.beta
            flow[m, 0, 2] = -(kc / ell)
        flow[1, 0, 1] = -1.0
        flow[1, 1, 0] = gam * gam
        flow[1, 1, 1] = -(2.0 * zeta * gam)
        harvest = np.zeros((2, 4, 4))
        harvest[:, 0, 0] = ell / self.beta
        loss = np.zeros((2, 4, 4))
        loss[1, 1, 1] = 2.0 * zeta * ell / gam
        om_d = gam * math.sqrt(1.0 - zeta**2)
        clear_j = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
        return HybridCircuit(
            kind=self.kind,
            modes=("open", "closed"),
            coupling=kc,
            ell=ell,
            flow=flow,
            harvest=harvest,
            loss=loss,
            max_step=np.array([np.inf, math.pi / om_d / self.substeps]),
            energy=np.diag([ell, ell / (gam * gam)]),
            transitions=(
                Transition(source=0, target=1, guard=GUARD_TRIGGER, reset=clear_j),
                Transition(
                    source=1,
                    target=0,
                    guard=GUARD_RETURN,
                    signal=np.array([0.0, 1.0, 0.0, 0.0]),
                    reset=clear_j,
                ),
            ),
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
        """The Γ → ∞ limit of the harvested power under θ = θ₀ sin(ωt + φ): the
        ideal SSHI's closed form at this γ (:meth:`SSHICircuit.closed_form`);
        at finite Γ the power exceeds it by ≈ 0.55 ω/Γ (Q_i = 1.9,
        docs/model.md §5.5.5). ``None`` with ``exact=True`` (no closed form at
        finite Γ) or where the ideal circuit has none.

        Examples
        --------
        >>> c = SSHIRLCCircuit(alpha=1.0, beta=3.558334, q_i=1.9, gamma=180.0)
        >>> round(c.closed_form(omega=1.0, theta0=1.0), 8)
        0.47927714
        """
        if exact:
            return None
        return SSHICircuit(
            alpha=self.alpha,
            beta=self.beta,
            q_i=self.q_i,
            trigger=self.trigger,
            switch_delay=self.switch_delay,
        ).closed_form(omega=omega, theta0=theta0, u_star=u_star, ell=ell)

    def netlist(
        self,
        *,
        omega: float,
        theta0: float,
        u_star: float = 1.0,
        ell: float = 1.0,
        n_periods: int = 12,
        ron: float = 1e-4,
    ) -> str:
        """ngspice netlist under θ = θ₀ sin(ωt) (the θ trigger only): the
        resolved-loop netlist of :meth:`SSHICircuit.netlist` at this Γ
        (C = ℓ, R = β/ℓ, L = 1/(ℓΓ²), r = 2ζ/(ℓΓ) − ``ron``); P = ℓ vsq/β.
        """
        return SSHICircuit(
            alpha=self.alpha,
            beta=self.beta,
            q_i=self.q_i,
            trigger=self.trigger,
            switch_delay=self.switch_delay,
        ).netlist(
            omega=omega,
            theta0=theta0,
            u_star=u_star,
            ell=ell,
            n_periods=n_periods,
            gamma=self.gamma,
            ron=ron,
        )
