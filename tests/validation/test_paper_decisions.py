"""The seed paper's explicit statements, and where they override the spec.

[SSHI16] = shared/papers/sshi_piezoelectric_flags.tex.
"""

from __future__ import annotations

import math

import pytest

from piezoflag import TABLE2, Device, SSHICircuit, SSHIRLCCircuit, inversion_from_q_i


def test_paper_wins_inversion_law() -> None:
    """[SSHI16] §2.2 states V(t_s⁺) = −V(t_s⁻) e^{−π/(2Q_i)} explicitly.

    MODEL.md (1.7) writes the exact series-RLC decay exp(−π/√(4Q²−1)) and
    treats the paper's form as an approximation. The paper wins: γ is exactly
    exp(−π/(2Q_i)) (0.437475 at Q_i = 1.9, not 0.4245), and the resolved
    switch's series loss ζ = 1/√(1+4Q_i²) reproduces it exactly.
    """
    g = inversion_from_q_i(1.9)
    assert g == pytest.approx(math.exp(-math.pi / 3.8), rel=1e-15)
    assert g == pytest.approx(0.437475, abs=1e-6)
    assert abs(g - math.exp(-math.pi / math.sqrt(4 * 1.9**2 - 1))) > 0.01
    rlc = SSHIRLCCircuit(alpha=0.1, beta=1.0, q_i=1.9, gamma=180.0)
    z = rlc.zeta
    # half damped period decay of v̈ + 2ζΓv̇ + Γ²v = 0
    assert math.exp(-math.pi * z / math.sqrt(1 - z * z)) == pytest.approx(g, rel=1e-14)
    assert SSHICircuit(alpha=0.1, beta=1.0, q_i=1.9).gamma_inv == g


def test_table2_groups() -> None:
    """[SSHI16] Table 2 → α ≈ 0.0649 (paper: 0.065 ± 0.007), U* ≈ 14.6,
    Γ ≈ 146 (paper: "Γ ∼ 150"), and β ∈ [0.074, 7.4] over G ∈ [1e-6, 1e-4] S."""
    d = TABLE2
    assert d.alpha == pytest.approx(0.0649, abs=1e-4)
    assert d.u_star == pytest.approx(14.6, abs=0.05)
    assert d.gamma_lc == pytest.approx(146.2, abs=0.1)
    lo = Device(**{**_si(d), "conductance": 1e-4})
    hi = Device(**{**_si(d), "conductance": 1e-6})
    assert lo.beta == pytest.approx(0.07366, rel=1e-4)
    assert hi.beta == pytest.approx(7.366, rel=1e-4)
    assert d.flag_params().h_star == pytest.approx(0.3)


def test_table2_mass_ratio_needs_dense_air() -> None:
    """With air at 1.2 kg/m³ Table 2 gives M* = 0.514, not the paper's 0.67;
    M* = 0.67 would need ρ = 0.67 μ/(H L) ≈ 1.56 kg/m³ (recorded, not fixed)."""
    assert TABLE2.m_star == pytest.approx(0.514, abs=1e-3)
    rho_needed = 0.67 * TABLE2.mu / (TABLE2.width * TABLE2.length)
    assert rho_needed == pytest.approx(1.563, abs=1e-3)
    d = Device(**{**_si(TABLE2), "rho_fluid": rho_needed})
    assert d.m_star == pytest.approx(0.67, rel=1e-12)


def _si(d: Device) -> dict:
    return {k: getattr(d, k) for k in Device.__dataclass_fields__}
