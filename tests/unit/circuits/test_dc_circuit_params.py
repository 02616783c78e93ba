"""The DC circuits (circuits/standard_dc.py, sshi_dc.py, sshi_series.py,
sece.py, bridge.py): parameter checks, describe(), the automaton's shapes and
guards, the series transfer's algebra and the netlists' text
(docs/circuits.md §1–§4, §6)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from piezoflag.circuits.bridge import (
    BLOCKED,
    CONDUCT_MINUS,
    CONDUCT_PLUS,
    DIODE_CARDS,
    diode_card,
    diode_forward_drop,
)
from piezoflag.circuits.hybrid import GUARD_CROSS, GUARD_TRIGGER
from piezoflag.circuits.sece import SECECircuit
from piezoflag.circuits.sshi_dc import SSHIDCCircuit
from piezoflag.circuits.sshi_series import SSHISeriesCircuit, series_transfer
from piezoflag.circuits.standard_dc import StandardDCCircuit

BRIDGED = (StandardDCCircuit, SSHIDCCircuit, SSHISeriesCircuit)
ALL = (*BRIDGED, SECECircuit)


def _make(cls, **kw):
    base = {"alpha": 1.0} if cls is SECECircuit else {"alpha": 1.0, "beta": 2.0}
    return cls(**{**base, **kw})


@pytest.mark.parametrize("cls", BRIDGED, ids=lambda c: c.kind)
@pytest.mark.parametrize(
    ("kw", "name", "shown"),
    [
        ({"c_store": 0.5}, "c_store", "c_store=0.5"),
        ({"c_store": 1e9}, "c_store", "c_store=1000000000.0"),
        ({"diode_drop": -1.0}, "diode_drop", "diode_drop=-1.0"),
        ({"beta": -0.5}, "beta", "beta=-0.5"),
    ],
)
def test_bridge_parameter_messages(cls, kw, name: str, shown: str) -> None:
    """One line naming the parameter, its value and the range."""
    with pytest.raises(ValueError) as err:
        _make(cls, **kw)
    msg = str(err.value)
    assert "\n" not in msg
    assert msg.startswith(f"{name} must")
    assert shown in msg
    assert "[" in msg or "(" in msg


@pytest.mark.parametrize("cls", (SSHIDCCircuit, SSHISeriesCircuit))
@pytest.mark.parametrize(
    ("kw", "shown"),
    [({"q_i": 0.0}, "q_i=0.0"), ({"inversion": 1.0}, "inversion=1.0")],
)
def test_switch_parameter_messages(cls, kw, shown: str) -> None:
    with pytest.raises(ValueError, match=re_escape(shown)):
        _make(cls, **kw)


def re_escape(s: str) -> str:
    import re

    return re.escape(s)


@pytest.mark.parametrize("eff", [0, 0.0, 1.5, -0.1])
def test_sece_efficiency_message(eff: float) -> None:
    with pytest.raises(ValueError) as err:
        SECECircuit(alpha=1.0, efficiency=eff)
    msg = str(err.value)
    assert msg.startswith("efficiency must be in (0, 1]")
    assert f"efficiency={eff!r}" in msg
    assert "\n" not in msg


@pytest.mark.parametrize("cls", ALL, ids=lambda c: c.kind)
def test_describe_is_json_ready(cls) -> None:
    d = _make(cls).describe()
    assert json.loads(json.dumps(d)) == d
    if cls is not SECECircuit:
        assert {"c_store", "diode_drop"} <= set(d)


def test_bridge_automaton_shapes_and_guards() -> None:
    """(1.1)–(1.3): three modes; two crossing guards in, two out; the
    storage as j with energy diag(ℓ, cℓ)."""
    c = StandardDCCircuit(alpha=0.5, beta=2.0, c_store=50.0, diode_drop=0.1)
    h = c.hybrid(u_star=2.0, ell=0.5)
    assert h.modes == ("blocked", "conduct+", "conduct-")
    assert h.storage and h.switch is None
    assert np.shape(h.flow) == (3, 2, 4)
    assert all(tr.guard == GUARD_CROSS for tr in h.transitions)
    pairs = {(tr.source, tr.target) for tr in h.transitions}
    assert pairs == {
        (BLOCKED, CONDUCT_PLUS),
        (CONDUCT_PLUS, BLOCKED),
        (BLOCKED, CONDUCT_MINUS),
        (CONDUCT_MINUS, BLOCKED),
    }
    np.testing.assert_allclose(h.energy, np.diag([0.5, 25.0]))
    k = 0.5 / (2.0 * 0.5)
    assert h.flow[BLOCKED, 0, 2] == -k
    # start of conduction: v − V_s − 2V_d crossing zero; reset onto the clamp
    start = next(tr for tr in h.transitions if tr.target == CONDUCT_PLUS)
    np.testing.assert_allclose(start.signal, [1.0, -1.0, 0.0, -0.2])
    np.testing.assert_allclose(start.reset @ [9.0, 1.0, 1.0], [1.2, 1.0])


def test_sshi_dc_inversions_from_every_mode() -> None:
    h = SSHIDCCircuit(alpha=1.0, beta=4.0, inversion=0.5).hybrid(u_star=1.0, ell=1.0)
    inv = [tr for tr in h.transitions if tr.guard == GUARD_TRIGGER]
    assert sorted(tr.source for tr in inv) == [0, 1, 2]
    assert all(tr.target == BLOCKED for tr in inv)
    lost, _ = inv[0].energies(2.0, 1.0)
    assert lost == pytest.approx(0.5 * (1 - 0.25) * 4.0)
    assert h.switch is not None and h.storage


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_series_transfer_conserves_charge(sign: float) -> None:
    """(3.1): ℓ Δv = −σ c ℓ ΔV_s (the loop's charge), dq = (1+γ)u c/(1+c)."""
    g, c, vd = 0.4, 20.0, 0.05
    r = series_transfer(g, c, vd, sign)
    v, vs = 3.0 * sign, 1.0
    vn, vsn = r @ np.array([v, vs, 1.0])
    dq = (1 + g) * (abs(v) - vs - 2 * vd) * c / (1 + c)
    assert vsn - vs == pytest.approx(dq / c)
    assert v - vn == pytest.approx(sign * dq)
    h = SSHISeriesCircuit(alpha=1.0, beta=1.0, inversion=g, c_store=c).hybrid(
        u_star=1.0, ell=1.0
    )
    assert h.modes == ("open",)
    assert len(h.transitions) == 2
    assert all(tr.guard == GUARD_TRIGGER for tr in h.transitions)
    lost, _ = h.transitions[0].energies(3.0, 1.0)
    assert lost > 0.0


def test_sece_automaton() -> None:
    h = SECECircuit(alpha=1.0, efficiency=0.8).hybrid(u_star=1.0, ell=0.5)
    (tr,) = h.transitions
    lost, harv = tr.energies(2.0, 0.0)
    assert harv == pytest.approx(0.8 * 0.5 * 0.5 * 4.0)
    assert lost == pytest.approx(0.2 * 0.5 * 0.5 * 4.0)


@pytest.mark.parametrize("cls", ALL, ids=lambda c: c.kind)
def test_netlist_text(cls) -> None:
    kw = {} if cls is SECECircuit else {"diode": "realistic"}
    text = _make(cls).netlist(omega=1.0, theta0=1.0, **kw)
    assert text.endswith(".end\n")
    assert ".meas tran" in text and ".ic" in text and "uic" in text
    if kw:
        assert DIODE_CARDS["realistic"] in text
    if cls is not StandardDCCircuit:
        assert "PULSE(" in text and "swmod" in text


@pytest.mark.parametrize("cls", ALL[1:], ids=lambda c: c.kind)
def test_netlist_rejects_voltage_trigger(cls) -> None:
    with pytest.raises(ValueError, match="trigger='voltage'"):
        _make(cls, trigger="voltage").netlist(omega=1.0, theta0=1.0)


def test_diode_cards() -> None:
    assert diode_card("D(IS=1e-12 N=1)") == "D(IS=1e-12 N=1)"
    with pytest.raises(ValueError, match="diode="):
        diode_card("zener")
    # N V_T ln(1 + I/IS): the ideal card drops ~5e-5 at 1 A
    assert diode_forward_drop("ideal", 1.0) < 1e-4
    assert diode_forward_drop("realistic", 1e-3) == pytest.approx(
        1.752 * 0.025865 * math.log1p(1e-3 / 2.52e-9), rel=1e-4
    )


@pytest.mark.parametrize("cls", ALL, ids=lambda c: c.kind)
def test_netlist_argument_messages(cls) -> None:
    c = _make(cls)
    with pytest.raises(ValueError, match=r"n_periods must be an integer >= \d"):
        c.netlist(omega=1.0, theta0=1.0, n_periods=1)
    if cls is not StandardDCCircuit:
        with pytest.raises(ValueError, match="gamma=-1"):
            c.netlist(omega=1.0, theta0=1.0, gamma=-1.0)
    if cls is not SECECircuit:
        with pytest.raises(ValueError, match="storage_v0=-1"):
            c.netlist(omega=1.0, theta0=1.0, storage_v0=-1.0)
