"""The circuit registry (circuits/registry.py) and the CircuitParams protocol
(circuits/base.py): every registered class offers the whole circuit interface,
and an electrode pair takes any object with kind, alpha, beta and hybrid().
"""

from __future__ import annotations

import json
import typing
from dataclasses import dataclass

import numpy as np
import pytest

from piezoflag.circuits.base import CircuitParams
from piezoflag.circuits.electrode import ElectrodePair
from piezoflag.circuits.hybrid import HybridCircuit
from piezoflag.circuits.registry import CIRCUIT_KINDS, Circuit
from piezoflag.circuits.sshi import SSHICircuit
from piezoflag.circuits.sshi_rlc import SSHIRLCCircuit
from piezoflag.circuits.standard import StandardCircuit
from piezoflag.model.system import FlagSystem
from piezoflag.params.flag import FlagParams

INTERFACE = (
    "kind",
    "alpha",
    "beta",
    "hybrid",
    "closed_form",
    "netlist",
    "describe",
    "normalised_power",
    "optimal_x",
)


def test_registry_names_and_union() -> None:
    assert list(CIRCUIT_KINDS) == [
        "standard",
        "sshi",
        "sshi-rlc",
        "standard-dc",
        "sshi-dc",
        "sshi-series",
        "sece",
        "rl-parallel",
        "rl-series",
    ]
    assert CIRCUIT_KINDS["standard"] is StandardCircuit
    assert CIRCUIT_KINDS["sshi"] is SSHICircuit
    assert CIRCUIT_KINDS["sshi-rlc"] is SSHIRLCCircuit
    assert set(typing.get_args(Circuit)) == set(CIRCUIT_KINDS.values())


def _freq_kw(c) -> dict:
    """The resonant loads' weak-coupling power depends on ω as well as on x
    (docs/resonant.md §3): they take ``omega=``."""
    return {"omega": 1.3} if c.kind.startswith("rl-") else {}


@pytest.mark.parametrize("kind", sorted(CIRCUIT_KINDS))
def test_registered_class_has_the_interface(kind: str) -> None:
    cls = CIRCUIT_KINDS[kind]
    assert cls.kind == kind
    c = cls(alpha=0.065, beta=2.0)
    for name in INTERFACE:
        assert hasattr(c, name), (kind, name)
    for name in INTERFACE[3:]:
        assert callable(getattr(c, name)), (kind, name)
    assert isinstance(c, CircuitParams)
    assert (c.alpha, c.beta) == (0.065, 2.0)
    assert isinstance(c.alpha, float) and isinstance(c.beta, float)


@pytest.mark.parametrize("kind", sorted(CIRCUIT_KINDS))
def test_registered_class_behaviour(kind: str) -> None:
    """hybrid() names its kind; describe() is JSON-ready; optimal_x maximises
    normalised_power; closed_form and netlist produce a power and a deck."""
    c = CIRCUIT_KINDS[kind](alpha=0.065, beta=2.0)
    h = c.hybrid(u_star=14.5, ell=0.5)
    assert isinstance(h, HybridCircuit)
    assert h.kind == kind and h.ell == 0.5
    assert h.coupling == pytest.approx(0.065 / 14.5, rel=1e-15)
    d = c.describe()
    assert isinstance(d, dict) and json.loads(json.dumps(d)) == d
    kw = _freq_kw(c)
    x0 = c.optimal_x(**kw)
    assert x0 > 0
    p0 = c.normalised_power(x0, **kw)
    for x in (0.9 * x0, 1.1 * x0, 0.5 * x0, 2.0 * x0):
        if kind == "sece":  # SECE's power is the same at every load
            assert c.normalised_power(x) == pytest.approx(p0, rel=1e-15)
        else:
            assert c.normalised_power(x, **kw) < p0
    xs = np.array([0.5, 1.0, 2.0])
    assert np.shape(c.normalised_power(xs, **kw)) == (3,)
    p = c.closed_form(omega=1.0, theta0=0.2, u_star=14.5, ell=1.0)
    assert p is not None and p > 0
    deck = c.netlist(omega=1.0, theta0=0.2)
    assert isinstance(deck, str) and ".tran" in deck and deck.endswith(".end\n")


@dataclass(frozen=True, kw_only=True)
class DuckCircuit:
    """A circuit known only by its interface: kind, alpha, beta, hybrid()."""

    alpha: float = 0.1
    beta: float = 1.0
    kind = "duck"

    def hybrid(self, *, u_star: float, ell: float) -> HybridCircuit:
        return StandardCircuit(alpha=self.alpha, beta=self.beta).hybrid(
            u_star=u_star, ell=ell
        )


@dataclass(frozen=True)
class NoHybrid:
    kind: str = "nohybrid"
    alpha: float = 0.1
    beta: float = 1.0


def test_pair_accepts_a_duck_typed_circuit() -> None:
    c = DuckCircuit()
    assert isinstance(c, CircuitParams)
    pair = ElectrodePair(s_minus=0.25, s_plus=0.75, circuit=c)
    assert pair.circuit is c and pair.length == 0.5
    sysm = FlagSystem(
        FlagParams(u_star=14.5, m_star=0.67, h_star=0.3, n_modes=3), (pair,)
    )
    assert sysm.n_state == 2 * 3 + 4 + 2
    assert sysm.circuits[0].ell == 0.5


@pytest.mark.parametrize(
    ("bad", "tname"),
    [
        (NoHybrid(), "NoHybrid"),
        (object(), "object"),
        ("standard", "str"),
        (None, "NoneType"),
    ],
)
def test_pair_rejects_other_objects(bad, tname: str) -> None:
    with pytest.raises(TypeError) as exc:
        ElectrodePair(circuit=bad)
    msg = str(exc.value)
    assert "\n" not in msg
    assert msg.startswith("circuit must be a circuit's parameters")
    assert "StandardCircuit, SSHICircuit, SSHIRLCCircuit" in msg
    assert "kind, alpha, beta and hybrid(u_star=, ell=)" in msg
    assert msg.endswith(f"(got {tname}).")
