"""SI units for results: :func:`to_si` converts a limit cycle with a :class:`Device`."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from piezoflag.case.device import Device

__all__ = ["to_si"]


def to_si(result: Any, device: Device) -> dict[str, float]:
    """Convert a :class:`~piezoflag.limit_cycle.LimitCycle` to SI units.

    Returns
    -------
    dict
        ``power_w``, ``power_mw``, ``switch_loss_w``, ``frequency_hz``,
        ``amplitude_m``, ``voltage_peak_v`` (max |v| of pair 0 over the
        recorded cycle), ``resistance_ohm`` and ``inductance_h`` of pair 0.
    """
    sc = device.scales()
    out = {
        "power_w": result.power * sc["power_w"],
        "power_mw": result.power * sc["power_w"] * 1e3,
        "switch_loss_w": result.switch_loss * sc["power_w"],
        "frequency_hz": result.frequency * sc["frequency_hz"],
        "amplitude_m": result.amplitude * sc["length_m"],
    }
    sysm = result.solution.system
    if sysm.n_pairs:
        v = result.solution.voltage[:, 0]
        win = result.solution.t >= result.solution.t[-1] - 2.0 / max(
            result.frequency, 1e-9
        )
        # NaN for a run with no cycle (failed, decayed or too short)
        peak = float(abs(v[win]).max()) if np.any(win) else math.nan
        out["voltage_peak_v"] = peak * sc["voltage_v"]
        c = sysm.pairs[0].circuit
        out["resistance_ohm"] = device.resistance_for(c.beta)
        if getattr(c, "gamma", None) is not None:  # a resolved inductive switch
            out["inductance_h"] = device.inductance_for(c.gamma)
    return out
