"""The full-wave diode bridge onto a storage capacitor (docs/circuits.md §1).

The rectifier every DC circuit shares (``standard-dc``, ``sshi-dc``; the
series SSHI reaches the same storage through its switch, docs/circuits.md §3).
Per pair, in the flag's units (capacitance ℓ, k = α/(U* ℓ)), the state is
z = (v, V_s): the piezo voltage and the storage voltage. The storage has the
capacitance c ℓ (``c_store`` relative to the pair's) and the load β across it
(conductance ℓ/β, so the harvested power is ℓ V_s²/β). Three modes:

* ``blocked`` (|v| < V_s + 2V_d): the pair is open, dv/dt = −k g, and the
  storage discharges, dV_s/dt = −V_s/(cβ)                          (1.1)
* ``conduct+`` (v = V_s + 2V_d): the pair and the storage charge together,
  (1 + c) dV_s/dt = −k g − V_s/β, dv/dt = dV_s/dt                   (1.2)
* ``conduct−`` (v = −(V_s + 2V_d)): (1 + c) dV_s/dt = k g − V_s/β,
  dv/dt = −dV_s/dt                                                 (1.2')

The bridge current is i_b = ℓ(∓c k g + V_s/β)/(1 + c) while it conducts; the
diodes dissipate 2V_d |i_b|. The transitions are crossing guards (1.3): the
bridge starts to conduct when v − V_s − 2V_d (or −v − V_s − 2V_d) crosses zero
upwards, with v set exactly onto the clamp, and blocks again when its current
returns to zero, −i_b (1 + c)/(cℓ) = ±k g − V_s/(cβ) crossing zero upwards.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from piezoflag.circuits.hybrid import GUARD_CROSS, Transition
from piezoflag.errors import check_range

__all__ = [
    "BLOCKED",
    "CONDUCT_MINUS",
    "CONDUCT_PLUS",
    "BridgeParts",
    "bridge",
    "check_bridge",
]

FloatArray = NDArray[np.float64]

BLOCKED, CONDUCT_PLUS, CONDUCT_MINUS = 0, 1, 2
MODES = ("blocked", "conduct+", "conduct-")


def check_bridge(c: Any) -> None:
    """Validate and store ``c_store`` and ``diode_drop`` on the (frozen) ``c``."""
    cs = check_range(
        "c_store",
        c.c_store,
        low=1.0,
        high=1e8,
        hint="c_store is the storage capacitance relative to the pair's; "
        "the DC closed forms are its c_store -> inf limit.",
    )
    vd = check_range(
        "diode_drop",
        c.diode_drop,
        low=0.0,
        high=1e3,
        hint="diode_drop is each diode's forward drop V_d, in the voltage "
        "scale of the flag (docs/parameters.md).",
    )
    object.__setattr__(c, "c_store", float(cs))
    object.__setattr__(c, "diode_drop", float(vd))


@dataclass(frozen=True, slots=True, eq=False)
class BridgeParts:
    """The bridge's automaton parts: flows, forms, stored energy, guards."""

    modes: tuple[str, ...]
    flow: FloatArray
    harvest: FloatArray
    loss: FloatArray
    energy: FloatArray
    transitions: tuple[Transition, ...]


def bridge(
    *, beta: float, c_store: float, diode_drop: float, k: float, ell: float
) -> BridgeParts:
    """The bridge of docs/circuits.md (1.1)–(1.3) on a pair of length ``ell``.

    Parameters
    ----------
    beta, c_store, diode_drop
        Load, storage (relative to ℓ) and forward drop V_d.
    k
        α/(U* ℓ): an open pair obeys dv/dt = −k g.
    ell
        ℓ, the pair's capacitance.

    Examples
    --------
    >>> b = bridge(beta=2.0, c_store=100.0, diode_drop=0.0, k=0.5, ell=1.0)
    >>> b.modes, len(b.transitions)
    (('blocked', 'conduct+', 'conduct-'), 4)
    >>> float(b.flow[1, 1, 2])  # (1 + c) dV_s/dt = −k g − V_s/β
    -0.0049504950495049506
    """
    c, vd = c_store, diode_drop
    flow = np.zeros((3, 2, 4))
    flow[BLOCKED, 0, 2] = -k
    flow[BLOCKED, 1, 1] = -1.0 / (c * beta)
    charge = np.array([0.0, -1.0 / (beta * (1.0 + c)), -k / (1.0 + c), 0.0])
    flow[CONDUCT_PLUS, 0] = flow[CONDUCT_PLUS, 1] = charge
    flow[CONDUCT_MINUS, 1] = charge * np.array([1.0, 1.0, -1.0, 1.0])
    flow[CONDUCT_MINUS, 0] = -flow[CONDUCT_MINUS, 1]
    harvest = np.zeros((3, 4, 4))
    harvest[:, 1, 1] = ell / beta  # ℓ V_s²/β in every mode
    loss = np.zeros((3, 4, 4))
    # 2V_d i_b, i_b = ℓ(∓c k g + V_s/β)/(1 + c): linear terms on the "1" row
    for m, sign in ((CONDUCT_PLUS, -1.0), (CONDUCT_MINUS, 1.0)):
        loss[m, 3, 1] = 2.0 * vd * ell / (beta * (1.0 + c))
        loss[m, 3, 2] = 2.0 * vd * ell * sign * c * k / (1.0 + c)
    onto = {
        CONDUCT_PLUS: np.array([[0.0, 1.0, 2.0 * vd], [0.0, 1.0, 0.0]]),
        CONDUCT_MINUS: np.array([[0.0, -1.0, -2.0 * vd], [0.0, 1.0, 0.0]]),
    }
    start = {
        CONDUCT_PLUS: np.array([1.0, -1.0, 0.0, -2.0 * vd]),
        CONDUCT_MINUS: np.array([-1.0, -1.0, 0.0, -2.0 * vd]),
    }
    stop = {
        CONDUCT_PLUS: np.array([0.0, -1.0 / (c * beta), k, 0.0]),
        CONDUCT_MINUS: np.array([0.0, -1.0 / (c * beta), -k, 0.0]),
    }
    trs: list[Transition] = []
    for m in (CONDUCT_PLUS, CONDUCT_MINUS):
        trs.append(
            Transition(
                source=BLOCKED,
                target=m,
                guard=GUARD_CROSS,
                signal=start[m],
                reset=onto[m],
            )
        )
        trs.append(
            Transition(source=m, target=BLOCKED, guard=GUARD_CROSS, signal=stop[m])
        )
    return BridgeParts(
        modes=MODES,
        flow=flow,
        harvest=harvest,
        loss=loss,
        energy=np.diag([ell, c * ell]),
        transitions=tuple(trs),
    )
