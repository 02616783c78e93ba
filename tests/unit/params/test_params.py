"""Parameter objects of params/: FlagParams and SolverOptions validation
(every bad-input class), immutability and replace."""

from __future__ import annotations

import dataclasses

import pytest

from piezoflag import FlagParams, SolverOptions

GOOD = {"u_star": 14.5, "m_star": 0.67, "h_star": 0.3}


@pytest.mark.parametrize(
    ("kwargs", "pattern"),
    [
        ({"u_star": -1.0}, r"u_star must be in \(0, 200\] \(got u_star=-1.0\)"),
        ({"m_star": -0.1}, r"m_star must be in \[0, 100\]"),
        ({"h_star": 0.0}, r"h_star must be in \(0, 2\]"),
        ({"c_d": float("nan")}, r"c_d must be finite \(got c_d=nan\)"),
        ({"n_modes": 0}, r"n_modes must be in \[1, 20\] \(got n_modes=0\)"),
        ({"coupling": "quadratic"}, r"coupling must be one of 'cubic', 'linear'"),
    ],
)
def test_flag_bad_input(kwargs, pattern) -> None:
    with pytest.raises(ValueError, match=pattern):
        FlagParams(**{**GOOD, **kwargs})


def test_flag_wrong_types() -> None:
    with pytest.raises(TypeError, match="u_star must be a real number"):
        FlagParams(**{**GOOD, "u_star": "14.5"})
    with pytest.raises(TypeError, match="n_modes must be an integer"):
        FlagParams(**{**GOOD, "n_modes": 8.0})
    with pytest.raises(TypeError, match="nonlinear must be True or False"):
        FlagParams(**{**GOOD, "nonlinear": 1})
    with pytest.raises(TypeError):
        FlagParams(14.5, 0.67, 0.3)  # keyword-only


def test_solver_bad_input() -> None:
    with pytest.raises(ValueError, match="dt must be in"):
        SolverOptions(dt=0.0)
    with pytest.raises(ValueError, match="backend must be one of"):
        SolverOptions(backend="cuda")


def test_frozen_and_replace() -> None:
    f = FlagParams(**GOOD)
    with pytest.raises(dataclasses.FrozenInstanceError):
        f.u_star = 3.0  # type: ignore[misc]
    assert dataclasses.replace(f, u_star=10.0).u_star == 10.0
