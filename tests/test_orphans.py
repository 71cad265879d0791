"""No orphans: when a command's process dies -- kill -9, SIGTERM, or a SIGINT to it alone --
every process it started (pool workers, the multiprocessing resource tracker, the workers of
a Dask LocalCluster) ends by itself. Each test starts the command, waits for a line on its
output that says the workers are computing (no sleep), records the process tree, signals the
command and waits for every recorded process to end (a generous hang guard, no speed)."""
import os
import re
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
from subprocess_env import checkout_env

pytestmark = [pytest.mark.slow,
              pytest.mark.skipif(not sys.platform.startswith("linux"), reason="/proc, signals")]

#: a hang guard only (a loaded machine may be slow; nothing here asserts a speed)
HANG_S = 900


def _children() -> dict:
    """pid -> parent pid of every process (from /proc)."""
    out = {}
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                stat = (d / "stat").read_text()
            except OSError:
                continue
            out[int(d.name)] = int(stat.rsplit(")", 1)[1].split()[1])
    return out


def descendants(pid: int) -> set:
    ppid = _children()
    found, todo = set(), [pid]
    while todo:
        p = todo.pop()
        for c, pp in ppid.items():
            if pp == p and c not in found:
                found.add(c)
                todo.append(c)
    return found


def alive(pid: int) -> bool:
    """Running (a zombie has ended: it waits only for its reaping)."""
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


def cmdline(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode()
    except OSError:
        return ""


class Command:
    """The CLI in a subprocess, its stderr read line by line as it comes."""

    def __init__(self, args, cwd):
        self.p = subprocess.Popen([sys.executable, "-m", "orni_exudyn.cli", *args], cwd=cwd,
                                  stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                                  bufsize=1, env=checkout_env(), start_new_session=True,
                                  preexec_fn=lambda: signal.signal(signal.SIGINT,
                                                                   signal.SIG_DFL))
        self.err, self._done = [], False
        self._cond = threading.Condition()
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self):
        for line in self.p.stderr:
            with self._cond:
                self.err.append(line)
                self._cond.notify_all()
        with self._cond:
            self._done = True
            self._cond.notify_all()

    def wait_for(self, pattern: str, count: int = 1):
        """Until ``count`` stderr lines match ``pattern``; fails if the command ends first."""
        rx = re.compile(pattern)

        def seen():
            return sum(bool(rx.search(ln)) for ln in self.err) >= count

        with self._cond:
            ok = self._cond.wait_for(lambda: seen() or self._done, HANG_S)
            if not seen():
                pytest.fail(f"no {count} stderr lines matching {pattern!r} (exit "
                            f"{self.p.poll()}, {'ended' if ok else 'hang guard'}): "
                            f"{''.join(self.err)[-3000:]}")


def _kill_and_check(cmd: Command, sig, workers: int = 2, what: str = "multiprocessing.spawn"):
    """Record the command's process tree, send ``sig`` to the command alone, wait for every
    recorded process to end; returns the recorded {pid: command line}."""
    tree = {p: cmdline(p) for p in descendants(cmd.p.pid)}
    started = [p for p, c in tree.items() if what in c]
    assert len(started) >= workers, tree   # the test means something
    os.kill(cmd.p.pid, sig)
    cmd.p.wait(timeout=HANG_S)
    deadline = time.monotonic() + HANG_S
    while any(alive(p) for p in tree) and time.monotonic() < deadline:
        time.sleep(0.1)
    left = {p: cmdline(p) for p in tree if alive(p)}
    for p in left:   # clean up before failing
        os.kill(p, signal.SIGKILL)
    assert left == {}, f"orphans after {sig!r}: {left}"
    return tree


def test_a_killed_sweep_leaves_no_worker(tmp_path):
    cmd = Command(["sweep", "--frequencies", "11,12", "--method", "time", "--workers", "2",
                   "--max-time", "60", "--out", str(tmp_path / "s")], tmp_path)
    cmd.wait_for(r"^\s*11 Hz: t = ")          # both chains are flying, one per worker
    cmd.wait_for(r"^\s*12 Hz: t = ")
    tree = _kill_and_check(cmd, signal.SIGKILL)
    assert any("resource_tracker" in c for c in tree.values())   # it was there, and ended


def test_a_sweep_interrupted_alone_stops_its_workers(tmp_path):
    """SIGINT to the command only (not to its process group): it stops at once and takes its
    busy workers with it (GuardedPool.shutdown), instead of waiting for their points."""
    cmd = Command(["sweep", "--frequencies", "11,12", "--method", "time", "--workers", "2",
                   "--max-time", "60"], tmp_path)
    cmd.wait_for(r"^\s*11 Hz: t = ")
    cmd.wait_for(r"^\s*12 Hz: t = ")
    _kill_and_check(cmd, signal.SIGINT)
    assert cmd.p.returncode == 130 and "Traceback" not in "".join(cmd.err)


def test_a_terminated_shooting_trim_leaves_no_worker(tmp_path):
    cmd = Command(["trim", "--frequency", "12", "--workers", "2"], tmp_path)
    cmd.wait_for(r"shooting 12 Hz it")        # a Newton iterate: its flights ran on the pool
    _kill_and_check(cmd, signal.SIGTERM)


_PLAN = """[study]
name = "orphans"
frequencies = [11.0, 12.0]
method = "time"
[options]
max_time_s = 60.0
"""


@pytest.mark.parametrize("engine, what", [("processes", "multiprocessing.spawn"),
                                          ("dask", "multiprocessing.spawn")])
def test_a_killed_study_leaves_no_worker(tmp_path, engine, what):
    if engine == "dask":
        pytest.importorskip("distributed")
    plan = tmp_path / "plan.toml"
    plan.write_text(_PLAN)
    cmd = Command(["study", str(plan), "--out", str(tmp_path / "out"), "--workers", "2",
                   "--engine", engine], tmp_path)
    cmd.wait_for(r"^study: 1\d Hz \(.*\) started in process", count=2)   # both points
    _kill_and_check(cmd, signal.SIGKILL, what=what)
    assert not list((tmp_path / "out").glob("grid/*/points/f_*.json"))   # nothing saved
