"""The stationarity test refuses a monotone approach (docs/orbits.md §5.4).

Two windows of W cycles whose mean A and P_e agree to ``stationary_tol``
are a stationary regime only when A's cycle-to-cycle change reverses sign at
least ``MIN_REVERSALS`` times over them: a slow geometric approach to a
cycle (multiplier μ → 1 near a Hopf point) has equal window means long
before its cycles agree to ``saturation_tol``, and its changes never reverse.
The compiled rule (``_compiled.cycles._reversals``) and the SciPy backend's
(``_Cycles._reversals``) count the same reversals.
"""

from __future__ import annotations

import numpy as np
import pytest

from piezoflag.integrate._compiled.cycles import MIN_REVERSALS, _reversals
from piezoflag.integrate.scipy_backend import _Cycles
from piezoflag.params.options import SolverOptions


def _table(amp: np.ndarray) -> np.ndarray:
    """A cycle table whose rows have y_max − y_min = amp (columns 1, 2)."""
    cyc = np.zeros((amp.size, 8))
    cyc[:, 1] = amp / 2.0
    cyc[:, 2] = -amp / 2.0
    return cyc


def _scipy_reversals(amp: np.ndarray, k: int, n: int) -> int:
    cycles = object.__new__(_Cycles)  # only the rows are read
    cycles.rows = list(_table(amp))
    return cycles._reversals(k, n)


GEOMETRIC = 0.05 * (1.0 - 0.2 * 0.946 ** np.arange(80.0))  # monotone approach
# period 5 (as the golden run sshi_part_N10): changes − − + − + repeat, so 4 of
# every 5 successive pairs of changes reverse: 46 of the 58 pairs
PERIOD_5 = 0.48 + 1e-3 * np.tile([0.7, 0.3, 0.1, 0.5, 0.2], 16)


@pytest.mark.parametrize(
    ("amp", "expected"),
    [(GEOMETRIC, 0), (PERIOD_5, 46), (np.full(80, 0.3), 0)],
    ids=["geometric", "period-5", "constant"],
)
def test_reversals_compiled_and_scipy_agree(amp: np.ndarray, expected: int) -> None:
    k, n = amp.size - 1, 59  # two windows of W = 30 cycles: 59 changes
    got = _reversals(_table(amp), k, n)
    assert got == expected
    assert _scipy_reversals(amp, k, n) == expected


def test_monotone_approach_is_below_the_threshold() -> None:
    # the default window (30) sees no reversal on a geometric approach, and
    # far more than MIN_REVERSALS on a period-5 regime (beyond MAX_PERIOD = 4)
    w = SolverOptions().stationary_window
    k = GEOMETRIC.size - 1
    assert _reversals(_table(GEOMETRIC), k, 2 * w - 1) < MIN_REVERSALS
    assert _reversals(_table(PERIOD_5), k, 2 * w - 1) >= MIN_REVERSALS
