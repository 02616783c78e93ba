"""Time integration: :func:`simulate` → :class:`Solution`.

The solver (compiled RK4 kernel, or SciPy's DOP853 on the NumPy right-hand
side), the switching events and the result are kept separate, after diffrax:
the result object carries a :class:`Status` whose values are actionable
messages, and ``raise_on_failure=True`` turns failures into
:class:`~piezoflag.errors.IntegrationError`.
"""

from __future__ import annotations

import dataclasses
import enum
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from . import kernels
from .errors import IntegrationError
from .params import SolverOptions
from .system import FlagSystem

__all__ = ["Solution", "Status", "default_time_step", "simulate"]

#: Automatic steps (flow units), chosen by measured accuracy against a
#: converged reference (benchmarks/README.md): η within ~1e-5 of dt → 0.
DT_NO_SWITCH = 0.03
DT_SWITCHING = 0.008


def default_time_step(system: FlagSystem) -> float:
    """The RK4 step used when ``SolverOptions.dt`` is ``None``.

    0.03 without switching circuits, 0.008 with SSHI pairs, and never above
    0.6 × the RK4 stability limit 2.8/ω_N, with ω_N = λ_N²/(U*√(1 + 𝓜))
    the highest modal frequency (MODEL.md §5.4): at U* = 14.5 the cap is
    0.029 for N = 10 and 0.012 for N = 16.

    Examples
    --------
    >>> from piezoflag.params import FlagParams
    >>> flag = FlagParams(u_star=14.5, m_star=0.67, h_star=0.3, n_modes=8)
    >>> default_time_step(FlagSystem(flag))
    0.03
    >>> round(default_time_step(FlagSystem(flag.__class__(
    ...     u_star=14.5, m_star=0.67, h_star=0.3, n_modes=10))), 4)
    0.0294
    """
    f = system.flag
    switching = any(p.circuit.kind != "standard" for p in system.pairs)
    dt = DT_SWITCHING if switching else DT_NO_SWITCH
    lam_n = float(system.basis.lam[-1])
    omega_n = lam_n**2 / (f.u_star * np.sqrt(1.0 + f.added_mass))
    return float(min(dt, 0.6 * 2.8 / omega_n))


FloatArray = NDArray[np.float64]


class Status(enum.Enum):
    """Outcome of a simulation; the value is a message for the user."""

    SATURATED = "the limit cycle saturated (cycle-to-cycle change below tolerance)"
    T_MAX = (
        "t_max was reached before the cycle saturated; increase SolverOptions.t_max "
        "or loosen saturation_tol"
    )
    BLEW_UP = (
        "the solution blew up (|q| or the tip excursion exceeded blowup_amplitude): "
        "the flag left the range of the O(y³) model"
    )
    SINGULAR = (
        "the mass matrix became singular: amplitudes far beyond the weakly "
        "nonlinear model's validity"
    )
    DECAYED = "the oscillation decayed: the flag is linearly stable at these parameters"
    STATIONARY = (
        "no periodic cycle (quasi-periodic or chaotic), but the cycle statistics are "
        "stationary; metrics are averages over the last 2 x stationary_window cycles"
    )


_STATUS_FROM_CODE = {
    kernels.STATUS_TMAX: Status.T_MAX,
    kernels.STATUS_SATURATED: Status.SATURATED,
    kernels.STATUS_BLEW_UP: Status.BLEW_UP,
    kernels.STATUS_SINGULAR: Status.SINGULAR,
    kernels.STATUS_DECAYED: Status.DECAYED,
    kernels.STATUS_STATIONARY: Status.STATIONARY,
}

EVENT_JUMP, EVENT_CLOSE_END = 0, 2


@dataclass(frozen=True, eq=False)
class Solution:
    """Raw result of a simulation.

    Attributes
    ----------
    system : FlagSystem
        The integrated system.
    options : SolverOptions
        Options used.
    t : ndarray, shape (n_samples,)
        Sample times (uniform grid, every ``record_stride`` steps).
    x : ndarray, shape (n_samples, n_state)
        Full states at the sample times.
    cycles : ndarray, shape (n_cycles, 3 + n_acc + P)
        One row per up-crossing of y(1, t): time, max and min of y(1) over the
        cycle ending there, energy integrals (fluid, drag, harvested per pair,
        switch per pair) at that instant, cumulative switch counts per pair.
    events : ndarray, shape (n_events, 6)
        Switch log: time, pair, v before, v after, energy lost, kind
        (0 ideal jump, 2 end of a resolved closure).
    status : Status
        Outcome.
    period_multiplicity : int
        m of a saturated period-m cycle (1 for a simple cycle, 0 if none).
    t_end : float
        Final time.
    x_end : ndarray, shape (n_state,)
        Final state (use it to continue a run, e.g. in a sweep).
    """

    system: FlagSystem
    options: SolverOptions
    t: FloatArray
    x: FloatArray
    cycles: FloatArray
    events: FloatArray
    status: Status
    t_end: float
    x_end: FloatArray
    period_multiplicity: int = 0

    @property
    def message(self) -> str:
        """Human-readable outcome."""
        return self.status.value

    @property
    def q(self) -> FloatArray:
        """Modal amplitudes, shape (n_samples, N)."""
        return self.x[:, : self.system.n_modes]

    @property
    def tip_deflection(self) -> FloatArray:
        """y(1, t) = Σ q_j φ_j(1), shape (n_samples,)."""
        return self.q @ self.system.basis.tip

    @property
    def tip_angle(self) -> FloatArray:
        """θ(1, t) = y'(1) + y'(1)³/6 (y'(1) in the linear model)."""
        yp = self.q @ self.system.basis.tip_slope
        return yp + yp**3 / 6.0 if self.system.flag.nonlinear else yp

    @property
    def tip_angle_rate(self) -> FloatArray:
        """θ̇(1, t)."""
        n = self.system.n_modes
        qd = self.x[:, n : 2 * n]
        yp = self.q @ self.system.basis.tip_slope
        ydp = qd @ self.system.basis.tip_slope
        return ydp * (1.0 + 0.5 * yp**2) if self.system.flag.nonlinear else ydp

    @property
    def voltage(self) -> FloatArray:
        """Pair voltages v_p(t), shape (n_samples, P)."""
        return self.x[:, self.system.slices()["v"]]


def _raise_or_return(sol: Solution, raise_on_failure: bool) -> Solution:
    if raise_on_failure and sol.status not in (
        Status.SATURATED,
        Status.DECAYED,
        Status.STATIONARY,
    ):
        raise IntegrationError(sol.message)
    return sol


def simulate(
    system: FlagSystem,
    options: SolverOptions | None = None,
    x0: FloatArray | None = None,
    *,
    raise_on_failure: bool = False,
) -> Solution:
    """Integrate the coupled flag–circuit system until its cycle saturates.

    Parameters
    ----------
    system
        The flag and its electrode pairs.
    options
        Solver options; default :class:`SolverOptions()`.
    x0
        Initial state, shape (n_state,); default q₁ = ``options.perturbation``.
        Pass a previous ``Solution.x_end`` to continue from a neighbour's
        cycle (continuation).
    raise_on_failure
        Raise :class:`IntegrationError` unless the run saturated or decayed.

    Returns
    -------
    Solution

    Examples
    --------
    >>> from piezoflag.params import FlagParams
    >>> sysm = FlagSystem(FlagParams(u_star=14.5, m_star=0.67, h_star=0.3, n_modes=4))
    >>> sol = simulate(sysm, SolverOptions(t_max=5.0, t_min=1.0))
    >>> sol.status.name, round(sol.t_end, 12)
    ('T_MAX', 5.0)
    """
    opts = options if options is not None else SolverOptions()
    if not isinstance(opts, SolverOptions):
        raise TypeError(f"options must be a SolverOptions (got {type(opts).__name__}).")
    if x0 is None:
        x0 = system.initial_state(opts.perturbation)
    else:
        x0 = np.array(x0, dtype=float)
        if x0.shape != (system.n_state,):
            raise ValueError(
                f"x0 must have shape ({system.n_state},) for this system (got "
                f"x0.shape={x0.shape})."
            )
        if not np.all(np.isfinite(x0)):
            raise ValueError("x0 must be finite (got NaN or inf entries).")
        # energy integrals restart from zero; a closed switch cannot be resumed
        sl = system.slices()
        x0[sl["j"]] = 0.0
        x0[2 * system.n_modes + 2 * system.n_pairs :] = 0.0
    if opts.dt is None:
        opts = dataclasses.replace(opts, dt=default_time_step(system))
    if opts.backend == "scipy":
        from .integrate_scipy import simulate_scipy

        return _raise_or_return(simulate_scipy(system, opts, x0), raise_on_failure)
    b = system.basis
    n_steps = int(np.ceil(opts.t_max / opts.dt - 1e-9))
    n_rec = n_steps // opts.record_stride + 2
    rec = np.zeros((n_rec, system.n_state))
    rec_t = np.zeros(n_rec)
    n_acc = system.n_state - 2 * system.n_modes - 2 * system.n_pairs
    cyc = np.zeros((n_steps // 8 + 16, 3 + n_acc + system.n_pairs))
    max_events = max(16, n_steps // 4) if system.n_pairs else 1
    ev = np.zeros((max_events, 6))
    status, nr, nc, ne, t_end, x_end, period_m = kernels.integrate(
        x0,
        0.0,
        opts.dt,
        opts.t_max,
        opts.t_min,
        opts.record_stride,
        opts.saturation_tol,
        opts.saturation_cycles,
        opts.blowup_amplitude,
        *system.kernel_arrays(),
        b.tip,
        rec,
        rec_t,
        cyc,
        ev,
        max_events,
        opts.stationary_tol,
        opts.stationary_window,
    )
    sol = Solution(
        system=system,
        options=opts,
        t=rec_t[:nr].copy(),
        x=rec[:nr].copy(),
        cycles=cyc[:nc].copy(),
        events=ev[: min(ne, max_events)].copy(),
        status=_STATUS_FROM_CODE[int(status)],
        t_end=float(t_end),
        x_end=np.asarray(x_end).copy(),
        period_multiplicity=int(period_m),
    )
    return _raise_or_return(sol, raise_on_failure)
