"""The resonant R–L circuits (circuits/rl_parallel.py, circuits/rl_series.py):
parameter checks, describe(), the automaton's shapes and entries, its energy
form, the closed forms' algebra and the ω-dependent interface
(docs/resonant.md §2–§3, RESONANT.md §1–§3)."""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest

from piezoflag.case.toml import parse_case
from piezoflag.circuits.electrode import ElectrodePair
from piezoflag.circuits.registry import CIRCUIT_KINDS, Circuit
from piezoflag.circuits.rl_parallel import (
    RLParallelCircuit,
    netlist_timing,
    p_rl_parallel,
    rl_parallel_optimum,
)
from piezoflag.circuits.rl_series import (
    RLSeriesCircuit,
    p_rl_series,
    rl_series_optimum,
)
from piezoflag.model.stability import linear_system
from piezoflag.model.system import FlagSystem
from piezoflag.params.flag import FlagParams

CLASSES = (RLParallelCircuit, RLSeriesCircuit)
IDS = ("parallel", "series")


@pytest.mark.parametrize("cls", CLASSES, ids=IDS)
@pytest.mark.parametrize(
    ("kw", "pattern"),
    [
        ({"omega_0": 0.0}, r"omega_0 must be in \(0, 10000\] \(got omega_0=0.0\)\."),
        ({"omega_0": 2e4}, r"omega_0 must be in \(0, 10000\] \(got omega_0=20000.0\)"),
        ({"omega_0": math.nan}, r"omega_0 must be finite \(got omega_0=nan\)"),
        ({"rho": -0.1}, r"rho must be in \[0, 1e\+06\] \(got rho=-0.1\)\. rho = r"),
        ({"beta": 0.0}, r"beta must be in \(0, 1e\+06\] \(got beta=0.0\)"),
        ({"alpha": 11.0}, r"alpha must be in \[0, 10\] \(got alpha=11.0\)"),
    ],
    ids=["omega0-zero", "omega0-large", "omega0-nan", "rho", "beta", "alpha"],
)
def test_bad_parameters_one_line(cls, kw: dict, pattern: str) -> None:
    """One-line ValueError naming the parameter, its value and its range."""
    args = {"alpha": 0.1, "beta": 1.0, "omega_0": 1.0, "rho": 0.0, **kw}
    with pytest.raises(ValueError, match=pattern) as exc:
        cls(**args)
    assert "\n" not in str(exc.value)


@pytest.mark.parametrize("cls", CLASSES, ids=IDS)
def test_types_defaults_and_describe(cls) -> None:
    """Plain floats, defaults ω0 = 1, ρ = 0, JSON-ready describe(), Q_L, frozen."""
    with pytest.raises(TypeError, match="omega_0 must be a real number"):
        cls(alpha=0.1, beta=1.0, omega_0="1")
    c = cls(alpha=np.float64(0.1), beta=2, omega_0=np.float64(0.8), rho=0)
    assert all(
        type(getattr(c, n)) is float for n in ("alpha", "beta", "omega_0", "rho")
    )
    d = c.describe()
    assert d == {"omega_0": 0.8, "rho": 0.0}
    assert json.loads(json.dumps(d)) == d
    assert c.q_l == math.inf
    assert cls(alpha=0.1, beta=1.0).omega_0 == 1.0
    assert cls(alpha=0.1, beta=1.0, omega_0=2.0, rho=0.05).q_l == pytest.approx(10.0)
    with pytest.raises(dataclasses.FrozenInstanceError):
        c.rho = 1.0  # type: ignore[misc]
    assert dataclasses.replace(c, rho=0.1).rho == 0.1


def test_registered() -> None:
    """Both kinds in the registry and the Circuit union; a case file builds them."""
    assert CIRCUIT_KINDS["rl-parallel"] is RLParallelCircuit
    assert CIRCUIT_KINDS["rl-series"] is RLSeriesCircuit
    assert {RLParallelCircuit, RLSeriesCircuit} <= set(Circuit.__args__)
    case = parse_case(
        {
            "pairs": [
                {
                    "circuit": "rl-series",
                    "alpha": 0.5,
                    "beta": 0.03,
                    "omega_0": 0.8,
                    "s_plus": 0.5,
                },
                {
                    "circuit": "rl-parallel",
                    "alpha": 0.5,
                    "beta": 30.0,
                    "rho": 0.01,
                    "s_minus": 0.5,
                },
            ]
        }
    )
    assert case.pairs[0].circuit == RLSeriesCircuit(alpha=0.5, beta=0.03, omega_0=0.8)
    assert case.pairs[1].circuit.rho == 0.01


def test_parallel_automaton_entries() -> None:
    """(R2.1), (R2.4): F, H, L, W and the coupling of the parallel load."""
    c = RLParallelCircuit(alpha=0.5, beta=2.0, omega_0=0.8, rho=0.1)
    h = c.hybrid(u_star=10.0, ell=0.5)
    assert h.kind == "rl-parallel" and h.modes == ("resonant",)
    assert h.flow.shape == (1, 2, 4) and h.harvest.shape == (1, 4, 4)
    assert h.loss.shape == (1, 4, 4) and h.energy.shape == (2, 2)
    assert h.transitions == () and h.switch is None and not h.is_switched
    assert np.all(np.isinf(h.max_step))
    assert h.coupling == pytest.approx(0.05) and h.ell == 0.5
    np.testing.assert_allclose(
        h.flow[0], [[-0.5, -1.0, -0.1, 0.0], [0.64, -0.064, 0.0, 0.0]], rtol=1e-15
    )
    assert h.harvest[0, 0, 0] == 0.25 and np.count_nonzero(h.harvest) == 1
    assert h.loss[0, 1, 1] == pytest.approx(0.05) and np.count_nonzero(h.loss) == 1
    np.testing.assert_allclose(h.energy, np.diag([0.5, 0.5 / 0.64]), rtol=1e-15)


def test_series_automaton_entries() -> None:
    """(R2.6), (R2.4): F, H, L, W of the series load, state (v, j = −Q̇/ℓ)."""
    c = RLSeriesCircuit(alpha=0.5, beta=0.2, omega_0=2.0, rho=0.05)
    h = c.hybrid(u_star=10.0, ell=0.5)
    assert h.kind == "rl-series" and h.transitions == () and h.switch is None
    np.testing.assert_allclose(
        h.flow[0], [[0.0, -1.0, -0.1, 0.0], [4.0, -1.0, 0.0, 0.0]], rtol=1e-15
    )
    assert h.harvest[0, 1, 1] == pytest.approx(0.1) and np.count_nonzero(h.harvest) == 1
    assert h.loss[0, 1, 1] == pytest.approx(0.025) and np.count_nonzero(h.loss) == 1
    np.testing.assert_allclose(h.energy, np.diag([0.5, 0.125]), rtol=1e-15)


@pytest.mark.parametrize("cls", CLASSES, ids=IDS)
def test_energy_form_is_exact(cls) -> None:
    """(R2.5) per circuit: d/dt ½zᵀWz = −(α/U*) g v − wᵀHw − wᵀLw identically
    in w = (v, j, g, 1) (random states, rounding-level residual)."""
    rng = np.random.default_rng(0)
    c = cls(alpha=0.7, beta=0.6, omega_0=1.3, rho=0.2)
    h = c.hybrid(u_star=3.0, ell=0.4)
    for _ in range(20):
        v, j, g = rng.normal(size=3)
        w = np.array([v, j, g, 1.0])
        z = w[:2]
        dz = h.flow[0] @ w
        d_stored = z @ h.energy @ dz  # W symmetric
        rhs = -h.coupling * g * v - w @ h.harvest[0] @ w - w @ h.loss[0] @ w
        assert d_stored == pytest.approx(rhs, abs=1e-13)


def test_series_state_reproduces_the_charge_equation() -> None:
    """(R2.3) from (R2.6): with Q = ℓv + (α/U*)Δθ and Q̇ = −ℓj, the automaton's
    flow gives Q̈/ω0² + (β + ρ)Q̇ + Q = (α/U*)Δθ at random states."""
    rng = np.random.default_rng(0)
    c = RLSeriesCircuit(alpha=0.7, beta=0.6, omega_0=1.3, rho=0.2)
    u_star, ell = 3.0, 0.4
    h = c.hybrid(u_star=u_star, ell=ell)
    kc = 0.7 / u_star
    for _ in range(10):
        v, j, g, dtheta = rng.normal(size=4)
        dv, dj = h.flow[0] @ [v, j, g, 1.0]
        q = ell * v + kc * dtheta
        qdot = ell * dv + kc * g
        assert qdot == pytest.approx(-ell * j, abs=1e-14)
        qddot = -ell * dj
        lhs = qddot / 1.3**2 + (0.6 + 0.2) * qdot + q
        assert lhs == pytest.approx(kc * dtheta, abs=1e-13)


@pytest.mark.parametrize("cls", CLASSES, ids=IDS)
def test_normalised_power_needs_omega(cls) -> None:
    """No ω-free p(x): a clear one-line TypeError; with omega= it is the
    module's closed form, array in, array out; optimal_x maximises it."""
    c = cls(alpha=0.1, beta=1.0, omega_0=0.9)
    for call in (lambda: c.normalised_power(1.0), lambda: c.optimal_x()):
        with pytest.raises(TypeError, match=r"needs omega=, the drive's") as exc:
            call()
        assert "\n" not in str(exc.value) and c.kind in str(exc.value)
    with pytest.raises(ValueError, match="omega must be in"):
        c.normalised_power(1.0, omega=-1.0)
    xs = np.array([0.3, 1.0, 3.0])
    assert np.shape(c.normalised_power(xs, omega=1.0)) == (3,)
    x0 = c.optimal_x(omega=1.0)
    p0 = c.normalised_power(x0, omega=1.0)
    for f in (0.5, 0.9, 1.1, 2.0):
        assert c.normalised_power(f * x0, omega=1.0) < p0


def test_closed_form_algebra() -> None:
    """The real forms of (R3.8) equal the complex admittance/impedance
    definitions p = ω/(2β|Y|²), p = β/(2ω|Z|²) (RESONANT.md §3) at random
    (β, ω, ω0, ρ), and reduce to (R3.1)/(R3.2) for an ideal coil."""
    rng = np.random.default_rng(0)
    for _ in range(50):
        beta, omega, w0 = np.exp(rng.uniform(-2, 2, size=3))
        rho = float(np.exp(rng.uniform(-4, 1)))
        x, r, q = beta * omega, w0 / omega, 1.0 / (w0 * rho)
        y = 1j * omega + 1 / beta + w0**2 / (1j * omega + w0**2 * rho)
        z = 1 / (1j * omega) + beta + rho + 1j * omega / w0**2
        assert p_rl_parallel(x, r, q) == pytest.approx(
            omega / (2 * beta * abs(y) ** 2), rel=1e-12
        )
        assert p_rl_series(x, r, q) == pytest.approx(
            beta / (2 * omega * abs(z) ** 2), rel=1e-12
        )
        ideal_par = x / (2 * (1 + x**2 * (1 - r**2) ** 2))
        ideal_ser = x / (2 * (x**2 + (1 - r**-2) ** 2))
        assert p_rl_parallel(x, r) == pytest.approx(ideal_par, rel=1e-14)
        assert p_rl_series(x, r) == pytest.approx(ideal_ser, rel=1e-14)


def test_closed_form_bad_input_and_shapes() -> None:
    """r > 0, Q_L in (0, inf], x > 0 checked; arrays broadcast."""
    with pytest.raises(ValueError, match=r"r must be finite and > 0 \(got r=0.0\)"):
        p_rl_parallel(1.0, 0.0)
    with pytest.raises(ValueError, match=r"q_l must be in \(0, inf\] \(got q_l=0"):
        p_rl_series(1.0, 1.0, q_l=0.0)
    with pytest.raises(ValueError, match="x must be"):
        p_rl_series(-1.0, 1.0)
    with pytest.raises(ValueError, match="r must be"):
        rl_series_optimum(-1.0)
    xs, rs = np.array([[0.5], [2.0]]), np.array([0.8, 1.0, 1.2])
    assert p_rl_parallel(xs, rs).shape == (2, 3)
    assert p_rl_series(xs, rs, 20.0).shape == (2, 3)
    # the ideal coil tuned to the drive: no optimum (R3.3)/(R3.4), G → ∞
    assert rl_parallel_optimum(1.0) == (math.inf, math.inf)
    assert rl_series_optimum(1.0) == (0.0, math.inf)


def test_closed_form_method_matches_function() -> None:
    """closed_form = α²θ0²ω p(βω, ω0/ω, Q_L)/(U*²ℓ) for both circuits."""
    for cls, p in ((RLParallelCircuit, p_rl_parallel), (RLSeriesCircuit, p_rl_series)):
        c = cls(alpha=0.3, beta=0.7, omega_0=1.1, rho=0.04)
        got = c.closed_form(omega=1.3, theta0=0.2, u_star=14.5, ell=0.6, exact=True)
        scale = 0.3**2 * 0.2**2 * 1.3 / (14.5**2 * 0.6)
        assert got == pytest.approx(scale * p(0.7 * 1.3, 1.1 / 1.3, c.q_l), rel=1e-14)


@pytest.mark.parametrize("cls", CLASSES, ids=IDS)
def test_netlist_deck(cls) -> None:
    """The deck's elements (C = ℓ, R = β/ℓ, L = 1/(ℓω0²), r = ρ/ℓ only for a
    lossy coil), ``uic`` start, a whole-period ``.meas`` window, and the
    settling rule (slowest mode decays by e^−18)."""
    ideal = cls(alpha=1.0, beta=0.5, omega_0=2.0)
    deck = ideal.netlist(omega=1.0, theta0=1.0, ell=0.5)
    lines = deck.splitlines()
    assert "C1 v 0 0.5" in lines and any(s.startswith("R1 v ") for s in lines)
    assert any(s.startswith("L1 ") and s.endswith(" 0.5") for s in lines)
    assert not any(s.startswith("Rr") for s in lines) and " uic" in deck
    lossy = cls(alpha=1.0, beta=0.5, omega_0=2.0, rho=0.1).netlist(
        omega=1.0, theta0=1.0, ell=0.5
    )
    assert any(s.startswith("Rr ") and s.endswith(" 0.2") for s in lossy.splitlines())
    assert deck.endswith(".end\n")
    flow = ideal.hybrid(u_star=1.0, ell=0.5).flow[0]
    period, t_stop, tmax = netlist_timing(flow, 1.0, None)
    sigma = float(np.min(-np.linalg.eigvals(flow[:, :2]).real))
    n = round(t_stop / period)
    assert tmax <= period / 4000 and tmax <= 0.02 / np.max(
        np.abs(np.linalg.eigvals(flow[:, :2]))
    )
    assert (n - 3) * period * sigma < 18.0 <= (n - 2) * period * sigma
    assert netlist_timing(flow, 1.0, 7)[1] == pytest.approx(7 * period)
    with pytest.raises(ValueError, match=r"n_periods must be an integer >= 3"):
        ideal.netlist(omega=1.0, theta0=1.0, n_periods=2)
    # a nearly undamped mode would need ~1e9 periods: refused, not run
    slow = (
        cls(alpha=1.0, beta=1e5, omega_0=1e-4)
        if cls is RLParallelCircuit
        else (cls(alpha=1.0, beta=1e-4, omega_0=1e-2))
    )
    with pytest.raises(ValueError, match="pass n_periods explicitly"):
        slow.netlist(omega=1.0, theta0=1.0)
    assert ".tran" in slow.netlist(omega=1.0, theta0=1.0, n_periods=5)


@pytest.mark.parametrize("cls", CLASSES, ids=IDS)
def test_flag_system_and_stability_see_two_states(cls) -> None:
    """A pair on an R–L load adds two circuit states (v, j) to the coupled
    system and to the linear stability matrix."""
    flag = FlagParams(u_star=10.0, m_star=0.67, h_star=0.3, n_modes=3)
    pair = ElectrodePair(circuit=cls(alpha=0.5, beta=1.0, omega_0=0.8))
    sysm = FlagSystem(flag, (pair,))
    assert sysm.circuits[0].kind == cls.kind
    a, labels = linear_system(flag, (pair,))
    assert a.shape == (8, 8)
    assert labels[-2:] == (f"pair 0 circuit '{cls.kind}', mode 'resonant'",) * 2
