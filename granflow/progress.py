"""``ProgressBar``: one self-overwriting status line of a run on a terminal.

Shows the phase, strain done (of the total, when known), collisions per wall-clock
second, the estimated time left ("ETA <= t" when it is an upper bound, "ETA t1-t2"
when only bounds are known, as while an automatic equilibration runs) and the current
standard errors of S and T. It writes
to stderr only when that is a terminal (and only if enabled), at most every
``interval`` seconds, so it costs nothing in scripts, tests and pipes.
"""

import sys
import time

BAR = 24  # characters of the bar


class ProgressBar:
    """``update(...)`` redraws the line (rate-limited); ``close()`` ends it."""

    def __init__(self, enabled=True, stream=None, interval=0.5):
        self.stream = sys.stderr if stream is None else stream
        isatty = getattr(self.stream, "isatty", None)
        self.enabled = bool(enabled) and bool(isatty and isatty())
        self.interval = interval
        self._last = -float("inf")
        self._drawn = False

    def due(self):
        """Whether an ``update`` now would draw (callers skip costly inputs if not)."""
        return self.enabled and time.monotonic() - self._last >= self.interval

    def update(self, phase, done, total, rate, eta=None, errors=None, eta_at_most=False):
        """Redraw: ``phase`` text, ``done``/``total`` strain (total None if unknown),
        ``rate`` collisions per second, ``eta`` seconds left (an upper bound if
        ``eta_at_most``; a pair (lower, upper) if only bounds are known),
        ``errors`` name -> text."""
        if not self.due():
            return
        self._last = time.monotonic()
        if total:
            filled = int(BAR * min(done / total, 1.0))
            bar = "[" + "#" * filled + "." * (BAR - filled) + "] "
            where = f"strain {done:.4g}/{total:.4g}"
        else:
            bar, where = "", f"strain {done:.4g}"
        parts = [f"{phase} {bar}{where}", f"{rate:.3g} coll/s"]
        if eta is not None:
            if isinstance(eta, tuple):
                parts.append(f"ETA {_clock(eta[0])}-{_clock(eta[1])}")
            else:
                parts.append(f"ETA {'<= ' if eta_at_most else ''}{_clock(eta)}")
        for name, text in (errors or {}).items():
            parts.append(f"{name} err {text}")
        self.stream.write("\r\033[K" + " | ".join(parts))
        self.stream.flush()
        self._drawn = True

    def close(self):
        """End the line (if anything was drawn)."""
        if self._drawn:
            self.stream.write("\n")
            self.stream.flush()
            self._drawn = False


def _clock(seconds):
    seconds = max(0, int(round(seconds)))
    return f"{seconds // 3600}:{seconds // 60 % 60:02d}:{seconds % 60:02d}"
