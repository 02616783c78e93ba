"""The resonant parallel R–L load, and what both R–L circuits share.

After Xia, Michelin & Doaré (Phys. Rev. Applied 3, 014009, 2015): a resistor
R and a coil L (series loss r) in parallel across the pair's capacitance C_p
form an electrical oscillator of angular frequency ω0 = L/(U∞√(L_pC_p)) in
flow time units (docs/resonant.md §1–§2). Per pair, with g = dΔθ_p/dt and
k = α/(U*ℓ) (docs/resonant.md (R2.1))::

    dv/dt = −v/β − j − k g ,   dj/dt = ω0² (v − ρ j)

Names: ``v`` the pair's voltage, ``j`` the coil current divided by ℓ (the
resolved-SSHI slot of the automaton), ``omega_0`` = ω0, ``rho`` = ρ the coil
loss, ``q_l`` = Q_L = 1/(ω0ρ) the coil quality factor, ``x`` = βω and
``r`` = ω0/ω the tuning ratio of a drive at angular frequency ω.

This module also holds the helpers that :mod:`.rl_series` reuses: the check of
(ω0, ρ) and the settling time of a netlist run.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from piezoflag.circuits.base import (
    FloatOrArray,
    as_x,
    check_alpha_beta,
    scalar_or_array,
)
from piezoflag.circuits.hybrid import HybridCircuit
from piezoflag.errors import check_range

__all__ = [
    "RLParallelCircuit",
    "check_resonant",
    "check_tuning",
    "netlist_timing",
    "p_rl_parallel",
    "quality_factor",
    "rl_parallel_optimum",
    "tuning_ratio",
]

#: Largest ω0 (flow units); the time-step chooser resolves 1/ω0, so larger is stiff.
OMEGA_0_MAX = 1e4
#: Settling of a netlist run: the slowest electrical mode decays by e^−18 ≈ 1.5e-8.
SETTLE_EXPONENT = 18.0
#: Most periods a netlist picks by itself (beyond: pass n_periods explicitly).
MAX_AUTO_PERIODS = 100_000


# ---------------------------------------------------------------------------
# What both R–L circuits share
# ---------------------------------------------------------------------------


def check_resonant(circuit: Any) -> None:
    """Validate and normalise α, β, ω0 and ρ of an R–L circuit in place.

    Raises
    ------
    ValueError
        One line naming the parameter, its value and its range.

    Examples
    --------
    >>> RLParallelCircuit(alpha=0.1, beta=1.0, rho=-1.0)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ValueError: rho must be in [0, 1e+06] (got rho=-1.0). rho = r C_p U∞/L is ...
    """
    check_alpha_beta(circuit.alpha, circuit.beta)
    omega_0 = check_range(
        "omega_0",
        circuit.omega_0,
        low=0.0,
        high=OMEGA_0_MAX,
        low_open=True,
        hint="omega_0 = L/(U∞ sqrt(L_p C_p)) is the circuit's angular frequency "
        "in flow units; tune it near the flapping omega (≈ 1.13 for the cubic "
        "flag at the paper's U* = 14.5).",
    )
    rho = check_range(
        "rho",
        circuit.rho,
        low=0.0,
        high=1e6,
        hint="rho = r C_p U∞/L is the coil's series loss (0: ideal coil; "
        "Q_L = 1/(omega_0 rho)).",
    )
    # plain Python floats (a NumPy scalar would break JSON output)
    object.__setattr__(circuit, "alpha", float(circuit.alpha))
    object.__setattr__(circuit, "beta", float(circuit.beta))
    object.__setattr__(circuit, "omega_0", omega_0)
    object.__setattr__(circuit, "rho", rho)


def quality_factor(omega_0: float, rho: float) -> float:
    """Coil quality factor Q_L = 1/(ω0 ρ) (docs/resonant.md §2); inf if ρ = 0.

    Examples
    --------
    >>> quality_factor(1.0, 0.1), quality_factor(2.0, 0.0)
    (10.0, inf)
    """
    return math.inf if rho == 0.0 else 1.0 / (omega_0 * rho)


def tuning_ratio(omega_0: float, omega: float | None, kind: str, what: str) -> float:
    """r = ω0/ω for ``what`` (a method name), or a clear error without ω.

    Examples
    --------
    >>> tuning_ratio(0.9, 1.0, "rl-parallel", "optimal_x")
    0.9
    >>> tuning_ratio(0.9, None, "rl-parallel", "optimal_x")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    TypeError: rl-parallel: optimal_x needs omega=, the drive's angular frequency: ...
    """
    if omega is None:
        raise TypeError(
            f"{kind}: {what} needs omega=, the drive's angular frequency: the "
            "power of a resonant load depends on r = omega_0/omega as well as on "
            "x = beta*omega (docs/resonant.md §3.4), so there is no omega-free p(x)."
        )
    omega = check_range("omega", omega, low=0.0, low_open=True)
    return omega_0 / omega


def netlist_timing(
    flow: NDArray[np.float64], omega: float, n_periods: int | None
) -> tuple[float, float, float]:
    """(period, t_stop, tmax) of a netlist run from zero initial state.

    ``n_periods`` None: enough periods for the slowest mode of the flow matrix
    A = F[:, :2] to decay by e^−18, plus the 2 measured; the step resolves
    both the drive (period/4000) and the fastest mode (1/(50|λ|max)).

    Raises
    ------
    ValueError
        For a bad ``n_periods``, or if the circuit settles so slowly that more
        than ``MAX_AUTO_PERIODS`` periods would be needed (pass ``n_periods``).

    Examples
    --------
    >>> flow = RLParallelCircuit(alpha=1.0, beta=1.0, omega_0=0.9).hybrid(
    ...     u_star=1.0, ell=1.0).flow[0]
    >>> period, t_stop, tmax = netlist_timing(flow, 1.0, None)
    >>> round(t_stop / period), tmax == period / 4000
    (8, True)
    """
    lam = np.linalg.eigvals(np.asarray(flow, dtype=float)[:, :2])
    period = 2.0 * math.pi / omega
    if n_periods is None:
        sigma = float(np.min(-lam.real))
        n_periods = 2 + math.ceil(SETTLE_EXPONENT / (sigma * period))
        if n_periods > MAX_AUTO_PERIODS:
            raise ValueError(
                f"the circuit's slowest electrical mode decays at rate {sigma:.3g}, so "
                f"settling from rest takes {n_periods} periods; pass n_periods "
                "explicitly if such a long ngspice run is intended."
            )
    elif isinstance(n_periods, bool) or not isinstance(n_periods, int) or n_periods < 3:
        raise ValueError(
            f"n_periods must be an integer >= 3 or None (got n_periods={n_periods!r}); "
            "None picks it from the circuit's damping."
        )
    tmax = min(period / 4000.0, 1.0 / (50.0 * float(np.max(np.abs(lam)))))
    return period, n_periods * period, tmax


# ---------------------------------------------------------------------------
# The parallel R–L circuit
# ---------------------------------------------------------------------------


@dataclass(frozen=True, kw_only=True, slots=True)
class RLParallelCircuit:
    """Resistor and coil in parallel across an electrode pair (resonant load).

    docs/resonant.md (R2.1): dv/dt = −v/β − j − (α/(U*ℓ)) dΔθ/dt and
    dj/dt = ω0² (v − ρ j). The resistor harvests (ℓ/β) v², the coil loses
    ρ ℓ j² and the circuit stores ½ℓv² + ½ℓj²/ω0² (R2.4). As ω0 → 0 the coil
    is an open branch and the load is the standard one (docs/resonant.md §2.5).

    Parameters
    ----------
    alpha
        Coupling α, as in :class:`~piezoflag.circuits.standard.StandardCircuit`.
        Range [0, 10].
    beta
        Load tuning β = R C_p U∞/L. Range (0, 1e6].
    omega_0
        Electrical angular frequency ω0 = L/(U∞√(L_p C_p)) in flow units
        (RESONANT.md §2; the seed's Γ for the pair). Range (0, 1e4]; default 1
        (of the order of the flapping ω, ≈ 1.13 for the cubic flag at the
        paper's U* = 14.5).
    rho
        Coil series loss ρ = r C_p U∞/L. Range [0, 1e6]; default 0 (ideal coil).

    Examples
    --------
    >>> c = RLParallelCircuit(alpha=1.0, beta=1.0, omega_0=0.9)
    >>> c.kind, c.q_l
    ('rl-parallel', inf)
    >>> round(c.closed_form(omega=1.0, theta0=1.0), 10)  # (R3.1): r = 0.9, x = 1
    0.4825789017
    """

    alpha: float
    beta: float
    omega_0: float = 1.0
    rho: float = 0.0

    kind = "rl-parallel"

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
        (R3.1), lossy form (R3.8)); x = βω, r = ω0/ω.

        ``omega`` is required: a resonant load has no ω-free p(x), so a caller
        that knows only x (the weak-coupling electrode predictor) gets a
        ``TypeError`` saying so, not a silently wrong power.

        Examples
        --------
        >>> c = RLParallelCircuit(alpha=0.1, beta=1.0, omega_0=0.9)
        >>> round(c.normalised_power(1.0, omega=1.0), 10)
        0.4825789017
        """
        r = tuning_ratio(self.omega_0, omega, self.kind, "normalised_power")
        return p_rl_parallel(x, r, self.q_l)

    def optimal_x(self, *, omega: float | None = None) -> float:
        """The x = βω that maximises :meth:`normalised_power` at ``omega``
        (docs/resonant.md (R3.3), (R3.9)); inf for an ideal coil tuned to ω (r = 1).

        Examples
        --------
        >>> round(RLParallelCircuit(alpha=0.1, beta=1.0, omega_0=0.9).optimal_x(
        ...     omega=1.0), 6)
        5.263158
        """
        r = tuning_ratio(self.omega_0, omega, self.kind, "optimal_x")
        return rl_parallel_optimum(r, self.q_l)[0]

    def hybrid(self, *, u_star: float, ell: float) -> HybridCircuit:
        """This circuit's automaton on a pair of length ``ell`` (docs/resonant.md
        (R2.1), (R2.4)): one mode, no transitions, z = (v, j)."""
        kc = self.alpha / u_star
        w0sq = self.omega_0**2
        flow = np.zeros((1, 2, 4))
        flow[0, 0, 0] = -1.0 / self.beta
        flow[0, 0, 1] = -1.0
        flow[0, 0, 2] = -(kc / ell)
        flow[0, 1, 0] = w0sq
        flow[0, 1, 1] = -w0sq * self.rho
        harvest = np.zeros((1, 4, 4))
        harvest[0, 0, 0] = ell / self.beta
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
        with p of (R3.1) (ideal coil) or its lossy form (R3.8), the exact
        periodic state (``exact`` is accepted for the common interface).

        Examples
        --------
        >>> c = RLParallelCircuit(alpha=1.0, beta=10.0499, omega_0=1.0, rho=0.1)
        >>> round(c.closed_form(omega=1.0, theta0=1.0), 6)  # (R3.6), Q_L = 10
        1.259359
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

        A current source −(α/U*) θ̇ feeds C = ℓ ∥ R = β/ℓ ∥ (L = 1/(ℓω0²) in
        series with r = ρ/ℓ), so that v and j = i_L/ℓ obey (R2.1).
        ``n_periods`` (None: from the circuit's slowest decay rate,
        :func:`netlist_timing`) periods are run; ``.meas tran vsq`` is ⟨v²⟩
        over the last 2 and P_R = ℓ vsq/β.
        """
        omega, ell = float(omega), float(ell)
        flow = self.hybrid(u_star=u_star, ell=ell).flow[0]
        period, t_stop, tmax = netlist_timing(flow, omega, n_periods)
        amp = float(self.alpha / u_star * theta0 * omega)
        # an ideal coil has no series resistor (a 0-ohm element is singular)
        coil = (
            f"L1 v a {1.0 / (ell * self.omega_0**2)!r}\nRr a 0 {self.rho / ell!r}"
            if self.rho > 0.0
            else f"L1 v 0 {1.0 / (ell * self.omega_0**2)!r}"
        )
        return f"""* parallel R-L load, prescribed theta = theta0 sin(omega t)
B1 0 v I=-{amp!r}*cos({omega!r}*time)
C1 v 0 {ell!r}
R1 v 0 {float(self.beta / ell)!r}
{coil}
.options method=gear
.tran {tmax!r} {t_stop!r} 0 {tmax!r} uic
.meas tran vsq avg par('v(v)*v(v)') from={t_stop - 2 * period!r} to={t_stop!r}
.end
"""


# ---------------------------------------------------------------------------
# Closed forms (docs/resonant.md §3)
# ---------------------------------------------------------------------------


def check_tuning(r: ArrayLike, q_l: float) -> tuple[Any, float]:
    """Validate r = ω0/ω > 0 (scalar or array) and Q_L in (0, inf].

    Examples
    --------
    >>> check_tuning(0.9, math.inf)
    (0.9, inf)
    """
    r_arr = np.asarray(r, dtype=float)
    if not np.all(np.isfinite(r_arr)) or np.any(r_arr <= 0.0):
        raise ValueError(
            f"r must be finite and > 0 (got r={r!r}); r = omega_0/omega is the "
            "tuning ratio."
        )
    q = float(q_l)
    if not q > 0.0:  # also rejects NaN
        raise ValueError(
            f"q_l must be in (0, inf] (got q_l={q_l!r}); Q_L = 1/(omega_0 rho), "
            "inf for an ideal coil."
        )
    return (float(r_arr) if r_arr.ndim == 0 else r_arr), q


def p_rl_parallel(x: ArrayLike, r: ArrayLike, q_l: float = math.inf) -> FloatOrArray:
    """Normalised power of the parallel R–L load under a prescribed sine.

    docs/resonant.md (R3.8): p = ω/(2β|Y|²) with the pair's admittance
    Y = iω + 1/β + ω0²/(iω + ω0²ρ). In x = βω, r = ω0/ω and s = r/Q_L
    (= ω0²ρ/ω)::

        p = x / (2 [(1 + x r² s/(1+s²))² + x² (1 − r²/(1+s²))²])

    which is (R3.1), p = x/(2[1 + x²(1 − r²)²]), for an ideal coil (s = 0).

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
    >>> round(p_rl_parallel(1.0, 0.9), 10)
    0.4825789017
    >>> round(p_rl_parallel(10.0499, 1.0, q_l=10.0), 6)
    1.259359
    """
    xv = as_x(x)
    rv, q = check_tuning(r, q_l)
    s = rv / q
    d = 1.0 + s * s
    re_term = 1.0 + xv * rv * rv * s / d  # x Re(y), y = Y/ω
    im_term = xv * (1.0 - rv * rv / d)  # x Im(y)
    return scalar_or_array(xv / (2.0 * (re_term**2 + im_term**2)))


def rl_parallel_optimum(r: float, q_l: float = math.inf) -> tuple[float, float]:
    """Optimum over β at fixed ω0 and ω of the parallel R–L load (docs/resonant.md
    (R3.9)).

    With y0 = a + ib = i + r²/(i + s) (the coil and capacitor admittance over
    ω, s = r/Q_L), p = u/(2[(u + a)² + b²]) in u = 1/x, maximal at u = |y0|::

        x_opt = 1/|y0| ,   p_max = 1/(4(|y0| + a))

    For an ideal coil (R3.3): x_opt = 1/|1 − r²|, p_max = 1/(4|1 − r²|), the
    gain over the resistive optimum G = 4 p_max = 1/|1 − r²|. At r = 1,
    (R3.6): p_max = 1/(4[(1+Q_L²)^(−1/2) + Q_L/(1+Q_L²)]) at β = √(1+Q_L²)/ω0.
    An ideal coil at r = 1 gives (inf, inf).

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
    >>> [round(v, 6) for v in rl_parallel_optimum(0.9)]
    [5.263158, 1.315789]
    >>> [round(v, 6) for v in rl_parallel_optimum(1.0, q_l=10.0)]
    [10.049876, 1.259359]
    """
    rv, q = check_tuning(float(r), q_l)
    s = rv / q
    a = rv * rv * s / (1.0 + s * s)
    b = 1.0 - rv * rv / (1.0 + s * s)
    mod = math.hypot(a, b)
    if mod == 0.0:
        return math.inf, math.inf
    return 1.0 / mod, 1.0 / (4.0 * (mod + a))
