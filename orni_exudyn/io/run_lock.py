"""One writer per output folder: a lock file with the owner's pid, host and a heartbeat.

A long run (a study, a sweep) that saves its points into ``OUT`` holds ``OUT/.orni-exudyn.lock``
while it runs. The file is created exclusively (``O_CREAT | O_EXCL``: of two runs starting
together one wins) and names the run: ``{"pid", "host", "command", "started", "heartbeat"}``.
A thread of the owner rewrites the heartbeat every :data:`HEARTBEAT_S` seconds (atomically:
a temporary file and a rename), so that a second run on another host sharing the folder
(NFS, a cluster's file system) can tell a live owner from a dead one without seeing its
processes.

A second run finding the lock refuses with one line naming the owner (:class:`FolderInUse`,
an :class:`~orni_exudyn.errors.InputError` of ``out``: exit 2 in the CLI), unless the lock is
*stale*: its heartbeat older than :data:`STALE_S`, or its owner a process of this host that
no longer exists. A stale lock is taken over, and said so on stderr. The owner removes the
lock when it ends (also on an exception); a killed owner leaves it, and the next run takes it
over once its heartbeat has aged (at once on the same host).
"""
from __future__ import annotations

import json
import os
import socket
import sys
import threading
import time
from pathlib import Path

from orni_exudyn.errors import InputError

__all__ = ["LOCK_NAME", "HEARTBEAT_S", "STALE_S", "FolderInUse", "RunLock"]

LOCK_NAME = ".orni-exudyn.lock"
#: seconds between two heartbeats of the owner
HEARTBEAT_S = 5.0
#: a lock whose heartbeat is older than this is stale (6 missed heartbeats: a loaded machine
#: or a slow shared file system delays a rewrite by seconds, not by half a minute)
STALE_S = 30.0


class FolderInUse(InputError):
    """The output folder is held by another live run."""


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:       # a process of another user: alive
        return True
    return True


class RunLock:
    """``with RunLock(out, "study plan.toml"):`` -- hold ``out`` for this run (see the module
    docstring). ``field``: the option named by the errors."""

    def __init__(self, folder, command: str, field: str = "out", heartbeat_s: float = HEARTBEAT_S,
                 stale_s: float = STALE_S):
        self.path = Path(folder) / LOCK_NAME
        self.command, self.field = command, field
        self.heartbeat_s, self.stale_s = float(heartbeat_s), float(stale_s)
        self.host, self.pid = socket.gethostname(), os.getpid()
        self._stop = threading.Event()
        self._thread = None

    # ------------------------------------------------------------------ the lock file
    def _record(self, started: float) -> dict:
        return {"pid": self.pid, "host": self.host, "command": self.command,
                "started": started, "heartbeat": time.time()}

    def _read(self) -> dict | None:
        try:
            d = json.loads(self.path.read_text())
            return d if isinstance(d, dict) else {}
        except FileNotFoundError:
            return None
        except (OSError, ValueError):
            return {}                   # unreadable (cut short): stale by its file's age

    def _stale(self, d: dict) -> str | None:
        """Why the lock ``d`` is stale, or None (its owner is alive)."""
        beat = d.get("heartbeat")
        if not isinstance(beat, (int, float)):
            try:
                beat = self.path.stat().st_mtime
            except OSError:
                return "it is gone"
        age = time.time() - beat
        if d.get("host") == self.host and isinstance(d.get("pid"), int) \
                and not _alive(d["pid"]):
            return f"its process {d['pid']} on this host has ended"
        if age > self.stale_s:
            return f"no heartbeat for {age:.0f} s"
        return None

    def _create(self) -> bool:
        try:
            fd = os.open(self.path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
        except FileExistsError:
            return False
        with os.fdopen(fd, "w") as fh:
            json.dump(self._record(time.time()), fh)
        return True

    def _beat(self) -> None:
        tmp = self.path.with_name(f"{LOCK_NAME}.{self.pid}.tmp")
        while not self._stop.wait(self.heartbeat_s):
            try:
                d = self._read() or {}
                if d.get("pid") != self.pid or d.get("host") != self.host:
                    return                      # taken over (we were thought dead): stop
                tmp.write_text(json.dumps(self._record(d.get("started", time.time()))))
                os.replace(tmp, self.path)
            except OSError:
                pass                            # a missed beat; the next one retries

    def acquire(self) -> "RunLock":
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
        except OSError as e:
            raise InputError(f"cannot create {str(self.path.parent)!r}: {e.strerror or e}",
                             self.field) from None
        for _ in range(3):
            try:
                if self._create():
                    break
            except OSError as e:
                raise InputError(f"cannot write in {str(self.path.parent)!r}: "
                                 f"{e.strerror or e}", self.field) from None
            d = self._read()
            if d is None:                       # released meanwhile: try again
                continue
            why = self._stale(d)
            if why is None:
                since = time.strftime("%Y-%m-%d %H:%M:%S",
                                      time.localtime(d.get("started", 0)))
                raise FolderInUse(
                    f"{str(self.path.parent)!r} is in use by another run: "
                    f"{d.get('command', '?')!r}, process {d.get('pid', '?')} on "
                    f"{d.get('host', '?')} since {since} (heartbeat "
                    f"{time.time() - d.get('heartbeat', 0):.0f} s ago); wait for it or choose "
                    f"another folder", self.field)
            print(f"orni-exudyn: taking over the stale lock of {self.path.parent} (process "
                  f"{d.get('pid', '?')} on {d.get('host', '?')}: {why})", file=sys.stderr,
                  flush=True)
            try:
                self.path.unlink()
            except FileNotFoundError:
                pass
        else:
            raise FolderInUse(f"{str(self.path.parent)!r}: could not take its lock "
                              f"{LOCK_NAME}", self.field)
        self._thread = threading.Thread(target=self._beat, name="run-lock-heartbeat",
                                        daemon=True)
        self._thread.start()
        return self

    def release(self) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=2 * self.heartbeat_s)
        d = self._read()
        if d and d.get("pid") == self.pid and d.get("host") == self.host:
            try:
                self.path.unlink()
            except OSError:
                pass

    def __enter__(self):
        return self.acquire()

    def __exit__(self, *exc):
        self.release()
        return False
