"""SI devices (case/device.py), issue #15 item 10: a device whose groups lie
outside the model's ranges is refused when it is built, so ``convert`` and
``run --device`` accept and refuse the same devices; SI inputs are stored as
plain floats."""

from __future__ import annotations

import json

import numpy as np
import pytest

from piezoflag import TABLE2, Device


def _si(d: Device) -> dict:
    return {k: getattr(d, k) for k in Device.__dataclass_fields__}


@pytest.mark.parametrize(
    ("change", "needles"),
    [
        (
            {"bending_rigidity": 5.3e-9},
            ["group u_star must be in (0, 200]", "bending_rigidity=5.3e-09"],
        ),
        ({"chi": 3.6e-3}, ["group alpha must be in [0, 10]", "chi=0.0036"]),
        (
            {"conductance": 1e-14},
            ["group beta must be in (0, 1e+06]", "conductance=1e-14"],
        ),
        ({"width": 0.3}, ["group h_star must be in (0, 2]", "width=0.3"]),
        ({"rho_fluid": 1e3}, ["group m_star must be in [0, 100]", "rho_fluid=1000"]),
        ({"inductance": 5e4}, ["group gamma must be in [1, 100000]", "inductance"]),
        ({"q_i": 1e5}, ["group q_i must be in (0, 10000]", "q_i=100000"]),
    ],
)
def test_groups_out_of_range_are_refused(change, needles) -> None:
    with pytest.raises(ValueError) as e:
        Device(**{**_si(TABLE2), **change})
    msg = str(e.value)
    for n in needles:
        assert n in msg
    assert "check the SI values and their units" in msg


def test_gamma_at_the_end_of_its_range_round_trips() -> None:
    """Γ = 1 computed back from L_e = inductance_for(1) is 1 - 1 ulp; that is
    the end of the range, not outside it."""
    d = Device(**{**_si(TABLE2), "inductance": TABLE2.inductance_for(1.0)})
    assert d.pair("sshi-rlc").circuit.gamma == 1.0


def test_numpy_inputs_are_plain_floats() -> None:
    d = Device(
        **{k: np.float32(v) if v is not None else None for k, v in _si(TABLE2).items()}
    )
    assert all(type(getattr(d, k)) is float for k, v in _si(d).items() if v is not None)
    json.dumps(d.to_dict())
