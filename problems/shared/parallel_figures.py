"""Draw a study's figures on two cores: this process and a forked child take the next figure in turn until none is left.

A study's figures are independent files, each written atomically by its own function, and matplotlib draws on one
core (the GIL), while the solve that came before them leaves the second core idle. A forked child starts at once
with everything already imported and the trajectories in memory, so nothing is pickled but the names of the files
it wrote; the two share a counter of the next figure, so a slow figure holds up only its own process. Where `fork`
is not available (Windows, macOS's default) or there is one CPU, the figures are drawn here, one after another.
The walk's study files, nine figures and GIF took 1.96-2.18 s one after another and 1.45-1.56 s so (three runs
each, after the first; docs/engine.md).

The child ignores Ctrl-C and leaves the command's interrupt wake-up descriptor alone (the parent handles the
interrupt and ends the child), and it leaves by `os._exit`, so no exit handler of the parent runs twice.
"""
from __future__ import annotations

import multiprocessing
import multiprocessing.connection
import os
import signal
import threading
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

FigureJob = Callable[[], "Path | list[Path]"]


def _as_list(written: Path | list[Path]) -> list[Path]:
    return list(written) if isinstance(written, (list, tuple)) else [written]


def _run(jobs: Sequence[FigureJob]) -> list[Path]:
    return [path for job in jobs for path in _as_list(job())]


QUIET_THREADS = ("gaitjump-interrupt",)
"""Threads that may run while a child is forked: the command's interrupt watchdog, which only waits on a socket. Any
other thread (a Dask client's, a pool's) might hold a lock the child would then wait on for ever."""


def can_fork() -> bool:
    """True when figures can be drawn in a forked child: POSIX `fork`, at least two CPUs, and no thread running
    but this one and QUIET_THREADS."""
    return ("fork" in multiprocessing.get_all_start_methods() and (os.cpu_count() or 1) >= 2
            and all(thread is threading.current_thread() or thread.name in QUIET_THREADS
                    for thread in threading.enumerate()))


def draw_figures(jobs: Sequence[FigureJob]) -> list[Path]:
    """Run every job (a call that draws and writes one or more figures and returns their paths), shared with a
    forked child when `can_fork()`; the paths in job order. An error in either process is raised here."""
    if len(jobs) < 2 or not can_fork():
        return _run(jobs)
    context = multiprocessing.get_context("fork")
    receiver, sender = context.Pipe(duplex=False)
    counter = context.Value("i", 0)
    process = context.Process(target=_child, args=(jobs, counter, sender), name="gaitjump-figures", daemon=True)
    process.start()
    sender.close()
    try:
        done = _take_turns(jobs, counter)
        try:
            kind, value = receiver.recv()
        except EOFError:
            kind, value = "error", "the figure process ended before it reported"
    except BaseException:
        process.terminate()
        process.join()
        raise
    finally:
        receiver.close()
    process.join()
    if kind != "ok":
        raise RuntimeError(f"figures: {value}")
    done.update({index: [Path(path) for path in paths] for index, paths in value.items()})
    return [path for index in range(len(jobs)) for path in done[index]]


def _take_turns(jobs: Sequence[FigureJob], counter: Any) -> dict[int, list[Path]]:
    """Run the next job not yet taken by either process, until none is left; {job index: its paths}."""
    done = {}
    while True:
        with counter.get_lock():
            index = counter.value
            counter.value += 1
        if index >= len(jobs):
            return done
        done[index] = _as_list(jobs[index]())


def _child(jobs: Sequence[FigureJob], counter: Any, sender: multiprocessing.connection.Connection) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        signal.set_wakeup_fd(-1)
    except ValueError:
        pass
    try:
        done = _take_turns(jobs, counter)
        sender.send(("ok", {index: [str(path) for path in paths] for index, paths in done.items()}))
    except BaseException as error:  # noqa: BLE001 - reported to the parent, which raises it
        try:
            sender.send(("error", f"{type(error).__name__}: {error}"))
        except OSError:
            pass
    finally:
        sender.close()
        os._exit(0)
