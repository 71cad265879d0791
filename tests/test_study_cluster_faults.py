"""A study survives a lost worker and stops cleanly on a lost scheduler (issue "Faults on the
cluster"), with real processes: the plan's points are cheap time-marching trims stopped after
0.3 s of flight (deterministic, not-converged rows). A worker is killed (SIGKILL: its process,
or a Dask worker's whole process group) while it computes a point: the study exits 0 with the
rows of an undisturbed run. The scheduler is killed after one point has finished: the study
exits non-zero within 60 s with one line naming it; against a new scheduler the rerun exits 0
without trimming the saved points again."""
import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
from subprocess_env import checkout_env, child_pids

#: a hang guard only (a loaded machine may be slow; the 60 s of the scheduler case is the
#: issue's bound on stopping, measured from the kill)
HANG_S = 600
STOP_S = 60

PLAN = """[study]
name = "faults"
frequencies = {freqs}
method = "time"
[options]
max_time_s = 0.3
"""


def _plan(tmp_path, freqs) -> Path:
    p = tmp_path / "plan.toml"
    p.write_text(PLAN.format(freqs=freqs))
    return p


def _study(plan, out, *extra) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "orni_exudyn.cli", "study", str(plan),
                             "--out", str(out), "--workers", "2", *extra],
                            env=checkout_env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)


class _Lines:
    """The lines of a stream, read by a thread (so that a pipe never fills)."""

    def __init__(self, stream):
        self.lines, self._s = [], stream
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self):
        for ln in self._s:
            self.lines.append(ln.rstrip("\n"))

    def wait_for(self, text: str, proc=None) -> str:
        deadline = time.monotonic() + HANG_S
        while time.monotonic() < deadline:
            for ln in list(self.lines):
                if text in ln:
                    return ln
            if proc is not None and proc.poll() is not None:
                break
            time.sleep(0.05)
        pytest.fail(f"no line with {text!r} in {self.lines[-20:]}")


def _rows(out: Path) -> str:
    return (out / "results.csv").read_text()


def _pid(line: str) -> int:
    return int(line.split("started in process ")[1].split()[0])


class _Cluster:
    """A ``dask scheduler`` and ``dask worker`` processes, each in its own process group,
    their stderr in files (a worker's "started in process PID" lines)."""

    def __init__(self, tmp: Path, n_workers: int):
        self.tmp, self.procs, self.workers = tmp, [], []
        sched = tmp / f"scheduler{time.monotonic_ns()}.json"
        self.scheduler = self._start(["distributed.cli.dask_scheduler", "--host", "127.0.0.1",
                                      "--port", "0", "--no-dashboard", "--scheduler-file",
                                      str(sched)], "scheduler")
        deadline = time.monotonic() + HANG_S
        while not sched.exists() or "address" not in sched.read_text():
            assert self.scheduler.poll() is None and time.monotonic() < deadline
            time.sleep(0.1)
        import json
        self.address = json.loads(sched.read_text())["address"]
        for k in range(n_workers):
            self.workers.append(self._start(
                ["distributed.cli.dask_worker", "--scheduler-file", str(sched), "--nworkers",
                 "1", "--nthreads", "1", "--no-dashboard"], f"worker{k}"))
        from distributed import Client
        with Client(self.address, timeout=f"{HANG_S}s") as c:
            c.wait_for_workers(n_workers, timeout=HANG_S)

    def _start(self, args, name):
        log = open(self.tmp / f"{name}.{time.monotonic_ns()}.log", "w")
        p = subprocess.Popen([sys.executable, "-m", *args], env=checkout_env(),
                             stdout=subprocess.DEVNULL, stderr=log, start_new_session=True)
        p.log = Path(log.name)
        self.procs.append(p)
        return p

    def worker_running_a_point(self) -> subprocess.Popen:
        deadline = time.monotonic() + HANG_S
        while time.monotonic() < deadline:
            for w in self.workers:
                if "started in process" in w.log.read_text():
                    return w
            time.sleep(0.05)
        pytest.fail("no worker started a point")

    def kill(self, p) -> None:
        os.killpg(p.pid, signal.SIGKILL)       # the CLI, its nanny and the worker process
        p.wait(timeout=HANG_S)

    def close(self) -> None:
        for p in self.procs[::-1]:
            if p.poll() is None:
                os.killpg(p.pid, signal.SIGTERM)
        for p in self.procs:
            try:
                p.wait(timeout=30)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The undisturbed rows of the 2-point plan on the process pool."""
    tmp = tmp_path_factory.mktemp("ref")
    p = _study(_plan(tmp, "[11.0, 12.0]"), tmp / "out", "--engine", "processes")
    out, err = p.communicate(timeout=HANG_S)
    assert p.returncode == 0, err[-2000:]
    return _rows(tmp / "out")


@pytest.mark.slow
def test_a_lost_pool_worker_runs_its_point_again(tmp_path, reference):
    p = _study(_plan(tmp_path, "[11.0, 12.0]"), tmp_path / "out", "--engine", "processes")
    err = _Lines(p.stderr)
    os.kill(_pid(err.wait_for("started in process", p)), signal.SIGKILL)
    p.wait(timeout=HANG_S)
    assert p.returncode == 0, err.lines[-20:]
    assert any("worker process was lost" in ln for ln in err.lines)
    assert _rows(tmp_path / "out") == reference


@pytest.mark.slow
def test_a_killed_dask_worker_loses_nothing(tmp_path, reference):
    pytest.importorskip("distributed")
    cl = _Cluster(tmp_path, 2)
    try:
        p = _study(_plan(tmp_path, "[11.0, 12.0]"), tmp_path / "out", "--scheduler", cl.address)
        err = _Lines(p.stderr)
        cl.kill(cl.worker_running_a_point())
        p.wait(timeout=HANG_S)
        assert p.returncode == 0, err.lines[-20:]
        assert _rows(tmp_path / "out") == reference
    finally:
        cl.close()


@pytest.mark.slow
def test_a_lost_scheduler_stops_the_study_and_a_new_one_finishes_it(tmp_path):
    pytest.importorskip("distributed")
    plan, out = _plan(tmp_path, "[10.0, 11.0, 12.0, 13.0]"), tmp_path / "out"
    cl = _Cluster(tmp_path, 1)
    try:
        p = _study(plan, out, "--scheduler", cl.address)
        err = _Lines(p.stderr)
        err.wait_for("study: [1/4]", p)
        cl.kill(cl.scheduler)
        t0 = time.monotonic()
        p.wait(timeout=HANG_S)
        assert time.monotonic() - t0 <= STOP_S
        assert p.returncode != 0
        last = [ln for ln in err.lines if ln.startswith("orni-exudyn: error")]
        assert len(last) == 1 and cl.address in last[0], err.lines[-20:]
        assert not any("Traceback" in ln for ln in err.lines)
    finally:
        cl.close()
    saved = len(list(out.glob("grid/*/points/f_*.json")))
    assert saved >= 1
    cl = _Cluster(tmp_path, 2)
    try:
        p = _study(plan, out, "--scheduler", cl.address)
        so, se = p.communicate(timeout=HANG_S)
        assert p.returncode == 0, se[-2000:]
        assert f"{saved} from the saved points" in so
        assert len(_rows(out).strip().splitlines()) == 5          # header + 4 rows
    finally:
        cl.close()


@pytest.mark.slow
def test_a_second_study_on_the_same_out_is_refused_while_the_first_finishes(tmp_path,
                                                                           reference):
    plan, out = _plan(tmp_path, "[11.0, 12.0]"), tmp_path / "out"
    first = _study(plan, out, "--engine", "processes")
    err = _Lines(first.stderr)
    err.wait_for("started in process", first)
    second = subprocess.run([sys.executable, "-m", "orni_exudyn.cli", "study", str(plan),
                             "--out", str(out), "--engine", "processes"], env=checkout_env(),
                            capture_output=True, text=True, timeout=HANG_S)
    assert second.returncode == 2
    lines = second.stderr.strip().splitlines()
    assert len(lines) == 1 and "in use by another run" in lines[0]
    assert f"process {first.pid}" in lines[0]
    first.wait(timeout=HANG_S)
    assert first.returncode == 0, err.lines[-20:]
    assert _rows(out) == reference


@pytest.mark.slow
def test_a_sweep_that_loses_a_worker_stops_with_one_line_and_keeps_its_points(tmp_path):
    """The sweep's chains run in a process pool: a chain's worker killed (SIGKILL) stops the
    sweep with one line naming --workers (no traceback), the other chain's points saved."""
    out = tmp_path / "out"
    p = subprocess.Popen([sys.executable, "-m", "orni_exudyn.cli", "sweep", "--frequencies",
                          "11,12", "--workers", "2", "--method", "time", "--max-time", "2",
                          "--out", str(out)], env=checkout_env(), stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + HANG_S
    kids = []
    while len(kids) < 2:               # the pool's two workers (and its resource tracker)
        assert p.poll() is None and time.monotonic() < deadline
        time.sleep(0.1)
        kids = [k for k in child_pids(p.pid)
                if "multiprocessing" in Path(f"/proc/{k}/cmdline").read_text(errors="replace")
                and "resource_tracker" not in Path(f"/proc/{k}/cmdline").read_text(
                    errors="replace")]
    time.sleep(2.0)                    # both chains flying
    os.kill(kids[0], signal.SIGKILL)
    so, se = p.communicate(timeout=HANG_S)
    assert p.returncode == 2, se[-2000:]
    lines = [ln for ln in se.splitlines() if ln.startswith("orni-exudyn: error")]
    assert len(lines) == 1 and "--workers" in lines[0] and "worker process was lost" in lines[0]
    assert "Traceback" not in se
    for f in out.glob("points/f_*.json"):   # what was saved is complete
        json.loads(f.read_text())
