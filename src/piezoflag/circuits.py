"""Circuit theory under prescribed motion: closed forms and motion objects.

Closed forms of CIRCUITS.md §2 for the standard (resistive) and the ideal
parallel SSHI load on a piezoelectric element driven by a prescribed rotation
θ(t) = θ₀ sin(ωt), and the motions that :func:`piezoflag.prescribed.
simulate_prescribed` accepts.

Symbols (CIRCUITS.md §0): ``x = β ω`` (load time constant × angular
frequency), ``E = exp(−π/x)``, ``gamma`` the inversion coefficient γ
(v → −γ v at each switch; γ = exp(−π/(2 Q_i))), and powers normalised as
``p = P / (α² θ₀² ω)`` in the circuit's own units (C = 1, V̇ + V/β = −α θ̇).
In the flag's units (MODEL.md (2.4)) the coupling is α/(U* ℓ) and the power is
P = ℓ ⟨v²⟩/β = α² θ₀² ω p(x) / (U*² ℓ) (MODEL.md (6.2)).

References
----------
CIRCUITS.md, MODEL.md: ``shared/spec``.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.interpolate import CubicSpline
from scipy.optimize import brentq, minimize_scalar

from .errors import check_finite, check_range

__all__ = [
    "SampledMotion",
    "SineMotion",
    "p_sshi",
    "p_sshi_high_q",
    "p_standard",
    "sshi_inversion_loss",
    "sshi_max_power_ratio",
    "sshi_optimum",
    "sshi_power_ratio",
    "sshi_voltage_peak",
]

FloatOrArray = float | NDArray[np.float64]


# ---------------------------------------------------------------------------
# Closed forms (CIRCUITS.md §2)
# ---------------------------------------------------------------------------


def _as_x(x: ArrayLike, name: str = "x") -> Any:
    """Validate x = βω > 0 (scalar or array); complex values pass (complex step)."""
    if np.iscomplexobj(x):
        return np.asarray(x)
    arr = np.asarray(x, dtype=float)
    if arr.ndim == 0:
        check_range(name, float(arr), low=0.0, low_open=True, hint="x = beta*omega.")
        return float(arr)
    if not np.all(np.isfinite(arr)) or np.any(arr <= 0.0):
        raise ValueError(
            f"{name} must be finite and > 0 everywhere (got min {name}="
            f"{np.nanmin(arr)!r}); x = beta*omega."
        )
    return arr


def _as_gamma(gamma: Any, *, high_open: bool = False) -> float:
    return check_range(
        "gamma",
        gamma,
        low=-1.0,
        high=1.0,
        high_open=high_open,
        hint="gamma = exp(-pi/(2 Q_i)) is the inversion coefficient; "
        "gamma = -1 means no inversion.",
    )


def _ret(value: Any) -> Any:
    return float(value) if np.ndim(value) == 0 and not np.iscomplexobj(value) else value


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
    x = _as_x(x)
    return _ret(x / (2.0 * (1.0 + x * x)))


def p_sshi(x: ArrayLike, gamma: float) -> FloatOrArray:
    """Normalised power of the ideal parallel SSHI on a resistor (AC), exact.

    CIRCUITS.md §2.2::

        p = x/(2(1+x²)) + x⁴ (1+γ)² (1−E²) / (2π (1+x²)² (1−γE)²),  E = e^{−π/x}

    The first term is the standard power (§2.1), the second the power of the
    decaying exponential each inversion starts (the cross term vanishes).

    Parameters
    ----------
    x
        β ω > 0, scalar or array (complex values are accepted for a
        complex-step derivative).
    gamma
        Inversion coefficient γ in [−1, 1]; γ = −1 is no inversion.

    Returns
    -------
    float or ndarray
        p, same shape as ``x``.

    Examples
    --------
    >>> g = float(np.exp(-np.pi / 3.8))  # Q_i = 1.9, gamma = 0.437475...
    >>> round(p_sshi(1.0, g), 9)
    0.335256416
    >>> p_sshi(2.0, -1.0) == p_standard(2.0)
    True
    """
    x = _as_x(x)
    g = _as_gamma(gamma)
    e = np.exp(-np.pi / x)
    extra = (
        x**4
        * (1 + g) ** 2
        * (1 - e * e)
        / (2 * np.pi * (1 + x * x) ** 2 * (1 - g * e) ** 2)
    )
    return _ret(x / (2.0 * (1.0 + x * x)) + extra)


def sshi_voltage_peak(x: ArrayLike, gamma: float) -> FloatOrArray:
    """Voltage just before each inversion, V_M/(α θ₀), ideal AC SSHI.

    CIRCUITS.md §2.2: ``V_M = α θ₀ x² (1+E) / ((1+x²)(1−γE))``; just after the
    switch ``|V| = γ V_M``. Tends to 2/(1−γ) as x → ∞.

    Parameters
    ----------
    x
        β ω > 0.
    gamma
        Inversion coefficient γ in [−1, 1].

    Returns
    -------
    float or ndarray
        V_M / (α θ₀).

    Examples
    --------
    >>> round(sshi_voltage_peak(3.558334, 0.437475), 4)
    1.5995
    """
    x = _as_x(x)
    g = _as_gamma(gamma)
    e = np.exp(-np.pi / x)
    return _ret(x * x * (1 + e) / ((1 + x * x) * (1 - g * e)))


def sshi_inversion_loss(x: ArrayLike, gamma: float) -> FloatOrArray:
    """Normalised mean power dissipated by the ideal inversions.

    CIRCUITS.md §2.2 (energy bookkeeping): each inversion dissipates
    ``(1−γ²) V_M²/2`` (C = 1), two per period, so
    ``p_loss = (1−γ²) (V_M/(αθ₀))² / (2π)`` and ``P_in = P_SSHI + P_loss``.

    Parameters
    ----------
    x
        β ω > 0.
    gamma
        Inversion coefficient γ in [−1, 1].

    Returns
    -------
    float or ndarray
        P_loss / (α² θ₀² ω).

    Examples
    --------
    >>> x, g = 3.558334, 0.437475
    >>> round(sshi_inversion_loss(x, g) / p_sshi(x, g), 3)
    0.687
    """
    g = _as_gamma(gamma)
    vm = sshi_voltage_peak(x, g)
    return _ret((1 - g * g) * vm * vm / (2 * np.pi))


def sshi_power_ratio(x: ArrayLike, gamma: float) -> FloatOrArray:
    """Ratio P_SSHI/P_res at the same load, MODEL.md (6.3).

    ``1 + (x³/π)(1−E²)(1+γ)² / ((1−γE)²(1+x²))``, identical to
    ``p_sshi(x, γ)/p_standard(x)`` (CIRCUITS.md §2.2).

    Parameters
    ----------
    x
        β ω > 0.
    gamma
        Inversion coefficient γ in [−1, 1].

    Returns
    -------
    float or ndarray
        The ratio (≥ 1 for γ ≥ −1).

    Examples
    --------
    >>> round(sshi_power_ratio(1.0, 0.5), 3)
    1.373
    """
    x = _as_x(x)
    g = _as_gamma(gamma)
    e = np.exp(-np.pi / x)
    return _ret(
        1 + x**3 * (1 - e * e) * (1 + g) ** 2 / (np.pi * (1 - g * e) ** 2 * (1 + x * x))
    )


def p_sshi_high_q(x: ArrayLike, q_i: float) -> FloatOrArray:
    """High-Q asymptote of the AC (and DC) parallel SSHI power.

    CIRCUITS.md §1.2 and §2.3: ``p ≈ (4/π²) x / (1 + x/(2Q))²``, maximal at
    x = 2Q with p_max = 2Q/π².

    Parameters
    ----------
    x
        β ω > 0.
    q_i
        Inversion quality factor Q_i > 0.

    Returns
    -------
    float or ndarray
        Asymptotic p.

    Examples
    --------
    >>> round(p_sshi_high_q(40.0, 20.0) * np.pi**2 / 40.0, 12)
    1.0
    """
    x = _as_x(x)
    q = check_range("q_i", q_i, low=0.0, low_open=True)
    return _ret(4 / np.pi**2 * x / (1 + x / (2 * q)) ** 2)


def _dp_sshi_dx(x: float, gamma: float) -> float:
    # Complex-step derivative: exact to rounding, no cancellation.
    h = 1e-30 * max(1.0, x)
    return float(np.imag(p_sshi(complex(x, h), gamma)) / h)


def sshi_optimum(gamma: float) -> tuple[float, float]:
    """Optimal load x_opt = (β ω)_opt and p_max of the ideal AC SSHI.

    dp/dx = 0 is transcendental (CIRCUITS.md §2.3). A bounded Brent search
    brackets the maximum of :func:`p_sshi`, then ``brentq`` solves dp/dx = 0
    (complex-step derivative) to ~1e-14 relative in x.

    Parameters
    ----------
    gamma
        Inversion coefficient γ in [−1, 1) (no optimum exists for γ = 1).

    Returns
    -------
    x_opt, p_max : float
        The optimum and the normalised power there.

    Examples
    --------
    >>> x, p = sshi_optimum(float(np.exp(-np.pi / 3.8)))  # Q_i = 1.9
    >>> round(x, 6), round(p, 8)
    (3.558334, 0.47927714)
    """
    g = _as_gamma(gamma, high_open=True)
    if g == -1.0:
        return 1.0, 0.25
    q = -math.pi / (2 * math.log(g)) if g > 0 else 0.5
    hi = max(20.0, 8.0 * q)
    res = minimize_scalar(
        lambda s: -p_sshi(s, g),
        bounds=(1e-3, hi),
        method="bounded",
        options={"xatol": 1e-9},
    )
    x0 = float(res.x)
    a, b = x0 * (1 - 1e-3), x0 * (1 + 1e-3)
    for _ in range(40):
        if _dp_sshi_dx(a, g) > 0 > _dp_sshi_dx(b, g):
            break
        a, b = a / 1.5, b * 1.5
    else:  # pragma: no cover - unimodal in practice
        return x0, float(p_sshi(x0, g))
    x_opt = brentq(_dp_sshi_dx, a, b, args=(g,), xtol=1e-15, rtol=1e-15, maxiter=200)
    return float(x_opt), float(p_sshi(x_opt, g))


def sshi_max_power_ratio(gamma: float) -> float:
    """Max-over-load SSHI power over max-over-load standard power (AC).

    CIRCUITS.md §2.3: ``p_max(γ) / (1/4)``; 1.917109 at Q_i = 1.9. MODEL.md
    §6.4 tabulates the same ratio against γ.

    Parameters
    ----------
    gamma
        Inversion coefficient γ in [−1, 1).

    Returns
    -------
    float
        The ratio (1 at γ = −1).

    Examples
    --------
    >>> round(sshi_max_power_ratio(float(np.exp(-np.pi / 3.8))), 6)
    1.917109
    """
    return sshi_optimum(gamma)[1] / 0.25


# ---------------------------------------------------------------------------
# Motions
# ---------------------------------------------------------------------------


@dataclass(frozen=True, kw_only=True, slots=True)
class SineMotion:
    """Prescribed rotation θ(t) = θ₀ sin(ωt + φ) of the electrode pair.

    θ stands for Δθ_p, the rotation difference across the pair (θ(L) for the
    full-length pair), in the flag's flow time units (MODEL.md §6.4).

    Parameters
    ----------
    theta0
        Amplitude θ₀ > 0 [rad]; range (0, 100].
    omega
        Angular frequency ω > 0; range (0, 1e4].
    phase
        Phase φ [rad]; default 0.

    Examples
    --------
    >>> m = SineMotion(theta0=0.2, omega=2.0)
    >>> round(m.period, 6), float(m.theta_dot(0.0))
    (3.141593, 0.4)
    """

    theta0: float
    omega: float
    phase: float = 0.0

    def __post_init__(self) -> None:
        for name, hi in (("theta0", 100.0), ("omega", 1e4)):
            v = check_range(name, getattr(self, name), low=0.0, high=hi, low_open=True)
            object.__setattr__(self, name, v)
        object.__setattr__(self, "phase", check_finite("phase", self.phase))

    @property
    def period(self) -> float:
        """Period T = 2π/ω."""
        return 2.0 * math.pi / self.omega

    @property
    def t_end(self) -> float:
        """End of the motion (infinite: the motion is periodic)."""
        return math.inf

    def theta_at(self, t: ArrayLike) -> Any:
        """θ(t) = θ₀ sin(ωt + φ)."""
        return self.theta0 * np.sin(self.omega * np.asarray(t) + self.phase)

    def theta_dot(self, t: ArrayLike) -> Any:
        """dθ/dt = θ₀ ω cos(ωt + φ)."""
        return (
            self.theta0 * self.omega * np.cos(self.omega * np.asarray(t) + self.phase)
        )

    def extrema(self, t_from: float) -> Iterator[tuple[float, float, int]]:
        """Yield ``(t, theta, kind)`` of the extrema of θ at t ≥ ``t_from``.

        ``kind`` is +1 for a maximum and −1 for a minimum; in time order.
        """
        n = math.ceil(
            (self.omega * t_from + self.phase - 0.5 * math.pi) / math.pi - 1e-9
        )
        while True:
            t = (0.5 * math.pi + n * math.pi - self.phase) / self.omega
            if t >= t_from:
                kind = 1 if n % 2 == 0 else -1
                yield t, kind * self.theta0, kind
            n += 1


@dataclass(frozen=True, kw_only=True, slots=True, eq=False)
class SampledMotion:
    """A sampled rotation record θ(t_k), interpolated by a cubic spline.

    θ and dθ/dt come from ``scipy.interpolate.CubicSpline`` (not-a-knot), so
    the piezo current −(α/(U*ℓ)) dθ/dt is continuous; extrema are the exact
    roots of the spline derivative.

    Parameters
    ----------
    t
        Sample times, strictly increasing, at least 8 finite values.
    theta
        Samples θ(t_k) [rad], same length, finite.

    Raises
    ------
    ValueError
        For NaN/inf, non-monotone time, too few points or mismatched lengths.

    Examples
    --------
    >>> tt = np.linspace(0.0, 20.0, 801)
    >>> m = SampledMotion(t=tt, theta=0.1 * np.sin(tt))
    >>> bool(abs(m.theta_dot(1.0) - 0.1 * np.cos(1.0)) < 1e-9)
    True
    """

    t: NDArray[np.float64]
    theta: NDArray[np.float64]
    _spline: Any = field(init=False, repr=False)
    _dspline: Any = field(init=False, repr=False)

    MIN_POINTS = 8

    def __post_init__(self) -> None:
        t = np.asarray(self.t, dtype=float)
        th = np.asarray(self.theta, dtype=float)
        if t.ndim != 1 or th.ndim != 1 or t.shape != th.shape:
            raise ValueError(
                f"t and theta must be 1-D arrays of the same length (got "
                f"t.shape={t.shape}, theta.shape={th.shape})."
            )
        if t.size < self.MIN_POINTS:
            raise ValueError(
                f"a sampled motion needs at least {self.MIN_POINTS} points (got "
                f"{t.size}); sample several periods densely (≥ 50 points/period)."
            )
        for name, arr in (("t", t), ("theta", th)):
            bad = np.flatnonzero(~np.isfinite(arr))
            if bad.size:
                raise ValueError(
                    f"{name} must be finite (got {name}[{bad[0]}]={arr[bad[0]]})."
                )
        dt = np.diff(t)
        if np.any(dt <= 0.0):
            k = int(np.flatnonzero(dt <= 0.0)[0])
            raise ValueError(
                f"t must be strictly increasing (got t[{k}]={t[k]!r}, "
                f"t[{k + 1}]={t[k + 1]!r})."
            )
        t.setflags(write=False)
        th.setflags(write=False)
        object.__setattr__(self, "t", t)
        object.__setattr__(self, "theta", th)
        spline = CubicSpline(t, th)
        object.__setattr__(self, "_spline", spline)
        object.__setattr__(self, "_dspline", spline.derivative())

    @classmethod
    def from_csv(cls, path: str | Path) -> SampledMotion:
        """Read a record from a CSV file with header columns ``t`` and ``theta``.

        Lines starting with ``#`` are comments; other columns are ignored.

        Parameters
        ----------
        path
            CSV file.

        Returns
        -------
        SampledMotion

        Raises
        ------
        ValueError
            Missing ``t``/``theta`` columns, non-numeric cells, NaN,
            non-monotone time or too few rows; the message names the file.

        Examples
        --------
        >>> import tempfile, os
        >>> d = tempfile.mkdtemp(); f = os.path.join(d, "m.csv")
        >>> tt = np.linspace(0, 10, 11)
        >>> _ = open(f, "w").write("t,theta\\n" + "".join(
        ...     f"{a},{np.sin(a)}\\n" for a in tt))
        >>> SampledMotion.from_csv(f).t.size
        11
        """
        path = Path(path)
        with path.open(newline="") as fh:
            rows = [
                r for r in csv.reader(fh) if r and not r[0].lstrip().startswith("#")
            ]
        if not rows:
            raise ValueError(f"{path}: empty CSV; expected header 't,theta'.")
        header = [h.strip().lower() for h in rows[0]]
        if "t" not in header or "theta" not in header:
            raise ValueError(
                f"{path}: CSV must have columns 't' and 'theta' (got columns "
                f"{rows[0]!r})."
            )
        it, ith = header.index("t"), header.index("theta")
        tt, th = [], []
        for n, row in enumerate(rows[1:], start=2):
            try:
                tt.append(float(row[it]))
                th.append(float(row[ith]))
            except (ValueError, IndexError):
                raise ValueError(
                    f"{path}: row {n} is not numeric in columns t, theta (got {row!r})."
                ) from None
        try:
            return cls(t=np.array(tt), theta=np.array(th))
        except ValueError as exc:
            raise ValueError(f"{path}: {exc}") from None

    @property
    def period(self) -> None:
        """No known period (a record)."""
        return None

    @property
    def t_end(self) -> float:
        """Last sample time."""
        return float(self.t[-1])

    def theta_at(self, t: ArrayLike) -> Any:
        """Spline θ(t)."""
        return self._spline(t)

    def theta_dot(self, t: ArrayLike) -> Any:
        """Spline derivative dθ/dt."""
        return self._dspline(t)

    def extrema(self, t_from: float) -> Iterator[tuple[float, float, int]]:
        """Yield ``(t, theta, kind)`` at the zeros of the spline derivative.

        ``kind`` is +1 for a maximum, −1 for a minimum (sign of −θ'').
        """
        roots = np.asarray(self._dspline.roots(extrapolate=False), dtype=float)
        roots = np.unique(
            roots[(roots >= t_from) & (roots > self.t[0]) & (roots < self.t[-1])]
        )
        d2 = self._spline.derivative(2)
        for r in roots:
            c = float(d2(r))
            if c != 0.0:  # inflection points with zero slope are not extrema
                yield float(r), float(self._spline(r)), (1 if c < 0 else -1)
