"""The study engine's executor options (``--serial``, ``--workers``, ``--scheduler``) as the
CLI checks them, for every command that runs on it in batches (``study run``,
``analyze DIR``): one message per conflict, before any work starts (without importing
Dask)."""

from __future__ import annotations

__all__ = ["engine_option_error"]


def engine_option_error(*, serial: bool, workers: int | None, scheduler: str | None
                        ) -> str | None:
    """The conflict among the executor options, or None when they go together.

    ``--serial`` runs in this process (no workers, no scheduler); ``--workers`` sizes a local
    cluster, which an existing cluster (``--scheduler``) replaces; at least one worker.
    """
    if serial and (scheduler or workers):
        return "--serial runs in this process: drop --scheduler / --workers"
    if scheduler and workers:
        return ("--workers sizes the local cluster; an existing cluster (--scheduler) has its "
                "own workers")
    if workers is not None and workers < 1:
        return f"--workers must be >= 1, got {workers}"
    return None
