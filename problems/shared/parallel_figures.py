"""Draw a study's figures on two cores: this process and a forked child take the next figure in turn until none is left.

A study's figures are independent files, each written atomically by its own function, and matplotlib draws on one
core (the GIL), while the single-threaded solve before them leaves the second core idle. A forked child starts at
once with everything already imported and the trajectories in memory, so nothing is pickled but the names of the
files it wrote; the two share a counter of the next figure, so a slow figure holds up only its own process. The
walk's outputs took 1.96-2.36 s one after another and 1.45-1.56 s so (docs/engine.md). Figures are drawn here, one
after another, where `fork` is not available (Windows, macOS's default), on one CPU, in a worker process (a batch
or sweep already keeps every core busy) and while another thread runs (`can_fork`).

The child dies with its parent (Linux's parent-death signal, and a check before each figure), ignores Ctrl-C (the
parent handles it and ends the child), finishes the file it is writing when terminated (SIGTERM unwinds, so
`write_atomic` removes its temporary file) and leaves by `os._exit`, so no exit handler of the parent runs twice.
An error in the child is raised in the parent as itself, its traceback as the cause.
"""
from __future__ import annotations

import ctypes
import multiprocessing
import multiprocessing.connection
import os
import signal
import sys
import threading
import traceback
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

FigureJob = Callable[[], "Path | list[Path]"]

QUIET_THREADS = ("gaitjump-interrupt",)
"""Threads that may run while a child is forked: the command's interrupt watchdog, which only waits on a socket. Any
other thread (a Dask client's, a pool's) might hold a lock the child would then wait on for ever."""

PR_SET_PDEATHSIG = 1
"""prctl(2) option: the signal a process receives when its parent ends (Linux)."""


def _as_list(written: Path | list[Path]) -> list[Path]:
    return list(written) if isinstance(written, (list, tuple)) else [written]


def _cpus() -> int:
    affinity = getattr(os, "sched_getaffinity", None)
    return len(affinity(0)) if affinity is not None else (os.cpu_count() or 1)


def can_fork() -> bool:
    """True when figures can be drawn in a forked child: POSIX `fork`, at least two CPUs for this process, not a
    worker or daemonic process, and no thread running but this one and QUIET_THREADS."""
    return ("fork" in multiprocessing.get_all_start_methods() and _cpus() >= 2
            and multiprocessing.parent_process() is None and not multiprocessing.current_process().daemon
            and all(thread is threading.current_thread() or thread.name in QUIET_THREADS
                    for thread in threading.enumerate()))


def draw_figures(jobs: Sequence[FigureJob]) -> list[Path]:
    """Run every job (a call that draws and writes one or more figures and returns their paths), shared with a
    forked child when `can_fork()`; the paths in job order. An error in either process is raised here."""
    if len(jobs) < 2 or not can_fork():
        return [path for job in jobs for path in _as_list(job())]
    context = multiprocessing.get_context("fork")
    receiver, sender = context.Pipe(duplex=False)
    counter = context.Value("i", 0)
    process = context.Process(target=_child, args=(jobs, counter, sender, os.getpid()), name="gaitjump-figures",
                              daemon=True)
    try:
        blocked = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})  # the child ignores it before unblocking
        try:
            process.start()
        finally:
            signal.pthread_sigmask(signal.SIG_SETMASK, blocked)
        sender.close()
        done = _take_turns(jobs, counter)
        try:
            kind, value = receiver.recv()
        except EOFError:
            kind, value = "died", f"the figure process ended (exit code {process.exitcode}) before it reported"
    except BaseException:
        if process.pid is not None:
            process.terminate()
            process.join()
        raise
    finally:
        receiver.close()
    process.join()
    if kind == "error":
        error, trace = value
        raise error from RuntimeError(f"in the figure process:\n{trace}")
    if kind != "ok":
        raise RuntimeError(f"figures: {value}")
    done.update({index: [Path(path) for path in paths] for index, paths in value.items()})
    return [path for index in range(len(jobs)) for path in done[index]]


def _take_turns(jobs: Sequence[FigureJob], counter: Any, parent: int | None = None) -> dict[int, list[Path]]:
    """Run the next job not yet taken by either process, until none is left (or, in the child, the parent has
    gone); {job index: its paths}."""
    done = {}
    while parent is None or os.getppid() == parent:
        with counter.get_lock():
            index = counter.value
            counter.value += 1
        if index >= len(jobs):
            break
        done[index] = _as_list(jobs[index]())
    return done


def _die_with_parent() -> None:
    try:
        ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGKILL)
    except (OSError, AttributeError):
        pass  # not Linux: the check before each figure remains


def _terminated(signum: int, frame: Any) -> None:
    sys.exit(128 + signum)


def _child(jobs: Sequence[FigureJob], counter: Any, sender: multiprocessing.connection.Connection,
           parent: int) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, _terminated)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})
    try:
        signal.set_wakeup_fd(-1)
    except ValueError:
        pass
    _die_with_parent()
    try:
        done = _take_turns(jobs, counter, parent)
        sender.send(("ok", {index: [str(path) for path in paths] for index, paths in done.items()}))
    except BaseException as error:  # noqa: BLE001 - reported to the parent, which raises it
        _report(sender, error)
    finally:
        sender.close()
        os._exit(0)


def _report(sender: multiprocessing.connection.Connection, error: BaseException) -> None:
    trace = traceback.format_exc()
    try:
        sender.send(("error", (error, trace)))
    except Exception:  # noqa: BLE001 - an exception that does not pickle is reported by its text
        try:
            sender.send(("error", (RuntimeError(f"{type(error).__name__}: {error}"), trace)))
        except OSError:
            pass
