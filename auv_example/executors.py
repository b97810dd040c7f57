# executors.py - where independent tasks run: local processes or a Dask cluster
"""Executors for independent tasks (the campaign's runs): a local process pool, or the
executor of a Dask client (``python -m pip install -e '.[dask]'``)."""

from __future__ import annotations

import os
from concurrent.futures import Executor, ProcessPoolExecutor

__all__ = ['task_executor', 'worker_name', 'CONNECT_TIMEOUT']

#: Seconds to wait for a Dask scheduler before giving up.
CONNECT_TIMEOUT = 10.0


class task_executor:
    """``with task_executor(scheduler, workers, timeout) as (executor, shared)``.

    A local process pool (``scheduler`` None; ``workers`` processes, default the
    CPUs) or a Dask client's executor; ``shared(obj)`` is what to pass for a large
    argument sent to every task (scattered once on a Dask cluster).
    """

    def __init__(self, scheduler: str | None, workers: int | None,
                 timeout: float = CONNECT_TIMEOUT) -> None:
        self.scheduler, self.workers, self.timeout = scheduler, workers, timeout
        self.client = None

    def __enter__(self) -> tuple[Executor, object]:
        if self.scheduler is None:
            self.pool = ProcessPoolExecutor(max_workers=self.workers or os.cpu_count())
            return self.pool, lambda obj: obj
        try:
            from distributed import Client
        except ImportError:
            raise ImportError("--scheduler needs Dask: python -m pip install -e '.[dask]'") \
                from None
        try:
            self.client = Client(self.scheduler, timeout=self.timeout)
        except OSError as err:
            raise OSError(f"cannot reach the Dask scheduler at {self.scheduler}: {err}") \
                from None
        self.pool = self.client.get_executor()
        return self.pool, lambda obj: self.client.scatter(obj, broadcast=True)

    def __exit__(self, *exc) -> None:
        self.pool.shutdown(wait=True)
        if self.client is not None:
            self.client.close()


def worker_name() -> str:
    """The Dask worker's address, or ``local:<pid>``."""
    try:
        from distributed import get_worker
        return get_worker().address
    except (ImportError, ValueError):
        return f"local:{os.getpid()}"
