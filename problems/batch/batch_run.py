"""Running a batch's studies as tasks: the task a worker runs, the record of each finished study, what a rerun skips.

A task is plain data (`StudyTask`: the command line of one study and its folder) and so is its outcome
(`StudyOutcome`: exit code, what it means, the captured output, the wall time, where it ran), so it goes to a
local process or a Dask worker alike (`executor`). The worker runs the study through the command line's own
`main`, exactly as `gaitjump COMMAND ... --out FOLDER` would, with its printed output captured for the batch's log.

Only the batch's own process writes: each study's record `tasks/NAME.json` and its log `tasks/NAME.log` in the
batch folder, atomically, as each task ends. A rerun skips a study whose record holds the same arguments and an
outcome that is final ("done", or "solve failed": the solve is deterministic; `retry_failed` reruns those too) and
whose folder still has its summary.json; bad input, errors and dead workers run again.
"""
from __future__ import annotations

import contextlib
import io
import json
import os
import socket
import time
import traceback
from dataclasses import asdict, dataclass
from pathlib import Path

from gaitjump.problems.batch.batch_spec import Study
from gaitjump.files import write_atomic, write_json

OUTCOMES = {0: "done", 1: "solve failed", 2: "bad input"}
"""The command line's exit codes and what they mean for a study; anything else is an "error"."""
FINAL = ("done", "solve failed")


@dataclass(frozen=True)
class StudyTask:
    """One study to run: `gaitjump COMMAND *ARGV --out OUT`."""

    name: str
    command: str
    argv: tuple[str, ...]
    out: str


@dataclass(frozen=True)
class StudyOutcome:
    """How one study ended: the exit code (None when it raised), its meaning, the last line it printed on stderr
    (the reason of a failure), everything it printed, its wall time (s), and the host and process that ran it."""

    name: str
    exit_code: int | None
    outcome: str
    message: str
    log: str
    wall_time_s: float
    host: str
    pid: int


def task_for(study: Study, batch_folder: Path) -> StudyTask:
    return StudyTask(name=study.name, command=study.command, argv=study.argv, out=str(batch_folder / study.name))


def run_study(task: StudyTask) -> StudyOutcome:
    """Run one study in this process through the command line's `main`, its output captured; never raises for
    the study's own failures (they become the outcome)."""
    from gaitjump.problems.command_line.cli import main
    from gaitjump.problems.command_line.interruption import caused_by_interrupt

    stream = io.StringIO()
    started = time.perf_counter()
    code: int | None
    with contextlib.redirect_stdout(stream), contextlib.redirect_stderr(stream):
        try:
            code = int(main([task.command, *task.argv, "--out", task.out]) or 0)
        except SystemExit as stop:
            code = stop.code if isinstance(stop.code, int) else 2
        except Exception as error:  # noqa: BLE001 - a study's crash is its outcome; the batch goes on
            if caused_by_interrupt(error):
                raise KeyboardInterrupt("interrupted") from error
            traceback.print_exc(file=stream)
            code = None
    log = stream.getvalue()
    lines = [line for line in log.splitlines() if line.strip()]
    outcome = OUTCOMES.get(code, "error") if code is not None else "error"
    return StudyOutcome(name=task.name, exit_code=code, outcome=outcome, message=lines[-1] if lines else "", log=log,
                        wall_time_s=time.perf_counter() - started, host=socket.gethostname(), pid=os.getpid())


def lost(task: StudyTask, error: BaseException) -> StudyOutcome:
    """The outcome of a task whose worker raised or died (the executor's error, not the study's)."""
    message = f"the worker failed: {type(error).__name__}: {' '.join(str(error).split())[:300]}"
    return StudyOutcome(name=task.name, exit_code=None, outcome="error", message=message, log=message + "\n",
                        wall_time_s=float("nan"), host="", pid=0)


def record_path(batch_folder: Path, name: str) -> Path:
    return batch_folder / "tasks" / f"{name}.json"


def write_record(batch_folder: Path, task: StudyTask, outcome: StudyOutcome) -> None:
    """The study's log, then its record (the record last: a record means the log is there)."""
    write_atomic(batch_folder / "tasks" / f"{task.name}.log", lambda stream: stream.write(outcome.log))
    record = {key: value for key, value in asdict(outcome).items() if key != "log"}
    write_json(record_path(batch_folder, task.name), {**record, "command": task.command, "argv": list(task.argv)})


def read_record(batch_folder: Path, name: str) -> dict | None:
    """The study's record, or None when there is none (or it cannot be read)."""
    try:
        return json.loads(record_path(batch_folder, name).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None


def finished(batch_folder: Path, task: StudyTask, retry_failed: bool = False) -> bool:
    """Whether a rerun may skip the task: same command and arguments, a final outcome, its summary still there."""
    record = read_record(batch_folder, task.name)
    if record is None or record.get("command") != task.command or tuple(record.get("argv", ())) != task.argv:
        return False
    final = ("done",) if retry_failed else FINAL
    return record.get("outcome") in final and (Path(task.out) / "summary.json").is_file()
