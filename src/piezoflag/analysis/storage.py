"""Settling the slow storage of rectified circuits in a coupled run
(docs/circuits.md §5).

The storage capacitor of a DC circuit relaxes with the time constant
≈ c_store β, hundreds to thousands of flow time units: a plain run from
V_s = 0 would need T ≈ 3000 or more, and its cycle-to-cycle changes are so
small that a slow drift could pass for saturation (CIRCUITS.md §1.4). The run
therefore reaches the periodic state deliberately: once the flapping has
settled, the block means m₁, m₂, m₃ of each storage voltage over three equal
windows form a geometric sequence (the drift is a decaying exponential), and
Aitken's Δ² gives its limit m* = m₃ − (m₃ − m₂)²/((m₃ − m₂) − (m₂ − m₁)). The
run continues from its end state with V_s = m*, until the saturation test
(amplitude *and* harvested power repeating, CycleOptions.saturation_tol)
passes.
"""

from __future__ import annotations

import dataclasses
import math
from typing import TYPE_CHECKING

import numpy as np

from piezoflag.integrate.simulate import simulate
from piezoflag.integrate.solution import Solution, Status
from piezoflag.model.system import FlagSystem
from piezoflag.params.options import SolverOptions

if TYPE_CHECKING:
    from piezoflag.model.full.system import ExactFlagSystem

__all__ = ["MAX_CORRECTIONS", "settle_storage", "storage_indices"]

#: Extrapolations tried before giving up (each is followed by a shorter run).
MAX_CORRECTIONS = 6


def storage_indices(system: FlagSystem | ExactFlagSystem) -> list[int]:
    """State indices of the storage voltages (circuits with ``storage``)."""
    lay = system.layout
    return [lay.j0 + p for p, c in enumerate(system.circuits) if c.storage]


def _extrapolate(sol: Solution, idx: list[int]) -> np.ndarray | None:
    """Aitken's limit of each storage voltage from three block means over the
    last 60 % of the record; ``None`` if the record is too short or the means
    do not contract."""
    t, x = np.asarray(sol.t), np.asarray(sol.x)
    keep = t >= t[0] + 0.4 * (t[-1] - t[0])
    if np.count_nonzero(keep) < 30:
        return None
    blocks = np.array_split(x[keep][:, idx], 3)
    m1, m2, m3 = (b.mean(axis=0) for b in blocks)
    d1, d2 = m2 - m1, m3 - m2
    out = m3.copy()
    for k in range(len(idx)):
        den = d2[k] - d1[k]
        if den != 0.0 and abs(d2[k]) < abs(d1[k]):
            out[k] = m3[k] - d2[k] ** 2 / den
    if not np.all(np.isfinite(out)):
        return None
    return np.asarray(out)


def settle_storage(
    system: FlagSystem | ExactFlagSystem,
    options: SolverOptions | None,
    sol: Solution,
    max_steps: int | None = None,
) -> tuple[Solution, int]:
    """Continue a run that stopped at t_max with its storage still drifting.

    Parameters
    ----------
    system
        The flag and its pairs.
    options
        The run's options; each continued run lasts at most their ``t_max``,
        and at most 80 flapping periods once one is known.
    sol
        The first run.
    max_steps
        Cap on the steps of each continued run.

    Returns
    -------
    (Solution, int)
        The last run (its times count from its own start) and the number of
        extrapolations made.
    """
    idx = storage_indices(system)
    if not idx:
        return sol, 0
    opts = options if options is not None else SolverOptions()
    n = 0
    while sol.status is Status.T_MAX and n < MAX_CORRECTIONS:
        vs = _extrapolate(sol, idx)
        if vs is None:
            break
        cyc = np.asarray(sol.cycles)
        leg = opts.t_max
        if cyc.shape[0] >= 3:
            period = float(np.median(np.diff(cyc[-10:, 0])))
            if math.isfinite(period) and period > 0.0:
                leg = min(opts.t_max, max(opts.t_min + 10 * period, 80 * period))
        x0 = np.array(sol.x_end, dtype=float)
        x0[idx] = vs
        sol = simulate(
            system, dataclasses.replace(opts, t_max=leg), x0, max_steps=max_steps
        )
        n += 1
    if sol.status is Status.T_MAX and n > 0:
        # the corrections leave a residual drift that decays geometrically
        # (P_e's cycle-to-cycle change falls by ~2.5 % a cycle at the paper's
        # point, from 1.2e-5 at the last leg's end): the flow itself finishes
        # the approach, in one plain leg of the run's t_max, without a jump
        x_end = np.array(sol.x_end, dtype=float)
        sol = simulate(system, opts, x_end, max_steps=max_steps)
    return sol, n
