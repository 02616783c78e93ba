"""The one place where circuits are registered.

A new circuit is one new module (its parameter class with ``kind``, ``alpha``,
``beta`` and ``hybrid()``, closed form and netlist) plus one entry here; no
integrator changes.
"""

from __future__ import annotations

from piezoflag.circuits.rl_parallel import RLParallelCircuit
from piezoflag.circuits.rl_series import RLSeriesCircuit
from piezoflag.circuits.sece import SECECircuit
from piezoflag.circuits.sshi import SSHICircuit
from piezoflag.circuits.sshi_dc import SSHIDCCircuit
from piezoflag.circuits.sshi_rlc import SSHIRLCCircuit
from piezoflag.circuits.sshi_series import SSHISeriesCircuit
from piezoflag.circuits.standard import StandardCircuit
from piezoflag.circuits.standard_dc import StandardDCCircuit

__all__ = ["CIRCUIT_KINDS", "Circuit"]

Circuit = (
    StandardCircuit
    | SSHICircuit
    | SSHIRLCCircuit
    | StandardDCCircuit
    | SSHIDCCircuit
    | SSHISeriesCircuit
    | SECECircuit
    | RLParallelCircuit
    | RLSeriesCircuit
)
#: Registry name -> parameter class, for case files, the CLI and sweeps.
CIRCUIT_KINDS: dict[str, type] = {
    c.kind: c
    for c in (
        StandardCircuit,
        SSHICircuit,
        SSHIRLCCircuit,
        StandardDCCircuit,
        SSHIDCCircuit,
        SSHISeriesCircuit,
        SECECircuit,
        RLParallelCircuit,
        RLSeriesCircuit,
    )
}
