"""The stability scan (model/stability.py): bad scan settings are refused."""

from __future__ import annotations

import dataclasses

import pytest

from piezoflag import critical_velocity


def test_stability_rejects_coarse_scan(paper_flag_tiny) -> None:
    flag = paper_flag_tiny
    with pytest.raises(ValueError, match="step"):
        critical_velocity(flag, step=0.5)
    with pytest.raises(Exception, match="already unstable"):
        critical_velocity(dataclasses.replace(flag), u_min=20.0)
