"""Validation helpers for parameter objects: integers, choices, booleans.

Ranges of real numbers are checked by :func:`piezoflag.errors.check_range`.
Every helper returns the value as a plain Python object (``int``, ``str``,
``bool``), so NumPy scalars given by a caller (``np.int64(4)``,
``np.bool_(True)``, ``np.str_("sshi")``) never reach ``to_dict()`` or JSON;
parameter classes store what the helper returns.
"""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["check_bool", "check_choice", "check_int"]


def check_int(name: str, value: Any, low: int, high: int) -> int:
    """Return ``value`` as an ``int`` in ``[low, high]``, or raise.

    Examples
    --------
    >>> type(check_int("n_modes", np.int64(4), 1, 20))
    <class 'int'>
    """
    if isinstance(value, np.integer):
        value = int(value)
    if isinstance(value, bool) or not isinstance(value, int):
        raise TypeError(
            f"{name} must be an integer in [{low}, {high}] (got {name}={value!r} of "
            f"type {type(value).__name__})."
        )
    if not low <= value <= high:
        raise ValueError(f"{name} must be in [{low}, {high}] (got {name}={value}).")
    return int(value)


def check_choice(name: str, value: Any, choices: tuple[str, ...]) -> str:
    """Return ``value`` as a ``str`` among ``choices``, or raise ``ValueError``.

    Examples
    --------
    >>> check_choice("trigger", np.str_("theta"), ("theta", "voltage"))
    'theta'
    """
    if not isinstance(value, str) or value not in choices:
        kind = "" if isinstance(value, str) else f" of type {type(value).__name__}"
        raise ValueError(
            f"{name} must be one of {', '.join(map(repr, choices))} "
            f"(got {name}={value!r}{kind})."
        )
    return str(value)


def check_bool(name: str, value: Any) -> bool:
    """Return ``value`` as a ``bool`` (``np.bool_`` accepted), or raise ``TypeError``.

    Examples
    --------
    >>> check_bool("nonlinear", np.bool_(False))
    False
    """
    if isinstance(value, np.bool_):
        value = bool(value)
    if not isinstance(value, bool):
        raise TypeError(
            f"{name} must be True or False (got {name}={value!r} of type "
            f"{type(value).__name__})."
        )
    return value
