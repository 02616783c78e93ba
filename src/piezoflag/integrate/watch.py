"""Watching a compiled time loop while it runs, for a progress bar.

A compiled loop cannot call Python back, and chunking it in simulated time
would change its step grid and its cycle detection (a result is then no
longer the same to the bit). Instead, when a watcher is attached
(:func:`watching`), :func:`run_watched` runs the loop, unchanged, in a
worker thread (the two top-level loops are compiled ``nogil``), and the
calling thread reads the time of the latest sample the loop has written to
its ring ``rec_t`` and reports it. Nothing is watched unless a watcher is
attached: the default path calls the loop directly, as before.
"""

from __future__ import annotations

import contextlib
import contextvars
import threading
from collections.abc import Callable, Iterator
from typing import Any

import numpy as np

__all__ = ["POLL_S", "Watcher", "run_watched", "watched", "watching"]

#: A watcher: called with (simulated time reached, t_max).
Watcher = Callable[[float, float], None]
#: Seconds between two readings of the loop's clock.
POLL_S = 0.1

_WATCHER: contextvars.ContextVar[Watcher | None] = contextvars.ContextVar(
    "piezoflag_loop_watcher", default=None
)


@contextlib.contextmanager
def watching(watcher: Watcher | None) -> Iterator[None]:
    """Report the simulated time of every compiled loop run in this context
    to ``watcher(t, t_max)`` (``None``: nothing is watched).

    Examples
    --------
    >>> seen = []
    >>> with watching(lambda t, t_max: seen.append((t, t_max))):
    ...     run_watched(lambda: 7, np.array([0.0, 1.0]), 2.0)
    7
    >>> seen[-1]
    (2.0, 2.0)
    """
    token = _WATCHER.set(watcher)
    try:
        yield
    finally:
        _WATCHER.reset(token)


def watched() -> bool:
    """Whether a watcher is attached in this context (a loop then runs in a
    worker thread, so it must release the GIL)."""
    return _WATCHER.get() is not None


def run_watched(call: Callable[[], Any], rec_t: np.ndarray, t_max: float) -> Any:
    """``call()`` (a compiled loop writing sample times into ``rec_t``), with
    its progress reported to the watcher of the context, if any.

    The loop's inputs and outputs are the same whether it is watched or not:
    only the thread that runs it differs. The watcher is last called with
    ``t = t_max`` once the loop has returned.
    """
    watcher = _WATCHER.get()
    if watcher is None:
        return call()
    box: dict[str, Any] = {}

    def work() -> None:
        try:
            box["result"] = call()
        except BaseException as exc:  # re-raised in the calling thread
            box["error"] = exc

    # a daemon thread: Ctrl-C in the calling thread ends the command without
    # waiting for the loop to reach t_max
    thread = threading.Thread(target=work, name="piezoflag-loop", daemon=True)
    thread.start()
    while thread.is_alive():
        thread.join(POLL_S)
        # the ring holds the latest samples; a racy read only delays a report
        watcher(float(min(np.max(rec_t), t_max)), t_max)
    if "error" in box:
        raise box["error"]
    watcher(t_max, t_max)
    return box["result"]
