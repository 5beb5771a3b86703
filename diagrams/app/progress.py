"""Progress of a long command: one line per step on stderr, with the elapsed time."""

import sys
import time


class Progress:
    """One line per step on stderr, with the elapsed time, so a long run shows where it is."""

    def __init__(self, stream=None):
        self._stream = stream or sys.stderr
        self._start = time.monotonic()

    def __call__(self, message: str) -> None:
        print(f"[{time.monotonic() - self._start:6.1f} s] {message}", file=self._stream, flush=True)
