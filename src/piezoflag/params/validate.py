"""Validation helpers for parameter objects: integers, choices, booleans.

Ranges of real numbers are checked by :func:`piezoflag.errors.check_range`.
"""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["check_bool", "check_choice", "check_int"]


def check_int(name: str, value: Any, low: int, high: int) -> int:
    if isinstance(value, np.integer):
        value = int(value)
    if isinstance(value, bool) or not isinstance(value, int):
        raise TypeError(
            f"{name} must be an integer (got {name}={value!r} of type "
            f"{type(value).__name__})."
        )
    if not low <= value <= high:
        raise ValueError(f"{name} must be in [{low}, {high}] (got {name}={value}).")
    return value


def check_choice(name: str, value: Any, choices: tuple[str, ...]) -> str:
    if value not in choices:
        raise ValueError(
            f"{name} must be one of {', '.join(map(repr, choices))} "
            f"(got {name}={value!r})."
        )
    return str(value)


def check_bool(name: str, value: Any) -> bool:
    if not isinstance(value, bool):
        raise TypeError(f"{name} must be True or False (got {name}={value!r}).")
    return value
