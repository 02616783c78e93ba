"""Prescribed-motion circuits (circuits/prescribed.py, circuits/motion.py):
the result's time series and dict, and bad input naming the parameter."""

from __future__ import annotations

import numpy as np
import pytest

from piezoflag import (
    SampledMotion,
    SineMotion,
    SSHICircuit,
    SSHIRLCCircuit,
    StandardCircuit,
    simulate_prescribed,
)


def test_time_series_and_to_dict() -> None:
    """Time series cover one period; to_dict is JSON-serialisable."""
    import json

    m = SineMotion(theta0=1.0, omega=2.0)
    r = simulate_prescribed(SSHIRLCCircuit(alpha=1.0, beta=2.0, gamma=300.0), m)
    assert r.t[-1] - r.t[0] == pytest.approx(m.period, rel=1e-12)
    assert r.v.shape == r.t.shape == r.theta.shape == r.j.shape
    # time-averaged v^2/beta from the series (trapezoid, ~1e-4) matches the power
    assert np.trapezoid(r.v**2, r.t) / 2.0 / m.period == pytest.approx(
        r.power, rel=1e-3
    )
    d = json.loads(json.dumps(r.to_dict()))
    assert d["power"] == r.power and len(d["switches"]["times"]) == 2


def test_bad_inputs_name_the_parameter(tmp_path) -> None:
    """House style: ValueError/TypeError naming the parameter."""
    m = SineMotion(theta0=1.0, omega=1.0)
    c = StandardCircuit(alpha=1.0, beta=1.0)
    with pytest.raises(ValueError, match="theta0"):
        SineMotion(theta0=-1.0, omega=1.0)
    with pytest.raises(ValueError, match="omega"):
        SineMotion(theta0=1.0, omega=0.0)
    with pytest.raises(ValueError, match="u_star"):
        simulate_prescribed(c, m, u_star=0.0)
    with pytest.raises(ValueError, match="ell"):
        simulate_prescribed(c, m, ell=2.0)
    with pytest.raises(ValueError, match="method"):
        simulate_prescribed(c, m, method="rk4")
    with pytest.raises(TypeError, match="motion"):
        simulate_prescribed(c, "sine")
    with pytest.raises(ValueError, match="strictly increasing"):
        SampledMotion(t=np.array([0, 1, 2, 2, 3, 4, 5, 6.0]), theta=np.zeros(8))
    with pytest.raises(ValueError, match="finite"):
        SampledMotion(t=np.arange(8.0), theta=np.array([0, 1, np.nan, 0, 1, 0, 1, 0.0]))
    with pytest.raises(ValueError, match="at least"):
        SampledMotion(t=np.arange(3.0), theta=np.zeros(3))
    bad = tmp_path / "bad.csv"
    bad.write_text("time,angle\n0,0\n1,1\n")
    with pytest.raises(ValueError, match="columns 't' and 'theta'"):
        SampledMotion.from_csv(bad)
    bad.write_text("t,theta\n0,0\n1,x\n")
    with pytest.raises(ValueError, match="row 3"):
        SampledMotion.from_csv(bad)
    bad.write_text("t,theta\n" + "".join(f"{10 - k},{k}\n" for k in range(10)))
    with pytest.raises(ValueError, match="strictly increasing"):
        SampledMotion.from_csv(bad)
    short = SampledMotion(
        t=np.linspace(0, 3.0, 30), theta=np.sin(np.linspace(0, 3.0, 30))
    )
    with pytest.raises(ValueError, match="too short"):
        simulate_prescribed(SSHICircuit(alpha=1.0, beta=1.0), short)
