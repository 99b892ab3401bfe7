"""Running IPOPT on a transcription: options, a log file per solve, progress lines, and no escaping errors.

A front end (the command line) says where solves report while they run with `reporting(progress=stream,
log_dir=folder)`: a progress line at most every few seconds once a build or solve has taken a second (iteration,
objective, infeasibility, elapsed time; rewritten in place on a terminal) and IPOPT's logs in its own folder. Without
it solves are silent apart from `SolverOptions.progress_every` and log to a gaitjump folder of the temporary
directory. Ctrl-C during a solve stops IPOPT at its next iteration and raises KeyboardInterrupt instead of
returning the interrupted iterate as a failed solution.
"""
from __future__ import annotations

import os
import signal
import sys
import tempfile
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TextIO

import casadi as ca
import numpy as np

from gaitjump.files import write_text

from .readout import failed_solution, solution_from
from .solution import Solution
from .transcription import Transcription


MUMPS_MEM_PERCENT = 10
"""Extra working space MUMPS allocates over its estimate [%] (IPOPT's `mumps_mem_percent`, default 1000). IPOPT's
eleven-fold work array is allocated at every factorisation (several per iteration when the Hessian is regularised)
and, when glibc maps it afresh, faulted in again page by page: the 8-interval jump took 536,000 minor page faults
and 1.5 s of system time in some runs; at 10 % it takes 73,000, and the 16-interval jump 13-15 % less wall time,
with the same iterations and objective (docs/engine.md). IPOPT doubles the space when MUMPS reports
INFO(1) = -8 or -9 and keeps the larger value."""


MUMPS_ORDERING = 5
"""MUMPS's fill-reducing ordering (`mumps_pivot_order`, ICNTL(7)): 5 is METIS. MUMPS's automatic choice (7) took
METIS for the jump but not for the walk, whose periodicity closes its banded KKT system into a ring: there it cost
four times as much per iteration (docs/engine.md)."""


@dataclass
class SolverOptions:
    """IPOPT settings; `ipopt` passes any other IPOPT option through unchanged (e.g. {"mu_strategy": "monotone"})."""

    tol: float = 1e-8
    max_iter: int = 3000
    max_wall_time: float | None = None
    linear_solver: str = "mumps"
    hessian: str = "exact"
    progress_every: int = 10
    log_dir: str | os.PathLike | None = None
    ipopt: dict[str, Any] = field(default_factory=dict)
    warm_start_mu: float = 1e-6
    """The barrier parameter a warm start begins with, whatever `ipopt["mu_init"]` says for cold starts: a point
    and multipliers close to an optimum would be pushed away from it by a large barrier."""

    def ipopt_options(self, log_path: Path, warm: bool) -> dict[str, Any]:
        """The IPOPT option dictionary for one solve, logging to `log_path`; a warm start keeps its point and
        multipliers (no push off the bounds) and starts from `warm_start_mu`."""
        if self.hessian not in ("exact", "limited-memory"):
            raise ValueError(f"hessian: expected 'exact' or 'limited-memory', got {self.hessian!r}")
        options: dict[str, Any] = {
            "tol": self.tol, "max_iter": int(self.max_iter), "linear_solver": self.linear_solver,
            "hessian_approximation": self.hessian, "print_level": 0, "sb": "yes",
            "output_file": str(log_path), "file_print_level": 5,
        }
        if self.linear_solver == "mumps":
            options.update({"mumps_mem_percent": MUMPS_MEM_PERCENT, "mumps_pivot_order": MUMPS_ORDERING})
        if self.max_wall_time is not None:
            options["max_wall_time"] = float(self.max_wall_time)
        options.update(self.ipopt)
        if warm:  # after the study's own options: its mu_init is for a cold start
            options.update({"warm_start_init_point": "yes", "warm_start_bound_push": 1e-9,
                            "warm_start_slack_bound_push": 1e-9, "warm_start_mult_bound_push": 1e-9,
                            "mu_init": float(self.warm_start_mu)})
        return options


@dataclass
class Reporting:
    """Where solves report while they run: a stream for progress lines (None: silent) and the IPOPT log folder
    (None: a gaitjump folder of the temporary directory); `log_dir_shown` is the folder messages name instead,
    for a log folder that will be moved before anyone reads the message (a result folder's staging copy)."""

    progress: TextIO | None = None
    log_dir: Path | None = None
    log_dir_shown: Path | None = None
    shared_logs: list[Path] = field(default_factory=list)
    solvers: list[Any] = field(default_factory=list)
    """The solvers whose running logs (`shared_logs`) are deleted at the end: closed then, and shared no more."""


_REPORTING = Reporting()
FIRST_LINE_AFTER_S = 1.0
"""A build or solve that takes longer than this gets progress lines."""
LINE_EVERY_S = {True: 0.25, False: 10.0}
"""Seconds between progress lines on a terminal (rewritten in place) and in a log or pipe (one line each)."""


@contextmanager
def reporting(progress: TextIO | None = None, log_dir: str | os.PathLike | None = None,
              log_dir_shown: str | os.PathLike | None = None) -> Iterator[Reporting]:
    """Progress lines to `progress` and IPOPT logs into `log_dir` for the solves inside the block; the solvers'
    running logs, of which each solve's log is a copy, are deleted from `log_dir` at the end."""
    global _REPORTING
    previous = _REPORTING
    _REPORTING = Reporting(progress, None if log_dir is None else Path(log_dir),
                           None if log_dir_shown is None else Path(log_dir_shown))
    try:
        yield _REPORTING
    finally:
        for shared in _REPORTING.shared_logs:
            shared.unlink(missing_ok=True)
        for solver in _REPORTING.solvers:
            solver.closed = True
        for entry in [entry for entry, solver in list(_SHARED.items()) if solver.closed]:
            del _SHARED[entry]
        _REPORTING = previous


@dataclass(frozen=True)
class ReportingPlace:
    """Where the current solves report, in a form that pickles to a worker process: whether progress lines go to
    stderr, and the log folders. `here()` reads the current context; `enter()` sets it up again in the worker."""

    progress: bool = False
    log_dir: str | None = None
    log_dir_shown: str | None = None

    @staticmethod
    def here() -> ReportingPlace:
        return ReportingPlace(_REPORTING.progress is not None,
                              None if _REPORTING.log_dir is None else str(_REPORTING.log_dir),
                              None if _REPORTING.log_dir_shown is None else str(_REPORTING.log_dir_shown))

    def enter(self) -> Any:
        """A `reporting` context with these settings (progress to this process's stderr)."""
        return reporting(sys.stderr if self.progress else None, self.log_dir, self.log_dir_shown)


class ProgressLine:
    """One task's progress on the reporting stream: nothing for its first second, then a line every
    LINE_EVERY_S (rewritten in place on a terminal); `done()` ends a rewritten line."""

    def __init__(self, label: str) -> None:
        self.label = label
        self.stream = _REPORTING.progress
        self.terminal = bool(self.stream is not None and getattr(self.stream, "isatty", lambda: False)())
        self.started = time.perf_counter()
        self.last = -float("inf")
        self.open = False

    def show(self, text: str, force: bool = False) -> None:
        """Write `[label] text  elapsed` if it is time for a line, or now with `force` (a forced line, such as
        the build's announcement, does not delay the first timed one, and carries no time in its first 0.05 s)."""
        if self.stream is None:
            return
        now = time.perf_counter()
        elapsed = now - self.started
        if not force:
            if elapsed < FIRST_LINE_AFTER_S or now - self.last < LINE_EVERY_S[self.terminal]:
                return
            self.last = now
        timed = not force or elapsed >= 0.05
        line = f"[{self.label}] {text}" + (f"  {elapsed:.1f} s" if timed else "")
        if self.terminal:
            self.stream.write("\r" + line.ljust(100)[:120])
            self.open = True
        else:
            self.stream.write(line + "\n")
        self.stream.flush()

    def done(self) -> None:
        """End the line being rewritten, if any."""
        if self.open and self.stream is not None:
            self.stream.write("\n")
            self.stream.flush()
            self.open = False


class _Progress(ca.Callback):
    """IPOPT's iteration callback: `iteration, objective, constraint violation` on stderr every `every`
    iterations (0: never) and, with `reporting(progress=...)`, the timed progress line of the current solve."""

    def __init__(self, label: str, every: int, nx: int, ng: int, lbg: np.ndarray, ubg: np.ndarray) -> None:
        ca.Callback.__init__(self)
        self.label, self.every, self.nx, self.ng = label, every, nx, ng
        self.lbg, self.ubg = lbg, ubg
        self.calls = 0
        self.line: ProgressLine | None = None
        self.construct(f"progress_{label}", {})

    def get_n_in(self) -> int:
        return ca.nlpsol_n_out()

    def get_n_out(self) -> int:
        return 1

    def get_name_in(self, i: int) -> str:
        return ca.nlpsol_out(i)

    def get_name_out(self, i: int) -> str:
        return "ret"

    def get_sparsity_in(self, i: int) -> ca.Sparsity:
        name = ca.nlpsol_out(i)
        if name == "f":
            return ca.Sparsity.scalar()
        if name in ("x", "lam_x"):
            return ca.Sparsity.dense(self.nx)
        if name in ("g", "lam_g"):
            return ca.Sparsity.dense(self.ng)
        return ca.Sparsity(0, 0)

    def eval(self, arg: list) -> list:
        iteration = self.calls
        self.calls += 1
        printed = self.every > 0 and iteration % self.every == 0
        if not printed and (self.line is None or self.line.stream is None):
            return [0]
        g = np.asarray(arg[ca.nlpsol_out().index("g")]).reshape(-1)
        violation = float(np.max(np.maximum(0.0, np.maximum(self.lbg - g, g - self.ubg)))) if g.size else 0.0
        objective = float(arg[ca.nlpsol_out().index("f")])
        text = f"iter {iteration:4d}  objective {objective: .6e}  infeasibility {violation:.2e}"
        if printed:
            print(f"[{self.label}] {text}", file=sys.stderr)
        if self.line is not None:
            self.line.show(text)
        return [0]


def log_folder(options: SolverOptions) -> tuple[Path, Path]:
    """Where this solve's logs go and the folder messages name: `log_dir`, the reporting folder, or a gaitjump
    folder of the temporary directory."""
    if options.log_dir is not None:
        return Path(options.log_dir), Path(options.log_dir)
    if _REPORTING.log_dir is not None:
        return _REPORTING.log_dir, _REPORTING.log_dir_shown or _REPORTING.log_dir
    folder = Path(tempfile.gettempdir()) / "gaitjump-ipopt"
    return folder, folder


def log_path_for(options: SolverOptions, label: str) -> Path:
    """A fresh log file for one solve (readable as the umask allows, not mkstemp's owner-only mode)."""
    folder = log_folder(options)[0]
    folder.mkdir(parents=True, exist_ok=True)
    stamp = time.strftime("%Y%m%dT%H%M%S")
    handle, name = tempfile.mkstemp(prefix=f"{label}-{stamp}-", suffix=".log", dir=folder)
    os.close(handle)
    mask = os.umask(0o022)
    os.umask(mask)
    os.chmod(name, 0o666 & ~mask)
    return Path(name)


@dataclass
class _CachedSolver:
    """An nlpsol built once per NLP and option set, with the IPOPT log file it appends to and a lock held while it
    solves (MUMPS is not thread-safe)."""

    solver: ca.Function
    shared_log: Path
    progress: _Progress | None
    lock: threading.Lock = field(default_factory=threading.Lock)
    closed: bool = False
    """Its running log was deleted with its reporting context: a later solve builds a new solver."""


SHARED_SOLVERS = 4
"""Most nlpsols kept for reuse by other transcriptions of the same NLP (each holds its derivative functions)."""
_SHARED: dict[tuple, _CachedSolver] = {}


def _shape(transcription: Transcription, key: tuple) -> tuple:
    """What two transcriptions must share, besides their digest, to share a solver: name, sizes and options."""
    return transcription.problem.name, transcription.w.numel(), transcription.g.numel(), key


def _shared_solver(transcription: Transcription, key: tuple) -> _CachedSolver | None:
    """A free solver built for another transcription of the same NLP (equal `digest()`), or None; the digest is
    only computed when a solver of the same shape exists."""
    shape = _shape(transcription, key)
    if not any(entry[:-1] == shape for entry in list(_SHARED)):
        return None
    cached = _SHARED.get((*shape, transcription.digest()))
    return None if cached is None or cached.lock.locked() else cached


def _solver_for(transcription: Transcription, options: SolverOptions, warm: bool, line: ProgressLine) -> _CachedSolver:
    """Reuse the transcription's solver for these options, or one built for an identical NLP (a design sweep's
    points differ only in their bounds), or build it (the costly SX derivative generation)."""
    ipopt = options.ipopt_options(Path("shared"), warm)
    key = (repr(sorted(ipopt.items())), options.progress_every, str(log_folder(options)[0]), warm)
    if key in transcription.solvers and not transcription.solvers[key].closed:
        return transcription.solvers[key]
    shared_solver = _shared_solver(transcription, key)
    if shared_solver is not None:
        transcription.solvers[key] = shared_solver
        return shared_solver
    label = transcription.problem.name
    line.show(f"building the NLP: {transcription.w.numel()} variables, {transcription.g.numel()} constraints",
              force=True)
    shared = log_path_for(options, f".{label}-shared")
    deleted_at_the_end = options.log_dir is None and _REPORTING.log_dir is not None
    nlp_options: dict[str, Any] = {"ipopt": {**ipopt, "output_file": str(shared)}, "print_time": False,
                                   "error_on_fail": False}
    progress = _Progress(label, options.progress_every, transcription.w.numel(), transcription.g.numel(),
                         transcription.lbg, transcription.ubg)
    nlp_options["iteration_callback"] = progress
    nlp = {"x": transcription.w, "f": transcription.objective, "g": transcription.g}
    cached = _CachedSolver(ca.nlpsol(f"{label}_nlp", "ipopt", nlp, nlp_options), shared, progress)
    if deleted_at_the_end:
        _REPORTING.shared_logs.append(shared)
        _REPORTING.solvers.append(cached)
    transcription.solvers[key] = cached
    _SHARED[(*_shape(transcription, key), transcription.digest())] = cached
    while len(_SHARED) > SHARED_SOLVERS:
        del _SHARED[next(iter(_SHARED))]
    return cached


def _copy_log(shared: Path, start: int, target: Path) -> None:
    """The part of the shared IPOPT log written by one solve, as that solve's own log file."""
    if shared.exists():
        with open(shared, errors="replace") as stream:
            stream.seek(start)
            write_text(target, stream.read())


class _WithoutInterruptWarning:
    """A text stream passing everything on but CasADi's warning that it caught the KeyboardInterrupt (the caller
    reports the interrupt itself, in one line)."""

    def __init__(self, stream: TextIO) -> None:
        self.stream = stream
        self.pending = ""

    def write(self, text: str) -> int:
        """Pass on whole lines (CasADi writes its warning in pieces), dropping the interrupt's."""
        self.pending += text
        *lines, self.pending = self.pending.split("\n")
        for line in lines:
            if "KeyboardInterruptException" not in line:
                self.stream.write(line + "\n")
        return len(text)

    def close(self) -> None:
        """Pass on a last unfinished line."""
        if self.pending and "KeyboardInterruptException" not in self.pending:
            self.stream.write(self.pending)
        self.pending = ""

    def __getattr__(self, name: str) -> Any:
        return getattr(self.stream, name)


@contextmanager
def interruptible() -> Iterator[list[int]]:
    """While IPOPT runs: Ctrl-C is recorded (CasADi's interrupt check then stops IPOPT at its next iteration and
    returns a failure) and raised as KeyboardInterrupt when the solve returns; wrap any direct `ca.nlpsol` build or
    call in it, or CasADi may swallow the interrupt. Only the main thread receives
    signals; a SIGINT the process ignores stays ignored."""
    received: list[int] = []
    if threading.current_thread() is not threading.main_thread() or signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
        yield received
        return

    def on_interrupt(number: int, frame: object) -> None:
        received.append(number)
        raise KeyboardInterrupt

    previous, stderr = signal.signal(signal.SIGINT, on_interrupt), sys.stderr
    filtered = _WithoutInterruptWarning(stderr)
    sys.stderr = filtered  # type: ignore[assignment]
    try:
        yield received
    except Exception as error:
        if received:  # the interrupt surfaced as another error (raised inside a C extension's call into Python)
            raise KeyboardInterrupt("interrupted during the IPOPT solve") from error
        raise
    finally:
        signal.signal(signal.SIGINT, previous)
        sys.stderr = stderr
        filtered.close()
    if received:
        raise KeyboardInterrupt("interrupted during the IPOPT solve")


def run(transcription: Transcription, options: SolverOptions, w0: np.ndarray,
        duals: tuple[np.ndarray, np.ndarray] | None = None) -> Solution:
    """One IPOPT solve; every failure, including exceptions raised inside CasADi/IPOPT, becomes a failed Solution,
    except Ctrl-C, which raises KeyboardInterrupt (an interrupted solve is the user's decision, not a result).

    The nlpsol is built on the first solve of a transcription and reused by later solves with the same options;
    IPOPT appends to one log per solver, and each solve's part is copied to its own file (`Solution.log_path`).
    """
    log_path = log_path_for(options, transcription.problem.name)
    shown_log = log_folder(options)[1] / log_path.name
    lbx, ubx = transcription.bounds()
    started = time.perf_counter()
    cached = None
    offset = 0
    line = ProgressLine(transcription.problem.name)
    try:
        with interruptible():
            cached = _solver_for(transcription, options, duals is not None, line)
            built = time.perf_counter()
            arguments: dict[str, Any] = {"x0": w0, "lbx": lbx, "ubx": ubx, "lbg": transcription.lbg,
                                         "ubg": transcription.ubg}
            if duals is not None:
                arguments["lam_x0"], arguments["lam_g0"] = duals
            with cached.lock:
                offset = cached.shared_log.stat().st_size if cached.shared_log.exists() else 0
                if cached.progress is not None:
                    cached.progress.calls, cached.progress.line = 0, line
                    cached.progress.lbg, cached.progress.ubg = transcription.lbg, transcription.ubg
                result = cached.solver(**arguments)
                stats = cached.solver.stats()
    except Exception as error:  # noqa: BLE001 - the contract is that no solver exception reaches the user
        if cached is not None:
            _copy_log(cached.shared_log, offset, log_path)
        message = " ".join(str(error).split())[:500]
        return failed_solution(transcription, f"solver raised {type(error).__name__}: {message}", log_path,
                               time.perf_counter() - started)
    finally:
        line.done()
        if cached is not None and cached.progress is not None:
            cached.progress.line = None
    _copy_log(cached.shared_log, offset, log_path)
    elapsed = time.perf_counter() - built
    return solution_from(transcription, result, stats, log_path, elapsed, built - started, shown_log)
