"""The Lawson (integrating-factor) RK4 step, ``SolverOptions(scheme="lawson")``
(issue #13, docs/speed.md §5): its validation, its parts (the propagator, the
linear block) and a switched run against a fine-step RK4 reference at small N."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import scipy.linalg

import piezoflag as pf
from piezoflag.integrate._compiled.lawson import _expm
from piezoflag.integrate.rk4 import linear_block
from piezoflag.integrate.timestep import (
    DT_SWITCHING,
    DT_SWITCHING_LAWSON,
    default_time_step,
)
from piezoflag.model.system import FlagSystem
from piezoflag.params.options import StepOptions
from piezoflag.sweeps.run import _LATER_SOLVER_DEFAULTS

pytestmark = pytest.mark.filterwarnings(
    "ignore::piezoflag.analysis.feedback.ResultWarning"
)


def _sshi(beta: float = 3.5) -> tuple[pf.ElectrodePair, ...]:
    return (pf.ElectrodePair(circuit=pf.SSHICircuit(alpha=0.065, beta=beta, q_i=1.9)),)


def test_bad_options(paper_flag_tiny: pf.FlagParams) -> None:
    with pytest.raises(ValueError, match="scheme"):
        pf.SolverOptions(scheme="exponential")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="backend='numba'"):
        pf.SolverOptions(scheme="lawson", backend="scipy")
    with pytest.raises(ValueError, match="scheme"):
        StepOptions(scheme="rk5")  # type: ignore[arg-type]
    # the full model's BDF2 loop has no Lawson step: refused before any work
    full = dataclasses.replace(paper_flag_tiny, model="full")
    with pytest.raises(ValueError, match="scheme must be 'rk4' for the full model"):
        pf.limit_cycle(full, (), pf.SolverOptions(scheme="lawson"))


def test_defaults_unchanged(paper_flag_tiny: pf.FlagParams) -> None:
    """The default scheme is RK4 with the 0.008 switched step, and it stays out
    of a sweep's fingerprint (stores written before it resume)."""
    assert pf.SolverOptions().scheme == "rk4"
    assert _LATER_SOLVER_DEFAULTS["scheme"] == "rk4"
    system = FlagSystem(paper_flag_tiny, _sshi())
    assert default_time_step(system) == DT_SWITCHING
    assert default_time_step(system, scheme="lawson") == DT_SWITCHING_LAWSON
    assert linear_block(system, "rk4").shape == (0, 0)


def test_propagator_is_the_matrix_exponential(paper_flag_tiny: pf.FlagParams) -> None:
    """The Taylor/squaring e^{Ah} of the Lawson step against SciPy's expm at
    the grid step, a split step and the half steps (1e-12 relative: round-off
    of ~20 products). The scheme's Python source (``py_func``: the compiled
    loop runs the same code; compiling it here would cost ~9 s)."""
    system = FlagSystem(dataclasses.replace(paper_flag_tiny, n_modes=6), _sshi())
    a = linear_block(system, "lawson")
    out, term, tmp = (np.zeros_like(a) for _ in range(3))
    for h in (0.02, 0.0137, 0.01, 0.00685):
        _expm.py_func(a, h, out, term, tmp)
        ref = scipy.linalg.expm(a * h)
        assert np.max(np.abs(out - ref)) <= 1e-12 * np.max(np.abs(ref))


def test_linear_block_is_the_rhs_linearisation(paper_flag_tiny: pf.FlagParams) -> None:
    """A is the Jacobian of the compiled right-hand side at rest on (q, q̇)
    (no pairs): N(x) = f(x) − A x is then O(|x|²) and the Lawson step takes
    the flag's linear structural dynamics exactly. Central differences at
    ε = 1e-6 (error ~ε² × the cubic terms). Measured 1.5e-6 of max |A| at
    N = 4: the basis's tables C, B against the right-hand side's sums over
    its n_q nodes; tolerance 1e-5 (the scheme is fourth order for any A, so
    this is a check of the exactness claim, not of the order)."""
    system = FlagSystem(paper_flag_tiny)
    a = linear_block(system, "lawson")
    nb = a.shape[0]
    jac = np.zeros((nb, nb))
    eps = 1e-6
    for k in range(nb):
        x = np.zeros(system.n_state)
        x[k] = eps
        fp, _ = system.compiled_rhs(x)
        fm, _ = system.compiled_rhs(-x)
        jac[:, k] = (fp[:nb] - fm[:nb]) / (2 * eps)
    assert np.max(np.abs(jac - a)) <= 1e-5 * np.max(np.abs(a))


def _last_switch_phases(lc: pf.LimitCycle) -> np.ndarray:
    """The switches of the last whole cycle as phases of its period."""
    cyc, ev = lc.solution.cycles, lc.solution.events
    t0, t1 = cyc[-2, 0], cyc[-1, 0]
    sw = ev[(ev[:, 0] > t0) & (ev[:, 0] <= t1), 0]
    return np.asarray((sw - t0) / (t1 - t0))


def test_sshi_against_a_fine_rk4_run(paper_flag_tiny: pf.FlagParams) -> None:
    """SSHI at N = 6 (docs/speed.md §5): the Lawson step at its automatic
    Δt = 0.02 against RK4 at Δt = 0.004 (the fine-step reference, 5th-order
    local error ~6e-10 of its own), the same start and stop rule. Measured:
    η within 1.9e-7, switch phases within 1.6e-8 of the period; tolerances
    1e-6 and 1e-7 (5-6× margin). The same switches: as many, at the same
    extrema (voltage before each of the same sign). RK4 at the same Δt = 0.02
    is off the switch phases by 8.7e-7: the test tells the schemes apart."""
    flag = dataclasses.replace(paper_flag_tiny, n_modes=6)
    pairs = _sshi()
    fast = {"start": "mode", "extrapolate": True}
    ref = pf.limit_cycle(flag, pairs, pf.SolverOptions(dt=0.004, **fast))
    law = pf.limit_cycle(flag, pairs, pf.SolverOptions(scheme="lawson", **fast))
    rk4 = pf.limit_cycle(flag, pairs, pf.SolverOptions(dt=0.02, **fast))
    assert law.solution.options.dt == DT_SWITCHING_LAWSON
    assert ref.periodic and law.periodic and law.period_multiplicity == 1
    assert law.efficiency == pytest.approx(ref.efficiency, rel=1e-6)
    ev_ref, ev_law = ref.solution.events, law.solution.events
    assert ev_law.shape == ev_ref.shape
    assert np.array_equal(np.sign(ev_law[:, 2]), np.sign(ev_ref[:, 2]))
    ph_ref, ph_law = _last_switch_phases(ref), _last_switch_phases(law)
    assert ph_law.shape == ph_ref.shape == (2,)
    err_law = np.max(np.abs(ph_law - ph_ref))
    assert err_law <= 1e-7
    assert np.max(np.abs(_last_switch_phases(rk4) - ph_ref)) > 10 * err_law
