"""A circuit as a small affine hybrid automaton: the one definition that every
integrator reads (docs/model.md §5.8).

The electrical state of pair p is z = (v, j): v the voltage across the pair,
j the circuit's second state (the switch-branch current of ``sshi-rlc``; any
second state of a future circuit). With g = dΔθ_p/dt and the augmented vector
w = (v, j, g, 1), a circuit in mode m obeys

* flow: dz/dt = F[m] w, an affine function of the state and of the rotation
  rate, shape (2, 4);
* harvested power wᵀ H[m] w and dissipated power wᵀ L[m] w, shape (4, 4);
* transitions out of a mode, each with a guard, a target mode and a reset
  z⁺ = R (v, j, 1), with the jump's dissipated and harvested energies as
  quadratic forms z⁻ᵀ J z⁻ of the state before the jump.

Two guards exist: ``GUARD_TRIGGER``, an extremum accepted by the one switching
law of :mod:`piezoflag.circuits.switching` (armed in mode 0 only), and
``GUARD_RETURN``, the guard signal a·w returning to zero after leaving it
(the current of a resolved switch). A new circuit is a new module that builds
a :class:`HybridCircuit`; no integrator changes.

The compiled kernels read the automaton from one row of floats per pair
(:func:`pack`), at the offsets below.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from piezoflag._jit import jit

__all__ = [
    "GUARD_RETURN",
    "GUARD_TRIGGER",
    "MAX_MODES",
    "MAX_TRANSITIONS",
    "ROW",
    "HybridCircuit",
    "SwitchLaw",
    "Transition",
    "flow",
    "flow_numpy",
    "jump",
    "pack",
    "powers_numpy",
    "quadratic",
]

FloatArray = NDArray[np.float64]

N_Z = 2  # (v, j)
N_W = 4  # (v, j, g, 1)
MAX_MODES = 3
MAX_TRANSITIONS = 4
GUARD_TRIGGER = 1
GUARD_RETURN = 2
TRIGGER_CODES = {"theta": 0, "voltage": 1}

# -- offsets in a packed row ------------------------------------------------
C_NMODES = 0
C_KC = 1  # α/U*: the pair's moment on the flag is −(α/U*) v D_p
C_ELL = 2  # ℓ_p
C_SWITCHED = 3  # 1 if the switching law arms triggers
C_TRIG = 4  # trigger source: 0 extrema of Δθ_p, 1 extrema of v_p
C_DELAY = 5
C_LOCK = 6
C_HYST = 7
C_NTRANS = 8
C_FLOW = 9
C_HARV = C_FLOW + MAX_MODES * N_Z * N_W
C_LOSS = C_HARV + MAX_MODES * N_W * N_W
C_MAXSTEP = C_LOSS + MAX_MODES * N_W * N_W
C_TRANS = C_MAXSTEP + MAX_MODES
# transition record: source, target, guard, signal (4), reset (2 x 3),
# jump loss (2 x 2), jump harvest (2 x 2)
T_SOURCE, T_TARGET, T_GUARD, T_SIGNAL, T_RESET, T_JLOSS, T_JHARV = 0, 1, 2, 3, 7, 13, 17
T_LEN = 21
ROW = C_TRANS + MAX_TRANSITIONS * T_LEN


@dataclass(frozen=True, kw_only=True, slots=True)
class SwitchLaw:
    """Parameters of the switching law of a switched circuit (docs/model.md §5.4).

    Parameters
    ----------
    trigger
        ``"theta"`` (extrema of Δθ_p) or ``"voltage"`` (extrema of v_p).
    delay
        Detection delay added to each accepted extremum, ≥ 0.
    lockout
        Extrema closer than this to the last accepted one are ignored, ≥ 0.
    hysteresis
        Fraction of the last swing a new extremum must exceed, in [0, 1).
    """

    trigger: str = "theta"
    delay: float = 0.0
    lockout: float = 0.0
    hysteresis: float = 0.5


@dataclass(frozen=True, kw_only=True, slots=True, eq=False)
class Transition:
    """A jump of the automaton: guard, target mode, reset and jump energies.

    Parameters
    ----------
    source, target
        Modes before and after.
    guard
        ``GUARD_TRIGGER`` or ``GUARD_RETURN``.
    signal
        a, shape (4,): the guard signal a·w of ``GUARD_RETURN``.
    reset
        R, shape (2, 3): z⁺ = R (v, j, 1).
    jump_loss, jump_harvest
        J, shape (2, 2): energy dissipated / harvested at the jump, z⁻ᵀ J z⁻.
    """

    source: int
    target: int
    guard: int
    signal: FloatArray = field(default_factory=lambda: np.zeros(N_W))
    reset: FloatArray = field(
        default_factory=lambda: np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    )
    jump_loss: FloatArray = field(default_factory=lambda: np.zeros((N_Z, N_Z)))
    jump_harvest: FloatArray = field(default_factory=lambda: np.zeros((N_Z, N_Z)))


@dataclass(frozen=True, kw_only=True, slots=True, eq=False)
class HybridCircuit:
    """The automaton of one circuit on one pair, in the flag's units.

    Parameters
    ----------
    kind
        The circuit's registry name.
    modes
        Mode names; mode 0 is the one a run starts in and where triggers arm.
    coupling
        α/U*, the coefficient of the pair's moment on the flag.
    ell
        ℓ_p, the pair's electrode length.
    flow, harvest, loss
        F (M, 2, 4), H (M, 4, 4), L (M, 4, 4) per mode (see the module
        docstring).
    max_step
        Longest time step allowed in each mode, shape (M,) (inf: no limit).
    transitions
        The jumps.
    energy
        W, shape (2, 2): the energy stored in the circuit, ½ zᵀ W z.
    switch
        The switching law's parameters, or ``None`` for a circuit that never
        triggers.
    """

    kind: str
    modes: tuple[str, ...]
    coupling: float
    ell: float
    flow: FloatArray
    harvest: FloatArray
    loss: FloatArray
    max_step: FloatArray
    energy: FloatArray = field(default_factory=lambda: np.zeros((N_Z, N_Z)))
    transitions: tuple[Transition, ...] = ()
    switch: SwitchLaw | None = None

    def __post_init__(self) -> None:
        m = len(self.modes)
        if not 1 <= m <= MAX_MODES:
            raise ValueError(f"a circuit has 1 to {MAX_MODES} modes (got {m}).")
        if len(self.transitions) > MAX_TRANSITIONS:
            raise ValueError(
                f"a circuit has at most {MAX_TRANSITIONS} transitions "
                f"(got {len(self.transitions)})."
            )
        for name, arr, shape in (
            ("flow", self.flow, (m, N_Z, N_W)),
            ("harvest", self.harvest, (m, N_W, N_W)),
            ("loss", self.loss, (m, N_W, N_W)),
            ("max_step", self.max_step, (m,)),
        ):
            if np.shape(arr) != shape:
                raise ValueError(
                    f"{self.kind}: {name} must have shape {shape} "
                    f"(got {np.shape(arr)})."
                )

    @property
    def is_switched(self) -> bool:
        """Whether the switching law arms triggers on this circuit."""
        return self.switch is not None

    def flow_matrix(self, mode: int = 0) -> FloatArray:
        """F of ``mode``, shape (2, 4)."""
        return np.asarray(self.flow[mode], dtype=np.float64)


def pack(circuit: HybridCircuit) -> FloatArray:
    """One row of floats, shape (ROW,), as the compiled kernels read it."""
    row = np.zeros(ROW)
    m = len(circuit.modes)
    row[C_NMODES] = m
    row[C_KC] = circuit.coupling
    row[C_ELL] = circuit.ell
    law = circuit.switch
    if law is not None:
        row[C_SWITCHED] = 1.0
        row[C_TRIG] = TRIGGER_CODES[law.trigger]
        row[C_DELAY] = law.delay
        row[C_LOCK] = law.lockout
        row[C_HYST] = law.hysteresis
    row[C_NTRANS] = len(circuit.transitions)
    row[C_FLOW : C_FLOW + m * N_Z * N_W] = np.ravel(circuit.flow)
    row[C_HARV : C_HARV + m * N_W * N_W] = np.ravel(circuit.harvest)
    row[C_LOSS : C_LOSS + m * N_W * N_W] = np.ravel(circuit.loss)
    row[C_MAXSTEP : C_MAXSTEP + MAX_MODES] = np.inf
    row[C_MAXSTEP : C_MAXSTEP + m] = circuit.max_step
    for k, tr in enumerate(circuit.transitions):
        o = C_TRANS + k * T_LEN
        row[o + T_SOURCE] = tr.source
        row[o + T_TARGET] = tr.target
        row[o + T_GUARD] = tr.guard
        row[o + T_SIGNAL : o + T_SIGNAL + N_W] = tr.signal
        row[o + T_RESET : o + T_RESET + 6] = np.ravel(tr.reset)
        row[o + T_JLOSS : o + T_JLOSS + 4] = np.ravel(tr.jump_loss)
        row[o + T_JHARV : o + T_JHARV + 4] = np.ravel(tr.jump_harvest)
    return row


# ---------------------------------------------------------------------------
# Compiled evaluation (also called from Python by the NumPy/SciPy paths)
# ---------------------------------------------------------------------------


@jit
def flow(
    row: FloatArray, mode: int, v: float, j: float, g: float
) -> tuple[float, float]:  # pragma: no cover - compiled
    """(dv/dt, dj/dt) = F[mode] (v, j, g, 1)  (docs/model.md (5.15))."""
    o = C_FLOW + mode * N_Z * N_W
    dv = row[o] * v + row[o + 1] * j + row[o + 2] * g + row[o + 3]
    dj = row[o + 4] * v + row[o + 5] * j + row[o + 6] * g + row[o + 7]
    return dv, dj


@jit
def quadratic(
    row: FloatArray, offset: int, mode: int, v: float, j: float, g: float
) -> float:  # pragma: no cover - compiled
    """wᵀ Q w for the (4, 4) form of ``mode`` stored at ``offset`` (straight-line:
    no branches in the right-hand side's inner loop)."""
    o = offset + mode * N_W * N_W
    r0 = row[o] * v + row[o + 1] * j + row[o + 2] * g + row[o + 3]
    r1 = row[o + 4] * v + row[o + 5] * j + row[o + 6] * g + row[o + 7]
    r2 = row[o + 8] * v + row[o + 9] * j + row[o + 10] * g + row[o + 11]
    r3 = row[o + 12] * v + row[o + 13] * j + row[o + 14] * g + row[o + 15]
    return v * r0 + j * r1 + g * r2 + r3


@jit
def jump(
    row: FloatArray, k: int, v: float, j: float
) -> tuple[float, float, float, float]:  # pragma: no cover - compiled
    """Apply transition ``k``: (v⁺, j⁺, energy lost, energy harvested)."""
    o = C_TRANS + k * T_LEN
    r = o + T_RESET
    vn = row[r] * v + row[r + 1] * j + row[r + 2]
    jn = row[r + 3] * v + row[r + 4] * j + row[r + 5]
    a = o + T_JLOSS
    loss = row[a] * v * v + (row[a + 1] + row[a + 2]) * v * j + row[a + 3] * j * j
    b = o + T_JHARV
    harv = row[b] * v * v + (row[b + 1] + row[b + 2]) * v * j + row[b + 3] * j * j
    return vn, jn, loss, harv


def flow_numpy(
    circuit: HybridCircuit, mode: int, z: FloatArray, g: float
) -> FloatArray:
    """dz/dt = F[mode] (v, j, g, 1) in NumPy (the reference path), shape (2,)."""
    w = np.array([z[0], z[1], g, 1.0])
    return np.asarray(circuit.flow[mode] @ w, dtype=np.float64)


def powers_numpy(
    circuit: HybridCircuit, mode: int, z: FloatArray, g: float
) -> tuple[float, float]:
    """(harvested, dissipated) power wᵀ H w, wᵀ L w in NumPy."""
    w = np.array([z[0], z[1], g, 1.0])
    return float(w @ circuit.harvest[mode] @ w), float(w @ circuit.loss[mode] @ w)
