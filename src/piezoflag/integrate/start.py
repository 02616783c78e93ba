"""The start of a run from scratch and the growth rate of its envelope
(docs/speed.md §1).

``SolverOptions(start="perturbation")`` is the seed paper's start, q₁(0) =
``perturbation`` (docs/model.md §6.2): the flag then spends t ≈ 180 growing
at the linear rate σ₀ ≈ 0.03 before it reaches the cycle's amplitude.
``start="mode"`` starts on the unstable linear mode itself (the leading
eigenvector of :func:`piezoflag.model.stability.linear_system`, the circuits'
states included), at the tip amplitude :data:`MODE_START_AMPLITUDE`, at the
phase where y(1) is at its maximum: no growth phase, and no transient of the
other modes. A linearly stable flag keeps the perturbation start (its answer
is the decay, or a subcritical cycle reached from the small perturbation as
before).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from piezoflag.model.stability import linear_system
from piezoflag.model.system import FlagSystem

__all__ = ["MODE_START_AMPLITUDE", "leading_eigenpair", "mode_start"]

FloatArray = NDArray[np.float64]

#: Tip amplitude max y(1) of the mode start, in units of L: the order of the
#: flapping amplitudes above the flutter threshold, inside the cubic model's
#: range. Not tuned: at the paper's point (A/2 = 0.357) starts at 0.1 … 0.5
#: all saturate in 14–16 cycles with ``extrapolate=True`` (docs/speed.md §1).
MODE_START_AMPLITUDE = 0.3


def leading_eigenpair(
    system: FlagSystem,
) -> tuple[complex, NDArray[np.complex128], tuple[str, ...]]:
    """σ₀ (largest real part, oscillatory branch preferred as in
    :func:`piezoflag.model.stability.leading_mode`), its eigenvector and the
    state labels of :func:`~piezoflag.model.stability.linear_system`.

    Examples
    --------
    >>> from piezoflag import FlagParams
    >>> sysm = FlagSystem(FlagParams(u_star=14.5, m_star=0.67, h_star=0.3, n_modes=4))
    >>> sigma, vec, labels = leading_eigenpair(sysm)
    >>> sigma.real > 0, vec.shape
    (True, (8,))
    """
    A, labels = linear_system(system.flag, system.pairs, system.basis)
    vals, vecs = np.linalg.eig(A)
    upper = np.flatnonzero(vals.imag >= -1e-12)
    k = int(upper[np.argmax(vals[upper].real)])
    return complex(vals[k]), vecs[:, k], labels


def mode_start(
    system: FlagSystem, amplitude: float = MODE_START_AMPLITUDE
) -> FloatArray | None:
    """The state on the unstable linear mode with max y(1) = ``amplitude``, or
    ``None`` if the flag is linearly stable (no mode to start on).

    Examples
    --------
    >>> from piezoflag import FlagParams
    >>> sysm = FlagSystem(FlagParams(u_star=14.5, m_star=0.67, h_star=0.3, n_modes=4))
    >>> x = mode_start(sysm)
    >>> round(float(sysm.basis.tip @ x[:4]), 12)
    0.3
    """
    sigma, vec, labels = leading_eigenpair(system)
    if sigma.real <= 0.0:
        return None
    n = system.n_modes
    lay = system.layout
    c = complex(system.basis.tip @ vec[:n])
    if abs(c) == 0.0:
        return None
    # phase: y(1) real and positive (the tip at its maximum), scaled
    vec = vec * (np.conj(c) / abs(c)) * (amplitude / abs(c))
    x = np.zeros(system.n_state)
    x[: 2 * n] = vec[: 2 * n].real
    # the circuits' states of linear_system, pair by pair (v, then j if active)
    row = 2 * n
    keep_j = [c_.rest_state_j for c_ in system.circuits]
    for p in range(system.n_pairs):
        count = sum(1 for lab in labels[row:] if lab.startswith(f"pair {p} "))
        if count >= 1:
            x[lay.v0 + p] = vec[row].real
        if count >= 2 and keep_j[p]:
            x[lay.j0 + p] = vec[row + 1].real
        row += count
    return x
