"""Circuit parameter objects and closed forms (circuits/): bad input raises
ValueError/TypeError naming the parameter; closed forms keep array shapes."""

from __future__ import annotations

import numpy as np
import pytest

from piezoflag import (
    ElectrodePair,
    SSHICircuit,
    SSHIRLCCircuit,
    StandardCircuit,
    p_sshi,
    p_standard,
    sshi_optimum,
)


def test_circuit_bad_input() -> None:
    with pytest.raises(
        ValueError, match=r"beta must be in \(0, 1e\+06\] \(got beta=-0.5\)"
    ):
        StandardCircuit(alpha=0.1, beta=-0.5)
    with pytest.raises(ValueError, match="alpha must be in"):
        StandardCircuit(alpha=-0.1, beta=1.0)
    with pytest.raises(ValueError, match="beta must be finite"):
        StandardCircuit(alpha=0.1, beta=float("nan"))
    with pytest.raises(ValueError, match="q_i must be in"):
        SSHICircuit(alpha=0.1, beta=1.0, q_i=0.0)
    with pytest.raises(ValueError, match="inversion must be in"):
        SSHICircuit(alpha=0.1, beta=1.0, inversion=1.0)
    with pytest.raises(ValueError, match="trigger must be one of"):
        SSHICircuit(alpha=0.1, beta=1.0, trigger="current")
    with pytest.raises(ValueError, match="gamma must be in"):
        SSHIRLCCircuit(alpha=0.1, beta=1.0, gamma=0.5)
    with pytest.raises(ValueError, match="switch_delay must be in"):
        SSHICircuit(alpha=0.1, beta=1.0, switch_delay=-1.0)


def test_electrode_bad_input() -> None:
    c = StandardCircuit(alpha=0.1, beta=1.0)
    with pytest.raises(
        ValueError, match=r"s_plus must be in \[0, 1\] \(got s_plus=1.2\)"
    ):
        ElectrodePair(s_minus=0.0, s_plus=1.2, circuit=c)
    with pytest.raises(ValueError, match="0 <= s_minus < s_plus <= 1"):
        ElectrodePair(s_minus=0.6, s_plus=0.4, circuit=c)
    with pytest.raises(ValueError, match="overlap"):
        ElectrodePair(segments=((0.0, 0.5, 1.0), (0.4, 0.8, -1.0)), circuit=c)
    with pytest.raises(ValueError, match="sign"):
        ElectrodePair(segments=((0.0, 0.5, 2.0),), circuit=c)
    with pytest.raises(TypeError, match="circuit must be"):
        ElectrodePair(circuit="standard")  # type: ignore[arg-type]


def test_vectorised_and_bad_input() -> None:
    """Array input keeps its shape; bad x or gamma raise ValueError naming it."""
    x = np.array([[0.5, 1.0], [2.0, 4.0]])
    assert p_sshi(x, 0.3).shape == (2, 2)
    with pytest.raises(ValueError, match="x must"):
        p_standard(-1.0)
    with pytest.raises(ValueError, match="x must"):
        p_sshi(np.array([1.0, np.nan]), 0.3)
    with pytest.raises(ValueError, match="gamma"):
        p_sshi(1.0, 1.5)
    with pytest.raises(ValueError, match="gamma"):
        sshi_optimum(1.0)
