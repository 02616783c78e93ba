"""Parameter objects store plain Python numbers (issue #15 item 10): NumPy
scalars given by a caller (np.int64 from a grid, np.float32, np.bool_,
np.str_) are normalised in __post_init__, so to_dict() and JSON never fail."""

from __future__ import annotations

import json

import numpy as np
import pytest

from piezoflag import ElectrodePair, FlagParams, SolverOptions, StandardCircuit
from piezoflag.params.options import CycleOptions, StepOptions


def test_flag_params_normalise() -> None:
    f = FlagParams(
        u_star=np.int64(14),
        m_star=np.float32(0.5),
        h_star=0.3,
        n_modes=np.int64(4),
        nonlinear=np.bool_(True),
        coupling=np.str_("linear"),
        n_quad=np.int32(50),
    )
    kinds = {k: type(getattr(f, k)) for k in ("u_star", "m_star", "n_modes")}
    assert kinds == {"u_star": float, "m_star": float, "n_modes": int}
    assert type(f.nonlinear) is bool and type(f.coupling) is str
    assert type(f.n_quad) is int
    json.dumps({k: getattr(f, k) for k in f.__slots__ if k != "dimensional"})


def test_solver_options_normalise() -> None:
    o = SolverOptions(
        dt=np.float32(0.01),
        t_max=np.int64(50),
        saturation_cycles=np.int64(3),
        stationary_window=np.int16(10),
        backend=np.str_("scipy"),
    )
    assert type(o.dt) is float and type(o.t_max) is float
    assert type(o.saturation_cycles) is int and type(o.stationary_window) is int
    assert type(o.backend) is str
    assert type(StepOptions(record_stride=np.int64(2)).record_stride) is int
    assert type(CycleOptions(t_max=np.int64(60)).t_max) is float


def test_segments_as_an_array() -> None:
    p = ElectrodePair(
        segments=np.array([[0.0, 0.5, 1], [0.5, 1.0, -1]]),
        circuit=StandardCircuit(alpha=0.1, beta=1.0),
    )
    assert p.parts == ((0.0, 0.5, 1.0), (0.5, 1.0, -1.0))
    assert all(type(x) is float for seg in p.parts for x in seg)


@pytest.mark.parametrize("bad", [np.array([1, 2]), [1], "2"])
def test_numpy_bool_is_accepted_but_not_other_things(bad) -> None:
    with pytest.raises(TypeError, match="nonlinear must be True or False"):
        FlagParams(u_star=10, m_star=1, h_star=0.3, nonlinear=bad)


def test_int64_modes_run_to_json(fast_options) -> None:
    """The issue's case: an np.int64 n_modes broke LimitCycle.to_dict() → JSON."""
    from piezoflag import limit_cycle

    flag = FlagParams(u_star=14.5, m_star=0.67, h_star=0.3, n_modes=np.int64(2))
    pair = ElectrodePair(circuit=StandardCircuit(alpha=0.065, beta=np.float32(0.9)))
    opts = SolverOptions(dt=0.02, t_max=2.0, t_min=0.0)
    lc = limit_cycle(flag, (pair,), opts)
    json.dumps(lc.to_dict())
