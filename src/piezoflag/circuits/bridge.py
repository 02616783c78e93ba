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

import math
import re
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from piezoflag.circuits.hybrid import GUARD_CROSS, Transition
from piezoflag.errors import check_range

__all__ = [
    "BLOCKED",
    "CONDUCT_MINUS",
    "CONDUCT_PLUS",
    "DIODE_CARDS",
    "BridgeParts",
    "bridge",
    "bridge_deck",
    "check_bridge",
    "check_netlist_args",
    "diode_card",
    "diode_forward_drop",
    "ideal_storage_voltage",
    "switch_pulse",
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


# ---------------------------------------------------------------------------
# ngspice decks (docs/circuits.md §6)
# ---------------------------------------------------------------------------

#: Diode model cards of the netlists. ``"ideal"``: a steep junction (N = 1e-4,
#: IS = 1e-9), forward drop N V_T ln(1 + I/IS) ≈ 5e-5 at 1 A (≈ 0 on the flag's
#: voltage scale). ``"realistic"``: the junction of the 1N4148 card (IS =
#: 2.52 nA, N = 1.752), ≈ 0.9 V at 1 A; its series resistance and capacitances
#: are left out so that the drop is the one :func:`diode_forward_drop` states.
DIODE_CARDS: dict[str, str] = {
    "ideal": "D(IS=1e-9 N=1e-4)",
    "realistic": "D(IS=2.52e-9 N=1.752)",
}
#: k T/q at ngspice's default temperature, 27 °C [V].
THERMAL_VOLTAGE = 1.380649e-23 * 300.15 / 1.602176634e-19
#: Switch model of the netlists (CIRCUITS.md §4: ron 1e-4, roff 1e8, method=gear).
SWITCH_CARD = ".model swmod sw(vt=0.5 vh=0.2 ron={ron!r} roff=1e8)"


def diode_card(diode: str) -> str:
    """The ``.model`` body of ``diode``: a key of :data:`DIODE_CARDS` or a card
    ``"D(...)"`` itself.

    Examples
    --------
    >>> diode_card("ideal")
    'D(IS=1e-9 N=1e-4)'
    """
    if diode in DIODE_CARDS:
        return DIODE_CARDS[diode]
    if isinstance(diode, str) and diode.strip().upper().startswith("D("):
        return diode.strip()
    raise ValueError(
        f"diode must be one of {', '.join(map(repr, DIODE_CARDS))} or a model "
        f"card 'D(IS=... N=...)' (got diode={diode!r})."
    )


def diode_forward_drop(diode: str, current: float) -> float:
    """Forward voltage N V_T ln(1 + I/IS) of the card ``diode`` at ``current``
    (the junction only: a card's RS is not counted), for ``diode_drop``.

    Examples
    --------
    >>> round(diode_forward_drop("realistic", 1.0), 3)
    0.897
    """
    card = diode_card(diode).upper()
    vals = {}
    for key in ("IS", "N"):
        hit = re.search(rf"\b{key}\s*=\s*([-+0-9.eE]+)", card)
        vals[key] = float(hit.group(1)) if hit else {"IS": 1e-14, "N": 1.0}[key]
    return float(vals["N"] * THERMAL_VOLTAGE * math.log1p(current / vals["IS"]))


def check_netlist_args(
    n_periods: int, gamma: float | None = None, *, low: int = 3
) -> None:
    """Validate a netlist's ``n_periods`` (an integer ≥ ``low``: the
    measurement window and at least one period before it) and Γ (> 0)."""
    if isinstance(n_periods, bool) or not isinstance(n_periods, int) or n_periods < low:
        raise ValueError(
            f"n_periods must be an integer >= {low} (got n_periods={n_periods!r}); "
            "the measurement reads the last periods of the run."
        )
    if gamma is not None:
        check_range(
            "gamma",
            gamma,
            low=0.0,
            low_open=True,
            hint="gamma is the switch loop's natural frequency Γ; Γ >> ω.",
        )


def bridge_deck(
    *,
    title: str,
    amp: float,
    omega: float,
    ell: float,
    beta: float,
    c_store: float,
    storage_v0: float,
    piezo_v0: float,
    diode: str,
    n_periods: int,
    tmax: float,
    bridge_in: str = "a",
    extra: str = "",
) -> str:
    """The ngspice deck shared by the DC circuits (docs/circuits.md §6).

    The piezo is the current source −``amp`` cos(ωt) (= −(α/U*) θ̇) into
    C = ℓ between the floating nodes a and b (v = v(a) − v(b)); the bridge of
    four ``D`` diodes joins ``bridge_in`` and b to the storage C = c ℓ with
    R = β/ℓ across it (node s, ground the bridge's return). Each piezo node
    has 1e6 Ω and 1e-6 F to ground, which fix the common mode of the floating
    piezo while the bridge blocks (without them the transient aborts) and
    leak ~1e-6 of the power. ``extra`` holds the switch branches. The storage
    starts at ``storage_v0`` and the piezo at v = ``piezo_v0`` (``.ic``, the
    periodic state's values at t = 0, so that only the O(1/c) offset of the
    storage has to settle); ``.meas tran vsq`` is ⟨V_s²⟩ over the
    last 2 of ``n_periods`` periods, and P = ℓ vsq/β.
    """
    check_netlist_args(n_periods)
    check_range("storage_v0", storage_v0, low=0.0)
    period = 2.0 * math.pi / omega
    t_stop = n_periods * period
    # both piezo nodes inside [0, V_s], where the four diodes block (a
    # periodic state clamped at t = 0 sits on the bound)
    piezo_v0 = min(max(piezo_v0, -storage_v0), storage_v0)
    va, vb = 0.5 * (storage_v0 + piezo_v0), 0.5 * (storage_v0 - piezo_v0)
    ic_in = f" v({bridge_in})={va!r}" if bridge_in != "a" else ""
    return f"""{title}
B1 b a I=-{amp!r}*cos({omega!r}*time)
C1 a b {ell!r}
Ra a 0 1e6
Rb b 0 1e6
Ca a 0 1e-6
Cb b 0 1e-6
D1 {bridge_in} s dmod
D2 b s dmod
D3 0 {bridge_in} dmod
D4 0 b dmod
Cs s 0 {c_store * ell!r}
Rs s 0 {beta / ell!r}
{extra}.model dmod {diode_card(diode)}
.ic v(s)={storage_v0!r} v(a)={va!r} v(b)={vb!r}{ic_in}
.options method=gear
.tran {tmax!r} {t_stop!r} 0 {tmax!r} uic
.meas tran vsq avg par('v(s)*v(s)') from={t_stop - 2 * period!r} to={t_stop!r}
.end
"""


def switch_pulse(
    *, omega: float, delay: float, width: float, edge: float, name: str = "ctrl"
) -> str:
    """A PULSE source closing a switch at each extremum of θ = θ₀ sin(ωt)
    (t = π/(2ω) + kπ/ω) plus ``delay``, for ``width``."""
    t_first = math.pi / (2.0 * omega) + delay
    half = math.pi / omega
    return (
        f"V{name} {name} 0 PULSE(0 1 {t_first!r} {edge!r} {edge!r} "
        f"{width!r} {half!r})\n"
    )


def ideal_storage_voltage(
    c: Any, omega: float, theta0: float, u_star: float, ell: float
) -> float:
    """A DC circuit's charge-balance storage voltage with ideal diodes, the
    netlists' default initial condition (a real diode card sets its own
    drop): ``c.storage_voltage`` at ``diode_drop = 0``."""
    ideal = replace(c, diode_drop=0.0)
    return float(
        ideal.storage_voltage(omega=omega, theta0=theta0, u_star=u_star, ell=ell)
    )
