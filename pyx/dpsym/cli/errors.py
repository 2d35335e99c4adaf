"""Exit codes: the one place that maps what went wrong to what ``dpsym``
returns and prints.

    >>> from dpsym.cli.errors import Invocation, UsageError, exit_code
    >>> run = Invocation("track")
    >>> exit_code(UsageError("dpsym track: --limit must be at least 1"), run)   # prints the line on stderr
    2

- 0: done;
- 2: bad usage or parameters (:class:`UsageError`, or a ``ValueError``,
  ``TypeError`` or :class:`dpsym.frames.InputError` raised while setting
  up, before :meth:`Invocation.start`), one line on stderr;
- 1: a failure while running (the same errors once the work has started;
  :class:`dpsym.frames.StreamError`, ``OSError``, ``RuntimeError``,
  ``cv2.error``, ``MemoryError`` at any time; anything else as an internal
  error, its traceback with ``DPSYM_DEBUG=1``);
- 130: interrupted (``KeyboardInterrupt``).

:class:`Invocation` is the state of one call of :func:`dpsym.cli.main`:
its command's name and whether the work has started (a progress bar starts
it: :meth:`Invocation.progress`). Commands raise; only :func:`exit_code`
decides the code.
"""

from __future__ import annotations

import os
import sys
from typing import Optional

import cv2

from ..frames import InputError, StreamError
from .progress import Progress

__all__ = ["UsageError", "Invocation", "exit_code", "one_line"]


class UsageError(Exception):
    """Bad usage or parameters: exit 2."""


class Invocation:
    """One call of the command line: which command, and whether its work has started."""

    def __init__(self, command: Optional[str] = None):
        self.command = command or ""
        self.running = False

    def start(self) -> None:
        """From here on a failure is a failure of the run (exit 1), not of its usage."""
        self.running = True

    def progress(self, total: Optional[int], desc: str, quiet: bool = False, *, lazy: bool = False) -> Progress:
        """A progress bar (:class:`dpsym.cli.progress.Progress`) for the work
        starting now, or with ``lazy`` at its first update (a library job's
        ``progress(0)`` once its outputs are open)."""
        if lazy:
            return Progress(total, desc, quiet, on_start=self.start)
        self.start()
        return Progress(total, desc, quiet)


def one_line(e: BaseException, kept: str = "") -> str:
    """The error on one line, then ``kept``, then its notes (a sink that
    failed too while closing)."""
    parts = [str(e) or type(e).__name__] + ([kept] if kept else []) + [str(n) for n in getattr(e, "__notes__", ())]
    return " ".join("; ".join(parts).split())


def exit_code(e: BaseException, run: Invocation) -> int:
    """Prints ``e`` as one line on stderr and returns the exit code; re-raises
    an internal error when ``DPSYM_DEBUG`` is set."""
    cmd = run.command
    if isinstance(e, UsageError):
        print(str(e), file=sys.stderr)
        return 2
    if isinstance(e, KeyboardInterrupt):
        print("dpsym: interrupted", file=sys.stderr)
        return 130
    if isinstance(e, (InputError, ValueError, TypeError)):
        # while setting up (parameters, paths, files): the caller's to fix; once
        # frames flow, a failure of the run
        print(f"dpsym {cmd}: {one_line(e)}", file=sys.stderr)
        return 1 if run.running else 2
    if isinstance(e, StreamError):
        print(f"dpsym {cmd}: {one_line(e)}; the outputs keep what was done before it", file=sys.stderr)
        return 1
    if isinstance(e, (OSError, RuntimeError, cv2.error, MemoryError)):
        print(f"dpsym {cmd}: {one_line(e)}", file=sys.stderr)
        return 1
    if not isinstance(e, Exception):  # SystemExit and the like are not ours to map
        raise e
    if os.environ.get("DPSYM_DEBUG"):
        raise e
    print(f"dpsym {cmd}: internal error {type(e).__name__}: {one_line(e)} "
          f"(DPSYM_DEBUG=1 shows the traceback)", file=sys.stderr)
    return 1
