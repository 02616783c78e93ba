"""The coupled system (model/system.py): layout, input checks, the NumPy
reference rhs against the compiled one, stored energies, the tip and the
packed kernel model."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from piezoflag.circuits.electrode import ElectrodePair
from piezoflag.circuits.hybrid import ROW, flow_numpy, pack
from piezoflag.circuits.sshi import SSHICircuit
from piezoflag.circuits.sshi_rlc import SSHIRLCCircuit
from piezoflag.circuits.standard import StandardCircuit
from piezoflag.model.layout import StateLayout
from piezoflag.model.rhs import KernelModel
from piezoflag.model.system import FlagSystem

RHS_TOL = 1e-10

STD = ElectrodePair(
    s_minus=0.0, s_plus=0.5, circuit=StandardCircuit(alpha=0.3, beta=0.9)
)
SSHI = ElectrodePair(s_minus=0.5, s_plus=1.0, circuit=SSHICircuit(alpha=0.3, beta=3.0))
RLC = ElectrodePair(
    s_minus=0.2, s_plus=0.8, circuit=SSHIRLCCircuit(alpha=0.3, beta=3.0, gamma=40.0)
)


@pytest.fixture(scope="module")
def three(paper_flag_tiny) -> FlagSystem:
    return FlagSystem(paper_flag_tiny, (STD, SSHI, RLC))


def test_layout(paper_flag_tiny, three: FlagSystem) -> None:
    assert (three.n_modes, three.n_pairs) == (4, 3)
    assert three.n_state == 2 * 4 + 4 * 3 + 2 == 22
    assert three.layout == StateLayout(4, 3)
    assert three.slices() == StateLayout(4, 3).slices()
    assert three.is_switched
    bare = FlagSystem(paper_flag_tiny)
    assert bare.n_pairs == 0 and bare.n_state == 10 and not bare.is_switched
    assert not FlagSystem(paper_flag_tiny, [STD]).is_switched
    assert isinstance(FlagSystem(paper_flag_tiny, [STD]).pairs, tuple)
    x0 = three.initial_state(0.02)
    assert x0.shape == (22,) and x0[0] == 0.02 and not np.any(x0[1:])


def test_circuits_are_built_per_pair(paper_flag_tiny, three: FlagSystem) -> None:
    kinds = [c.kind for c in three.circuits]
    assert kinds == ["standard", "sshi", "sshi-rlc"]
    np.testing.assert_allclose([c.ell for c in three.circuits], [0.5, 0.5, 0.6])
    for c in three.circuits:
        assert c.coupling == pytest.approx(0.3 / paper_flag_tiny.u_star, rel=1e-15)
    np.testing.assert_allclose(three.basis.ell, [0.5, 0.5, 0.6], rtol=1e-15)


def test_type_errors(paper_flag_tiny) -> None:
    with pytest.raises(TypeError, match=r"^flag must be a FlagParams \(got dict\)"):
        FlagSystem({"u_star": 14.5})  # type: ignore[arg-type]
    with pytest.raises(
        TypeError, match=r"^pairs\[1\] must be an ElectrodePair \(got StandardCircuit\)"
    ):
        FlagSystem(paper_flag_tiny, (STD, StandardCircuit(alpha=0.1, beta=1.0)))


def _modes(sysm: FlagSystem):
    return itertools.product(*(range(len(c.modes)) for c in sysm.circuits))


@pytest.mark.parametrize(
    ("nonlinear", "coupling"), [(True, "cubic"), (True, "linear"), (False, "linear")]
)
def test_rhs_matches_compiled_rhs_in_every_mode(
    make_paper_flag, nonlinear: bool, coupling: str
) -> None:
    rng = np.random.default_rng(0)
    flag = make_paper_flag(n_modes=4, nonlinear=nonlinear, coupling=coupling)
    sysm = FlagSystem(flag, (STD, SSHI, RLC))
    modes = list(_modes(sysm))
    assert modes == [(0, 0, 0), (0, 0, 1)]
    for scale in (0.05, 0.3):
        for _ in range(3):
            x = scale * rng.standard_normal(sysm.n_state)
            for mode in modes:
                ref = sysm.rhs(0.0, x, np.array(mode))
                got, aux = sysm.compiled_rhs(x, mode)
                err = np.max(np.abs(got - ref)) / np.max(np.abs(ref))
                assert err < RHS_TOL, (scale, mode, err)
                assert aux.shape == (18,)  # 6 blocks (g, ġ, Δθ, Θ̇, Θ̈, Θ) × 3 pairs


def test_rhs_default_mode_and_blocks(three: FlagSystem) -> None:
    """mode=None is all modes 0; dq/dt = q̇; each pair's (v, j) and power
    integrands are its automaton's flow and forms."""
    rng = np.random.default_rng(0)
    x = 0.2 * rng.standard_normal(three.n_state)
    dx = three.rhs(0.0, x)
    np.testing.assert_array_equal(dx, three.rhs(0.0, x, [0, 0, 0]))
    got, _ = three.compiled_rhs(x)
    np.testing.assert_array_equal(got, three.compiled_rhs(x, [0, 0, 0])[0])
    sl = three.slices()
    np.testing.assert_array_equal(dx[sl["q"]], x[sl["qd"]])
    n = three.n_modes
    g = three.electrode_terms(x[:n], x[n : 2 * n])["g"]
    lay = three.layout
    for p, c in enumerate(three.circuits):
        z = np.array([x[lay.v0 + p], x[lay.j0 + p]])
        dz = flow_numpy(c, 0, z, float(g[p]))
        np.testing.assert_array_equal(dx[[lay.v0 + p, lay.j0 + p]], dz)
        ell, beta = c.ell, three.pairs[p].circuit.beta
        assert dx[lay.harv0 + p] == pytest.approx(ell * z[0] ** 2 / beta, rel=1e-14)
        assert dx[lay.switch0 + p] == 0.0  # no loss with every switch open
    # closing the resolved switch: loss ℓ(2ζ/Γ) j²
    dx1 = three.rhs(0.0, x, [0, 0, 1])
    c = three.pairs[2].circuit
    j = x[lay.j0 + 2]
    assert dx1[lay.switch0 + 2] == pytest.approx(
        2 * c.zeta * 0.6 / c.gamma * j**2, rel=1e-14
    )


def test_energy_of_a_pure_electric_state(three: FlagSystem) -> None:
    """q = q̇ = 0: no mechanical energy; ½ℓv² per pair, plus ½ℓj²/Γ² for the
    resolved switch (a one-state circuit ignores j)."""
    x = np.zeros(three.n_state)
    lay = three.layout
    v, j = np.array([0.7, -1.1, 0.4]), np.array([3.0, 5.0, 20.0])
    x[lay.v0 : lay.v0 + 3] = v
    x[lay.j0 : lay.j0 + 3] = j
    e = three.energy(x)
    assert e["kinetic"] == 0.0 and e["elastic"] == 0.0
    ell = np.array([0.5, 0.5, 0.6])
    expect = float(np.sum(0.5 * ell * v**2) + 0.5 * 0.6 * j[2] ** 2 / 40.0**2)
    assert e["electric"] == pytest.approx(expect, rel=1e-14)
    assert e["total"] == pytest.approx(expect, rel=1e-14)


def test_energy_of_a_linear_mechanical_state(make_paper_flag) -> None:
    """Linear model: ½Σq̇² + (1/2U*²)Σλ⁴q²."""
    rng = np.random.default_rng(0)
    flag = make_paper_flag(n_modes=4, nonlinear=False, coupling="linear")
    sysm = FlagSystem(flag)
    x = 0.1 * rng.standard_normal(sysm.n_state)
    q, qd = x[:4], x[4:8]
    e = sysm.energy(x)
    assert e["kinetic"] == pytest.approx(0.5 * qd @ qd, rel=1e-14)
    lam4 = sysm.basis.lam4
    assert e["elastic"] == pytest.approx(0.5 / 14.5**2 * lam4 @ q**2, rel=1e-14)
    assert e["electric"] == 0.0


def test_tip(make_paper_flag) -> None:
    rng = np.random.default_rng(0)
    q = 0.2 * rng.standard_normal(4)
    for nonlinear, coupling in ((True, "cubic"), (False, "linear")):
        sysm = FlagSystem(
            make_paper_flag(n_modes=4, nonlinear=nonlinear, coupling=coupling)
        )
        x = np.zeros(sysm.n_state)
        x[:4] = q
        y1, th1 = sysm.tip(x)
        assert y1 == pytest.approx(2 * (q[0] - q[1] + q[2] - q[3]), rel=1e-12)
        yp1 = float(sysm.basis.tip_slope @ q)
        expect = yp1 + yp1**3 / 6 if nonlinear else yp1
        assert th1 == pytest.approx(expect, rel=1e-14)


def test_kernel_model(paper_flag_tiny, three: FlagSystem) -> None:
    km = three.kernel_model()
    assert isinstance(km, KernelModel)
    assert km._fields == (
        "scalars",
        "phi",
        "dphi",
        "ddphi",
        "w",
        "Phi",
        "B",
        "C",
        "lam4",
        "end_slopes",
        "end_coef",
        "tip",
        "tip_slope",
        "circuits",
        "layout",
        "trig_coef",
    )
    for name in km._fields:
        arr = getattr(km, name)
        assert isinstance(arr, np.ndarray), name
        want = np.int64 if name == "layout" else np.float64
        assert arr.dtype == want, name
    f = paper_flag_tiny
    np.testing.assert_allclose(
        km.scalars, [1 / f.u_star**2, f.added_mass, f.drag, 1.0, 1.0], rtol=1e-15
    )
    assert km.circuits.shape == (3, ROW)
    for k, c in enumerate(three.circuits):
        np.testing.assert_array_equal(km.circuits[k], pack(c))
    np.testing.assert_array_equal(km.layout, three.layout.offsets())
    b = three.basis
    assert km.phi.shape == (4, f.quad_nodes) and km.Phi.shape == (4, 4, f.quad_nodes)
    np.testing.assert_array_equal(km.lam4, b.lam4)
    np.testing.assert_array_equal(km.end_coef, b.end_coef)


def test_scalars_flags(make_paper_flag) -> None:
    lin = FlagSystem(make_paper_flag(n_modes=3, nonlinear=False, coupling="linear"))
    np.testing.assert_array_equal(lin.scalars()[3:], [0.0, 0.0])
    assert lin.kernel_model().circuits.shape == (0, ROW)
