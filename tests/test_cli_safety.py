"""Nothing lost through the real command line: Ctrl-C (a real SIGINT to a subprocess) during a build, a solve and an
inverse-dynamics run; two runs started into one --out; failed re-runs over a good result. Each case ends with one
line on stderr and the previous result byte for byte as it was.

The jumps use 3 or 24 mesh intervals (the build of 24 takes longer than the test waits; 3 solves in seconds), the
gait cases subject01's walk; the whole module takes about a minute."""
from __future__ import annotations

import csv
import json
import queue
import shutil
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

GAITJUMP = [sys.executable, "-m", "gaitjump.problems.command_line.cli"]
SUBJECT01 = ("gait", "opensim_subject01")
STOP_WITHIN_S = 1.0
"""Ctrl-C must be answered (the one line printed) within this time; the process may take a little longer to end."""


class Running:
    """A gaitjump subprocess whose stderr lines are collected as they come."""

    def __init__(self, *arguments: str) -> None:
        self.process = subprocess.Popen([*GAITJUMP, *arguments], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                        text=True)
        self.lines: queue.Queue[tuple[float, str | None]] = queue.Queue()
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self) -> None:
        for line in self.process.stderr:
            self.lines.put((time.perf_counter(), line.rstrip("\n")))
        self.lines.put((time.perf_counter(), None))

    def wait_for(self, text: str, timeout: float = 120.0) -> None:
        """Block until a stderr line contains `text` (fail if the process ends or the time runs out first)."""
        deadline = time.perf_counter() + timeout
        while True:
            _, line = self.lines.get(timeout=max(deadline - time.perf_counter(), 0.01))
            assert line is not None, f"the run ended (code {self.process.wait()}) before printing {text!r}"
            if text in line:
                return

    def interrupt(self) -> tuple[int, list[str], float, float]:
        """Send SIGINT; the exit code, the stderr lines after it, and the seconds until the first of them and
        until the process ended."""
        sent = time.perf_counter()
        self.process.send_signal(signal.SIGINT)
        code = self.process.wait(timeout=30)
        ended = time.perf_counter() - sent
        after, first = [], None
        while True:
            stamp, line = self.lines.get(timeout=5)
            if line is None:
                break
            first = stamp - sent if first is None else first
            after.append(line)
        return code, after, first if first is not None else ended, ended

    def finish(self, timeout: float = 300.0) -> tuple[int, str, list[str]]:
        """Exit code, stdout and stderr lines of a run left to end by itself."""
        code = self.process.wait(timeout=timeout)
        lines = []
        while True:
            _, line = self.lines.get(timeout=5)
            if line is None:
                return code, self.process.stdout.read(), lines
            lines.append(line)


def snapshot(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def hidden(parent: Path) -> list[str]:
    """Staging folders or lock files left beside a result."""
    return sorted(p.name for p in parent.iterdir() if p.name.startswith("."))


def inverse_arguments(data: Path, out: Path, *extra: str) -> list[str]:
    folder = data.joinpath(*SUBJECT01)
    return ["inverse", "--markers", str(folder / "subject01_walk1.trc"), "--grf", str(folder / "subject01_walk1_grf.mot"),
            "--static", str(folder / "subject01_static.trc"), *extra, "--out", str(out)]


@pytest.fixture(scope="module")
def good_result(subject01_inverse: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A complete `gaitjump inverse` result of subject01 with a file of the user's own (tests work on copies)."""
    out = tmp_path_factory.mktemp("good") / "inverse"
    shutil.copytree(subject01_inverse, out)
    (out / "notes.txt").write_text("the user's own notes")
    return out


def copy_of(good: Path, tmp_path: Path) -> tuple[Path, dict[str, bytes]]:
    target = tmp_path / "result"
    shutil.copytree(good, target)
    return target, snapshot(target)


def assert_interrupted_cleanly(code: int, after: list[str], first: float, command: str, target: Path,
                               before: dict[str, bytes]) -> None:
    assert code == 130
    assert after == [f"gaitjump {command}: interrupted; nothing written, {target} left as it was"]
    assert first < STOP_WITHIN_S, f"the interrupt was answered after {first:.2f} s"
    assert snapshot(target) == before
    assert hidden(target.parent) == []


def test_ctrl_c_during_the_solve_stops_within_a_second_and_keeps_the_previous_result(good_result, tmp_path) -> None:
    target, before = copy_of(good_result, tmp_path)
    run = Running("jump", "--nodes", "3", "--no-animation", "--out", str(target))
    run.wait_for(" iter ")   # a progress line: IPOPT is iterating
    code, after, first, _ = run.interrupt()
    assert_interrupted_cleanly(code, after, first, "jump", target, before)


def test_ctrl_c_during_the_build_stops_within_a_second_although_casadi_is_busy(good_result, tmp_path) -> None:
    target, before = copy_of(good_result, tmp_path)
    run = Running("jump", "--nodes", "24", "--no-animation", "--out", str(target))
    run.wait_for("building the NLP")   # nlpsol's derivative generation runs for ~20 s without checking signals
    time.sleep(0.5)
    code, after, first, _ = run.interrupt()
    assert_interrupted_cleanly(code, after, first, "jump", target, before)


def test_ctrl_c_during_inverse_dynamics_exits_130_in_one_line(shared_data, good_result, tmp_path) -> None:
    target, before = copy_of(good_result, tmp_path)
    run = Running(*inverse_arguments(shared_data, target))
    time.sleep(2.0)   # past start-up, into reading, inverse kinematics or the figures (the whole run takes 4 s)
    code, after, first, _ = run.interrupt()
    assert_interrupted_cleanly(code, after, first, "inverse", target, before)


def test_ctrl_c_while_the_figures_are_drawn_ends_both_processes(shared_data, good_result, tmp_path) -> None:
    """Interrupted once the first figure is staged: the figures are being drawn, in a forked child too where the
    machine allows (parallel_figures); the command exits 130 in one line and leaves nothing behind."""
    target, before = copy_of(good_result, tmp_path)
    run = Running(*inverse_arguments(shared_data, target))
    deadline = time.perf_counter() + 120
    while not any(path.suffix == ".png" for staging in tmp_path.glob(".*") if staging.is_dir()
                  for path in staging.rglob("*.png")):
        assert run.process.poll() is None, "the command ended before its first figure was seen"
        assert time.perf_counter() < deadline
        time.sleep(0.01)
    code, after, first, _ = run.interrupt()
    assert_interrupted_cleanly(code, after, first, "inverse", target, before)


def test_two_runs_into_one_folder_the_second_is_refused_and_the_first_is_whole(shared_data, tmp_path) -> None:
    target = tmp_path / "both"
    first = Running(*inverse_arguments(shared_data, target, "--mass", "72.6"))
    lock = tmp_path / ".both.lock"
    deadline = time.perf_counter() + 60
    while not lock.exists():
        assert time.perf_counter() < deadline and first.process.poll() is None
        time.sleep(0.05)
    code, _, err = Running(*inverse_arguments(shared_data, target, "--mass", "76")).finish()
    assert code == 2
    assert len(err) == 1 and err[0].startswith(f"gaitjump inverse: error: --out {target}: another gaitjump run (pid "
                                               f"{first.process.pid}) is writing this folder")
    code, _, err = first.finish()
    assert code == 0, err
    assert json.loads((target / "summary.json").read_text())["body_mass_kg"] == 72.6
    assert hidden(tmp_path) == []


def test_a_rerun_that_fails_on_bad_input_after_the_work_leaves_the_good_result(shared_data, good_result,
                                                                                tmp_path) -> None:
    target, before = copy_of(good_result, tmp_path)
    reference = tmp_path / "Winter_normal.csv"
    reference.write_text("not Winter's table\n")
    code, _, err = Running(*inverse_arguments(shared_data, target, "--reference", str(reference))).finish()
    assert code == 2
    assert err == [f"gaitjump inverse: error: {reference}: expected Winter's table of about 51 samples, found 0 "
                   "numeric rows"]
    assert snapshot(target) == before
    assert hidden(tmp_path) == []


def test_a_rerun_whose_solve_fails_writes_its_summary_beside_the_good_result(shared_data, good_result,
                                                                             tmp_path) -> None:
    target, before = copy_of(good_result, tmp_path)
    folder = shared_data.joinpath(*SUBJECT01)
    code, out, err = Running("track", "--markers", str(folder / "subject01_walk1.trc"),
                             "--grf", str(folder / "subject01_walk1_grf.mot"), "--static",
                             str(folder / "subject01_static.trc"), "--no-band", "--max-iter", "1", "--quiet",
                             "--out", str(target)).finish()
    failed = tmp_path / "result.failed"
    assert code == 1 and err == []
    assert out.strip() == f"gaitjump track: solve failed (Maximum_Iterations_Exceeded); summary in {failed / 'summary.json'}"
    assert snapshot(target) == before
    summary = json.loads((failed / "summary.json").read_text())
    assert summary["success"] is False and summary["objective"] is None and summary["objective_terms"] is None
    (log,) = (failed / "ipopt").iterdir()   # the solve's own log, named by the reason, in the failed run's folder
    assert str(log) in summary["reason"] and "Maximum Number of Iterations Exceeded" in log.read_text()
    assert hidden(tmp_path) == []


BATCH_OF_SPLITS = """study = "split"
[options]
markers = "{folder}/subject01_walk1.trc"
grf = "{folder}/subject01_walk1_grf.mot"
static = "{folder}/subject01_static.trc"
no-band = true
[grid]
split-criterion = ["cop-continuity", "force-smooth"]
mass = [72.6, 73.0]
"""


def _outcomes(folder: Path) -> list[str]:
    with open(folder / "results.csv", newline="", encoding="utf-8") as stream:
        return [row["outcome"] for row in csv.DictReader(stream)]


BATCH_INTERRUPTED = "gaitjump batch: interrupted; the finished studies are recorded, a rerun goes on from there"


def test_ctrl_c_during_a_batch_study_stops_the_batch_and_records_what_finished(shared_data, tmp_path) -> None:
    """The studies run in the batch's own process (--workers 1): the interrupt reaches the batch, not only the study
    it lands in, and the watchdog lets the batch write its table."""
    spec = tmp_path / "splits.toml"
    spec.write_text(BATCH_OF_SPLITS.replace("{folder}", str(shared_data.joinpath(*SUBJECT01))))
    run = Running("batch", str(spec), "--workers", "1", "--folder", str(tmp_path / "batch"))
    run.wait_for(" 1/4 ")   # the first study is recorded
    time.sleep(0.3)         # into the second or the third (each takes about a second)
    code, after, _, _ = run.interrupt()
    assert code == 130
    assert after[-1] == BATCH_INTERRUPTED, after
    outcomes = _outcomes(tmp_path / "batch")
    finished = outcomes.count("done")   # the batch stopped where the interrupt landed, nothing after it ran
    assert 1 <= finished < 4 and outcomes == ["done"] * finished + ["not run"] * (4 - finished), outcomes
    # When the interrupt waits in C code longer than the guard's grace, the watchdog writes the table and ends the
    # process at once: the staging copies of the studies it cut short stay (all "not run"), and the next run into
    # the folder removes them; otherwise none is left.
    with open(tmp_path / "batch" / "results.csv", newline="", encoding="utf-8") as stream:
        not_run = [row["study"] for row in csv.DictReader(stream) if row["outcome"] == "not run"]
    leftovers = [name for name in hidden(tmp_path / "batch") if ".staging" in name]
    assert all(any(name.startswith(f".{study}.staging") for study in not_run) for name in leftovers), leftovers


def test_ctrl_c_during_a_batch_on_worker_processes_ends_it_at_once(shared_data, tmp_path) -> None:
    spec = tmp_path / "splits.toml"
    spec.write_text(BATCH_OF_SPLITS.replace("{folder}", str(shared_data.joinpath(*SUBJECT01)))
                    .replace("mass = [72.6, 73.0]", "mass = [72.6, 73.0, 73.4, 73.8]"))
    run = Running("batch", str(spec), "--workers", "2", "--folder", str(tmp_path / "batch"))
    run.wait_for(" 1/8 ")   # at most 4 studies in flight when the first is recorded: at least 3 never start
    code, after, _, ended = run.interrupt()
    assert code == 130 and ended < 10.0
    assert after == [BATCH_INTERRUPTED] or (len(after) >= 1 and after[-1] == BATCH_INTERRUPTED
                                            and all(line.startswith("[") for line in after[:-1])), after
    outcomes = _outcomes(tmp_path / "batch")
    assert len(outcomes) == 8 and "not run" in outcomes, outcomes
