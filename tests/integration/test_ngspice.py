"""Resolved SSHI switch: simulate_prescribed against an ngspice netlist.

CIRCUITS.md §4: a current source -alpha*thetadot, C = 1, R = beta and a
switch + L + r branch pulsed at the extrema of theta reproduce the Python
resolved-RLC power to ~3e-5. Here the pulse lasts half the damped period
pi/omega_d of the isolated loop (the "damped" opening of §2.4, which the spec
finds equal to the current-zero opening to its digits), r is reduced by the
switch's ron so that the loop's loss is the matched one, and the power is
`.meas tran avg v^2`/beta over the last 2 periods. Tolerance 1e-3 relative.

Without ngspice the test is skipped locally, but fails when CI is set.
"""

from __future__ import annotations

import math
import os
import re
import shutil
import subprocess

import pytest

from piezoflag.circuits.motion import SineMotion
from piezoflag.circuits.prescribed import simulate_prescribed
from piezoflag.circuits.sshi_rlc import SSHIRLCCircuit

pytestmark = pytest.mark.ngspice

RON = 1e-4


def _netlist(
    *,
    alpha: float,
    theta0: float,
    omega: float,
    beta: float,
    big_gamma: float,
    zeta: float,
    n_periods: int,
) -> tuple[str, float, float]:
    period = 2 * math.pi / omega
    wd = big_gamma * math.sqrt(1 - zeta**2)  # isolated loop, damped
    edge = 1e-4 * math.pi / big_gamma
    width = math.pi / wd - edge
    r_series = 2 * zeta / big_gamma - RON
    t_stop = n_periods * period
    t_from = t_stop - 2 * period
    tmax = math.pi / big_gamma / 400  # ~400 steps per closure (CIRCUITS.md §3.2)
    amp = alpha * theta0 * omega
    t_first = math.pi / (2 * omega)
    text = f"""* parallel SSHI, resolved switch, prescribed theta = theta0 sin(omega t)
B1 0 v I=-{amp!r}*cos({omega!r}*time)
C1 v 0 1
R1 v 0 {beta!r}
S1 v a ctrl 0 swmod
L1 a b {1 / big_gamma**2!r}
Rr b 0 {r_series!r}
V2 ctrl 0 PULSE(0 1 {t_first!r} {edge!r} {edge!r} {width!r} {period / 2!r})
.model swmod sw(vt=0.5 vh=0.2 ron={RON} roff=1e8)
.options method=gear
.tran {tmax!r} {t_stop!r} 0 {tmax!r}
.meas tran vsq avg par('v(v)*v(v)') from={t_from!r} to={t_stop!r}
.end
"""
    return text, t_from, t_stop


def test_rlc_against_ngspice(tmp_path) -> None:
    """Gamma/omega = 50, Q_i = 1.9, x = 3.558334; 1e-3 relative."""
    exe = shutil.which("ngspice")
    if exe is None:
        if os.environ.get("CI"):
            pytest.fail("ngspice not on PATH but CI is set: CI must install ngspice")
        pytest.skip("ngspice not on PATH")
    omega, beta, big_gamma = 1.0, 3.558334, 50.0
    c = SSHIRLCCircuit(alpha=1.0, beta=beta, q_i=1.9, gamma=big_gamma)
    ref = simulate_prescribed(c, SineMotion(theta0=1.0, omega=omega))
    text, _, _ = _netlist(
        alpha=1.0,
        theta0=1.0,
        omega=omega,
        beta=beta,
        big_gamma=big_gamma,
        zeta=c.zeta,
        n_periods=12,
    )
    (tmp_path / "sshi.cir").write_text(text)
    out = subprocess.run(
        [exe, "-b", "sshi.cir"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    match = re.search(r"vsq\s*=\s*([-+0-9.eE]+)", out.stdout + out.stderr)
    assert match, (
        f"no .meas result from ngspice:\n{out.stdout[-2000:]}\n{out.stderr[-2000:]}"
    )
    p_spice = float(match.group(1)) / beta
    rel = p_spice / ref.power - 1
    print(f"ngspice p = {p_spice:.8f}, piezoflag p = {ref.power:.8f}, rel = {rel:.2e}")
    assert abs(rel) < 1e-3
