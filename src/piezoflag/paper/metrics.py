"""Per-run metrics of the figures: the final-cycle window, high-frequency content
and a summary record of a limit cycle."""

from __future__ import annotations

import math

import numpy as np

from piezoflag.analysis.limit_cycle import LimitCycle

__all__ = ["last_cycles_window", "spectral_fraction", "summarize"]


def last_cycles_window(
    lc: LimitCycle, n_cycles: int | None = None
) -> tuple[np.ndarray, int]:
    """Boolean mask of the samples in the last whole cycles, and their number."""
    sol = lc.solution
    cyc = sol.cycles
    k = n_cycles if n_cycles is not None else sol.options.average_cycles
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
