"""Figures drawn on two cores: every job runs once, in either process, and its paths come back in job order."""
from __future__ import annotations

import os
import threading
import time
from functools import partial
from pathlib import Path

import pytest

from gaitjump.problems.shared import parallel_figures
from gaitjump.problems.shared.parallel_figures import can_fork, draw_figures


def write_pid(path: Path, pause_s: float = 0.05) -> Path:
    time.sleep(pause_s)
    path.write_text(str(os.getpid()))
    return path


def fail(message: str) -> Path:
    raise ValueError(message)


def test_every_figure_is_written_once_and_listed_in_job_order(tmp_path: Path) -> None:
    jobs = [partial(write_pid, tmp_path / f"figure{k}.png") for k in range(8)]
    written = draw_figures(jobs)
    assert written == [tmp_path / f"figure{k}.png" for k in range(8)]
    writers = {path.read_text() for path in written}
    if can_fork():
        assert str(os.getpid()) in writers and len(writers) == 2, "both processes should have drawn"
    else:
        assert writers == {str(os.getpid())}


def test_a_job_returning_several_figures_keeps_them_together(tmp_path: Path) -> None:
    def two(k: int) -> list[Path]:
        return [write_pid(tmp_path / f"a{k}.png", 0.0), write_pid(tmp_path / f"b{k}.png", 0.0)]

    written = draw_figures([partial(two, 0), partial(write_pid, tmp_path / "c.png"), partial(two, 1)])
    assert [path.name for path in written] == ["a0.png", "b0.png", "c.png", "a1.png", "b1.png"]


@pytest.mark.parametrize("failing", [0, 1])
def test_an_error_in_either_process_is_raised_here(tmp_path: Path, failing: int) -> None:
    jobs = [partial(write_pid, tmp_path / f"figure{k}.png", 0.3) for k in range(4)]
    jobs[failing] = partial(fail, "no axes for 'grf'")
    with pytest.raises((RuntimeError, ValueError), match="no axes for 'grf'"):
        draw_figures(jobs)


def test_no_fork_while_another_thread_runs(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    release = threading.Event()
    worker = threading.Thread(target=release.wait, name="someone-else", daemon=True)
    worker.start()
    try:
        assert not can_fork()
        written = draw_figures([partial(write_pid, tmp_path / f"f{k}.png", 0.0) for k in range(3)])
        assert {path.read_text() for path in written} == {str(os.getpid())}
    finally:
        release.set()
        worker.join()
    monkeypatch.setattr(parallel_figures, "QUIET_THREADS", ())
    assert can_fork() == ("fork" in parallel_figures.multiprocessing.get_all_start_methods()
                          and (os.cpu_count() or 1) >= 2
                          and threading.active_count() == 1)
