"""The switching law shared by every switched circuit (docs/model.md §5.4).

This module is the only place where the law is written. Every integrator (the
compiled RK4 loop, the SciPy path and the prescribed-motion path) locates the
extrema of the trigger signal its own way, then asks :func:`accept_extremum`
whether the extremum counts and calls :func:`commit_extremum` when it does:

* strict alternation: a maximum must follow a minimum and vice versa;
* lock-out: an extremum closer than ``lockout`` to the last accepted one is
  ignored;
* amplitude hysteresis: a new extremum must have moved by at least
  ``hysteresis`` × the last peak-to-peak swing of the signal; before a swing
  is known (until the second accepted extremum), × the range of the values an
  integrator has shown the law with :func:`observe` (none: the reference is 0
  and the first swing is always accepted);
* delay: the switch acts ``delay`` after the accepted extremum.

The trigger source is ``"pair"`` (extrema of the pair's own Δθ_p, zeros of
g_p = dΔθ_p/dt), ``"tip"`` (extrema of the tip angle θ(L), the seed paper's
rule: "when θ(L) reaches its maximal and minimal values") or ``"voltage"``
(extrema of v_p, zeros of dv_p/dt). ``"theta"``, the name of ``"pair"`` before
the tip trigger existed, is still accepted and read as ``"pair"``
(:data:`TRIGGER_ALIASES`; sweep stores that recorded it still resume). Under
prescribed motion there is one rotation signal, so ``"pair"`` and ``"tip"``
coincide there.

The law's state of each pair is one row of floats (:func:`new_state`).

What each integrator shows the law before the first swing: the coupled-flag
integrators (compiled RK4, SciPy) start from a small perturbation and show no
prior range, so the first swing of the growing flutter always counts; the
prescribed-motion path knows the motion and shows its value at the start and
at every extremum, so ripple is rejected from the first peak on.
"""

from __future__ import annotations

import math
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from piezoflag._jit import jit
from piezoflag.circuits.hybrid import TRIGGER_ALIASES, SwitchLaw
from piezoflag.errors import check_range
from piezoflag.params.validate import check_choice

__all__ = [
    "SW_LEN",
    "TRIGGERS",
    "TRIGGER_ALIASES",
    "Trigger",
    "accept_extremum",
    "canonical_trigger",
    "check_switch_options",
    "commit_extremum",
    "new_state",
    "observe",
]

Trigger = Literal["pair", "tip", "voltage", "theta"]
#: The trigger sources, and the old spelling each alias stands for.
TRIGGERS = ("pair", "tip", "voltage")

# Columns of a pair's law state.
SW_TYPE = 0  # +1 last accepted extremum was a maximum, −1 a minimum, 0 none yet
SW_T = 1  # its time
SW_VAL = 2  # the trigger value there (Δθ_p or v_p)
SW_SWING = 3  # the last peak-to-peak swing (0 until one is known)
SW_SCHED = 4  # time of a scheduled (delayed) switch, inf if none
SW_KNOWN = 5  # 1 once a swing is known
SW_LO = 6  # lowest and highest value of the signal seen so far
SW_HI = 7
SW_LEN = 8


def canonical_trigger(name: Any) -> Any:
    """The trigger source an accepted spelling stands for (``"theta"`` →
    ``"pair"``); anything else is returned unchanged."""
    return TRIGGER_ALIASES.get(name, name) if isinstance(name, str) else name


def check_switch_options(c: Any) -> None:
    """Validate ``trigger``, ``switch_delay``, ``lockout`` and ``hysteresis``;
    store the canonical trigger name on the (frozen) parameters ``c``."""
    trig = canonical_trigger(c.trigger)
    check_choice("trigger", trig, TRIGGERS)
    object.__setattr__(c, "trigger", str(trig))
    check_range("switch_delay", c.switch_delay, low=0.0, high=1e3)
    check_range("lockout", c.lockout, low=0.0, high=1e3)
    check_range(
        "hysteresis",
        c.hysteresis,
        low=0.0,
        high=1.0,
        high_open=True,
        hint="fraction of the last peak-to-peak swing a new extremum must exceed.",
    )


def new_state(n_pairs: int) -> NDArray[np.float64]:
    """The law's initial state for ``n_pairs`` pairs, shape (max(P, 1), SW_LEN)."""
    st = np.zeros((max(n_pairs, 1), SW_LEN))
    st[:, SW_T] = -1e300
    st[:, SW_SCHED] = math.inf
    st[:, SW_LO] = math.inf
    st[:, SW_HI] = -math.inf
    return st


@jit
def observe(state: NDArray[np.float64], p: int, val: float) -> None:  # pragma: no cover
    """Show the law a value of the trigger signal (its start, every extremum)."""
    if val < state[p, SW_LO]:
        state[p, SW_LO] = val
    if val > state[p, SW_HI]:
        state[p, SW_HI] = val


@jit
def accept_extremum(
    state: NDArray[np.float64],
    p: int,
    t: float,
    typ: float,
    val: float,
    lockout: float,
    hysteresis: float,
) -> bool:  # pragma: no cover - compiled
    """Whether an extremum of type ``typ`` (±1) and value ``val`` at ``t`` counts."""
    last = state[p, SW_TYPE]
    if typ == last:
        return False
    if t - state[p, SW_T] < lockout:
        return False
    if last != 0.0:
        if state[p, SW_KNOWN] > 0.5:
            ref = state[p, SW_SWING]
        else:  # no swing yet: the range seen so far
            ref = max(state[p, SW_HI] - state[p, SW_LO], 0.0)
        if (val - state[p, SW_VAL]) * typ < hysteresis * ref:
            return False
    return True


@jit
def commit_extremum(
    state: NDArray[np.float64], p: int, t: float, typ: float, val: float
) -> None:  # pragma: no cover - compiled
    """Record an accepted extremum (alternation and hysteresis memory)."""
    if state[p, SW_TYPE] != 0.0:
        state[p, SW_SWING] = abs(val - state[p, SW_VAL])
        state[p, SW_KNOWN] = 1.0
    state[p, SW_TYPE] = typ
    state[p, SW_VAL] = val
    state[p, SW_T] = t


def switch_law(c: Any) -> SwitchLaw:
    """The :class:`~piezoflag.circuits.hybrid.SwitchLaw` of a switched circuit's
    parameters (``trigger``, ``switch_delay``, ``lockout``, ``hysteresis``)."""
    return SwitchLaw(
        trigger=c.trigger,
        delay=c.switch_delay,
        lockout=c.lockout,
        hysteresis=c.hysteresis,
    )
