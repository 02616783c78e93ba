"""Continuation of periodic orbits in any case parameter (docs/orbits.md §3).

:func:`continue_orbits` follows a branch of periodic orbits
(:func:`~piezoflag.analysis.orbits.periodic_orbit`) from ``start`` towards
``stop`` in one parameter λ of the flag (``u_star``, ``m_star``, ``h_star``,
``c_d``), of pair 0's circuit (``alpha``, ``beta``, ``q_i``, ``omega_0``, …)
or of pair 0's electrode (``s_minus``, ``s_plus``):

* ``"natural"``: λ stepped, each orbit from its neighbour's;
* ``"arclength"`` (pseudo-arclength, Keller): unknowns (x₀, T, λ̃) with
  λ̃ = (λ − start)/|stop − start|, the arclength condition
  tᵀ(z − z_pred) = 0 closing Newton's system, ∂x(T)/∂λ by a forward
  difference of the period map; it turns around folds of cycles.

Step control: the step grows by 1.5 after a corrector of ≤ 3 iterations and
halves after a failure, between ``min_step`` and ``max_step``.

Detection between successive points (docs/orbits.md (3.3)): a fold (dλ/ds
changes sign), a period doubling (a real multiplier crosses −1), a
Neimark–Sacker crossing (a complex pair crosses the unit circle), a branch
point (a real multiplier crosses +1 without a fold), a grazing of the
switching guard (the switch count per period changes; a ``stall`` label marks
where the step fell below its minimum with no fold, typically a non-smooth
point of the hybrid flow) and the Hopf point (the
leading linear growth rate changes sign, located by Brent's method on the
linear stability of :mod:`piezoflag.model.stability`). Each is located by
linear interpolation of its test function between the two points.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any, cast

import numpy as np
from numpy.typing import NDArray

from piezoflag.analysis.orbits import (
    OrbitOptions,
    PeriodicOrbit,
    orbit_time_step,
    periodic_orbit,
)
from piezoflag.circuits.electrode import ElectrodePair
from piezoflag.integrate.variational import period_map
from piezoflag.model.stability import leading_mode
from piezoflag.model.system import FlagSystem
from piezoflag.params.flag import FlagParams
from piezoflag.params.options import SolverOptions

__all__ = [
    "Bifurcation",
    "Branch",
    "BranchPoint",
    "ContinuationOptions",
    "HopfFit",
    "continue_orbits",
    "get_parameter",
    "hopf_fit",
    "set_parameter",
]

FloatArray = NDArray[np.float64]
Pairs = tuple[ElectrodePair, ...]

_FLAG_PARAMS = ("u_star", "m_star", "h_star", "c_d")
_ELECTRODE_PARAMS = ("s_minus", "s_plus")


def get_parameter(flag: FlagParams, pairs: Sequence[ElectrodePair], name: str) -> float:
    """The value of continuation parameter ``name`` (see :func:`set_parameter`).

    Examples
    --------
    >>> get_parameter(FlagParams(u_star=14.5, m_star=0.67, h_star=0.3), (), "u_star")
    14.5
    """
    if name in _FLAG_PARAMS:
        return float(getattr(flag, name))
    if not pairs:
        raise ValueError(f"param={name!r} needs an electrode pair (the case has none).")
    if name in _ELECTRODE_PARAMS:
        return float(getattr(pairs[0], name))
    c = pairs[0].circuit
    if name not in {f.name for f in dataclasses.fields(c)}:
        raise ValueError(
            f"param must be one of {', '.join(_FLAG_PARAMS + _ELECTRODE_PARAMS)} or a "
            f"field of pair 0's {c.kind!r} circuit (got param={name!r})."
        )
    value = getattr(c, name)
    if not isinstance(value, int | float) or isinstance(value, bool):
        raise ValueError(f"param={name!r} of the {c.kind!r} circuit is not a number.")
    return float(value)


def set_parameter(
    flag: FlagParams, pairs: Sequence[ElectrodePair], name: str, value: float
) -> tuple[FlagParams, Pairs]:
    """(flag, pairs) with parameter ``name`` set to ``value``: a field of the
    flag, of pair 0's electrode or of pair 0's circuit (validated there).

    Examples
    --------
    >>> flag, _ = set_parameter(FlagParams(u_star=14.5, m_star=0.67, h_star=0.3),
    ...     (), "u_star", 13.0)
    >>> flag.u_star
    13.0
    """
    get_parameter(flag, pairs, name)  # validates the name
    pairs = tuple(pairs)
    # a field chosen at run time: the replaced class validates it
    change: dict[str, Any] = {name: float(value)}
    if name in _FLAG_PARAMS:
        return dataclasses.replace(flag, **change), pairs
    p0 = pairs[0]
    if name in _ELECTRODE_PARAMS:
        p0 = dataclasses.replace(p0, **change)
    else:
        p0 = dataclasses.replace(p0, circuit=dataclasses.replace(p0.circuit, **change))
    return flag, (p0, *pairs[1:])


@dataclass(frozen=True, kw_only=True, slots=True)
class ContinuationOptions:
    """Step control and stopping of :func:`continue_orbits`.

    Parameters
    ----------
    method
        ``"arclength"`` (default) or ``"natural"``.
    step, min_step, max_step
        First, smallest and largest step, as fractions of |stop − start|
        (0 < min_step ≤ step ≤ max_step ≤ 1).
    max_points
        Most branch points (2 to 10000).
    corrector_iter
        Most Newton iterations of one corrector (2 to 50).
    min_amplitude
        The branch ends at the Hopf point when A falls below this (> 0).

    Examples
    --------
    >>> ContinuationOptions(method="natural").step
    0.05
    """

    method: str = "arclength"
    step: float = 0.05
    min_step: float = 1e-4
    max_step: float = 0.2
    max_points: int = 200
    corrector_iter: int = 8
    min_amplitude: float = 1e-3

    def __post_init__(self) -> None:
        if self.method not in ("arclength", "natural"):
            raise ValueError(
                f"method must be 'arclength' or 'natural' (got method={self.method!r})."
            )
        if not 0.0 < self.min_step <= self.step <= self.max_step <= 1.0:
            raise ValueError(
                "steps must satisfy 0 < min_step <= step <= max_step <= 1 (got "
                f"min_step={self.min_step!r}, step={self.step!r}, "
                f"max_step={self.max_step!r})."
            )
        if not 2 <= self.max_points <= 10000:
            raise ValueError(
                "max_points must be in [2, 10000] "
                f"(got max_points={self.max_points!r})."
            )
        if not 2 <= self.corrector_iter <= 50:
            raise ValueError(
                "corrector_iter must be in [2, 50] "
                f"(got corrector_iter={self.corrector_iter!r})."
            )
        if not self.min_amplitude > 0.0:
            raise ValueError(
                f"min_amplitude must be > 0 (got min_amplitude={self.min_amplitude!r})."
            )


@dataclass(frozen=True, kw_only=True, eq=False)
class BranchPoint:
    """One orbit of a branch.

    Attributes
    ----------
    value : float
        λ.
    orbit : PeriodicOrbit
        The orbit, its multipliers and metrics.
    dlambda_ds : float
        λ̃ component of the unit tangent (natural: ±1).
    growth_rate : float
        Leading linear growth rate of the rest state at λ.
    """

    value: float
    orbit: PeriodicOrbit
    dlambda_ds: float
    growth_rate: float

    @property
    def n_switches(self) -> float:
        """Switches per period summed over pairs (NaN without metrics)."""
        lc = self.orbit.cycle
        return float(sum(lc.switches_per_period)) if lc is not None else math.nan


@dataclass(frozen=True, kw_only=True, slots=True)
class Bifurcation:
    """A detected bifurcation: ``kind``, the located ``value`` and the index
    ``index`` of the branch point after it."""

    kind: str
    value: float
    index: int
    detail: str = ""


@dataclass(frozen=True, kw_only=True, eq=False)
class Branch:
    """A branch of periodic orbits from :func:`continue_orbits` (or switched
    from another at a period doubling, :mod:`piezoflag.analysis.branch_switching`)."""

    param: str
    method: str
    points: tuple[BranchPoint, ...]
    bifurcations: tuple[Bifurcation, ...]
    status: str
    message: str
    flag: FlagParams
    pairs: Pairs = field(default=())
    #: a name for the branch ("primary", "period_doubling_1", …) and the
    #: label of the branch it was switched from ("" for a primary branch)
    label: str = "primary"
    parent: str = ""

    @property
    def values(self) -> FloatArray:
        """λ of each point."""
        return np.array([p.value for p in self.points])

    @property
    def amplitudes(self) -> FloatArray:
        """A of each point."""
        return np.array(
            [
                p.orbit.cycle.amplitude if p.orbit.cycle else math.nan
                for p in self.points
            ]
        )


def _classify(mu: NDArray[np.complex128]) -> tuple[int, int, int, float, float]:
    """Counts of non-trivial multipliers outside the unit circle: real > 1,
    real < −1, complex; and the test values of the most negative real and
    the largest complex multiplier (|μ| − 1)."""
    if mu.size == 0:
        return 0, 0, 0, math.nan, math.nan
    k = int(np.argmin(np.abs(mu - 1.0)))
    others = np.delete(mu, k)
    real = np.abs(others.imag) <= 1e-9 * np.maximum(np.abs(others), 1.0)
    pos = int(np.sum(real & (others.real > 1.0)))
    neg = int(np.sum(real & (others.real < -1.0)))
    cplx = int(np.sum(~real & (np.abs(others) > 1.0)))
    negs = others[real & (others.real < 0.0)]
    t_pd = float(np.max(-negs.real) - 1.0) if negs.size else math.nan
    cs = others[~real]
    t_ns = float(np.max(np.abs(cs)) - 1.0) if cs.size else math.nan
    return pos, neg, cplx, t_pd, t_ns


def _interp(v0: float, v1: float, f0: float, f1: float) -> float:
    """The zero of the line through (v0, f0), (v1, f1), or the midpoint."""
    if math.isfinite(f0) and math.isfinite(f1) and f0 != f1:
        return float(v0 + (v1 - v0) * f0 / (f0 - f1))
    return 0.5 * (v0 + v1)


def _detect(
    a: BranchPoint, b: BranchPoint, index: int, hopf: Callable[[float, float], float]
) -> list[Bifurcation]:
    """The bifurcations between successive points a and b."""
    out: list[Bifurcation] = []
    ca, cb = _classify(a.orbit.floquet), _classify(b.orbit.floquet)
    va, vb = a.value, b.value
    fold = a.dlambda_ds * b.dlambda_ds < 0.0
    if fold:
        out.append(
            Bifurcation(
                kind="fold",
                value=_interp(va, vb, a.dlambda_ds, b.dlambda_ds),
                index=index,
                detail="dlambda/ds changes sign",
            )
        )
    elif ca[0] != cb[0]:
        out.append(
            Bifurcation(
                kind="branch_point",
                value=0.5 * (va + vb),
                index=index,
                detail="a real multiplier crosses +1 without a fold",
            )
        )
    if ca[1] != cb[1]:
        out.append(
            Bifurcation(
                kind="period_doubling",
                value=_interp(va, vb, ca[3], cb[3]),
                index=index,
                detail="a real multiplier crosses -1",
            )
        )
    if ca[2] != cb[2]:
        out.append(
            Bifurcation(
                kind="neimark_sacker",
                value=_interp(va, vb, ca[4], cb[4]),
                index=index,
                detail="a complex pair crosses |mu| = 1",
            )
        )
    sa, sb = a.n_switches, b.n_switches
    if math.isfinite(sa) and math.isfinite(sb) and round(sa) != round(sb):
        out.append(
            Bifurcation(
                kind="grazing",
                value=0.5 * (va + vb),
                index=index,
                detail=f"switches per period {sa:g} -> {sb:g}",
            )
        )
    if a.growth_rate * b.growth_rate < 0.0:
        out.append(
            Bifurcation(
                kind="hopf",
                value=hopf(va, vb),
                index=index,
                detail="the rest state's leading growth rate changes sign",
            )
        )
    return out


class _Problem:
    """The shooting equations of one branch with λ free (arclength corrector)."""

    def __init__(
        self,
        flag: FlagParams,
        pairs: Pairs,
        param: str,
        start: float,
        span: float,
        opts: SolverOptions,
    ) -> None:
        self.flag, self.pairs, self.param = flag, pairs, param
        self.start, self.span, self.opts = start, span, opts

    def system(self, lam_s: float) -> FlagSystem:
        f, p = set_parameter(
            self.flag, self.pairs, self.param, self.start + lam_s * self.span
        )
        return FlagSystem(f, p)

    def residual(
        self, z: FloatArray, base: PeriodicOrbit, n_steps: int, tangent: bool
    ) -> tuple[FloatArray, Any, FlagSystem, FloatArray]:
        """G(z) = (x(T) − x₀, y₀(1)) and the period map, at z = (x_act, T, λ̃)."""
        act = base.active
        na = act.size
        sysm = self.system(float(z[na + 1]))
        x0 = base.x0.copy()
        x0[act] = z[:na]
        T = float(z[na])
        pm = period_map(sysm, x0, T, T / n_steps, base.discrete, tangent=tangent)
        G = np.empty(na + 1)
        G[:na] = pm.x_end[act] - x0[act]
        G[na] = float(sysm.basis.tip @ x0[: sysm.n_modes])
        return G, pm, sysm, x0

    def jacobian(
        self, z: FloatArray, base: PeriodicOrbit, n_steps: int
    ) -> tuple[FloatArray, FloatArray, Any]:
        """G and ∂G/∂z, shape (na + 1, na + 2)."""
        act = base.active
        na = act.size
        G, pm, sysm, _x0 = self.residual(z, base, n_steps, True)
        if not pm.ok:
            raise np.linalg.LinAlgError("singular mass matrix along the orbit")
        fT, _ = sysm.compiled_rhs(pm.x_end, pm.discrete.mode[: sysm.n_pairs])
        Jz = np.zeros((na + 1, na + 2))
        Jz[:na, :na] = pm.monodromy[np.ix_(act, act)] - np.eye(na)
        Jz[:na, na] = fT[act]
        Jz[na, : sysm.n_modes] = sysm.basis.tip
        d = 1e-6 * max(1.0, abs(z[na + 1]))
        zp = z.copy()
        zp[na + 1] += d
        Gp, _, _, _ = self.residual(zp, base, n_steps, False)
        Jz[:, na + 1] = (Gp - G) / d
        return G, Jz, pm


def _tangent(Jz: FloatArray, t_old: FloatArray) -> FloatArray:
    """The unit null vector of Jz oriented along ``t_old``."""
    A = np.vstack([Jz, t_old])
    rhs = np.zeros(A.shape[0])
    rhs[-1] = 1.0
    t = cast(FloatArray, np.linalg.solve(A, rhs))  # float64 in, float64 out
    t /= np.linalg.norm(t)
    return t if t @ t_old >= 0.0 else -t


def _corrector(
    prob: _Problem,
    base: PeriodicOrbit,
    z_pred: FloatArray,
    t: FloatArray,
    max_iter: int,
    tol: float,
) -> tuple[FloatArray, FloatArray, int] | None:
    """Newton on (G(z), tᵀ(z − z_pred)) = 0; (z, new tangent, iterations)."""
    z = z_pred.copy()
    na = base.active.size
    # the grid rule of periodic_orbit, so that its final solve is one step
    dt = orbit_time_step(prob.system(float(z[na + 1])), prob.opts)
    n_steps = max(math.ceil(z[na] / dt - 1e-9), 1)
    for it in range(1, max_iter + 1):
        try:
            G, Jz, _pm = prob.jacobian(z, base, n_steps)
        except (np.linalg.LinAlgError, ValueError):
            return None
        F = np.append(G, t @ (z - z_pred))
        if not np.all(np.isfinite(F)):
            return None
        if np.max(np.abs(G)) < tol:
            try:
                return z, _tangent(Jz, t), it
            except np.linalg.LinAlgError:
                # measured: sshi-rlc α = 0.5 as the orbit shrinks onto the rest
                # state (A = 0.01); a failed step halves and retries
                return None
        try:
            dz = np.linalg.solve(np.vstack([Jz, t]), -F)
        except np.linalg.LinAlgError:
            return None
        z = z + dz
    return None


def _point(
    prob: _Problem,
    lam_s: float,
    guess: PeriodicOrbit,
    oo: OrbitOptions,
    dlds: float,
) -> BranchPoint | None:
    """The converged orbit at λ̃ with its multipliers and metrics."""
    f, p = set_parameter(
        prob.flag, prob.pairs, prob.param, prob.start + lam_s * prob.span
    )
    orb = periodic_orbit(f, p, guess, prob.opts, oo)
    if not orb.converged:
        return None
    return BranchPoint(
        value=prob.start + lam_s * prob.span,
        orbit=orb,
        dlambda_ds=dlds,
        growth_rate=leading_mode(f, p).growth_rate,
    )


def _hopf_locator(prob: _Problem) -> Callable[[float, float], float]:
    def rate(v: float) -> float:
        f, p = set_parameter(prob.flag, prob.pairs, prob.param, v)
        return leading_mode(f, p).growth_rate

    def locate(a: float, b: float) -> float:
        from scipy.optimize import brentq

        try:
            return float(brentq(rate, a, b, xtol=1e-10))
        except ValueError:
            return 0.5 * (a + b)

    return locate


def continue_orbits(
    flag: FlagParams,
    pairs: Sequence[ElectrodePair],
    param: str,
    start: float,
    stop: float,
    *,
    guess: PeriodicOrbit | Any = None,
    options: SolverOptions | None = None,
    continuation: ContinuationOptions | None = None,
    orbit_options: OrbitOptions | None = None,
    callback: Callable[[BranchPoint], None] | None = None,
) -> Branch:
    """Follow the branch of periodic orbits in ``param`` from ``start`` to ``stop``.

    Parameters
    ----------
    flag, pairs
        The case; ``param`` is set to ``start`` for the first orbit.
    param
        A flag field, ``s_minus``/``s_plus`` or a field of pair 0's circuit.
    start, stop
        The range of λ (either order).
    guess
        Guess of the first orbit (:func:`periodic_orbit`'s), default a
        transient at ``start``.
    options
        Solver options (dt; the transient's).
    continuation
        Method and step control.
    orbit_options
        Newton of each orbit.
    callback
        Called with each new point (a store writes it there).

    Returns
    -------
    Branch
        Its ``status`` is ``"done"`` (reached ``stop``), ``"hopf"`` (the
        amplitude fell to ``min_amplitude``: the branch ends at the Hopf point),
        ``"step_too_small"``, ``"max_points"`` or ``"no_start"``.

    Examples
    --------
    >>> from piezoflag import StandardCircuit
    >>> flag = FlagParams(u_star=14.5, m_star=0.67, h_star=0.3, n_modes=4)
    >>> pairs = [ElectrodePair(circuit=StandardCircuit(alpha=0.065, beta=0.9))]
    >>> br = continue_orbits(flag, pairs, "u_star", 14.5, 14.0, continuation=
    ...     ContinuationOptions(method="natural", step=0.5, max_step=0.5))
    >>> br.status, len(br.points), all(p.orbit.stable for p in br.points)
    ('done', 3, True)
    """
    if start == stop or not (math.isfinite(start) and math.isfinite(stop)):
        raise ValueError(
            f"start and stop must be finite and differ (got {start!r}, {stop!r})."
        )
    co = continuation if continuation is not None else ContinuationOptions()
    oo = orbit_options if orbit_options is not None else OrbitOptions()
    opts = options if options is not None else SolverOptions()
    pairs = tuple(pairs)
    get_parameter(flag, pairs, param)
    span = abs(stop - start)
    direction = 1.0 if stop > start else -1.0
    prob = _Problem(flag, pairs, param, start, span * direction, opts)
    hopf = _hopf_locator(prob)
    first = _point(prob, 0.0, guess, oo, 1.0)
    if first is None:
        f0, p0 = set_parameter(flag, pairs, param, start)
        why = periodic_orbit(f0, p0, guess, opts, oo).message
        return Branch(
            param=param,
            method=co.method,
            points=(),
            bifurcations=(),
            status="no_start",
            message=f"no orbit at {param}={start:g}: {why}",
            flag=flag,
            pairs=pairs,
        )
    points = [first]
    if callback is not None:
        callback(first)
    bifs: list[Bifurcation] = []
    na = first.orbit.active.size
    t = np.zeros(na + 2)
    t[-1] = 1.0
    ds = co.step
    status, message = "max_points", f"stopped after {co.max_points} points"
    while len(points) < co.max_points:
        prev = points[-1]
        lam_s = (prev.value - start) / (span * direction)
        nxt, iters, t_new = _advance(prob, prev, lam_s, t, ds, co, oo)
        if nxt is not None and _collapsed(nxt, co) and not _collapsed(prev, co, 4.0):
            # a step past the Hopf point (or up from a small orbit) lands on the
            # rest state: shorten it, keep the last tangent (docs/orbits.md §3.7)
            nxt = None
        if nxt is None:
            ds *= 0.5
            if ds < co.min_step:
                status = "step_too_small"
                message = (
                    f"the step fell below min_step at {param}="
                    f"{prev.value:g}: a point the continuation cannot pass, "
                    "typically non-smooth (a new extremum of the trigger signal "
                    "grazing the switching guard); time-march past it, or try "
                    "the other method or a smaller min_step"
                )
                bifs.append(
                    Bifurcation(
                        kind="stall",
                        value=prev.value,
                        index=len(points) - 1,
                        detail="the continuation stopped here with no fold",
                    )
                )
                break
            continue
        if _collapsed(nxt, co):
            # the orbit has shrunk onto the rest state: not a cycle any more
            status = "hopf"
            message = (
                f"the amplitude fell below {co.min_amplitude:g} near "
                f"{param}={nxt.value:g}: the branch ends at the Hopf point"
            )
            bifs += [
                b for b in _detect(prev, nxt, len(points), hopf) if b.kind == "hopf"
            ]
            break
        t = t_new
        points.append(nxt)
        if callback is not None:
            callback(nxt)
        bifs += _detect(prev, nxt, len(points) - 1, hopf)
        if iters <= 3:
            ds = min(ds * 1.5, co.max_step)
        # landing on stop is exact only to the corrector's tolerance in λ̃
        # (measured: 14.3 + 1e-10 repeated until max_points)
        if (nxt.value - stop) * direction >= -1e-7 * span:
            status, message = "done", f"reached {param}={stop:g}"
            break
    return Branch(
        param=param,
        method=co.method,
        points=tuple(points),
        bifurcations=tuple(bifs),
        status=status,
        message=message,
        flag=flag,
        pairs=pairs,
    )


def _advance(
    prob: _Problem,
    prev: BranchPoint,
    lam_s: float,
    t: FloatArray,
    ds: float,
    co: ContinuationOptions,
    oo: OrbitOptions,
) -> tuple[BranchPoint | None, int, FloatArray]:
    """One predictor–corrector step from ``prev``: (new point or None, corrector
    iterations, tangent)."""
    if co.method == "natural":
        nxt = _point(
            prob,
            min(lam_s + ds, 1.0),
            prev.orbit,
            dataclasses.replace(oo, max_iter=co.corrector_iter),
            1.0,
        )
        return nxt, nxt.orbit.newton_iterations if nxt is not None else 0, t
    na = prev.orbit.active.size
    z = np.concatenate([prev.orbit.x0[prev.orbit.active], [prev.orbit.period, lam_s]])
    ds_eff = ds
    if z[-1] + ds * t[-1] > 1.0 and t[-1] > 0:
        ds_eff = (1.0 - z[-1]) / t[-1]  # land on stop
    res = _corrector(prob, prev.orbit, z + ds_eff * t, t, co.corrector_iter, oo.tol)
    if res is None:
        # away from a fold a natural step in λ may pass where the arclength
        # corrector fails (measured: SSHI at α = 0.5, where the tangent turns
        # towards the state at nearly constant λ)
        sign = 1.0 if t[-1] >= 0.0 else -1.0
        lam_new = lam_s + sign * min(ds, abs(1.0 - lam_s) if sign > 0 else ds)
        nat = dataclasses.replace(oo, max_iter=co.corrector_iter)
        nxt = _point(prob, lam_new, prev.orbit, nat, sign * abs(t[-1]))
        return nxt, (nxt.orbit.newton_iterations if nxt else co.corrector_iter), t
    zc, t_new, iters = res
    guess = dataclasses.replace(
        prev.orbit, x0=_with(prev.orbit, zc[:na]), period=float(zc[na])
    )
    nxt = _point(prob, float(zc[-1]), guess, oo, float(t_new[-1]))
    return nxt, iters, (t_new if nxt is not None else t)


def _collapsed(p: BranchPoint, co: ContinuationOptions, factor: float = 1.0) -> bool:
    """Whether the orbit's amplitude is below ``factor`` × min_amplitude."""
    lc = p.orbit.cycle
    return lc is not None and lc.amplitude < factor * co.min_amplitude


def _with(orb: PeriodicOrbit, xa: FloatArray) -> FloatArray:
    x = orb.x0.copy()
    x[orb.active] = xa
    return x


@dataclass(frozen=True, kw_only=True, slots=True)
class HopfFit:
    """A² = slope (λ − λ_c) + curvature (λ − λ_c)² fitted near the Hopf point.

    ``supercritical``: the small cycles lie where the rest state is unstable
    (leading growth rate > 0) and are stable; subcritical: they lie where it
    is stable (and are unstable)."""

    value_c: float
    slope: float
    curvature: float
    supercritical: bool
    n_points: int
    residual: float


def hopf_fit(branch: Branch, value_c: float, window: float) -> HopfFit:
    """Fit A² against λ − λ_c over the points within ``window`` of λ_c.

    Near a Hopf point the normal form gives A² = −(σ'(λ_c)/ℓ₁)(λ − λ_c) to
    leading order, with ℓ₁ the first Lyapunov coefficient and σ' the growth
    rate's derivative (docs/orbits.md (3.5)): the slope measures −σ'/ℓ₁, the
    curvature how much the branch bends.

    Examples
    --------
    >>> from types import SimpleNamespace as NS
    >>> pts = [NS(value=u, growth_rate=0.01, orbit=NS(stable=True, cycle=NS(
    ...     amplitude=(0.3 * (u - 12)) ** 0.5))) for u in (12.1, 12.2, 12.3, 12.4)]
    >>> fit = hopf_fit(NS(points=pts), 12.0, 0.5)
    >>> round(fit.slope, 6), fit.supercritical
    (0.3, True)
    """
    vals, a2, stable, unstable_rest = [], [], [], []
    for p in branch.points:
        if p.orbit.cycle is None or abs(p.value - value_c) > window:
            continue
        vals.append(p.value - value_c)
        a2.append(p.orbit.cycle.amplitude**2)
        stable.append(p.orbit.stable)
        unstable_rest.append(p.growth_rate > 0.0)
    if len(vals) < 2:
        raise ValueError(
            f"hopf_fit needs 2 points within window={window:g} of {value_c:g} "
            f"(got {len(vals)})."
        )
    d = np.asarray(vals)
    # through the origin: A² = s d + c d² (A = 0 at λ_c exactly)
    cols = [d, d**2] if len(vals) >= 3 else [d]
    M = np.column_stack(cols)
    coef, *_ = np.linalg.lstsq(M, np.asarray(a2), rcond=None)
    slope = float(coef[0])
    curv = float(coef[1]) if coef.size > 1 else 0.0
    resid = float(np.max(np.abs(M @ coef - np.asarray(a2))))
    return HopfFit(
        value_c=value_c,
        slope=slope,
        curvature=curv,
        supercritical=bool(all(unstable_rest) and all(stable)),
        n_points=len(vals),
        residual=resid,
    )
