"""Prescribed motions θ(t) that drive a circuit without the flag."""

from __future__ import annotations

import csv
import math
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from piezoflag.errors import check_finite, check_range

__all__ = ["SampledMotion", "SineMotion"]


@dataclass(frozen=True, kw_only=True, slots=True)
class SineMotion:
    """Prescribed rotation θ(t) = θ₀ sin(ωt + φ) of the electrode pair.

    θ stands for Δθ_p, the rotation difference across the pair (θ(L) for the
    full-length pair), in the flag's flow time units (docs/model.md §7.4–§7.5).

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
        from scipy.interpolate import CubicSpline  # lazy: keep import light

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
