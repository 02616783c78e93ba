"""A circuit as an affine hybrid automaton (circuits/hybrid.py).

The packed row is the only thing the compiled kernels read, so its layout is
pinned here offset by offset; the compiled evaluators ``flow``, ``quadratic``
and ``jump`` must equal NumPy evaluations of the same matrices (``flow_numpy``,
``powers_numpy``, z⁺ = R (v, j, 1), z⁻ᵀ J z⁻) on random inputs, in every mode
of the three registered circuits' automata, to 1e-12 relative.
"""

from __future__ import annotations

import numpy as np
import pytest

from piezoflag.circuits import hybrid as hy
from piezoflag.circuits.hybrid import (
    GUARD_CROSS,
    GUARD_RETURN,
    GUARD_TRIGGER,
    MAX_MODES,
    MAX_TRANSITIONS,
    ROW,
    HybridCircuit,
    SwitchLaw,
    Transition,
    flow,
    flow_numpy,
    jump,
    pack,
    powers_numpy,
    quadratic,
)
from piezoflag.circuits.sshi import SSHICircuit
from piezoflag.circuits.sshi_rlc import SSHIRLCCircuit
from piezoflag.circuits.standard import StandardCircuit

RTOL = 1e-12

CIRCUITS = {
    "standard": StandardCircuit(alpha=0.065, beta=0.9),
    "sshi": SSHICircuit(alpha=0.065, beta=3.0, q_i=1.9),
    "sshi-rlc": SSHIRLCCircuit(alpha=0.065, beta=3.0, q_i=1.9, gamma=180.0),
}


def _automaton(kind: str) -> HybridCircuit:
    return CIRCUITS[kind].hybrid(u_star=14.5, ell=0.5)


def _random_circuit(rng: np.random.Generator) -> HybridCircuit:
    """A full automaton: 3 modes, 8 transitions of the three guards, every
    matrix entry random (a trigger's condition reads (v, j, 1) only)."""
    m = MAX_MODES
    guards = (GUARD_TRIGGER, GUARD_RETURN, GUARD_CROSS)

    def signal(guard: int) -> np.ndarray:
        a = rng.standard_normal(4)
        if guard == GUARD_TRIGGER:
            a[2] = 0.0
        return a

    trs = tuple(
        Transition(
            source=k % m,
            target=(k + 1) % m,
            guard=guards[k % 3],
            signal=signal(guards[k % 3]),
            reset=rng.standard_normal((2, 3)),
            jump_loss=rng.standard_normal((3, 3)),
            jump_harvest=rng.standard_normal((3, 3)),
        )
        for k in range(MAX_TRANSITIONS)
    )
    return HybridCircuit(
        kind="random",
        modes=("a", "b", "c"),
        coupling=0.123,
        ell=0.456,
        flow=rng.standard_normal((m, 2, 4)),
        harvest=rng.standard_normal((m, 4, 4)),
        loss=rng.standard_normal((m, 4, 4)),
        max_step=np.array([np.inf, 0.01, 0.002]),
        transitions=trs,
        switch=SwitchLaw(trigger="voltage", delay=0.25, lockout=0.5, hysteresis=0.3),
    )


def _close(a: float, b: float) -> bool:
    return abs(a - b) <= RTOL * max(abs(a), abs(b), 1.0)


# -- layout -------------------------------------------------------------------


def test_documented_offsets() -> None:
    """The offsets follow from the block sizes (2×4 flow, 4×4 forms, 3 modes,
    31-float transition records), with no gap and no overlap."""
    assert hy.C_FLOW == hy.C_NTRANS + 1 == 9
    assert hy.C_HARV == hy.C_FLOW + MAX_MODES * 2 * 4
    assert hy.C_LOSS == hy.C_HARV + MAX_MODES * 16
    assert hy.C_MAXSTEP == hy.C_LOSS + MAX_MODES * 16
    assert hy.C_TRANS == hy.C_MAXSTEP + MAX_MODES
    assert ROW == hy.C_TRANS + MAX_TRANSITIONS * hy.T_LEN == 132 + 8 * 31
    # a transition record: 3 ints, signal (4), reset (6), J_loss (9), J_harv (9)
    assert (hy.T_SOURCE, hy.T_TARGET, hy.T_GUARD) == (0, 1, 2)
    assert hy.T_RESET == hy.T_SIGNAL + 4
    assert hy.T_JLOSS == hy.T_RESET + 6
    assert hy.T_JHARV == hy.T_JLOSS + 9
    assert hy.T_LEN == hy.T_JHARV + 9


def test_pack_round_trip_full_automaton() -> None:
    """Every field of a 3-mode, 4-transition automaton lands at its offset."""
    rng = np.random.default_rng(0)
    c = _random_circuit(rng)
    row = pack(c)
    assert row.shape == (ROW,) and row.dtype == np.float64
    assert row[hy.C_NMODES] == 3
    assert row[hy.C_KC] == 0.123
    assert row[hy.C_ELL] == 0.456
    assert row[hy.C_SWITCHED] == 1.0
    assert row[hy.C_TRIG] == hy.TRIGGER_CODES["voltage"] == 1
    assert (row[hy.C_DELAY], row[hy.C_LOCK], row[hy.C_HYST]) == (0.25, 0.5, 0.3)
    assert row[hy.C_NTRANS] == MAX_TRANSITIONS
    np.testing.assert_array_equal(
        row[hy.C_FLOW : hy.C_HARV].reshape(3, 2, 4), c.flow, strict=True
    )
    np.testing.assert_array_equal(
        row[hy.C_HARV : hy.C_LOSS].reshape(3, 4, 4), c.harvest
    )
    np.testing.assert_array_equal(
        row[hy.C_LOSS : hy.C_MAXSTEP].reshape(3, 4, 4), c.loss
    )
    np.testing.assert_array_equal(row[hy.C_MAXSTEP : hy.C_TRANS], c.max_step)
    for k, tr in enumerate(c.transitions):
        rec = row[hy.C_TRANS + k * hy.T_LEN : hy.C_TRANS + (k + 1) * hy.T_LEN]
        assert (rec[hy.T_SOURCE], rec[hy.T_TARGET], rec[hy.T_GUARD]) == (
            tr.source,
            tr.target,
            tr.guard,
        )
        np.testing.assert_array_equal(rec[hy.T_SIGNAL : hy.T_RESET], tr.signal)
        np.testing.assert_array_equal(
            rec[hy.T_RESET : hy.T_JLOSS].reshape(2, 3), tr.reset
        )
        np.testing.assert_array_equal(
            rec[hy.T_JLOSS : hy.T_JHARV].reshape(3, 3), tr.jump_loss
        )
        np.testing.assert_array_equal(
            rec[hy.T_JHARV : hy.T_LEN].reshape(3, 3), tr.jump_harvest
        )


@pytest.mark.parametrize("kind", sorted(CIRCUITS))
def test_pack_registered_circuits(kind: str) -> None:
    """Unused modes and transitions stay zero; unused max steps are inf."""
    c = _automaton(kind)
    row = pack(c)
    m, nt = len(c.modes), len(c.transitions)
    assert row[hy.C_NMODES] == m and row[hy.C_NTRANS] == nt
    assert row[hy.C_KC] == pytest.approx(0.065 / 14.5, rel=1e-15)
    assert row[hy.C_ELL] == 0.5
    assert row[hy.C_SWITCHED] == (1.0 if kind != "standard" else 0.0)
    np.testing.assert_array_equal(
        row[hy.C_FLOW : hy.C_FLOW + m * 8].reshape(m, 2, 4), c.flow
    )
    assert not np.any(row[hy.C_FLOW + m * 8 : hy.C_HARV])
    assert not np.any(row[hy.C_HARV + m * 16 : hy.C_LOSS])
    assert not np.any(row[hy.C_LOSS + m * 16 : hy.C_MAXSTEP])
    np.testing.assert_array_equal(row[hy.C_MAXSTEP : hy.C_MAXSTEP + m], c.max_step)
    assert np.all(np.isinf(row[hy.C_MAXSTEP + m : hy.C_TRANS]))
    assert not np.any(row[hy.C_TRANS + nt * hy.T_LEN :])
    if kind == "standard":  # no switching law: its slots stay zero
        assert not np.any(row[hy.C_SWITCHED : hy.C_NTRANS + 1])
    else:
        law = CIRCUITS[kind]
        assert row[hy.C_TRIG] == 0  # "theta"
        assert row[hy.C_HYST] == law.hysteresis == 0.5
        assert row[hy.C_DELAY] == law.switch_delay
        assert row[hy.C_LOCK] == law.lockout


# -- compiled evaluators vs NumPy ----------------------------------------------


@pytest.mark.parametrize("kind", sorted(CIRCUITS))
def test_flow_matches_numpy(kind: str) -> None:
    rng = np.random.default_rng(0)
    c = _automaton(kind)
    row = pack(c)
    for mode in range(len(c.modes)):
        for _ in range(20):
            v, j, g = rng.standard_normal(3)
            got = flow(row, mode, v, j, g)
            ref = flow_numpy(c, mode, np.array([v, j]), g)
            assert ref.shape == (2,)
            assert _close(got[0], ref[0]) and _close(got[1], ref[1]), (mode, got, ref)
            np.testing.assert_allclose(
                ref, c.flow_matrix(mode) @ [v, j, g, 1.0], rtol=RTOL
            )


@pytest.mark.parametrize("kind", sorted(CIRCUITS))
def test_quadratic_matches_powers_numpy(kind: str) -> None:
    rng = np.random.default_rng(0)
    c = _automaton(kind)
    row = pack(c)
    for mode in range(len(c.modes)):
        for _ in range(20):
            v, j, g = rng.standard_normal(3)
            harv, loss = powers_numpy(c, mode, np.array([v, j]), g)
            assert _close(quadratic(row, hy.C_HARV, mode, v, j, g), harv)
            assert _close(quadratic(row, hy.C_LOSS, mode, v, j, g), loss)


def test_evaluators_on_random_full_automaton() -> None:
    """Non-symmetric forms, affine terms and every mode/transition slot."""
    rng = np.random.default_rng(0)
    c = _random_circuit(rng)
    row = pack(c)
    for _ in range(20):
        v, j, g = rng.standard_normal(3)
        z, w = np.array([v, j]), np.array([v, j, g, 1.0])
        for mode in range(3):
            got = flow(row, mode, v, j, g)
            ref = c.flow[mode] @ w
            assert _close(got[0], ref[0]) and _close(got[1], ref[1])
            harv, loss = powers_numpy(c, mode, z, g)
            assert _close(harv, w @ c.harvest[mode] @ w)
            assert _close(quadratic(row, hy.C_HARV, mode, v, j, g), harv)
            assert _close(quadratic(row, hy.C_LOSS, mode, v, j, g), loss)
        u = np.array([v, j, 1.0])
        for k, tr in enumerate(c.transitions):
            vn, jn, lost, got_h = jump(row, k, v, j)
            zn = tr.reset @ u
            assert _close(vn, zn[0]) and _close(jn, zn[1])
            assert _close(lost, u @ tr.jump_loss @ u)
            assert _close(got_h, u @ tr.jump_harvest @ u)
            assert (lost, got_h) == pytest.approx(tr.energies(v, j), rel=RTOL)


@pytest.mark.parametrize("kind", ["sshi", "sshi-rlc"])
def test_jump_matches_numpy(kind: str) -> None:
    rng = np.random.default_rng(0)
    c = _automaton(kind)
    row = pack(c)
    for k, tr in enumerate(c.transitions):
        for _ in range(20):
            v, j = rng.standard_normal(2)
            u = np.array([v, j, 1.0])
            vn, jn, lost, harv = jump(row, k, v, j)
            zn = tr.reset @ u
            assert _close(vn, zn[0]) and _close(jn, zn[1])
            assert _close(lost, u @ tr.jump_loss @ u)
            assert _close(harv, u @ tr.jump_harvest @ u)


def test_sshi_jump_is_the_inversion() -> None:
    """v → −γv dissipating ½ℓ(1 − γ²)v², j unchanged (docs/model.md (5.3))."""
    circ = CIRCUITS["sshi"]
    row = pack(_automaton("sshi"))
    gam = circ.gamma_inv
    vn, jn, lost, harv = jump(row, 0, 2.0, 0.7)
    assert vn == pytest.approx(-gam * 2.0, rel=1e-15)
    assert jn == 0.7
    assert lost == pytest.approx(0.5 * 0.5 * (1 - gam**2) * 4.0, rel=1e-14)
    assert harv == 0.0


def test_rlc_transitions_clear_the_current() -> None:
    """Closing and opening the resolved switch keep v and set j = 0; the return
    guard watches j (signal (0, 1, 0, 0))."""
    c = _automaton("sshi-rlc")
    row = pack(c)
    close, open_ = c.transitions
    assert (close.source, close.target, close.guard) == (0, 1, GUARD_TRIGGER)
    assert (open_.source, open_.target, open_.guard) == (1, 0, GUARD_RETURN)
    np.testing.assert_array_equal(open_.signal, [0.0, 1.0, 0.0, 0.0])
    for k in (0, 1):
        assert jump(row, k, 1.5, -0.3) == (1.5, 0.0, 0.0, 0.0)


# -- construction errors ---------------------------------------------------------


def _kwargs(m: int = 1) -> dict:
    return dict(
        kind="bad",
        modes=tuple(f"m{k}" for k in range(m)),
        coupling=0.1,
        ell=1.0,
        flow=np.zeros((m, 2, 4)),
        harvest=np.zeros((m, 4, 4)),
        loss=np.zeros((m, 4, 4)),
        max_step=np.full(m, np.inf),
    )


@pytest.mark.parametrize(
    ("name", "bad", "shape"),
    [
        ("flow", np.zeros((1, 4, 2)), r"\(1, 2, 4\)"),
        ("flow", np.zeros((2, 2, 4)), r"\(1, 2, 4\)"),
        ("harvest", np.zeros((1, 4)), r"\(1, 4, 4\)"),
        ("loss", np.zeros((1, 3, 3)), r"\(1, 4, 4\)"),
        ("max_step", np.zeros(2), r"\(1,\)"),
        ("max_step", 0.1, r"\(1,\)"),
    ],
)
def test_post_init_shape_errors_name_the_field(name: str, bad, shape: str) -> None:
    with pytest.raises(ValueError, match=rf"^bad: {name} must have shape {shape}"):
        HybridCircuit(**{**_kwargs(), name: bad})


def test_post_init_mode_and_transition_counts() -> None:
    HybridCircuit(**_kwargs(MAX_MODES))  # the largest automaton is accepted
    with pytest.raises(ValueError, match=r"1 to 3 modes \(got 0\)"):
        HybridCircuit(**_kwargs(0))
    with pytest.raises(ValueError, match=r"1 to 3 modes \(got 4\)"):
        HybridCircuit(**_kwargs(4))
    tr = Transition(source=0, target=0, guard=GUARD_TRIGGER)
    with pytest.raises(ValueError, match=r"at most 8 transitions \(got 9\)"):
        HybridCircuit(**_kwargs(), transitions=(tr,) * 9)


def test_transition_checks() -> None:
    """A (2, 2) jump form is the (3, 3) one on (v, j, 1) with a zero last row and
    column; a trigger's condition may not read g; unknown guards are refused."""
    tr = Transition(
        source=0,
        target=0,
        guard=GUARD_TRIGGER,
        jump_loss=np.eye(2),
        signal=[1, 0, 0, 0],
    )
    np.testing.assert_array_equal(tr.jump_loss, np.diag([1.0, 1.0, 0.0]))
    assert tr.energies(2.0, 3.0) == (13.0, 0.0)
    with pytest.raises(ValueError, match=r"reads \(v, j, 1\) only"):
        Transition(source=0, target=0, guard=GUARD_TRIGGER, signal=[0, 0, 1.0, 0])
    with pytest.raises(ValueError, match=r"guard must be"):
        Transition(source=0, target=0, guard=7)
    with pytest.raises(ValueError, match=r"jump_harvest must have shape"):
        Transition(source=0, target=0, guard=GUARD_CROSS, jump_harvest=np.eye(4))


def test_switch_law_trigger_names() -> None:
    """The old name "theta" is read as "pair"; unknown triggers are refused."""
    assert SwitchLaw(trigger="theta").trigger == "pair"
    assert SwitchLaw(trigger="tip").trigger == "tip"
    with pytest.raises(ValueError, match=r"trigger must be one of 'pair', 'tip'"):
        SwitchLaw(trigger="current")


def test_defaults_and_properties() -> None:
    c = HybridCircuit(**_kwargs())
    assert not c.is_switched
    np.testing.assert_array_equal(c.energy, np.zeros((2, 2)))
    assert c.transitions == ()
    tr = Transition(source=0, target=0, guard=GUARD_TRIGGER)
    np.testing.assert_array_equal(tr.reset, [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    np.testing.assert_array_equal(tr.signal, np.zeros(4))
    assert SwitchLaw() == SwitchLaw(
        trigger="pair", delay=0.0, lockout=0.0, hysteresis=0.5
    )
    assert _automaton("sshi").is_switched and _automaton("sshi-rlc").is_switched
    assert not _automaton("standard").is_switched
    fm = _automaton("sshi-rlc").flow_matrix(1)
    assert fm.shape == (2, 4) and fm.dtype == np.float64
    assert fm[1, 0] == pytest.approx(180.0**2)  # dj/dt = Γ² v − 2ζΓ j
