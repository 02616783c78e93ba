"""The plain NumPy/SciPy path (``backend="scipy"``) and the compiled RHS.

The compiled right-hand side :func:`piezoflag.model.rhs.deriv` and the NumPy
reference :meth:`FlagSystem.rhs` implement the same equations (MODEL.md §5.3,
§5.5); they must agree to round-off (tolerance 1e-10 relative to the largest
component, i.e. far above the ~1e-15 of double-precision reassociation and far
below any modelling difference). The SciPy integration path must return the
same :class:`Solution` layout as the kernel.
"""

from __future__ import annotations

import numpy as np
import pytest

from piezoflag.circuits.electrode import ElectrodePair
from piezoflag.circuits.sshi import SSHICircuit
from piezoflag.circuits.sshi_rlc import SSHIRLCCircuit
from piezoflag.circuits.standard import StandardCircuit
from piezoflag.integrate.simulate import simulate
from piezoflag.integrate.solution import Solution, Status
from piezoflag.model.system import FlagSystem
from piezoflag.params.options import SolverOptions

RHS_TOL = 1e-10


def _pairs(config: str) -> tuple[ElectrodePair, ...]:
    if config == "standard":
        return (ElectrodePair(circuit=StandardCircuit(alpha=0.3, beta=0.9)),)
    if config == "sshi":
        return (ElectrodePair(circuit=SSHICircuit(alpha=0.3, beta=3.0)),)
    if config == "rlc":
        return (ElectrodePair(circuit=SSHIRLCCircuit(alpha=0.3, beta=3.0)),)
    if config == "two":
        return (
            ElectrodePair(
                s_minus=0.0, s_plus=0.45, circuit=SSHICircuit(alpha=0.3, beta=2.0)
            ),
            ElectrodePair(
                s_minus=0.45, s_plus=1.0, circuit=SSHIRLCCircuit(alpha=0.2, beta=1.0)
            ),
        )
    if config == "segments":
        return (
            ElectrodePair(
                segments=((0.1, 0.4, 1.0), (0.6, 0.9, -1.0)),
                circuit=StandardCircuit(alpha=0.5, beta=0.5),
            ),
        )
    return ()


@pytest.mark.parametrize(
    "config", ["none", "standard", "sshi", "rlc", "two", "segments"]
)
@pytest.mark.parametrize(
    ("nonlinear", "coupling"), [(True, "cubic"), (True, "linear"), (False, "linear")]
)
def test_compiled_rhs_matches_numpy(
    make_paper_flag, config: str, nonlinear: bool, coupling: str
) -> None:
    """The compiled deriv == FlagSystem.rhs on random states, in every circuit mode."""
    rng = np.random.default_rng(0)
    flag = make_paper_flag(n_modes=6, nonlinear=nonlinear, coupling=coupling)
    sysm = FlagSystem(flag, _pairs(config))
    last_mode = [len(c.modes) - 1 for c in sysm.circuits]
    for scale in (0.05, 0.3):
        for _ in range(3):
            x = scale * rng.standard_normal(sysm.n_state)
            for mode in ([0] * sysm.n_pairs, last_mode):
                ref = sysm.rhs(0.0, x, mode)
                got, aux = sysm.compiled_rhs(x, mode)
                err = np.max(np.abs(got - ref)) / np.max(np.abs(ref))
                assert err < RHS_TOL, (config, scale, mode, err)
                if sysm.n_pairs:
                    el = sysm.electrode_terms(
                        x[: flag.n_modes], x[flag.n_modes : 2 * flag.n_modes]
                    )
                    npair = sysm.n_pairs
                    np.testing.assert_allclose(aux[:npair], el["g"], rtol=0, atol=1e-12)
                    np.testing.assert_allclose(
                        aux[2 * npair : 3 * npair], el["dtheta"], rtol=0, atol=1e-12
                    )


def _short(backend: str, **kw: object) -> SolverOptions:
    return SolverOptions(backend=backend, t_max=12.0, t_min=12.0, dt=0.01, **kw)  # type: ignore[arg-type]


@pytest.mark.parametrize("config", ["standard", "sshi", "rlc", "two"])
def test_scipy_solution_layout_matches_kernel(paper_flag_tiny, config: str) -> None:
    """Same grid, same columns of cycles and events, same status on a short run."""
    sysm = FlagSystem(paper_flag_tiny, _pairs(config))
    a = simulate(sysm, _short("numba"))
    b = simulate(sysm, _short("scipy", record_stride=3))
    c = simulate(sysm, _short("numba", record_stride=3))
    assert isinstance(b, Solution)
    assert b.status is a.status is Status.T_MAX
    np.testing.assert_allclose(b.t, c.t, rtol=0, atol=1e-12)
    assert b.x.shape == c.x.shape == (c.t.size, sysm.n_state)
    assert b.cycles.shape[1] == a.cycles.shape[1]
    assert b.events.shape[1] == a.events.shape[1] == 6
    assert b.events.shape[0] == a.events.shape[0]
    assert b.t_end == pytest.approx(a.t_end)
    assert b.x_end.shape == (sysm.n_state,)
    np.testing.assert_allclose(b.x_end, a.x_end, rtol=0, atol=1e-6)


def test_scipy_detects_decay(make_paper_flag) -> None:
    """Below the flutter threshold the perturbation decays (both backends)."""
    sysm = FlagSystem(make_paper_flag(u_star=6.0, n_modes=4))
    opts = {"t_max": 400.0, "t_min": 10.0, "dt": 0.02}
    a = simulate(sysm, SolverOptions(**opts))
    b = simulate(sysm, SolverOptions(backend="scipy", rtol=1e-7, **opts))
    assert a.status is Status.DECAYED
    assert b.status is Status.DECAYED
    # the same cycle triggers the decay test (the kernel stops at the end of its
    # step, SciPy at the up-crossing itself)
    assert len(b.cycles) == len(a.cycles)


def test_scipy_detects_blow_up(paper_flag_tiny) -> None:
    """A tiny blow-up threshold is crossed by the growing oscillation."""
    sysm = FlagSystem(paper_flag_tiny)
    kw = {"t_max": 200.0, "blowup_amplitude": 0.05, "dt": 0.01}
    a = simulate(sysm, SolverOptions(**kw))
    b = simulate(sysm, SolverOptions(backend="scipy", **kw))
    assert a.status is b.status is Status.BLEW_UP
    assert b.t_end == pytest.approx(a.t_end, abs=0.02)
