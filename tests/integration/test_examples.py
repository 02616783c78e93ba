"""Every example runs, with a pinned scalar (scikit-fem's examples-as-tests)."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def _load(name: str):
    path = EXAMPLES / name / f"{name}.py"
    spec = importlib.util.spec_from_file_location(name, path)
    mod = importlib.util.module_from_spec(spec)
    assert spec.loader is not None
    spec.loader.exec_module(mod)
    return mod


def test_paper_point_example() -> None:
    """Pinned at N = 6: η_std = 1.569e-5 and SSHI/standard ratio 1.747 (±1 %;
    the ratio at these β values, not the optimum ratio)."""
    out = _load("paper_point").main(n_modes=6)
    assert out["standard"] == pytest.approx(1.569e-5, rel=0.01)
    assert out["ratio"] == pytest.approx(1.747, rel=0.01)


def test_table2_device_example() -> None:
    """Pinned at N = 6: the Table 2 device harvests 0.036 mW at 20.9 Hz (±2 %)."""
    si = _load("table2_device").main(n_modes=6)
    assert si["power_mw"] == pytest.approx(0.0362, rel=0.02)
    assert si["frequency_hz"] == pytest.approx(20.9, rel=0.02)
    assert si["resistance_ohm"] == pytest.approx(1e6)
