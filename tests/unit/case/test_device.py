"""The dimensional device (case/device.py): SI round trips and bad input."""

from __future__ import annotations

import pytest

from piezoflag import TABLE2, Device


def test_si_round_trip() -> None:
    """R = βL/(U∞C) and L_e = (L/(U∞Γ))²/C invert the groups."""
    d = TABLE2
    assert d.resistance_for(d.beta) == pytest.approx(1 / d.conductance, rel=1e-12)
    assert d.inductance_for(d.gamma_lc) == pytest.approx(d.inductance, rel=1e-12)
    flag = d.flag_params()
    assert flag.dimensional is not None and flag.dimensional["u_inf"] == 12.7


def test_device_bad_input() -> None:
    with pytest.raises(ValueError, match="exactly one of conductance"):
        Device(**{**_si(TABLE2), "resistance": 1e6})
    with pytest.raises(ValueError, match=r"mu must be in \(0, inf\)"):
        Device(**{**_si(TABLE2), "mu": -1.0})


def _si(d: Device) -> dict:
    return {k: getattr(d, k) for k in Device.__dataclass_fields__}
