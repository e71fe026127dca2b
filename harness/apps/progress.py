"""Progress of long work on stderr: a bar on a terminal, a plain line every few seconds elsewhere
(a CI log, a pipe), so that no log sits silent through a long run."""

from __future__ import annotations

import contextlib
import sys
import time

#: seconds between the plain lines written when stderr is not a terminal
PLAIN_INTERVAL = 5.0


class Progress:
    """Call with (done, total).

    On a terminal it redraws ``label [#####.....] 42% 1.2 s``; elsewhere it writes a line
    ``label: 5/12 (42%), 6.1 s`` at most every ``interval`` seconds, and one when the work is
    done. ``enabled=False`` is silent (e.g. under --json); ``enabled=True`` draws the bar anyway.
    """

    def __init__(self, label: str, stream=None, enabled: bool | None = None, width: int = 30,
                 interval: float = PLAIN_INTERVAL, clock=time.perf_counter):
        self.label, self.stream, self.width = label, stream or sys.stderr, width
        self.enabled = enabled is not False
        self.bar = self.stream.isatty() if enabled is None else bool(enabled)
        self.interval, self.clock = interval, clock
        self.start = clock()
        self._last = -1.0
        self._last_line = self.start

    def __call__(self, done: int, total: int) -> None:
        if not self.enabled or total <= 0:
            return
        fraction = min(done / total, 1.0)
        now = self.clock()
        if self.bar:
            self._draw(fraction, now)
        elif fraction >= 1.0 or now - self._last_line >= self.interval:
            self._last_line = now
            self.stream.write(f"{self.label}: {done}/{total} ({100 * fraction:.0f}%), {now - self.start:.1f} s\n")
            self.stream.flush()

    def _draw(self, fraction: float, now: float) -> None:
        if fraction < 1.0 and now - self._last < 0.1:
            return
        self._last = now
        filled = int(round(self.width * fraction))
        bar = "#" * filled + "." * (self.width - filled)
        self.stream.write(f"\r{self.label} [{bar}] {100 * fraction:3.0f}% {now - self.start:6.1f} s")
        if fraction >= 1.0:
            self.stream.write("\n")
            self._last = -1.0
        self.stream.flush()

    def close(self) -> None:
        if self.enabled and self.bar and self._last >= 0:
            self.stream.write("\n")
            self.stream.flush()
            self._last = -1.0


@contextlib.contextmanager
def progress(label: str, quiet: bool = False):
    """A Progress for a ``with`` block, closed however the block ends (silent when ``quiet``, e.g. --json)."""
    bar = Progress(label, enabled=False if quiet else None)
    try:
        yield bar
    finally:
        bar.close()
