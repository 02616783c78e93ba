"""Limit-cycle analysis: amplitude, frequency, powers, efficiency, validity.

Definitions (docs/model.md §7, Decisions table; [SSHI16] §2.2):

* A: peak-to-peak excursion of y(1, t) over the final whole cycles
  (``amplitude="half"`` halves it, docs/model.md §7.1);
* f: flapping frequency in units of U∞/L, from the up-crossings of y(1, t);
* P_e = Σ_p ⟨(ℓ_p/β_p) v_p²⟩, switch losses excluded (docs/model.md (7.2));
* η = P_e/P_f with P_f = ½ M* A (docs/model.md (7.3)–(7.3)), i.e. η = 2P_e/(M* A);
* energy balance ⟨P_fluid→solid⟩ = P_e + ⟨switch losses⟩ (docs/model.md §7.2).

Mean powers are differences of the energy integrals that the integrator
carries, taken between up-crossings over whole cycles, so they are exact to the
integrator's order.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from piezoflag._version import __version__
from piezoflag.analysis.feedback import results_quiet, warn_if_doubtful
from piezoflag.analysis.storage import settle_storage
from piezoflag.analysis.validity import (
    VALIDITY_TOL,
    ValidityCheck,
    compare_with_full,
    cubic_invalid_reason,
    estimated_amplitude_error,
)
from piezoflag.circuits.electrode import ElectrodePair
from piezoflag.integrate.simulate import simulate
from piezoflag.integrate.solution import Solution, Status
from piezoflag.model.registry import build_system
from piezoflag.params.flag import FlagParams
from piezoflag.params.options import SolverOptions

__all__ = [
    "VALID_MAX_AMPLITUDE",
    "VALID_MAX_TIP_ANGLE_FULL",
    "VALID_MAX_TIP_SLOPE",
    "LimitCycle",
    "analyse",
    "limit_cycle",
    "params_dict",
]

#: The cubic model's qualitative range (a 3 % error of the truncated arcsin at
#: y'(1) = 0.8; A beyond L): beyond it the model has broken down and a run
#: gives no answer (:attr:`LimitCycle.in_model_range`). Validity itself is the
#: rule calibrated on the validity map, :mod:`piezoflag.analysis.validity`.
VALID_MAX_TIP_SLOPE = 0.8
VALID_MAX_AMPLITUDE = 1.0
#: Largest trailing-edge angle |θ(1)| of a valid full-model run: beyond π/2
#: the trailing edge faces upstream, outside the elongated-body theory's
#: premise (docs/full_model.md §6, item 5).
VALID_MAX_TIP_ANGLE_FULL = 0.5 * math.pi


def params_dict(flag: FlagParams, pairs: tuple[ElectrodePair, ...]) -> dict[str, Any]:
    """JSON-ready description of the parameters (provenance of every result)."""
    out: dict[str, Any] = {
        "u_star": flag.u_star,
        "m_star": flag.m_star,
        "h_star": flag.h_star,
        "c_d": flag.c_d,
        "n_modes": flag.n_modes,
        "nonlinear": flag.nonlinear,
        "coupling": flag.coupling,
        "n_quad": flag.quad_nodes,
        "model": flag.model,
        "basis": flag.basis,
        "pairs": [],
    }
    if flag.model == "full":
        out["n_nodes"] = flag.n_nodes
    if flag.dimensional:
        out["dimensional"] = dict(flag.dimensional)
    for p in pairs:
        c = p.circuit
        d: dict[str, Any] = {
            "s_minus": p.s_minus,
            "s_plus": p.s_plus,
            "segments": [list(s) for s in p.parts],
            "circuit": c.kind,
            "alpha": c.alpha,
            "beta": c.beta,
        }
        d.update(c.describe())
        out["pairs"].append(d)
    return out


@dataclass(frozen=True, kw_only=True, eq=False)
class LimitCycle:
    """Limit-cycle metrics of one simulation (all non-dimensional).

    Attributes
    ----------
    amplitude : float
        A (peak-to-peak by default) of y(1, t), unit L.
    frequency : float
        f, unit U∞/L; ``omega`` = 2πf.
    power : float
        P_e summed over pairs, unit μU∞³.
    power_per_pair, switch_loss_per_pair : tuple of float
        Per pair.
    efficiency : float
        η = P_e/(½ M* A).
    switch_loss : float
        Mean power lost in the switches (ideal jumps or r I² of resolved ones).
    power_fluid, power_drag : float
        Mean power given to the solid by the whole fluid load and by the drag
        alone (the rest is the reactive LAEBT part).
    balance_residual : float
        (P_fluid − P_e − switch loss)/P_fluid over the averaged cycles.
    switches_per_period : tuple of float
        Per pair (2 for a clean SSHI cycle).
    inversion : tuple of float
        γ per pair (NaN for standard loads).
    tip_slope_max, tip_angle_max : float
        max |y'(1)| and max |θ(1)| over the averaged cycles.
    saturated, periodic, valid, blew_up, fluttering : bool
        Flags: converged cycle (periodic, or statistically stationary when
        ``periodic`` is False); inside the cubic model's range
        (:data:`VALID_MAX_TIP_SLOPE`, :data:`VALID_MAX_AMPLITUDE`; True for a
        decayed run, whose answer A = P_e = η = 0 is valid); physical blow-up
        (the flag left the range of the model); self-sustained oscillation
        (False if the perturbation decayed: status DECAYED, the flag is
        stable). A numerical failure is none of these: see
        :attr:`numerical_failure`.
    period_multiplicity : int
        m of a period-m cycle (1: simple cycle; 0: not periodic).
    status : Status
        Raw outcome of the integration.
    n_cycles : int
        Up-crossings recorded over the whole run (including the rows that a
        very long run's bounded cycle table did not keep).
    storage_corrections : int
        Extrapolations of a rectifier's slow storage voltage made to reach the
        periodic state (:mod:`piezoflag.analysis.storage`); the solution is the
        run after the last one (its times count from its own start).
    """

    amplitude: float
    frequency: float
    power: float
    efficiency: float
    switch_loss: float
    power_fluid: float
    power_drag: float
    balance_residual: float
    power_per_pair: tuple[float, ...]
    switch_loss_per_pair: tuple[float, ...]
    switches_per_period: tuple[float, ...]
    inversion: tuple[float, ...]
    tip_slope_max: float
    tip_angle_max: float
    saturated: bool
    periodic: bool
    period_multiplicity: int
    valid: bool
    blew_up: bool
    fluttering: bool
    status: Status
    n_cycles: int
    t_end: float
    amplitude_definition: str
    solution: Solution = field(repr=False)
    storage_corrections: int = 0
    validity_check: ValidityCheck | None = None

    def validity_dict(self) -> dict[str, Any]:
        """How far the result can be trusted: the full model's measurement
        (``validity="measured"``), the cubic model's calibrated rule
        (:func:`~piezoflag.analysis.validity.estimated_amplitude_error`), or
        the full model's own range."""
        if self.validity_check is not None:
            return self.validity_check.to_dict()
        sysm = self.solution.system
        if self.solution.is_full_model:
            return {
                "method": "full model",
                "max_tip_angle": VALID_MAX_TIP_ANGLE_FULL,
                "valid": self.valid,
            }
        a_pp = self.amplitude * (2.0 if self.amplitude_definition == "half" else 1.0)
        est = estimated_amplitude_error(a_pp) if sysm.flag.nonlinear else math.nan
        return {
            "method": "rule",
            "estimated_rel_amplitude": None if not math.isfinite(est) else est,
            "rule": "|A_cubic/A_full - 1| ~ c_A A^2, calibrated on the validity map "
            "(docs/full_model.md section 7)",
            "valid": self.valid,
        }

    @property
    def omega(self) -> float:
        """Angular frequency ω = 2πf."""
        return 2.0 * math.pi * self.frequency

    @property
    def in_model_range(self) -> bool:
        """The model has not broken down: a saturated cycle whose tip slope and
        amplitude stay inside the cubic model's qualitative range
        (:data:`VALID_MAX_TIP_SLOPE`, :data:`VALID_MAX_AMPLITUDE`; the full
        model: its ``valid``). Weaker than :attr:`valid`, which also asks the
        calibrated error against the exact flag to be ≤ 5 %: an answer outside
        ``valid`` but in range is an answer with a stated error (the exit
        status of ``piezoflag run`` is 0, with a warning)."""
        if not self.fluttering or self.blew_up:
            return False
        if self.solution.is_full_model:
            return self.valid
        a_pp = self.amplitude * (2.0 if self.amplitude_definition == "half" else 1.0)
        return bool(
            self.tip_slope_max <= VALID_MAX_TIP_SLOPE
            and a_pp <= VALID_MAX_AMPLITUDE
            and self.solution.system.flag.m_star > 0.0
        )

    @property
    def numerical_failure(self) -> bool:
        """The step was above RK4's stability limit (status
        NUMERICAL_INSTABILITY), or the full model's Newton iteration failed
        (NEWTON_FAILED): the run says nothing about the physics;
        :attr:`message` says what to do."""
        return self.status in (Status.NUMERICAL_INSTABILITY, Status.NEWTON_FAILED)

    @property
    def message(self) -> str:
        """Human-readable outcome, including validity."""
        msg = self.solution.message
        if self.fluttering and self.solution.system.flag.m_star == 0.0:
            return msg + (
                "; the efficiency is undefined without a fluid (M* = 0: "
                "P_f = M* A / 2 = 0), so the result is not valid"
            )
        if self.fluttering and not self.blew_up and not self.valid:
            if self.solution.is_full_model:
                return msg + (
                    f"; outside the LAEBT fluid model's range (max tip angle "
                    f"{self.tip_angle_max:.3f} rad > pi/2: the trailing edge "
                    "faces upstream)"
                )
            msg += "; " + cubic_invalid_reason(self)
        return msg

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary of metrics, flags and parameters."""
        sysm = self.solution.system

        def num(x: float) -> float | None:
            return None if not math.isfinite(x) else float(x)

        return {
            "amplitude": num(self.amplitude),
            "amplitude_definition": self.amplitude_definition,
            "frequency": num(self.frequency),
            "omega": num(self.omega),
            "power": num(self.power),
            "efficiency": num(self.efficiency),
            "switch_loss": num(self.switch_loss),
            "power_fluid": num(self.power_fluid),
            "power_drag": num(self.power_drag),
            "power_reactive": num(self.power_fluid - self.power_drag),
            "balance_residual": num(self.balance_residual),
            "power_per_pair": [num(x) for x in self.power_per_pair],
            "switch_loss_per_pair": [num(x) for x in self.switch_loss_per_pair],
            "switches_per_period": [num(x) for x in self.switches_per_period],
            "inversion": [num(x) for x in self.inversion],
            "tip_slope_max": num(self.tip_slope_max),
            "tip_angle_max": num(self.tip_angle_max),
            "saturated": self.saturated,
            "periodic": self.periodic,
            "period_multiplicity": self.period_multiplicity,
            "valid": self.valid,
            "blew_up": self.blew_up,
            "fluttering": self.fluttering,
            "status": self.status.name,
            "message": self.message,
            "n_cycles": self.n_cycles,
            "t_end": self.t_end,
            "storage_corrections": self.storage_corrections,
            "validity": self.validity_dict(),
            "parameters": params_dict(sysm.flag, sysm.pairs),
            "solver": _solver_dict(self.solution),
            "conventions": CONVENTIONS,
            "version": __version__,
        }


#: Model conventions stored with every result (docs/model.md §1.6 table).
CONVENTIONS: dict[str, str] = {
    "mass_ratio": "M* = rho H L / mu (convention A); added mass (pi/4) M* H*, "
    "drag (1/2) C_d M*",
    "units": "length L, time L/U_inf, power mu U_inf^3, voltage U_inf sqrt(mu/c)",
    "efficiency": "eta = P_e / (1/2 M* A), P_e excludes switch losses",
    "amplitude": "A = peak-to-peak excursion of y(1,t)",
    "coupling": "alpha lineic (alpha = chi/sqrt(B c)); beta = R C_p U_inf / L",
    "sshi_inversion": "gamma = exp(-pi/(2 Q_i)); resolved switch "
    "zeta = 1/sqrt(1+4Q_i^2)",
    "sshi_trigger": "extrema of Delta theta_p located inside the step",
}


def _solver_dict(sol: Solution) -> dict[str, Any]:
    """The solver part of :meth:`LimitCycle.to_dict`: the step, its stability
    limit and what the bounded records dropped."""
    opts, lim = sol.options, sol.step_limit
    return {
        "dt": opts.dt,
        "backend": opts.backend,
        "saturation_tol": opts.saturation_tol,
        "start": opts.start,
        "extrapolate": opts.extrapolate,
        "dt_limit": None if lim is None else lim.limit,
        "fastest_time_scale": None if lim is None else lim.scale,
        "samples_dropped": sol.samples_dropped,
        "cycles_dropped": sol.cycles_dropped,
        "events_dropped": sol.events_dropped,
    }


def analyse(
    sol: Solution,
    *,
    average_cycles: int | None = None,
    amplitude: Literal["peak_to_peak", "half"] = "peak_to_peak",
) -> LimitCycle:
    """Compute limit-cycle metrics from a :class:`Solution`.

    Parameters
    ----------
    sol
        Result of :func:`~piezoflag.integrate.simulate`.
    average_cycles
        Number of final whole cycles averaged (default from the options).
    amplitude
        ``"peak_to_peak"`` (default, docs/model.md §7.1) or ``"half"``.

    Returns
    -------
    LimitCycle
    """
    if amplitude not in ("peak_to_peak", "half"):
        raise ValueError(
            f"amplitude must be 'peak_to_peak' or 'half' (got amplitude={amplitude!r})."
        )
    sysm = sol.system
    P = sysm.n_pairs
    K = average_cycles if average_cycles is not None else sol.options.averaged_cycles
    cyc = sol.cycles
    blew = sol.status in (Status.BLEW_UP, Status.SINGULAR)
    numerical = sol.status in (Status.NUMERICAL_INSTABILITY, Status.NEWTON_FAILED)
    # a decayed run's answer is the rest state, whatever its transient was
    decayed = sol.status is Status.DECAYED
    n_cycles = len(cyc) + sol.cycles_dropped
    # γ of the switched circuits that invert (NaN for the others)
    inv = tuple(float(getattr(p.circuit, "gamma_inv", math.nan)) for p in sysm.pairs)
    nan = math.nan
    # average over whole super-periods of a period-m cycle, or over the two
    # stationarity windows of a non-periodic regime
    m = sol.period_multiplicity
    if sol.status is Status.STATIONARY:
        K = 2 * sol.options.stationary_window
    elif m > 1:
        K = m * -(-K // m)
    # cycle 0 is incomplete (it starts at t = 0): need K + 1 up-crossings after it
    K = min(K, max(len(cyc) - 2, 0))
    if blew or numerical or decayed or K < 1:
        z = tuple(nan for _ in range(P))
        return LimitCycle(
            amplitude=0.0 if decayed else nan,
            frequency=nan,
            power=0.0 if decayed else nan,
            efficiency=0.0 if decayed else nan,
            switch_loss=nan,
            power_fluid=nan,
            power_drag=nan,
            balance_residual=nan,
            power_per_pair=z,
            switch_loss_per_pair=z,
            switches_per_period=z,
            inversion=inv,
            tip_slope_max=nan,
            tip_angle_max=nan,
            saturated=False,
            periodic=False,
            period_multiplicity=0,
            valid=decayed,
            blew_up=blew,
            fluttering=False,
            status=sol.status,
            n_cycles=n_cycles,
            t_end=sol.t_end,
            amplitude_definition=amplitude,
            solution=sol,
        )
    last, first = cyc[-1], cyc[-1 - K]
    T = last[0] - first[0]
    A = float(cyc[-K:, 1].max() - cyc[-K:, 2].min())
    if amplitude == "half":
        A *= 0.5
    d = (last - first) / T
    # cycle columns: t, max y(1), min y(1), the energy integrals of the state
    # from E_fluid on, then the switch counts
    lay = sysm.layout
    col = 3 - lay.base
    p_fluid, p_drag = float(d[col + lay.base]), float(d[col + lay.base + 1])
    p_pair = tuple(float(x) for x in d[col + lay.harv0 : col + lay.harv0 + P])
    sw_pair = tuple(float(x) for x in d[col + lay.switch0 : col + lay.switch0 + P])
    counts = (last[3 + lay.n_acc :] - first[3 + lay.n_acc :]) / K
    pe = float(sum(p_pair))
    ps = float(sum(sw_pair))
    eta = pe / (0.5 * sysm.flag.m_star * A) if A > 0 and sysm.flag.m_star > 0 else nan
    resid = (p_fluid - pe - ps) / p_fluid if p_fluid != 0 else nan
    # validity on the recorded samples of the averaged window
    win = sol.t >= first[0]
    yp1 = sol.tip_slope[win] if np.any(win) else np.array([nan])
    slope = float(np.max(np.abs(yp1)))
    th = sol.tip_angle[win] if np.any(win) else np.array([nan])
    A_pp = A if amplitude == "peak_to_peak" else 2 * A
    if sol.is_full_model:
        # the exact geometry has no truncation; LAEBT needs the trailing edge
        # to face downstream (docs/full_model.md §6)
        inside = float(np.max(np.abs(th))) <= VALID_MAX_TIP_ANGLE_FULL
    else:
        # the rule calibrated on the validity map (issue #11; it replaces the
        # guessed tip-slope limit, which passed the paper's point at 58 %)
        inside = estimated_amplitude_error(A_pp) <= VALIDITY_TOL
    # inside the model's range, and with a fluid (η needs P_f = ½ M* A)
    valid = bool(inside and sysm.flag.m_star > 0.0)
    return LimitCycle(
        amplitude=A,
        frequency=K / T,
        power=pe,
        efficiency=eta,
        switch_loss=ps,
        power_fluid=p_fluid,
        power_drag=p_drag,
        balance_residual=resid,
        power_per_pair=p_pair,
        switch_loss_per_pair=sw_pair,
        switches_per_period=tuple(float(c) for c in counts),
        inversion=inv,
        tip_slope_max=slope,
        tip_angle_max=float(np.max(np.abs(th))),
        saturated=sol.status in (Status.SATURATED, Status.STATIONARY),
        valid=valid,
        blew_up=False,
        periodic=sol.status is Status.SATURATED,
        period_multiplicity=sol.period_multiplicity,
        fluttering=True,
        status=sol.status,
        n_cycles=n_cycles,
        t_end=sol.t_end,
        amplitude_definition=amplitude,
        solution=sol,
    )


def limit_cycle(
    flag: FlagParams,
    pairs: tuple[ElectrodePair, ...] | list[ElectrodePair] = (),
    options: SolverOptions | None = None,
    x0: np.ndarray | None = None,
    *,
    amplitude: Literal["peak_to_peak", "half"] = "peak_to_peak",
    max_steps: int | None = None,
    validity: Literal["rule", "measured"] = "rule",
) -> LimitCycle:
    """Run from a small perturbation (or ``x0``) to the saturated limit cycle.

    Parameters
    ----------
    flag
        Flag parameters.
    pairs
        Electrode pairs with their circuits.
    options
        Solver options.
    x0
        Initial state (e.g. a neighbour's ``solution.x_end``).
    amplitude
        Amplitude definition for A and η.
    max_steps
        Cap on the steps of the run (see :func:`~piezoflag.integrate.simulate`).
    validity
        ``"rule"``: the cubic model's validity from the calibrated rule (no
        extra run); ``"measured"``: also run the full model at the same point
        and report the relative differences in A, f and η
        (:attr:`LimitCycle.validity_check`; ``valid`` then means all three
        within :data:`~piezoflag.analysis.validity.VALIDITY_TOL`). Ignored
        for a full-model run.

    Returns
    -------
    LimitCycle

    Examples
    --------
    >>> from piezoflag import StandardCircuit
    >>> lc = limit_cycle(FlagParams(u_star=14.5, m_star=0.67, h_star=0.3, n_modes=6),
    ...     [ElectrodePair(circuit=StandardCircuit(alpha=0.065, beta=0.9))])
    >>> lc.saturated, round(lc.amplitude, 2)
    (True, 0.71)
    """
    if validity not in ("rule", "measured"):
        raise ValueError(
            f"validity must be 'rule' or 'measured' (got validity={validity!r})."
        )
    sysm = build_system(flag, tuple(pairs))
    if flag.model == "full" and x0 is not None and np.size(x0) != sysm.n_state:
        # a neighbour's state on another collocation grid (its electrode ends
        # split the flag elsewhere) cannot seed this one: the continuation of
        # a sweep or an electrode search then starts from the perturbation
        x0 = None
    sol = simulate(sysm, options, x0, max_steps=max_steps)
    # a rectifier's storage relaxes over c_store β: reach its periodic state
    sol, n_corr = settle_storage(sysm, options, sol, max_steps)
    lc = analyse(sol, amplitude=amplitude)
    if n_corr:
        lc = dataclasses.replace(lc, storage_corrections=n_corr)
    if validity == "measured" and flag.model == "cubic" and lc.fluttering:
        # the full model at the same point, at its own automatic step, with
        # its own scheme and stop rule: the cubic model's Lawson step and
        # geometric rule have no BDF2 counterpart (simulate refuses them), and
        # a cubic run that chose them still asks for the same comparison
        full_flag = dataclasses.replace(flag, model="full")
        opts = options if options is not None else SolverOptions()
        opts = dataclasses.replace(
            opts, dt=None, backend="numba", scheme="rk4", saturation_rule="matches"
        )
        with results_quiet():
            full = limit_cycle(full_flag, tuple(pairs), opts)
        check = compare_with_full(lc, full, n_nodes=full_flag.n_nodes)
        lc = dataclasses.replace(
            lc, validity_check=check, valid=bool(check.within and flag.m_star > 0.0)
        )
    warn_if_doubtful(lc)  # piezoflag.analysis.feedback: the one rule
    return lc
