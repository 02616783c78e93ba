"""simulate() (integrate/simulate.py): input checks on x0 and options, the
restart of a given x0, the automatic step, raise_on_failure."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from piezoflag.circuits.electrode import ElectrodePair
from piezoflag.circuits.sshi_rlc import SSHIRLCCircuit
from piezoflag.errors import IntegrationError
from piezoflag.integrate.simulate import simulate
from piezoflag.integrate.solution import Status
from piezoflag.integrate.timestep import default_time_step
from piezoflag.model.system import FlagSystem
from piezoflag.params.options import SolverOptions

SHORT = SolverOptions(dt=0.01, t_max=0.5, t_min=0.5)


@pytest.fixture(scope="module")
def rlc_system(paper_flag_tiny) -> FlagSystem:
    pair = ElectrodePair(circuit=SSHIRLCCircuit(alpha=0.065, beta=3.0, gamma=40.0))
    return FlagSystem(paper_flag_tiny, (pair,))


@pytest.mark.parametrize("shape", [(13,), (15,), (1, 14), (0,)])
def test_x0_wrong_shape(rlc_system, shape) -> None:
    with pytest.raises(
        ValueError, match=rf"x0 must have shape \(14,\) for this system .*{shape}"
    ):
        simulate(rlc_system, SHORT, np.zeros(shape))


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_x0_not_finite(rlc_system, bad: float) -> None:
    x0 = rlc_system.initial_state()
    x0[3] = bad
    with pytest.raises(ValueError, match="x0 must be finite"):
        simulate(rlc_system, SHORT, x0)


def test_options_type(rlc_system) -> None:
    with pytest.raises(
        TypeError, match=r"options must be a SolverOptions \(got dict\)"
    ):
        simulate(rlc_system, {"dt": 0.01})  # type: ignore[arg-type]


def test_x0_restarts_j_and_energies(rlc_system) -> None:
    """A given x0 keeps q, q̇, v; j and the energy integrals restart at 0; the
    caller's array is not modified."""
    rng = np.random.default_rng(0)
    x0 = 0.01 * rng.standard_normal(rlc_system.n_state)
    keep = x0.copy()
    sol = simulate(rlc_system, SHORT, x0)
    np.testing.assert_array_equal(x0, keep)
    np.testing.assert_array_equal(sol.x[0], rlc_system.layout.restart(x0))
    assert sol.x[0, rlc_system.layout.j0] == 0.0
    assert not np.any(sol.x[0, rlc_system.layout.base :])


def test_default_x0_is_the_perturbation(rlc_system) -> None:
    sol = simulate(rlc_system, dataclasses.replace(SHORT, perturbation=0.02))
    np.testing.assert_array_equal(sol.x[0], rlc_system.initial_state(0.02))


def test_automatic_step(rlc_system) -> None:
    """dt=None resolves to default_time_step; the Solution records it."""
    sol = simulate(rlc_system, SolverOptions(t_max=0.4, t_min=0.4))
    dt = default_time_step(rlc_system)
    assert dt == 0.008
    assert sol.options.dt == dt
    np.testing.assert_allclose(np.diff(sol.t), dt, rtol=0, atol=1e-12)


def test_raise_on_failure_blow_up(make_paper_flag) -> None:
    """U* = 50 is far above the flutter threshold: the flag leaves the model's
    range within a few flow units."""
    sysm = FlagSystem(make_paper_flag(n_modes=4, u_star=50.0))
    opts = SolverOptions(dt=0.01, t_max=60.0, t_min=1.0)
    sol = simulate(sysm, opts)
    assert sol.status is Status.BLEW_UP and sol.t_end < 60.0
    with pytest.raises(IntegrationError, match="blew up") as exc:
        simulate(sysm, opts, raise_on_failure=True)
    assert str(exc.value) == Status.BLEW_UP.value


def test_raise_on_failure_t_max(rlc_system) -> None:
    """Not saturated at t_max is a failure too."""
    with pytest.raises(IntegrationError, match="t_max was reached"):
        simulate(rlc_system, SHORT, raise_on_failure=True)


def test_decay_is_not_a_failure(make_paper_flag) -> None:
    """Below the threshold the perturbation decays: DECAYED, no exception."""
    sysm = FlagSystem(make_paper_flag(n_modes=4, u_star=8.0))
    sol = simulate(
        sysm,
        SolverOptions(dt=0.01, t_max=400.0, t_min=1.0),
        sysm.initial_state(0.05),
        raise_on_failure=True,
    )
    assert sol.status is Status.DECAYED and sol.t_end < 400.0
