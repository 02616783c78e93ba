"""Closed forms of the standard and ideal AC SSHI loads (CIRCUITS.md §0–§2.3).

Tolerances: table entries are checked to the digits printed in the spec
(half a unit of the last printed digit); identities to 1e-12 relative.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from piezoflag.circuits.sshi import (
    inversion_from_q_i,
    p_sshi,
    p_sshi_high_q,
    sshi_inversion_loss,
    sshi_max_power_ratio,
    sshi_optimum,
    sshi_power_ratio,
    sshi_voltage_peak,
)
from piezoflag.circuits.standard import p_standard

G19 = inversion_from_q_i(1.9)  # 0.437475353845...


def _digits(value: float, printed: str) -> None:
    """|value - printed| <= half a unit of the last printed digit."""
    decimals = len(printed.split(".")[1]) if "." in printed else 0
    assert abs(value - float(printed)) <= 0.5 * 10.0**-decimals + 1e-15, (
        value,
        printed,
    )


def test_short_answer_numbers() -> None:
    """CIRCUITS.md §0 and the regression table of §4, to the printed digits."""
    _digits(p_standard(1.0), "0.25")
    _digits(G19, "0.437475")
    _digits(p_sshi(1.0, G19), "0.335256416")
    _digits(p_sshi(3.47, G19), "0.479205261")
    _digits(p_sshi(10.0, 0.8), "1.414312351")
    x, p = sshi_optimum(G19)
    _digits(x, "3.558334")
    _digits(p, "0.47927714")
    _digits(sshi_max_power_ratio(G19), "1.917109")
    _digits(sshi_inversion_loss(x, G19) / p, "0.687")


# CIRCUITS.md §2.3 table: Q_i, gamma, x_opt, p_max, ratio, V_M/(alpha theta0),
# loss/harvest
TABLE_23 = [
    ("0.5", "0.0432", "1.5723", "0.313627", "1.2545", "0.8133", "0.335"),
    ("1.0", "0.2079", "2.0450", "0.355369", "1.4215", "1.0266", "0.452"),
    ("1.9", "0.4375", "3.5583", "0.479277", "1.9171", "1.5995", "0.687"),
    ("5.0", "0.7304", "9.8296", "1.050984", "4.2039", "3.6402", "0.936"),
    ("10", "0.8546", "19.909", "2.045422", "8.1817", "6.8463", "0.983"),
]


@pytest.mark.parametrize("row", TABLE_23, ids=[r[0] for r in TABLE_23])
def test_optimum_table(row: tuple[str, ...]) -> None:
    """CIRCUITS.md §2.3 rows, every column to its printed digits."""
    q, g_s, x_s, p_s, r_s, vm_s, l_s = row
    g = inversion_from_q_i(float(q))
    x, p = sshi_optimum(g)
    _digits(g, g_s)
    _digits(x, x_s)
    _digits(p, p_s)
    _digits(p / p_standard(1.0), r_s)
    _digits(sshi_voltage_peak(x, g), vm_s)
    _digits(sshi_inversion_loss(x, g) / p, l_s)


# MODEL.md §6.4 table: gamma, omega*beta_opt, max ratio, ratio at omega*beta = 1
TABLE_64 = [
    (0.0, "1.492", "1.224", "1.159"),
    (0.5, "4.278", "2.159", "1.373"),
    (0.7, "8.620", "3.741", "1.488"),
    (0.8, "13.95", "5.814", "1.552"),
    (0.9, "29.76", "12.14", "1.621"),
]


@pytest.mark.parametrize("row", TABLE_64, ids=[str(r[0]) for r in TABLE_64])
def test_model_64_table(row: tuple) -> None:
    """MODEL.md §6.4 / (6.3): optimum and ratios, to the printed digits."""
    g, x_s, rmax_s, r1_s = row
    x, _ = sshi_optimum(g)
    _digits(x, x_s)
    _digits(sshi_max_power_ratio(g), rmax_s)
    _digits(sshi_power_ratio(1.0, g), r1_s)


def test_ratio_formula_equals_power_ratio() -> None:
    """MODEL.md (6.3) is p_sshi/p_standard (CIRCUITS.md §2.2); 1e-12 relative."""
    x = np.geomspace(0.05, 200.0, 57)
    for g in (-1.0, -0.3, 0.0, G19, 0.8, 0.99):
        np.testing.assert_allclose(
            sshi_power_ratio(x, g), p_sshi(x, g) / p_standard(x), rtol=1e-12
        )


def test_no_inversion_limit() -> None:
    """gamma = -1 recovers the standard load exactly (MODEL.md (6.3) check)."""
    x = np.geomspace(0.1, 50.0, 11)
    np.testing.assert_allclose(p_sshi(x, -1.0), p_standard(x), rtol=1e-15)
    np.testing.assert_allclose(sshi_power_ratio(x, -1.0), 1.0, rtol=1e-15)
    assert sshi_max_power_ratio(-1.0) == 1.0
    assert sshi_optimum(-1.0) == (1.0, 0.25)


def test_large_beta_limits() -> None:
    """CIRCUITS.md §2.2: V_M -> 2/(1-g); MODEL.md §6.4: ratio -> 1 + 2(1+g)^2/(1-g)^2.

    Tolerance 1e-5 relative at x = 1e7: the corrections are O(1/(x(1-g)^2)),
    measured 1.2e-4 at x = 1e5.
    """
    g = 0.6
    assert sshi_voltage_peak(1e7, g) == pytest.approx(2 / (1 - g), rel=1e-5)
    assert sshi_power_ratio(1e7, g) == pytest.approx(
        1 + 2 * (1 + g) ** 2 / (1 - g) ** 2, rel=1e-5
    )


def test_high_q_asymptotes() -> None:
    """CIRCUITS.md §2.3: x_opt -> 2Q and ratio -> 8Q/pi^2 at high Q_i.

    The spec says x_opt/(2Q) is within 0.1 % at Q = 20; the exact value is
    0.99884 (0.12 %), so the check is 0.2 %. The ratio is within 4 % of
    8Q/pi^2 for Q >= 5, and the relative gaps shrink monotonically with Q.
    """
    gaps_x, gaps_r = [], []
    for q in (5.0, 10.0, 20.0, 50.0):
        x, p = sshi_optimum(inversion_from_q_i(q))
        gaps_x.append(abs(x / (2 * q) - 1))
        gaps_r.append(abs(p / 0.25 / (8 * q / math.pi**2) - 1))
        assert gaps_r[-1] < 0.04
        # asymptotic form itself peaks at 2Q with 2Q/pi^2
        assert p_sshi_high_q(2 * q, q) == pytest.approx(2 * q / math.pi**2, rel=1e-14)
    assert gaps_x[2] < 2e-3
    assert gaps_x == sorted(gaps_x, reverse=True)
    assert gaps_r == sorted(gaps_r, reverse=True)


def test_optimum_is_stationary() -> None:
    """sshi_optimum solves dp/dx = 0 (CIRCUITS.md §2.3) to ~1e-10 in x."""
    for g in (0.0, G19, 0.8):
        x, p = sshi_optimum(g)
        h = 1e-4 * x
        assert p >= p_sshi(x - h, g) and p >= p_sshi(x + h, g)
        # curvature-based bound on the location error: |dp/dx| tiny
        dp = (p_sshi(x * (1 + 1e-6), g) - p_sshi(x * (1 - 1e-6), g)) / (2e-6 * x)
        d2 = (p_sshi(x + h, g) - 2 * p + p_sshi(x - h, g)) / h**2
        assert abs(dp / d2) < 1e-9 * x
