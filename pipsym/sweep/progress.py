"""Progress of a sweep on stderr: a tqdm bar on a terminal, a few periodic lines otherwise.

Off a terminal (output redirected to a file, CI logs) a bar's carriage-return updates pile up
on one line; :class:`LineProgress` writes a complete line instead, at most every ``interval``
seconds (``PIPSYM_PROGRESS_INTERVAL``, default 30) and once at the end::

    fig8: 120/402 points (30%), 0 failed, 41 s elapsed, about 96 s left
"""

from __future__ import annotations

import os
import sys
import time
from typing import IO, Any

__all__ = ["LineProgress", "make_progress"]


class _Off:
    def update(self, n: int = 1, failed: int = 0) -> None:
        pass

    def close(self) -> None:
        pass


class _Bar:
    def __init__(self, total: int, initial: int, desc: str, file: IO[str]) -> None:
        from tqdm.auto import tqdm

        self.bar = tqdm(total=total, initial=initial, desc=desc, unit="pt", file=file,
                        dynamic_ncols=True, smoothing=0.05)
        self.failed = 0

    def update(self, n: int = 1, failed: int = 0) -> None:
        self.failed += failed
        if failed:
            self.bar.set_postfix(failed=self.failed, refresh=False)
        self.bar.update(n)

    def close(self) -> None:
        self.bar.close()


class LineProgress:
    """Complete lines, at most every ``interval`` seconds and at the end."""

    def __init__(self, total: int, initial: int, desc: str, file: IO[str],
                 interval: float | None = None) -> None:
        self.total, self.n, self.start_n = total, initial, initial
        self.desc, self.file = desc, file
        env = os.environ.get("PIPSYM_PROGRESS_INTERVAL", "")
        try:
            default = float(env) if env else 30.0
        except ValueError:
            default = 30.0
        self.interval = default if interval is None else interval
        self.t0 = self.last = time.monotonic()
        self.failed = 0
        self.lines = 0

    def _line(self) -> str:
        el = time.monotonic() - self.t0
        pct = 100.0 * self.n / self.total if self.total else 100.0
        text = (f"{self.desc}: {self.n}/{self.total} points ({pct:.0f}%), {self.failed} failed, "
                f"{el:.0f} s elapsed")
        ran = self.n - self.start_n
        if 0 < ran and self.n < self.total:
            text += f", about {el / ran * (self.total - self.n):.0f} s left"
        return text

    def _write(self) -> None:
        print(self._line(), file=self.file, flush=True)
        self.lines += 1
        self.last = time.monotonic()

    def update(self, n: int = 1, failed: int = 0) -> None:
        self.n += n
        self.failed += failed
        if time.monotonic() - self.last >= self.interval and self.n < self.total:
            self._write()

    def close(self) -> None:
        self._write()


def make_progress(total: int, initial: int, desc: str, enabled: bool,
                  file: IO[str] | None = None) -> Any:
    """The progress reporter of a sweep: none, a tqdm bar (a terminal) or :class:`LineProgress`
    (anything else)."""
    if not enabled:
        return _Off()
    file = sys.stderr if file is None else file
    isatty = getattr(file, "isatty", None)
    if callable(isatty) and isatty():
        return _Bar(total, initial, desc, file)
    return LineProgress(total, initial, desc, file)
