"""Extrapolation of the approach to the limit cycle (docs/speed.md §2).

The section states s_k (the dynamical part of the state, x[:base], at the
k-th up-crossing of y(1)) of a run that converges to a stable cycle follow
its Poincaré map, s_{k+1} = P(s_k); near the cycle d_k = s_k − s_{k−1} ≈
ρ d_{k−1}, ρ the largest Floquet multiplier (≈ 0.69 at the paper's point, so
the old run spends ~30 cycles on the approach). At an up-crossing the state
*jumps* to the limit of the geometric series the last sections show:

* from three sections (Aitken): when d_k ∥ d_{k−1} (cosine ≥
  ``AITKEN_MIN_COS``) and 0 < ρ = d_k·d_{k−1}/|d_{k−1}|² ≤ ``RHO_MAX``,
  s∞ = s_k + ρ/(1 − ρ) d_k;
* from four (minimal polynomial extrapolation with two multipliers): d_k ≈
  c₁ d_{k−1} + c₂ d_{k−2} fitted to within ``MPE_MAX_RESIDUAL`` |d_k|, both
  roots of λ² − c₁λ − c₂ real with modulus ≤ ``RHO_MAX``, the dominant one
  positive; s∞ = (s_k − c₁ s_{k−1} − c₂ s_{k−2})/(1 − c₁ − c₂).

The step is cut at the crossing and ends on s∞ (sections all have y(1) = 0,
and so has their affine combination s∞). The energy integrals are never
extrapolated, and the saturation test only compares cycles wholly after the
last jump (:mod:`.cycles`), so a jump may delay the stop but never cause it.
A period-m cycle (alternating d_k), a complex multiplier (rotating d_k), a
quasi-periodic or chaotic run and a run still growing (ρ > 1) fail the tests
and never jump. At most ``MAX_JUMPS`` jumps per run, none once successive
sections agree to the saturation tolerance, none while a pair's switch is
closed or scheduled (the loop checks).

Accelerator state ``acc``: the sections since the last jump and the jumps
made; ring ``sec`` of the last NSEC sections (rows k mod NSEC, then one row
of their times), shape (NSEC + 1, max(base, 1)), both allocated by the loop.
"""

from __future__ import annotations

import math
from typing import Any

from piezoflag._jit import jit
from piezoflag.integrate._compiled.cycles import CS_JUMP_ROW, CYC_T
from piezoflag.integrate._compiled.hermite import hermite

__all__ = [
    "ACC_JUMPS",
    "ACC_LEN",
    "ACC_NSEC",
    "AITKEN_MIN_COS",
    "MAX_JUMPS",
    "MPE_MAX_RESIDUAL",
    "NSEC",
    "RHO_MAX",
    "extrapolation_weights",
    "section_jump",
]

#: Largest multiplier extrapolated (ρ/(1 − ρ) ≤ 19: a wrong ρ near 1 would
#: throw the state far off).
RHO_MAX = 0.95
#: Two successive differences must be this parallel for Aitken's one-term law.
AITKEN_MIN_COS = 0.995
#: Jumps allowed per run.
MAX_JUMPS = 6
ACC_NSEC, ACC_JUMPS = range(2)
ACC_LEN = 2
#: Sections kept (the ring ``sec`` has NSEC rows of states, then their times).
NSEC = 4
#: The two-term fit must leave at most this fraction of |d_k|, and its
#: normal matrix be at least this far from singular to fit two multipliers.
MPE_MAX_RESIDUAL = 0.1
MPE_MIN_DET = 1e-6


@jit
def _aitken_weight(sec: Any, k: int) -> tuple[float, float]:  # pragma: no cover
    """(ρ, 0) of d_k ≈ ρ d_{k−1} from sections k−2 … k when the two
    differences are parallel (cosine ≥ AITKEN_MIN_COS) and 0 < ρ ≤ RHO_MAX;
    else (0, 0)."""
    s2 = sec[k % NSEC]
    s1 = sec[(k - 1) % NSEC]
    s0 = sec[(k - 2) % NSEC]
    d11 = 0.0
    d10 = 0.0
    d00 = 0.0
    for i in range(s2.size):
        a = s2[i] - s1[i]
        b = s1[i] - s0[i]
        d11 += a * a
        d10 += a * b
        d00 += b * b
    if d00 <= 0.0 or d11 <= 0.0:
        return 0.0, 0.0
    rho = d10 / d00
    if d10 < AITKEN_MIN_COS * math.sqrt(d11 * d00) or not (0.0 < rho <= RHO_MAX):
        return 0.0, 0.0
    return rho, 0.0


@jit
def _mpe_weights(sec: Any, k: int) -> tuple[float, float]:  # pragma: no cover
    """(c₁, c₂) of d_k ≈ c₁ d_{k−1} + c₂ d_{k−2} from sections k−3 … k, or
    (0, 0) when the approach is not a convergent geometric one."""
    s3 = sec[k % NSEC]
    s2 = sec[(k - 1) % NSEC]
    s1 = sec[(k - 2) % NSEC]
    s0 = sec[(k - 3) % NSEC]
    a11 = 0.0
    a12 = 0.0
    a22 = 0.0
    b1 = 0.0
    b2 = 0.0
    r2 = 0.0
    for i in range(s3.size):
        d2 = s3[i] - s2[i]
        d1 = s2[i] - s1[i]
        d0 = s1[i] - s0[i]
        a11 += d1 * d1
        a12 += d1 * d0
        a22 += d0 * d0
        b1 += d1 * d2
        b2 += d0 * d2
        r2 += d2 * d2
    det = a11 * a22 - a12 * a12
    if a11 <= 0.0 or a22 <= 0.0 or r2 <= 0.0:
        return 0.0, 0.0
    if det <= MPE_MIN_DET * a11 * a22:
        # d_{k−1} ∥ d_{k−2}: one multiplier, ρ = (d_k·d_{k−1})/|d_{k−1}|²
        c1 = b1 / a11
        c2 = 0.0
    else:
        c1 = (b1 * a22 - b2 * a12) / det
        c2 = (a11 * b2 - a12 * b1) / det
    # residual of the fit: the sections must follow the two-term recurrence
    res = r2 - 2.0 * (c1 * b1 + c2 * b2) + c1 * c1 * a11 + 2 * c1 * c2 * a12
    res += c2 * c2 * a22
    if res > MPE_MAX_RESIDUAL**2 * r2:
        return 0.0, 0.0
    # roots of λ² − c₁λ − c₂: both inside |λ| ≤ RHO_MAX, the dominant one
    # real and positive (an alternating or rotating approach is left alone)
    disc = c1 * c1 + 4.0 * c2
    if disc >= 0.0:
        sq = math.sqrt(disc)
        l1 = 0.5 * (c1 + sq)
        l2 = 0.5 * (c1 - sq)
        big = l1 if abs(l1) >= abs(l2) else l2
        if not (0.0 < big <= RHO_MAX) or max(abs(l1), abs(l2)) > RHO_MAX:
            return 0.0, 0.0
    else:
        return 0.0, 0.0
    return c1, c2


@jit
def extrapolation_weights(
    sec: Any, k: int
) -> tuple[float, float]:  # pragma: no cover - compiled
    """(c₁, c₂) of the jump from sections k−3 … k (ring ``sec``), or (0, 0) for
    no jump; the NumPy path (:mod:`piezoflag.integrate.scipy_backend`) calls
    it too."""
    if k >= NSEC - 1:
        return _mpe_weights(sec, k)
    return _aitken_weight(sec, k)


@jit
def section_jump(
    t: float,
    h: float,
    sp: Any,
    cyc: Any,
    n_cyc: int,
    cs: Any,
    acc: Any,
    sec: Any,
    opts: Any,
    tip: Any,
) -> float:  # pragma: no cover - compiled
    """Record the section of the up-crossing just tabled (row n_cyc − 1, inside
    the step (t, t + h]) and jump if the sections allow it: then the step is
    cut at the crossing, ``sp.xn`` set to the extrapolated state there, and
    the cut step's length returned (the caller re-evaluates the right-hand
    side); −1.0 without a jump. ``tip`` = φ_k(1), shape (N,)."""
    x, xn, k1, k1n = sp.x, sp.xn, sp.k1, sp.k1n
    nd = sec.shape[1]
    tu: float = cyc[n_cyc - 1, CYC_T] - t
    k = int(acc[ACC_NSEC])
    r = k % NSEC
    for i in range(nd):
        val, _dd = hermite(h, x[i], k1[i], xn[i], k1n[i], tu)
        sec[r, i] = val
    sec[NSEC, r] = t + tu
    acc[ACC_NSEC] = k + 1
    if k < 1:
        return -1.0
    rel = 0.0
    nrm = 0.0
    for i in range(nd):
        dd = sec[r, i] - sec[(k - 1) % NSEC, i]
        rel += dd * dd
        nrm += sec[r, i] * sec[r, i]
    if rel <= (opts.sat_tol * opts.sat_tol) * nrm:
        return -1.0  # converged already: the stop rule will see it
    if k < 2 or acc[ACC_JUMPS] >= MAX_JUMPS:
        return -1.0
    c1, c2 = extrapolation_weights(sec, k)
    if c1 == 0.0 and c2 == 0.0:
        return -1.0
    acc[ACC_JUMPS] += 1.0
    # the step is cut at the section and ends on the extrapolated state
    # s∞ = (s_k − c₁ s_{k−1} − c₂ s_{k−2})/(1 − c₁ − c₂)
    den = 1.0 - c1 - c2
    for i in range(nd):
        s_inf = sec[r, i] - c1 * sec[(k - 1) % NSEC, i] - c2 * sec[(k - 2) % NSEC, i]
        xn[i] = s_inf / den
    # s∞ is itself a section: the first of the next series (P(s∞) follows)
    for i in range(nd):
        sec[0, i] = xn[i]
    sec[NSEC, 0] = t + tu
    # every section has y(1) = 0 and s∞ is an affine combination of them, so
    # y(1) of s∞ is 0 to round-off: nudge it to +0 so that the next step does
    # not see the same up-crossing again
    nm = tip.size
    y1 = 0.0
    tt = 0.0
    for i in range(nm):
        y1 += tip[i] * xn[i]
        tt += tip[i] * tip[i]
    if y1 <= 0.0:
        lift = (abs(y1) + 1e-15 * math.sqrt(tt)) / tt
        for i in range(nm):
            xn[i] += 2.0 * lift * tip[i]
    for i in range(nd, x.size):  # the energy integrals, interpolated to the cut
        val, _dd = hermite(h, x[i], k1[i], xn[i], k1n[i], tu)
        xn[i] = val
    acc[ACC_NSEC] = 1.0
    cs[CS_JUMP_ROW] = n_cyc - 1
    return tu
