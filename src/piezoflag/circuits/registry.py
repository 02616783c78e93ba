"""The one place where circuits are registered."""

from __future__ import annotations

from piezoflag.circuits.sshi import SSHICircuit
from piezoflag.circuits.sshi_rlc import SSHIRLCCircuit
from piezoflag.circuits.standard import StandardCircuit

__all__ = ["CIRCUIT_KINDS", "Circuit"]

Circuit = StandardCircuit | SSHICircuit | SSHIRLCCircuit
CIRCUIT_KINDS: dict[str, type] = {
    "standard": StandardCircuit,
    "sshi": SSHICircuit,
    "sshi-rlc": SSHIRLCCircuit,
}
