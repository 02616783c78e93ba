"""The memory and step budget of one run: bounded records, capped steps.

Whatever ``t_max`` and ``dt``, a run holds at most

* :func:`sample_capacity` samples of the state (a ring: the last ones are
  kept, :data:`SAMPLE_BUFFER_BYTES` in all; the limit-cycle analysis reads
  only the final cycles);
* :data:`CYCLE_ROWS` rows of the cycle table (when full, its older half is
  dropped; the saturation and stationarity tests look back at most
  2 × ``stationary_window`` + 1 ≤ 20001 cycles);
* :data:`EVENT_ROWS` rows of the switch log (a ring: the last events);

and takes at most ``max_steps`` grid steps (default :data:`DEFAULT_MAX_STEPS`):
a longer run is refused up front with a :class:`ValueError` naming
t_max/dt and the cap.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from piezoflag.params.validate import check_int

__all__ = [
    "CYCLE_ROWS",
    "DEFAULT_MAX_STEPS",
    "EVENT_ROWS",
    "SAMPLE_BUFFER_BYTES",
    "check_steps",
    "resolve_max_steps",
    "ring_order",
    "sample_capacity",
]

#: Default cap on the grid steps of one run (about 10 minutes at N = 10).
DEFAULT_MAX_STEPS = 20_000_000
#: Memory of the sample ring (state and time), in bytes.
SAMPLE_BUFFER_BYTES = 32 * 2**20
#: Rows of the cycle table (half are kept when it is full).
CYCLE_ROWS = 2**16
#: Rows of the switch-log ring.
EVENT_ROWS = 2**16
#: The largest cap ``max_steps`` may be set to.
MAX_STEPS_HIGH = 10**15


def sample_capacity(n_state: int) -> int:
    """How many samples of an ``n_state`` state fit :data:`SAMPLE_BUFFER_BYTES`.

    Examples
    --------
    >>> sample_capacity(26)
    155344
    """
    return max(1024, SAMPLE_BUFFER_BYTES // (8 * (n_state + 1)))


def resolve_max_steps(options: Any, max_steps: int | None) -> int:
    """The step cap: ``max_steps`` if given, else ``options.max_steps`` (when
    :class:`~piezoflag.params.options.SolverOptions` has the field), else
    :data:`DEFAULT_MAX_STEPS`."""
    cap = max_steps if max_steps is not None else getattr(options, "max_steps", None)
    if cap is None:
        return DEFAULT_MAX_STEPS
    return check_int("max_steps", cap, 1, MAX_STEPS_HIGH)


def check_steps(t_max: float, dt: float, max_steps: int, auto: str = "") -> int:
    """The number of grid steps ceil(t_max/dt), or a ValueError above the cap.

    Parameters
    ----------
    t_max, dt
        Simulated time and step.
    max_steps
        The cap.
    auto
        Why dt has its value when it was chosen automatically (for the
        message), empty for a user's dt.

    Examples
    --------
    >>> check_steps(1500.0, 0.03, 10**6)
    50000
    """
    n = int(np.ceil(t_max / dt - 1e-9))
    if n > max_steps:
        why = f" (the automatic step: {auto})" if auto else ""
        raise ValueError(
            f"t_max/dt = {t_max:g}/{dt:.4g}{why} = {n:.3g} steps exceeds "
            f"max_steps = {max_steps:.3g}, the cap on the steps of one run; "
            "lower t_max, raise dt, or raise the cap (max_steps= of simulate/"
            "limit_cycle, --max-steps of `piezoflag run`)."
        )
    return n


def ring_order(buf: NDArray[Any], n: int) -> NDArray[Any]:
    """The ``n`` entries written in turn into the ring ``buf`` (index k mod
    len(buf)), oldest first: the last len(buf) of them if it wrapped.

    Examples
    --------
    >>> ring_order(np.array([5, 6, 7, 3, 4]), 8)
    array([3, 4, 5, 6, 7])
    >>> ring_order(np.array([0, 1, 2, 0]), 3)
    array([0, 1, 2])
    """
    rows = buf.shape[0]
    if n <= rows:
        return buf[:n].copy()
    k = n % rows
    return np.concatenate((buf[k:], buf[:k]))
