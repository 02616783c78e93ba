"""The paper's claims (paper/claims.py): the Table 2 groups behind claim C9."""

from __future__ import annotations

from piezoflag.paper.claims import table2_groups


def test_table2_groups():
    """C9: Table 2 → α = 0.0649, U* = 14.60, Γ = 146.2 (hand computation)."""
    g = table2_groups()
    assert abs(g["alpha"] - 0.06494) < 1e-4
    assert abs(g["u_star"] - 14.596) < 1e-2
    assert abs(g["gamma"] - 146.22) < 0.05
