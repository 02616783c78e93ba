"""The automatic time step of the RK4 backend and the stability limit of a step
(docs/model.md §6.2).

Every time scale that the loop's steps see is an eigenvalue λ of a linear
part of the system:

* the linearised flag with each pair's circuit in its mode 0
  (:func:`piezoflag.model.stability.linear_matrix`): the structural modes and
  the circuit time constants as the coupling shifts them;
* each mode m of each pair's circuit, A = F[m][:, :2] of its automaton (β, Γ,
  the ω₀ of a future resonant circuit), unless the mode's own ``max_step``
  already keeps its steps inside the limit (the closed resolved switch is
  sub-stepped, docs/model.md §6.4).

A step h is stable for λ when hλ lies in RK4's stability region
|R(z)| ≤ 1, R(z) = 1 + z + z²/2 + z³/6 + z⁴/24: for |hλ| < 2.785 on the
negative real axis, < 2√2 on the imaginary axis, and r(arg λ) in between
(:func:`rk4_radius`). The limit of the system is the smallest r(arg λ)/|λ|.

The automatic step keeps the accuracy-based rule of docs/model.md (6.3),
min(Δt₀, 0.6 × 2.8/ω_N), wherever that step is inside the limit (so every
run that was stable keeps its step bit for bit), and only where it is not,
takes :data:`LOWERED_FRACTION` of the limit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from piezoflag.model.stability import linear_system
from piezoflag.model.system import FlagSystem

__all__ = [
    "DT_NO_SWITCH",
    "DT_SWITCHING",
    "DT_SWITCHING_LAWSON",
    "LOWERED_FRACTION",
    "TimeScale",
    "default_time_step",
    "rk4_radius",
    "stability_limit",
    "time_scales",
]

#: Automatic steps (flow units), chosen by measured accuracy against a
#: converged reference (benchmarks/README.md): η within ~1e-5 of dt → 0.
DT_NO_SWITCH = 0.03
DT_SWITCHING = 0.008
#: The switched runs' step with ``SolverOptions(scheme="lawson")``, which
#: carries the ringing that each switch excites exactly (docs/speed.md §5):
#: SSHI η within 1.2e-5 of the reference at β = 0.1 … 30 (0.024: 3.3e-5).
DT_SWITCHING_LAWSON = 0.02
#: Fraction of the stability limit taken when the accuracy-based step exceeds
#: it: the fastest real mode is then damped by |R| ≤ 0.65 per step.
LOWERED_FRACTION = 0.9
#: |z| of RK4's stability boundary on the imaginary axis, 2√2.
RK4_IMAGINARY = 2.0 * math.sqrt(2.0)


@dataclass(frozen=True, slots=True)
class TimeScale:
    """One time scale of the system and the longest stable RK4 step for it.

    Attributes
    ----------
    source : str
        What it is, e.g. ``"structural mode 10"`` or
        ``"pair 0 circuit 'standard', mode 'load'"``.
    eigenvalue : complex
        λ, in units of U∞/L.
    limit : float
        r(arg λ)/|λ|: steps up to this are stable for λ.
    """

    source: str
    eigenvalue: complex
    limit: float

    def describe(self) -> str:
        """One phrase for messages: the source and λ."""
        lam = self.eigenvalue
        if abs(lam.imag) <= 1e-9 * abs(lam):
            val = f"{lam.real:.4g}"
        else:
            val = f"{lam.real:.4g} {'+-'[lam.imag < 0]} {abs(lam.imag):.4g}i"
        return f"{self.source}, λ = {val}"


def _r_of(z: complex) -> float:
    return abs(1.0 + z + z * z / 2.0 + z**3 / 6.0 + z**4 / 24.0)


def rk4_radius(angle: float) -> float:
    """|z| where the ray z = r e^{i·angle} leaves RK4's stability region.

    Parameters
    ----------
    angle
        arg λ in radians; a ray in the closed right half-plane (|angle| ≤ π/2,
        a neutral or growing mode) gets the imaginary-axis bound 2√2.

    Returns
    -------
    float

    Examples
    --------
    >>> round(rk4_radius(math.pi), 6), round(rk4_radius(math.pi / 2), 6)
    (2.785294, 2.828427)
    """
    u = complex(math.cos(angle), math.sin(angle))
    if u.real >= -1e-12:
        return RK4_IMAGINARY
    # |R(r u)|² − 1 = Σ b_n rⁿ (n = 1 … 8), with R(z) = Σ zᵏ/k!
    a = [u**k / math.factorial(k) for k in range(5)]
    b = np.zeros(9)
    for j in range(5):
        for k in range(5):
            b[j + k] += (a[j] * a[k].conjugate()).real
    roots = np.roots(b[:0:-1])
    real = np.sort(roots[np.abs(roots.imag) <= 1e-9 * np.abs(roots)].real)
    for r in real[real > 1e-6]:
        if _r_of(r * 1.0001 * u) > 1.0:
            return float(r)
    return RK4_IMAGINARY  # pragma: no cover - every left ray leaves the region


def _limit(lam: complex) -> float:
    mag = abs(lam)
    return math.inf if mag == 0.0 else rk4_radius(math.atan2(lam.imag, lam.real)) / mag


def _coupled_scales(system: FlagSystem) -> list[TimeScale]:
    """The eigenvalues of the linearised flag with its circuits in mode 0."""
    flag, pairs = system.flag, system.pairs
    A, labels = linear_system(flag, pairs, system.basis)
    vals, vecs = np.linalg.eig(A)
    out = []
    for k, lam in enumerate(vals):
        if lam == 0.0:
            continue
        src = labels[int(np.argmax(np.abs(vecs[:, k])))]
        out.append(TimeScale(src, complex(lam), _limit(complex(lam))))
    return out


def _circuit_scales(system: FlagSystem) -> list[TimeScale]:
    """The eigenvalues of each circuit mode's A = F[m][:, :2] that the loop's
    steps see (a mode whose ``max_step`` is inside its limit is sub-stepped)."""
    out = []
    for p, c in enumerate(system.circuits):
        for m, name in enumerate(c.modes):
            for lam in np.linalg.eigvals(np.asarray(c.flow[m])[:, :2]):
                lim = _limit(complex(lam))
                if lim == math.inf or float(c.max_step[m]) <= lim:
                    continue
                src = f"pair {p} circuit '{c.kind}', mode '{name}'"
                out.append(TimeScale(src, complex(lam), lim))
    return out


def time_scales(system: FlagSystem) -> tuple[TimeScale, ...]:
    """Every time scale of ``system`` that limits the RK4 step, fastest first.

    Examples
    --------
    >>> from piezoflag import ElectrodePair, FlagParams, StandardCircuit
    >>> flag = FlagParams(u_star=14.5, m_star=0.67, h_star=0.3, n_modes=4)
    >>> pair = ElectrodePair(circuit=StandardCircuit(alpha=0.065, beta=0.01))
    >>> fast = time_scales(FlagSystem(flag, (pair,)))[0]
    >>> fast.source, round(fast.limit, 4)
    ("pair 0 circuit 'standard', mode 'load'", 0.0279)
    """
    scales = _coupled_scales(system) + _circuit_scales(system)
    return tuple(sorted(scales, key=lambda s: s.limit))


def stability_limit(system: FlagSystem) -> TimeScale:
    """The fastest time scale: its ``limit`` is the longest stable RK4 step.

    Examples
    --------
    >>> from piezoflag import FlagParams
    >>> flag = FlagParams(u_star=14.5, m_star=0.67, h_star=0.3, n_modes=10)
    >>> s = stability_limit(FlagSystem(flag))
    >>> s.source, round(s.limit, 4)
    ('structural mode 10', 0.0501)
    """
    return time_scales(system)[0]


def default_time_step(
    system: FlagSystem, limit: TimeScale | None = None, scheme: str = "rk4"
) -> float:
    """The RK4 step used when ``SolverOptions.dt`` is ``None``.

    The accuracy rule of docs/model.md (6.3), 0.03 without switching circuits,
    0.008 with SSHI pairs (0.02 with ``scheme="lawson"``), and never above
    0.6 × 2.8/ω_N with ω_N = λ_N²/(U*√(1 + 𝓜)) (at U* = 14.5 the cap is
    0.029 for N = 10 and 0.011 for N = 16); where that step is above the
    stability limit of a faster time scale (:func:`stability_limit`: e.g.
    the circuit time constant β < 0.0106 at N = 10), :data:`LOWERED_FRACTION`
    × that limit.

    Parameters
    ----------
    system
        The flag and its pairs.
    limit
        The fastest time scale, if already computed (:func:`stability_limit`).
    scheme
        ``SolverOptions.scheme``: with ``"lawson"`` (the ringing that a switch
        excites carried exactly, docs/speed.md §5) a switched system starts
        from :data:`DT_SWITCHING_LAWSON` instead of 0.008 (the same caps).

    Examples
    --------
    >>> from piezoflag import ElectrodePair, FlagParams, StandardCircuit
    >>> flag = FlagParams(u_star=14.5, m_star=0.67, h_star=0.3, n_modes=8)
    >>> default_time_step(FlagSystem(flag))
    0.03
    >>> round(default_time_step(FlagSystem(flag.__class__(
    ...     u_star=14.5, m_star=0.67, h_star=0.3, n_modes=10))), 4)
    0.0294
    >>> pair = ElectrodePair(circuit=StandardCircuit(alpha=0.065, beta=0.01))
    >>> round(default_time_step(FlagSystem(flag, (pair,))), 4)
    0.0251
    """
    f = system.flag
    if not system.is_switched:
        dt = DT_NO_SWITCH
    else:
        dt = DT_SWITCHING_LAWSON if scheme == "lawson" else DT_SWITCHING
    # the largest λ: the last mode, or the enriched shape's (∫ψ''²)^{1/4}
    lam_n = float(np.max(system.basis.lam))
    omega_n = lam_n**2 / (f.u_star * np.sqrt(1.0 + f.added_mass))
    dt = float(min(dt, 0.6 * 2.8 / omega_n))
    lim = (limit if limit is not None else stability_limit(system)).limit
    return dt if dt <= lim else LOWERED_FRACTION * lim
