"""Periodic orbits of the full (geometrically exact) model by shooting on the
BDF2 period map (docs/full_model.md §9; issue #12 for ``model = "full"``).

The cubic model's shooting (:mod:`piezoflag.analysis.orbits`) integrates a
tangent RK4 with saltation matrices. The full model is stepped by the
compiled BDF2 scheme instead, so here:

* unknowns: the state at the section, in the layout of
  :class:`~piezoflag.model.layout.StateLayout` (θ at the N nodes, θ_t, each
  pair's v and its j where not inert:
  :func:`~piezoflag.analysis.orbits.active_unknowns`) and the period T;
* equations: x(T) − x₀ = 0 and y(1) = ∫₀¹ sin θ ds = 0 rising
  (docs/orbits.md (1.2); the quadrature of docs/full_model.md §3);
* the period map: n equal BDF2 steps h = T/n (n fixed through Newton), from
  the Taylor start at the section (the restart the time loop does after each
  event, docs/full_model.md §4.2), so the map is a function of the state
  alone (:func:`~piezoflag.integrate._compiled.bdf2_shoot.bdf2_period_map`);
* the monodromy: central finite differences of that map, 2 periods per
  unknown. A switch of a perturbed start happens at its own, located time
  (the event logic of the loop), so the differences carry the saltation
  matrices implicitly; no jump Jacobian is needed. The BDF2 Newton refreshes
  its Jacobian at every step here (``jac_reuse = 0``), which makes the map
  smooth to rounding: with the time loop's reuse, the iterate depends on
  when the Jacobian was last refreshed, a noise of ~1e-11 that the
  differences would amplify;
* Newton is a chord iteration: the monodromy is kept while the residual
  falls by 10× per iteration, and recomputed at the converged orbit for the
  reported multipliers.

The trivial multiplier is measured, never set: BDF2 with a Taylor start is
not the exact time-T map of any flow, so it differs from 1 by the scheme's
phase error: 6.3e-6 and 7.8e-7 at Δt = 0.01 and 0.005 without a circuit
(1.1e-5 and 2.0e-6 with the standard circuit at α = 0.5); with the SSHI
switch 2.0e-4 and 7.1e-5, since the period map hands the restart after an
event the cubic's velocity and lays a fresh grid from the event (it was
O(Δt), 1.4e-2 and 7.4e-3: the map's error depended at O(Δt²) on where the
switch falls inside its step; docs/full_model.md §9.1).
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass
from typing import Any, cast

import numpy as np
from numpy.typing import NDArray

from piezoflag.analysis.limit_cycle import LimitCycle, analyse, limit_cycle
from piezoflag.analysis.orbit_result import (
    OrbitOptions,
    PeriodicOrbit,
    _num,
    active_unknowns,
)
from piezoflag.analysis.orbit_result import _failed as failed_orbit
from piezoflag.circuits.electrode import ElectrodePair
from piezoflag.integrate._compiled.bdf2 import BDFOptions
from piezoflag.integrate._compiled.bdf2_shoot import (
    SHOOT_OK,
    ShootDiscrete,
    bdf2_period_map,
)
from piezoflag.integrate.bdf2 import BLOWUP_ANGLE, DEFAULT_DT_FULL, NEWTON_TOL
from piezoflag.integrate.simulate import simulate
from piezoflag.integrate.variational import Discrete
from piezoflag.model.full.system import ExactFlagSystem
from piezoflag.params.flag import FlagParams
from piezoflag.params.options import SolverOptions

__all__ = [
    "FD_STEP",
    "FullPeriodMap",
    "FullPeriodicOrbit",
    "full_orbit_time_step",
    "periodic_orbit_full",
]

FloatArray = NDArray[np.float64]

#: Central-difference step of the monodromy (radians, rad/time, volts):
#: truncation ~ε² |x'''| ≈ 1e-12 against rounding ~1e-16/ε ≈ 1e-10.
FD_STEP = 1e-6
#: Rows of the event ring of one period map (the loop keeps the last ones).
_EV_ROWS = 64


def full_orbit_time_step(system: ExactFlagSystem, opts: SolverOptions) -> float:
    """The time loop's step for the full model: ``opts.dt``, or the default
    (0.01, halved with a switched circuit), as :func:`simulate` resolves it.

    Examples
    --------
    >>> s = ExactFlagSystem(FlagParams(u_star=14.5, m_star=0.67, h_star=0.3,
    ...     model="full", n_nodes=10))
    >>> full_orbit_time_step(s, SolverOptions())
    0.01
    """
    if opts.dt is not None:
        return float(opts.dt)
    return DEFAULT_DT_FULL if not system.is_switched else 0.5 * DEFAULT_DT_FULL


class FullPeriodMap:
    """The BDF2 period map of one full-model system, x₀ ↦ x(T).

    Parameters
    ----------
    system
        The exact flag and its pairs.
    dt
        The Taylor start's spacing and the steps' upper bound.

    Examples
    --------
    >>> s = ExactFlagSystem(FlagParams(u_star=14.5, m_star=0.67, h_star=0.3,
    ...     model="full", n_nodes=10))
    >>> pm = FullPeriodMap(s, 0.01)
    >>> ok, x, f, d = pm(s.initial_state(), 0.1, 10, Discrete.fresh(0))
    >>> ok, x.shape == s.initial_state().shape
    (True, True)
    """

    def __init__(self, system: ExactFlagSystem, dt: float) -> None:
        self.system = system
        self.model = system.kernel_model()
        self.opts = BDFOptions(
            dt=float(dt),
            t_max=math.inf,
            t_min=0.0,
            stride=1,
            sat_tol=0.0,
            sat_cycles=1,
            blowup=BLOWUP_ANGLE,
            stat_tol=0.0,
            stat_window=1,
            newton_tol=NEWTON_TOL,
            jac_reuse=0.0,  # smooth map (module docstring)
        )
        self.calls = 0

    def __call__(
        self, x0: FloatArray, period: float, n_steps: int, disc: Discrete
    ) -> tuple[bool, FloatArray, FloatArray, Discrete]:
        """(ok, x(T), ẋ(T), discrete state at T with times from T); ``disc``
        is not modified."""
        d = disc.copy()
        st = ShootDiscrete(d.mode, d.pr, d.sw, np.zeros((_EV_ROWS, 6)))
        x = np.ascontiguousarray(x0, dtype=np.float64)
        status, _nev, xe, fe = bdf2_period_map(
            x, float(period), int(n_steps), self.model, self.opts, st
        )
        self.calls += 1
        ok = status == SHOOT_OK and bool(np.all(np.isfinite(xe)))
        out = Discrete(d.mode, d.pr, d.sw).shifted(float(period))
        return ok, np.asarray(xe).copy(), np.asarray(fe).copy(), out

    def monodromy(
        self,
        x0: FloatArray,
        period: float,
        n_steps: int,
        disc: Discrete,
        act: NDArray[np.int64],
    ) -> FloatArray | None:
        """∂x(T)[act]/∂x₀[act] by central differences (:data:`FD_STEP`);
        None if a perturbed map failed."""
        na = act.size
        phi = np.empty((na, na))
        for c, j in enumerate(act):
            cols = []
            for sgn in (1.0, -1.0):
                xp = x0.copy()
                xp[j] += sgn * FD_STEP
                ok, xe, _f, _d = self(xp, period, n_steps, disc)
                if not ok:
                    return None
                cols.append(xe[act])
            phi[:, c] = (cols[0] - cols[1]) / (2.0 * FD_STEP)
        return phi


def _tip_y(pm: FullPeriodMap, x: FloatArray) -> float:
    """y(1) = Σ W_i sin θ_i (docs/full_model.md §3)."""
    n = pm.system.n_nodes
    return float(pm.model.W @ np.sin(x[:n]))


def _section_gradient(pm: FullPeriodMap, x: FloatArray) -> FloatArray:
    n = pm.system.n_nodes
    return np.asarray(pm.model.W * np.cos(x[:n]))


@dataclass(frozen=True, kw_only=True, eq=False)
class FullPeriodicOrbit(PeriodicOrbit):
    """A :class:`~piezoflag.analysis.orbits.PeriodicOrbit` of the full model.

    Attributes
    ----------
    period_maps : int
        BDF2 period maps integrated (residuals and finite differences).
    seconds : float
        Wall time of the shooting (the transient to the section and the
        metrics run included).

    Examples
    --------
    >>> FullPeriodicOrbit.__mro__[1].__name__
    'PeriodicOrbit'
    """

    period_maps: int = 0
    seconds: float = math.nan

    def to_dict(self) -> dict[str, Any]:
        """:meth:`PeriodicOrbit.to_dict` with the full model's conventions."""
        d = PeriodicOrbit.to_dict(self)
        d.update(
            {
                "model": "full",
                "floquet_convention": "multipliers of the monodromy on (theta at "
                "the nodes, theta_t, v, j), sorted by decreasing modulus, as "
                "[re, im]; trivial one included",
                "monodromy_method": "central finite differences of the BDF2 "
                f"period map (step {FD_STEP:g}); switch times move with the "
                "perturbation (saltation implicit)",
                "phase_condition": "y(1) = int_0^1 sin(theta) ds = 0 with dy(1)/dt > 0",
                "period_maps": self.period_maps,
                "seconds": _num(self.seconds),
            }
        )
        return d


def _failed(
    system: ExactFlagSystem,
    status: str,
    message: str,
    act: NDArray[np.int64],
    dt: float,
) -> FullPeriodicOrbit:
    orb = failed_orbit(system, status, message, act, dt, cls=FullPeriodicOrbit)
    return cast(FullPeriodicOrbit, orb)


def _to_section(
    pm: FullPeriodMap,
    x_guess: FloatArray,
    period: float,
    dt: float,
    opts: SolverOptions,
    transient: float,
) -> tuple[FloatArray, Discrete] | None:
    """The first grid state after an up-crossing of y(1) once ``transient``
    periods have passed, with its discrete state (the time loop finds the
    crossing, the period map reproduces the state and the law's memory)."""
    system = pm.system
    t_max = (transient + 1.3) * period
    sol = simulate(
        system,
        dataclasses.replace(opts, dt=dt, t_max=t_max, t_min=t_max, record_stride=1),
        x_guess,
    )
    y = sol.tip_deflection
    t = sol.t
    up = np.nonzero((y[:-1] < 0.0) & (y[1:] >= 0.0) & (t[1:] >= transient * period))[0]
    if up.size == 0:
        return None
    k = int(up[0]) + 1
    n_k = max(round(float(t[k]) / dt), 1)
    x_start = system.layout.restart(
        np.asarray(x_guess, dtype=float), [c.rest_state_j for c in system.circuits]
    )
    fresh = Discrete.fresh(system.n_pairs)
    ok, x0, _f, disc = pm(np.asarray(x_start), n_k * dt, n_k, fresh)
    if not ok:
        return None
    x0[system.layout.base :] = 0.0
    return x0, disc


def _start(
    pm: FullPeriodMap,
    guess: LimitCycle | PeriodicOrbit | None,
    opts: SolverOptions,
    oo: OrbitOptions,
    dt: float,
) -> tuple[FloatArray, float, int, Discrete] | str:
    """(x₀, T, m, discrete) to start Newton from, or why there is none."""
    system = pm.system
    if isinstance(guess, PeriodicOrbit):
        if guess.x0.shape != (system.n_state,):
            raise ValueError(
                "guess: the PeriodicOrbit has a state of length "
                f"{guess.x0.shape[0]}, this system {system.n_state} (same "
                "model and n_nodes needed)."
            )
        if not math.isfinite(guess.period):
            return f"the guess orbit has no period ({guess.message})"
        return guess.x0.copy(), guess.period, guess.multiplicity, guess.discrete.copy()
    if guess is None:
        lc_opts = dataclasses.replace(
            opts, dt=dt, saturation_tol=max(opts.saturation_tol, 1e-4)
        )
        guess = limit_cycle(system.flag, system.pairs, lc_opts)
    if not isinstance(guess, LimitCycle):
        raise TypeError(
            "guess must be a LimitCycle, a PeriodicOrbit or None "
            f"(got {type(guess).__name__})."
        )
    if guess.solution.x_end.shape != (system.n_state,):
        raise ValueError(
            "guess: the LimitCycle's state has length "
            f"{guess.solution.x_end.shape[0]}, this system {system.n_state} "
            "(same model and n_nodes needed)."
        )
    if not guess.fluttering or not math.isfinite(guess.frequency):
        return f"the guess has no cycle to shoot for ({guess.message})"
    m = max(int(guess.period_multiplicity), 1)
    period = m / guess.frequency
    sec = _to_section(
        pm, guess.solution.x_end, period, dt, opts, oo.transient_periods * m
    )
    if sec is None:
        return "the guess never crossed the section y(1) = 0 upwards"
    return sec[0], period, m, sec[1]


def periodic_orbit_full(
    flag: FlagParams,
    pairs: tuple[ElectrodePair, ...] | list[ElectrodePair] = (),
    guess: LimitCycle | PeriodicOrbit | None = None,
    options: SolverOptions | None = None,
    orbit_options: OrbitOptions | None = None,
) -> FullPeriodicOrbit:
    """The full model's periodic orbit near ``guess`` by shooting on the BDF2
    period map (what :func:`~piezoflag.analysis.orbits.periodic_orbit` calls
    for ``flag.model == "full"``; same arguments).

    Returns
    -------
    FullPeriodicOrbit
        ``converged`` False with a ``message`` when Newton failed.

    Examples
    --------
    >>> flag = FlagParams(u_star=14.5, m_star=0.67, h_star=0.3, c_d=1.8,
    ...     model="full", n_nodes=8)
    >>> orb = periodic_orbit_full(flag, (), guess=None,
    ...     options=SolverOptions(dt=0.02))  # doctest: +SKIP
    """
    if not isinstance(flag, FlagParams):
        raise TypeError(f"flag must be a FlagParams (got {type(flag).__name__}).")
    if flag.model != "full":
        raise ValueError(
            f"periodic_orbit_full needs model='full' (got model={flag.model!r})."
        )
    opts = options if options is not None else SolverOptions()
    if not isinstance(opts, SolverOptions):
        raise TypeError(f"options must be a SolverOptions (got {type(opts).__name__}).")
    oo = orbit_options if orbit_options is not None else OrbitOptions()
    if not isinstance(oo, OrbitOptions):
        raise TypeError(
            f"orbit_options must be an OrbitOptions (got {type(oo).__name__})."
        )
    t_start = time.perf_counter()
    system = ExactFlagSystem(flag, tuple(pairs))
    dt = full_orbit_time_step(system, opts)
    pm = FullPeriodMap(system, dt)
    act = active_unknowns(system)  # type: ignore[arg-type]
    start = _start(pm, guess, opts, oo, dt)
    if isinstance(start, str):
        return _failed(system, "no_cycle", start, act, dt)
    x0, period, m, disc = start
    if disc.has_pending_switch():
        raise ValueError(
            "a delayed switch is pending at the section y(1) = 0: the switch "
            "delay is too long for this phase condition (shorten switch_delay)."
        )
    # a neighbouring orbit's monodromy starts the chord iteration (continuation)
    phi0 = None
    if isinstance(guess, PeriodicOrbit) and guess.monodromy.shape == (act.size,) * 2:
        phi0 = guess.monodromy if np.all(np.isfinite(guess.monodromy)) else None
    orb = _newton(pm, x0, period, m, disc, act, dt, oo, opts, phi0)
    return dataclasses.replace(
        orb, period_maps=pm.calls, seconds=time.perf_counter() - t_start
    )


def _newton(
    pm: FullPeriodMap,
    x0: FloatArray,
    period: float,
    m: int,
    disc: Discrete,
    act: NDArray[np.int64],
    dt: float,
    oo: OrbitOptions,
    opts: SolverOptions,
    phi0: FloatArray | None = None,
) -> FullPeriodicOrbit:
    """Chord Newton on (x₀[act], T) (module docstring) from the monodromy
    ``phi0`` if given; the discrete state follows the orbit."""
    system = pm.system
    na = act.size
    base = system.layout.base
    x0 = x0.copy()
    x0[base:] = 0.0
    # n equal steps over T (h = T/n ≤ dt), n fixed through Newton
    n_steps = max(math.ceil(period / dt - 1e-9), 1)
    n_it = 0
    resid = prev = math.inf
    phi: FloatArray | None = None if phi0 is None else phi0.copy()
    phi_at: FloatArray | None = None
    d_end = disc
    while True:
        ok, xe, fe, d_end = pm(x0, period, n_steps, disc)
        n_it += 1
        if not ok:
            return _failed(
                system,
                "singular",
                "the BDF2 Newton iteration failed along the orbit (amplitude "
                "too large, or a step too long: try a smaller dt)",
                act,
                dt,
            )
        F = np.empty(na + 1)
        F[:na] = xe[act] - x0[act]
        F[na] = _tip_y(pm, x0)
        resid = float(np.max(np.abs(F)))
        if resid < oo.tol or n_it >= oo.max_iter or not math.isfinite(resid):
            break
        if phi is None or resid > 0.1 * prev:
            phi = pm.monodromy(x0, period, n_steps, disc, act)
            phi_at = x0.copy()
            if phi is None:
                return _failed(
                    system,
                    "singular",
                    "a perturbed period map failed (BDF2 Newton): try a smaller dt",
                    act,
                    dt,
                )
        prev = resid
        A = np.zeros((na + 1, na + 1))
        A[:na, :na] = phi - np.eye(na)
        A[:na, na] = fe[act]
        A[na, : system.n_nodes] = _section_gradient(pm, x0)
        try:
            dz = np.linalg.solve(A, -F)
        except np.linalg.LinAlgError:
            return _failed(
                system,
                "singular",
                "the Newton matrix is singular (a multiplier at 1: a fold of cycles?)",
                act,
                dt,
            )
        lim = oo.max_period_change * period
        scale = min(1.0, lim / abs(dz[na])) if dz[na] != 0.0 else 1.0
        x0[act] += scale * dz[:na]
        period += scale * dz[na]
        if np.array_equal(d_end.mode, disc.mode):
            disc = d_end.copy()
    converged = resid < oo.tol
    if converged and (phi is None or phi_at is None or not np.array_equal(phi_at, x0)):
        phi = pm.monodromy(x0, period, n_steps, disc, act)
    if phi is None:
        phi = np.full((na, na), math.nan)
    mu = (
        np.linalg.eigvals(phi).astype(complex)
        if np.all(np.isfinite(phi))
        else np.full(na, complex(math.nan, math.nan))
    )
    mu = mu[np.argsort(-np.abs(mu), kind="stable")]
    k = int(np.argmin(np.abs(mu - 1.0))) if np.all(np.isfinite(mu)) else 0
    others = np.delete(mu, k)
    stable = bool(others.size == 0 or np.max(np.abs(others)) < 1.0)
    same_mode = bool(np.array_equal(d_end.mode, disc.mode))
    if converged and not same_mode:
        converged = False
        msg = (
            "Newton converged in x but the circuit modes differ after one period "
            "(not a period-1 orbit of the hybrid system); try a PeriodicOrbit "
            "guess of multiplicity 2"
        )
    elif converged:
        msg = (
            f"periodic orbit found: residual {resid:.2e} after {n_it} "
            f"period maps; {'stable' if stable else 'unstable'}"
        )
    else:
        msg = (
            f"Newton did not converge (residual {resid:.2e} after {n_it} "
            "iterations); try a closer guess (a LimitCycle at a tighter "
            "saturation_tol, or a neighbouring orbit) or a larger max_iter"
        )
    h = period / n_steps
    cycle = _metrics(system, x0, period, m, h, opts) if converged else None
    return FullPeriodicOrbit(
        converged=converged,
        status="converged" if converged else "not_converged",
        message=msg,
        period=float(period),
        multiplicity=m,
        x0=x0,
        floquet=mu,
        trivial_multiplier=complex(mu[k]),
        stable=stable,
        newton_residual=float(resid),
        newton_iterations=n_it,
        monodromy=phi,
        active=act,
        discrete=disc,
        dt=h,
        system=system,  # type: ignore[arg-type]
        cycle=cycle,
    )


def _metrics(
    system: ExactFlagSystem,
    x0: FloatArray,
    period: float,
    m: int,
    dt: float,
    opts: SolverOptions,
) -> LimitCycle:
    """The limit-cycle metrics over exactly one period of the orbit: the
    time loop (step h = T/n) started on it, analysed between its last
    up-crossings."""
    t_max = (2.0 + 1.5 / m) * period
    run_opts = dataclasses.replace(
        opts, dt=dt, t_max=t_max, t_min=t_max, average_cycles=m
    )
    sol = simulate(system, run_opts, x0)
    lc = analyse(sol, average_cycles=m)
    return dataclasses.replace(lc, frequency=m / period)
