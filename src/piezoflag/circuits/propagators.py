"""Propagators of the prescribed-motion circuits (internal to :mod:`prescribed`).

The exact propagator for a sine motion (the linear circuit ODE solved in
closed form on each segment between switches, with every energy integral as
an exact sum of exponential integrals), the DOP853 propagator for sampled
records, and the trigger/cycle-boundary filters. Equations and energy
identity: see the :mod:`piezoflag.prescribed` module docstring.
"""

from __future__ import annotations

import itertools
import math
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from piezoflag.circuits.motion import SampledMotion, SineMotion
from piezoflag.circuits.sshi_rlc import SSHIRLCCircuit

Motion = SineMotion | SampledMotion
_F = NDArray[np.float64]


# ---------------------------------------------------------------------------
# Exact propagator: sums of complex exponentials
# ---------------------------------------------------------------------------


def _phi1(w: NDArray[np.complex128]) -> NDArray[np.complex128]:
    """(e^w − 1)/w, accurate near w = 0."""
    w = np.asarray(w, dtype=complex)
    out = np.empty_like(w)
    small = np.abs(w) < 0.1
    ws = w[small]
    s = np.zeros_like(ws)
    term = np.ones_like(ws)
    for n in range(16):
        s += term
        term = term * ws / (n + 2)
    out[small] = s
    wl = w[~small]
    out[~small] = (np.exp(wl) - 1.0) / wl
    return out


class _ExpSum:
    """Real function f(τ) = Re Σ a_m e^{z_m τ} (conjugate pairs included)."""

    __slots__ = ("a", "z")

    def __init__(self, a: Any, z: Any) -> None:
        self.a = np.asarray(a, dtype=complex)
        self.z = np.asarray(z, dtype=complex)

    def __call__(self, tau: Any) -> Any:
        tau = np.asarray(tau, dtype=float)
        return np.real(np.exp(np.multiply.outer(tau, self.z)) @ self.a)

    def deriv(self) -> _ExpSum:
        return _ExpSum(self.a * self.z, self.z)

    def int_prod(self, other: _ExpSum, h: float) -> float:
        """∫_0^h f g dτ, exactly (up to rounding)."""
        zz = np.add.outer(self.z, other.z)
        aa = np.multiply.outer(self.a, other.a)
        return float(np.real(np.sum(aa * h * _phi1(zz * h))))


def _bracket_roots(f: Any, grid: _F) -> list[tuple[float, float, float, float]]:
    vals = f(grid)
    out = []
    for i in range(1, grid.size):
        if vals[i - 1] == 0.0 and i > 1:
            continue
        if vals[i - 1] * vals[i] < 0.0 or (vals[i] == 0.0 and vals[i - 1] != 0.0):
            out.append((grid[i - 1], grid[i], vals[i - 1], vals[i]))
    return out


class Segment:
    """Solution on [t0, t_end] with energies (from t0) and a sampler."""

    __slots__ = (
        "e_harv",
        "e_in",
        "e_loss",
        "j_end",
        "reason",
        "sample",
        "t0",
        "t_end",
        "v_end",
    )

    def __init__(self, **kw: Any) -> None:
        for k, val in kw.items():
            setattr(self, k, val)


class Propagator:
    """Shared constants of one run."""

    def __init__(
        self,
        circuit: Any,
        motion: Motion,
        u_star: float,
        ell: float,
        rtol: float,
        atol: float,
    ) -> None:
        self.motion = motion
        self.beta = circuit.beta
        self.alpha = circuit.alpha
        self.k = circuit.alpha / (u_star * ell)
        self.u_star = u_star
        self.ell = ell
        self.resolved = isinstance(circuit, SSHIRLCCircuit)
        self.big_gamma = circuit.gamma if self.resolved else math.inf
        self.zeta = circuit.zeta if self.resolved else 0.0
        self.rtol = rtol
        self.atol = atol
        self.lockout = getattr(circuit, "lockout", 0.0)

    # -- exact (sine) ------------------------------------------------------
    def _drive(self, t0: float) -> complex:
        m = self.motion
        return m.theta0 * m.omega * np.exp(1j * (m.omega * t0 + m.phase))

    def exact_open(
        self, t0: float, v0: float, t_lim: float, peak: tuple[int, float] | None
    ) -> Segment:
        m, b = self.motion, self.beta
        w = m.omega
        d = self._drive(t0)
        cf = -self.k * d / (1j * w + 1.0 / b)  # forced response at τ = 0
        v = _ExpSum(
            [cf / 2, np.conj(cf) / 2, v0 - cf.real], [1j * w, -1j * w, -1.0 / b]
        )
        thd = _ExpSum([d / 2, np.conj(d) / 2], [1j * w, -1j * w])
        h = t_lim - t0
        reason = "limit"
        if peak is not None:
            tau = self._exact_peak(v, h, t0, peak)
            if tau is not None:
                h, reason = tau, "peak"
        return self._exact_segment(t0, h, reason, v, None, thd)

    def _exact_peak(
        self, v: _ExpSum, h: float, t0: float, peak: tuple[int, float]
    ) -> float | None:
        s_req, t_earliest = peak
        dv = v.deriv()
        if not math.isfinite(h):
            raise RuntimeError("unbounded open segment")  # pragma: no cover
        dx = min(self.motion.period / 256, self.beta / 4)
        n = int(min(max(64, math.ceil(h / dx)), 20000))
        grid = np.linspace(0.0, h, n + 1)
        for a, c, fa, fc in _bracket_roots(dv, grid):
            r = (
                c
                if fc == 0.0
                else brentq(dv, a, c, xtol=1e-15 * max(1.0, c), rtol=1e-15)
            )
            s = 1 if v(r) > 0 else -1
            is_max = fa > 0.0 > fc or (fc == 0.0 and fa > 0)
            if (is_max and s > 0) or (not is_max and s < 0):
                if (s_req == 0 or s == s_req) and t0 + r >= t_earliest and r > 0:
                    return float(r)
        return None

    def exact_closed(self, t0: float, v0: float, j0: float, t_lim: float) -> Segment:
        m, b, g, z = self.motion, self.beta, self.big_gamma, self.zeta
        w = m.omega
        a_mat = np.array([[-1.0 / b, -1.0], [g * g, -2.0 * z * g]])
        d = self._drive(t0)
        cf = np.linalg.solve(1j * w * np.eye(2) - a_mat, np.array([-self.k * d, 0.0]))
        lam, p = np.linalg.eig(a_mat.astype(complex))
        c = np.linalg.solve(p, np.array([v0, j0]) - cf.real)
        zs = [1j * w, -1j * w, lam[0], lam[1]]
        v = _ExpSum([cf[0] / 2, np.conj(cf[0]) / 2, c[0] * p[0, 0], c[1] * p[0, 1]], zs)
        jj = _ExpSum(
            [cf[1] / 2, np.conj(cf[1]) / 2, c[0] * p[1, 0], c[1] * p[1, 1]], zs
        )
        thd = _ExpSum([d / 2, np.conj(d) / 2], [1j * w, -1j * w])
        # first return of j to zero
        wd = float(np.max(np.abs(lam.imag)))
        span = 3.0 * math.pi / wd if wd > 0 else 20.0 / float(np.min(np.abs(lam.real)))
        h_lim = t_lim - t0
        h_search = min(span, h_lim)
        # start just after τ = 0 when j0 = 0, so a rounding-level j(0) is ignored
        grid = np.linspace(0.0 if j0 != 0.0 else h_search * 5e-5, h_search, 193)
        ref = j0 if j0 != 0.0 else jj.deriv()(0.0)
        h, reason = h_lim, "limit"
        for a, cc, _fa, fc in _bracket_roots(lambda s: ref * jj(s), grid):
            r = (
                cc
                if fc == 0.0
                else brentq(jj, a, cc, xtol=1e-15 * max(1.0, cc), rtol=1e-15)
            )
            h, reason = float(r), "opened"
            break
        else:
            if span < h_lim:  # no current zero: open by force (energy dropped)
                h, reason = span, "forced"
        return self._exact_segment(t0, h, reason, v, jj, thd)

    def _exact_segment(
        self,
        t0: float,
        h: float,
        reason: str,
        v: _ExpSum,
        jj: _ExpSum | None,
        thd: _ExpSum,
    ) -> Segment:
        e_h = self.ell / self.beta * v.int_prod(v, h)
        e_in = -(self.alpha / self.u_star) * thd.int_prod(v, h)
        e_l = (
            0.0
            if jj is None
            else self.ell * 2 * self.zeta / self.big_gamma * jj.int_prod(jj, h)
        )
        j_end = 0.0 if jj is None else float(jj(h))
        if reason == "opened":
            j_end = 0.0

        def sample(tt: _F) -> tuple[_F, _F]:
            tau = np.asarray(tt) - t0
            return v(tau), (np.zeros_like(tau) if jj is None else jj(tau))

        return Segment(
            t0=t0,
            t_end=t0 + h,
            reason=reason,
            v_end=float(v(h)),
            j_end=j_end,
            e_harv=e_h,
            e_in=e_in,
            e_loss=e_l,
            sample=sample,
        )

    # -- ODE (any motion) ----------------------------------------------------
    def ode_open(
        self, t0: float, v0: float, t_lim: float, peak: tuple[int, float] | None
    ) -> Segment:
        b, k, thd = self.beta, self.k, self.motion.theta_dot
        cin, ell = -self.alpha / self.u_star, self.ell

        def rhs(t: float, y: _F) -> list[float]:
            td = float(thd(t))
            return [-y[0] / b - k * td, ell * y[0] ** 2 / b, cin * td * y[0]]

        def dv(t: float, y: _F) -> float:
            return -y[0] / b - k * float(thd(t))

        ev_max = lambda t, y: dv(t, y)  # noqa: E731
        ev_min = lambda t, y: dv(t, y)  # noqa: E731
        ev_max.direction, ev_min.direction = -1, 1  # type: ignore[attr-defined]
        sol = solve_ivp(
            rhs,
            (t0, t_lim),
            [v0, 0.0, 0.0],
            method="DOP853",
            rtol=self.rtol,
            atol=self.atol,
            dense_output=True,
            events=[ev_max, ev_min] if peak is not None else None,
        )
        t_end, reason = t_lim, "limit"
        if peak is not None:
            s_req, t_earliest = peak
            cands = sorted(
                [(te, 1) for te in sol.t_events[0]]
                + [(te, -1) for te in sol.t_events[1]]
            )
            for te, kind in cands:
                s = 1 if sol.sol(te)[0] > 0 else -1
                if s == kind and (s_req in (0, s)) and te >= t_earliest and te > t0:
                    t_end, reason = float(te), "peak"
                    break
        y = sol.sol(t_end) if t_end != sol.t[-1] else sol.y[:, -1]

        def sample(tt: _F) -> tuple[_F, _F]:
            vv = sol.sol(np.asarray(tt))[0]
            return vv, np.zeros_like(vv)

        return Segment(
            t0=t0,
            t_end=t_end,
            reason=reason,
            v_end=float(y[0]),
            j_end=0.0,
            e_harv=float(y[1]),
            e_in=float(y[2]),
            e_loss=0.0,
            sample=sample,
        )

    def ode_closed(self, t0: float, v0: float, j0: float, t_lim: float) -> Segment:
        b, k, thd, g, z = (
            self.beta,
            self.k,
            self.motion.theta_dot,
            self.big_gamma,
            self.zeta,
        )
        cin, ell, cl = -self.alpha / self.u_star, self.ell, self.ell * 2 * z / g

        def rhs(t: float, y: _F) -> list[float]:
            td = float(thd(t))
            return [
                -y[0] / b - k * td - y[1],
                g * g * y[0] - 2 * z * g * y[1],
                ell * y[0] ** 2 / b,
                cin * td * y[0],
                cl * y[1] ** 2,
            ]

        ref = j0 if j0 != 0.0 else g * g * v0
        ev = lambda t, y: y[1]  # noqa: E731
        ev.terminal, ev.direction = True, (-1 if ref > 0 else 1)  # type: ignore[attr-defined]
        wd = g * math.sqrt(max(1.0 - z * z, 1e-12))
        max_step = math.pi / wd / 16
        sol = solve_ivp(
            rhs,
            (t0, t_lim),
            [v0, j0, 0.0, 0.0, 0.0],
            method="DOP853",
            rtol=self.rtol,
            atol=self.atol,
            dense_output=True,
            events=[ev],
            max_step=max_step,
        )
        reason = "opened" if sol.status == 1 else "limit"
        t_end = float(sol.t[-1])
        y = sol.y[:, -1]

        def sample(tt: _F) -> tuple[_F, _F]:
            yy = sol.sol(np.asarray(tt))
            return yy[0], yy[1]

        return Segment(
            t0=t0,
            t_end=t_end,
            reason=reason,
            v_end=float(y[0]),
            j_end=0.0 if reason == "opened" else float(y[1]),
            e_harv=float(y[2]),
            e_in=float(y[3]),
            e_loss=float(y[4]),
            sample=sample,
        )


# ---------------------------------------------------------------------------
# Triggers and cycles
# ---------------------------------------------------------------------------


def accepted_extrema(
    motion: Motion, t_from: float, lockout: float, hysteresis: float
) -> Any:
    """Extrema of θ filtered by strict alternation, lock-out and hysteresis.

    CIRCUITS.md §3.3 / MODEL.md §5.5(a): a max must follow a min; extrema
    closer than ``lockout`` to the last accepted one, or that moved by less
    than ``hysteresis`` × the last peak-to-peak swing, are ignored.
    """
    last_t, last_th, last_kind, swing = -math.inf, None, 0, None
    lo = hi = float(motion.theta_at(t_from))
    for t, th, kind in motion.extrema(t_from):
        lo, hi = min(lo, th), max(hi, th)
        if kind == last_kind or t - last_t < lockout:
            continue
        # before a full swing is known, compare with the range seen so far
        ref = swing if swing is not None else hi - lo
        if last_th is not None and abs(th - last_th) < hysteresis * ref:
            continue
        if last_th is not None:
            swing = abs(th - last_th)
        last_t, last_th, last_kind = t, th, kind
        yield t, th, kind


def cycle_boundaries(
    motion: Motion, t0: float, delay: float, lockout: float, hysteresis: float
) -> Any:
    """Cycle boundaries: a quarter period after each maximum (+ delay).

    For a record, midway between each accepted maximum and the next accepted
    minimum (same filter as the trigger, so ripple does not split cycles).
    """
    if isinstance(motion, SineMotion):
        t_max = next(t for t, _, kind in motion.extrema(t0) if kind == 1)
        n = 0
        while True:
            yield t_max + delay + motion.period * (0.25 + n)
            n += 1
    ext = list(accepted_extrema(motion, t0, lockout, hysteresis))
    for (ta, _, ka), (tb, _, _) in itertools.pairwise(ext):
        if ka == 1:
            yield 0.5 * (ta + tb) + delay
    yield math.inf


# ---------------------------------------------------------------------------
# Driver
# ---------------------------------------------------------------------------
