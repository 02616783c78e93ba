"""Solver options (params/options.py): SolverOptions splits into StepOptions
and CycleOptions and joins back; each part validates its fields."""

from __future__ import annotations

import dataclasses

import pytest

from piezoflag.params.options import CycleOptions, SolverOptions, StepOptions


def test_parts_cover_every_field_once() -> None:
    fields = {f.name for f in dataclasses.fields(SolverOptions)}
    assert set(StepOptions.FIELDS) | set(CycleOptions.FIELDS) == fields
    assert not set(StepOptions.FIELDS) & set(CycleOptions.FIELDS)
    assert {f.name for f in dataclasses.fields(StepOptions)} == set(StepOptions.FIELDS)
    assert {f.name for f in dataclasses.fields(CycleOptions)} == set(
        CycleOptions.FIELDS
    )


def test_defaults_agree() -> None:
    o = SolverOptions()
    assert o.step == StepOptions()
    assert o.cycle == CycleOptions()


@pytest.mark.parametrize(
    "kw",
    [
        {},
        {"dt": 0.01, "t_max": 50.0},
        {"dt": 0.2, "backend": "scipy", "rtol": 1e-6, "record_stride": 7},
        {
            "t_max": 300.0,
            "t_min": 300.0,
            "saturation_tol": 1e-3,
            "saturation_cycles": 2,
        },
        {"stationary_tol": 0.1, "stationary_window": 0, "average_cycles": 9},
        {"perturbation": 0.5, "blowup_amplitude": 2.0},
    ],
)
def test_from_parts_round_trip(kw: dict) -> None:
    o = SolverOptions(**kw)
    assert SolverOptions.from_parts(o.step, o.cycle) == o
    for name, val in kw.items():
        part = o.step if name in StepOptions.FIELDS else o.cycle
        assert getattr(part, name) == val


def test_from_parts_mixes_two_options() -> None:
    a = SolverOptions(dt=0.01, backend="scipy")
    b = SolverOptions(t_max=77.0, average_cycles=3)
    c = SolverOptions.from_parts(a.step, b.cycle)
    assert (c.dt, c.backend, c.t_max, c.average_cycles) == (0.01, "scipy", 77.0, 3)


@pytest.mark.parametrize(
    ("kw", "pattern"),
    [
        ({"dt": 0.0}, r"dt must be in \(0, 0.2\]"),
        ({"dt": 0.3}, r"dt must be in \(0, 0.2\]"),
        ({"backend": "cuda"}, "backend must be one of 'numba', 'scipy'"),
        ({"rtol": 1e-16}, r"rtol must be in \[1e-14, 0.01\]"),
        ({"record_stride": 0}, r"record_stride must be in \[1, 1000000\]"),
    ],
)
def test_step_options_validate(kw: dict, pattern: str) -> None:
    with pytest.raises(ValueError, match=pattern):
        StepOptions(**kw)


@pytest.mark.parametrize(
    ("kw", "pattern"),
    [
        ({"t_max": 0.0}, r"t_max must be in \(0, 1e\+07\]"),
        ({"t_max": 10.0}, r"t_min must be in \[0, 10\]"),  # default t_min = 40
        ({"t_min": -1.0}, r"t_min must be in"),
        ({"saturation_tol": 0.0}, r"saturation_tol must be in \(0, 1\]"),
        ({"saturation_cycles": 0}, r"saturation_cycles must be in \[1, 1000\]"),
        ({"stationary_tol": 2.0}, r"stationary_tol must be in \(0, 1\]"),
        ({"stationary_window": -1}, r"stationary_window must be in \[0, 10000\]"),
        ({"average_cycles": 0}, r"average_cycles must be in \[1, 1000\]"),
        ({"perturbation": 0.0}, r"perturbation must be in \(0, 1\]"),
        ({"blowup_amplitude": -1.0}, r"blowup_amplitude must be in \(0, inf\)"),
    ],
)
def test_cycle_options_validate(kw: dict, pattern: str) -> None:
    with pytest.raises(ValueError, match=pattern):
        CycleOptions(**kw)
    with pytest.raises(ValueError, match=pattern):
        SolverOptions(**kw)


def test_integer_fields_reject_floats() -> None:
    with pytest.raises(TypeError, match="record_stride must be an integer"):
        StepOptions(record_stride=2.0)  # type: ignore[arg-type]
    with pytest.raises(TypeError, match="saturation_cycles must be an integer"):
        CycleOptions(saturation_cycles=4.0)  # type: ignore[arg-type]


def test_frozen() -> None:
    for obj, name in (
        (SolverOptions(), "t_max"),
        (StepOptions(), "dt"),
        (CycleOptions(), "t_max"),
    ):
        with pytest.raises(dataclasses.FrozenInstanceError):
            setattr(obj, name, 1.0)
