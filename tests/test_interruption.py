"""The interrupt guard in a process of its own: an interrupt Python cannot raise (in a `__del__` or a weakref
callback, where CI once caught one) leaves no "Exception ignored" traceback, and other unraisable errors are still
reported."""
from __future__ import annotations

import subprocess
import sys

SCRIPT = """
import gc
from gaitjump.problems.command_line.interruption import InterruptGuard

class Raises:
    def __init__(self, error):
        self.error = error
    def __del__(self):
        raise self.error

with InterruptGuard(lambda: None, lambda: "interrupted"):
    Raises(KeyboardInterrupt())
    gc.collect()
    Raises(ValueError("kept"))
    gc.collect()
Raises(KeyboardInterrupt())
gc.collect()
print("done")
"""


def test_unraisable_interrupts_are_silent_inside_the_guard_only() -> None:
    run = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True, timeout=60)
    assert run.returncode == 0 and run.stdout.strip() == "done"
    ignored = [line for line in run.stderr.splitlines() if line.startswith("Exception ignored")]
    assert len(ignored) == 2, run.stderr   # the ValueError inside, the KeyboardInterrupt after the guard
    assert "ValueError: kept" in run.stderr and run.stderr.count("KeyboardInterrupt") == 1


def test_a_command_that_takes_the_interrupt_keeps_the_watchdog_off_and_ignores_a_second_ctrl_c() -> None:
    script = """
import signal, time
from gaitjump.problems.command_line.interruption import InterruptGuard, take_interrupt
with InterruptGuard(lambda: print("abandoned"), lambda: "watchdog", grace_s=0.2):
    try:
        signal.raise_signal(signal.SIGINT)
        time.sleep(1.0)
    except KeyboardInterrupt:
        assert take_interrupt()
        signal.raise_signal(signal.SIGINT)   # ignored while the command handles the first
        time.sleep(0.5)                      # longer than the grace: the watchdog stays aside
        print("handled")
print("after", signal.getsignal(signal.SIGINT) is signal.default_int_handler)
"""
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=60)
    assert run.returncode == 0, run.stderr
    assert run.stdout.split() == ["handled", "after", "True"] and run.stderr == ""


def _interrupted_in_c() -> SystemError:
    """What Python raises when Ctrl-C lands inside a C extension's call back into Python (seen in CI-like runs in
    CasADi's `DM.__array__`): a SystemError whose cause is the KeyboardInterrupt."""
    try:
        try:
            raise KeyboardInterrupt
        except KeyboardInterrupt as interrupt:
            raise SystemError("<function DM.__array__> returned a result with an exception set") from interrupt
    except SystemError as error:
        return error


def test_an_error_caused_by_ctrl_c_counts_as_ctrl_c() -> None:
    from gaitjump.problems.command_line.interruption import caused_by_interrupt

    assert caused_by_interrupt(_interrupted_in_c()) and caused_by_interrupt(KeyboardInterrupt())
    try:
        try:
            raise OSError("disk full")
        except OSError:
            raise ValueError("while writing") from None
    except ValueError as error:
        assert not caused_by_interrupt(error)


def test_a_command_interrupted_inside_c_code_exits_130_in_one_line(monkeypatch, capsys, tmp_path) -> None:
    """The interrupted command answers as for any Ctrl-C (exit 130, one line, the result folder untouched), and a
    batch's study passes the interrupt on to the batch instead of recording the study as failed."""
    import pytest

    from gaitjump.problems.batch import batch_run
    from gaitjump.problems.command_line import cli, inverse_command

    def interrupted(args):
        raise _interrupted_in_c()

    monkeypatch.setattr(inverse_command, "run", interrupted)
    out = tmp_path / "out"
    inputs = ("--markers", "walk.trc", "--grf", "walk.mot")   # not read: the command is interrupted first
    assert cli.main(["inverse", *inputs, "--out", str(out)]) == 130
    lines = capsys.readouterr().err.strip().splitlines()
    assert lines == [f"gaitjump inverse: interrupted; nothing written, {out} left as it was"] and not out.exists()
    task = batch_run.StudyTask(name="one", command="inverse", argv=inputs, out=str(tmp_path / "study"))
    from gaitjump.problems.command_line.interruption import InterruptGuard

    with InterruptGuard(lambda: None, lambda: "interrupted"), pytest.raises(KeyboardInterrupt):
        batch_run.run_study(task)
