"""Fig. 4's own-pair trigger: the SSHI optimal electrode rerun switching at
the extrema of the pair's own Δθ = θ(s⁺) − θ(s⁻) instead of the tip angle,
and the phase lag of Δθ behind θ(L) that separates the two triggers."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from piezoflag.analysis.electrode import angle_harmonic
from piezoflag.analysis.limit_cycle import LimitCycle, limit_cycle
from piezoflag.circuits.electrode import ElectrodePair
from piezoflag.circuits.sshi import SSHICircuit
from piezoflag.circuits.sshi_rlc import SSHIRLCCircuit
from piezoflag.circuits.switching import Trigger
from piezoflag.paper.constants import Resolution, resolution_options
from piezoflag.paper.metrics import summarize
from piezoflag.params.flag import FlagParams

__all__ = ["OWN_PAIR_TRIGGER", "PAIR_BETA_FACTOR", "own_pair_optimum", "phase_lag"]


#: Own-pair rerun of Fig. 4: β searched within this factor of the tip-trigger
#: optimum, on the tip trigger's optimal electrode (no new electrode search).
PAIR_BETA_FACTOR = 2.0
#: Trigger of that rerun: extrema of the pair's own Δθ = θ(s⁺) − θ(s⁻).
OWN_PAIR_TRIGGER: Trigger = "pair"


def phase_lag(lc: LimitCycle, s_minus: float, s_plus: float) -> float:
    """Lag [rad] of Δθ = θ(s⁺) − θ(s⁻) behind θ(L), at the flapping fundamental.

    arg(Θ(1)/(Θ(s⁺) − Θ(s⁻))) with Θ the first harmonic of
    :func:`~piezoflag.analysis.electrode.angle_harmonic` (θ ≈ Re(Θ e^{iωt})),
    wrapped to (−π, π]; > 0 when the pair's Δθ peaks after the tip angle, so
    that the tip trigger switches that much before the pair's own extremum.
    Zero for the full-length pair (Δθ = θ(1) − θ(0) = θ(1)).
    """
    _, th, _ = angle_harmonic(lc, np.array([s_minus, s_plus, 1.0]))
    return float(np.angle(th[2] / (th[1] - th[0])))


def own_pair_optimum(
    flag: FlagParams,
    circuit: SSHICircuit | SSHIRLCCircuit,
    best: dict[str, float],
    res: Resolution,
    x0: np.ndarray | None = None,
) -> tuple[dict[str, float], float]:
    """The SSHI electrode ``best`` (found with the tip trigger) with the own-pair
    trigger: bounded Brent on ln β within :data:`PAIR_BETA_FACTOR` of the tip
    optimum, starting with the tip's β itself (a few limit cycles).

    Returns the record at the best β and the lag of :func:`phase_lag` on it.
    ``x0``: start state of the first run (e.g. the tip-trigger optimum's final
    state); each next run starts from the last regular run's.
    """
    from scipy.optimize import minimize_scalar

    circ = dataclasses.replace(circuit, trigger=OWN_PAIR_TRIGGER)
    opts = resolution_options(res, circ)
    runs: dict[float, LimitCycle] = {}
    state = [x0]

    def run(u: float) -> LimitCycle:
        if u not in runs:
            c = dataclasses.replace(circ, beta=math.exp(u))
            pair = ElectrodePair(
                s_minus=best["s_minus"], s_plus=best["s_plus"], circuit=c
            )
            runs[u] = limit_cycle(flag, (pair,), opts, x0=state[0])
            if runs[u].fluttering and not runs[u].blew_up:
                state[0] = runs[u].solution.x_end  # continuation in β
        return runs[u]

    def score(u: float) -> float:
        lc = run(u)
        # the paper's model at the paper's point: a regular answer counts,
        # whatever its validity (reported with the figure, not used to select)
        ok = lc.fluttering and not lc.blew_up and not lc.numerical_failure
        return float(lc.efficiency) if ok and math.isfinite(lc.efficiency) else 0.0

    u0, h = math.log(best["beta"]), math.log(PAIR_BETA_FACTOR)
    score(u0)
    minimize_scalar(
        lambda u: -score(u),
        bounds=(u0 - h, u0 + h),
        method="bounded",
        options={"xatol": res.beta_xatol},
    )
    u = max(runs, key=score)
    rec = summarize(runs[u])
    rec.update(
        beta=math.exp(u),
        s_minus=best["s_minus"],
        s_plus=best["s_plus"],
        n_evaluations=float(len(runs)),
    )
    return rec, phase_lag(runs[u], best["s_minus"], best["s_plus"])
