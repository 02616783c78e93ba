"""Options of the time integration and of the limit-cycle detection."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from piezoflag.errors import check_range
from piezoflag.params.validate import check_choice, check_int

__all__ = ["GEOMETRIC_MATCHES", "CycleOptions", "SolverOptions", "StepOptions"]

#: Successive matching cycles after which ``saturation_rule="geometric"`` may
#: declare saturation, and the cycles its metrics then average: the fewest
#: that give two cycle-to-cycle changes, i.e. one measured contraction ratio
#: (:func:`piezoflag.integrate._compiled.cycles.geometric_stop`).
GEOMETRIC_MATCHES = 2


@dataclass(frozen=True, kw_only=True, slots=True)
class SolverOptions:
    """Time-integration and limit-cycle detection options, in one flat object.

    The integrators read two parts: :attr:`step` (:class:`StepOptions`: dt,
    backend, rtol, record_stride) and :attr:`cycle` (:class:`CycleOptions`:
    t_max, t_min, saturation, stationarity, averaging, perturbation and
    blow-up). This class joins them for convenience and validates each field.

    Parameters
    ----------
    dt
        RK4 time step in flow units L/U∞, or ``None`` (default) for a step
        chosen by measured accuracy (benchmarks/README.md): 0.03 when no pair
        switches, 0.008 with SSHI pairs (each inversion makes the high modes
        ring into the next trigger, so the switch times need the finer step),
        and never above 0.6 × the RK4 stability limit 2.8/ω_N. See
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
        window of 0 disables the test) and A's cycle-to-cycle change reversed
        sign at least twice over them (a monotone approach to a cycle is not
        stationary: docs/orbits.md §5.4).
    average_cycles
        Number of final whole cycles over which metrics are averaged.
    perturbation
        Initial q₁(0) when no initial state is given (docs/model.md §6.2: 1e-3).
    record_stride
        Keep one time sample every this many steps.
    blowup_amplitude
        |q| or tip excursion above this means blow-up (default 5).
    backend
        ``"numba"`` (compiled kernel, default) or ``"scipy"`` (plain
        NumPy right-hand side with ``solve_ivp``; cross-check and baseline).
    rtol
        Relative tolerance of the ``"scipy"`` backend (DOP853).
    start
        The start of a run without ``x0``: ``"perturbation"`` (default, the
        seed paper's q₁(0) = ``perturbation``) or ``"mode"`` (the unstable
        linear mode at a finite amplitude, :mod:`piezoflag.integrate.start`;
        a linearly stable flag keeps the perturbation). docs/speed.md §1.
    extrapolate
        Jump the state along the measured approach to the cycle (envelope and
        Aitken extrapolation of the up-crossing sections,
        :mod:`piezoflag.integrate._compiled.accel`, docs/speed.md §2). The
        stop rule is unchanged and compares only cycles after the last jump.
        Default False (the runs of earlier versions, bit for bit).
    scheme
        The compiled backend's step: ``"rk4"`` (default, the classical RK4)
        or ``"lawson"`` (integrating-factor RK4: the linear structural part
        e^{Ah} exactly, the rest by RK4, :mod:`piezoflag.integrate._compiled.lawson`).
        The voltage inversions of a switched circuit make the high modes ring
        until the next trigger; RK4 damps and delays that ringing unless Δt is
        small (hence Δt = 0.008 for SSHI), the Lawson step carries it exactly,
        so with ``dt=None`` a switched run takes Δt = 0.02 instead of 0.008
        (:data:`~piezoflag.integrate.timestep.DT_SWITCHING_LAWSON`).
        Only the numba backend of the cubic model; docs/speed.md §5.
    saturation_rule
        ``"matches"`` (default): saturated after ``saturation_cycles``
        successive matching cycles. ``"geometric"``: also saturated after
        two, when both of the last two cycle-to-cycle changes of A and of P_e
        contract (ratio ρ ≤ 0.95) and their geometric tail ``|d| ρ/(1 − ρ)`` is
        within ``saturation_tol`` (the change still to come, not only the
        last one); a slower or irregular approach keeps the count rule. The
        metrics then average the last two cycles (``min(average_cycles,
        2)``). Period-1 cycles only; the RK4 loop and the SciPy backend of
        the cubic model (:func:`piezoflag.integrate._compiled.cycles.geometric_stop`,
        docs/speed.md §6).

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
    start: Literal["perturbation", "mode"] = "perturbation"
    extrapolate: bool = False
    scheme: Literal["rk4", "lawson"] = "rk4"
    saturation_rule: Literal["matches", "geometric"] = "matches"

    def __post_init__(self) -> None:
        norm: dict[str, object] = {}
        if self.dt is not None:
            norm["dt"] = check_range(
                "dt",
                self.dt,
                low=0.0,
                high=0.2,
                low_open=True,
                hint="dt=None picks an accurate step automatically.",
            )
        t_max = check_range("t_max", self.t_max, low=0.0, high=1e7, low_open=True)
        norm["t_max"] = t_max
        norm["t_min"] = check_range(
            "t_min", self.t_min, low=0.0, high=t_max, hint="t_min may not exceed t_max."
        )
        norm["saturation_tol"] = check_range(
            "saturation_tol", self.saturation_tol, low=0.0, high=1.0, low_open=True
        )
        norm["saturation_cycles"] = check_int(
            "saturation_cycles", self.saturation_cycles, 1, 1000
        )
        norm["average_cycles"] = check_int(
            "average_cycles", self.average_cycles, 1, 1000
        )
        norm["stationary_tol"] = check_range(
            "stationary_tol", self.stationary_tol, low=0.0, high=1.0, low_open=True
        )
        norm["stationary_window"] = check_int(
            "stationary_window", self.stationary_window, 0, 10000
        )
        norm["perturbation"] = check_range(
            "perturbation", self.perturbation, low=0.0, high=1.0, low_open=True
        )
        norm["record_stride"] = check_int("record_stride", self.record_stride, 1, 10**6)
        norm["blowup_amplitude"] = check_range(
            "blowup_amplitude", self.blowup_amplitude, low=0.0, low_open=True
        )
        norm["backend"] = check_choice("backend", self.backend, ("numba", "scipy"))
        norm["rtol"] = check_range("rtol", self.rtol, low=1e-14, high=1e-2)
        norm["start"] = check_choice("start", self.start, ("perturbation", "mode"))
        if not isinstance(self.extrapolate, bool | np.bool_):
            raise TypeError(
                f"extrapolate must be True or False (got extrapolate="
                f"{self.extrapolate!r})."
            )
        norm["extrapolate"] = bool(self.extrapolate)
        norm["scheme"] = check_choice("scheme", self.scheme, ("rk4", "lawson"))
        norm["saturation_rule"] = check_choice(
            "saturation_rule", self.saturation_rule, ("matches", "geometric")
        )
        if norm["scheme"] == "lawson" and norm["backend"] != "numba":
            raise ValueError(
                f"scheme='lawson' needs backend='numba' (got backend="
                f"{self.backend!r}); the SciPy backend has its own adaptive step."
            )
        # plain Python numbers only (np.int64 in, int out): JSON-safe to_dict()
        for name, value in norm.items():
            object.__setattr__(self, name, value)

    @property
    def averaged_cycles(self) -> int:
        """The final whole cycles the metrics average: ``average_cycles``, at
        most :data:`GEOMETRIC_MATCHES` under ``saturation_rule="geometric"``
        (the cycles that rule confirmed, all after the last jump of an
        extrapolated run)."""
        if self.saturation_rule == "geometric":
            return min(self.average_cycles, GEOMETRIC_MATCHES)
        return self.average_cycles

    @property
    def step(self) -> StepOptions:
        """The stepping part: ``dt``, ``backend``, ``rtol``, ``record_stride``,
        ``scheme``."""
        return StepOptions(**{f: getattr(self, f) for f in StepOptions.FIELDS})

    @property
    def cycle(self) -> CycleOptions:
        """The limit-cycle (stop-rule) part: start, saturation, stationarity,
        decay, blow-up and averaging."""
        return CycleOptions(**{f: getattr(self, f) for f in CycleOptions.FIELDS})

    @classmethod
    def from_parts(cls, step: StepOptions, cycle: CycleOptions) -> SolverOptions:
        """Join a :class:`StepOptions` and a :class:`CycleOptions`.

        Examples
        --------
        >>> o = SolverOptions(dt=0.01, t_max=50.0)
        >>> SolverOptions.from_parts(o.step, o.cycle) == o
        True
        """
        kw = {f: getattr(step, f) for f in StepOptions.FIELDS}
        kw.update({f: getattr(cycle, f) for f in CycleOptions.FIELDS})
        return cls(**kw)


@dataclass(frozen=True, kw_only=True, slots=True)
class StepOptions:
    """How to step: the integrator and its resolution (see :class:`SolverOptions`).

    Examples
    --------
    >>> StepOptions(dt=0.01).backend
    'numba'
    """

    FIELDS = ("dt", "backend", "rtol", "record_stride", "scheme")

    dt: float | None = None
    backend: Literal["numba", "scipy"] = "numba"
    rtol: float = 1e-9
    record_stride: int = 1
    scheme: Literal["rk4", "lawson"] = "rk4"

    def __post_init__(self) -> None:
        full = SolverOptions(
            dt=self.dt,
            backend=self.backend,
            rtol=self.rtol,
            record_stride=self.record_stride,
            scheme=self.scheme,
        )
        for name in self.FIELDS:  # the validated, plain-Python values
            object.__setattr__(self, name, getattr(full, name))


@dataclass(frozen=True, kw_only=True, slots=True)
class CycleOptions:
    """When to stop and what to average: the limit-cycle search
    (see :class:`SolverOptions` for each field).

    Examples
    --------
    >>> CycleOptions(t_max=300.0).saturation_tol
    1e-05
    """

    FIELDS = (
        "t_max",
        "t_min",
        "saturation_tol",
        "saturation_cycles",
        "stationary_tol",
        "stationary_window",
        "average_cycles",
        "perturbation",
        "blowup_amplitude",
        "start",
        "extrapolate",
        "saturation_rule",
    )

    t_max: float = 1500.0
    t_min: float = 40.0
    saturation_tol: float = 1e-5
    saturation_cycles: int = 4
    stationary_tol: float = 2e-3
    stationary_window: int = 30
    average_cycles: int = 4
    perturbation: float = 1e-3
    blowup_amplitude: float = 5.0
    start: Literal["perturbation", "mode"] = "perturbation"
    extrapolate: bool = False
    saturation_rule: Literal["matches", "geometric"] = "matches"

    def __post_init__(self) -> None:
        full = SolverOptions(**{f: getattr(self, f) for f in self.FIELDS})
        for name in self.FIELDS:  # the validated, plain-Python values
            object.__setattr__(self, name, getattr(full, name))
