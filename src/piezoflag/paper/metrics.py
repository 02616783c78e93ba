"""Per-run metrics of the figures: the final-cycle window, high-frequency content
and a summary record of a limit cycle; and the time-series metrics of the claims
(:mod:`piezoflag.paper.claims`): the high-frequency power after the switches
(C4) and the weak-coupling SSHI gain of a measured waveform (C1)."""

from __future__ import annotations

import math
from typing import cast

import numpy as np
from numpy.typing import NDArray

from piezoflag.analysis.limit_cycle import LimitCycle

__all__ = [
    "extremum_onsets",
    "harmonic_amplitudes",
    "hf_power",
    "last_cycles_window",
    "post_switch_hf_ratio",
    "prescribed_power",
    "prescribed_sshi_gain",
    "spectral_fraction",
    "summarize",
    "switch_onsets",
]

FloatArray = NDArray[np.float64]


def last_cycles_window(
    lc: LimitCycle, n_cycles: int | None = None
) -> tuple[np.ndarray, int]:
    """Boolean mask of the samples in the last whole cycles, and their number."""
    sol = lc.solution
    cyc = sol.cycles
    k = n_cycles if n_cycles is not None else sol.options.averaged_cycles
    k = min(k, len(cyc) - 2)
    if k < 1:
        return np.zeros(sol.t.shape, bool), 0
    return (sol.t >= cyc[-1 - k, 0]) & (sol.t <= cyc[-1, 0]), k


def spectral_fraction(
    lc: LimitCycle, *, signal: str = "theta", above: float = 3.0
) -> float:
    """Fraction of the signal's energy above ``above`` × the flapping frequency.

    The signal (``"theta"`` = θ(L, t) or ``"theta_dot"`` = θ̇(L, t)) is taken
    over whole final cycles, so the harmonics n f fall on FFT bins; the
    fraction Σ_{f > above·f₀}|X|² / Σ_{f > 0}|X|² excludes the harmonic at
    exactly ``above`` f₀ (for 3: from the 4th harmonic up). Used for claim C4
    (high-frequency content near the switches).

    Returns
    -------
    float
        In [0, 1]; NaN if fewer than one whole cycle was recorded.
    """
    win, k = last_cycles_window(lc)
    if k < 1:
        return math.nan
    sig = lc.solution.tip_angle if signal == "theta" else lc.solution.tip_angle_rate
    x = sig[win] - np.mean(sig[win])
    spec = np.abs(np.fft.rfft(x)) ** 2
    idx = np.arange(spec.size)
    total = spec[1:].sum()
    return float(spec[idx > above * k + 0.5].sum() / total) if total > 0 else math.nan


def summarize(lc: LimitCycle) -> dict[str, float]:
    """Scalar metrics and flags of one run (floats; flags as 0/1)."""
    return {
        "amplitude": lc.amplitude,
        "frequency": lc.frequency,
        "efficiency": lc.efficiency,
        "power": lc.power,
        "switch_loss": lc.switch_loss,
        "power_fluid": lc.power_fluid,
        "tip_slope_max": lc.tip_slope_max,
        "hf_theta": spectral_fraction(lc, signal="theta"),
        "hf_theta_dot": spectral_fraction(lc, signal="theta_dot"),
        "valid": float(lc.valid and not lc.blew_up and lc.fluttering),
        "saturated": float(lc.saturated),
        "blew_up": float(lc.blew_up),
    }


# ---------------------------------------------------------------------------
# Time-series metrics of the figure datasets (claims C1 and C4)
# ---------------------------------------------------------------------------


def _one_period(t: FloatArray, x: FloatArray) -> tuple[FloatArray, float]:
    """The samples of whole cycles without the closing one, and the record length.

    The figure series are sampled uniformly from one cycle start to a later one,
    both ends included (:func:`piezoflag.paper.figures._series`), so the last
    sample repeats the first phase and is dropped for the periodic FFT.
    """
    t, x = np.asarray(t, dtype=float), np.asarray(x, dtype=float)
    if t.ndim != 1 or t.shape != x.shape or t.size < 9:
        raise ValueError(
            "t and the signal must be 1-D arrays of the same length >= 9 (got "
            f"t.shape={t.shape}, signal shape {x.shape})."
        )
    span = float(t[-1] - t[0])
    if not span > 0.0 or np.any(np.diff(t) <= 0.0):
        raise ValueError("t must be strictly increasing (a uniform sample grid).")
    return x[:-1], span


def hf_power(
    t: FloatArray, x: FloatArray, *, n_cycles: int, above: float = 3.0
) -> FloatArray:
    """Instantaneous power of the part of ``x`` above ``above`` × the frequency.

    The signal is high-passed by FFT over its whole cycles (harmonics n f with
    n > ``above``; with ``above = 3`` from the 4th harmonic up, as in
    :func:`spectral_fraction`) and its power is the squared envelope
    |a(t)|²/2 of the analytic signal, so that a window shorter than one period
    of the high-frequency part is not biased by that part's own phase (hp² would
    swing between 0 and twice its mean within each half period).

    Parameters
    ----------
    t, x
        Uniform samples over ``n_cycles`` whole cycles, both ends included,
        shape (n,).
    n_cycles
        Cycles in the record.
    above
        Cut-off in units of the flapping frequency.

    Returns
    -------
    ndarray, shape (n - 1,)
        The power at ``t[:-1]``; its mean is the high-passed signal's mean square.

    Examples
    --------
    >>> tt = np.linspace(0.0, 2.0, 401)
    >>> p = hf_power(tt, np.sin(2 * np.pi * tt) + 0.1 * np.sin(10 * np.pi * tt),
    ...     n_cycles=2)
    >>> round(float(p.mean()), 6), round(float(p.std()), 6)
    (0.005, 0.0)
    """
    y, _ = _one_period(t, x)
    n = y.size
    spec = np.fft.fft(y - y.mean())
    k = np.abs(np.fft.fftfreq(n, 1.0 / n))
    # analytic signal of the band n f > above f: positive frequencies doubled
    keep = (k > above * n_cycles + 0.5) & (np.arange(n) < (n + 1) // 2)
    a = np.fft.ifft(np.where(keep, 2.0 * spec, 0.0))
    power: FloatArray = 0.5 * np.abs(a) ** 2
    return power


def switch_onsets(v: FloatArray, *, jump: float = 0.25) -> NDArray[np.intp]:
    """Sample indices where the voltage starts a jump (an SSHI inversion).

    An inversion moves v by (1 + γ)|v| within the LC half period π/Γ (a few
    samples of a figure series), while between switches v changes by
    ``|dv/dt| dt`` ≪ its range per sample: a step larger than ``jump`` × the
    range of v marks a switch; consecutive such steps are one switch, dated by
    its first sample.

    Returns
    -------
    ndarray of int
        Increasing indices into ``v`` (empty for a load without switches).

    Examples
    --------
    >>> v = np.r_[np.linspace(0.0, 1.0, 10), np.linspace(-0.4, 0.6, 10)]
    >>> switch_onsets(v).tolist()
    [9]
    """
    v = np.asarray(v, dtype=float)
    rng = float(np.ptp(v)) if v.size else 0.0
    found: NDArray[np.intp] | list[int] = (
        np.flatnonzero(np.abs(np.diff(v)) > jump * rng) if rng > 0 else []
    )
    big = np.asarray(found, dtype=np.intp)
    if big.size == 0:
        return big
    return big[np.r_[True, np.diff(big) > 1]]


def extremum_onsets(x_dot: FloatArray) -> NDArray[np.intp]:
    """Sample indices where ``x_dot`` changes sign (the extrema of x).

    The phase at which an SSHI load on θ(L) would switch: the control of
    :func:`post_switch_hf_ratio` for a load without switches.

    Examples
    --------
    >>> extremum_onsets(np.cos(np.linspace(0.0, 4 * np.pi, 40))).tolist()
    [4, 14, 24, 34]
    """
    s = np.sign(np.asarray(x_dot, dtype=float))
    return np.flatnonzero(s[1:] * s[:-1] < 0).astype(np.intp)


def post_switch_hf_ratio(
    t: FloatArray,
    x: FloatArray,
    onsets: NDArray[np.intp],
    *,
    n_cycles: int,
    window: float = 0.05,
    above: float = 3.0,
) -> float:
    """High-frequency power density after the switches over that elsewhere.

    Mean of :func:`hf_power` in the windows [t_s, t_s + ``window`` T) after
    each onset t_s (T the flapping period) divided by its mean over the rest
    of the record: 1 for high-frequency content spread evenly over the cycle,
    large when it is concentrated just after the switches ([SSHI16] §3.2:
    "high-frequency components ... near the switching event").

    Parameters
    ----------
    t, x
        Uniform samples over ``n_cycles`` whole cycles, both ends included.
    onsets
        Sample indices of the switches (:func:`switch_onsets`), or of the
        extrema of θ(L) for a control run (:func:`extremum_onsets`).
    n_cycles
        Cycles in the record.
    window
        Window length after each onset, in flapping periods.
    above
        High-pass cut-off in units of the flapping frequency.

    Returns
    -------
    float
        The ratio; NaN without onsets or if the windows cover the record.

    Examples
    --------
    >>> tt = np.linspace(0.0, 2.0, 801)
    >>> burst = np.exp(-((tt % 0.5) / 0.02)) * np.sin(80 * np.pi * tt)
    >>> x = np.sin(2 * np.pi * tt) + 0.01 * burst
    >>> r = post_switch_hf_ratio(tt, x, np.arange(0, 800, 100), n_cycles=2)
    >>> bool(r > 10)
    True
    """
    p = hf_power(t, x, n_cycles=n_cycles, above=above)
    onsets = np.asarray(onsets, dtype=np.intp)
    onsets = onsets[(onsets >= 0) & (onsets < p.size)]
    if onsets.size == 0:
        return math.nan
    dt = float(t[1] - t[0])
    period = float(t[-1] - t[0]) / n_cycles
    w = max(1, round(window * period / dt))
    inside = np.zeros(p.size, dtype=bool)
    for s in onsets:
        inside[(s + np.arange(w)) % p.size] = True  # periodic record
    if inside.all():
        return math.nan
    rest = float(p[~inside].mean())
    return float(p[inside].mean() / rest) if rest > 0 else math.inf


def _cycle_harmonics(
    t: FloatArray,
    x: FloatArray,
    n_cycles: int,
    harmonics: tuple[int, ...] | None = None,
) -> tuple[NDArray[np.complex128], float]:
    """Complex harmonics a_h of one flapping cycle, x ≈ mean + 2 Re Σ a_h e^{ihωt}.

    Only the harmonics of the flapping frequency are kept (bins h·``n_cycles``
    of the record's FFT): this averages the cycles and drops the record's tiny
    non-periodic part (~1e-5 rad in the figure series), which would otherwise
    put spurious extrema where θ̇ ≈ 0. ``harmonics`` keeps only those orders.

    Returns
    -------
    coef : ndarray of complex, shape (h_max + 1,)
        a_h, with a_0 = 0 (the mean is dropped) and no Nyquist bin.
    omega : float
        Flapping angular frequency ω = 2π ``n_cycles``/(t[-1] − t[0]).
    """
    if isinstance(n_cycles, bool) or not isinstance(n_cycles, int) or n_cycles < 1:
        raise ValueError(f"n_cycles must be an integer >= 1 (got {n_cycles!r}).")
    y, span = _one_period(t, x)
    spec = np.fft.rfft(y) / y.size
    h_max = (y.size // 2 - 1) // n_cycles
    coef = np.zeros(h_max + 1, dtype=complex)
    coef[1:] = spec[n_cycles * np.arange(1, h_max + 1)]
    if harmonics is not None:
        keep = np.zeros(coef.size, dtype=bool)
        keep[[h for h in harmonics if 0 < h <= h_max]] = True
        coef = np.where(keep, coef, 0.0)
    return coef, 2.0 * math.pi * n_cycles / span


def harmonic_amplitudes(
    t: FloatArray, x: FloatArray, *, n_cycles: int, orders: tuple[int, ...] = (1, 3)
) -> list[float]:
    """Amplitudes |X_h| of the harmonics h f of a record of whole cycles.

    x(t) ≈ mean + Σ_h |X_h| cos(h ω t + φ_h); for a sine of amplitude a,
    |X_1| = a.

    Examples
    --------
    >>> tt = np.linspace(0.0, 3.0, 301)
    >>> x = 0.8 * np.sin(2 * np.pi * tt) + 0.1 * np.sin(6 * np.pi * tt)
    >>> [round(a, 6) for a in harmonic_amplitudes(tt, x, n_cycles=3)]
    [0.8, 0.1]
    """
    coef, _ = _cycle_harmonics(t, x, n_cycles)
    return [float(2.0 * abs(coef[h])) if h < coef.size else 0.0 for h in orders]


def _load_response(
    coef: NDArray[np.complex128], omega: float, beta: float
) -> NDArray[np.complex128]:
    """Harmonics V_h of the periodic RC response to θ(t) = 2 Re Σ a_h e^{ihωt}.

    v' = −v/β − θ' (the coupling α/(U*ℓ) set to 1: only power ratios are
    used), so V_h = −ihω a_h/(ihω + 1/β) (docs/model.md §5.5).
    """
    w = cast(NDArray[np.complex128], 1j * omega * np.arange(coef.size))
    return -w * coef / (w + 1.0 / beta)


def _extrema_times(coef: NDArray[np.complex128], omega: float) -> FloatArray:
    """Times in [0, 2π/ω) of the extrema of θ(t) = 2 Re Σ_{h≥1} a_h e^{ihωt}.

    Sign changes of θ̇ on a grid 16× finer than the harmonics, refined by
    Brent's method on the series itself: the switching instant biases the SSHI
    power at first order (docs/model.md §5.5.6), so it is located exactly.
    """
    from scipy.optimize import brentq

    h = np.arange(coef.size)
    dcoef = 1j * h * omega * coef
    n = max(64, 16 * coef.size)
    step = 2.0 * math.pi / omega / n
    d = n * np.fft.irfft(dcoef, n=n)  # θ̇ on the fine grid

    def theta_dot(tt: float) -> float:
        return float(2.0 * np.real(np.sum(dcoef * np.exp(1j * h * omega * tt))))

    idx = np.flatnonzero(np.sign(d) * np.sign(np.roll(d, -1)) < 0)
    return np.array(
        [brentq(theta_dot, i * step, (i + 1) * step, xtol=1e-13) for i in idx]
    )


def _sshi_power(
    coef: NDArray[np.complex128],
    omega: float,
    ts: FloatArray,
    inversion: float,
    beta: float,
) -> float:
    """Periodic power ⟨v²⟩/β of the SSHI load (inversions v → −γv at ``ts``).

    Between switches v = v_p + c_j e^{−(t−t_j)/β}, with v_p the standard load's
    periodic response; the c_j follow from the jumps
    c_{j+1} + γ E_j c_j = −(1 + γ) v_p(t_{j+1}), E_j = e^{−τ_j/β}, and
    ∫v² over the period is summed in closed form (Parseval for v_p², exact
    exponential integrals for the rest). ``inversion = −1`` gives the standard
    load (no jump, c = 0).
    """
    vm = _load_response(coef, omega, beta)
    h = np.arange(coef.size)
    period = 2.0 * math.pi / omega
    tau = np.diff(np.r_[ts, ts[0] + period])
    e = np.exp(-tau / beta)
    ph = np.exp(1j * omega * np.outer(ts, h))  # (J, H)
    vp = 2.0 * np.real(ph @ vm)  # v_p(t_j)
    nsw = ts.size
    mat = np.eye(nsw)
    for j in range(nsw):
        mat[(j + 1) % nsw, j] += inversion * e[j]
    # c[j]: coefficient on the segment that starts at t_j
    c = np.linalg.solve(mat, -(1.0 + inversion) * vp)
    lam = 1j * omega * h - 1.0 / beta
    # ∫_{t_j}^{t_j+τ_j} v_p(t) e^{−(t−t_j)/β} dt, harmonic by harmonic
    cross = 2.0 * np.real((ph * (np.exp(np.outer(tau, lam)) - 1.0)) @ (vm / lam))
    total = period * 2.0 * float(np.sum(np.abs(vm) ** 2))
    total += float(np.sum(2.0 * c * cross + c**2 * 0.5 * beta * (1.0 - e**2)))
    return total / (beta * period)


def _prepare(
    t: FloatArray,
    theta: FloatArray,
    n_cycles: int,
    harmonics: tuple[int, ...] | None,
) -> tuple[NDArray[np.complex128], float, FloatArray]:
    """Cycle harmonics, ω and the switch times (two per cycle) of a waveform."""
    coef, omega = _cycle_harmonics(t, theta, n_cycles, harmonics)
    ts = _extrema_times(coef, omega)
    if ts.size != 2:
        raise ValueError(
            f"theta has {ts.size} extrema per cycle; the SSHI load needs exactly "
            "two (one switch at each extremum)."
        )
    return coef, omega, ts


def prescribed_power(
    t: FloatArray,
    theta: FloatArray,
    beta: float,
    *,
    n_cycles: int,
    inversion: float | None = None,
    harmonics: tuple[int, ...] | None = None,
) -> float:
    """Periodic power of a load driven by a prescribed periodic θ(t).

    The exact periodic response of v' = −v/β − θ' (unit coupling: multiply
    by (α/(U*ℓ))² for the dimensionless power of docs/model.md (5.1)), with
    ideal inversions v → −γ v at the extrema of θ for SSHI.

    Parameters
    ----------
    t, theta
        Uniform samples of θ over ``n_cycles`` whole cycles, both ends
        included, shape (n,).
    beta
        Load β > 0.
    n_cycles
        Cycles in the record.
    inversion
        γ of the SSHI load; ``None`` for the standard (resistive) load.
    harmonics
        Keep only these harmonics of the flapping frequency; default all.

    Returns
    -------
    float
        ⟨v²⟩/β.

    Raises
    ------
    ValueError
        For SSHI, if θ does not have exactly two extrema per cycle.

    Examples
    --------
    >>> tt = np.linspace(0.0, 2.0, 401)  # θ = sin(2πt): ω = 2π, x = βω = 1
    >>> p = prescribed_power(tt, np.sin(2 * np.pi * tt), 1 / (2 * np.pi), n_cycles=2)
    >>> round(p / (2 * np.pi), 6)  # θ₀² ω p_standard(1) = ω/4
    0.25
    """
    if inversion is None:
        coef, omega = _cycle_harmonics(t, theta, n_cycles, harmonics)
        ts, inversion = np.array([0.0]), -1.0  # no jump: the switch times are moot
    else:
        coef, omega, ts = _prepare(t, theta, n_cycles, harmonics)
    return _sshi_power(coef, omega, ts, float(inversion), float(beta))


def prescribed_sshi_gain(
    t: FloatArray,
    theta: FloatArray,
    inversion: float,
    *,
    n_cycles: int,
    harmonics: tuple[int, ...] | None = None,
    x_bounds: tuple[float, float] = (0.05, 50.0),
) -> float:
    """Max-over-load SSHI/standard power ratio under a prescribed periodic θ(t).

    The weak-coupling (prescribed-motion) gain of docs/model.md §5.5 for a
    measured waveform instead of a sine: both loads are solved for their exact
    periodic response (:func:`prescribed_power`) and each power is maximised
    over the load by a bounded Brent search on ln(βω). For a sine it is
    :func:`piezoflag.circuits.sshi.sshi_max_power_ratio` (1.917 at Q_i = 1.9).

    Parameters
    ----------
    t, theta
        Uniform samples of θ(L, t) over ``n_cycles`` whole cycles, both ends
        included, shape (n,).
    inversion
        Inversion coefficient γ in (−1, 1) (v → −γ v at each switch).
    n_cycles
        Cycles in the record.
    harmonics
        Keep only these harmonics of the flapping frequency (e.g. ``(1, 3)``);
        default: all.
    x_bounds
        Search range of x = βω.

    Returns
    -------
    float
        η_max(SSHI)/η_max(standard) at equal motion.

    Raises
    ------
    ValueError
        If the waveform does not have exactly two extrema per cycle (the SSHI
        switching law would not switch twice per period).

    Examples
    --------
    >>> tt = np.linspace(0.0, 2.0, 401)
    >>> g = math.exp(-math.pi / 3.8)
    >>> round(prescribed_sshi_gain(tt, np.sin(2 * np.pi * tt), g, n_cycles=2), 6)
    1.917109
    """
    from scipy.optimize import minimize_scalar

    coef, omega, ts = _prepare(t, theta, n_cycles, harmonics)
    lo, hi = (math.log(x / omega) for x in x_bounds)

    def best(inv: float) -> float:
        r = minimize_scalar(
            lambda u: -_sshi_power(coef, omega, ts, inv, math.exp(u)),
            bounds=(lo, hi),
            method="bounded",
            options={"xatol": 1e-7},
        )
        return -float(r.fun)

    return best(inversion) / best(-1.0)
