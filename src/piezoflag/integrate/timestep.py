"""The automatic time step of the RK4 backend (docs/model.md §6.2)."""

from __future__ import annotations

import numpy as np

from piezoflag.model.system import FlagSystem

__all__ = ["DT_NO_SWITCH", "DT_SWITCHING", "default_time_step"]

#: Automatic steps (flow units), chosen by measured accuracy against a
#: converged reference (benchmarks/README.md): η within ~1e-5 of dt → 0.
DT_NO_SWITCH = 0.03
DT_SWITCHING = 0.008


def default_time_step(system: FlagSystem) -> float:
    """The RK4 step used when ``SolverOptions.dt`` is ``None``.

    0.03 without switching circuits, 0.008 with SSHI pairs, and never above
    0.6 × the RK4 stability limit 2.8/ω_N, with ω_N = λ_N²/(U*√(1 + 𝓜))
    the highest modal frequency (docs/model.md §6.2): at U* = 14.5 the cap is
    0.029 for N = 10 and 0.011 for N = 16.

    Examples
    --------
    >>> from piezoflag import FlagParams
    >>> flag = FlagParams(u_star=14.5, m_star=0.67, h_star=0.3, n_modes=8)
    >>> default_time_step(FlagSystem(flag))
    0.03
    >>> round(default_time_step(FlagSystem(flag.__class__(
    ...     u_star=14.5, m_star=0.67, h_star=0.3, n_modes=10))), 4)
    0.0294
    """
    f = system.flag
    switching = system.is_switched
    dt = DT_SWITCHING if switching else DT_NO_SWITCH
    lam_n = float(system.basis.lam[-1])
    omega_n = lam_n**2 / (f.u_star * np.sqrt(1.0 + f.added_mass))
    return float(min(dt, 0.6 * 2.8 / omega_n))
