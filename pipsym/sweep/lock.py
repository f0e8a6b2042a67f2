"""One writer per sweep store: a lock file next to the store, naming its holder.

``<store>.lock`` is created atomically (``O_CREAT | O_EXCL``) by the process that writes the
store and holds a small JSON record: host, pid, the process's start time (from
``/proc/<pid>/stat`` where available, so a recycled pid is not mistaken for the holder) and the
wall-clock time the lock was taken. A second writer is refused with a :class:`StoreLockedError`
naming the holder. A lock whose holder is gone (same host, and the pid is dead or belongs to a
process started at another time) is *stale*: it is moved aside (atomically, and only if it is
still the stale record that was read) and taken over. A lock held on another host cannot be
checked and is never taken over: the message says which file to remove if that process is gone.
"""

from __future__ import annotations

import datetime as _dt
import json
import os
import socket
import time
from pathlib import Path
from typing import Any

from ..validation import ParameterError

__all__ = ["StoreError", "StoreLock", "StoreLockedError"]


class StoreError(ParameterError):
    """A sweep store cannot be used as asked (locked, damaged, made by another sweep)."""


class StoreLockedError(StoreError):
    """Another live process writes this store; the message names it."""


def _proc_start(pid: int) -> str | None:
    """The start time of process ``pid`` in clock ticks since boot (Linux), or None."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    return stat.rsplit(")", 1)[1].split()[19]  # field 22 of stat(5), after the command name


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # exists, owned by someone else
        return True
    return True


def _record() -> dict[str, Any]:
    return {"host": socket.gethostname(), "pid": os.getpid(), "proc_start": _proc_start(
        os.getpid()), "started": _dt.datetime.now().astimezone().isoformat(timespec="seconds")}


def _describe(h: dict[str, Any]) -> str:
    return f"host {h.get('host')!r}, pid {h.get('pid')}, since {h.get('started')}"


class StoreLock:
    """The lock of one store, taken on construction, released by :meth:`release`.

    Parameters
    ----------
    store : Path
        The store directory (the lock is ``<store>.lock`` beside it).

    Raises
    ------
    StoreLockedError
        If a live process (or one on another host) holds the lock.
    """

    def __init__(self, store: Path) -> None:
        self.path = Path(str(store) + ".lock")
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.record = _record()
        self.took_over: dict[str, Any] | None = None
        for _ in range(20):
            if self._create():
                return
            holder = self._read()
            if holder is None:  # being written right now, or garbage: look again shortly
                time.sleep(0.05)
                holder = self._read()
                if holder is None and time.time() - self._mtime() > 5.0:
                    holder = {}  # unreadable for long: a writer died mid-record
            if holder is None:
                continue
            if not self._stale(holder):
                raise StoreLockedError(
                    f"store {store} is being written by another process ({_describe(holder)}); "
                    f"wait for it to finish, or, if that process is gone, remove {self.path}")
            self._take_over(holder)
        raise StoreLockedError(f"could not take the lock {self.path} (contended)")

    def _create(self) -> bool:
        try:
            fd = os.open(self.path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
        except FileExistsError:
            return False
        with os.fdopen(fd, "w") as f:
            json.dump(self.record, f)
        return True

    def _read(self) -> dict[str, Any] | None:
        try:
            d = json.loads(self.path.read_text())
        except FileNotFoundError:
            return None
        except (OSError, ValueError):
            return None
        return d if isinstance(d, dict) else None

    def _mtime(self) -> float:
        try:
            return self.path.stat().st_mtime
        except OSError:
            return time.time()

    def _stale(self, holder: dict[str, Any]) -> bool:
        if not holder:
            return True
        if holder.get("host") != self.record["host"]:
            return False  # cannot check another host's processes
        pid = holder.get("pid")
        if not isinstance(pid, int) or not _alive(pid):
            return True
        start = holder.get("proc_start")
        return start is not None and _proc_start(pid) not in (None, start)

    def _take_over(self, holder: dict[str, Any]) -> None:
        aside = self.path.with_name(f"{self.path.name}.stale-{os.getpid()}-{time.time_ns()}")
        try:
            os.replace(self.path, aside)
        except FileNotFoundError:
            return
        moved = None
        try:
            moved = json.loads(aside.read_text())
        except (OSError, ValueError):
            moved = {}
        if holder and moved != holder:  # someone else took it over in between: give it back
            try:
                os.link(aside, self.path)
            except FileExistsError:
                pass
        else:
            self.took_over = holder
        aside.unlink(missing_ok=True)

    def holder(self) -> dict[str, Any] | None:
        """The record in the lock file now."""
        return self._read()

    def release(self) -> None:
        """Remove the lock if it is still ours."""
        if self._read() == self.record:
            self.path.unlink(missing_ok=True)
