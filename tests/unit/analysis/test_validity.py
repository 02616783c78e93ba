"""The cubic model's validity rule, calibrated on the validity map
(docs/full_model.md §7), and the measured check."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import piezoflag as pf
from piezoflag.analysis.feedback import ResultWarning
from piezoflag.analysis.validity import (
    CALIBRATION,
    VALIDITY_TOL,
    amplitude_limit,
    estimated_amplitude_error,
)


def test_calibration_is_monotone_and_near_4a2() -> None:
    """The map's α = 0 row rises monotonically and starts as ≈ 4A² (the
    prototype's truncation estimate, FULL_MODEL.md §3)."""
    a, e = map(np.array, CALIBRATION)
    assert np.all(np.diff(a) > 0) and np.all(np.diff(e) > 0)
    assert e[2] / a[2] ** 2 == pytest.approx(4.0, rel=0.05)
    assert estimated_amplitude_error(0.0) == 0.0
    assert math.isnan(estimated_amplitude_error(math.nan))
    # beyond the map: linear extrapolation, still increasing
    assert estimated_amplitude_error(0.9) > estimated_amplitude_error(0.7187)


def test_limit_at_tolerance() -> None:
    assert estimated_amplitude_error(amplitude_limit(VALIDITY_TOL)) == pytest.approx(
        VALIDITY_TOL
    )


def test_paper_point_flagged_by_rule(paper_flag_small) -> None:
    """At the paper's point the cubic cycle (A ≈ 0.71) is outside the rule:
    estimated +58 % in A against the full model."""
    with pytest.warns(ResultWarning, match="validity"):
        lc = pf.limit_cycle(paper_flag_small, ())
    assert not lc.valid
    v = lc.to_dict()["validity"]
    assert v["method"] == "rule"
    assert v["estimated_rel_amplitude"] == pytest.approx(0.58, abs=0.03)
    assert "estimated" in lc.message and "full" in lc.message


def test_near_threshold_valid() -> None:
    """Near threshold (A ≈ 0.05) the cubic cycle is valid by the rule."""
    flag = pf.FlagParams(u_star=12.72, m_star=0.67, h_star=0.3, n_modes=6)
    lc = pf.limit_cycle(flag, (), pf.SolverOptions(t_max=3000.0))
    assert lc.amplitude < amplitude_limit()
    assert lc.valid


def test_validity_argument_checked(paper_flag_small) -> None:
    with pytest.raises(ValueError, match="validity must be 'rule' or 'measured'"):
        pf.limit_cycle(paper_flag_small, (), validity="guess")


def test_measured_check_with_cubic_only_options(paper_flag_small) -> None:
    """``validity="measured"`` after a cubic run with the Lawson step and the
    geometric stop rule (docs/speed.md §5, §6): the full-model run takes its
    own scheme and count rule instead of refusing the cubic-only options (it
    raised ``scheme must be 'rk4' for the full model`` before), and measures
    the same +58 % in A as the default check (docs/full_model.md table 7.1;
    tolerance 0.03, the spread of that number over N and Δt)."""
    flag = dataclasses.replace(paper_flag_small, n_nodes=12)
    opts = pf.SolverOptions(scheme="lawson", saturation_rule="geometric")
    with pytest.warns(ResultWarning, match="validity"):
        lc = pf.limit_cycle(flag, (), opts, validity="measured")
    v = lc.to_dict()["validity"]
    assert v["method"] == "measured" and v["full_status"] == "SATURATED"
    assert v["rel_amplitude"] == pytest.approx(0.58, abs=0.03)
    assert not lc.valid
