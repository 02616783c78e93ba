"""Dask worker plugin of the sweep's LocalCluster (imports ``distributed``).

Kept apart from :mod:`piezoflag.sweeps.executors` so that a sweep on the
local process pool never imports ``distributed``.
"""

from __future__ import annotations

import os
from typing import Any

from distributed import WorkerPlugin

from piezoflag.sweeps.workers import watch_parent

__all__ = ["WorkerGuard"]


class WorkerGuard(WorkerPlugin):
    """No HTTP server, and exit with the sweep process.

    Registered with ``client.register_plugin``, so it runs in every worker of
    the LocalCluster, restarted ones included: it closes the worker's HTTP
    server (``/metrics``, ``/health``: no port but Dask's own protocol stays
    open) and makes the worker exit as soon as its parent, the sweep process
    that runs the cluster, is gone (:func:`~piezoflag.sweeps.workers.watch_parent`).
    """

    name = "piezoflag-worker-guard"

    def setup(self, worker: Any) -> None:
        """Close the worker's HTTP server; watch the parent process."""
        server = getattr(worker, "http_server", None)
        if server is not None:
            server.stop()
        watch_parent(os.getppid())
