"""Progress on stderr: a tqdm bar on a terminal, plain lines otherwise.

    >>> from dpsym.cli.progress import Progress
    >>> bar = Progress(100, "track")          # what the library's progress callbacks are given
    >>> bar.update(1); bar.close()

On a terminal, a tqdm bar (``unit`` "frame"); off a terminal, one line
``DESC: N/TOTAL frames, F fps, S s left`` every ``every`` seconds and one at
:meth:`close`; nothing when ``quiet``. The library never prints: its jobs
take ``progress`` callbacks, and the commands hand them :meth:`update`.
"""

from __future__ import annotations

import sys
import time
from typing import Callable, Optional

__all__ = ["Progress"]


class Progress:
    """A progress bar (tqdm) on a terminal; plain lines every ``every``
    seconds otherwise; nothing when quiet."""

    def __init__(self, total: Optional[int], desc: str, quiet: bool = False, every: float = 10.0,
                 stream=None, on_start: Optional[Callable[[], None]] = None):
        self.on_start = on_start  # called at the first update (a job's progress(0) included)
        self.closed = False
        self.stream = stream or sys.stderr
        self.total, self.desc, self.quiet, self.every = total, desc, quiet, every
        self.n, self.t0, self.last = 0, time.perf_counter(), time.perf_counter()
        self.bar = None
        if not quiet and self.stream.isatty():
            from tqdm import tqdm  # type: ignore[import-untyped]
            self.bar = tqdm(total=total, desc=desc, unit="frame", file=self.stream, dynamic_ncols=True)

    def update(self, k: int = 1) -> None:
        start = self.on_start
        if start is not None:
            self.on_start = None
            start()
        self.n += k
        if self.bar is not None:
            self.bar.update(k)
        elif not self.quiet and time.perf_counter() - self.last >= self.every:
            self.last = time.perf_counter()
            self._line()

    def _line(self) -> None:
        el = time.perf_counter() - self.t0
        fps = self.n / el if el > 0 else 0.0
        s = f"{self.desc}: {self.n}" + (f"/{self.total}" if self.total else "") + f" frames, {fps:.1f} fps"
        if self.total and fps > 0:
            s += f", {max(self.total - self.n, 0) / fps:.0f} s left"
        print(s, file=self.stream, flush=True)

    def close(self) -> None:
        """Ends the bar (or writes the last line); a second close does nothing."""
        if self.closed:
            return
        self.closed = True
        if self.bar is not None:
            self.bar.close()
            self.bar = None
        elif not self.quiet and self.n:
            self._line()

    def __enter__(self) -> "Progress":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
