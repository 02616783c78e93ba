"""Time integration: :func:`simulate` → :class:`~piezoflag.integrate.solution.Solution`.

The solver (compiled RK4 kernel, or SciPy's DOP853 on the NumPy right-hand
side), the switching events and the result are kept separate, after diffrax:
the result object carries a :class:`Status` whose values are actionable
messages, and ``raise_on_failure=True`` turns failures into
:class:`~piezoflag.errors.IntegrationError`.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from numpy.typing import NDArray

from piezoflag.errors import IntegrationError
from piezoflag.integrate import kernels
from piezoflag.integrate.solution import STATUS_FROM_CODE, Solution, Status
from piezoflag.model.system import FlagSystem
from piezoflag.params.options import SolverOptions

__all__ = ["default_time_step", "simulate"]

#: Automatic steps (flow units), chosen by measured accuracy against a
#: converged reference (benchmarks/README.md): η within ~1e-5 of dt → 0.
DT_NO_SWITCH = 0.03
DT_SWITCHING = 0.008


def default_time_step(system: FlagSystem) -> float:
    """The RK4 step used when ``SolverOptions.dt`` is ``None``.

    0.03 without switching circuits, 0.008 with SSHI pairs, and never above
    0.6 × the RK4 stability limit 2.8/ω_N, with ω_N = λ_N²/(U*√(1 + 𝓜))
    the highest modal frequency (MODEL.md §5.4): at U* = 14.5 the cap is
    0.029 for N = 10 and 0.012 for N = 16.

    Examples
    --------
    >>> from piezoflag.params import FlagParams
    >>> flag = FlagParams(u_star=14.5, m_star=0.67, h_star=0.3, n_modes=8)
    >>> default_time_step(FlagSystem(flag))
    0.03
    >>> round(default_time_step(FlagSystem(flag.__class__(
    ...     u_star=14.5, m_star=0.67, h_star=0.3, n_modes=10))), 4)
    0.0294
    """
    f = system.flag
    switching = any(p.circuit.kind != "standard" for p in system.pairs)
    dt = DT_SWITCHING if switching else DT_NO_SWITCH
    lam_n = float(system.basis.lam[-1])
    omega_n = lam_n**2 / (f.u_star * np.sqrt(1.0 + f.added_mass))
    return float(min(dt, 0.6 * 2.8 / omega_n))


FloatArray = NDArray[np.float64]


def _raise_or_return(sol: Solution, raise_on_failure: bool) -> Solution:
    if raise_on_failure and sol.status not in (
        Status.SATURATED,
        Status.DECAYED,
        Status.STATIONARY,
    ):
        raise IntegrationError(sol.message)
    return sol


def simulate(
    system: FlagSystem,
    options: SolverOptions | None = None,
    x0: FloatArray | None = None,
    *,
    raise_on_failure: bool = False,
) -> Solution:
    """Integrate the coupled flag–circuit system until its cycle saturates.

    Parameters
    ----------
    system
        The flag and its electrode pairs.
    options
        Solver options; default :class:`SolverOptions()`.
    x0
        Initial state, shape (n_state,); default q₁ = ``options.perturbation``.
        Pass a previous ``Solution.x_end`` to continue from a neighbour's
        cycle (continuation).
    raise_on_failure
        Raise :class:`IntegrationError` unless the run saturated or decayed.

    Returns
    -------
    Solution

    Examples
    --------
    >>> from piezoflag.params import FlagParams
    >>> sysm = FlagSystem(FlagParams(u_star=14.5, m_star=0.67, h_star=0.3, n_modes=4))
    >>> sol = simulate(sysm, SolverOptions(t_max=5.0, t_min=1.0))
    >>> sol.status.name, round(sol.t_end, 12)
    ('T_MAX', 5.0)
    """
    opts = options if options is not None else SolverOptions()
    if not isinstance(opts, SolverOptions):
        raise TypeError(f"options must be a SolverOptions (got {type(opts).__name__}).")
    if x0 is None:
        x0 = system.initial_state(opts.perturbation)
    else:
        x0 = np.array(x0, dtype=float)
        if x0.shape != (system.n_state,):
            raise ValueError(
                f"x0 must have shape ({system.n_state},) for this system (got "
                f"x0.shape={x0.shape})."
            )
        if not np.all(np.isfinite(x0)):
            raise ValueError("x0 must be finite (got NaN or inf entries).")
        # energy integrals restart from zero; a closed switch cannot be resumed
        sl = system.slices()
        x0[sl["j"]] = 0.0
        x0[2 * system.n_modes + 2 * system.n_pairs :] = 0.0
    if opts.dt is None:
        opts = dataclasses.replace(opts, dt=default_time_step(system))
    if opts.backend == "scipy":
        from piezoflag.integrate.scipy_backend import simulate_scipy

        return _raise_or_return(simulate_scipy(system, opts, x0), raise_on_failure)
    b = system.basis
    n_steps = int(np.ceil(opts.t_max / opts.dt - 1e-9))
    n_rec = n_steps // opts.record_stride + 2
    rec = np.zeros((n_rec, system.n_state))
    rec_t = np.zeros(n_rec)
    n_acc = system.n_state - 2 * system.n_modes - 2 * system.n_pairs
    cyc = np.zeros((n_steps // 8 + 16, 3 + n_acc + system.n_pairs))
    max_events = max(16, n_steps // 4) if system.n_pairs else 1
    ev = np.zeros((max_events, 6))
    status, nr, nc, ne, t_end, x_end, period_m = kernels.integrate(
        x0,
        0.0,
        opts.dt,
        opts.t_max,
        opts.t_min,
        opts.record_stride,
        opts.saturation_tol,
        opts.saturation_cycles,
        opts.blowup_amplitude,
        *system.kernel_arrays(),
        b.tip,
        rec,
        rec_t,
        cyc,
        ev,
        max_events,
        opts.stationary_tol,
        opts.stationary_window,
    )
    sol = Solution(
        system=system,
        options=opts,
        t=rec_t[:nr].copy(),
        x=rec[:nr].copy(),
        cycles=cyc[:nc].copy(),
        events=ev[: min(ne, max_events)].copy(),
        status=STATUS_FROM_CODE[int(status)],
        t_end=float(t_end),
        x_end=np.asarray(x_end).copy(),
        period_multiplicity=int(period_m),
    )
    return _raise_or_return(sol, raise_on_failure)
