"""Time-series metrics of the claims (paper/metrics.py) on synthetic records.

The prescribed-motion SSHI gain (claim C1) is checked against the sinusoidal
closed form and against the event-driven circuit integration of
:func:`piezoflag.circuits.prescribed.simulate_prescribed`; the post-switch
high-frequency ratio (claim C4) against records whose high-frequency content is
known to be concentrated after the switches or spread over the cycle.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from piezoflag.circuits.sshi import SSHICircuit, sshi_max_power_ratio
from piezoflag.circuits.standard import StandardCircuit
from piezoflag.paper.metrics import (
    extremum_onsets,
    harmonic_amplitudes,
    hf_power,
    post_switch_hf_ratio,
    prescribed_power,
    prescribed_sshi_gain,
    switch_onsets,
)

GAMMA = math.exp(-math.pi / 3.8)  # Q_i = 1.9
OMEGA = 1.1  # about the paper's flapping frequency (Fig. 2: omega = 1.126)
PERIOD = 2 * math.pi / OMEGA


def _record(fn, n_cycles: int, per_cycle: int, t0: float = 0.0):
    """Uniform samples of fn over whole cycles, both ends included."""
    t = t0 + np.linspace(0.0, n_cycles * PERIOD, n_cycles * per_cycle + 1)
    return t, fn(t)


def _flag_like(t):
    # first harmonic plus a 5 % third harmonic that flattens the peaks, about
    # as in the paper's large-amplitude cycle (Fig. 1d: |Theta_3/Theta_1| =
    # 0.049, which lowers the gain from 1.917 to 1.736)
    return 0.8 * np.sin(OMEGA * t) + 0.04 * np.sin(3 * OMEGA * t)


@pytest.mark.parametrize("gamma", [0.0, GAMMA, 0.8])
def test_prescribed_gain_of_a_sine_is_the_closed_form(gamma: float) -> None:
    """docs/model.md §5.5.4: a sine gives sshi_max_power_ratio(γ) (1.917 at
    Q_i = 1.9); tolerance 1e-7, the Brent search on ln β (xatol 1e-7) on an
    exact periodic solution. A phase offset and 3 cycles exercise the switch
    times."""
    t, th = _record(lambda t: 0.3 * np.sin(OMEGA * t + 1.0), 3, 211, t0=0.7)
    g = prescribed_sshi_gain(t, th, gamma, n_cycles=3)
    assert g == pytest.approx(sshi_max_power_ratio(gamma), rel=1e-7)


def test_prescribed_power_matches_the_event_driven_circuit() -> None:
    """The closed-form periodic power equals simulate_prescribed (DOP853,
    inversions at the located extrema of a spline) for a two-harmonic motion,
    standard and SSHI, at beta = 3. Tolerance 1e-4: the spline of 100 samples
    per cycle (measured agreement 4e-6)."""
    from piezoflag.circuits.motion import SampledMotion
    from piezoflag.circuits.prescribed import simulate_prescribed

    t, th = _record(_flag_like, 10, 100)
    motion = SampledMotion(t=t, theta=th)
    beta = 3.0
    ref_std = simulate_prescribed(StandardCircuit(alpha=1.0, beta=beta), motion)
    ref_sshi = simulate_prescribed(SSHICircuit(alpha=1.0, beta=beta, q_i=1.9), motion)
    t2, th2 = _record(_flag_like, 2, 200)
    p_std = prescribed_power(t2, th2, beta, n_cycles=2)
    p_sshi = prescribed_power(t2, th2, beta, n_cycles=2, inversion=GAMMA)
    assert p_std == pytest.approx(ref_std.power, rel=1e-4)
    assert p_sshi == pytest.approx(ref_sshi.power, rel=1e-4)


def test_third_harmonic_lowers_the_gain_and_truncation_recovers_the_sine() -> None:
    """C1's decomposition: with a 5 % third harmonic flattening the peaks the
    gain falls clearly below the sinusoidal 1.917 (by > 5 %: 1.74 with the
    paper's waveform's 1st and 3rd harmonics); keeping only the first harmonic
    gives the closed form back, and the harmonic amplitudes are read back
    exactly."""
    t, th = _record(_flag_like, 2, 300)
    full = prescribed_sshi_gain(t, th, GAMMA, n_cycles=2)
    first = prescribed_sshi_gain(t, th, GAMMA, n_cycles=2, harmonics=(1,))
    assert first == pytest.approx(sshi_max_power_ratio(GAMMA), rel=1e-7)
    assert full < 0.95 * first
    assert harmonic_amplitudes(t, th, n_cycles=2, orders=(1, 3, 5)) == pytest.approx(
        [0.8, 0.04, 0.0], abs=1e-12
    )


def test_prescribed_gain_needs_two_extrema_per_cycle() -> None:
    """A waveform with six extrema per cycle would make the SSHI law switch
    six times: the gain is refused with a ValueError naming the count."""
    t, th = _record(lambda t: np.sin(OMEGA * t) + 0.5 * np.sin(3 * OMEGA * t), 2, 200)
    with pytest.raises(ValueError, match="6 extrema per cycle"):
        prescribed_sshi_gain(t, th, GAMMA, n_cycles=2)
    with pytest.raises(ValueError, match="n_cycles"):
        prescribed_sshi_gain(t, th, GAMMA, n_cycles=0)


def test_hf_power_is_the_mean_square_above_the_cutoff() -> None:
    """Parseval: the mean of hf_power is the mean square of the harmonics above
    3f (here the 5th and 9th: (0.1² + 0.05²)/2); the 3rd harmonic is not above
    the cutoff, and the envelope of a single high harmonic is constant."""

    def fn(t):
        return (
            np.sin(OMEGA * t)
            + 0.3 * np.sin(3 * OMEGA * t)
            + 0.1 * np.sin(5 * OMEGA * t)
            + 0.05 * np.cos(9 * OMEGA * t)
        )

    t, x = _record(fn, 2, 256)
    p = hf_power(t, x, n_cycles=2)
    assert p.shape == (t.size - 1,)
    assert float(p.mean()) == pytest.approx((0.1**2 + 0.05**2) / 2, rel=1e-10)
    t, x = _record(lambda t: np.sin(OMEGA * t) + 0.1 * np.sin(7 * OMEGA * t), 2, 256)
    assert np.ptp(hf_power(t, x, n_cycles=2)) < 1e-12


N_SAMPLES = 1200  # two cycles, as the Fig. 3 series
#: θ extrema a quarter sample after samples 150, 450, ... so that each voltage
#: jump falls between two known samples
SHIFT = 0.25 * 2 * PERIOD / N_SAMPLES


def _sshi_record(burst: bool):
    """t, θ̇(L), v of a two-cycle SSHI-like record: v inverts at each extremum
    of θ = sin(ω(t − t_e)), t_e = T/4 + SHIFT; θ̇ carries a high-frequency part
    (the 23rd harmonic, as the simulated α = 0.5 run) either as bursts decaying
    after each switch or spread evenly over the cycle."""
    t = np.linspace(0.0, 2 * PERIOD, N_SAMPLES + 1)
    theta_dot = OMEGA * np.cos(OMEGA * (t - SHIFT))
    half = np.floor((t - PERIOD / 4 - SHIFT) / (PERIOD / 2))
    since = t - PERIOD / 4 - SHIFT - half * PERIOD / 2  # time since the last switch
    amp = np.exp(-since / (0.02 * PERIOD)) if burst else np.full(t.shape, 0.2)
    theta_dot = theta_dot + 0.05 * amp * np.sin(23 * OMEGA * t)
    v = (-1.0) ** half * (0.5 - 0.3 * since / PERIOD)
    return t, theta_dot, v


def test_switch_and_extremum_onsets() -> None:
    """The voltage jumps of the SSHI-like record are found once each, dated by
    the last sample before the jump (150, 450, 750, 1050 of 1200), and θ̇'s
    sign changes give the same phase for a load without switches."""
    t, _theta_dot, v = _sshi_record(burst=False)
    on = switch_onsets(v)
    assert on.tolist() == [150, 450, 750, 1050]
    assert switch_onsets(np.sin(OMEGA * t)).size == 0  # a smooth voltage
    assert extremum_onsets(np.cos(OMEGA * (t - SHIFT))).tolist() == on.tolist()


def test_post_switch_hf_ratio_localised_and_spread() -> None:
    """C4's measure: bursts decaying in 0.02 T after each switch put nearly
    all the high-frequency power in the 0.05 T windows (ratio > 10), a
    stationary high harmonic gives 1 (to 5 %: the windows hold whole beats of
    its envelope), and without onsets the ratio is undefined (NaN)."""
    t, td, v = _sshi_record(burst=True)
    on = switch_onsets(v)
    assert post_switch_hf_ratio(t, td, on, n_cycles=2, window=0.05) > 10.0
    t, td, v = _sshi_record(burst=False)
    r = post_switch_hf_ratio(t, td, switch_onsets(v), n_cycles=2, window=0.05)
    assert r == pytest.approx(1.0, abs=0.05)
    assert math.isnan(post_switch_hf_ratio(t, td, np.array([], dtype=int), n_cycles=2))
