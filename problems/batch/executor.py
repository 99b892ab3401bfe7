"""One executor interface for many independent solves: serial, local processes, or a Dask cluster.

A task is a module-level function and plain data in and out (numbers, strings, arrays, dataclasses of them), so it
pickles to any worker; the interface is the standard library's `concurrent.futures.Executor`, which all three
kinds provide: `SerialExecutor` runs each task in the calling process when it is submitted, `local_processes` is a
`ProcessPoolExecutor`, and `DaskExecutor` wraps a `distributed.Client`'s futures in the same interface (Dask is
imported only then: the `dask` extra, `pip install ".[dask]"`). `run_tasks` submits a list of tasks and yields each one's
result or exception as it completes, so one failed task is recorded and the others go on.

CasADi solvers never cross processes: every worker builds its own (a later task of the same NLP in the same
worker reuses it, `ocp.ipopt`), and `one_at_a_time` keeps a worker process to one task at a time even when a Dask
worker runs several threads (MUMPS is not thread-safe and CasADi holds the GIL while it solves, so threads would
gain nothing). Every worker, the serial executor's process included, gets one
BLAS thread (`blas_threads.SINGLE_THREAD_ENV`) unless the environment says otherwise: with as many workers as cores a threaded
BLAS only competes with the other workers, and the thread count changes the rounding inside MUMPS, which on the
jump changes IPOPT's path (a 70 kg, 1.70 m jump at --nodes 6: 165 iterations and 1.623 m with the default
threads, 121 iterations and 1.629 m with one), so the same count everywhere is what makes results identical.
"""
from __future__ import annotations

import concurrent.futures as cf
import importlib
import multiprocessing
import signal
import threading
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any, TypeVar

from gaitjump.problems.batch.blas_threads import use_one_blas_thread

Task = TypeVar("Task")
_ONE_TASK = threading.RLock()  # re-entrant: a task may run a sweep that uses the serial executor itself


class SerialExecutor(cf.Executor):
    """Runs each submitted call at once in this process; its Future is already done when `submit` returns. This
    process is set up as a worker is (one BLAS thread, `preload` imported), so that a study gives the same numbers
    here as on a worker: OpenBLAS reads its thread count once, when CasADi's IPOPT plugin loads it, so this holds
    when nothing in the process has solved with IPOPT before."""

    def __init__(self, preload: Sequence[str] = ()) -> None:
        self._shut = False
        _start_worker(preload)

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> cf.Future:
        if self._shut:
            raise RuntimeError("cannot submit to a SerialExecutor after shutdown")
        future: cf.Future = cf.Future()
        future.set_running_or_notify_cancel()
        try:
            future.set_result(fn(*args, **kwargs))
        except BaseException as error:  # noqa: BLE001 - handed to the caller through the Future, as a pool does
            if isinstance(error, KeyboardInterrupt):
                raise
            future.set_exception(error)
        return future

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        self._shut = True


def _start_worker(preload: Sequence[str] = ()) -> None:
    """A worker's start: one BLAS thread (unless the environment says otherwise), then the modules its tasks
    need imported, so that a task's wall time is its own."""
    use_one_blas_thread()
    for module in preload:
        importlib.import_module(module)


def local_processes(workers: int, preload: Sequence[str] = (), start_method: str = "spawn") -> cf.ProcessPoolExecutor:
    """A pool of `workers` processes, each importing `preload` as it starts. "spawn" (the default) starts clean
    interpreters; "fork" copies this process at once (POSIX only)."""
    if workers < 1:
        raise ValueError(f"workers: expected at least 1, got {workers}")
    context = multiprocessing.get_context(start_method)
    return cf.ProcessPoolExecutor(max_workers=workers, mp_context=context, initializer=_start_pool_worker,
                                  initargs=(tuple(preload),))


def _start_pool_worker(preload: Sequence[str] = ()) -> None:
    """A pool worker's start: Ctrl-C is the parent's to handle (a terminal sends it to the whole process group, and
    an idle worker would print a traceback), then `_start_worker`."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _start_worker(preload)


def stop_now(executor: cf.Executor) -> None:
    """After Ctrl-C: cancel what has not started and end local worker processes at once, the studies they were
    running unrecorded (their result folders' staging copies are removed by the next run into them). A serial
    executor has nothing running; a Dask client is shut down when the executor is left."""
    if isinstance(executor, cf.ProcessPoolExecutor):
        processes = list((getattr(executor, "_processes", None) or {}).values())  # CPython's own record of them
        executor.shutdown(wait=False, cancel_futures=True)
        for process in processes:
            process.terminate()
        for process in processes:
            process.join(timeout=5)


class DaskExecutor(cf.Executor):
    """`concurrent.futures` over a Dask cluster: `address` is a scheduler's ("tcp://host:8786"), or a
    `distributed` cluster object such as `LocalCluster`. Tasks are submitted impure (each runs, none is cached)."""

    def __init__(self, address: Any, preload: Sequence[str] = ()) -> None:
        try:
            from distributed import Client
        except ImportError as error:
            raise ValueError("--scheduler needs Dask: install the dask extra (pip install \".[dask]\")") from error
        self.client = Client(address)
        self.client.run(_start_worker, tuple(preload))
        self._executor = self.client.get_executor(pure=False)

    @property
    def workers(self) -> int:
        return max(1, len(self.client.nthreads()))

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> cf.Future:
        return self._executor.submit(fn, *args, **kwargs)

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        self._executor.shutdown(wait=wait)
        self.client.close()


@contextmanager
def executor_for(workers: int = 1, scheduler: Any = None, preload: Sequence[str] = ()) -> Iterator[cf.Executor]:
    """The executor a command asks for: Dask at `scheduler` (an address or a cluster object) when given, else
    `workers` local processes, else (workers = 1) this process; workers import `preload` as they start. Shut down
    on leaving, cancelling what has not started."""
    if scheduler is not None:
        executor: cf.Executor = DaskExecutor(scheduler, preload)
    elif workers > 1:
        executor = local_processes(workers, preload)
    elif workers == 1:
        executor = SerialExecutor(preload)
    else:
        raise ValueError(f"--workers: expected at least 1, got {workers}")
    try:
        yield executor
    finally:
        executor.shutdown(wait=True, cancel_futures=True)


@dataclass(frozen=True)
class Done:
    """One task's end: its index in the submitted list, its result, or the exception it raised (result None)."""

    index: int
    result: Any = None
    error: BaseException | None = None


def run_tasks(executor: cf.Executor, function: Callable[[Task], Any], tasks: Sequence[Task]) -> Iterator[Done]:
    """Run `function(task)` for every task and yield each `Done` as it completes (not in order). A task that
    raises, or whose worker died, yields its exception; the others go on. Tasks are submitted as workers free up
    (twice as many in flight as there are workers), so a serial executor reports each one as it ends and an
    interrupted run leaves the rest unstarted."""
    waiting = list(enumerate(tasks))[::-1]
    running: dict[cf.Future, int] = {}
    limit = 2 * workers_of(executor) if not isinstance(executor, SerialExecutor) else 1
    try:
        while waiting or running:
            while waiting and len(running) < limit:
                index, task = waiting.pop()
                running[executor.submit(one_at_a_time, function, task)] = index
            finished, _ = cf.wait(running, return_when=cf.FIRST_COMPLETED)
            for future in finished:
                index = running.pop(future)
                try:
                    yield Done(index, result=future.result())
                except Exception as error:  # noqa: BLE001 - recorded per task (BrokenProcessPool, KilledWorker, ...)
                    yield Done(index, error=error)
    finally:
        for future in running:
            future.cancel()


def workers_of(executor: cf.Executor) -> int:
    """How many tasks the executor runs at once (1 for serial)."""
    if isinstance(executor, DaskExecutor):
        return executor.workers
    return int(getattr(executor, "_max_workers", 1))


def one_at_a_time(function: Callable[[Task], Any], task: Task) -> Any:
    """Run one task while no other task runs in this process (one CasADi solver at a time per process)."""
    with _ONE_TASK:
        return function(task)
