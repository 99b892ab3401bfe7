"""Figures drawn on two cores: every job runs exactly once, in either process, its paths come back in job order, an
error in either process is raised as itself, and nothing is left behind when the parent stops early."""
from __future__ import annotations

import multiprocessing
import os
import threading
import time
from functools import partial
from pathlib import Path

import pytest

from gaitjump.files import write_atomic
from gaitjump.problems.shared import parallel_figures
from gaitjump.problems.shared.parallel_figures import can_fork, draw_figures

@pytest.fixture
def needs_fork() -> None:
    """Skips unless a child can be forked now (another test may have left a thread running)."""
    if not can_fork():
        pytest.skip("figures are drawn in one process here (no fork, one CPU, or another thread running: "
                    + ", ".join(thread.name for thread in threading.enumerate()) + ")")


def figure(path: Path, log: Path, pause_s: float = 0.05) -> Path:
    """A stand-in figure: written atomically after a pause, its index and writer's pid appended to `log`."""
    time.sleep(pause_s)
    write_atomic(path, lambda f: f.write(str(os.getpid())))
    fd = os.open(log, os.O_WRONLY | os.O_APPEND | os.O_CREAT)
    os.write(fd, f"{path.stem} {os.getpid()}\n".encode())
    os.close(fd)
    return path


def fail_in(pid_test: str, parent: int, error: BaseException) -> Path:
    """Raises `error` only in the parent ('parent') or only in the child ('child')."""
    if (os.getpid() == parent) == (pid_test == "parent"):
        raise error
    time.sleep(0.3)
    return Path("never.png")


def test_every_figure_is_written_once_and_listed_in_job_order(tmp_path: Path) -> None:
    log = tmp_path / "log.txt"
    jobs = [partial(figure, tmp_path / f"figure{k}.png", log) for k in range(8)]
    written = draw_figures(jobs)
    assert written == [tmp_path / f"figure{k}.png" for k in range(8)]
    entries = [line.split() for line in log.read_text().splitlines()]
    assert sorted(name for name, _ in entries) == sorted(f"figure{k}" for k in range(8)), "each job exactly once"
    writers = {pid for _, pid in entries}
    assert str(os.getpid()) in writers
    assert len(writers) == (2 if can_fork() else 1), "both processes draw when they can"
    assert multiprocessing.active_children() == []


def test_a_job_returning_several_figures_keeps_them_together(tmp_path: Path) -> None:
    log = tmp_path / "log.txt"

    def two(k: int) -> list[Path]:
        return [figure(tmp_path / f"a{k}.png", log, 0.0), figure(tmp_path / f"b{k}.png", log, 0.0)]

    written = draw_figures([partial(two, 0), partial(figure, tmp_path / "c.png", log), partial(two, 1)])
    assert [path.name for path in written] == ["a0.png", "b0.png", "c.png", "a1.png", "b1.png"]


@pytest.mark.usefixtures("needs_fork")
@pytest.mark.parametrize("where", ["parent", "child"])
def test_an_error_is_raised_as_itself_from_either_process(tmp_path: Path, where: str) -> None:
    log = tmp_path / "log.txt"
    jobs = [partial(figure, tmp_path / f"figure{k}.png", log, 0.2) for k in range(4)]
    jobs[0] = partial(fail_in, where, os.getpid(), OSError(28, "No space left on device"))
    jobs[1] = partial(fail_in, where, os.getpid(), OSError(28, "No space left on device"))
    with pytest.raises(OSError, match="No space left on device") as raised:
        draw_figures(jobs)
    if where == "child":
        assert "in the figure process" in str(raised.value.__cause__)
    assert multiprocessing.active_children() == []


@pytest.mark.usefixtures("needs_fork")
def test_a_child_that_dies_without_reporting_is_an_error(tmp_path: Path) -> None:
    parent = os.getpid()

    def die_in_child() -> Path:
        if os.getpid() != parent:
            os._exit(3)
        time.sleep(0.3)
        return tmp_path / "x.png"

    with pytest.raises(RuntimeError, match="figure process ended"):
        draw_figures([die_in_child, die_in_child])


@pytest.mark.usefixtures("needs_fork")
def test_an_interrupt_in_the_parent_ends_the_child_and_leaves_no_temporary_file(tmp_path: Path) -> None:
    log = tmp_path / "log.txt"
    jobs = [partial(figure, tmp_path / f"figure{k}.png", log, 0.5) for k in range(6)]
    jobs[0] = partial(fail_in, "parent", os.getpid(), KeyboardInterrupt())
    with pytest.raises(KeyboardInterrupt):
        draw_figures(jobs)
    assert multiprocessing.active_children() == []
    assert [path.name for path in tmp_path.iterdir() if path.name.startswith(".")] == []


def test_one_process_when_another_thread_runs_or_one_cpu(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    release = threading.Event()
    worker = threading.Thread(target=release.wait, name="someone-else", daemon=True)
    worker.start()
    try:
        assert not can_fork()
        log = tmp_path / "log.txt"
        draw_figures([partial(figure, tmp_path / f"f{k}.png", log, 0.0) for k in range(3)])
        assert {line.split()[1] for line in log.read_text().splitlines()} == {str(os.getpid())}
    finally:
        release.set()
        worker.join()
    monkeypatch.setattr(parallel_figures, "_cpus", lambda: 1)
    assert not can_fork()


def test_the_forked_paths_in_a_fresh_interpreter() -> None:
    """The tests above that need a child run again in an interpreter of their own: in the suite, another test's
    thread (Dask's offload thread) is usually alive, and the figures are then rightly drawn in one process."""
    import subprocess
    import sys

    if "fork" not in multiprocessing.get_all_start_methods() or parallel_figures._cpus() < 2:
        pytest.skip("no fork or one CPU: figures are always drawn in one process here")
    run = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", __file__, "-k",
                          "error_is_raised or dies_without or interrupt_in_the_parent or written_once"],
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0 and "5 passed" in run.stdout and "skipped" not in run.stdout, run.stdout[-2000:]
