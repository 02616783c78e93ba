"""Per-cycle records, saturation (period-m), stationarity and decay.

A cycle ends at each up-crossing of y(1, t). Its row in the cycle table holds
the time, max and min of y(1) over the cycle, the energy integrals
interpolated at the crossing and the switch counts per pair. The run has
saturated when cycle k repeats cycle k − m in A and P_e for
``sat_cycles``·m cycles (m = 1 … MAX_PERIOD: period-m cycles occur at strong
SSHI coupling); it is statistically stationary when the mean A and P_e over
two successive windows agree and A is not a monotone approach (its
cycle-to-cycle change reverses sign at least ``MIN_REVERSALS`` times over the
two windows: docs/orbits.md §5.4); it has decayed when A fell below 1e-4 of the
first cycle's (docs/model.md §6.5). A full table drops its older half, so
its size is bounded whatever t_max (:mod:`piezoflag.integrate.limits`).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from piezoflag._jit import jit
from piezoflag.integrate._compiled.hermite import hermite, hermite_root
from piezoflag.model.layout import L_BASE, L_NP
from piezoflag.params.options import GEOMETRIC_MATCHES

__all__ = [
    "CS_AFIRST",
    "CS_DECAYED",
    "CS_DROPPED",
    "CS_JUMP_ROW",
    "CS_PERIOD",
    "CS_STATIONARY",
    "CYC_T",
    "CYC_YMAX",
    "CYC_YMIN",
    "MAX_PERIOD",
    "MIN_REVERSALS",
    "RHO_STOP",
    "cycle_record",
    "cycle_step",
    "geometric_stop",
    "geometric_tail_ok",
    "new_cycle_state",
]

#: Longest cycle multiplicity (period-m cycles) the saturation test looks for.
MAX_PERIOD = 4

# Cycle record columns (then the energy integrals, then the switch counts).
CYC_T, CYC_YMAX, CYC_YMIN = 0, 1, 2

# Cycle-detection state: first amplitude, period found, stationary, decayed,
# running max and min of y(1) over the current cycle, then the per-m counters,
# then the number of rows dropped from a full cycle table, then the row of the
# last jump of the state (:mod:`.accel`; −1: none).
CS_AFIRST, CS_PERIOD, CS_STATIONARY, CS_DECAYED, CS_YMAX, CS_YMIN = range(6)
CS_CONV = 6
CS_DROPPED = CS_CONV + MAX_PERIOD + 1
CS_JUMP_ROW = CS_DROPPED + 1


def new_cycle_state() -> np.ndarray:
    """The initial cycle-detection state."""
    cs = np.zeros(CS_JUMP_ROW + 1)
    cs[CS_AFIRST] = -1.0
    cs[CS_JUMP_ROW] = -1.0
    cs[CS_YMAX] = -1e300
    cs[CS_YMIN] = 1e300
    return cs


@jit
def _cycle_stats(
    cyc: Any, k: int, npair: int
) -> tuple[float, float]:  # pragma: no cover
    """A and P_e of the cycle ending at up-crossing k (k ≥ 1)."""
    T = cyc[k, 0] - cyc[k - 1, 0]
    A = cyc[k, 1] - cyc[k, 2]
    pe = 0.0
    for p in range(npair):
        pe += (cyc[k, 5 + p] - cyc[k - 1, 5 + p]) / T
    return A, pe


@jit
def _cycles_match(
    cyc: Any, k: int, m: int, npair: int, tol: float
) -> bool:  # pragma: no cover
    """Cycle k equals cycle k − m in A and P_e to relative ``tol``."""
    A1, p1 = _cycle_stats(cyc, k, npair)
    A0, p0 = _cycle_stats(cyc, k - m, npair)
    okA = abs(A1 - A0) <= tol * abs(A1)
    okP = abs(p1 - p0) <= tol * abs(p1) or (p1 == 0.0 and p0 == 0.0)
    return okA and okP


@jit
def _windows_match(
    cyc: Any, k: int, W: int, npair: int, tol: float
) -> bool:  # pragma: no cover
    """Mean A and P_e over cycles (k−W, k] and (k−2W, k−W] agree to ``tol``."""
    a1 = 0.0
    a0 = 0.0
    p1 = 0.0
    p0 = 0.0
    for i in range(W):
        A, pe = _cycle_stats(cyc, k - i, npair)
        a1 += A
        p1 += pe
        A, pe = _cycle_stats(cyc, k - W - i, npair)
        a0 += A
        p0 += pe
    okA = abs(a1 - a0) <= tol * abs(a1)
    okP = abs(p1 - p0) <= tol * abs(p1) or (p1 == 0.0 and p0 == 0.0)
    return okA and okP


#: Sign reversals of A's cycle-to-cycle change over the two stationarity
#: windows below which the run is a monotone approach to a cycle, not a
#: stationary regime (docs/orbits.md §5.4): a slow geometric approach with a
#: multiplier μ > 0.944 has equal window means to 2e-3 before its cycles agree
#: to 1e-5; its changes never reverse. A quasi-periodic, chaotic or long-period
#: regime reverses them every few cycles.
MIN_REVERSALS = 2


@jit
def _reversals(cyc: Any, k: int, n: int) -> int:  # pragma: no cover - compiled
    """Sign reversals of A_i − A_{i−1} over the cycles (k − n, k]."""
    count = 0
    prev = 0.0
    for i in range(k - n + 1, k + 1):
        d = (cyc[i, 1] - cyc[i, 2]) - (cyc[i - 1, 1] - cyc[i - 1, 2])
        if d != 0.0:
            if prev != 0.0 and (d > 0.0) != (prev > 0.0):
                count += 1
            prev = d
    return count


@jit
def _tests(
    cyc: Any, n_cyc: int, npair: int, cs: Any, opts: Any
) -> None:  # pragma: no cover
    """Saturation, decay and stationarity after cycle ``n_cyc`` was recorded."""
    A1 = cyc[n_cyc, 1] - cyc[n_cyc, 2]
    A0 = cyc[n_cyc - 1, 1] - cyc[n_cyc - 1, 2]
    # cycles compared must lie wholly after the last jump of the state (the
    # cycle ending at row r spans rows r − 1 … r)
    first = cs[CS_JUMP_ROW] + 1.0
    for m in range(1, MAX_PERIOD + 1):
        if n_cyc >= m + 1:
            if n_cyc - m < first:
                cs[CS_CONV + m] = 0.0
            elif _cycles_match(cyc, n_cyc, m, npair, opts.sat_tol):
                cs[CS_CONV + m] += 1.0
            else:
                cs[CS_CONV + m] = 0.0
            if cs[CS_CONV + m] >= opts.sat_cycles * m and cs[CS_PERIOD] == 0.0:
                cs[CS_PERIOD] = m
    if cs[CS_AFIRST] < 0.0:
        cs[CS_AFIRST] = A1
    elif A1 < 1e-4 * cs[CS_AFIRST] and A1 < A0:
        cs[CS_DECAYED] = 1.0
    # statistically stationary (quasi-periodic or chaotic)
    win = opts.stat_window
    if cs[CS_PERIOD] == 0.0 and win > 0 and n_cyc - 2 * win >= max(first, 1.0):
        if _windows_match(cyc, n_cyc, win, npair, opts.stat_tol) and (
            _reversals(cyc, n_cyc, 2 * win - 1) >= MIN_REVERSALS
        ):
            cs[CS_STATIONARY] = 1.0


#: Largest contraction ratio |d_k|/|d_{k−1}| the geometric rule accepts (the
#: extrapolation's largest multiplier, ``accel.RHO_MAX``). The tail it then
#: bounds, |d_k| ρ/(1 − ρ) ≤ 19 |d_k|, is the change still to come if the
#: approach goes on geometrically: at ρ = 0.95 it needs |d_k| ≤ tol/19. A
#: slower approach or a growing change fails the test and keeps the count
#: rule of ``saturation_cycles`` matches. (After a jump the paper's point
#: shows |d| ≈ 1e-7–1e-6 relative with ratios 0.6–0.9: docs/speed.md §6.)
RHO_STOP = 0.95


@jit
def geometric_tail_ok(
    x0: float, x1: float, x2: float, tol: float
) -> bool:  # pragma: no cover - compiled
    """The three values x0, x1, x2 of successive cycles approach their limit
    geometrically and the rest of the approach stays within ``tol``·|x2|:
    ρ = |d₂|/|d₁| ≤ :data:`RHO_STOP` and |d₂| ρ/(1 − ρ) ≤ tol |x2|
    (d₁ = x1 − x0, d₂ = x2 − x1; exact repeats pass)."""
    d2 = abs(x2 - x1)
    if d2 == 0.0:
        return True
    d1 = abs(x1 - x0)
    if d2 > RHO_STOP * d1:
        return False
    rho = d2 / d1
    return d2 * rho / (1.0 - rho) <= tol * abs(x2)


@jit
def geometric_stop(
    cyc: Any, n_cyc: int, npair: int, cs: Any, opts: Any
) -> None:  # pragma: no cover - compiled
    """The geometric saturation rule (``saturation_rule="geometric"``,
    docs/speed.md §6), after cycle row ``n_cyc − 1`` was recorded and tested:
    period 1 once the last :data:`GEOMETRIC_MATCHES` cycles matched (so the
    three cycles compared lie wholly after the last jump: the match count
    restarts at a jump) and A and P_e pass :func:`geometric_tail_ok`."""
    k = n_cyc - 1
    if cs[CS_PERIOD] != 0.0 or cs[CS_CONV + 1] < GEOMETRIC_MATCHES:
        return
    a2, p2 = _cycle_stats(cyc, k, npair)
    a1, p1 = _cycle_stats(cyc, k - 1, npair)
    a0, p0 = _cycle_stats(cyc, k - 2, npair)
    tol = opts.sat_tol
    if geometric_tail_ok(a0, a1, a2, tol) and geometric_tail_ok(p0, p1, p2, tol):
        cs[CS_PERIOD] = 1.0


@jit
def _compact(cyc: Any, n_cyc: int, cs: Any) -> int:  # pragma: no cover - compiled
    """Drop the older rows of a full cycle table, keep the last half; returns
    the new number of rows (the tests look back at most 2W + 1 ≤ 20001 rows,
    fewer than the half of a table of ``limits.CYCLE_ROWS``)."""
    keep: int = cyc.shape[0] // 2
    shift = n_cyc - keep
    for i in range(keep):
        for c in range(cyc.shape[1]):
            cyc[i, c] = cyc[shift + i, c]
    cs[CS_DROPPED] += shift
    if cs[CS_JUMP_ROW] >= 0.0:
        cs[CS_JUMP_ROW] = max(cs[CS_JUMP_ROW] - shift, -1.0)
    return keep


@jit
def cycle_step(
    t: float,
    h: float,
    sp: Any,
    nsw: Any,
    model: Any,
    cyc: Any,
    n_cyc: int,
    cs: Any,
    opts: Any,
) -> int:  # pragma: no cover - compiled
    """Track the extrema of y(1) on the step (t, t + h] and record a cycle at an
    up-crossing; returns the new number of cycles (y(1) = Σ q_k φ_k(1), linear
    in the modal state: :func:`cycle_record` does the rest)."""
    x, xn, k1, k1n = sp.x, sp.xn, sp.k1, sp.k1n
    tip = model.tip
    nm = tip.shape[0]
    tipv = np.zeros(6)
    for k in range(nm):
        tipv[0] += tip[k] * x[k]
        tipv[1] += tip[k] * x[nm + k]
        tipv[3] += tip[k] * xn[k]
        tipv[4] += tip[k] * xn[nm + k]
        tipv[2] += tip[k] * k1[nm + k]
        tipv[5] += tip[k] * k1n[nm + k]
    return cycle_record(
        t, h, tipv, sp, nsw, model.layout, cyc, n_cyc, cs, opts
    )


@jit
def cycle_record(
    t: float,
    h: float,
    tipv: Any,
    sp: Any,
    nsw: Any,
    layout: Any,
    cyc: Any,
    n_cyc: int,
    cs: Any,
    opts: Any,
) -> int:  # pragma: no cover - compiled
    """:func:`cycle_step` given ``tipv`` = (y, ẏ, ÿ) of y(1) at t and at t + h,
    for any structural model (the exact flag's y(1) is nonlinear in its state)."""
    x, xn, k1, k1n = sp.x, sp.xn, sp.k1, sp.k1n
    npair = layout[L_NP]
    base = layout[L_BASE]
    n_acc = x.size - base
    y0 = tipv[0]
    yd0 = tipv[1]
    y1 = tipv[3]
    yd1 = tipv[4]
    if h <= 0.0:
        return n_cyc
    # extremum inside the step (zero of ẏ(1)), refined by Hermite
    if yd0 * yd1 < 0.0:
        te = hermite_root(h, yd0, tipv[2], yd1, tipv[5])
        ye, _dd = hermite(h, y0, yd0, y1, yd1, te)
        cs[CS_YMAX] = max(cs[CS_YMAX], ye)
        cs[CS_YMIN] = min(cs[CS_YMIN], ye)
    cs[CS_YMAX] = max(cs[CS_YMAX], y1)
    cs[CS_YMIN] = min(cs[CS_YMIN], y1)
    if y0 < 0.0 and y1 >= 0.0:
        tu = hermite_root(h, y0, yd0, y1, yd1) if y1 > 0.0 else h
        if n_cyc >= cyc.shape[0]:
            n_cyc = _compact(cyc, n_cyc, cs)
        cyc[n_cyc, CYC_T] = t + tu
        cyc[n_cyc, CYC_YMAX] = cs[CS_YMAX]
        cyc[n_cyc, CYC_YMIN] = cs[CS_YMIN]
        for a in range(n_acc):
            val, _dd = hermite(
                h, x[base + a], k1[base + a], xn[base + a], k1n[base + a], tu
            )
            cyc[n_cyc, 3 + a] = val
        for p in range(npair):
            cyc[n_cyc, 3 + n_acc + p] = nsw[p]
        if n_cyc >= 2:
            _tests(cyc, n_cyc, npair, cs, opts)
        n_cyc += 1
        cs[CS_YMAX] = -1e300
        cs[CS_YMIN] = 1e300
    return n_cyc
