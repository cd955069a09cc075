"""Where the points of a sweep run: in this process, a local process pool, or a Dask cluster.

Every executor is a context manager with one method, :meth:`SweepExecutor.map_unordered`,
which yields the rows of :func:`aerograsp.sweep.runner.run_point` as they finish (in any
order: the store keys them). At most ``IN_FLIGHT_PER_WORKER`` points per worker are
submitted ahead, so that a sweep of a million points does not queue a million futures.

- :class:`SerialExecutor` (``--workers 1``): no pool at all, the simplest to debug.
- :class:`ProcessPoolSweepExecutor` (default): ``concurrent.futures`` with the ``spawn``
  start method, which is safe with threads (the C++ core, tqdm) where ``fork`` is not.
- :class:`DaskSweepExecutor`: ``distributed.Client(address)`` on a running scheduler, or an
  embedded ``LocalCluster`` (``--dask local``) of threads in this process: the core
  releases the GIL while it plans and simulates, so threads use every core without the
  start-up cost of worker processes. Workers of a remote cluster need aerograsp installed
  (the same version: it is checked).
"""
from __future__ import annotations

import logging
import multiprocessing
from abc import ABC, abstractmethod
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from contextlib import ExitStack
from itertools import islice
from typing import Any, Iterator, Optional, Sequence, Set

from .. import _core
from .._fields import fail
from .runner import PointTask, Row, run_point

#: Points submitted ahead of the results, per worker.
IN_FLIGHT_PER_WORKER = 4
#: Seconds allowed for connecting to a scheduler, a worker to join, and for shutting down.
DEFAULT_TIMEOUT = 30.0


class SweepExecutor(ABC):
    """Runs points; ``description`` says where (for the summary)."""

    description = "in process"

    def __enter__(self) -> "SweepExecutor":
        return self

    def __exit__(self, *exc_info: Any) -> None:
        return None

    @abstractmethod
    def map_unordered(self, tasks: Sequence[PointTask]) -> Iterator[Row]:
        """The row of every task, in the order they finish."""


class SerialExecutor(SweepExecutor):
    """One point after the other in this process."""

    description = "in process (1 worker)"

    def map_unordered(self, tasks: Sequence[PointTask]) -> Iterator[Row]:
        for task in tasks:
            yield run_point(task)


class ProcessPoolSweepExecutor(SweepExecutor):
    """A pool of ``workers`` spawned processes."""

    def __init__(self, workers: int) -> None:
        self.workers = workers
        self.description = f"process pool ({workers} workers)"
        self._pool: Optional[ProcessPoolExecutor] = None

    def __enter__(self) -> "ProcessPoolSweepExecutor":
        self._pool = ProcessPoolExecutor(max_workers=self.workers, mp_context=multiprocessing.get_context("spawn"))
        return self

    def __exit__(self, exc_type: Any, *exc_info: Any) -> None:
        if self._pool is not None:
            # After an interrupt, do not wait for the queued points: they are not recorded anyway.
            self._pool.shutdown(wait=exc_type is None, cancel_futures=True)
            self._pool = None

    def map_unordered(self, tasks: Sequence[PointTask]) -> Iterator[Row]:
        assert self._pool is not None, "ProcessPoolSweepExecutor used outside its context"
        queue = iter(tasks)
        pending: Set[Future] = {self._pool.submit(run_point, t)
                                for t in islice(queue, IN_FLIGHT_PER_WORKER * self.workers)}
        while pending:
            done, pending = wait(pending, return_when=FIRST_COMPLETED)
            for future in done:
                following = next(queue, None)
                if following is not None:
                    pending.add(self._pool.submit(run_point, following))
                yield future.result()


def _worker_version() -> str:
    """aerograsp's version on a Dask worker (top level: Dask pickles it by reference)."""
    import aerograsp

    return aerograsp.__version__


class DaskSweepExecutor(SweepExecutor):
    """A Dask cluster: the scheduler at ``address``, or an embedded LocalCluster when None."""

    def __init__(self, address: Optional[str], workers: int, timeout: float = DEFAULT_TIMEOUT) -> None:
        self.address = address
        self.workers = workers
        self.timeout = timeout
        self.description = f"dask scheduler {address}" if address else f"dask LocalCluster ({workers} threads)"
        self._stack = ExitStack()
        self._client: Any = None

    def __enter__(self) -> "DaskSweepExecutor":
        try:
            self._open()
        except BaseException:
            self._stack.close()
            raise
        return self

    def __exit__(self, *exc_info: Any) -> None:
        self._stack.close()
        self._client = None

    def _quiet_logs(self) -> None:
        # Dask logs its cluster's life to stderr at INFO; the sweep has its own progress bar.
        logger = logging.getLogger("distributed")
        self._stack.callback(logger.setLevel, logger.level)
        logger.setLevel(logging.ERROR)

    def _open(self) -> None:
        try:
            from distributed import Client, LocalCluster
        except ImportError:
            fail("--dask", "Dask is not installed (pip install 'dask[distributed]')")
        self._quiet_logs()
        if self.address is None:
            cluster = LocalCluster(n_workers=1, threads_per_worker=self.workers, processes=False,
                                   dashboard_address=None, silence_logs=logging.ERROR)
            self._stack.callback(cluster.close, timeout=self.timeout)
            self._client = Client(cluster, timeout=self.timeout)
        else:
            self._client = self._connect(Client)
        self._stack.callback(self._client.close, timeout=self.timeout)
        self._check_workers()

    def _connect(self, client_class: Any) -> Any:
        try:
            return client_class(self.address, timeout=self.timeout)
        except (OSError, TimeoutError, ValueError) as exc:
            fail("--dask", f"cannot connect to the scheduler at {self.address} within {self.timeout:g} s: {exc}")

    def _check_workers(self) -> None:
        """A scheduler without workers would leave the sweep waiting forever; one of another
        aerograsp version would mix results of two planners."""
        try:
            self._client.wait_for_workers(1, timeout=self.timeout)
        except TimeoutError:
            fail("--dask", f"no worker joined the scheduler at {self.address} within {self.timeout:g} s")
        try:
            versions = self._client.run(_worker_version)
        except Exception as exc:  # the worker's own exception, whatever it is (ImportError, ...)
            fail("--dask", f"a worker cannot run aerograsp: {exc}")
        wrong = {worker: v for worker, v in versions.items() if v != _core.__version__}
        if wrong:
            fail("--dask", f"workers run another aerograsp version than {_core.__version__}: {wrong}")

    def _threads(self) -> int:
        return max(1, sum(self._client.nthreads().values()))

    def map_unordered(self, tasks: Sequence[PointTask]) -> Iterator[Row]:
        from distributed import as_completed

        assert self._client is not None, "DaskSweepExecutor used outside its context"
        queue = iter(tasks)
        first = [self._client.submit(run_point, t, pure=False) for t in islice(queue, IN_FLIGHT_PER_WORKER * self._threads())]
        finished = as_completed(first)
        for future in finished:
            following = next(queue, None)
            if following is not None:
                finished.add(self._client.submit(run_point, following, pure=False))
            row = future.result()
            future.release()  # the scheduler may forget it: the row is recorded here
            yield row


def make_executor(workers: int, dask: Optional[str], timeout: float = DEFAULT_TIMEOUT) -> SweepExecutor:
    """The executor the CLI options ask for: ``dask`` is None, ``"local"`` or a scheduler address."""
    if dask == "local":
        return DaskSweepExecutor(None, workers, timeout)
    if dask is not None:
        return DaskSweepExecutor(dask, workers, timeout)
    return SerialExecutor() if workers == 1 else ProcessPoolSweepExecutor(workers)


__all__ = ["SweepExecutor", "SerialExecutor", "ProcessPoolSweepExecutor", "DaskSweepExecutor", "make_executor",
           "DEFAULT_TIMEOUT"]
