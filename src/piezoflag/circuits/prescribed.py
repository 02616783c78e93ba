"""Standard and SSHI circuits driven by a prescribed motion (no flag dynamics).

Equations, in the flag's non-dimensional units (MODEL.md (2.4), (5.4), (5.5)),
with ``k = α/(U* ℓ)`` and θ the prescribed Δθ_p:

* switch open: ``dv/dt = −v/β − k dθ/dt``;
* ideal SSHI (``SSHICircuit``): ``v → −γ v`` at each accepted trigger;
* resolved switch (``SSHIRLCCircuit``), while closed:
  ``dv/dt = −v/β − k dθ/dt − j``, ``dj/dt = Γ² v − 2ζΓ j``; the switch closes
  at the trigger and opens when j returns to zero.

Energy identity (the bookkeeping of MODEL.md §7.2, CIRCUITS.md §3.4)::

    d/dt[½ ℓ v² + ℓ j²/(2Γ²)] = −ℓ v²/β − (α/U*) v θ̇ − ℓ (2ζ/Γ) j²

so the harvested power is ``P = ℓ ⟨v²⟩/β``, the power drawn from the
structure ``P_in = −(α/U*) ⟨θ̇ v⟩`` and the switch loss is ``½ ℓ (1−γ²) v⁻²``
per ideal switch or ``ℓ (2ζ/Γ) ∫ j² dt`` (the r I² loss, r = 2ζ/Γ) per
resolved closure. With U* = ℓ = 1 this is CIRCUITS.md's circuit (C = 1), and
P = α² θ₀² ω p(x) for a sine motion.

Two propagators advance the state between events:

* ``"exact"`` (sine motion): the linear ODE is solved in closed form on each
  segment (forced harmonic + eigen-exponentials) and every energy integral is
  an exact sum of exponential integrals; switch and current-zero instants are
  roots of closed-form functions (``brentq``).
* ``"ode"`` (any motion): ``solve_ivp`` DOP853 with energy accumulators and
  events, for sampled records.

Names: ``t`` time, ``v`` voltage, ``j`` inductor current (scaled),
``theta`` prescribed rotation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from piezoflag.circuits.motion import SampledMotion, SineMotion
from piezoflag.circuits.propagators import (
    Propagator,
    Segment,
    accepted_extrema,
    cycle_boundaries,
)
from piezoflag.circuits.sshi import SSHICircuit, p_sshi
from piezoflag.circuits.sshi_rlc import SSHIRLCCircuit
from piezoflag.circuits.standard import StandardCircuit, p_standard
from piezoflag.errors import check_range

__all__ = [
    "PrescribedResult",
    "SwitchLog",
    "closed_form_power",
    "power_scale",
    "simulate_prescribed",
]

Motion = SineMotion | SampledMotion
_F = NDArray[np.float64]


# ---------------------------------------------------------------------------
# Results
# ---------------------------------------------------------------------------


@dataclass(frozen=True, kw_only=True, slots=True, eq=False)
class SwitchLog:
    """Switching events within the averaging window.

    Attributes
    ----------
    times
        Closing instants (ideal: the jump instants), shape (n,).
    t_open
        Opening instants (equal to ``times`` for ideal switches), shape (n,).
    v_before, v_after
        Voltage at closing and at opening, shape (n,).
    energy_lost
        Energy dissipated by each switching, shape (n,).
    """

    times: _F
    t_open: _F
    v_before: _F
    v_after: _F
    energy_lost: _F

    def __len__(self) -> int:
        return int(self.times.size)


@dataclass(frozen=True, kw_only=True, slots=True, eq=False)
class PrescribedResult:
    """Periodic (or final) regime of a circuit under prescribed motion.

    Attributes
    ----------
    power
        Harvested power P = ℓ ⟨v²⟩/β over the averaging window.
    power_in
        Power drawn from the structure, −(α/U*) ⟨θ̇ v⟩.
    switch_loss
        Mean power dissipated in the switch branch.
    energy_residual
        (ΔE_in − ΔE_harvest − ΔE_loss − ΔE_stored)/ΔE_in over the window.
    switches
        :class:`SwitchLog` of the window.
    switches_per_period
        Number of switchings per averaging cycle (2 in periodic flapping).
    n_switches_total
        Switchings over the whole run.
    t, theta, v, j
        Time series over the window; ``j`` is ``None`` without a resolved
        switch. Jumps appear as repeated times.
    averaging_time
        Length of the averaging window.
    n_periods_run
        Number of complete cycles simulated.
    converged
        Whether the cycle-to-cycle change of power and boundary voltage fell
        below ``tol`` (periodic motion) or between the last two cycles of a
        record.
    method
        ``"exact"`` or ``"ode"``.
    circuit_kind
        ``"standard"``, ``"sshi"`` or ``"sshi-rlc"``.
    message
        Human-readable status.
    """

    power: float
    power_in: float
    switch_loss: float
    energy_residual: float
    switches: SwitchLog
    switches_per_period: float
    n_switches_total: int
    t: _F
    theta: _F
    v: _F
    j: _F | None
    averaging_time: float
    n_periods_run: int
    converged: bool
    method: str
    circuit_kind: str
    message: str

    def to_dict(self, *, series: bool = True) -> dict[str, Any]:
        """Return a JSON-serialisable dict (arrays as lists).

        Parameters
        ----------
        series
            Include the time series and the switch log.
        """
        out: dict[str, Any] = {
            k: getattr(self, k)
            for k in (
                "power",
                "power_in",
                "switch_loss",
                "energy_residual",
                "switches_per_period",
                "n_switches_total",
                "averaging_time",
                "n_periods_run",
                "converged",
                "method",
                "circuit_kind",
                "message",
            )
        }
        if series:
            out["switches"] = {
                k: getattr(self.switches, k).tolist()
                for k in ("times", "t_open", "v_before", "v_after", "energy_lost")
            }
            out["t"] = self.t.tolist()
            out["theta"] = self.theta.tolist()
            out["v"] = self.v.tolist()
            out["j"] = None if self.j is None else self.j.tolist()
        return out


def power_scale(
    circuit: Any, motion: SineMotion, *, u_star: float = 1.0, ell: float = 1.0
) -> float:
    """Power scale α² θ₀² ω/(U*² ℓ) such that P = scale × p(x) (MODEL.md (6.2)).

    Examples
    --------
    >>> power_scale(StandardCircuit(alpha=1.0, beta=1.0), SineMotion(theta0=0.5,
    ...     omega=2.0), u_star=2.0)
    0.125
    """
    return circuit.alpha**2 * motion.theta0**2 * motion.omega / (u_star**2 * ell)


def closed_form_power(
    circuit: Any, motion: Motion, *, u_star: float = 1.0, ell: float = 1.0
) -> float | None:
    """Exact harvested power where a closed form exists, else ``None``.

    Standard load (CIRCUITS.md §2.1) or ideal SSHI with the θ trigger and no
    delay (§2.2), under a :class:`SineMotion`.

    Examples
    --------
    >>> c = StandardCircuit(alpha=1.0, beta=1.0)
    >>> closed_form_power(c, SineMotion(theta0=1.0, omega=1.0))
    0.25
    """
    if not isinstance(motion, SineMotion):
        return None
    x = circuit.beta * motion.omega
    if isinstance(circuit, StandardCircuit):
        p = p_standard(x)
    elif (
        isinstance(circuit, SSHICircuit)
        and circuit.trigger == "theta"
        and circuit.switch_delay == 0.0
    ):
        p = p_sshi(x, circuit.gamma_inv)
    else:
        return None
    return float(power_scale(circuit, motion, u_star=u_star, ell=ell) * p)


def simulate_prescribed(
    circuit: StandardCircuit | SSHICircuit | SSHIRLCCircuit,
    motion: Motion,
    *,
    u_star: float = 1.0,
    ell: float = 1.0,
    n_periods: int = 5000,
    n_average: int | None = None,
    tol: float | None = None,
    method: str = "auto",
    accelerate: bool = True,
    v0: float = 0.0,
    n_samples: int = 512,
    rtol: float = 1e-12,
    atol: float = 1e-15,
) -> PrescribedResult:
    """Simulate a circuit under a prescribed rotation until periodic.

    Parameters
    ----------
    circuit
        :class:`~piezoflag.params.StandardCircuit`, ``SSHICircuit`` (ideal
        jump, MODEL.md (5.4)) or ``SSHIRLCCircuit`` (resolved switch, (5.5)).
    motion
        :class:`~piezoflag.circuits.SineMotion` or ``SampledMotion``.
    u_star, ell
        Reduced velocity U* and electrode length ℓ (MODEL.md (2.4)); the
        coupling is α/(U* ℓ).
    n_periods
        Maximum number of cycles for a periodic motion (a record is always
        simulated to its end).
    n_average
        Cycles in the averaging window (default 1 for a sine, 2 for a record).
    tol
        Convergence tolerance on the cycle-to-cycle relative change of the
        power and of the boundary voltage (default 1e-11 for a sine, 1e-6 for
        a record, which is periodic only to its sampling accuracy).
    method
        ``"exact"`` (sine only: closed-form segments), ``"ode"`` (DOP853) or
        ``"auto"`` (exact for a sine).
    accelerate
        Aitken/Steffensen extrapolation of the boundary voltage for periodic
        motion (the map is affine for θ triggers); the periodic state is then
        verified by further plain cycles.
    v0
        Initial voltage.
    n_samples
        Samples per cycle of the returned time series.
    rtol, atol
        Tolerances of the ``"ode"`` propagator.

    Returns
    -------
    PrescribedResult

    Raises
    ------
    ValueError, TypeError
        For bad arguments (the message names the parameter).

    Examples
    --------
    >>> from piezoflag.params import SSHICircuit
    >>> c = SSHICircuit(alpha=1.0, beta=3.558334, q_i=1.9)
    >>> r = simulate_prescribed(c, SineMotion(theta0=1.0, omega=1.0))
    >>> round(r.power, 8), r.switches_per_period, r.converged
    (0.47927714, 2.0, True)
    """
    if not isinstance(circuit, StandardCircuit | SSHICircuit | SSHIRLCCircuit):
        raise TypeError(
            "circuit must be a StandardCircuit, SSHICircuit or SSHIRLCCircuit "
            f"(got circuit={type(circuit).__name__})."
        )
    if not isinstance(motion, SineMotion | SampledMotion):
        raise TypeError(
            "motion must be a SineMotion or SampledMotion "
            f"(got motion={type(motion).__name__})."
        )
    u_star = check_range("u_star", u_star, low=0.0, high=1e4, low_open=True)
    ell = check_range(
        "ell",
        ell,
        low=0.0,
        high=1.0,
        low_open=True,
        hint="ell is the electrode length as a fraction of the flag.",
    )
    for name, val, lo in (("n_periods", n_periods, 2), ("n_samples", n_samples, 4)):
        if isinstance(val, bool) or not isinstance(val, int) or val < lo:
            raise ValueError(f"{name} must be an integer >= {lo} (got {name}={val!r}).")
    periodic = isinstance(motion, SineMotion)
    if method not in ("auto", "exact", "ode"):
        raise ValueError(
            f"method must be 'auto', 'exact' or 'ode' (got method={method!r})."
        )
    if method == "exact" and not periodic:
        raise ValueError(
            "method='exact' needs a SineMotion (got a SampledMotion); use method='ode'."
        )
    exact = periodic and method != "ode"
    n_avg = n_average if n_average is not None else (1 if periodic else 2)
    if isinstance(n_avg, bool) or not isinstance(n_avg, int) or n_avg < 1:
        raise ValueError(
            f"n_average must be an integer >= 1 (got n_average={n_avg!r})."
        )
    tol = (1e-11 if periodic else 1e-6) if tol is None else tol
    check_range("tol", tol, low=0.0, high=1.0, low_open=True)
    check_range("v0", v0)
    check_range("rtol", rtol, low=1e-14, high=1e-3)
    check_range("atol", atol, low=0.0, high=1.0, low_open=True)

    sim = Propagator(circuit, motion, u_star, ell, rtol, atol)
    kind = circuit.kind
    switching = kind != "standard"
    trigger = getattr(circuit, "trigger", "theta")
    delay = getattr(circuit, "switch_delay", 0.0)
    gam = circuit.gamma_inv if kind == "sshi" else 0.0
    prop_open = sim.exact_open if exact else sim.ode_open
    prop_closed = sim.exact_closed if exact else sim.ode_closed

    t = 0.0 if periodic else float(motion.t[0])
    t_stop = motion.t_end
    theta_scale = motion.theta0 if periodic else float(np.max(np.abs(motion.theta)))
    vscale = max(sim.k * theta_scale, 1e-300)
    v, j, mode = float(v0), 0.0, "open"
    e = np.zeros(3)  # cumulative harvested, input, loss
    b_iter = cycle_boundaries(
        motion,
        t,
        delay,
        getattr(circuit, "lockout", 0.0),
        getattr(circuit, "hysteresis", 0.5),
    )
    next_b = next(b_iter)
    sched = (
        (
            te + delay
            for te, _, _ in accepted_extrema(
                motion, t, circuit.lockout, circuit.hysteresis
            )
        )
        if switching and trigger == "theta"
        else iter(())
    )
    next_sw = next(sched, math.inf)
    pending = math.inf  # voltage trigger: detected peak + delay
    s_last, t_last_sw = 0, -math.inf
    sw_log: list[list[float]] = []  # [t_close, t_open, v_before, v_after, loss]
    closing: list[float] | None = None
    snaps: list[tuple[float, float, float, float, float, int]] = []  # boundary data
    cycles_segs: list[list[Segment]] = [[]]
    hist_v: list[float] = []
    prev_p: float | None = None
    n_good, converged, n_cycles = 0, False, 0
    lockout = getattr(circuit, "lockout", 0.0)

    def stored(vv: float, jj: float) -> float:
        extra = jj * jj / (2 * sim.big_gamma**2) if sim.resolved else 0.0
        return ell * (0.5 * vv * vv + extra)

    def do_switch(tt: float) -> None:
        nonlocal v, mode, closing, s_last, t_last_sw
        s_last, t_last_sw = (1 if v > 0 else -1), tt
        if kind == "sshi":
            loss = 0.5 * ell * (1 - gam * gam) * v * v
            e[2] += loss
            sw_log.append([tt, tt, v, -gam * v, loss])
            v = -gam * v
        elif v != 0.0:
            mode, closing = "closed", [tt, v, e[2]]

    while True:
        if mode == "open":
            t_sw = next_sw if trigger == "theta" else pending
            t_lim = min(t_sw, next_b, t_stop)
            want_peak = switching and trigger == "voltage" and pending == math.inf
            seg = prop_open(
                t, v, t_lim, (-s_last, t_last_sw + lockout) if want_peak else None
            )
        else:
            t_lim = min(next_b, t_stop)
            seg = prop_closed(t, v, j, t_lim)
        e += (seg.e_harv, seg.e_in, seg.e_loss)
        cycles_segs[-1].append(seg)
        t, v, j = seg.t_end, seg.v_end, seg.j_end
        if mode == "closed" and seg.reason in ("opened", "forced"):
            if seg.reason == "forced":  # inductor energy dropped at a forced opening
                e[2] += ell * j * j / (2 * sim.big_gamma**2)
                j = 0.0
            if closing is not None:
                sw_log.append([closing[0], t, closing[1], v, e[2] - closing[2]])
            mode, closing = "open", None
            while next_sw <= t:  # triggers during a closure are ignored
                next_sw = next(sched, math.inf)
        elif mode == "open" and seg.reason == "limit" and t == t_sw:
            if trigger == "theta":
                next_sw = next(sched, math.inf)
            else:
                pending = math.inf
            do_switch(t)
        elif seg.reason == "peak":
            if delay == 0.0:
                do_switch(t)
            else:
                pending = t + delay
        if t == next_b:
            n_cycles += len(snaps) > 0
            snaps.append((t, e[0], e[1], e[2], stored(v, j), len(sw_log)))
            cycles_segs.append([])
            del cycles_segs[: -(n_avg + 1)]
            next_b = next(b_iter)
            if len(snaps) >= 2:
                p_c = (snaps[-1][1] - snaps[-2][1]) / (snaps[-1][0] - snaps[-2][0])
                good = prev_p is not None and abs(p_c - prev_p) <= tol * max(
                    abs(p_c), 1e-300
                )
                good = good and abs(v - hist_v[-1]) <= tol * vscale if hist_v else False
                n_good = n_good + 1 if good else 0
                prev_p = p_c
            hist_v.append(v)
            if periodic and n_good >= max(2, n_avg):
                converged = True
                break
            if (
                periodic
                and accelerate
                and mode == "open"
                and len(hist_v) >= 3
                and n_good == 0
            ):
                d1, d2 = hist_v[-2] - hist_v[-3], hist_v[-1] - hist_v[-2]
                if d2 - d1 != 0.0 and abs(d2) > tol * vscale:
                    v = hist_v[-1] - d2 * d2 / (d2 - d1)
                    hist_v, prev_p = [v], None
                    snaps = [(t, e[0], e[1], e[2], stored(v, j), len(sw_log))]
            if periodic and n_cycles >= n_periods:
                break
        if t >= t_stop:
            break

    # averaging window: the last n_avg complete cycles
    if len(snaps) < 2:
        raise ValueError(
            "the motion is too short: it must contain at least two complete cycles "
            f"(got {max(len(snaps) - 1, 0)}); supply a longer record."
        )
    m = min(n_avg, len(snaps) - 1)
    a, z = snaps[-1 - m], snaps[-1]
    dt = float(z[0] - a[0])
    d_h, d_in, d_l, d_s = (float(z[i] - a[i]) for i in range(1, 5))
    resid = (d_in - d_h - d_l - d_s) / max(abs(d_in), 1e-300)
    if not periodic:
        cyc = [
            (snaps[i + 1][1] - snaps[i][1]) / (snaps[i + 1][0] - snaps[i][0])
            for i in range(len(snaps) - 1)
        ]
        converged = len(cyc) >= 2 and abs(cyc[-1] - cyc[-2]) <= tol * max(
            abs(cyc[-1]), 1e-300
        )
    logs = np.array(sw_log, dtype=float).reshape(-1, 5)
    in_win = (logs[:, 0] >= a[0]) & (logs[:, 0] < z[0])
    wl = logs[in_win]
    switches = SwitchLog(
        times=wl[:, 0],
        t_open=wl[:, 1],
        v_before=wl[:, 2],
        v_after=wl[:, 3],
        energy_lost=wl[:, 4],
    )
    # time series over the window
    segs = [s for c in cycles_segs[-1 - m : -1] for s in c]
    ts, vs, js = [], [], []
    for s in segs:
        nn = max(33, math.ceil(n_samples * m * (s.t_end - s.t0) / dt))
        tt = np.linspace(s.t0, s.t_end, nn)
        vv, jj = s.sample(tt)
        ts.append(tt)
        vs.append(vv)
        js.append(jj)
    t_arr = np.concatenate(ts) if ts else np.empty(0)
    theta_arr = np.asarray(motion.theta_at(t_arr), dtype=float)
    msg = (
        "periodic regime reached"
        if converged
        else (
            f"not converged to tol={tol:g} after {n_cycles} cycles"
            if periodic
            else f"record ended; last two cycles differ by more than tol={tol:g}"
        )
    )
    return PrescribedResult(
        power=d_h / dt,
        power_in=d_in / dt,
        switch_loss=d_l / dt,
        energy_residual=resid,
        switches=switches,
        switches_per_period=len(switches) / m,
        n_switches_total=len(sw_log),
        t=t_arr,
        theta=theta_arr,
        v=np.concatenate(vs) if vs else np.empty(0),
        j=(np.concatenate(js) if js else np.empty(0)) if sim.resolved else None,
        averaging_time=dt,
        n_periods_run=n_cycles,
        converged=bool(converged),
        method="exact" if exact else "ode",
        circuit_kind=kind,
        message=msg,
    )
