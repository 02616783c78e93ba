"""The result of a time integration: :class:`Solution` and its :class:`Status`.

After diffrax's ``RESULTS``: the status values are actionable messages.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from piezoflag.params.options import SolverOptions

if TYPE_CHECKING:
    from piezoflag.model.system import FlagSystem

__all__ = [
    "EVENT_CLOSE_END",
    "EVENT_JUMP",
    "STATUS_FROM_CODE",
    "Solution",
    "Status",
    "StepLimit",
]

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
        "stationary and fluctuate; metrics are averages over the last "
        "2 x stationary_window cycles; `piezoflag orbit` tells whether a periodic "
        "orbit lies nearby (docs/orbits.md section 5.4)"
    )
    NEWTON_FAILED = (
        "numerical failure, not physics: the implicit step's Newton iteration of "
        "the full model did not converge; rerun with a smaller dt or more nodes "
        "(n_nodes)"
    )
    NUMERICAL_INSTABILITY = (
        "numerical instability, not physics: the time step exceeded the stability "
        "limit of RK4 for the fastest time scale of the system (a circuit time "
        "constant or the highest structural mode); rerun with dt=None (the "
        "automatic step respects every time scale) or a smaller dt"
    )


#: Integer codes returned by the compiled time loop (NUMERICAL_INSTABILITY has
#: none: :func:`~piezoflag.integrate.simulate` gives it to a run whose step
#: exceeds the stability limit, whatever the loop returned).
STATUS_TMAX = 0  # reached t_max without saturating
STATUS_SATURATED = 1
STATUS_BLEW_UP = 2
STATUS_SINGULAR = 3
STATUS_DECAYED = 4
STATUS_STATIONARY = 5  # no periodic cycle, but stationary statistics
STATUS_NEWTON = 6  # the full model's Newton iteration failed

STATUS_FROM_CODE = {
    STATUS_TMAX: Status.T_MAX,
    STATUS_SATURATED: Status.SATURATED,
    STATUS_BLEW_UP: Status.BLEW_UP,
    STATUS_SINGULAR: Status.SINGULAR,
    STATUS_DECAYED: Status.DECAYED,
    STATUS_STATIONARY: Status.STATIONARY,
    STATUS_NEWTON: Status.NEWTON_FAILED,
}

EVENT_JUMP, EVENT_CLOSE_END = 0, 2


@dataclass(frozen=True, slots=True)
class StepLimit:
    """The RK4 step of a run against the stability limit of its fastest time
    scale (:func:`piezoflag.integrate.timestep.stability_limit`).

    Attributes
    ----------
    dt : float
        The step used.
    limit : float
        The longest stable step for the fastest time scale.
    scale : str
        That time scale and its eigenvalue, in words.
    auto_dt : float
        The automatic step (``dt=None``) of the same system.
    """

    dt: float
    limit: float
    scale: str
    auto_dt: float

    @property
    def exceeded(self) -> bool:
        """Whether ``dt`` is above the limit."""
        return self.dt > self.limit

    def advice(self) -> str:
        """A safe bound ≤ the limit, to 3 significant digits (rounded down)."""
        e = math.floor(math.log10(self.limit)) - 2
        digits = math.floor(self.limit / 10.0**e * (1.0 + 1e-12))  # not 500.9999
        return f"{digits * 10.0**e:.3g}"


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
        Sample times (uniform grid, every ``record_stride`` steps): the last
        ones, at most :func:`~piezoflag.integrate.limits.sample_capacity`
        (``samples_dropped`` older ones were not kept).
    x : ndarray, shape (n_samples, n_state)
        Full states at the sample times.
    cycles : ndarray, shape (n_cycles, 3 + n_acc + P)
        One row per up-crossing of y(1, t): time, max and min of y(1) over the
        cycle ending there, energy integrals (fluid, drag, harvested per pair,
        switch per pair) at that instant, cumulative switch counts per pair;
        the last rows (``cycles_dropped`` older ones were not kept).
    events : ndarray, shape (n_events, 6)
        Switch log: time, pair, v before, v after, energy lost, kind
        (0 ideal jump, 2 end of a resolved closure); the last events
        (``events_dropped`` older ones were not kept).
    status : Status
        Outcome.
    period_multiplicity : int
        m of a saturated period-m cycle (1 for a simple cycle, 0 if none).
    t_end : float
        Final time.
    x_end : ndarray, shape (n_state,)
        Final state (use it to continue a run, e.g. in a sweep).
    step_limit : StepLimit or None
        The step against the RK4 stability limit (``None`` if not computed).
    loop_status : Status or None
        What the integrator itself returned, when ``status`` is
        NUMERICAL_INSTABILITY (e.g. BLEW_UP).
    samples_dropped, cycles_dropped, events_dropped : int
        Records not kept by the bounded buffers (:mod:`.limits`).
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
    step_limit: StepLimit | None = None
    loop_status: Status | None = None
    samples_dropped: int = 0
    cycles_dropped: int = 0
    events_dropped: int = 0

    @property
    def message(self) -> str:
        """Human-readable outcome (with the numbers of a numerical instability)."""
        lim = self.step_limit
        if self.status is not Status.NUMERICAL_INSTABILITY or lim is None:
            return self.status.value
        ended = (
            f"; the run ended {self.loop_status.name} at t = {self.t_end:.4g}"
            if self.loop_status is not None
            else ""
        )
        return (
            f"numerical instability, not physics: the time step dt = {lim.dt:.4g} "
            f"exceeds the RK4 stability limit {lim.limit:.4g} of the fastest time "
            f"scale of the system ({lim.scale}); rerun with dt=None (the "
            f"automatic step, here {lim.auto_dt:.4g}) or dt <= {lim.advice()}"
            f"{ended}"
        )

    @property
    def q(self) -> FloatArray:
        """Modal amplitudes, shape (n_samples, N)."""
        return self.x[:, : self.system.n_modes]

    @property
    def is_full_model(self) -> bool:
        """Whether the run is of the exact flag (docs/full_model.md): its state
        holds nodal θ and θ_t instead of q and q̇."""
        return hasattr(self.system, "tip_samples")

    def _full_tip(self, key: str) -> FloatArray:
        """Series ``key`` of ``ExactFlagSystem.tip_samples`` (full model only)."""
        sysf: Any = self.system  # an ExactFlagSystem when is_full_model
        tips: dict[str, FloatArray] = sysf.tip_samples(self.x)
        return tips[key]

    @property
    def tip_deflection(self) -> FloatArray:
        """y(1, t) = Σ q_j φ_j(1) (cubic), ∫₀¹ sin θ ds (full), shape (n_samples,)."""
        if self.is_full_model:
            return self._full_tip("y")
        return self.q @ self.system.basis.tip

    @property
    def tip_angle(self) -> FloatArray:
        """θ(1, t) = y'(1) + y'(1)³/6 (y'(1) in the linear model; exact θ(1) in
        the full model)."""
        if self.is_full_model:
            return self._full_tip("theta")
        yp = self.q @ self.system.basis.tip_slope
        return yp + yp**3 / 6.0 if self.system.flag.nonlinear else yp

    @property
    def tip_slope(self) -> FloatArray:
        """y'(1, t) (sin θ(1) in the full model)."""
        if self.is_full_model:
            return self._full_tip("slope")
        return self.q @ self.system.basis.tip_slope

    def angle_field(
        self, s: FloatArray, rows: NDArray[np.bool_] | slice | None = None
    ) -> FloatArray:
        """θ(s, t) at the points ``s`` for the recorded samples ``rows``, shape
        (n_rows, n_s): y' + y'³/6 from the Galerkin basis (cubic model; y' in
        the linear one), the interpolated nodal angle (full model)."""
        X = self.x if rows is None else self.x[rows]
        pts = np.atleast_1d(np.asarray(s, dtype=np.float64))
        if self.is_full_model:
            sysf: Any = self.system
            E = sysf.grid.interp_matrix(pts)
            return np.asarray(X[:, : sysf.n_nodes] @ E.T)
        n = self.system.n_modes
        yp: FloatArray = X[:, :n] @ self.system.basis.shapes(pts, 1)[1]
        return yp + yp**3 / 6.0 if self.system.flag.nonlinear else yp

    @property
    def tip_angle_rate(self) -> FloatArray:
        """θ̇(1, t)."""
        if self.is_full_model:
            return self._full_tip("theta_rate")
        n = self.system.n_modes
        qd = self.x[:, n : 2 * n]
        yp = self.q @ self.system.basis.tip_slope
        ydp = qd @ self.system.basis.tip_slope
        return ydp * (1.0 + 0.5 * yp**2) if self.system.flag.nonlinear else ydp

    @property
    def voltage(self) -> FloatArray:
        """Pair voltages v_p(t), shape (n_samples, P)."""
        return self.x[:, self.system.slices()["v"]]
