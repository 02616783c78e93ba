"""Shared fixtures: small, fast configurations of the paper's flag."""

from __future__ import annotations

import pytest

from piezoflag import ElectrodePair, FlagParams, SolverOptions, StandardCircuit


@pytest.fixture
def paper_flag_small() -> FlagParams:
    """The paper's operating point with N = 6 modes (fast tests)."""
    return FlagParams(u_star=14.5, m_star=0.67, h_star=0.3, c_d=1.8, n_modes=6)


@pytest.fixture
def std_pair() -> ElectrodePair:
    """Full-length pair on the paper's standard load (α = 0.065, β = 0.9)."""
    return ElectrodePair(circuit=StandardCircuit(alpha=0.065, beta=0.9))


@pytest.fixture
def fast_options() -> SolverOptions:
    """Options for quick limit cycles in tests."""
    return SolverOptions(dt=0.01, t_max=800.0, saturation_tol=1e-6)
