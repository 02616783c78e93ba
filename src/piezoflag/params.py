"""Parameter objects: flag, electrode pairs, output circuits, solver options.

All parameters are frozen, keyword-only dataclasses named with the paper's
symbols (lower-case ASCII). The core is non-dimensional, with the scales of
MODEL.md §2.1 (length L, time L/U∞, mass μL, voltage U∞√(μ/c)).

References
----------
[SSHI16] Piñeirua, Michelin, Vasic & Doaré, Smart Mater. Struct. 25 (2016),
    ``shared/papers/sshi_piezoelectric_flags.tex`` (the "seed paper").
MODEL.md, CIRCUITS.md: ``shared/spec``.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from .errors import check_finite, check_range

__all__ = [
    "CIRCUIT_KINDS",
    "Circuit",
    "ElectrodePair",
    "FlagParams",
    "SSHICircuit",
    "SSHIRLCCircuit",
    "SolverOptions",
    "StandardCircuit",
    "alpha_lineic",
    "alpha_per_patch",
    "inversion_from_q_i",
    "q_i_from_inversion",
]

Coupling = Literal["cubic", "linear"]
Trigger = Literal["theta", "voltage"]


def _check_int(name: str, value: Any, low: int, high: int) -> int:
    if isinstance(value, np.integer):
        value = int(value)
    if isinstance(value, bool) or not isinstance(value, int):
        raise TypeError(
            f"{name} must be an integer (got {name}={value!r} of type "
            f"{type(value).__name__})."
        )
    if not low <= value <= high:
        raise ValueError(f"{name} must be in [{low}, {high}] (got {name}={value}).")
    return value


def _check_choice(name: str, value: Any, choices: tuple[str, ...]) -> str:
    if value not in choices:
        raise ValueError(
            f"{name} must be one of {', '.join(map(repr, choices))} "
            f"(got {name}={value!r})."
        )
    return str(value)


def _check_bool(name: str, value: Any) -> bool:
    if not isinstance(value, bool):
        raise TypeError(f"{name} must be True or False (got {name}={value!r}).")
    return value


# ---------------------------------------------------------------------------
# Flag
# ---------------------------------------------------------------------------


@dataclass(frozen=True, kw_only=True, slots=True)
class FlagParams:
    """Non-dimensional parameters of the clamped flag in axial flow.

    Parameters
    ----------
    u_star
        Reduced velocity U* = U∞ L √(μ/B) ([SSHI16] §2.1). Range (0, 200].
        Bending stiffness enters the equations as 1/U*².
    m_star
        Fluid/solid mass ratio M* = ρHL/μ (MODEL.md Decisions, convention A).
        Range [0, 100]; 0 is a flag in vacuum (no fluid load, no efficiency).
    h_star
        Aspect ratio H* = H/L. Slender-body theory assumes H* ≲ 1; range
        (0, 2]. The seed's flag has H* = 0.3.
    c_d
        Drag coefficient of the resistive (lateral separation) drag,
        MODEL.md §1.4 and §9.3. Range [0, 10]; default 1.8.
    n_modes
        Number N of clamped-free modes in the Galerkin basis (MODEL.md §5.1).
        Range [1, 20]; default 10.
    nonlinear
        Keep the O(y³) terms (MODEL.md §5.3). ``False`` keeps the linear terms
        plus the quadratic drag.
    coupling
        ``"cubic"``: Δθ_p = [y' + y'³/6] and its exact derivative D_p (MODEL.md
        (4.3)); ``"linear"``: Δθ_p = [y'].
    n_quad
        Number of Gauss–Legendre nodes for the modal integrals; ``None`` picks
        ``max(40, 6 N)``. MODEL.md §5.2 suggests 120–200 for N ≤ 12; measured
        (benchmarks/README.md) 6N nodes change η by ≤ 7e-6 relative at N = 10,
        below the saturation floor, at half the cost.
    dimensional
        SI inputs this object was built from (provenance), or ``None``.

    Examples
    --------
    >>> flag = FlagParams(u_star=14.5, m_star=0.67, h_star=0.3)
    >>> round(flag.added_mass, 6), round(flag.drag, 3)
    (0.157865, 0.603)
    """

    u_star: float
    m_star: float
    h_star: float
    c_d: float = 1.8
    n_modes: int = 10
    nonlinear: bool = True
    coupling: Coupling = "cubic"
    n_quad: int | None = None
    dimensional: dict[str, float] | None = field(default=None, compare=False)

    def __post_init__(self) -> None:
        check_range(
            "u_star",
            self.u_star,
            low=0.0,
            high=200.0,
            low_open=True,
            hint="U* = U∞ L sqrt(mu/B) is the reduced flow velocity.",
        )
        check_range(
            "m_star",
            self.m_star,
            low=0.0,
            high=100.0,
            hint="M* = rho H L / mu is the fluid/solid mass ratio.",
        )
        check_range(
            "h_star",
            self.h_star,
            low=0.0,
            high=2.0,
            low_open=True,
            hint="H* = H/L is the aspect ratio; slender-body theory needs H* <~ 1.",
        )
        check_range("c_d", self.c_d, low=0.0, high=10.0)
        _check_int("n_modes", self.n_modes, 1, 20)
        _check_bool("nonlinear", self.nonlinear)
        _check_choice("coupling", self.coupling, ("cubic", "linear"))
        if self.n_quad is not None:
            _check_int("n_quad", self.n_quad, 4 * self.n_modes, 2000)
        for name in ("u_star", "m_star", "h_star", "c_d"):
            object.__setattr__(self, name, float(getattr(self, name)))

    @property
    def added_mass(self) -> float:
        """Reactive (LAEBT) coefficient 𝓜 = (π/4) M* H* (MODEL.md §2.2)."""
        return 0.25 * math.pi * self.m_star * self.h_star

    @property
    def drag(self) -> float:
        """Drag coefficient 𝓒 = ½ C_d M* (MODEL.md §2.2)."""
        return 0.5 * self.c_d * self.m_star

    @property
    def quad_nodes(self) -> int:
        """Number of Gauss–Legendre nodes actually used."""
        return self.n_quad if self.n_quad is not None else max(40, 6 * self.n_modes)

    @classmethod
    def from_dimensional(
        cls,
        *,
        mu: float,
        u_inf: float,
        length: float,
        width: float,
        bending_rigidity: float,
        rho_fluid: float = 1.2,
        c_d: float = 1.8,
        n_modes: int = 10,
        nonlinear: bool = True,
        coupling: Coupling = "cubic",
    ) -> FlagParams:
        """Build the non-dimensional flag from SI quantities ([SSHI16] §2.1).

        Parameters
        ----------
        mu
            Lineic mass of plate plus patches [kg m^-1].
        u_inf
            Upstream flow velocity [m s^-1].
        length
            Flag length L [m].
        width
            Flag span H [m].
        bending_rigidity
            Bending rigidity B [N m^2].
        rho_fluid
            Fluid density [kg m^-3]; default 1.2 (air). The seed paper's
            M* = 0.67 with its Table 2 would need ρ ≈ 1.56.
        c_d, n_modes, nonlinear, coupling
            As in the class.

        Returns
        -------
        FlagParams
            With ``dimensional`` holding the SI inputs.

        Examples
        --------
        >>> f = FlagParams.from_dimensional(mu=7e-3, u_inf=12.7, length=0.1,
        ...     width=0.03, bending_rigidity=5.3e-5)
        >>> round(f.u_star, 2), round(f.m_star, 3), f.h_star
        (14.6, 0.514, 0.3)
        """
        si = {
            "mu": check_range("mu", mu, low=0.0, low_open=True),
            "u_inf": check_range("u_inf", u_inf, low=0.0, low_open=True),
            "length": check_range("length", length, low=0.0, low_open=True),
            "width": check_range("width", width, low=0.0, low_open=True),
            "bending_rigidity": check_range(
                "bending_rigidity", bending_rigidity, low=0.0, low_open=True
            ),
            "rho_fluid": check_range("rho_fluid", rho_fluid, low=0.0, low_open=True),
        }
        u_star = length * u_inf * math.sqrt(mu / bending_rigidity)
        m_star = rho_fluid * width * length / mu
        return cls(
            u_star=u_star,
            m_star=m_star,
            h_star=width / length,
            c_d=c_d,
            n_modes=n_modes,
            nonlinear=nonlinear,
            coupling=coupling,
            dimensional=si,
        )


# ---------------------------------------------------------------------------
# Circuits
# ---------------------------------------------------------------------------


def inversion_from_q_i(q_i: float) -> float:
    """Inversion coefficient γ = exp(−π/(2 Q_i)) ([SSHI16] eq. for V(t_s⁺)).

    The paper states this law explicitly, V(t_s⁺) = −V(t_s⁻) e^{−π/(2Q_i)};
    MODEL.md (1.7) gives the exact series-RLC decay exp(−π/√(4Q²−1)) with the
    paper's form only as an approximation. The paper wins (MODEL.md preamble):
    γ = exp(−π/(2Q_i)) exactly, and the resolved switch uses the series loss
    that reproduces it (ζ = 1/√(1+4Q_i²)). Tested in
    ``tests/validation/test_paper_decisions.py``.

    Examples
    --------
    >>> round(inversion_from_q_i(1.9), 6)
    0.437475
    """
    q = check_range("q_i", q_i, low=0.0, low_open=True)
    return math.exp(-math.pi / (2.0 * q))


def q_i_from_inversion(inversion: float) -> float:
    """Inverse of :func:`inversion_from_q_i`, for γ in (0, 1).

    Examples
    --------
    >>> round(q_i_from_inversion(inversion_from_q_i(1.9)), 12)
    1.9
    """
    g = check_range(
        "inversion", inversion, low=0.0, high=1.0, low_open=True, high_open=True
    )
    return -math.pi / (2.0 * math.log(g))


def _check_alpha_beta(alpha: Any, beta: Any) -> None:
    check_range(
        "alpha",
        alpha,
        low=0.0,
        high=10.0,
        hint="alpha = chi sqrt(L/(B C)) is the electromechanical coupling.",
    )
    check_range(
        "beta",
        beta,
        low=0.0,
        high=1e6,
        low_open=True,
        hint="beta = U∞ C/(L G) = R C U∞/L; G → ∞ corresponds to beta → 0.",
    )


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
        _check_alpha_beta(self.alpha, self.beta)
        object.__setattr__(self, "alpha", float(self.alpha))
        object.__setattr__(self, "beta", float(self.beta))


def _check_switch_options(c: Any) -> None:
    _check_choice("trigger", c.trigger, ("theta", "voltage"))
    check_range("switch_delay", c.switch_delay, low=0.0, high=1e3)
    check_range("lockout", c.lockout, low=0.0, high=1e3)
    check_range(
        "hysteresis",
        c.hysteresis,
        low=0.0,
        high=1.0,
        high_open=True,
        hint="fraction of the last peak-to-peak swing a new extremum must exceed.",
    )


@dataclass(frozen=True, kw_only=True, slots=True)
class SSHICircuit:
    """Parallel SSHI on a resistive load, with ideal (instantaneous) inversion.

    At every accepted extremum of Δθ_p the voltage jumps, v → −γ v
    (MODEL.md (5.4); [SSHI16] eq. for V(t_s⁺) with γ = exp(−π/(2Q_i))).

    Parameters
    ----------
    alpha, beta
        As in :class:`StandardCircuit`.
    q_i
        Electric quality factor of the inversion, Q_i > 0 (seed: 1.9).
    inversion
        γ given directly, in [0, 1); overrides ``q_i`` when not ``None``.
    trigger
        ``"theta"`` (default, extrema of Δθ_p) or ``"voltage"`` (peak
        detection of v_p: a different circuit, CIRCUITS.md §2.6).
    switch_delay
        Detection delay added to each trigger time (flow time units), ≥ 0.
    lockout
        Extrema closer than this to the last accepted switch are ignored, ≥ 0.
    hysteresis
        Amplitude hysteresis (CIRCUITS.md §3.3): a new extremum is accepted
        only if it moved by more than this fraction of the last peak-to-peak
        swing of Δθ_p since the last switch. In [0, 1); default 0.5.

    Examples
    --------
    >>> round(SSHICircuit(alpha=0.065, beta=3.0, q_i=1.9).gamma_inv, 6)
    0.437475
    """

    alpha: float
    beta: float
    q_i: float = 1.9
    inversion: float | None = None
    trigger: Trigger = "theta"
    switch_delay: float = 0.0
    lockout: float = 0.0
    hysteresis: float = 0.5

    kind = "sshi"

    def __post_init__(self) -> None:
        _check_alpha_beta(self.alpha, self.beta)
        check_range("q_i", self.q_i, low=0.0, high=1e4, low_open=True)
        if self.inversion is not None:
            check_range("inversion", self.inversion, low=0.0, high=1.0, high_open=True)
        _check_switch_options(self)

    @property
    def gamma_inv(self) -> float:
        """Inversion coefficient γ actually used."""
        if self.inversion is not None:
            return float(self.inversion)
        return inversion_from_q_i(self.q_i)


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
    trigger: Trigger = "theta"
    switch_delay: float = 0.0
    lockout: float = 0.0
    hysteresis: float = 0.5
    substeps: int = 64

    kind = "sshi-rlc"

    def __post_init__(self) -> None:
        _check_alpha_beta(self.alpha, self.beta)
        check_range("q_i", self.q_i, low=0.0, high=1e4, low_open=True)
        check_range(
            "gamma",
            self.gamma,
            low=1.0,
            high=1e5,
            hint="Gamma = L/(U∞ sqrt(L_e C)); the resolved switch needs Gamma >> 1.",
        )
        _check_switch_options(self)
        _check_int("substeps", self.substeps, 4, 100000)

    @property
    def zeta(self) -> float:
        """Damping ratio ζ = 1/√(1 + 4 Q_i²) of the switch loop."""
        return 1.0 / math.sqrt(1.0 + 4.0 * self.q_i**2)

    @property
    def gamma_inv(self) -> float:
        """Inversion coefficient of the isolated loop, exp(−π/(2Q_i))."""
        return inversion_from_q_i(self.q_i)


Circuit = StandardCircuit | SSHICircuit | SSHIRLCCircuit
CIRCUIT_KINDS: dict[str, type] = {
    "standard": StandardCircuit,
    "sshi": SSHICircuit,
    "sshi-rlc": SSHIRLCCircuit,
}


# ---------------------------------------------------------------------------
# Electrodes
# ---------------------------------------------------------------------------


@dataclass(frozen=True, kw_only=True, slots=True)
class ElectrodePair:
    """A pair of piezoelectric patches on opposite faces, with its circuit.

    Parameters
    ----------
    s_minus, s_plus
        Span [s⁻, s⁺] of the pair along the flag, 0 ≤ s⁻ < s⁺ ≤ 1 (MODEL.md
        §1.3). Ignored when ``segments`` is given.
    circuit
        The output circuit of this pair.
    segments
        Optional general polarization function: a tuple of ``(s0, s1, sign)``
        with sign ±1, non-overlapping sub-electrodes wired in one circuit
        (MODEL.md §1.3). Then Δθ_p = Σ sign·[θ]_seg and ℓ_p = Σ (s1 − s0).

    Examples
    --------
    >>> p = ElectrodePair(s_minus=0.2, s_plus=0.7,
    ...     circuit=StandardCircuit(alpha=0.1, beta=1.0))
    >>> round(p.length, 12), p.parts
    (0.5, ((0.2, 0.7, 1.0),))
    """

    s_minus: float = 0.0
    s_plus: float = 1.0
    circuit: Circuit = field(
        default_factory=lambda: StandardCircuit(alpha=0.0, beta=1.0)
    )
    segments: tuple[tuple[float, float, float], ...] | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.circuit, StandardCircuit | SSHICircuit | SSHIRLCCircuit):
            raise TypeError(
                "circuit must be a StandardCircuit, SSHICircuit or SSHIRLCCircuit "
                f"(got {type(self.circuit).__name__})."
            )
        if self.segments is None:
            a = check_range("s_minus", self.s_minus, low=0.0, high=1.0)
            b = check_range("s_plus", self.s_plus, low=0.0, high=1.0)
            if not b > a:
                raise ValueError(
                    f"electrode must satisfy 0 <= s_minus < s_plus <= 1 (got "
                    f"s_minus={a}, s_plus={b})."
                )
            object.__setattr__(self, "s_minus", a)
            object.__setattr__(self, "s_plus", b)
        else:
            segs = []
            for k, seg in enumerate(self.segments):
                if len(seg) != 3:
                    raise ValueError(
                        f"segments[{k}] must be (s0, s1, sign) (got {seg!r})."
                    )
                s0 = check_range(f"segments[{k}].s0", seg[0], low=0.0, high=1.0)
                s1 = check_range(f"segments[{k}].s1", seg[1], low=0.0, high=1.0)
                sg = check_finite(f"segments[{k}].sign", seg[2])
                if not s1 > s0 or sg not in (1.0, -1.0):
                    raise ValueError(
                        f"segments[{k}] must have s0 < s1 and sign ±1 (got {seg!r})."
                    )
                segs.append((s0, s1, sg))
            if not segs:
                raise ValueError("segments must hold at least one (s0, s1, sign).")
            segs.sort()
            for (a0, a1, _), (b0, _, _) in itertools.pairwise(segs):
                if b0 < a1:
                    raise ValueError(
                        f"segments overlap: [{a0}, {a1}] and [{b0}, ...] (got "
                        f"segments={self.segments!r})."
                    )
            object.__setattr__(self, "segments", tuple(segs))
            object.__setattr__(self, "s_minus", segs[0][0])
            object.__setattr__(self, "s_plus", segs[-1][1])

    @property
    def parts(self) -> tuple[tuple[float, float, float], ...]:
        """Signed segments ``(s0, s1, sign)`` of the polarization function."""
        if self.segments is not None:
            return self.segments
        return ((self.s_minus, self.s_plus, 1.0),)

    @property
    def length(self) -> float:
        """ℓ_p = ∫|P_p| ds, the pair's non-dimensional electrode length."""
        return float(sum(s1 - s0 for s0, s1, _ in self.parts))


def alpha_per_patch(alpha: float, ell: float) -> float:
    """Per-patch coupling α_p = χ√(L/(B C_p)) = α/√ℓ_p from the lineic α.

    MODEL.md §9.4: with the per-patch convention the voltage is also rescaled,
    v_per_patch = √ℓ_p v_lineic; trajectories are then identical (T18).

    Examples
    --------
    >>> round(alpha_per_patch(0.5, 0.25), 12)
    1.0
    """
    a = check_range("alpha", alpha, low=0.0)
    ell_ = check_range("ell", ell, low=0.0, high=1.0, low_open=True)
    return a / math.sqrt(ell_)


def alpha_lineic(alpha_p: float, ell: float) -> float:
    """Inverse of :func:`alpha_per_patch`: α = α_p √ℓ_p.

    Examples
    --------
    >>> round(alpha_lineic(alpha_per_patch(0.3, 0.4), 0.4), 12)
    0.3
    """
    a = check_range("alpha_p", alpha_p, low=0.0)
    ell_ = check_range("ell", ell, low=0.0, high=1.0, low_open=True)
    return a * math.sqrt(ell_)


# ---------------------------------------------------------------------------
# Solver options
# ---------------------------------------------------------------------------


@dataclass(frozen=True, kw_only=True, slots=True)
class SolverOptions:
    """Time-integration and limit-cycle detection options.

    Parameters
    ----------
    dt
        RK4 time step in flow units L/U∞, or ``None`` (default) for a step
        chosen by measured accuracy (benchmarks/README.md): 0.03 when no pair
        switches, 0.008 with SSHI pairs (each inversion makes the high modes
        ring into the next trigger, so the switch times need the finer step),
        and never above half the RK4 stability limit 2.8/ω_N. See
        :func:`piezoflag.integrate.default_time_step`.
    t_max
        Longest simulated time; the run reports ``saturated=False`` if the
        cycle has not converged by then. Default 1500.
    t_min
        Shortest simulated time before saturation may be declared.
    saturation_tol
        Relative cycle-to-cycle change of A and P_e below which the cycle is
        saturated (default 1e-5).
    saturation_cycles
        Number of consecutive converged cycles required (default 4). A
        period-m cycle (m ≤ 4, seen at strong SSHI coupling) saturates when
        cycle k matches cycle k − m for ``saturation_cycles``·m cycles.
    stationary_tol, stationary_window
        A run with no periodic cycle is declared statistically stationary when
        the mean A and P_e over the last ``stationary_window`` cycles and the
        window before agree to ``stationary_tol`` (defaults 2e-3 and 30; a
        window of 0 disables the test).
    average_cycles
        Number of final whole cycles over which metrics are averaged.
    perturbation
        Initial q₁(0) when no initial state is given (MODEL.md §5.4: 1e-3).
    record_stride
        Keep one time sample every this many steps.
    blowup_amplitude
        |q| or tip excursion above this means blow-up (default 5).
    backend
        ``"numba"`` (compiled kernel, default) or ``"scipy"`` (plain
        NumPy right-hand side with ``solve_ivp``; cross-check and baseline).
    rtol
        Relative tolerance of the ``"scipy"`` backend (DOP853).

    Examples
    --------
    >>> SolverOptions(dt=0.005).dt
    0.005
    """

    dt: float | None = None
    t_max: float = 1500.0
    t_min: float = 40.0
    saturation_tol: float = 1e-5
    saturation_cycles: int = 4
    stationary_tol: float = 2e-3
    stationary_window: int = 30
    average_cycles: int = 4
    perturbation: float = 1e-3
    record_stride: int = 1
    blowup_amplitude: float = 5.0
    backend: Literal["numba", "scipy"] = "numba"
    rtol: float = 1e-9

    def __post_init__(self) -> None:
        if self.dt is not None:
            check_range(
                "dt",
                self.dt,
                low=0.0,
                high=0.2,
                low_open=True,
                hint="dt=None picks an accurate step automatically.",
            )
        check_range("t_max", self.t_max, low=0.0, high=1e7, low_open=True)
        check_range("t_min", self.t_min, low=0.0, high=float(self.t_max))
        check_range(
            "saturation_tol", self.saturation_tol, low=0.0, high=1.0, low_open=True
        )
        _check_int("saturation_cycles", self.saturation_cycles, 1, 1000)
        _check_int("average_cycles", self.average_cycles, 1, 1000)
        check_range(
            "stationary_tol", self.stationary_tol, low=0.0, high=1.0, low_open=True
        )
        _check_int("stationary_window", self.stationary_window, 0, 10000)
        check_range("perturbation", self.perturbation, low=0.0, high=1.0, low_open=True)
        _check_int("record_stride", self.record_stride, 1, 10**6)
        check_range("blowup_amplitude", self.blowup_amplitude, low=0.0, low_open=True)
        _check_choice("backend", self.backend, ("numba", "scipy"))
        check_range("rtol", self.rtol, low=1e-14, high=1e-2)


def replace(obj: Any, **changes: Any) -> Any:
    """``dataclasses.replace`` re-exported for parameter variants."""
    return dataclasses.replace(obj, **changes)
