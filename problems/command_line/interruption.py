"""Ctrl-C that stops a command within a second, whatever it is doing, and loses nothing.

Python raises KeyboardInterrupt only between bytecodes, and CasADi checks for it only between IPOPT iterations, so
a SIGINT that arrives while CasADi builds derivatives or factorises a large KKT matrix would wait for it (minutes
for a huge mesh). CasADi releases the GIL in that work, so a watchdog thread woken by the signal (through
`signal.set_wakeup_fd`) can act in its place: if the main thread has not taken the interrupt within `grace_s`, the
watchdog abandons the run (deletes its staging folder), prints the one line and ends the process with 130, the
shell's code for SIGINT. Whichever of the two handles the interrupt first claims it; the other stands aside.

A KeyboardInterrupt raised where Python cannot propagate it (a weakref callback, a `__del__`) is "unraisable":
Python would print it as "Exception ignored in ..." with a traceback and go on. The guard silences exactly those,
since the interrupt is not lost: the watchdog takes it after the grace, and the one line stays the only output.

A command that handles Ctrl-C itself and goes on writing (the batch command records what finished) calls
`take_interrupt()` first, so that the watchdog does not end the process under it. A command run inside another
(a batch's study in the batch's own process) gets a nested guard that installs nothing and lets the interrupt
reach the outer command; the outer watchdog, if it has to end the process, abandons the inner run first.
"""
from __future__ import annotations

import os
import signal
import socket
import sys
import threading
from collections.abc import Callable
from types import TracebackType
from typing import TextIO

INTERRUPT_EXIT_CODE = 130
"""128 + SIGINT, what a shell reports for a process ended by Ctrl-C (the CLI's exit code for it too)."""


_ACTIVE: list[InterruptGuard] = []
"""The guards entered in the main thread, outermost first; only the outermost one watches for Ctrl-C."""


def caused_by_interrupt(error: BaseException) -> bool:
    """Whether a KeyboardInterrupt is in the error's chain of causes: Ctrl-C landing inside a C extension's call
    back into Python (CasADi's SWIG wrappers converting a DM with numpy) surfaces as `SystemError: ... returned a
    result with an exception set`, its cause the interrupt, and must end the run as Ctrl-C does, not as a failure."""
    seen: set[int] = set()
    current: BaseException | None = error
    while current is not None and id(current) not in seen:
        if isinstance(current, KeyboardInterrupt):
            return True
        seen.add(id(current))
        current = current.__cause__ or current.__context__
    return False


def take_interrupt() -> bool:
    """Claim a KeyboardInterrupt just caught for the caller's own handling, ignoring further Ctrl-C while it is handled
    (as the command line does for its own): True unless the watchdog has already claimed it (and is ending the
    process); True as well when no guard is active. Call it from the main thread, where signals are handled."""
    if not _ACTIVE:
        return True
    guard = _ACTIVE[0]
    guard.ignore_further()  # before the claim, so that a second Ctrl-C cannot land between the two
    return guard.claim("command")


def wait_for_the_watchdog() -> None:
    """For a main thread that lost the interrupt to the watchdog (`take_interrupt()` False): it ends the process."""
    threading.Event().wait()


def when_abandoned(finish: Callable[[], str]) -> None:
    """For a command that handles Ctrl-C itself: if the watchdog has to end the process (the main thread stuck in C
    code past the grace), it calls `finish()` after abandoning the runs inside, and prints the line that returns
    instead of its own (its own if `finish` raises)."""
    if _ACTIVE:
        _ACTIVE[0]._finish = finish


class InterruptGuard:
    """Around one command: Ctrl-C raises KeyboardInterrupt in the main thread, and if that does not happen within
    `grace_s` the watchdog calls `abandon()`, prints `message()` on the stderr of the guard's start and exits with
    INTERRUPT_EXIT_CODE. A guard entered inside another (a batch running a study in its own process) is `nested`: it
    installs nothing, its `abandon` runs before the outer one's if the outer watchdog ends the process, and its
    command lets the KeyboardInterrupt go on to the outer command."""

    def __init__(self, abandon: Callable[[], None], message: Callable[[], str], grace_s: float = 0.5) -> None:
        self.abandon = abandon
        self.message = message
        self.grace_s = grace_s
        self.nested = False
        self.claimant: str | None = None
        self._claimed = threading.Lock()
        self._sockets: tuple[socket.socket, socket.socket] | None = None
        self._previous_fd = -1
        self._previous_handler: object = None
        self._watchdog: threading.Thread | None = None
        self._previous_unraisable: Callable[[object], object] | None = None
        self._stderr: TextIO = sys.stderr
        self._inner: list[InterruptGuard] = []
        self._finish: Callable[[], str] | None = None

    def claim(self, claimant: str = "main") -> bool:
        """True for the first caller only: that caller handles the interrupt (cleans up and reports it); `claimant`
        says who holds it ("watchdog", "command" or the main thread's "main")."""
        if not self._claimed.acquire(blocking=False):
            return False
        self.claimant = claimant
        return True

    def wait_forever(self) -> None:
        """For the main thread when the watchdog has claimed the interrupt: wait for it to end the process."""
        wait_for_the_watchdog()

    def ignore_further(self) -> None:
        """Ignore more Ctrl-C while the claimed interrupt is being handled (restored when the guard exits)."""
        if self._sockets is not None:
            signal.signal(signal.SIGINT, signal.SIG_IGN)

    def __enter__(self) -> InterruptGuard:
        if threading.current_thread() is not threading.main_thread():
            return self
        if _ACTIVE:  # inside another command's guard: that one watches
            self.nested = True
            _ACTIVE[0]._inner.append(self)
            _ACTIVE.append(self)
            return self
        if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:  # started in the background: Ctrl-C is not ours
            return self
        reader, writer = socket.socketpair()
        writer.setblocking(False)
        self._sockets = (reader, writer)
        self._stderr = sys.stderr
        self._previous_handler = signal.signal(signal.SIGINT, signal.default_int_handler)
        self._previous_fd = signal.set_wakeup_fd(writer.fileno(), warn_on_full_buffer=False)
        self._previous_unraisable = sys.unraisablehook
        sys.unraisablehook = self._unraisable
        self._watchdog = threading.Thread(target=self._watch, args=(reader,), name="gaitjump-interrupt", daemon=True)
        self._watchdog.start()
        _ACTIVE.append(self)
        return self

    def _unraisable(self, report: object) -> None:
        """An interrupt Python could not raise is the watchdog's to handle; anything else is reported as usual."""
        if isinstance(getattr(report, "exc_value", None), KeyboardInterrupt):
            return
        if self._previous_unraisable is not None:
            self._previous_unraisable(report)

    def _watch(self, reader: socket.socket) -> None:
        while True:
            try:
                data = reader.recv(64)
            except OSError:
                return
            if not data:
                return
            if signal.SIGINT in data:
                reader.settimeout(self.grace_s)
                try:
                    if not reader.recv(64):  # the guard closed: the main thread has handled it
                        return
                except (TimeoutError, OSError):  # the grace is over (a second Ctrl-C cuts it short)
                    pass
                if self.claim("watchdog"):
                    for inner in reversed(list(self._inner)):
                        inner.abandon()
                    self.abandon()
                    print(self._last_words(), file=self._stderr, flush=True)
                    sys.stdout.flush()
                    os._exit(INTERRUPT_EXIT_CODE)
                return

    def _last_words(self) -> str:
        """The watchdog's line: the command's `finish()` when it gave one, else `message()`."""
        if self._finish is not None:
            try:
                return self._finish()
            except Exception:  # noqa: BLE001 - the process is ending; the generic line still says what happened
                pass
        return self.message()

    def __exit__(self, kind: type[BaseException] | None, error: BaseException | None,
                 trace: TracebackType | None) -> None:
        if self.nested:
            _ACTIVE.remove(self)
            _ACTIVE[0]._inner.remove(self)
            return
        if self._sockets is None:
            return
        signal.signal(signal.SIGINT, signal.SIG_IGN)  # no interrupt half-way through the restoring below
        try:
            _ACTIVE.remove(self)
            signal.set_wakeup_fd(self._previous_fd)
            if self._previous_unraisable is not None:
                sys.unraisablehook = self._previous_unraisable  # type: ignore[assignment]
                self._previous_unraisable = None
            reader, writer = self._sockets
            writer.close()  # the watchdog reads end-of-file and returns
            if self._watchdog is not None:
                self._watchdog.join(timeout=2 * self.grace_s)
            reader.close()
            self._sockets = None
        finally:
            signal.signal(signal.SIGINT, self._previous_handler)  # type: ignore[arg-type]
