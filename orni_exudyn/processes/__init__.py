"""Worker processes that end when their parent dies.

A command that dies by SIGKILL (or SIGTERM, which Python does not handle) runs no clean-up,
so a worker must notice its parent's death by itself. Every process pool of the package is
made by :func:`process_pool`: its workers are spawned (``spawn`` start method) as
:class:`GuardedProcess`, which before running its target starts :func:`watch_parent` in the
child:

- a daemon thread that waits on the parent's sentinel (a pipe multiprocessing closes when the
  parent is gone) and polls ``os.getppid()`` every :data:`POLL_S` seconds, and ends the process
  with ``os._exit`` when the parent has gone;
- on Linux, when the parent spawned it from its main thread, also ``prctl(PR_SET_PDEATHSIG,
  SIGKILL)``: the kernel kills the worker at once, even while it holds the GIL in compiled
  code. Not from another thread: the signal fires when the creating *thread* ends.

When the parent itself stops with an exception (Ctrl-C), ``GuardedPool.shutdown(wait=False,
cancel_futures=True)`` terminates the workers still busy, so the parent need not wait for
their tasks at its exit. The multiprocessing resource tracker (spawned by the parent with the
pool's first lock) ends by itself when the last process holding its pipe has ended, i.e. after
the workers. Dask's worker processes watch their nanny's pipe the same way; the study runner
adds :func:`watch_parent` to the workers of its ``LocalCluster`` as well
(``parametric/study.py``).
"""
from __future__ import annotations

import multiprocessing
import multiprocessing.context
import os
import signal
import sys
import threading
import time
from concurrent.futures import ProcessPoolExecutor

#: worker processes of a pool when the caller names none (the shooting trim's Jacobian
#: flights, a sweep, a study): the two cores of the machine the benchmarks are measured on
DEFAULT_WORKERS = 2
#: seconds between two checks of the parent (the sentinel answers at once; this is the fallback)
POLL_S = 0.2
_PR_SET_PDEATHSIG = 1
_WATCHING: set = set()


def _pdeathsig() -> bool:
    """prctl(PR_SET_PDEATHSIG, SIGKILL) on Linux; False elsewhere or when it fails."""
    if not sys.platform.startswith("linux"):
        return False
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        return libc.prctl(_PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0) == 0
    except (OSError, AttributeError):
        return False


def _parent_gone(parent_pid: int) -> None:
    os._exit(70)   # EX_SOFTWARE; no clean-up: an interrupted point is never saved


def watch_parent(parent_pid: int | None = None, pdeathsig: bool = False,
                 sentinel=None) -> None:
    """End this process (``os._exit``) as soon as the process ``parent_pid`` (default: the
    current parent) is no longer its parent. ``pdeathsig``: also ask the kernel (Linux) to
    kill it when the parent's creating thread ends. ``sentinel``: a handle that becomes ready
    when the parent ends (``multiprocessing.parent_process().sentinel``). Idempotent."""
    ppid = os.getppid() if parent_pid is None else int(parent_pid)
    if ppid in _WATCHING:
        return
    _WATCHING.add(ppid)
    if pdeathsig:
        _pdeathsig()
    if os.getppid() != ppid:   # the parent died before the watch was set up
        _parent_gone(ppid)

    def loop():
        from multiprocessing.connection import wait

        while True:
            if sentinel is not None:
                try:
                    wait([sentinel], timeout=POLL_S)
                except (OSError, ValueError):
                    time.sleep(POLL_S)
            else:
                time.sleep(POLL_S)
            if os.getppid() != ppid:
                _parent_gone(ppid)

    threading.Thread(target=loop, name="orni-exudyn-parent-watch", daemon=True).start()


class GuardedProcess(multiprocessing.context.SpawnProcess):
    """A spawned process that starts :func:`watch_parent` before its target."""

    def start(self):
        self._orni_parent = os.getpid()
        self._orni_main_thread = threading.current_thread() is threading.main_thread()
        super().start()

    def run(self):
        parent = multiprocessing.parent_process()
        watch_parent(self._orni_parent, pdeathsig=self._orni_main_thread,
                     sentinel=getattr(parent, "sentinel", None))
        super().run()


class GuardedSpawnContext(multiprocessing.context.SpawnContext):
    """The ``spawn`` context whose processes are :class:`GuardedProcess`."""

    Process = GuardedProcess


def guarded_context() -> GuardedSpawnContext:
    return GuardedSpawnContext()


class GuardedPool(ProcessPoolExecutor):
    """A process pool of :class:`GuardedProcess` workers. ``shutdown(wait=False,
    cancel_futures=True)`` (abandon everything: an exception or Ctrl-C in the caller) also
    terminates the workers still running a task, so this process need not wait for them at
    its exit."""

    def __init__(self, max_workers: int):
        super().__init__(max_workers=max_workers, mp_context=guarded_context())

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False):
        procs = list((getattr(self, "_processes", None) or {}).values())
        super().shutdown(wait=wait, cancel_futures=cancel_futures)
        if not wait and cancel_futures:
            for p in procs:
                if p.is_alive():
                    p.terminate()


def process_pool(max_workers: int) -> ProcessPoolExecutor:
    """A process pool of ``max_workers`` spawned workers that end when this process dies."""
    return GuardedPool(max_workers)
