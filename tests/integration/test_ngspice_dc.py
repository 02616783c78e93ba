"""The DC circuits under prescribed motion against ngspice, from each
circuit's own netlist (docs/circuits.md §6; CIRCUITS.md §4).

A current source −(α/U*) θ̇ into C = ℓ feeds a bridge of four SPICE diodes
onto C = c ℓ ∥ R = β/ℓ (c = 30, so the run is short); the switches are ``S``
elements pulsed at the extrema of θ with a resolved L r loop (Γ = 100 ω). The
storage starts from the simulated V_s at t = 0 and the piezo from the
periodic state, so 10 periods suffice. With the near-ideal diode card the
powers agree with :func:`~piezoflag.simulate_prescribed` at the same c to
1e-3 (measured: standard −1.0e-4, parallel SSHI 3e-6, series SSHI 7e-5;
SECE, a synchronous coil extraction, −4.7e-4).

With the realistic card (the 1N4148 junction, IS = 2.52 nA, N = 1.752) at
kΘ = 10, the power drop from the ideal card is compared with the automaton's
constant-drop model, ``diode_drop`` = the card's forward voltage at the
charge-weighted operating current (exp ⟨ln i⟩ weighted by i over the
conduction; the series SSHI's half-sine transfer at Γ: its peak × 2/e).
Measured: standard DC I_op = 7.46, V_d = 0.988, drop −31.6 % (ngspice) vs
−35.8 % (model), ratio 0.884; parallel SSHI DC −10.5 % vs −10.8 %, 0.967;
series SSHI I_op = 933, V_d = 1.207, −42.0 % vs −42.4 %, 0.988. The
exponential diode starts to conduct below its nominal drop, so the constant-
drop model overstates the loss most where the bridge conducts longest
(standard DC); accepted 0.8 … 1.1.

Without ngspice the test is skipped locally, but fails when CI is set.
"""

from __future__ import annotations

import dataclasses
import math
import re
import subprocess
from pathlib import Path

import numpy as np
import pytest

from piezoflag import SineMotion, simulate_prescribed
from piezoflag.circuits.bridge import diode_forward_drop
from piezoflag.circuits.sece import SECECircuit
from piezoflag.circuits.sshi_dc import SSHIDCCircuit
from piezoflag.circuits.sshi_series import SSHISeriesCircuit
from piezoflag.circuits.standard_dc import StandardDCCircuit

pytestmark = pytest.mark.ngspice


def _storage_at_zero(result, omega: float) -> float:
    """The simulated V_s at the instant of the window nearest t ≡ 0 (mod T)."""
    period = 2.0 * math.pi / omega
    phase = np.mod(result.t, period)
    k = int(np.argmin(np.minimum(phase, period - phase)))
    return float(result.j[k])


CIRCUITS = [
    StandardDCCircuit(alpha=1.0, beta=1.5, c_store=30.0),
    SSHIDCCircuit(alpha=1.0, beta=5.58, c_store=30.0),
    SSHISeriesCircuit(alpha=1.0, beta=0.6147, c_store=30.0),
]


@pytest.mark.parametrize("circuit", CIRCUITS, ids=lambda c: c.kind)
def test_ideal_diodes_against_simulation(tmp_path: Path, ngspice_vsq, circuit) -> None:
    """Near-ideal card (N = 1e-4: drop ≈ 5e-5), c = 30, Q_i = 1.9, Γ = 100 ω;
    1e-3 relative against the hybrid automaton at the same c_store (the
    resolved switch's ≈ π/(2Γ) delay moves the parallel SSHI DC by 1.5e-4)."""
    omega = 1.0
    ref = simulate_prescribed(circuit, SineMotion(theta0=1.0, omega=omega))
    text = circuit.netlist(
        omega=omega,
        theta0=1.0,
        n_periods=10,
        storage_v0=_storage_at_zero(ref, omega),
    )
    p_spice = ngspice_vsq(text, tmp_path) / circuit.beta
    rel = p_spice / ref.power - 1
    print(
        f"{circuit.kind}: ngspice {p_spice:.8f}, piezoflag {ref.power:.8f}, {rel:.2e}"
    )
    assert abs(rel) < 1e-3


@pytest.mark.parametrize(("u_star", "ell"), [(1.0, 1.0), (3.0, 0.4)])
def test_sece_extraction_against_simulation(
    tmp_path: Path, ngspice_exe, u_star, ell
) -> None:
    """SECE (4.1): the energy the load receives per period from the coil
    extraction (Γ = 100 ω, trap) against the ideal jump's; 1e-3 relative
    (measured −4.7e-4, the same in flag units)."""
    exe = ngspice_exe
    circ = SECECircuit(alpha=1.0)
    ref = simulate_prescribed(
        circ, SineMotion(theta0=1.0, omega=1.0), u_star=u_star, ell=ell
    )
    (tmp_path / "sece.cir").write_text(
        circ.netlist(omega=1.0, theta0=1.0, u_star=u_star, ell=ell)
    )
    out = subprocess.run(
        [exe, "-b", "sece.cir"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    match = re.search(r"eh\s*=\s*([-+0-9.eE]+)", out.stdout)
    assert match, out.stdout[-2000:]
    p_spice = float(match.group(1)) / (2.0 * math.pi)
    rel = p_spice / ref.power - 1
    print(f"sece: ngspice {p_spice:.8f}, sim {ref.power:.8f}, {rel:.2e}")
    assert abs(rel) < 1e-3


def _operating_current(circuit, result, theta0: float) -> float:
    """exp of the charge-weighted mean of ln i over the bridge's conduction."""
    if circuit.kind == "sshi-series":
        g, c = circuit.gamma_inv, circuit.c_store
        u = np.abs(result.switches.v_before).mean() - result.j.mean()
        dq = (1 + g) * u * c / (1 + c)
        # half-sine of the loop (capacitance c/(1+c), Γ = 100): peak × 2/e
        return dq * 100.0 / 2 * (1 + c) / c * math.exp(math.log(2.0) - 1.0)
    c = circuit.c_store
    on = np.abs(np.abs(result.v) - result.j) < 1e-9 * np.abs(result.j).max()
    i_b = (c * np.abs(theta0 * np.cos(result.t)) - result.j / circuit.beta) / (1 + c)
    i_b = i_b[on & (i_b > 0)]
    return float(np.exp(np.sum(i_b * np.log(i_b)) / np.sum(i_b)))


@pytest.mark.parametrize("circuit", CIRCUITS, ids=lambda c: c.kind)
def test_realistic_diodes_drop(tmp_path: Path, ngspice_vsq, circuit) -> None:
    """1N4148 junction at kΘ = 10, c = 30 (module docstring): the ngspice
    power drop over the constant-drop model's, 0.8 … 1.1."""
    g = circuit.gamma_inv if hasattr(circuit, "gamma_inv") else 0.0
    beta = {
        "standard-dc": math.pi / 2,
        "sshi-dc": math.pi / (1 - g),
        "sshi-series": math.pi * (1 - g) / (2 * (1 + g)),
    }[circuit.kind]
    circuit = dataclasses.replace(circuit, beta=beta)
    theta0 = 10.0
    motion = SineMotion(theta0=theta0, omega=1.0)
    ideal = simulate_prescribed(circuit, motion)
    v_d = diode_forward_drop("realistic", _operating_current(circuit, ideal, theta0))
    dropped = simulate_prescribed(dataclasses.replace(circuit, diode_drop=v_d), motion)
    powers = []
    for diode, ref in (("ideal", ideal), ("realistic", dropped)):
        text = circuit.netlist(
            omega=1.0,
            theta0=theta0,
            n_periods=12,
            storage_v0=_storage_at_zero(ref, 1.0),
            diode=diode,
        )
        powers.append(ngspice_vsq(text, tmp_path) / circuit.beta)
    drop_spice = powers[1] / powers[0] - 1
    drop_model = dropped.power / ideal.power - 1
    ratio = drop_spice / drop_model
    print(
        f"{circuit.kind}: V_d = {v_d:.4f}, drop ngspice {drop_spice:.4f}, "
        f"model {drop_model:.4f}, ratio {ratio:.4f}"
    )
    assert drop_spice < 0.0
    assert 0.8 < ratio < 1.1
