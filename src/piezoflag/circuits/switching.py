"""The switching law shared by every switched circuit: trigger, alternation, lock-out,
hysteresis and delay options."""

from __future__ import annotations

from typing import Any, Literal

from piezoflag.errors import check_range
from piezoflag.params.validate import check_choice

__all__ = ["Trigger", "check_switch_options"]

Trigger = Literal["theta", "voltage"]


def check_switch_options(c: Any) -> None:
    check_choice("trigger", c.trigger, ("theta", "voltage"))
    check_range("switch_delay", c.switch_delay, low=0.0, high=1e3)
    check_range("lockout", c.lockout, low=0.0, high=1e3)
    check_range(
        "hysteresis",
        c.hysteresis,
        low=0.0,
        high=1.0,
        high_open=True,
        hint="fraction of the last peak-to-peak swing a new extremum must exceed.",
    )
