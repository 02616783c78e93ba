"""Piezoelectric coupling (model/piezo.py): the compiled electrode kernels
equal the NumPy twin (1e-12) and ġ_p is the time derivative of g_p."""

from __future__ import annotations

import numpy as np
import pytest

from piezoflag.circuits.electrode import ElectrodePair
from piezoflag.circuits.standard import StandardCircuit
from piezoflag.model.galerkin import build_basis
from piezoflag.model.piezo import electrode_numpy, electrode_rates, electrode_terms

RTOL = 1e-12
LOAD = StandardCircuit(alpha=0.1, beta=1.0)
N = 6


def _basis():
    return build_basis(
        N,
        [
            ElectrodePair(s_minus=0.0, s_plus=0.45, circuit=LOAD),
            ElectrodePair(s_minus=0.45, s_plus=1.0, circuit=LOAD),
            ElectrodePair(segments=((0.1, 0.4, 1.0), (0.6, 0.9, -1.0)), circuit=LOAD),
        ],
    )


def _compiled(b, q, qd, cubic):
    ne, npair = b.end_slopes.shape[0], b.end_coef.shape[0]
    ends = np.zeros(3 * ne)
    D = np.full((npair, N), np.nan)  # the kernel must overwrite every entry
    aux = np.zeros(6 * npair)
    electrode_terms(q, qd, b.end_slopes, b.end_coef, cubic, ends, D, aux, b.trig_coef)
    return ends, D, aux


@pytest.mark.parametrize("cubic", [True, False])
@pytest.mark.parametrize("scale", [0.01, 0.3, 1.0])
def test_electrode_terms_match_numpy(cubic: bool, scale: float) -> None:
    rng = np.random.default_rng(0)
    b = _basis()
    npair, ne = b.end_coef.shape
    for _ in range(3):
        q, qd = scale * rng.standard_normal(N), scale * rng.standard_normal(N)
        ends, D, aux = _compiled(b, q, qd, cubic)
        ref = electrode_numpy(b.end_slopes, b.end_coef, cubic, q, qd)
        assert ref["D"].shape == (npair, N)
        assert ref["g"].shape == ref["dtheta"].shape == (npair,)
        tol = RTOL * np.abs(ref["D"]).max()
        np.testing.assert_allclose(D, ref["D"], rtol=RTOL, atol=tol)
        np.testing.assert_allclose(aux[:npair], ref["g"], rtol=RTOL, atol=tol)
        np.testing.assert_allclose(
            aux[2 * npair : 3 * npair], ref["dtheta"], rtol=RTOL, atol=RTOL * scale
        )
        # the "pair" trigger's block repeats the pair's own Δθ_p and g_p (to
        # rounding: fastmath may reassociate the two loops differently)
        np.testing.assert_allclose(aux[3 * npair : 4 * npair], aux[:npair], rtol=1e-14)
        np.testing.assert_allclose(
            aux[5 * npair :], aux[2 * npair : 3 * npair], rtol=1e-14, atol=1e-300
        )
        # the end values: y'_e, the factor 1 + ½y'_e² (or 1), ẏ'_e
        ype = b.end_slopes @ q
        np.testing.assert_allclose(ends[:ne], ype, rtol=RTOL, atol=1e-15)
        fac = 1.0 + 0.5 * ype**2 if cubic else np.ones(ne)
        np.testing.assert_allclose(ends[ne : 2 * ne], fac, rtol=RTOL)
        np.testing.assert_allclose(
            ends[2 * ne :], b.end_slopes @ qd, rtol=RTOL, atol=1e-15
        )


def test_linear_coupling_is_the_small_amplitude_limit() -> None:
    """With coupling="linear", D_p = χ_p and Δθ_p = χ_p·q."""
    rng = np.random.default_rng(0)
    b = _basis()
    q, qd = rng.standard_normal(N), rng.standard_normal(N)
    ref = electrode_numpy(b.end_slopes, b.end_coef, False, q, qd)
    chi = b.linear_coupling()
    np.testing.assert_allclose(ref["D"], chi, rtol=1e-14)
    np.testing.assert_allclose(ref["dtheta"], chi @ q, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(ref["g"], chi @ qd, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("cubic", [True, False])
def test_electrode_rates_is_the_derivative_of_g(cubic: bool) -> None:
    """ġ_p = Σ_e c_pe[(1 + ½y'_e²) ÿ'_e + y'_e ẏ'_e²] (cubic) matches the
    formula to 1e-12 and a central difference of g_p along
    q(t) = q + t q̇ + ½t² q̈ to 1e-7."""
    rng = np.random.default_rng(0)
    b = _basis()
    npair = b.end_coef.shape[0]
    q, qd, qdd = (0.3 * rng.standard_normal(N) for _ in range(3))
    ends, _, aux = _compiled(b, q, qd, cubic)
    electrode_rates(qdd, b.end_slopes, b.end_coef, cubic, ends, aux, b.trig_coef)
    gd = aux[npair : 2 * npair]
    np.testing.assert_allclose(aux[4 * npair : 5 * npair], gd, rtol=1e-14)
    ype, ydpe, yddpe = (b.end_slopes @ v for v in (q, qd, qdd))
    if cubic:
        formula = b.end_coef @ ((1.0 + 0.5 * ype**2) * yddpe + ype * ydpe**2)
    else:
        formula = b.end_coef @ yddpe
    np.testing.assert_allclose(
        gd, formula, rtol=RTOL, atol=RTOL * np.abs(formula).max()
    )

    def g_at(t: float) -> np.ndarray:
        qq, vv = q + t * qd + 0.5 * t * t * qdd, qd + t * qdd
        return electrode_numpy(b.end_slopes, b.end_coef, cubic, qq, vv)["g"]

    h = 1e-5
    fd = (g_at(h) - g_at(-h)) / (2 * h)
    np.testing.assert_allclose(gd, fd, rtol=1e-7, atol=1e-7 * np.abs(fd).max())


@pytest.mark.parametrize("cubic", [True, False])
def test_tip_trigger_reads_the_tip_angle(cubic: bool) -> None:
    """trigger="tip" (docs/model.md §5.4): the trigger block holds θ(1), its
    rate and acceleration, while the pair's own Δθ_p block is unchanged; the
    tip end s = 1 is added to the ends when no pair reaches it."""
    from piezoflag.circuits.sshi import SSHICircuit

    tip = SSHICircuit(alpha=0.1, beta=3.0, trigger="tip")
    b = build_basis(N, [ElectrodePair(s_minus=0.325, s_plus=0.825, circuit=tip)])
    assert b.end_slopes.shape[0] == 3  # 0.825, 0.325 and the tip
    np.testing.assert_array_equal(b.trig_coef, [[0.0, 0.0, 1.0]])
    np.testing.assert_array_equal(b.end_coef, [[1.0, -1.0, 0.0]])
    rng = np.random.default_rng(1)
    q, qd, qdd = (0.3 * rng.standard_normal(N) for _ in range(3))
    ends, _, aux = _compiled(b, q, qd, cubic)
    electrode_rates(qdd, b.end_slopes, b.end_coef, cubic, ends, aux, b.trig_coef)
    ytip, ydtip, yddtip = (b.tip_slope @ v for v in (q, qd, qdd))
    th = ytip + ytip**3 / 6 if cubic else ytip
    fac = 1 + 0.5 * ytip**2 if cubic else 1.0
    rate = fac * ydtip
    acc = fac * yddtip + (ytip * ydtip**2 if cubic else 0.0)
    np.testing.assert_allclose(aux[3:6], [rate, acc, th], rtol=1e-12)
    pair = electrode_numpy(b.end_slopes, b.end_coef, cubic, q, qd)
    np.testing.assert_allclose(aux[[0, 2]], [pair["g"][0], pair["dtheta"][0]])
    # a full-length pair: θ(1) − θ(0) = θ(1), the two triggers are one signal
    full = build_basis(N, [ElectrodePair(circuit=tip)])
    _, _, a_full = _compiled(full, q, qd, cubic)
    np.testing.assert_allclose(a_full[3:6:2], a_full[0:3:2], rtol=1e-14)
