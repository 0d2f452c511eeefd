"""Ctrl-C and SIGTERM for a campaign: the first one stops it where it is, a second one exits at once.

``with StopSignals(name) as stop:`` installs one handler for SIGINT and SIGTERM (main thread only; the previous
handlers come back on exit). The first signal raises ``Interrupted``, a KeyboardInterrupt that names the signal,
wherever the main thread is, so a campaign stops between two Python steps of its trial; inside ``stop.deferred()``
(a trial's rows being written) it is raised only when the block ends, so no row is cut by it. Any later signal, and
any signal once ``stop.shutting_down(abort)`` was called (closing the workcell, stopping a ROS graph), prints one
line, calls ``abort`` (it must not wait: signal the children and return) and ends the process with ``os._exit(130)``:
a hung close cannot trap the user.
"""
from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import threading
from typing import Callable, Optional, Tuple

SIGNALS = (signal.SIGINT, signal.SIGTERM)
EXIT_CODE = 130                 # what a shell reports for a Ctrl-C'd command; SIGTERM stops a campaign the same way


class Interrupted(KeyboardInterrupt):
    """The campaign was stopped by signal ``signum`` (SIGINT or SIGTERM)."""

    def __init__(self, signum: int):
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


class StopSignals:
    """SIGINT/SIGTERM handling of one campaign run (see the module docstring)."""

    def __init__(self, name: str):
        self.name = name
        self.received: Optional[int] = None       # the first signal's number
        self._previous = {}
        self._depth = 0
        self._pending: Optional[int] = None
        self._shutting_down = False
        self._abort: Optional[Callable[[], None]] = None

    def __enter__(self) -> "StopSignals":
        if threading.current_thread() is threading.main_thread():   # signal.signal works there only
            for signum in SIGNALS:
                self._previous[signum] = signal.signal(signum, self._handle)
        return self

    def __exit__(self, *exc) -> bool:
        for signum, handler in self._previous.items():
            signal.signal(signum, handler)
        self._previous.clear()
        return False

    @property
    def signal_name(self) -> str:
        return signal.Signals(self.received).name if self.received is not None else "KeyboardInterrupt"

    @contextlib.contextmanager
    def deferred(self):
        """A block the first signal does not cut: it is raised as the block ends."""
        self._depth += 1
        try:
            yield
        finally:
            self._depth -= 1
        if self._depth == 0 and self._pending is not None:
            signum, self._pending = self._pending, None
            raise Interrupted(signum)

    def shutting_down(self, abort: Optional[Callable[[], None]] = None) -> None:
        """From now on a signal exits at once, after ``abort()``."""
        self._shutting_down = True
        self._abort = abort

    def _handle(self, signum, frame) -> None:
        if self._shutting_down or self.received is not None:
            self._exit_now(signum)
        self.received = signum
        if self._depth > 0:
            self._pending = signum
            return
        raise Interrupted(signum)

    def _exit_now(self, signum: int) -> None:
        os.write(2, f"\n{self.name}: {signal.Signals(signum).name} while shutting down: exiting now\n".encode())
        if self._abort is not None:
            try:
                self._abort()
            except BaseException:        # noqa: BLE001  nothing may keep the process from exiting now
                pass
        os._exit(EXIT_CODE)


def wait_forwarding_interrupts(process: subprocess.Popen) -> Tuple[int, bool]:
    """(exit code, interrupted) of a child started with ``start_new_session=True``: each Ctrl-C here (a
    KeyboardInterrupt) is forwarded to it as one SIGINT and the wait goes on, so the child stops in its own clean way
    (``subprocess.run`` would SIGKILL it 0.25 s after the first Ctrl-C)."""
    interrupted = False
    while True:
        try:
            return process.wait(), interrupted
        except KeyboardInterrupt:
            interrupted = True
            if process.poll() is None:
                process.send_signal(signal.SIGINT)
