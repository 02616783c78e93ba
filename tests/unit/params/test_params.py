"""Parameter objects: validation (every bad-input class), T17, T18."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from piezoflag import (
    ElectrodePair,
    FlagParams,
    FlagSystem,
    SolverOptions,
    SSHICircuit,
    SSHIRLCCircuit,
    StandardCircuit,
    parse_case,
)
from piezoflag.circuits.electrode import alpha_lineic, alpha_per_patch

GOOD = {"u_star": 14.5, "m_star": 0.67, "h_star": 0.3}


@pytest.mark.parametrize(
    ("kwargs", "pattern"),
    [
        ({"u_star": -1.0}, r"u_star must be in \(0, 200\] \(got u_star=-1.0\)"),
        ({"m_star": -0.1}, r"m_star must be in \[0, 100\]"),
        ({"h_star": 0.0}, r"h_star must be in \(0, 2\]"),
        ({"c_d": float("nan")}, r"c_d must be finite \(got c_d=nan\)"),
        ({"n_modes": 0}, r"n_modes must be in \[1, 20\] \(got n_modes=0\)"),
        ({"coupling": "quadratic"}, r"coupling must be one of 'cubic', 'linear'"),
    ],
)
def test_flag_bad_input(kwargs, pattern) -> None:
    with pytest.raises(ValueError, match=pattern):
        FlagParams(**{**GOOD, **kwargs})


def test_flag_wrong_types() -> None:
    with pytest.raises(TypeError, match="u_star must be a real number"):
        FlagParams(**{**GOOD, "u_star": "14.5"})
    with pytest.raises(TypeError, match="n_modes must be an integer"):
        FlagParams(**{**GOOD, "n_modes": 8.0})
    with pytest.raises(TypeError, match="nonlinear must be True or False"):
        FlagParams(**{**GOOD, "nonlinear": 1})
    with pytest.raises(TypeError):
        FlagParams(14.5, 0.67, 0.3)  # keyword-only


def test_circuit_bad_input() -> None:
    with pytest.raises(
        ValueError, match=r"beta must be in \(0, 1e\+06\] \(got beta=-0.5\)"
    ):
        StandardCircuit(alpha=0.1, beta=-0.5)
    with pytest.raises(ValueError, match="alpha must be in"):
        StandardCircuit(alpha=-0.1, beta=1.0)
    with pytest.raises(ValueError, match="beta must be finite"):
        StandardCircuit(alpha=0.1, beta=float("nan"))
    with pytest.raises(ValueError, match="q_i must be in"):
        SSHICircuit(alpha=0.1, beta=1.0, q_i=0.0)
    with pytest.raises(ValueError, match="inversion must be in"):
        SSHICircuit(alpha=0.1, beta=1.0, inversion=1.0)
    with pytest.raises(ValueError, match="trigger must be one of"):
        SSHICircuit(alpha=0.1, beta=1.0, trigger="current")
    with pytest.raises(ValueError, match="gamma must be in"):
        SSHIRLCCircuit(alpha=0.1, beta=1.0, gamma=0.5)
    with pytest.raises(ValueError, match="switch_delay must be in"):
        SSHICircuit(alpha=0.1, beta=1.0, switch_delay=-1.0)


def test_electrode_bad_input() -> None:
    c = StandardCircuit(alpha=0.1, beta=1.0)
    with pytest.raises(
        ValueError, match=r"s_plus must be in \[0, 1\] \(got s_plus=1.2\)"
    ):
        ElectrodePair(s_minus=0.0, s_plus=1.2, circuit=c)
    with pytest.raises(ValueError, match="0 <= s_minus < s_plus <= 1"):
        ElectrodePair(s_minus=0.6, s_plus=0.4, circuit=c)
    with pytest.raises(ValueError, match="overlap"):
        ElectrodePair(segments=((0.0, 0.5, 1.0), (0.4, 0.8, -1.0)), circuit=c)
    with pytest.raises(ValueError, match="sign"):
        ElectrodePair(segments=((0.0, 0.5, 2.0),), circuit=c)
    with pytest.raises(TypeError, match="circuit must be"):
        ElectrodePair(circuit="standard")  # type: ignore[arg-type]


def test_solver_bad_input() -> None:
    with pytest.raises(ValueError, match="dt must be in"):
        SolverOptions(dt=0.0)
    with pytest.raises(ValueError, match="backend must be one of"):
        SolverOptions(backend="cuda")


def test_malformed_case_tables() -> None:
    with pytest.raises(ValueError, match=r"\[flag\]: unknown key 'beta'"):
        parse_case({"flag": {"beta": 1.0}})
    with pytest.raises(ValueError, match="unknown table"):
        parse_case({"flags": {}})
    with pytest.raises(ValueError, match=r"circuit must be one of"):
        parse_case({"pairs": [{"circuit": "sshx", "alpha": 0.1, "beta": 1}]})
    with pytest.raises(ValueError, match=r"#1 \(circuit 'standard'\): beta must be"):
        parse_case({"pairs": [{"alpha": 0.1, "beta": -1}]})


def test_frozen_and_replace() -> None:
    f = FlagParams(**GOOD)
    with pytest.raises(dataclasses.FrozenInstanceError):
        f.u_star = 3.0  # type: ignore[misc]
    assert dataclasses.replace(f, u_star=10.0).u_star == 10.0


def test_t17_mass_ratio_mapping() -> None:
    """T17: (M*, H*, C_d) → 𝓜 = (π/4)M*H*, 𝓒 = ½C_dM* (1e-12)."""
    rng = np.random.default_rng(0)
    for m, h, cd in rng.uniform(0.1, 2.0, size=(10, 3)):
        f = FlagParams(u_star=10.0, m_star=m, h_star=h, c_d=cd)
        assert f.added_mass == pytest.approx(math.pi / 4 * m * h, rel=1e-12)
        assert f.drag == pytest.approx(0.5 * cd * m, rel=1e-12)


def _rk4(f, x, dt, n):
    out = [x]
    for _ in range(n):
        k1 = f(x)
        k2 = f(x + 0.5 * dt * k1)
        k3 = f(x + 0.5 * dt * k2)
        k4 = f(x + dt * k3)
        x = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        out.append(x)
    return np.array(out)


def test_t18_lineic_vs_per_patch_convention() -> None:
    """T18 (MODEL.md §9.4): per-patch α_p = α/√ℓ with v_p = √ℓ v gives the same
    trajectories as the lineic convention (1e-10).

    The per-patch equations are written independently here (linear model):
    (1+𝓜)q̈ + 2𝓜Bq̇ + (Λ⁴/U*² + 𝓜C)q + drag − (α_p/U*) χ v_p = 0 and
    v̇_p + v_p/β + (α_p/U*) χ·q̇ = 0, χ = φ'(s⁺) − φ'(s⁻).
    """
    flag = FlagParams(
        u_star=12.0,
        m_star=0.67,
        h_star=0.3,
        n_modes=5,
        nonlinear=False,
        coupling="linear",
    )
    ell, alpha, beta = 0.4, 0.5, 0.8
    pair = ElectrodePair(
        s_minus=0.2, s_plus=0.6, circuit=StandardCircuit(alpha=alpha, beta=beta)
    )
    sysm = FlagSystem(flag, (pair,))
    b = sysm.basis
    chi = b.linear_coupling()[0]
    ap = alpha_per_patch(alpha, ell)
    assert alpha_lineic(ap, ell) == pytest.approx(alpha, rel=1e-15)
    n, Mc, Cc = 5, flag.added_mass, flag.drag

    def per_patch(x):
        q, qd, vp = x[:n], x[n : 2 * n], x[2 * n]
        w = qd @ b.phi + q @ b.dphi
        F = (
            b.lam4 * q / flag.u_star**2
            + Mc * (2 * b.B @ qd + b.C @ q)
            + Cc * b.phi @ (b.w * np.abs(w) * w)
            - ap / flag.u_star * chi * vp
        )
        return np.concatenate(
            [qd, -F / (1 + Mc), [-vp / beta - ap / flag.u_star * chi @ qd]]
        )

    def lineic(x):
        return sysm.rhs(0.0, x)[: 2 * n + 1]

    x0 = np.zeros(2 * n + 1)
    x0[0], x0[n + 1], x0[2 * n] = 0.1, 0.05, 0.02
    xl0 = x0.copy()
    xl0[2 * n] = x0[2 * n] / math.sqrt(ell)  # v = v_p/√ℓ

    def lineic_full(x):
        full = np.zeros(sysm.n_state)
        full[: 2 * n + 1] = x
        return lineic(full)

    tp = _rk4(per_patch, x0, 0.01, 300)
    tl = _rk4(lineic_full, xl0, 0.01, 300)
    np.testing.assert_allclose(tl[:, : 2 * n], tp[:, : 2 * n], atol=1e-10)
    np.testing.assert_allclose(tl[:, 2 * n] * math.sqrt(ell), tp[:, 2 * n], atol=1e-10)
